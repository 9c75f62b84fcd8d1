"""DP optimum: brute-force enumeration, the grid, the plant coupling check, DP <= controllers."""
import itertools

import numpy as np
import pytest

from iptm.config import load_config, validate_group
from iptm.optimum.config import Axis
from iptm.optimum.dp import DPPolicy, DPProblem, axis_grid, control_grid, interp3, unique_rows
from iptm.sim import PlantSetup
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import advance, engine_outputs, resolve_arrays, simulate
from iptm.run.setup import run_setup
from iptm.run.execute import execute_run
from iptm.run.spec import RunSpec, parse_run_id


def _setup(overrides=()):
    cfg = load_config(list(overrides))
    return cfg, PlantSetup.from_config(cfg), validate_group("dp", cfg["dp"])


def test_axis_grid_nodes_and_growth():
    g = axis_grid(40.0, Axis(step=1.0, growth=1.15, max=100.0), nodes=(50.0, 60.0, 88.0, 90.0))
    assert g[0] == 40.0 and g[-1] == 100.0 and np.all(np.diff(g) > 0)
    for x in (50.0, 60.0, 88.0, 90.0):
        assert np.any(np.isclose(g, x, atol=0, rtol=0))
    assert g[1] - g[0] == pytest.approx(1.0)
    u = axis_grid(0.4, Axis(step=0.002, growth=1.0, max=0.8))
    assert len(u) == 201 and np.allclose(np.diff(u), 0.002)


def test_unique_rows_is_numpys_unique_of_the_rows():
    rng = np.random.default_rng(7)
    pairs = np.stack([rng.choice([0.0, 500.0, 1250.5, 3e4], 400), rng.choice([0.0, 1.0], 400)], axis=1)
    pairs[::7] = (0.0, 0.0)
    u, inv = unique_rows(pairs)
    u_np, inv_np = np.unique(pairs, axis=0, return_inverse=True)
    assert np.array_equal(u, u_np) and np.array_equal(inv, inv_np.ravel())
    assert np.array_equal(u[inv], pairs)


def test_interp3_is_exact_for_multilinear_functions():
    rng = np.random.default_rng(1)
    grids = (np.sort(rng.uniform(0, 1, 7)), np.sort(rng.uniform(0, 5, 5)), np.sort(rng.uniform(-3, 3, 6)))
    S, C, T = np.meshgrid(*grids, indexing="ij")
    f = lambda s, c, t: 2 + 3 * s - c + 0.5 * t + 0.7 * s * c - 0.2 * c * t + 0.1 * s * c * t
    q = [rng.uniform(g[0], g[-1], 50) for g in grids]
    assert np.allclose(interp3(f(S, C, T), grids, *q), f(*q), atol=1e-12)


def _tiny():
    """6 steps of UDDS from 25 s, a small state box and coarse controls: every control sequence
    can be enumerated, the grid is fine. The terminal window is the paper's +-1 %: one that binds
    puts kinks between the SOC nodes of V_k, which linear interpolation cannot reproduce."""
    ov = ["constraints.soc_min=0.59", "constraints.soc_max=0.61", "dp.soc_step=0.0001",
          "constraints.soc_end_rel_tol=0.01",
          "dp.t_cl.step=0.1", "dp.t_cl.growth=1.0", "dp.t_cl.max=52", "dp.t_cat.step=0.5",
          "dp.t_cat.growth=1.0", "dp.t_cat.max=275", "dp.p_eng_step_w=12000", "dp.p_eng_growth=1.0",
          "dp.dtype=float64"]
    cfg, s, d = _setup(ov)
    v = load_cycle("udds").v_mps.to_numpy()[25:32]
    return s, d, v


