"""Issue 14: the long horizon's trip-anchored grid (coarser far stages) and the convex-hull engine
model of the long stages, checked against hand computations and the OOL table itself."""
import numpy as np
import pytest

from iptm.config import load_config, validate_group
from iptm.config.schema import ConfigError
from iptm.control.mpc import MPCController
from iptm.control.mpc_stage import best_efficiency_power_w, stage_function
from iptm.forecast.preview import PreviewBuilder
from iptm.sim.cycles import load_cycle
from iptm.vehicle import models as m

GRID = ["mpc.h_r=5", "mpc.dt2_s=10", "mpc.long_grid.kind=uniform", "mpc.long_grid.anchor=trip",
        "mpc.long_grid.far_after_s=60", "mpc.long_grid.far_s=20", "mpc.compile.mode=off"]


def _controller(overrides, n_s=400):
    tr = load_cycle("udds").iloc[:n_s + 1].reset_index(drop=True)
    cfg = load_config(overrides)
    g = {k: validate_group(k, cfg[k]) for k in ("vehicle", "conditions", "constraints", "plant", "baseline", "mpc")}
    pb = PreviewBuilder(g["vehicle"], tr, g["mpc"].h_r, g["mpc"].preview_dt2_s, 680.0, "exact")
    return MPCController(g["vehicle"], g["conditions"], g["constraints"], g["plant"], g["mpc"], pb, g["baseline"]), tr, g


@pytest.fixture(scope="module")
def grid_ctl():
    return _controller(GRID)


def test_trip_anchored_stages_by_hand(grid_ctl):
    """At k = 17 (short range 18..22 s) with 400 - 17 = 383 s left: long stages end at the 10 s
    multiples of trip time up to the first one at least 60 s after the short range (22 + 60 = 82:
    90 s), then at 20 s multiples, the last one at the trip end (400 s)."""
    ctl, _, _ = grid_ctl
    d, _, _ = ctl._long_stages(ctl.preview.at(17))
    edges = 22 + np.concatenate([[0], np.cumsum(d)])
    assert list(edges) == [22, 30, 40, 50, 60, 70, 80, 90, 100, 120, 140, 160, 180, 200, 220, 240, 260, 280,
                           300, 320, 340, 360, 380, 400]


def test_anchored_stages_carry_the_previewed_energy_and_do_not_move(grid_ctl):
    """Each long stage's mean demand is the mean of the 1 s demand over its seconds (recomputed
    here from the trace), and one second later every stage end is still one; the only new one
    splits the 20 s stage that entered the 10 s zone (the far ends are 10 s multiples too)."""
    ctl, tr, _ = grid_ctl
    v = tr.v_mps.to_numpy()
    sets = []
    for k in (55, 56):     # the 10 s zone's end passes 120 s (60 + 60 -> 61 + 60): [120, 140] splits
        pv = ctl.preview.at(k)
        d, p_mean, _ = ctl._long_stages(pv)
        p1 = ctl.preview.bus_demand_w(v[k:])[pv.n_short:]
        e = np.concatenate([[0], np.cumsum(d)]).astype(int)
        for j in range(len(d)):
            assert p_mean[j] == pytest.approx(p1[e[j]:e[j + 1]].mean(), rel=1e-9, abs=1e-6)
        sets.append(set((k + pv.n_short + e[1:]).tolist()))       # stage ends (the start moves by 1 s)
    assert sets[0] - sets[1] == set()                            # no end moved
    assert sets[1] - sets[0] == {130}                            # the split, nothing else


def test_best_efficiency_point_is_the_ool_breakpoint_of_least_fuel_per_work(vehicle):
    """f(P) is linear with a non-negative intercept between OOL points, so f(P)/P is least at a
    table point, where it is the table's BSFC: at best_efficiency_power_w (a fine search over the
    model's fuel curve) the fuel per unit of work is the table's least BSFC."""
    e = vehicle.engine
    p_star = best_efficiency_power_w(vehicle)
    g_per_kwh = float(m.fuel_rate_warm_gps(vehicle, p_star)) / p_star * 3.6e6
    assert g_per_kwh == pytest.approx(min(e.ool_bsfc_g_per_kwh), rel=1e-9)
    assert min(e.ool_p_kw) * 1e3 <= p_star <= max(e.ool_p_kw) * 1e3


