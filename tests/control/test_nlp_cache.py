"""Issue 14: compiled vs interpreted NLP, the structure-hash cache, the graded long grid, the
departure solve, and the benchmark's fuel-gap computation. The compiles here are of a tiny NLP
(5 stages, -O0: a few seconds)."""
import logging

import numpy as np
import pandas as pd
import pytest

from iptm.config import load_config, validate_group
from iptm.control import nlp_cache
from iptm.control.gap import fuel_gap_pct, trajectory_gap_pct
from iptm.control.mpc import MPCController
from iptm.control.mpc_config import LongGrid
from iptm.forecast.preview import PreviewBuilder
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import PlantState

TINY = ["mpc.h_r=2", "mpc.min_long_stages=3", "mpc.capacities=ladder", "mpc.capacity_margin=0",
        "mpc.long_grid.kind=uniform", "mpc.compile.mode=cached", "mpc.compile.flags=[-O0]",
        "mpc.compile.interpreted=mapped"]


def _controller(overrides, n_s=30):
    tr = load_cycle("udds").iloc[:n_s + 1].reset_index(drop=True)
    cfg = load_config(overrides)
    g = {k: validate_group(k, cfg[k]) for k in ("vehicle", "conditions", "constraints", "plant", "baseline", "mpc")}
    pb = PreviewBuilder(g["vehicle"], tr, g["mpc"].h_r, g["mpc"].preview_dt2_s, 680.0, "exact")
    return MPCController(g["vehicle"], g["conditions"], g["constraints"], g["plant"], g["mpc"], pb, g["baseline"]), tr


def _state(tr, k=5, soc=0.6, t_cl=55.0, t_cat=300.0):
    return PlantState(k, float(k), 0.0, float(tr.v_mps[k]), soc, t_cl, t_cat, False, 3000.0, 680.0, -7.0)


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """A tiny MPC: its interpreted solution, then its NLP compiled into a fresh cache."""
    cache = tmp_path_factory.mktemp("nlp_cache")
    ov = [*TINY, f"mpc.compile.cache_dir={cache}"]
    ctl, tr = _controller(ov)
    assert not any(n.compiled for n in ctl.nlps.values())
    st = _state(tr)
    *_, r_int, w_int, _, ok_int, it_int, _ = ctl.solve(5, st, warm=False)
    sec = ctl.compile_missing()
    assert sec > 0 and all(n.compiled for n in ctl.nlps.values())
    *_, r_cmp, w_cmp, _, ok_cmp, it_cmp, _ = ctl.solve(5, st, warm=False)
    exp, _ = _controller([*TINY, "mpc.compile.mode=off", "mpc.compile.interpreted=expanded"])
    *_, r_exp, w_exp, _, ok_exp, it_exp, _ = exp.solve(5, st, warm=False)
    assert ok_int and ok_cmp and ok_exp
    return {"cache": cache, "ov": ov, "tr": tr, "int": (r_int, w_int, it_int), "cmp": (r_cmp, w_cmp, it_cmp),
            "exp": (r_exp, w_exp, it_exp),
            "keys": {c: n.key for c, n in ctl.nlps.items()}}


def test_compiled_and_interpreted_nlp_give_the_same_solution(compiled):
    """Interpreted "mapped" (default) runs the compiled code's own operations: the same iterates,
    so the same solution to rounding; "expanded" (SX, another operation order) agrees to the solver
    tolerance (tol 1e-4 on the objective in g)."""
    (r_i, w_i, it_i), (r_c, w_c, it_c), (r_e, w_e, _) = compiled["int"], compiled["cmp"], compiled["exp"]
    assert float(r_c["f"]) == pytest.approx(float(r_i["f"]), rel=1e-12, abs=1e-12)
    assert np.max(np.abs(w_c - w_i)) < 1e-10 and it_c == it_i
    assert float(r_e["f"]) == pytest.approx(float(r_c["f"]), abs=1e-3)
    assert np.max(np.abs(w_e - w_c)) < 1e-2           # decision units: SOC, 10 C, 100 C, kW


def test_same_structure_hits_the_cache(compiled):
    ctl, _ = _controller(compiled["ov"])                    # a fresh controller, same structure
    assert all(n.compiled for n in ctl.nlps.values())
    assert {c: n.key for c, n in ctl.nlps.items()} == compiled["keys"]


@pytest.mark.parametrize("change", ["conditions.t_amb_c=-6.5", "mpc.penalties.soc_g=20001",
                                    "mpc.h_r=3", "mpc.smoothing.engine_on_w=1501"])
