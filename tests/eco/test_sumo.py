"""Eco vehicles in a short SUMO run of the small corridor: plans followed, ego counterfactual,
determinism, queue estimates against --queue-output, GLOSA run."""

import json

import numpy as np
import pandas as pd
import pytest

from iptm.config import load_config, validate_group
from iptm.eco.experiments import ego_trip, run_ego, run_mode
from iptm.eco.metrics import queue_errors, read_queue_output, trip_metrics

pytestmark = pytest.mark.slow

OVR = ["traffic=small", "traffic.demand_duration_s=360", "traffic.n_eco=4",
       "traffic.clearance_s=400"]


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from iptm.traffic.stage import build

    cfg = load_config(OVR)
    tc = validate_group("traffic", cfg["traffic"])
    eco = validate_group("eco", cfg["eco"])
    d = tmp_path_factory.mktemp("eco_sumo")
    signals = build(tc, d / "net", d / "signals.json")
    return cfg, tc, eco, d, signals


@pytest.fixture(scope="module")
def eco_run(setup):
    cfg, tc, eco, d, signals = setup
    return run_mode(tc, d / "net", signals, eco, "eco", queue_output=d / "q.xml")


@pytest.fixture(scope="module")
def normal_run(setup):
    cfg, tc, eco, d, signals = setup
    return run_mode(tc, d / "net", signals, eco, "normal")


def test_eco_vehicles_complete_safely_and_never_stop_more(setup, eco_run, normal_run):
    cfg, tc, eco, d, signals = setup
    s = eco_run.summary
    assert s["n_collisions"] == 0 and s["n_teleported_through"] == 0
    assert s["eco_n_plans"] > 0
    ids = sorted(s["eco_ids"])
    vp = validate_group("vehicle", cfg["vehicle"])
    m = eco.metrics
    te = trip_metrics(eco_run.trajectories, vp, signals["route_length_m"], m.stop_speed_mps,
                      m.stop_release_mps, ids)
    tn = trip_metrics(normal_run.trajectories, vp, signals["route_length_m"], m.stop_speed_mps,
                      m.stop_release_mps, ids)
    assert te["complete"].all() and tn["complete"].all()
    assert te["stops"].sum() <= tn["stops"].sum()
    # eco vehicles never exceed their own allowed speed by more than float noise
    tr = eco_run.trajectories[eco_run.trajectories["veh_id"].isin(ids)]
    assert tr["v_mps"].max() <= tc.speed_limit_mps * (1 + 3 * tc.car_following.speed_factor_dev) + 1e-6


def _normal_vehicles(normal_run) -> list[str]:
    traj = normal_run.trajectories
    ids = set(normal_run.summary["eco_ids"])
    return sorted(v for v in traj["veh_id"].unique() if v not in ids)


def _depart_s(normal_run, vid: str) -> float:
    traj = normal_run.trajectories
    return float(traj.loc[traj["veh_id"] == vid, "depart_s"].iloc[0])


