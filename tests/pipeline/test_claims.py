"""Sweep expansion, run ids, claims and the tolerance check on hand-made summaries."""
import pandas as pd
import pytest
import yaml

from iptm.config import ConfigError, load_config
from iptm.report.check import run_checks
from iptm.run.sweep import expand
from iptm.run.spec import parse_run_id
from iptm.report.tables import SUMMARY_COLUMNS, claims_table, summary_row
from iptm.run.sweep import SweepSetup

TOL = yaml.safe_load(open("conf/tolerances.yaml"))


def test_paper_sweep_expands_to_the_papers_runs():
    ids = [r.run_id for r in expand(SweepSetup.from_config(load_config()))]
    assert len(ids) == 2 * (2 + 4 + 2)  # per bin: 2 rule + B, C, III, IV at 5 s + III, IV at 20 s
    assert "bin7-normal-rule" in ids and "bin8-eco-mpc-estimated-hr20" in ids
    assert "bin7-normal-mpc-exact-hr20" not in ids


@pytest.mark.parametrize("rid", ["bin7-normal-rule", "bin10-eco-mpc-estimated-hr20"])
def test_run_id_round_trip(rid):
    assert parse_run_id(rid).run_id == rid


def test_bad_run_id_and_bad_sweep_are_rejected():
    with pytest.raises(ValueError, match="drive='sporty'"):
        parse_run_id("bin7-sporty-rule")
    with pytest.raises(ConfigError, match=r"sweep.bins = \[11\]|bins=\[11\]"):
        load_config(["sweep.bins=[11]"])
    with pytest.raises(ConfigError, match="h_r"):
        load_config(["sweep.runs=[{cases:[B],h_r:[0]}]"])


def _summary(fuel: dict[str, float], on: dict[str, float]) -> pd.DataFrame:
    rows = []
    for rid, f in fuel.items():
        rule = "rule" in rid
        rows.append(summary_row(rid, {"fuel_g": f, "fuel_corr_g": f, "engine_on_ratio": on[rid],
                                      "soc_init": 0.6, "soc_end": 0.6, "t_cl_min_c": 45, "t_cl_max_c": 70,
                                      "t_cat_min_c": 260, "soc_max": 0.65 if rule else 0.78,
                                      "t_soc_max_s": 120 if rule else 50, "t_cl_end_c": 62 if rule else 55,
                                      "t_cat_end_c": 400 if rule else 300, "t_cat_mean_c": 380,
                                      "ev_share_second_half": 0.3 if rule else 0.6, "violations": [],
                                      "solve_ms_median": 5, "solve_ms_p95": 8, "solve_ms_max": 50,
                                      "fallbacks": 0, "wall_s": 10}))
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


def paper_like() -> pd.DataFrame:
    """Fuel values with the paper's savings: B 2.3/3.1 %, C 0.8/3.1 %, II 9.5/10.3 % ..."""
    fuel, on = {}, {}
    for b, (sb, sc, s2, s3, s4_5, s4_20, s3_20) in {7: (2.3, 0.8, 9.5, 2.4, 1.0, 1.8, 2.5),
                                                    8: (3.1, 3.0, 10.3, 2.4, 2.1, 2.3, 2.4)}.items():
        a = 300.0
        ii = a * (1 - s2 / 100)
        fuel |= {f"bin{b}-normal-rule": a, f"bin{b}-normal-mpc-exact-hr5": a * (1 - sb / 100),
                 f"bin{b}-normal-mpc-estimated-hr5": a * (1 - sc / 100), f"bin{b}-eco-rule": ii,
                 f"bin{b}-eco-mpc-exact-hr5": ii * (1 - s3 / 100),
                 f"bin{b}-eco-mpc-estimated-hr5": ii * (1 - s4_5 / 100),
                 f"bin{b}-eco-mpc-exact-hr20": ii * (1 - s3_20 / 100),
                 f"bin{b}-eco-mpc-estimated-hr20": ii * (1 - s4_20 / 100)}
    for rid in fuel:
        on[rid] = 0.9 if "rule" in rid else 0.45
    return _summary(fuel, on)


def test_claims_on_paper_like_numbers_pass():
    c = claims_table(paper_like(), SweepSetup.from_config(load_config()), TOL).set_index("claim")
    assert c.loc["R1", "verdict"] == "pass" and "bin 7: 2.30 %" in c.loc["R1", "ours"]
    for cid in ("R2", "R3", "R4", "R5", "R7", "R8", "R9", "R11", "R12"):
        assert c.loc[cid, "verdict"] == "pass", (cid, c.loc[cid, "ours"])
    assert c.loc["R6", "verdict"] == "info" and c.loc["R13", "verdict"] == "not run"
    table, failures = run_checks(c.reset_index(), paper_like(), None, TOL)
    assert failures == []


def test_doctored_summary_fails_the_check_unless_a_known_miss():
    s = paper_like()
    s.loc[s.run_id == "bin7-eco-rule", ["fuel_g", "fuel_corr_g"]] = 299.0  # eco saves ~0.3 %: R3 misses
    unknown = {**TOL, "known_misses": {}}
    claims = claims_table(s, SweepSetup.from_config(load_config()), unknown)
    assert claims.set_index("claim").loc["R3", "verdict"] == "miss"
    _, failures = run_checks(claims, s, None, unknown)
    assert any("R3" in f for f in failures)
    known = {**TOL, "known_misses": {"R3": "analysis"}}
    table, failures = run_checks(claims, s, None, known)
    assert not any("R3" in f for f in failures)
    assert "known miss" in set(table.verdict)


