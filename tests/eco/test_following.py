"""Plan-following metrics against hand counts (both directions, slow time, cut-ins); leader-aware
plans keep the gap and IDM's acceleration at their own gap, and do not hang back (issue 18)."""
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from iptm.config import load_config, validate_group
from iptm.eco.config import Planner
from iptm.eco.following import count_cutins, off_plan_flags, slow_not_queued, smoothness, vehicle_stats
from iptm.eco.idm import IdmParams, idm_accel
from iptm.eco.planner import LeadForecast, SpeedPlanner

IDM = IdmParams(accel_mps2=2.6, delta=4.0, tau_s=1.0, min_gap_m=2.5, decel_mps2=4.5, length_m=5.0)
CF = SimpleNamespace(accel_mps2=2.6, decel_mps2=4.5, min_gap_m=2.5, tau_s=1.0)
ECO = validate_group("eco", load_config([])["eco"])
PRM = ECO.planner


def obs_log(v, cmd, **cols):
    n = len(v)
    base = {"veh_id": "a", "t_s": np.arange(float(n)), "pos_m": np.cumsum(v), "v_mps": v, "edge": "e", "lane": 0,
            "v_allow_mps": 17.0, "leader_id": "", "leader_gap_m": np.nan, "leader_v_mps": np.nan,
            "stop_dist_m": 500.0, "signal_state": "g", "controlled": True, "v_cmd_mps": cmd,
            "plan_v5_mps": np.nan, "plan_v10_mps": np.nan, "plan_v20_mps": np.nan, "plan_stops": False,
            "lane_request": -1}
    base.update(cols)
    return pd.DataFrame(base)


def test_off_plan_counts_both_directions():
    # commands 10, 10, 12, 12, 8, -; driven 10, 9.2, 12, 12.7, 8, 7
    # step 1: 9.2 < 10 - 0.5 (held below); step 3: 12.7 > 12 + 0.5 (above); step 4: 8 = 8;
    # the last step has no next speed. The old metric counted only the first.
    v = np.array([10, 10, 9.2, 12, 12.7, 8.0])
    cmd = np.array([10, 10, 12, 12, 8, 8.0])
    below, above = off_plan_flags(obs_log(v, cmd), 2.6, 4.5, 0.5)
    assert below.tolist() == [False, True, False, False, False]
    assert above.tolist() == [False, False, False, True, False]
    st = vehicle_stats(obs_log(v, cmd), CF, ECO.metrics)
    assert st["off_plan_share"] == pytest.approx(2 / 5) and st["held_above_share"] == pytest.approx(1 / 5)
    # a command below what braking allows (v - 4.5) is not held off: SUMO brakes as hard as it may
    assert not off_plan_flags(obs_log(np.array([10.0, 5.5]), np.array([2.0, 2.0])), 2.6, 4.5, 0.5)[1].any()


def test_plan_error_is_signed_and_exposes_a_needlessly_slow_plan():
    # the plan says 5 m/s 5 s ahead while the vehicle drives 10: error -5, bias -5
    v = np.full(12, 10.0)
    st = vehicle_stats(obs_log(v, v, plan_v5_mps=np.full(12, 5.0)), CF, ECO.metrics)
    assert st["plan_bias_5s_mps"] == pytest.approx(-5.0) and st["plan_rmse_5s_mps"] == pytest.approx(5.0)


def test_slow_time_excludes_queued_steps():
    # 6 steps below 5 m/s: 2 behind a standing leader 6 m ahead (queued), 2 at a red line 2 m ahead,
    # 2 with nobody close: 2 s slow and not queued
    v = np.array([3.0, 3.0, 0.0, 0.0, 2.0, 2.0])
    gap = np.array([6.0, 6.0, np.nan, np.nan, 80.0, np.nan])
    vl = np.array([0.0, 0.0, np.nan, np.nan, 15.0, np.nan])
    stop = np.array([300.0, 300.0, 2.0, 2.0, 300.0, 300.0])
    st = np.array(["g", "g", "r", "r", "g", "g"])
    ob = obs_log(v, v, leader_gap_m=gap, leader_v_mps=vl, stop_dist_m=stop, signal_state=st)
    assert slow_not_queued(ob, CF, 5.0, 10.0) == pytest.approx(2.0)


