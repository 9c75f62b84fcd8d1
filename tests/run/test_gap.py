"""Gap and spread tables against hand calculations on synthetic summaries."""
import json

import numpy as np
import pandas as pd
import pytest

from iptm.run.gap import cumulative_difference, gap_table, loss_windows, spread_table


def _write(tmp_path, rid, **kw):
    d = tmp_path / rid
    d.mkdir()
    from iptm.run.spec import parse_run_id
    from dataclasses import asdict
    s = {**asdict(parse_run_id(rid)), "soc_end": 0.6, **kw}
    (d / "summary.json").write_text(json.dumps(s))
    return d / "summary.json"


def test_gap_table_by_hand(tmp_path):
    files = [_write(tmp_path, "bin7-normal-dp", fuel_g=80.0, fuel_corr_g=82.0),
             _write(tmp_path, "bin7-normal-rule", fuel_g=100.0, fuel_corr_g=90.2),
             _write(tmp_path, "bin7-normal-mpc-exact-hr5", fuel_g=80.8, fuel_corr_g=82.41)]
    cases = {"A": {"drive": "normal", "controller": "rule", "preview": "none"},
             "B": {"drive": "normal", "controller": "mpc", "preview": "exact"}}
    g = gap_table(files, cases).set_index("run_id")
    assert g.loc["bin7-normal-rule", "gap_pct"] == pytest.approx(25.0)
    assert g.loc["bin7-normal-rule", "gap_corr_pct"] == pytest.approx(10.0)
    assert g.loc["bin7-normal-mpc-exact-hr5", "gap_pct"] == pytest.approx(1.0)
    assert g.loc["bin7-normal-mpc-exact-hr5", "gap_corr_g"] == pytest.approx(0.41)
    assert g.loc["bin7-normal-mpc-exact-hr5", "case"] == "B" and g.loc["bin7-normal-dp", "gap_g"] == 0


def test_gap_table_says_which_window_each_run_met(tmp_path):
    """SOC_end relative to SOC_init against the run's own common window, and the DP's grid error
    as the bound below which a run would beat the optimum."""
    w = {"soc_init": 0.6, "soc_end_window_rel": 0.003}
    files = [_write(tmp_path, "bin8-eco-dp", fuel_g=75.0, fuel_corr_g=75.6, soc_end=0.5982, **w),
             _write(tmp_path, "bin8-eco-rule", fuel_g=90.0, fuel_corr_g=89.0, soc_end=0.6021, **w),
             _write(tmp_path, "bin8-eco-mpc-exact-hr5", fuel_g=74.9, fuel_corr_g=75.7, soc_end=0.5990, **w),
             _write(tmp_path, "bin8-eco-ecms", fuel_g=74.0, fuel_corr_g=75.2, soc_end=0.5985, **w)]
    g = gap_table(files, None, {("bin8", "eco"): 0.1}).set_index("run_id")
    assert g.loc["bin8-eco-rule", "soc_end_rel_pct"] == pytest.approx(100 * (0.6021 / 0.6 - 1))   # +0.35 %
    assert not g.loc["bin8-eco-rule", "in_window"] and g.loc["bin8-eco-dp", "in_window"]
    assert g.loc["bin8-eco-rule", "window_pct"] == pytest.approx(0.3)
    # 74.9 vs 75.0: -0.13 % raw, beyond the 0.1 % grid error; 74.0: -1.3 %
    assert g.loc["bin8-eco-mpc-exact-hr5", "below_dp"] and g.loc["bin8-eco-ecms", "below_dp"]
    assert not g.loc["bin8-eco-rule", "below_dp"]
    g2 = gap_table(files, None, {("bin8", "eco"): 0.2}).set_index("run_id")
    assert not g2.loc["bin8-eco-mpc-exact-hr5", "below_dp"]                  # within a 0.2 % grid error


def test_gap_table_needs_the_dp_of_each_trip(tmp_path):
    with pytest.raises(ValueError, match="no DP optimum"):
        gap_table([_write(tmp_path, "bin8-eco-rule", fuel_g=1.0, fuel_corr_g=1.0)])


def test_spread_table_by_hand(tmp_path):
    base = [_write(tmp_path, "bin7-eco-mpc-exact-hr5", fuel_g=70.0, fuel_corr_g=71.0)]
    var = [_write(tmp_path, "bin7-eco-mpc-exact-hr5-ipoptwarm", fuel_g=70.5, fuel_corr_g=71.2),
           _write(tmp_path, "bin7-eco-mpc-exact-hr5-ipoptcold", fuel_g=69.8, fuel_corr_g=71.6)]
    t = spread_table(base, var, "fatropwarm").iloc[0]
    assert t.n_variants == 3
    assert t.fuel_corr_g_spread_g == pytest.approx(0.6)
    assert t.fuel_corr_g_std_g == pytest.approx(np.std([71.0, 71.2, 71.6], ddof=1))
    assert t.fuel_g_spread_pct == pytest.approx(100 * 0.7 / np.mean([70.0, 70.5, 69.8]))


def test_cumulative_difference_and_loss_windows(vehicle):
    n = 100
    t = np.arange(n, dtype=float)
    dp = pd.DataFrame({"t_s": t, "fuel_gps": np.full(n, 0.2), "soc": np.full(n, 0.6)})
    f = np.full(n, 0.2)
    f[40:50] = 0.5                      # the run burns 3 g more between 40 and 50 s
    run = pd.DataFrame({"t_s": t, "fuel_gps": f, "soc": np.full(n, 0.6)})
    cum = cumulative_difference(vehicle, run, dp, eta_eng=0.35)
    assert cum.diff_g.iloc[-1] == pytest.approx(3.0) and cum.diff_corr_g.iloc[-1] == pytest.approx(3.0)
    (t0, d), *_ = loss_windows(cum, width_s=30)
    assert d == pytest.approx(3.0) and 20 <= t0 <= 41


def test_convergence_table_and_grid_error_by_hand(tmp_path):
    from iptm.optimum.convergence import convergence_table, grid_errors
    stats = {"dp_grid_soc": 201, "dp_grid_t_cl": 16, "dp_grid_t_cat": 23, "dp_controls_max": 43, "dp_solve_cpu_s": 30.0,
             "dp_peak_rss_mb": 300.0}
    d = tmp_path / "bin8-eco-dp"
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({"trip": "bin8", "drive": "eco", "fuel_g": 74.0, "fuel_corr_g": 74.6,
                                                "soc_end": 0.5982, "dp_value0_g": 74.3, "dp_policy_value_g": 74.0,
                                                "dp_refine": 1.0, **stats}))
    (tmp_path / "bin8-eco.json").write_text(json.dumps({"fuel_g": 73.963, "fuel_corr_g": 74.57, "soc_end": 0.5982,
                                                        "dp_value0_g": 74.1, "dp_policy_value_g": 73.963,
                                                        "dp_refine": 1.5, **stats, "dp_grid_soc": 301}))
    t = convergence_table([(d / "summary.json", tmp_path / "bin8-eco.json")])
    ref = t[t.level == "refined"].iloc[0]
    assert ref.dfuel_pct == pytest.approx(100 * (73.963 / 74.0 - 1))          # -0.05 %
    assert ref.value_gap_g == pytest.approx(74.1 - 73.963) and ref.grid == "301x16x23"
    assert t[t.level == "default"].iloc[0].value_gap_g == pytest.approx(0.3)
    assert grid_errors(t) == {("bin8", "eco"): pytest.approx(100 * (1 - 73.963 / 74.0))}
