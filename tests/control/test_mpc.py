"""Closed-loop MPC on short UDDS pieces (the ego trips come from the traffic stage; the cycle is a
stand-in with the same plant). Each run is a few hundred seconds at most."""
import numpy as np
import pytest
import yaml

from iptm.config import load_config
from iptm.forecast.preview import smoothed_forecast
from iptm.run.setup import run_setup
from iptm.run.execute import execute_run
from iptm.run.spec import RunSpec, parse_run_id, run_id
from iptm.sim.cycles import load_cycle

RULE = RunSpec("udds", "normal", "rule")
MPC5 = RunSpec("udds", "normal", "mpc", "exact", 5)


def _trace(n):
    return load_cycle("udds").iloc[:n + 1].reset_index(drop=True)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """Rule-based baseline and MPC with exact full preview on the first 240 s of UDDS."""
    cfg = load_config()
    tr = _trace(240)
    out = tmp_path_factory.mktemp("runs")
    rule = execute_run(run_setup(RULE, cfg), tr, out_dir=out / "rule")
    mpc = execute_run(run_setup(MPC5, cfg), tr, out_dir=out / "mpc")
    return cfg, rule, mpc, out


def test_mpc_exact_preview_uses_no_more_corrected_fuel_than_baseline(pair):
    _, rule, mpc, _ = pair
    assert mpc.summary["fuel_corr_g"] <= rule.summary["fuel_corr_g"]
    assert mpc.summary["fallbacks"] <= 0.05 * 240   # failed solves are rare and counted


def test_constraints_hold_on_the_plant_within_margins(pair):
    cfg, _, mpc, _ = pair
    c = cfg["constraints"]
    tr = mpc.trajectory
    assert tr["soc"].min() >= c["soc_min"] - c["margin_soc"]
    assert tr["soc"].max() <= c["soc_max"] + c["margin_soc"]
    assert tr["t_cl_c"].min() >= c["t_cl_min_c"] - c["margin_t_c"]
    assert tr["t_cl_c"].max() <= c["t_cl_max_c"] + c["margin_t_c"]
    assert tr["t_cat_c"].min() >= c["t_cat_min_c"] - c["margin_t_c"]   # starts at light-off
    for v in mpc.summary["violations"]:
        assert v["constraint"] != "soc_end"
        limit = c["margin_soc"] if v["constraint"].startswith("soc") else c["margin_t_c"]
        assert v["magnitude"] <= limit, v


def test_terminal_soc_within_the_common_window(pair):
    """The MPC aims inside constraints.soc_end_rel_tol by its back-off and ends inside it."""
    cfg, _, mpc, _ = pair
    s = mpc.summary
    assert abs(s["soc_end"] - s["soc_init"]) <= cfg["constraints"]["soc_end_rel_tol"] * s["soc_init"] + 1e-9
    assert s["soc_end_window_rel"] == cfg["constraints"]["soc_end_rel_tol"]


def test_run_outputs(pair):
    _, _, mpc, out = pair
    d = out / "mpc"
    import json
    import pandas as pd
    summ = json.loads((d / "summary.json").read_text())
    for key in ("fuel_g", "fuel_corr_g", "solve_ms_median", "solve_ms_p95", "solve_ms_max",
                "fallbacks", "wall_s", "engine_on_ratio", "violations"):
        assert key in summ, key
    assert summ["solve_ms_median"] <= summ["solve_ms_p95"] <= summ["solve_ms_max"]
    tr = pd.read_parquet(d / "trajectory.parquet")
    assert {"solve_ms", "solver_status", "mpc_iter"} <= set(tr.columns)
    assert tr["solve_ms"].iloc[:-1].notna().all() and len(tr) == 241
    # every step's applied battery power closes the bus balance the plant reports
    assert np.allclose(tr["p_bat_w"], tr["p_trac_w"] - tr["p_eng_w"] + 680.0 * (tr.index < 240), atol=1e-6)
    conf = yaml.safe_load((d / "config.yaml").read_text())
    assert conf["run"]["run_id"] == "udds-normal-mpc-exact-hr5" and conf["mpc"]["h_r"] == 5


def test_infeasible_catalyst_floor_is_recorded_not_raised():
    """A T_cat floor far above what the engine can hold (Eq. 6 settles near 900 C at 30 kW and below):
    the run completes, the violation is in the summary and the solves are counted infeasible."""
    cfg = load_config(["constraints.t_cat_min_c=1100", "conditions.t_cat0_c=1100"])
    r = execute_run(run_setup(MPC5, cfg), _trace(40))
    names = [v["constraint"] for v in r.summary["violations"]]
    assert "t_cat_min" in names
    assert r.summary["infeasible_solves"] > 0


