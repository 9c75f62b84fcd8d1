"""Statistics and conditions sweeps: confidence intervals against closed forms, the quantile ego
picker, the sweep expansion (egos x cases x horizons x conditions), claims over several egos per
bin, and the check failing when it evaluates nothing."""
import math

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.stats import percentileofscore

from iptm.config import ConfigError, load_config
from iptm.report.check import run_checks
from iptm.pipeline.stats import StatsSetup, mean_ci, savings_stats, trip_savings
from iptm.run.sweep import SweepSetup, expand
from iptm.run.config import conditions_for
from iptm.run.spec import parse_run_id
from iptm.report.tables import SUMMARY_COLUMNS, claims_table, summary_row
from iptm.sim.params import Conditions, Constraints
from iptm.sim.metrics import violations
from iptm.traffic.ego import choose_energy_egos, midrank_percentile

TOL = yaml.safe_load(open("conf/tolerances.yaml"))


# --- confidence intervals -----------------------------------------------------------------------

def test_t_interval_matches_the_hand_value():
    # 1..5: mean 3, s = sqrt(2.5); t_{0.975, 4} = 2.776445 (t table): half-width 1.963243
    m, sd, lo, hi = mean_ci([1, 2, 3, 4, 5], 0.95, "t")
    assert m == 3.0 and sd == pytest.approx(math.sqrt(2.5))
    assert (lo, hi) == pytest.approx((3 - 2.776445 * math.sqrt(2.5) / math.sqrt(5),
                                      3 + 2.776445 * math.sqrt(2.5) / math.sqrt(5)), abs=1e-5)
    assert (lo, hi) == pytest.approx((1.036757, 4.963243), abs=1e-5)
    # two values (the paper's B vs A, 2.3 and 3.1 %): t_{0.975, 1} = 12.7062, s = 0.8 / sqrt(2)
    _, _, lo, hi = mean_ci([2.3, 3.1], 0.95, "t")
    assert (lo, hi) == pytest.approx((2.7 - 12.7062 * 0.4, 2.7 + 12.7062 * 0.4), abs=1e-3)
    # 90 %: t_{0.95, 4} = 2.131847
    _, _, lo, hi = mean_ci([1, 2, 3, 4, 5], 0.90, "t")
    assert hi - 3 == pytest.approx(2.131847 * math.sqrt(0.5), abs=1e-5)


def test_bootstrap_interval_closed_form_and_seed():
    # two values a < b: the resampled means are a (1/4), (a + b)/2 (1/2), b (1/4), so the 2.5 and
    # 97.5 % percentiles are a and b exactly
    m, _, lo, hi = mean_ci([1.0, 4.0], 0.95, "bootstrap", n_resamples=20000, seed=3)
    assert (m, lo, hi) == (2.5, 1.0, 4.0)
    # a large normal sample: the percentile bootstrap approaches the t-interval
    x = np.random.default_rng(1).normal(5.0, 2.0, 400)
    _, _, tlo, thi = mean_ci(x, 0.95, "t")
    _, _, blo, bhi = mean_ci(x, 0.95, "bootstrap", n_resamples=20000, seed=0)
    assert blo == pytest.approx(tlo, abs=0.03) and bhi == pytest.approx(thi, abs=0.03)
    assert mean_ci(x, 0.95, "bootstrap", 2000, 7) == mean_ci(x, 0.95, "bootstrap", 2000, 7)


def test_ci_degenerate_samples():
    m, sd, lo, hi = mean_ci([2.0], 0.95, "t")
    assert m == 2.0 and all(math.isnan(v) for v in (sd, lo, hi))
    assert all(math.isnan(v) for v in mean_ci([], 0.95, "t"))
    with pytest.raises(ValueError, match="allowed: t, bootstrap"):
        mean_ci([1, 2, 3], 0.95, "jackknife")


# --- egos ---------------------------------------------------------------------------------------

def test_energy_quantile_picker_nearest_rank():
    e = pd.Series({"a": 5.0, "b": 1.0, "c": 3.0, "d": 4.0, "e": 2.0})   # sorted: b e c d a
    assert choose_energy_egos(e, [0.0, 0.25, 0.5, 0.75, 1.0], 7) == ["b", "e", "c", "d", "a"]
    # 0.1 * 4 = 0.4 -> rank 0; 0.9 * 4 = 3.6 -> rank 4; 0.375 * 4 = 1.5 -> rank 2 (half up)
    assert choose_energy_egos(e, [0.1, 0.375, 0.9], 7) == ["b", "c", "a"]
    ties = pd.Series({"z": 2.0, "y": 2.0, "x": 1.0})                     # ties by veh_id: x y z
    assert choose_energy_egos(ties, [0.0, 0.5, 1.0], 7) == ["x", "y", "z"]
    with pytest.raises(ValueError, match="bin 3: 3 candidates are too few"):
        choose_energy_egos(ties, [0.1, 0.2], 3)