def test_dp_equals_brute_force_enumeration():
    s, d, v = _tiny()
    pb = DPProblem(s.vehicle, s.conditions, s.constraints, s.plant, d, v)
    sol = pb.solve()
    p, c, cond = s.vehicle, s.constraints, s.conditions
    grids = [control_grid(d, p, float(dem + pb.p_aux)) for dem in pb.demand]
    seqs = np.array(list(itertools.product(*[range(len(g[0])) for g in grids])))
    assert len(seqs) > 1000
    soc = np.full(len(seqs), cond.soc0)
    tcl = np.full(len(seqs), cond.t_cl0_c)
    tcat = np.full(len(seqs), cond.t_cat0_c)
    cost = np.zeros(len(seqs))
    fuel_sum = np.zeros(len(seqs))
    pen = d.penalties
    for k, (pe, on) in enumerate(grids):
        r = resolve_arrays(p, s.plant, pe[seqs[:, k]], on[seqs[:, k]], pb.demand[k], pb.p_aux, soc)
        om, tau, fuel = engine_outputs(p, r["p_eng_w"], r["engine_on"], tcl)
        (soc, tcl, tcat), _ = advance(p, s.plant, soc, tcl, tcat, r["p_eng_w"], r["p_bat_w"], r["engine_on"],
                                      fuel, om, tau, v[k], cond.t_amb_c, cond.heating)
        cost += fuel * s.plant.dt_s
        fuel_sum += fuel * s.plant.dt_s
        cost += pen.soc_g * (np.maximum(c.soc_min - soc, 0) + np.maximum(soc - c.soc_max, 0))
        cost += pen.t_cl_g_per_c * (np.maximum(c.t_cl_min_c - tcl, 0) + np.maximum(tcl - c.t_cl_max_c, 0))
        cost += pen.t_cat_g_per_c * np.maximum(c.t_cat_min_c - tcat, 0)
    lo, hi = pb.soc_end
    cost += pen.soc_end_g * (np.maximum(lo - soc, 0) + np.maximum(soc - hi, 0))
    best = int(np.argmin(cost))
    # the DP's value at x0 and its policy on the plant both equal the enumeration's optimum
    assert sol.value0_g == pytest.approx(cost[best], abs=2e-3)
    res = simulate(p, v, cond, c, DPPolicy(pb, sol), s.plant)
    traj = res.trajectory.iloc[:-1]
    chosen = [int(np.flatnonzero((np.isclose(g[0], pe)) & (g[1] == on))[0])
              for g, pe, on in zip(grids, traj.p_eng_w, traj.engine_on)]
    assert chosen == list(seqs[best])
    assert res.summary["fuel_g"] == pytest.approx(float(fuel_sum[best]), abs=1e-9)


def test_coupling_check_detects_the_plants_structure():
    cfg, s, d = _setup(["dp.refine=0.3"])
    v = load_cycle("udds").v_mps.to_numpy()[:40]
    pb = DPProblem(s.vehicle, s.conditions, s.constraints, s.plant, d, v)
    assert pb._split  # today's plant: SOC and the temperatures decouple
    # the split transitions equal the joint plant step at every grid state of a busy step
    k = int(np.argmax(pb.demand))
    S, C, T = pb.grids
    _, _, fuel, sn, cn, tn = pb.joint(k, S[:, None, None, None], C[None, None, :, None], T[None, None, None, :])
    _, _, sn2, uniq, inv = pb.soc_transitions(k, S)
    fuel2, cn2, tn2 = pb.thermal_transitions(k, uniq, C, T)
    full = (len(S), sn2.shape[1], len(C), len(T))
    for x, y in ((fuel, fuel2[inv]), (sn, np.broadcast_to(sn2[:, :, None, None], full)), (cn, cn2[inv]), (tn, tn2[inv])):
        assert np.array_equal(np.broadcast_to(x, full), y)


@pytest.mark.parametrize("t_cat0,kind", [(250.0, "linear"), (200.0, "linear"), (250.0, "pchip")])
def test_split_backward_step_equals_the_joint_one(t_cat0, kind):
    """The sparse (SOC rows, then temperature) operators of the split backward step give the same
    Q-minimum as the joint path's pointwise interpolation of every (state, control); lit from the
    start (one value layer) and not yet (two), linear and monotone-cubic in T_cl."""
    cfg, s, d = _setup(["dp.refine=0.4", "dp.dtype=float64", f"conditions.t_cat0_c={t_cat0}",
                        f"dp.interpolation.t_cl={kind}"])
    v = load_cycle("udds").v_mps.to_numpy()[:60]
    pb = DPProblem(s.vehicle, s.conditions, s.constraints, s.plant, d, v)
    rng = np.random.default_rng(3)
    S, C, T = pb.grids
    layers = 1 if pb.latched0 else 2
    v_next = rng.uniform(0, 5, (layers, len(S), len(C), len(T)))
    v_next += 40 * (S[None, :, None, None] - 0.6) ** 2 + 0.02 * (60 - np.minimum(C, 60))[None, None, :, None]
    for k in (5, int(np.argmax(pb.demand))):     # an ordinary step and the step of highest demand
        a = pb._backward_step(k, v_next)
        b = pb._backward_step_joint(k, v_next)
        assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-9)