def test_hull_stage_fuel_is_the_tangent_line_below_p_star_and_the_ool_above(grid_ctl):
    """A long hull stage of 10 s at mean engine power P: below P* the fuel is P / P* of the fuel of
    running at P* all stage long, above P* the OOL fuel at P (hand formula, from the fuel table);
    per unit of work never dearer than the OOL at the same power."""
    ctl, _, g = grid_ctl
    vp, cfg = g["vehicle"], g["mpc"]
    hull = stage_function(vp, 680.0, -7.0, True, cfg, long=True)
    p_star = best_efficiency_power_w(vp)
    x = np.array([0.6, 90.0 / 10.0, 400.0 / 100.0])     # warm coolant: alpha = 1
    dt, p_trac = 10.0, 8000.0
    for p_eng in (0.25 * p_star, 0.5 * p_star, 1.6 * p_star):
        u = np.array([(p_trac + 680.0 - p_eng) * 1e-3, 0.0, 0.0, 0.0])
        sp = np.array([dt, p_trac * 1e-3, 10.0, 1.0])
        fuel_hull = float(hull(x, u, sp)[1])
        if p_eng < p_star:
            expect = p_eng / p_star * float(m.fuel_rate_warm_gps(vp, p_star)) * dt
        else:
            expect = float(m.fuel_rate_warm_gps(vp, p_eng)) * dt
        assert fuel_hull == pytest.approx(expect, rel=0.02)    # softplus corners of 300 W
        if p_eng < p_star:   # per unit of engine work cheaper than the OOL at that power
            assert fuel_hull / (p_eng * dt) < float(m.fuel_rate_warm_gps(vp, p_eng)) / p_eng


def test_segments_of_short_hull_and_indicator_stages():
    ctl, _, _ = _controller([*GRID, "mpc.long_stage_model=hull", "mpc.hull_long_stages=6"], n_s=120)
    assert ctl.builder.segments(20) == [(0, 5, False), (5, 11, True), (11, 20, False)]
    ctl2, _, _ = _controller([*GRID, "mpc.long_stage_model=indicator"], n_s=120)
    assert ctl2.builder.segments(20) == [(0, 20, False)]


@pytest.mark.parametrize("ov, match", [
    (["mpc.long_grid.anchor=now", "mpc.long_grid.far_after_s=60"], "far_after_s=60 needs anchor 'trip'"),
    (["mpc.long_grid.far_s=15"], "far_s=15 must be a whole multiple of dt2_s"),
    (["mpc.engine_switching=decision", "mpc.long_stage_model=hull"], "long_stage_model='hull' needs"),
    (["mpc.long_grid.kind=graded"], "kind='graded' with anchor='trip', far_after_s=60.*anchor=now and "
                                    "long_grid.far_after_s=null"),
])
def test_bad_grid_and_model_settings_are_named(ov, match):
    with pytest.raises((ConfigError, ValueError), match=match):
        validate_group("mpc", load_config(ov)["mpc"])


def test_trajectory_reports_the_solves_long_stage_count():
    """mpc_n_long is the number of long stages of the NLP solved, not the 1 s preview's steps: on
    a 40 s trip with H_r 5, at k the long range starts at k + 5 and ends at 10 s multiples and 40 s
    (k = 0..4: 10, 20, 30, 40 -> 4; k = 5..14: 3; ...; at k >= 35 the trip ends within H_r: 0)."""
    from iptm.run.setup import run_setup
    from iptm.run.execute import execute_run
    from iptm.run.spec import RunSpec
    tr = load_cycle("udds").iloc[:41].reset_index(drop=True)
    spec = RunSpec("udds", "normal", "mpc", "exact", 5)
    r = execute_run(run_setup(spec, load_config(GRID)), tr)
    n = r.trajectory["mpc_n_long"].iloc[:-1].to_numpy()
    by_hand = [len([e for e in range(10, 41, 10) if e > k + 5]) if k + 5 < 40 else 0 for k in range(40)]
    assert list(n) == by_hand