@pytest.mark.parametrize("x", [0, 1, 2, 3.5, 7])
def test_midrank_percentile_is_scipys_mean_kind(x):
    v = np.array([0, 0, 0, 1, 2, 2, 5, 7])
    assert midrank_percentile(v, x) == pytest.approx(percentileofscore(v, x, kind="mean"))
    assert midrank_percentile(np.zeros(6), 0.0) == 50.0   # nobody stops: everyone is typical


def test_ego_config_rejects_bad_quantiles():
    with pytest.raises(ConfigError, match="energy_quantiles"):
        load_config(["sweep=bins_all", "sweep.ego_energy_quantiles=[0.5,0.3]"])
    with pytest.raises(ConfigError, match="energy_quantiles"):
        load_config(["sweep=bins_all", "sweep.ego_energy_quantiles=[0.5,1.5]"])


# --- sweep expansion ----------------------------------------------------------------------------

def test_bins_all_expands_to_every_bin_ego_case_and_horizon():
    cfg = load_config(["sweep=bins_all"])
    ids = [r.run_id for r in expand(SweepSetup.from_config(cfg))]
    # 10 bins x 5 egos x (2 rule-based + 4 MPC cases x 2 horizons)
    assert len(ids) == len(set(ids)) == 10 * 5 * (2 + 4 * 2)
    for rid in ("bin1_q10-normal-rule", "bin10_q90-eco-rule", "bin3_q70-eco-mpc-exact-hr20",
                "bin7_q50-normal-mpc-estimated-hr5"):
        assert rid in ids
    assert not any(r.startswith("bin7-") for r in ids)
    assert load_config()["ego"]["energy_quantiles"] == []           # the paper: one medoid ego per bin
    assert len(expand(SweepSetup.from_config(load_config()))) == 16


def test_conditions_sweep_tags_and_conditions():
    cfg = load_config(["sweep=conditions"])
    runs = expand(SweepSetup.from_config(cfg))
    ids = [r.run_id for r in runs]
    # 2 bins x 10 conditions x (2 rule + 4 MPC at H_r 5); -7 C warm is the conditions group: untagged
    assert len(ids) == len(set(ids)) == 2 * 10 * 6
    assert "bin7-normal-rule" in ids and "bin7-normal-rule-warm_m7" not in ids
    assert "bin8-eco-mpc-estimated-hr5-cold_m20" in ids and "bin7-eco-rule-warm_p25" in ids
    assert {r.tag for r in runs} == {None, "warm_m20", "warm_p0", "warm_p10", "warm_p25", "cold_m20",
                                     "cold_m7", "cold_p0", "cold_p10", "cold_p25"}
    cold = conditions_for(cfg, "cold_m20")
    assert (cold["t_amb_c"], cold["t_cl0_c"], cold["t_cat0_c"], cold["heating"]) == (-20.0, -20.0, -20.0, True)
    warm = conditions_for(cfg, "warm_p25")
    assert (warm["t_amb_c"], warm["t_cl0_c"], warm["t_cat0_c"], warm["heating"]) == (25.0, 50.0, 250.0, False)
    with pytest.raises(ConfigError, match="not a condition"):
        conditions_for(cfg, "warm_m99")


@pytest.mark.parametrize("rid", ["bin7_q30-eco-mpc-estimated-hr5-cold_m7", "bin10_q90-normal-rule-warm_p25",
                                 "bin7_q12.5-normal-rule"])
def test_run_id_round_trip_with_ego_and_tag(rid):
    assert parse_run_id(rid).run_id == rid


# --- claims and statistics over several egos ----------------------------------------------------

def _summary(fuel: dict[str, float]) -> pd.DataFrame:
    rows = [summary_row(rid, {"fuel_g": f, "fuel_corr_g": f, "engine_on_ratio": 0.9 if "rule" in rid else 0.4,
                              "soc_init": 0.6, "soc_end": 0.6, "t_cl_min_c": 45, "t_cl_max_c": 70,
                              "t_cat_min_c": 260, "violations": [], "solve_ms_median": 5, "solve_ms_p95": 8,
                              "solve_ms_max": 50, "fallbacks": 0, "wall_s": 10})
            for rid, f in fuel.items()]
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