def test_solver_failures_fall_back_and_are_counted():
    cfg = load_config(["mpc.solver_options.fatrop.max_iter=1", "mpc.solver_options.ipopt.max_iter=1",
                       "mpc.fallback.retries=[]"])
    r = execute_run(run_setup(MPC5, cfg), _trace(30))
    st = r.trajectory["solver_status"].iloc[:-1]
    failed = (r.trajectory["mpc_fallback"].iloc[:-1] != "none").sum()
    assert r.summary["fallbacks"] == failed > 0
    assert sum(r.summary["fallback_kinds"].values()) == failed
    assert len(st) == 30


def test_a_failed_warm_solve_is_retried_from_its_last_iterate():
    """Warm solves cut at 3 iterations fail; the retry from the failed solve's last iterate (a few
    more iterations at a relaxed tolerance) rescues them: no fallback, each retry counted, and a
    retried step's iterations and time are the sum of its solves. The departure (cold) solve keeps
    a budget of 20 x 3 = 60 iterations (cold_iter_factor scales the cut max_iter) and needs no
    retry."""
    ov = ["mpc.solver_options.fatrop.max_iter=3", "mpc.cold_iter_factor=20",
          "mpc.fallback.retries=[{start: last, max_iter: 60, tol: 1e-3}]", "mpc.compile.mode=off"]
    r = execute_run(run_setup(MPC5, load_config(ov)), _trace(30))
    t = r.trajectory.iloc[:-1]
    retried = t.mpc_retry > 0
    assert retried.sum() > 0 and r.summary["retries"] == retried.sum() == r.summary["retry_kinds"]["retry0"]
    assert r.summary["fallbacks"] == 0
    assert (t.mpc_iter[retried] > 3).all()              # 3 warm iterations + the retry's
    # without the retry the same failures fall back
    cfg0 = load_config([*ov[:2], "mpc.fallback.retries=[]", "mpc.compile.mode=off"])
    r0 = execute_run(run_setup(MPC5, cfg0), _trace(30))
    assert r0.summary["fallbacks"] > 0
    assert r.summary["mpc_departure_retries"] == 0 and r.summary["mpc_departure_iters"] <= 60


def test_a_failed_departure_solve_is_retried_so_that_step_0_has_a_plan():
    """A departure solve cut at 3 iterations (cold_iter_factor 1) fails; its retry from the last
    iterate, still parked, gives step 0 a plan to warm-start from: step 0 is not a fallback, and the
    departure's iterations are the sum of both solves. Without the retry the departure leaves no
    plan, and step 0 (a cold solve at the same 3-iteration budget, no retry) falls back."""
    ov = ["mpc.solver_options.fatrop.max_iter=3", "mpc.cold_iter_factor=1", "mpc.compile.mode=off"]
    r = execute_run(run_setup(MPC5, load_config(
        [*ov, "mpc.fallback.retries=[{start: last, max_iter: 60, tol: 1e-3}]"])), _trace(10))
    s = r.summary
    assert s["mpc_departure_retries"] == 1 and 3 < s["mpc_departure_iters"] <= 63
    assert r.trajectory["mpc_fallback"].iloc[0] == "none"
    r0 = execute_run(run_setup(MPC5, load_config([*ov, "mpc.fallback.retries=[]"])), _trace(10))
    assert r0.summary["mpc_departure_retries"] == 0 and r0.summary["mpc_departure_iters"] == 3
    assert r0.trajectory["mpc_fallback"].iloc[0] != "none"


