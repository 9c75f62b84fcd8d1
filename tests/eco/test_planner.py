"""Speed planner: bounds, window compliance, smooth stop, no needless stops, determinism."""
import math

import numpy as np
import pytest

from iptm.eco.config import Planner
from iptm.eco.planner import SpeedPlanner, earliest_arrival_s
from iptm.eco.queue import SignalTiming

# a planner without the leader terms (leader_aware off, no follow pull)
PRM = Planner(dt_s=1.0, fine_s=30.0, coarse_dt_s=3.0, horizon_s=120.0, h_max=30, max_intersections=3, a_max_mps2=1.5,
              a_min_mps2=-2.0, v_max_mps=20.0, w_speed=0.02, w_jerk=0.5, w_slack=1000.0,
              stop_gap_m=1.0, v_crawl_min_mps=5.0, max_window_tries=4, solver="daqp", leader_aware=False,
              lead_horizon_s=30.0, follow_gap_factor=1.0, w_lead_slack=1000.0, idm_accel_bound=False,
              idm_interaction_min=0.02, stop_decel_mps2=1.5, w_follow=0.0, follow_v_min_mps=5.0,
              follow_target_factor=1.0)
SIG = SignalTiming("A", 400.0, 100.0, 0.0, 40.0, 55.0, 5.0)
V_LIM = 13.9


@pytest.fixture(scope="module")
def planner():
    return SpeedPlanner(PRM)


def crossing_time(plan, x):
    return float(np.interp(x, plan.x_m, plan.t_s))


def check_bounds(plan, v_max):
    h = np.diff(plan.t_s)
    a = np.diff(plan.v_mps) / h
    assert plan.v_mps.min() >= -1e-9
    assert plan.v_mps.max() <= v_max + 1e-6
    assert a.max() <= PRM.a_max_mps2 + 1e-6 and a.min() >= PRM.a_min_mps2 - 1e-6
    # positions are the exact integral of the piecewise-linear speed
    np.testing.assert_allclose(np.diff(plan.x_m), 0.5 * (plan.v_mps[1:] + plan.v_mps[:-1]) * h,
                               atol=1e-9)


def test_earliest_arrival_closed_form():
    # from 10 m/s at 1.5 m/s^2 to 20 m/s: 6.667 s, 100 m; then 300 m at 20 m/s: 15 s
    assert earliest_arrival_s(400.0, 10.0, 20.0, 1.5) == pytest.approx(20.0 / 3 + 15.0)
    # 25 m from rest: t = sqrt(2 * 25 / 1.5)
    assert earliest_arrival_s(25.0, 0.0, 20.0, 1.5) == pytest.approx(math.sqrt(50 / 1.5))
    assert earliest_arrival_s(0.0, 5.0, 20.0, 1.5) == 0.0


def test_plan_crosses_inside_window_within_bounds(planner):
    w = [(SIG, [(54.0, 94.0), (141.0, 194.0)])]
    plan = planner.plan(10.0, 0.0, 13.0, w, V_LIM)
    check_bounds(plan, V_LIM)
    tc = crossing_time(plan, SIG.pos_m)
    assert 54.0 - 1e-6 <= tc <= 94.0
    assert not plan.stops and plan.slack_max_m < 1e-3
    assert plan.v_mps.min() > 5.0            # slows instead of stopping
    assert plan.preview(PRM.h_max).shape == (PRM.h_max + 1,)
    assert plan.preview(PRM.h_max)[0] == pytest.approx(13.0)


def test_unreachable_window_gives_smooth_stop_before_the_line(planner):
    # red for the whole horizon (next window opens after t0 + horizon): stop before the line
    w = [(SIG, [(300.0, 340.0)])]
    plan = planner.plan(10.0, 250.0, 12.0, w, V_LIM)
    check_bounds(plan, V_LIM)
    assert plan.stops
    assert plan.x_m.max() <= SIG.pos_m - PRM.stop_gap_m + 1e-3
    assert plan.v_mps[-1] < 0.05
    # smooth: peak deceleration well inside the comfort bound (150 m is ample room from 12 m/s)
    assert (np.diff(plan.v_mps) / np.diff(plan.t_s)).min() > PRM.a_min_mps2 + 0.5