def _two_egos_per_bin():
    """bins 7, 8 with egos q25, q75; B vs A saves 2 and 4 % (bin 7), 1 and 5 % (bin 8)."""
    cfg = load_config(["sweep=bins_all", "sweep.bins=[7,8]", "sweep.ego_energy_quantiles=[0.25,0.75]"])
    fuel = {}
    for trip, sb in (("bin7_q25", 2.0), ("bin7_q75", 4.0), ("bin8_q25", 1.0), ("bin8_q75", 5.0)):
        a = 300.0
        for h in (5, 20):
            fuel |= {f"{trip}-normal-mpc-exact-hr{h}": a * (1 - sb / 100),
                     f"{trip}-normal-mpc-estimated-hr{h}": a * (1 - sb / 200),
                     f"{trip}-eco-mpc-exact-hr{h}": 250.0 * 0.97, f"{trip}-eco-mpc-estimated-hr{h}": 250.0 * 0.96}
        fuel |= {f"{trip}-normal-rule": a, f"{trip}-eco-rule": 250.0}
    return cfg, _summary(fuel)


def test_claims_use_the_mean_over_a_bins_egos_at_the_sweeps_horizons():
    cfg, s = _two_egos_per_bin()
    c = claims_table(s, SweepSetup.from_config(cfg), TOL).set_index("claim")
    assert c.loc["R1", "ours"] == "bin 7: 3.00 % (corrected 3.00 %), bin 8: 3.00 % (corrected 3.00 %)" and c.loc["R1", "verdict"] == "pass"
    assert "H_r=5" in c.loc["R8", "ours"] and "H_r=20" in c.loc["R8", "ours"]
    assert c.loc["R8", "verdict"] in ("pass", "miss")     # evaluated, not "not run"
    assert not (c.verdict == "not run").drop("R13").any(), c.verdict.to_dict()


def test_stats_per_bin_and_overall_against_hand_values():
    cfg, s = _two_egos_per_bin()
    trips = trip_savings(s, StatsSetup.from_config(cfg))
    st = savings_stats(trips, StatsSetup.from_config(cfg).stats).set_index(["saving", "h_r", "scope"])
    r7 = st.loc[("B vs A", 5, "7")]
    # bin 7: savings 2 and 4 %: mean 3, s = sqrt(2), t_{0.975,1} = 12.7062
    assert (r7.n, r7.mean_pct, r7.paper_pct) == (2, pytest.approx(3.0), 2.3)
    assert r7.ci_hi_pct - 3.0 == pytest.approx(12.7062 * math.sqrt(2) / math.sqrt(2), abs=1e-3)
    allb = st.loc[("B vs A", 20, "all")]
    # 2, 4, 1, 5: mean 3, s = sqrt(10/3), t_{0.975,3} = 3.182446
    assert allb.n == 4 and allb.mean_pct == pytest.approx(3.0)
    assert allb.ci_hi_pct - 3.0 == pytest.approx(3.182446 * math.sqrt(10 / 3) / 2, abs=1e-4)
    assert math.isnan(allb.paper_pct)
    ii = st.loc[("II vs I", 0, "all")]                     # rule vs rule: no horizon
    assert ii.mean_pct == pytest.approx(100 * (1 - 250 / 300)) and ii.std_pct == pytest.approx(0.0)
    assert st.loc[("IV vs I", 5, "all")].paper_pct == 11.5


# --- the check must evaluate something ----------------------------------------------------------

def test_check_that_evaluates_nothing_fails():
    cfg, s = _two_egos_per_bin()
    paper_cfg = load_config()                         # looks for bin7-..., the summary has bin7_q25-...
    claims = claims_table(s, SweepSetup.from_config(paper_cfg), TOL)
    assert set(claims.set_index("claim").verdict.drop(TOL["case_free_claims"])) <= {"not run", "info"}
    table, failures = run_checks(claims, s, None, TOL)
    assert any("claims evaluated" in f for f in failures)
    _, failures = run_checks(claims_table(s, SweepSetup.from_config(cfg), TOL), s, None, {**TOL, "known_misses": {
        k: "x" for k in TOL["claims"]}})
    assert failures == []


# --- cold start -----------------------------------------------------------------------------------

def test_floors_bind_only_once_reached():
    cons = Constraints(**load_config()["constraints"])
    cond = Conditions(**dict(load_config()["conditions"], t_cl0_c=-7.0, t_cat0_c=-7.0))
    n = 30
    tcl = np.concatenate([np.linspace(-7, 45, 20), [45, 39, 41, 44, 46, 47, 48, 49, 50, 50]])
    tcat = np.concatenate([np.linspace(-7, 300, 20), [300, 240, 260] + [270] * 7])
    traj = pd.DataFrame({"soc": 0.6, "t_cl_c": tcl, "t_cat_c": tcat})
    v = {x["constraint"]: x for x in violations(traj, cond, cons, 1.0)}
    assert set(v) == {"t_cl_min", "t_cat_min"} and len(traj) == n
    assert v["t_cl_min"]["magnitude"] == pytest.approx(1.0) and v["t_cl_min"]["duration_s"] == 1
    assert v["t_cat_min"]["magnitude"] == pytest.approx(10.0) and v["t_cat_min"]["duration_s"] == 1