def _warm_cold(vehicle, steps, overrides=()):
    """Solve the NLP of each step k of a 120 s UDDS closed loop from the shifted previous
    solution (warm) and from the cold rule-based rollout: [(obj_w, obj_c, it_w, it_c, w_w, w_c)]."""
    from iptm.config import validate_group
    from iptm.control.mpc import MPCController
    from iptm.forecast.preview import PreviewBuilder
    from iptm.sim.plant import simulate

    cfg = load_config(list(overrides))
    tr = _trace(120)
    g = {k: validate_group(k, cfg[k]) for k in ("conditions", "constraints", "plant", "baseline", "mpc")}
    pb = PreviewBuilder(vehicle, tr, g["mpc"].h_r, g["mpc"].preview_dt2_s, 680.0, "exact")
    mk = lambda: MPCController(vehicle, g["conditions"], g["constraints"], g["plant"], g["mpc"], pb, g["baseline"])
    ctl = mk()
    states = []

    class Recorder:
        def command(self, k, st):
            states.append(st)
            return ctl.command(k, st)

    simulate(vehicle, tr["v_mps"].to_numpy(), g["conditions"], g["constraints"], Recorder(), g["plant"])
    out = []
    for k in steps:
        c2 = mk()
        for j in range(k):           # the same warm-start history up to step k
            c2.command(j, states[j])
        *_, rw, ww, _, ok_w, it_w, _ = c2.solve(k, states[k], warm=True)
        *_, rc, wc, _, ok_c, it_c, _ = c2.solve(k, states[k], warm=False)
        assert ok_w and ok_c
        out.append((float(rw["f"]), float(rc["f"]), it_w, it_c, ww, wc))
    return out


def test_warm_start_changes_time_not_solution(vehicle):
    """Same NLP, warm vs cold start, at t = 30, 60 and 90 s of UDDS: both solve; fewer iterations
    warm in total; both reach the same optimum (within 1 % of the plan's fuel) at least once. The
    first battery power is not compared: the optimum is flat in when the battery is charged (at
    t = 90 s two plans within 1 % of each other start at -3.4 and +7.4 kW). The NLP is non-convex
    (engine on/off indicator), so at other steps either start may end in the better local optimum
    (measured with the merged issue-10 plant and issue-14 defaults: warm above cold by 6.6 % at
    t = 60 s; issue 5 defaults: cold 8 % above warm at t = 30 s): no ordering is asserted there."""
    res = _warm_cold(vehicle, (30, 60, 90))
    assert sum(fw == pytest.approx(fc, rel=1e-2) for fw, fc, *_ in res) >= 1
    assert sum(r[2] for r in res) < sum(r[3] for r in res)


def test_run_id_roundtrip_and_errors():
    assert run_id("bin7", "eco", "mpc", "estimated", 5) == "bin7-eco-mpc-estimated-hr5"
    assert run_id("bin8", "normal", "rule") == "bin8-normal-rule"
    for rid in ("bin7-eco-mpc-estimated-hr5", "bin8-normal-rule", "udds-normal-mpc-exact-hr20-cold"):
        assert parse_run_id(rid).run_id == rid
    with pytest.raises(ValueError, match="preview='psychic'"):
        RunSpec("bin7", "eco", "mpc", "psychic", 5)
    with pytest.raises(ValueError, match="takes no preview"):
        RunSpec("bin7", "eco", "rule", "exact", 5)
    with pytest.raises(ValueError, match="drive=.sporty."):
        parse_run_id("bin7-sporty-rule")


def test_eco_estimated_run_with_plans_is_charge_sustaining():
    """Eco drive (short range from eco plans) with the estimated long range: the run completes,
    ends inside the +-1 % SOC window and respects the state limits within the margins."""
    import pandas as pd
    tr = _trace(150)
    v = tr["v_mps"].to_numpy()
    rows = [{"t_s": float(t), "k": k, "v_mps": 0.97 * v[min(t + k, len(v) - 1)]}
            for t in range(len(v)) for k in range(21)]
    cfg = load_config()
    spec = RunSpec("udds", "eco", "mpc", "estimated", 5)
    r = execute_run(run_setup(spec, cfg), tr,
                    forecast=smoothed_forecast(tr, 30), eco_plans=pd.DataFrame(rows))
    s, c = r.summary, cfg["constraints"]
    assert abs(s["soc_end"] - s["soc_init"]) <= 0.01 * s["soc_init"] + 1e-9
    assert s["soc_min"] >= c["soc_min"] - c["margin_soc"] and s["t_cl_min_c"] >= c["t_cl_min_c"] - c["margin_t_c"]
    assert s["t_cat_min_c"] >= c["t_cat_min_c"] - c["margin_t_c"]
    assert r.run_id == "udds-eco-mpc-estimated-hr5"


def test_same_inputs_same_run():
    tr = _trace(40)
    cfg = load_config()
    a = execute_run(run_setup(MPC5, cfg), tr)
    b = execute_run(run_setup(MPC5, cfg), tr)
    cols = ["p_eng_w", "p_bat_w", "engine_on", "soc", "t_cl_c", "t_cat_c", "mpc_iter", "solver_status"]
    assert a.trajectory[cols].equals(b.trajectory[cols])