@pytest.fixture(scope="module")
def ego_counterfactual(setup, normal_run):
    """run_ego of a normal vehicle in the middle of the demand: (veh_id, depart_s, result)."""
    cfg, tc, eco, d, signals = setup
    cand = _normal_vehicles(normal_run)
    vid = cand[len(cand) // 2]
    dep = _depart_s(normal_run, vid)
    return vid, dep, run_ego(tc, d / "net", signals, eco, vid, dep)


def test_ego_counterfactual_same_departure_and_plans(setup, normal_run, ego_counterfactual):
    cfg, tc, eco, d, signals = setup
    traj = normal_run.trajectories
    vid, dep, (trip, plans, summary) = ego_counterfactual
    normal = ego_trip(traj, vid)
    # same start: corridor entry at t_s = 0, same first sample
    assert trip["t_s"].iloc[0] == 0.0 and normal["t_s"].iloc[0] == 0.0
    assert trip["pos_m"].iloc[0] == pytest.approx(normal["pos_m"].iloc[0])
    assert np.all(np.diff(trip["t_s"]) == 1.0)
    assert trip["pos_m"].iloc[-1] >= signals["route_length_m"] - 30.0
    # one plan per trip second, k = 0..h_max, k = 0 is the speed at issue time
    h = eco.planner.h_max
    per = plans.groupby("t_s")["k"].agg(["min", "max", "count"])
    assert (per["min"] == 0).all() and (per["max"] == h).all() and (per["count"] == h + 1).all()
    assert set(per.index) >= set(trip["t_s"].iloc[:-1])
    k0 = plans[plans["k"] == 0].set_index("t_s")["v_mps"]
    common = trip.set_index("t_s")["v_mps"].reindex(k0.index).dropna()
    # k = 0 is the plan in force at that second: the actual speed, or a kept plan the vehicle
    # tracks within the replanning tolerance
    assert np.max(np.abs(k0.loc[common.index] - common)) <= eco.control.replan_tol_speed_mps + 1e-6
    assert plans["v_mps"].min() >= 0.0
    # the background is the same run: normal vehicles departing before the ego and never
    # behind it are unaffected
    assert summary["switched_ids"] == [vid]
    # the run ended when the ego left; the full-length run gives the same trip and plans
    full_trip, full_plans, full = run_ego(tc, d / "net", signals, eco, vid, dep, until_exit=False)
    assert summary["t_end_s"] < full["t_end_s"]
    pd.testing.assert_frame_equal(trip, full_trip)
    pd.testing.assert_frame_equal(plans, full_plans)


def test_forked_counterfactuals_are_the_runs_that_switch_the_ego_from_the_start(setup, normal_run,
                                                                                ego_counterfactual):
    """run_egos forks each ego's counterfactual from one carrier run just before the ego departs.
    The later ego's is forked after the earlier one's branch has run, from the carrier (which
    never switched the earlier ego): its trip, plans and summary are run_ego's (its own run from
    t = 0), to the last bit; only the timings differ."""
    from iptm.eco.experiments import run_egos

    cfg, tc, eco, d, signals = setup
    vid, dep, (trip, plans, summary) = ego_counterfactual
    cand = _normal_vehicles(normal_run)
    first = cand[cand.index(vid) - 1]
    egos = [(first, _depart_s(normal_run, first)), (vid, dep)]
    assert egos[0][1] < dep
    out = d / "forked"
    out.mkdir()

    def write(v, res):          # runs in the branch's process: the parent reads the files
        t, p, sm = res
        t.to_parquet(out / f"{v}_trip.parquet")
        p.to_parquet(out / f"{v}_plans.parquet")
        (out / f"{v}.json").write_text(json.dumps(sm))
    carrier = run_egos(tc, d / "net", signals, eco, egos, write)
    assert carrier["t_end_s"] < dep            # the carrier ended at its last fork
    assert (out / f"{first}_trip.parquet").is_file()
    pd.testing.assert_frame_equal(pd.read_parquet(out / f"{vid}_trip.parquet"), trip, check_exact=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out / f"{vid}_plans.parquet"), plans, check_exact=True)
    timing = {"wall_s", "cpu_s", "wall_total_s", "eco_plan_wall_s", "eco_hook_wall_s",
              "eco_plan_ms_per_tick"}
    forked, alone = json.loads((out / f"{vid}.json").read_text()), json.loads(json.dumps(summary))
    assert set(forked) == set(alone)
    assert {k: v for k, v in forked.items() if k not in timing} == {k: v for k, v in alone.items() if k not in timing}
    # a branch that would switch a vehicle after its departure is refused (in the branch), and
    # the parent names it
    early = cand[0]
    with pytest.raises(RuntimeError, match=f"switching \\['{early}'\\] failed"):
        run_egos(tc, d / "net", signals, eco, [(early, _depart_s(normal_run, early) + 5.0)], write)


def test_determinism(setup, eco_run):
    cfg, tc, eco, d, signals = setup
    again = run_mode(tc, d / "net", signals, eco, "eco")
    pd.testing.assert_frame_equal(eco_run.trajectories, again.trajectories)


def test_queue_estimates_against_queue_output(setup, eco_run):
    cfg, tc, eco, d, signals = setup
    est = eco_run.queue_est
    assert len(est) > 0 and (est["est_now_m"] >= 0).all()
    truth = read_queue_output(d / "q.xml", est["lane_id"].unique())
    err = queue_errors(est, truth)
    assert err["queue_now_n"] > 0
    # the nowcast sees the standing CVs directly: its error is a fraction of a jam spacing on
    # average (measured, not tuned: ~1 m on the small config)
    assert err["queue_now_mae_m"] < eco.queue.jam_spacing_m


def test_glosa_run_equips_the_eco_vehicles(setup):
    cfg, tc, eco, d, signals = setup
    r = run_mode(tc, d / "net", signals, eco, "glosa")
    assert r.summary["n_collisions"] == 0
    assert r.plans is None
    with pytest.raises(ValueError, match="GLOSA"):
        run_mode(tc, d / "net", signals, eco, "glosa", switch_to_eco=["thr00000"])


def test_eco_vehicles_follow_their_plans(setup, eco_run):
    """Leader-aware plans that IDM lets the vehicle drive: SUMO holds the command off the plan
    (either direction, more than follow_tol) in under 5 % of every eco vehicle's steps, 0
    collisions; every eco vehicle is observed with its leader and signal."""
    from iptm.eco.following import vehicle_stats

    cfg, tc, eco, d, signals = setup
    obs = eco_run.observations
    assert len(obs) > 100 and (obs["leader_id"].fillna("") != "").any()
    assert set(obs["veh_id"]) == set(eco_run.summary["eco_ids"])
    assert eco_run.summary["n_collisions"] == 0
    for vid, g in obs.groupby("veh_id"):
        st = vehicle_stats(g, tc.car_following, eco.metrics)
        assert st["off_plan_share"] < 0.05, (vid, st)