def test_regression_check_flags_moved_and_missing_runs():
    ref = paper_like()
    ours = ref.copy()
    ours.loc[ours.run_id == "bin8-normal-rule", "fuel_corr_g"] *= 1.01  # 1 % > 0.2 % tolerance
    ours = ours[ours.run_id != "bin7-eco-rule"]
    claims = claims_table(ref, SweepSetup.from_config(load_config()), TOL)
    _, failures = run_checks(claims, ours, ref, TOL)
    assert any("bin8-normal-rule:fuel_corr_g" in f for f in failures)
    assert any("bin7-eco-rule" in f and "missing" in f for f in failures)
    _, failures = run_checks(claims, ref, ref, TOL)
    assert failures == []


def test_raw_fuel_basis_unless_a_run_leaves_the_soc_band():
    """Both runs within +-1 % SOC: raw fuel; one outside: SOC-corrected fuel, and claims.csv says so."""
    s = paper_like()
    c = claims_table(s, SweepSetup.from_config(load_config()), TOL).set_index("claim")
    assert c.loc["R1", "basis"].startswith("raw fuel (every pair")
    # bin 8 A ends 2 % low; its corrected fuel is 6 g more than raw (hand-made numbers)
    a8 = s.run_id == "bin8-normal-rule"
    s.loc[a8, "soc_end"] = 0.588
    s.loc[a8, "fuel_corr_g"] = s.loc[a8, "fuel_g"] + 6.0
    c = claims_table(s, SweepSetup.from_config(load_config()), TOL).set_index("claim")
    raw_b8 = 3.1  # paper_like: B saves 3.1 % of raw fuel in bin 8
    corr_b8 = 100 * (1 - 300.0 * (1 - raw_b8 / 100) / 306.0)
    assert f"bin 8: {corr_b8:.2f} % (raw {raw_b8:.2f} %)" in c.loc["R1", "ours"]
    assert "bin 7: 2.30 % (corrected 2.30 %)" in c.loc["R1", "ours"]
    assert "bin 8 B vs A: A outside" in c.loc["R1", "basis"] and "SOC-corrected where" in c.loc["R1", "basis"]
    assert c.loc["R4", "basis"].startswith("raw fuel (every pair")  # III vs II does not involve A (= I)


def test_charge_sustaining_check_fails_on_a_run_outside_the_band():
    s = paper_like()
    claims = claims_table(s, SweepSetup.from_config(load_config()), TOL)
    table, failures = run_checks(claims, s, None, TOL)
    cs = table[table.check == "charge sustaining"]
    assert len(cs) == len(s) and (cs.verdict == "pass").all() and failures == []
    s.loc[s.run_id == "bin7-eco-mpc-exact-hr20", "soc_end"] = 0.6 * 1.011  # 1.1 % high
    s.loc[s.run_id == "bin8-eco-rule", "soc_end"] = 0.6 * 0.991           # 0.9 % low: inside
    # R11's band, not its known miss of the paper runs (a T_cat excess): without the entry
    tol = {**TOL, "known_misses": {k: v for k, v in TOL["known_misses"].items() if k != "R11"}}
    _, failures = run_checks(claims_table(s, SweepSetup.from_config(load_config()), tol), s, None, tol)
    # the MPC run also fails R11 (SOC_end within +-1 %); the rule run at -0.9 % passes
    assert [f.split(":")[0] for f in failures] == ["paper band R11", "charge sustaining bin7-eco-mpc-exact-hr20"]


def test_r10_reports_peaks_ev_share_and_which_ends_hotter():
    c = claims_table(paper_like(), SweepSetup.from_config(load_config()), TOL).set_index("claim")
    ours = c.loc["R10", "ours"]
    assert c.loc["R10", "verdict"] == "info"
    assert "MPC SOC peak 0.780-0.780 at 50-50 s" in ours
    assert "MPC more in 8/8 pairs" in ours and "rule ends hotter in T_cl in 8/8 pairs, in T_cat in 8/8" in ours


def test_claims_say_which_runs_met_the_common_terminal_window():
    """Every run records the window it was held to (constraints.soc_end_rel_tol); a claim's basis
    counts the runs of its pairs that met it and names those that did not."""
    s = paper_like()
    s["soc_end_window_rel"] = 0.003
    s.loc[s.run_id == "bin7-normal-rule", "soc_end"] = 0.6021          # +0.35 %: outside +-0.3 %
    c = claims_table(s, SweepSetup.from_config(load_config()), TOL).set_index("claim")
    assert "common terminal window +-0.3 %: 3/4 runs met it (outside: bin7-normal-rule +0.35 %)" in c.loc["R1", "basis"]
    assert "common terminal window +-0.3 %: 4/4 runs met it" in c.loc["R4", "basis"]     # III vs II, both bins
    assert c.loc["R1", "basis"].startswith("raw fuel (every pair within +-1 % SOC")     # still within +-1 %