@pytest.fixture(scope="module")
def udds_runs(tmp_path_factory):
    """DP, rule-based, A-ECMS and the MPC with exact preview on the first 300 s of UDDS (paper
    conditions), each through the pipeline's run entry point: controller -> the run's output."""
    cfg = load_config()
    tr = load_cycle("udds").iloc[:301].reset_index(drop=True)
    out = tmp_path_factory.mktemp("runs")
    specs = [RunSpec("udds", "normal", "dp"), RunSpec("udds", "normal", "rule"),
             RunSpec("udds", "normal", "ecms"), RunSpec("udds", "normal", "mpc", "exact", 5)]
    return {sp.controller: execute_run(run_setup(sp, cfg), tr, out_dir=out / sp.run_id) for sp in specs}


# the optimum's change between the last two grid refinements (benchmarks/dp_optimum.py, README)
GRID_TOL = 0.003


def test_dp_is_feasible_and_below_every_controller(udds_runs):
    dp = udds_runs["dp"].summary
    assert dp["violations"] == []
    tol = 0.01 * dp["soc_init"]
    for name, out in udds_runs.items():
        r = out.summary
        if name == "dp":
            continue
        if abs(r["soc_end"] - r["soc_init"]) <= tol and not r["violations"]:
            assert dp["fuel_g"] <= r["fuel_g"] * (1 + GRID_TOL), name   # same constraints: raw fuel
        assert dp["fuel_corr_g"] <= r["fuel_corr_g"] * (1 + GRID_TOL), name



def test_policy_value_is_the_plant_cost_of_the_driven_trajectory(udds_runs):
    """The policy's value (summed by the policy while the plant runs it) equals the fuel of the
    trajectory plus the penalties of its states, recomputed here from the trajectory alone."""
    cfg = load_config()
    pen, c = cfg["dp"]["penalties"], cfg["constraints"]
    r = udds_runs["dp"]
    t = r.trajectory
    soc, tcl, tcat = (t[x].to_numpy()[1:] for x in ("soc", "t_cl_c", "t_cat_c"))
    lo, hi = 0.6 - cfg["dp"]["soc_band"], 0.6 + cfg["dp"]["soc_band"]
    cost = t.fuel_gps.sum() + np.sum(pen["soc_g"] * (np.maximum(max(lo, c["soc_min"]) - soc, 0) + np.maximum(soc - min(hi, c["soc_max"]), 0)))
    cost += np.sum(pen["t_cl_g_per_c"] * (np.maximum(c["t_cl_min_c"] - tcl, 0) + np.maximum(tcl - c["t_cl_max_c"], 0)))
    cost += np.sum(pen["t_cat_g_per_c"] * np.maximum(c["t_cat_min_c"] - tcat, 0))
    tol = c["soc_end_rel_tol"] * 0.6
    cost += pen["soc_end_g"] * max(0.6 - tol - soc[-1], soc[-1] - 0.6 - tol, 0)
    assert r.summary["dp_policy_value_g"] == pytest.approx(cost, rel=1e-9)
    assert r.summary["dp_value_gap_g"] == pytest.approx(r.summary["dp_value0_g"] - cost, rel=1e-9)


def test_same_trip_same_value_functions_and_policy():
    """Determinism: two solves of one trip give bitwise the same value functions and policy run."""
    cfg, s, d = _setup(["dp.refine=0.4"])
    v = load_cycle("udds").v_mps.to_numpy()[:60]
    runs = []
    for _ in range(2):
        pb = DPProblem(s.vehicle, s.conditions, s.constraints, s.plant, d, v)
        sol = pb.solve()
        res = simulate(s.vehicle, v, s.conditions, s.constraints, DPPolicy(pb, sol), s.plant)
        runs.append((sol, res.summary))
    (a, ra), (b, rb) = runs
    assert all(np.array_equal(x, y) for x, y in zip(a.values, b.values))
    assert ra["fuel_g"] == rb["fuel_g"] and a.stats["dp_policy_value_g"] == b.stats["dp_policy_value_g"]


def test_dp_run_summary_reports_the_grid(udds_runs):
    dp = udds_runs["dp"].summary
    # conf/dp: SOC step 0.001 over SOC_0 +- 0.1 (soc_band), the catalyst lit from the start
    assert dp["dp_grid_soc"] == 201 and (dp["dp_soc_grid_min"], dp["dp_soc_grid_max"]) == pytest.approx((0.5, 0.7))
    assert dp["dp_layers"] == 1 and dp["dp_solve_cpu_s"] > 0


@pytest.mark.parametrize("rid", ["bin7-normal-dp", "bin8-eco-ecms", "bin3e2-eco-dp-cold"])
def test_dp_and_ecms_run_ids_round_trip(rid):
    spec = parse_run_id(rid)
    assert spec.run_id == rid and spec.controller in ("dp", "ecms") and spec.preview is None
    with pytest.raises(ValueError):
        RunSpec("bin7", "normal", "dp", "exact", 5)