def test_stale_cache_entry_is_never_used(compiled, change, caplog):
    """A structure change (a model constant, a penalty, the horizon, a smoothing width) gives another
    key: the cached library of the old structure is not loaded, the run is interpreted and says so."""
    with caplog.at_level(logging.WARNING, logger="iptm.control.mpc_nlp"):
        ctl, _ = _controller([*compiled["ov"], change])
    assert not any(n.compiled for n in ctl.nlps.values())
    assert not {n.key for n in ctl.nlps.values()} & set(compiled["keys"].values())
    assert "NLP cache miss" in caplog.text


def test_lookup_rejects_a_library_whose_description_names_another_key(tmp_path):
    key = "a" * 40
    (tmp_path / f"{key}.so").write_bytes(b"\x7fELF")
    (tmp_path / f"{key}.json").write_text('{"key": "' + "b" * 40 + '"}')
    assert nlp_cache.lookup(tmp_path, key) is None
    (tmp_path / f"{key}.json").write_text('{"key": "' + key + '"}')
    assert nlp_cache.lookup(tmp_path, key) == tmp_path / f"{key}.so"
    assert nlp_cache.lookup(tmp_path, "c" * 40) is None


def test_graded_durations_by_hand():
    g = LongGrid(kind="graded", first_s=1, growth=2.0, max_s=8)
    assert g.durations(30) == [1, 2, 4, 8, 8, 7]
    assert g.durations(2) == [1, 1]
    g2 = LongGrid(kind="graded", first_s=2, growth=1.5, max_s=5)
    assert g2.durations(20) == [2, 3, 4, 5, 5, 1]      # round(2 * 1.5^i) = 2, 3, 4.5 -> 4, 6.75 -> cap 5
    with pytest.raises(ValueError, match="max_s"):
        LongGrid(kind="graded", first_s=5, growth=1.5, max_s=2)


def test_graded_stages_preserve_the_previewed_energy():
    """The graded stages of the MPC carry the 1 s preview's traction energy and distance, stage by
    stage (sums recomputed here from the 1 s demand of the trace)."""
    ov = ["mpc.long_grid.kind=graded", "mpc.long_grid.anchor=now", "mpc.long_grid.far_after_s=null",
          "mpc.long_grid.first_s=1", "mpc.long_grid.growth=1.5",
          "mpc.long_grid.max_s=12", "mpc.compile.mode=off"]
    ctl, tr = _controller(ov, n_s=120)
    pv = ctl.preview.at(10)
    nlp, sp = ctl._stages(pv)
    h = ctl.cfg.h_r
    v = tr.v_mps.to_numpy()
    p1 = ctl.preview.bus_demand_w(v[10:])                  # 1 s demand from t = 10 s to the end
    d = ctl.cfg.long_grid.durations(len(p1) - h)
    used = sp[:, 0] > 0
    assert np.allclose(sp[used, 0], [1.0] * h + d)
    assert np.isclose(np.sum(sp[:, 0] * sp[:, 1]) * 1e3, np.sum(p1))
    e = np.cumsum([0] + [1] * h + d)
    for j in range(len(d)):                                 # each long stage
        seg = p1[e[h + j]:e[h + j + 1]]
        assert sp[h + j, 1] * 1e3 == pytest.approx(seg.mean(), rel=1e-9, abs=1e-6)


def test_departure_solve_is_not_an_on_road_step():
    from iptm.run.setup import run_setup
    from iptm.run.execute import execute_run
    from iptm.run.spec import RunSpec
    spec = RunSpec("udds", "normal", "mpc", "exact", 5)
    tr = load_cycle("udds").iloc[:31].reset_index(drop=True)
    cfg = load_config(["mpc.departure_solve=true", "mpc.compile.mode=off", "mpc.long_grid.kind=uniform"])
    r = execute_run(run_setup(spec, cfg), tr)
    s = r.summary
    assert s["mpc_departure_ms"] > 0 and s["mpc_departure_iters"] > 0
    it = r.trajectory["mpc_iter"].iloc[:-1]
    assert len(it) == 30 and it.notna().all()
    # the departure solve is the cold step-0 problem solved before departure: without it, step 0
    # is that same cold solve (same iterations), and there is no departure record
    cfg0 = load_config(["mpc.departure_solve=false", "mpc.compile.mode=off", "mpc.long_grid.kind=uniform"])
    r0 = execute_run(run_setup(spec, cfg0), tr)
    assert r0.summary.get("mpc_departure_iters") is None
    assert r0.trajectory["mpc_iter"].iloc[0] == s["mpc_departure_iters"]