def test_cutins_hand_count():
    # leader A at 40 m; B appears at 15 m (cut in); A back then B again within 10 s (no recount);
    # a lane change of our own to a closer C is not a cut-in; D appears at 20 m with no leader before
    lid = ["A", "A", "B", "B", "A", "B", "C", "C", "", "D"]
    gap = [40, 39, 15, 16, 30, 14, 10, 10, np.nan, 20.0]
    lane = [0, 0, 0, 0, 0, 0, 1, 1, 1, 1]
    ob = obs_log(np.full(10, 10.0), np.full(10, 10.0), leader_id=lid, leader_gap_m=gap, lane=lane)
    assert count_cutins(ob, 50.0) == 2


def test_smoothness_hand_values():
    v = np.array([0.0, 1.0, 2.0, 2.0, 1.0, 2.0])   # a = 1, 1, 0, -1, 1: signs + + - + -> 2 changes
    sm = smoothness(v)
    assert sm["accel_sign_changes"] == 2
    j = np.diff(np.diff(v))                         # 0, -1, -1, 2
    assert sm["rms_jerk_mps3"] == pytest.approx(np.sqrt(np.mean(j ** 2)))


def test_plan_keeps_gap_to_predicted_leader_and_idm_acceleration_at_its_gap():
    pl = SpeedPlanner(PRM, IDM)
    lead = LeadForecast.constant_speed(30.0, 8.0)          # a slower leader's rear 30 m ahead
    plan = pl.plan(0.0, 0.0, 12.0, [], v_max_mps=17.0, leader=lead, v0_idm_mps=17.0)
    tau = plan.t_s - plan.t_s[0]
    k = (tau > 0) & (tau <= PRM.lead_horizon_s)
    xl, vl = lead.at(tau)
    need = PRM.follow_gap_factor * (IDM.min_gap_m + IDM.tau_s * plan.v_mps[k])
    assert np.all(plan.x_m[k] + need <= xl[k] + 1e-3)
    # IDM's acceleration at the plan's own gap and speed difference (exact, not linearised)
    h = np.diff(plan.t_s)
    a = np.diff(plan.v_mps) / h
    fine = (tau[:-1] < PRM.fine_s - 1e-9) & (tau[:-1] > 0)
    a_idm = idm_accel(IDM, plan.v_mps[:-1], xl[:-1] - plan.x_m[:-1], vl[:-1], 17.0)
    assert np.all(a[fine] <= a_idm[fine] + 0.1)


@pytest.mark.parametrize("gamma", [1.0, 5.0])
def test_leader_far_ahead_does_not_hold_the_plan_back(gamma):
    """Issue 18: with IDM's interaction term taken as 1/gamma^2 whenever any leader was within
    range, follow_gap_factor = 1 (allowed by the schema) left no acceleration behind a leader and
    gridlocked the corridor. A leader 120 m ahead at the allowed speed must not slow the plan."""
    pl = SpeedPlanner(Planner(**{**ECO.planner.model_dump(), "follow_gap_factor": gamma}), IDM)
    lead = LeadForecast.constant_speed(120.0, 17.0)
    plan = pl.plan(0.0, 0.0, 5.0, [], v_max_mps=17.0, leader=lead, v0_idm_mps=17.0)
    assert plan.speed_at(15.0) > 14.0
    # the schema's bounds are the ones tested
    lo, hi = (m for m in Planner.model_fields["follow_gap_factor"].metadata)
    assert {getattr(lo, "ge", None), getattr(hi, "le", None)} == {1, 5}