def test_conditions_table_per_ambient_and_start():
    from iptm.pipeline.stats import conditions_table

    cfg = load_config(["sweep=conditions", "sweep.bins=[7]",
                       "sweep.conditions=[{t_amb_c:-7.0,start:warm},{t_amb_c:10.0,start:warm},"
                       "{t_amb_c:10.0,start:cold}]"])
    fuel = {}
    for tag, sav in (("", 3.0), ("-warm_p10", 1.0), ("-cold_p10", 6.0)):
        fuel |= {f"bin7-normal-rule{tag}": 200.0, f"bin7-normal-mpc-exact-hr5{tag}": 200.0 * (1 - sav / 100)}
    t = conditions_table(trip_savings(_summary(fuel), StatsSetup.from_config(cfg)), SweepSetup.from_config(cfg))
    b = t[t.saving == "B vs A"].set_index("tag")
    assert list(b.index) == ["cold_p10", "base", "warm_p10"]          # by start, then ambient
    assert b.loc["base", ["t_amb_c", "start"]].tolist() == [-7.0, "warm"]
    assert b.loc["cold_p10", "saving_pct"] == pytest.approx(6.0) and b.loc["warm_p10", "saving_pct"] == pytest.approx(1.0)
    assert (b.h_r == 5).all() and (b.n == 1).all()


def test_grid_convergence_checked_only_on_the_bins_asked():
    """bins_all re-solves the DP on the refined grid for the paper's bins only (4 of its 20 optimum
    trips); null checks every optimum trip, the paper sweep checks all of its own; a sweep cut to
    bin 7 checks bin 7's; a bin that does not exist or a repeated one is refused by name."""
    from iptm.pipeline.workflow import convergence_trips, optimum_trips
    from iptm.run.sweep import sweep_trips
    from iptm.traffic.ego import representative

    def trips(over):
        s = SweepSetup.from_config(load_config(over))
        opt = optimum_trips(s, expand(s), representative(sweep_trips(s)))
        return opt, convergence_trips(s, opt)

    opt, conv = trips(["sweep=bins_all"])
    assert len(opt) == 20
    assert conv == [(f"bin{b}_q50", d) for b in (7, 8) for d in ("eco", "normal")]
    opt, conv = trips(["sweep=bins_all", "sweep.convergence_bins=null"])
    assert conv == opt and len(conv) == 20
    opt, conv = trips([])
    assert conv == opt == [(f"bin{b}", d) for b in (7, 8) for d in ("eco", "normal")]
    _, conv = trips(["sweep=bins_all", "sweep.bins=[7]"])
    assert conv == [("bin7_q50", "eco"), ("bin7_q50", "normal")]
    assert trips(["sweep=bins_all", "sweep.convergence_bins=[]"])[1] == []
    # nothing checked: the table is its header, and the gap table gets no grid error (NaN)
    from io import StringIO

    from iptm.optimum.convergence import convergence_table, grid_errors
    assert grid_errors(pd.read_csv(StringIO(convergence_table([]).to_csv(index=False)))) == {}
    for bad, says in (("[11]", "do not exist"), ("[0]", "numbered from 1"), ("[7,7]", "distinct")):
        with pytest.raises(ConfigError, match=f"convergence_bins.*{says}"):
            load_config(["sweep=bins_all", f"sweep.convergence_bins={bad}"])


def test_optimum_only_on_the_representative_egos_where_asked():
    """bins_all asks for the DP and A-ECMS on each bin's representative (q50) ego only: 10 bins x
    (normal, eco) = 20 trips; `sweep.optimum=all` gives every ego's 100; the paper sweep's single
    ego per bin is its representative either way."""
    from iptm.pipeline.workflow import optimum_trips
    from iptm.run.sweep import sweep_trips
    from iptm.traffic.ego import representative

    def trips(over):
        cfg = load_config(over)
        return optimum_trips(SweepSetup.from_config(cfg), expand(SweepSetup.from_config(cfg)), representative(sweep_trips(SweepSetup.from_config(cfg))))

    rep = trips(["sweep=bins_all"])
    assert len(rep) == 20 and {t for t, _ in rep} == {f"bin{b}_q50" for b in range(1, 11)}
    assert {d for _, d in rep} == {"normal", "eco"}
    assert len(trips(["sweep=bins_all", "sweep.optimum=all"])) == 100
    assert trips([]) == [(f"bin{b}", d) for b in (7, 8) for d in ("eco", "normal")]
    with pytest.raises(ConfigError, match="optimum"):
        load_config(["sweep=bins_all", "sweep.optimum=some"])