def test_eco_vehicles_reach_the_stop_lines_in_through_lanes(setup, eco_run):
    """Lane choice by route: near every stop line an eco vehicle is in a lane with a through
    connection (never in a turn bay; the old overtaking request sent left-lane vehicles right,
    into Barton's and Traverwood's right-turn-only lanes)."""
    import sumolib

    cfg, tc, eco, d, signals = setup
    net = sumolib.net.readNet(str(d / "net" / "corridor.net.xml"))
    route = signals["route_edges"]
    thr = {}
    for i, e in enumerate(route[:-1]):
        thr[e] = {ln.getIndex() for ln in net.getEdge(e).getLanes()
                  if any(c.getTo().getID() == route[i + 1] for c in ln.getOutgoing())}
    obs = eco_run.observations
    near = obs[obs["edge"].isin([e for e in route if e.endswith("_bay")]) & (obs["stop_dist_m"] < 15.0)]
    assert len(near) > 0
    bad = near[[int(ln) not in thr[str(e)] for e, ln in zip(near["edge"], near["lane"])]]
    assert bad.empty, bad[["veh_id", "t_s", "edge", "lane"]]


@pytest.mark.parametrize("gamma", [1.0, 5.0])
def test_no_schema_value_of_follow_gap_factor_gridlocks_the_corridor(setup, normal_run, gamma):
    """Issue 18: follow_gap_factor = 1 (the schema's lower bound) held every eco vehicle at rest
    behind its leader and no trip ended. At both bounds every eco trip ends without a collision;
    at the lower bound (IDM's own desired gap) none later than its normal-driving self by a signal
    cycle, at the upper (five times that gap, by choice a vehicle that hangs back) none taking
    twice as long. The run gets twice the clearance of the others (it still ends once every
    through vehicle has arrived): at the upper bound the last eco vehicle, hanging back by choice,
    was still driving at 16 m/s 200 m before the end when the 400 s ran out; a gridlock ends no
    trip however long the run."""
    from iptm.config import validate_group

    cfg, tc, eco, d, signals = setup
    e2 = validate_group("eco", {**eco.model_dump(), "planner": {**eco.planner.model_dump(),
                                                                "follow_gap_factor": gamma}})
    tc2 = validate_group("traffic", {**tc.model_dump(), "clearance_s": 2.0 * tc.clearance_s})
    r = run_mode(tc2, d / "net", signals, e2, "eco")
    ids = sorted(r.summary["eco_ids"])
    vp = validate_group("vehicle", cfg["vehicle"])
    m = eco.metrics
    te = trip_metrics(r.trajectories, vp, signals["route_length_m"], m.stop_speed_mps, m.stop_release_mps, ids)
    tn = trip_metrics(normal_run.trajectories, vp, signals["route_length_m"], m.stop_speed_mps,
                      m.stop_release_mps, ids)
    assert te["complete"].all() and r.summary["n_collisions"] == 0
    late = te["travel_time_s"].to_numpy() - tn["travel_time_s"].to_numpy()
    if gamma == 1.0:
        assert late.max() < signals["cycle_s"]
    assert (te["travel_time_s"].to_numpy() / tn["travel_time_s"].to_numpy()).max() < 2.0


def test_bsm_snapshot_holds_what_the_per_vehicle_getters_return(setup):
    """The hook reads the BSMs of the route's vehicles from SUMO's edge context subscriptions:
    every row of its snapshot equals SUMO's per-vehicle getters at that step (position along the
    route, speed, lane index), for every vehicle SUMO lists on the route's edges."""
    from iptm.eco.sumo_hook import EcoDrivingHook
    from iptm.traffic.simulate import run_simulation

    cfg, tc, eco, d, signals = setup
    seen = []

    class Checked(EcoDrivingHook):
        def _snapshot(self, sim, t):
            snap, edges = super()._snapshot(sim, t)
            rp = self.info.route_start_m
            listed = [vid for e in self.edges for vid in sim.edge.getLastStepVehicleIDs(e)]
            assert list(snap.veh_id) == listed
            for vid, p, v, ln, e in zip(snap.veh_id, snap.pos_m.tolist(), snap.v_mps.tolist(),
                                        snap.lane.tolist(), edges):
                assert (p, v, ln) == (rp[e] + sim.vehicle.getLanePosition(vid), sim.vehicle.getSpeed(vid),
                                      sim.vehicle.getLaneIndex(vid)), (t, vid)
            seen.append(len(listed))
            return snap, edges

    run_simulation(tc, d / "net", signals, hooks=[Checked(eco)])
    assert sum(seen) > 1000