def test_window_closing_before_reachable_moves_to_next(planner):
    # first window closes at 30 s but the line (600 m) cannot be reached before t0 + 31 s
    w = [(SIG, [(5.0, 30.0), (141.0, 194.0)])]
    te = earliest_arrival_s(600.0, 10.0, V_LIM, PRM.a_max_mps2)
    assert te > 30.0
    sig = SignalTiming("A", 600.0, 100.0, 0.0, 40.0, 55.0, 5.0)
    plan = planner.plan(0.0, 0.0, 10.0, [(sig, w[0][1])], V_LIM)
    check_bounds(plan, V_LIM)
    tc = crossing_time(plan, 600.0)
    assert 141.0 - 1e-6 <= tc <= 194.0 or (plan.stops and plan.x_m.max() < 600.0)


@pytest.mark.parametrize("red_onset", list(range(0, 100, 9)))
def test_no_stop_when_green_reachable_without_stopping(planner, red_onset):
    """No traffic ahead: for any signal phase, if the first green window can be reached at an
    average speed of at least 5 m/s, the plan crosses inside it without ever stopping."""
    sig = SignalTiming("A", 500.0, 100.0, float(red_onset), 40.0, 55.0, 5.0)
    t0, v0 = 0.0, V_LIM
    wins = [(g + 1.0, e - 1.0) for g, e in sig.greens(t0, t0 + 200.0, "yellow_onset")]
    te = earliest_arrival_s(500.0, v0, V_LIM, PRM.a_max_mps2)
    first = next((lo, hi) for lo, hi in wins if hi >= te)
    if 500.0 / max(first[0] - t0, te) < 5.0:
        pytest.skip("first window needs a crawl; not the no-stop case")
    plan = planner.plan(t0, 0.0, v0, [(sig, wins)], V_LIM)
    check_bounds(plan, V_LIM)
    tc = crossing_time(plan, 500.0)
    assert first[0] - 1e-6 <= tc <= first[1] + 1e-6
    before = plan.t_s <= tc
    assert plan.v_mps[before].min() > 1.0


def test_two_intersections_both_windows_met(planner):
    sig_b = SignalTiming("B", 1200.0, 100.0, 30.0, 40.0, 55.0, 5.0)
    w = [(SIG, [(54.0, 94.0)]), (sig_b, [(111.55, 124.0)])]
    plan = planner.plan(10.0, 0.0, 13.0, w, V_LIM)
    check_bounds(plan, V_LIM)
    assert 54.0 - 1e-6 <= crossing_time(plan, 400.0) <= 94.0
    assert 111.55 - 1e-6 <= crossing_time(plan, 1200.0) <= 124.0


def test_determinism(planner):
    w = [(SIG, [(54.0, 94.0)])]
    p1 = planner.plan(10.0, 0.0, 13.0, w, V_LIM)
    p2 = SpeedPlanner(PRM).plan(10.0, 0.0, 13.0, w, V_LIM)
    np.testing.assert_array_equal(p1.v_mps, p2.v_mps)


def test_time_grid_fine_then_coarse():
    from iptm.eco.planner import time_grid
    tau = time_grid(PRM)
    assert tau[0] == 0.0 and tau[-1] == 120.0
    np.testing.assert_allclose(np.diff(tau)[:30], 1.0)
    np.testing.assert_allclose(np.diff(tau)[30:], 3.0)
    assert len(tau) == 31 + 30
    odd = time_grid(Planner(**{**PRM.model_dump(), "horizon_s": 35.0, "coarse_dt_s": 4.0}))
    np.testing.assert_allclose(odd[-3:], [30.0, 34.0, 35.0])


def test_bad_horizon_rejected():
    with pytest.raises(ValueError, match="horizon_s"):
        # the schema refuses it too; the planner checks what it is given (model_copy: unvalidated)
        SpeedPlanner(PRM.model_copy(update={"horizon_s": 1.0}))


# -- issue 18: a planner that times the greens; every schema-allowed value works ----------------
def _bounds():
    """(field, value) at every numeric bound of the planner schema (open bounds just inside)."""
    import annotated_types as at

    from iptm.eco.config import Planner

    out = []
    for name, f in Planner.model_fields.items():
        for m in f.metadata:
            for attr, shift in (("ge", 0.0), ("gt", 1e-3), ("le", 0.0), ("lt", -1e-3)):
                b = getattr(m, attr, None)
                if b is not None and isinstance(m, (at.Ge, at.Gt, at.Le, at.Lt)):
                    val = b + shift if f.annotation is float else int(b)
                    out.append((name, val))
    return out