def _traj(fuel_gps, soc, p_eng_w):
    n = len(soc)
    return pd.DataFrame({"fuel_gps": fuel_gps, "soc": soc, "p_eng_w": p_eng_w, "t_s": np.arange(n, dtype=float)})


def test_gap_against_a_hand_made_optimum(vehicle):
    """Optimum: 100 s at 0.5 g/s making 15 kW, SOC unchanged -> 50 g. Run: 100 s at 0.52 g/s
    making 15 kW, SOC 0.60 -> 0.59. SOC correction by hand: E = C * integral of U_oc over
    [0.59, 0.60] (table linear there: trapezoid exact), m_eq = E / (LHV eta eta_path)."""
    n = 101
    opt = _traj(np.r_[np.full(n - 1, 0.5), 0.0], np.full(n, 0.6), np.r_[np.full(n - 1, 15e3), 0.0])
    run = _traj(np.r_[np.full(n - 1, 0.52), 0.0], np.linspace(0.6, 0.59, n), np.r_[np.full(n - 1, 15e3), 0.0])
    b, lhv = vehicle.battery, vehicle.engine.lhv_j_per_kg
    u = lambda s: float(np.interp(s, b.soc_grid, b.u_oc_v))
    grid = np.asarray(b.soc_grid)
    assert not np.any((grid > 0.59) & (grid < 0.60))          # U_oc linear on [0.59, 0.60]
    e_bat = b.capacity_c * 0.5 * (u(0.59) + u(0.60)) * 0.01
    eta_run = 15e3 * 100 / (0.52 * 100 * 1e-3 * lhv)
    f_run = 52.0 + e_bat / (lhv * eta_run * vehicle.electric.eta_path) * 1e3
    expect = 100 * (f_run / 50.0 - 1)
    assert trajectory_gap_pct(vehicle, run, opt) == pytest.approx(expect, rel=1e-6)
    assert fuel_gap_pct(50.0, 50.0) == 0.0
    with pytest.raises(ValueError, match="same trip"):
        trajectory_gap_pct(vehicle, run.iloc[:50], opt)


def _groups(overrides):
    from iptm.control.nlp_compile import CompileSetup
    cfg = load_config(overrides)
    return CompileSetup.from_config(cfg), validate_group("conditions", cfg["conditions"])


def test_compile_ahead_covers_every_shorter_trip_and_compiles_once(tmp_path, caplog):
    """The mpc_compile rule's library: NLPs built from a synthetic trace of ahead_trip_s seconds
    are the ones a real, shorter trip uses (the ladder of capacities does not depend on the
    trip's speeds), so the trip's controller finds every one compiled; a second call (a second
    run, another checkout) compiles nothing."""
    from iptm.control.nlp_compile import compile_ahead
    ov = [*TINY, f"mpc.compile.cache_dir={tmp_path}", "mpc.compile.ahead_trip_s=60"]
    groups, cond = _groups(ov)
    first = compile_ahead(groups, [(2, cond, "exact")])
    assert first["status"] == "compiled" and first["structures"]
    assert all(s["compiled_now"] for s in first["structures"])
    second = compile_ahead(groups, [(2, cond, "exact")])
    assert [s["key"] for s in second["structures"]] == [s["key"] for s in first["structures"]]
    assert not any(s["compiled_now"] for s in second["structures"])
    ctl, _ = _controller(ov, n_s=30)                  # a real 30 s trip
    assert all(n.compiled for n in ctl.nlps.values())
    assert {n.key for n in ctl.nlps.values()} <= {s["key"] for s in first["structures"]}


def test_compile_ahead_without_a_compiler_says_so_once_and_runs_interpreted(tmp_path, caplog):
    from iptm.control.nlp_compile import compile_ahead
    ov = [*TINY, f"mpc.compile.cache_dir={tmp_path}", "mpc.compile.compiler=no-such-cc-iptm"]
    groups, cond = _groups(ov)
    with caplog.at_level(logging.WARNING):
        rep = compile_ahead(groups, [(2, cond, "exact")])
    assert rep["status"] == "no compiler" and rep["structures"] == []
    lines = [r for r in caplog.records if "no C compiler" in r.getMessage()]
    assert len(lines) == 1 and "no-such-cc-iptm" in lines[0].getMessage()
    assert not list(tmp_path.glob("*.so"))
    with caplog.at_level(logging.WARNING, logger="iptm.control.mpc_nlp"):
        ctl, _ = _controller(ov)
    assert not any(n.compiled for n in ctl.nlps.values())
    assert sum("NLP cache miss" in r.getMessage() for r in caplog.records) == 1   # one line per controller