@pytest.mark.parametrize("name,value", _bounds())
def test_every_schema_bound_of_the_planner_plans_a_drive_through(name, value):
    """From rest 200 m before a signal whose window is [20, 94] s, behind a leader 60 m ahead at
    10 m/s: with any planner setting at its schema bound the plan is valid and crosses inside the
    window (follow_gap_factor = 1 held every vehicle at rest behind a leader before issue 18)."""
    from iptm.config import ConfigError, load_config, validate_group
    from iptm.eco.idm import IdmParams
    from iptm.eco.planner import LeadForecast

    base = load_config([])["eco"]
    cfg = {**base, "planner": {**base["planner"], name: value}}
    try:
        eco = validate_group("eco", cfg)
    except ConfigError:
        pytest.skip(f"{name}={value} is refused by a cross-field rule of the schema")
    prm = eco.planner
    pl = SpeedPlanner(prm, IdmParams(2.6, 4.0, 1.0, 2.5, 4.5, 5.0))
    sig = SignalTiming("A", 200.0, 100.0, 0.0, 20.0, 75.0, 5.0)
    plan = pl.plan(0.0, 0.0, 0.0, [(sig, [(20.0, 94.0)])], v_max_mps=min(13.9, prm.v_max_mps),
                   leader=LeadForecast.constant_speed(60.0, 10.0), v0_idm_mps=13.9)
    assert not plan.status.startswith("failed")
    assert plan.v_mps.min() >= -1e-9 and plan.v_mps.max() <= min(13.9, prm.v_max_mps) + 1e-6
    assert plan.x_m[-1] > 200.0 and 20.0 - 1e-6 <= crossing_time(plan, 200.0) <= 94.0 + 1e-6


def test_stop_plan_never_creeps():
    """Issue 18: the stop plan stopped at t_stop = 2 d / v0, which grows without bound as v0
    falls, so a slow vehicle crept towards the line. From 2 m/s, 300 m before a red that lasts
    beyond the horizon, the plan drives on and stops at the line within the closed-form earliest
    stop (accelerate, cruise, brake at stop_decel)."""
    from iptm.eco.planner import earliest_stop_s

    prm = Planner(**{**PRM.model_dump(), "stop_decel_mps2": 1.5})
    pl = SpeedPlanner(prm)
    plan = pl.plan(0.0, 0.0, 2.0, [(SIG, [(300.0, 340.0)])], V_LIM)
    assert plan.stops
    t_stop = earliest_stop_s(400.0 - prm.stop_gap_m, 2.0, V_LIM, prm.a_max_mps2, prm.stop_decel_mps2)
    assert t_stop < 40.0                                   # 299 s under the old rule
    # standing at the line (not creeping 100 m short of it) soon after the earliest stop
    assert plan.position_at(t_stop + 15.0) > 400.0 - prm.stop_gap_m - 5.0
    assert plan.x_m.max() <= 400.0 - prm.stop_gap_m + 1e-3
    # closed form: from rest, 100 m, a = 1, b = 1, no cruise (v_max high): peak sqrt(100) = 10 m/s, 20 s
    assert earliest_stop_s(100.0, 0.0, 50.0, 1.0, 1.0) == pytest.approx(20.0)
    # braking now already needs more than b: uniform deceleration over the distance, 2 d / v0
    assert earliest_stop_s(10.0, 10.0, 20.0, 1.0, 1.0) == pytest.approx(2.0)


@pytest.mark.parametrize("lo", [45.0, 60.0])
def test_plan_times_the_green_crossing_as_the_queue_clears(planner, lo):
    """500 m from a line whose window opens at lo (the queue ahead has cleared): the plan crosses
    within 1 s of lo, faster than the mean speed the window allows (it glides only as much as the
    window needs, not at the constant GLOSA speed down to the line), and never stops."""
    sig = SignalTiming("A", 500.0, 100.0, 0.0, 40.0, 55.0, 5.0)
    plan = planner.plan(0.0, 0.0, V_LIM, [(sig, [(lo, 90.0)])], V_LIM)
    tc = crossing_time(plan, 500.0)
    assert lo - 1e-6 <= tc <= lo + 1.0
    assert plan.speed_at(tc) > 500.0 / lo
    assert plan.v_mps[plan.t_s <= tc].min() > PRM.v_crawl_min_mps
