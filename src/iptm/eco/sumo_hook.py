"""Eco vehicles in SUMO: a step hook (``iptm.traffic.simulate`` protocol) that makes the eco
vehicles follow their planned eco-trajectories, and that observes them in every run.

Every ``replan_period_s`` the hook reads a BSM-like snapshot of the vehicles on the ego route
(position along the route, speed, acceleration, edge and lane: what connected vehicles
broadcast) and, for each eco vehicle:

1. predicts the vehicles ahead of it in its lane with SUMO's own IDM (:mod:`iptm.eco.idm`: the
   platoon up to ``leader.platoon_size`` vehicles, the signals as SPaT, each vehicle's desired
   speed estimated from its speeds so far);
2. chooses its through lane at the next signal: the one whose queue (expected occupancy of each
   stop-line lane, :mod:`iptm.eco.lanes`) lets it cross earliest, asking SUMO for a lane change
   when it gains more than ``control.lane_gain_s`` (never into a turn bay);
3. estimates its green windows at the signals ahead (:mod:`iptm.eco.queue`) and plans its speed
   (:mod:`iptm.eco.planner`) behind the predicted leader, or keeps the plan in force while it
   is still valid (tracked, same windows, same lane, the leader where the plan expected it).

Every step it commands the planned speed of the next step with ``vehicle.setSpeed``; the speed
mode stays SUMO's default, so SUMO's car following and its acceleration / safe-speed checks
still apply (the command is an upper bound the vehicle reaches when safe).

It records (a) for the vehicles in ``record_ids`` (the ego of a counterfactual run) the planned
short-range trajectory at every whole second; (b) for every observed vehicle (the eco-tagged
ones, in any mode: driving plans, GLOSA or normally) one row per step (:data:`OBS_COLUMNS`): its
state, its leader, the signal ahead, and for a controlled vehicle the command and its plan's
speeds 5 / 10 / 20 s on; (c) every ``leader.check_period_s`` the leader predictor's forecast
5 / 10 / 20 s ahead beside what the leader then did (:data:`LEADER_COLUMNS`), and the forecast
of the predictor used before (:func:`iptm.eco.idm.legacy_displacement`) for comparison; (d) when
asked, the queue estimator's nowcast and prediction on each approach lane, for validation
against SUMO's ``--queue-output``.
"""
from __future__ import annotations

import logging
import math
import time
from typing import Any, Iterable

import numpy as np
import pandas as pd

from iptm.eco.config import EcoConfig
from iptm.eco.idm import IdmParams, Signal, legacy_displacement, predict_platoon
from iptm.eco.lanes import Approach, approaches_from_sumo
from iptm.eco.planner import LeadForecast, Plan, SpeedPlanner
from iptm.eco.queue import (SignalTiming, Snapshot, intersection_windows,
                            predict_crossings, queue_length_m)
from iptm.traffic.simulate import StepHook

log = logging.getLogger(__name__)

PLAN_COLUMNS = ["veh_id", "t_abs_s", "k", "v_mps"]
# per observed vehicle and step (state at t_s; for a controlled vehicle the command given at t_s
# for the next step and the plan's speeds 5 / 10 / 20 s on; leader gap bumper to bumper)
OBS_COLUMNS = ["veh_id", "t_s", "pos_m", "v_mps", "edge", "lane", "v_allow_mps", "leader_id",
               "leader_gap_m", "leader_v_mps", "stop_dist_m", "signal_state", "controlled",
               "v_cmd_mps", "plan_v5_mps", "plan_v10_mps", "plan_v20_mps", "plan_stops", "lane_request"]
LEADER_HORIZONS = (5, 10, 20)
# per check: leader displacement predicted h s ahead (new and legacy predictor) and its speed
LEADER_COLUMNS = (["t_s", "veh_id", "leader_id", "gap_m", "leader_v_mps", "leader_queued", "leader_pos_m",
                   "platoon_n"]
                  + [f"{m}_{q}_{h}s" for h in LEADER_HORIZONS for m in ("idm", "legacy", "actual")
                     for q in ("dx_m", "v_mps")])
QUEUE_EST_COLUMNS = ["t_s", "lane_id", "signal", "est_now_m", "est_pred_m", "horizon_s"]


def _windows_key(wins, v_allow: float, res_s: float = 0.5) -> tuple:
    """Hashable summary of the windows a plan is made for (times rounded to ``res_s``)."""
    return (round(v_allow, 2),) + tuple(
        (s.name,) + tuple((round(lo / res_s), round(hi / res_s)) for lo, hi in w) for s, w in wins)


def desired_speed_estimate(evidence_mps: float | None, v_limit_mps: float, mean: float) -> float:
    """Desired speed of a connected vehicle: the largest IDM inversion seen so far (see
    :meth:`EcoDrivingHook._observe_speeds`), else the mean of SUMO's speed-factor draw times the
    limit (no evidence yet)."""
    return float(evidence_mps) if evidence_mps is not None else mean * v_limit_mps


def idm_desired_speed(v_mps: np.ndarray, a_mps2: np.ndarray, accel_mps2: float, delta: float) -> np.ndarray:
    """Invert IDM's free-road law ``a = a_max (1 - (v / v0)^delta)`` for v0: exact on a free
    road; a leader's interaction term only lowers ``a``, so the inversion is then a lower bound
    of v0 (the estimate takes the largest over time). Undefined (nan) where ``a >= a_max``."""
    r = 1.0 - np.minimum(np.asarray(a_mps2, float), accel_mps2) / accel_mps2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r > 1e-3, np.asarray(v_mps, float) / r ** (1.0 / delta), np.nan)


class EcoDrivingHook(StepHook):
    """Drives ``net_info.eco_ids`` (``control="all"``), only ``net_info.switched_ids``
    (``"switched"``) or nobody (``"none"``: queue estimation and observation only) with
    eco-trajectory plans; observes ``net_info.eco_ids`` in every case."""

    def __init__(self, eco: EcoConfig, record_ids: Iterable[str] = (), validate_queues: bool = False,
                 control: str = "all"):
        if control not in ("all", "switched", "none"):
            raise ValueError(f"control={control!r}; allowed: 'all', 'switched', 'none'")
        self.cfg = eco
        self.qprm = eco.queue
        self.pprm = eco.planner
        self.planner: SpeedPlanner | None = None      # built in on_start (needs the IDM parameters)
        self.record_ids = frozenset(record_ids)
        self.validate_queues = validate_queues
        self.control = control
        self.plans: dict[str, Plan] = {}
        self.active: dict[str, float] = {}
        self.observed_now: set[str] = set()
        self._plan_rows: list[tuple] = []
        self._queue_rows: list[tuple] = []
        self._obs_rows: list[tuple] = []
        self._lead_pending: list[dict] = []
        self._lead_rows: list[tuple] = []
        self.n_plans = 0
        self.n_solves = 0
        self.plan_wall_s = 0.0
        self.hook_wall_s = 0.0
        self.n_stop_plans = 0
        self.n_slack_plans = 0
        self._last_replan = -math.inf
        self._keys: dict[str, tuple] = {}
        self._lead_of_plan: dict[str, LeadForecast | None] = {}
        self._lane_of_plan: dict[str, int | None] = {}
        self.n_kept = 0
        self.n_leader_plans = 0
        self.n_lane_requests = 0
        self.n_overtake_requests = 0
        self._v0_evidence: dict[str, float] = {}
        self._last_lane_req: dict[str, float] = {}
        self._weights_cache: tuple = (None, None)
        self._groups_cache: tuple = (None, None)
        self._group_number: dict[tuple[str, int], int] = {}
        self._group_keys: list[tuple[str, int]] = []
        self._weight_tables: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._bsm_vars: tuple[int, int, int, int] = ()  # type: ignore[assignment]

    # -- protocol ----------------------------------------------------------------------------
    def on_start(self, sim: Any, net_info: Any) -> None:
        self.info = net_info
        cfg = net_info.config
        cf = cfg.car_following
        self.idm = IdmParams(accel_mps2=cf.accel_mps2, delta=cf.delta, tau_s=cf.tau_s, min_gap_m=cf.min_gap_m,
                             decel_mps2=cf.decel_mps2, length_m=cf.length_m,
                             stepping_s=self.cfg.leader.idm_stepping_s)
        self.sf_mean = cf.speed_factor_mean
        self.planner = SpeedPlanner(self.pprm, self.idm)
        recs = net_info.signals["intersections"]
        self.signals = [SignalTiming.from_record(r) for r in recs]
        self.idm_signals = [Signal(pos_m=s.pos_m, cycle_s=s.cycle_s, red_onset_s=s.red_onset_s,
                                   red_s=s.red_s, green_s=s.green_s, stop_offset_m=self.cfg.leader.stop_offset_m)
                            for s in self.signals]
        self._set_vehicles(net_info)
        self.dt = float(net_info.step_length_s)
        self._log_every = float(getattr(cfg, "progress_every_s", 1800.0))
        self._next_log = self._log_every
        self.edges = list(net_info.route_start_m.keys())
        self.v_free = float(net_info.speed_limit_mps)
        turns = [(i.ego_turns.left, i.ego_turns.right) for i in cfg.intersections]
        self.approaches: list[Approach] = approaches_from_sumo(
            sim, list(net_info.route_edges), net_info.route_start_m, self.signals, turns)
        self._approach_of_edge: dict[str, int] = {}
        for k, ap in enumerate(self.approaches):
            self._approach_of_edge[ap.bay_edge] = k
            if ap.up_edge is not None:
                self._approach_of_edge[ap.up_edge] = k
        self.through_share = [1.0 - fl - fr for fl, fr in turns]
        tc = sim.constants
        # BSM fields (lane position, speed, lane index, acceleration) of the vehicles on each route
        # edge, collected by SUMO each step: one call per edge instead of four per vehicle
        self._bsm_vars = (tc.VAR_LANEPOSITION, tc.VAR_SPEED, tc.VAR_LANE_INDEX, tc.VAR_ACCELERATION)
        for e in self.edges:
            sim.edge.subscribeContext(e, tc.CMD_GET_VEHICLE_VARIABLE, 0.0, list(self._bsm_vars))

    def _set_vehicles(self, net_info: Any) -> None:
        self.controlled = frozenset(
            {"all": net_info.eco_ids, "switched": net_info.switched_ids, "none": ()}[self.control])
        self.observe = frozenset(net_info.eco_ids)
        missing = sorted(self.record_ids - self.controlled)
        if missing:
            raise ValueError(f"record_ids {missing} are not driven eco in this run "
                             f"(switch them to eco or tag them eco)")

    def on_branch(self, sim: Any, net_info: Any, branch: Any) -> None:
        """A forked counterfactual (``iptm.traffic.simulate.Branch``): its switched vehicles are
        driven, observed and (``branch.record_ids``) recorded from now on. None of them has
        departed yet, so this is the hook of a run that switched them from the start."""
        self.info = net_info
        self.record_ids = frozenset(branch.record_ids)
        self._set_vehicles(net_info)

    def _snapshot(self, sim: Any, t: float):
        ids, pos, v, lane, edge, acc = [], [], [], [], [], []
        rp = self.info.route_start_m
        var = self._bsm_vars
        p_, v_, l_, a_ = var
        for e in self.edges:
            vids = sim.edge.getLastStepVehicleIDs(e)
            if not vids:
                continue
            # the BSMs of the edge's vehicles from its context subscription (the same values the
            # getters return); a vehicle the subscription did not collect is read one by one
            got = sim.edge.getContextSubscriptionResults(e)
            rs = [got.get(vid) or {p_: sim.vehicle.getLanePosition(vid), v_: sim.vehicle.getSpeed(vid),
                                   l_: sim.vehicle.getLaneIndex(vid), a_: sim.vehicle.getAcceleration(vid)}
                  for vid in vids]
            base = rp[e]
            ids.extend(vids)
            edge.extend([e] * len(vids))
            pos.extend([base + r[p_] for r in rs])
            v.extend([r[v_] for r in rs])
            lane.extend([r[l_] for r in rs])
            acc.extend([r[a_] for r in rs])
        snap = Snapshot.build(t, ids, pos, v, lane)
        self._observe_speeds(ids, snap.v_mps, np.asarray(acc, float))
        return snap, edge

    def _observe_speeds(self, ids, v: np.ndarray, a: np.ndarray) -> None:
        """Desired-speed evidence from each BSM (speed and the acceleration of the last step):
        IDM's free-road law inverted at the step's mean speed, kept where it is well conditioned
        (moving at over ``leader.v0_min_frac`` of the limit, not braking), maximum over time."""
        v_mid = v - 0.5 * a * self.dt
        ok = (v_mid > self.cfg.leader.v0_min_frac * self.v_free) & (a > -0.05) & (a < 0.9 * self.idm.accel_mps2)
        if not ok.any():
            return
        est = idm_desired_speed(v_mid[ok], a[ok], self.idm.accel_mps2, self.idm.delta)
        ev = self._v0_evidence
        for i, e in zip(np.flatnonzero(ok).tolist(), est.tolist()):
            if math.isfinite(e) and e > ev.get(ids[i], 0.0):
                ev[ids[i]] = e

    def _next_signal(self, x: float) -> int | None:
        for k, s in enumerate(self.signals):
            if s.pos_m > x - 1e-6:
                return k
        return None

    def on_step(self, sim: Any, t_s: float) -> None:
        w0 = time.perf_counter()
        for vid in sim.simulation.getDepartedIDList():
            if vid in self.controlled:
                self.active[vid] = t_s
            if vid in self.observe:
                self.observed_now.add(vid)
        for vid in sim.simulation.getArrivedIDList():
            self.active.pop(vid, None)
            self.plans.pop(vid, None)
            self.observed_now.discard(vid)
            self._v0_evidence.pop(vid, None)
        per = self.cfg.control.replan_period_s
        replan = t_s - self._last_replan >= per - 1e-9
        val = (self.validate_queues
               and abs(t_s / self.cfg.metrics.validation_period_s
                       - round(t_s / self.cfg.metrics.validation_period_s)) < 1e-9)
        # a driving hook reads the BSMs every step (the desired-speed evidence is a history, so the
        # same run gives the same plans whether or not queues are validated or anyone is observed)
        if self.control == "none" and not self.observed_now and not val:
            self.hook_wall_s += time.perf_counter() - w0
            return
        snap, edges = self._snapshot(sim, t_s)
        index = {vid: i for i, vid in enumerate(snap.veh_id)}
        self._check_leader_forecasts(sim, t_s)
        if replan:
            self._last_replan = t_s
        horizon_end = t_s + self.pprm.horizon_s
        check = (self.cfg.leader.check_period_s > 0
                 and abs(t_s / self.cfg.leader.check_period_s - round(t_s / self.cfg.leader.check_period_s)) < 1e-9)
        for vid in sorted(self.observed_now | set(self.active)):
            i = index.get(vid)
            if i is None:                     # not on the ego route now (e.g. teleporting)
                continue
            x0, v0, ln, edge = float(snap.pos_m[i]), float(snap.v_mps[i]), int(snap.lane[i]), edges[i]
            lead_info = sim.vehicle.getLeader(vid, self.cfg.control.leader_range_m)
            has_lead = bool(lead_info) and bool(lead_info[0])
            lid = lead_info[0] if has_lead else ""
            gap = float(lead_info[1]) + self.idm.min_gap_m if has_lead else math.nan
            v_l = float(sim.vehicle.getSpeed(lid)) if has_lead else math.nan
            v_allow = float(sim.vehicle.getAllowedSpeed(vid))
            k_sig = self._next_signal(x0)
            stop_d = self.signals[k_sig].pos_m - x0 if k_sig is not None else math.nan
            st = self.signals[k_sig].state(t_s) if k_sig is not None else ""
            controlled = vid in self.active
            cmd, v5, v10, v20, stops, lane_req = math.nan, math.nan, math.nan, math.nan, False, -1
            if controlled:
                platoon = self._platoon(sim, vid, x0, lead_info) if (self.pprm.leader_aware and has_lead) else None
                lead = self._forecast(t_s, platoon) if platoon is not None else None
                if check and platoon is not None and lead is not None:
                    self._log_leader_check(sim, t_s, vid, platoon, lead)
                target = None
                if k_sig is not None and self.cfg.control.lane_choice:
                    target, lane_req = self._choose_lane(sim, vid, snap, edges, i, k_sig, horizon_end, t_s)
                if replan or vid not in self.plans:
                    self._plan(sim, vid, snap, edges, i, t_s, x0, v0, v_allow, lead, target, k_sig, horizon_end)
                if lead is not None and lane_req < 0:
                    self._maybe_overtake(sim, vid, lead, v_allow, edge, t_s)
                plan = self.plans[vid]
                cmd = max(0.0, plan.speed_at(t_s + self.dt))
                sim.vehicle.setSpeed(vid, cmd)
                v5, v10, v20 = (plan.speed_at(t_s + h) for h in LEADER_HORIZONS)
                stops = plan.stops
                if vid in self.record_ids and abs(t_s - round(t_s)) < 1e-9:
                    tk = t_s + np.arange(self.pprm.h_max + 1, dtype=float)
                    vk = np.interp(tk, plan.t_s, plan.v_mps)
                    for k, vv in enumerate(vk):
                        self._plan_rows.append((vid, t_s, k, float(vv)))
            if vid in self.observe:
                self._obs_rows.append((vid, t_s, x0, v0, edge, ln, v_allow, lid, gap, v_l, stop_d, st,
                                       controlled, cmd, v5, v10, v20, stops, lane_req))
        if val:
            self._estimate_queues(snap, edges, t_s)
        self.hook_wall_s += time.perf_counter() - w0
        if t_s >= self._next_log:
            log.info("eco hook t=%.0f s: %d eco vehicles driving, %d plans solved (%d QPs), %d kept, "
                     "planning %.1f s so far", t_s, len(self.active), self.n_plans, self.n_solves, self.n_kept,
                     self.plan_wall_s)
            self._next_log += self._log_every

    # -- leader prediction ---------------------------------------------------------------------
    def _v_des(self, vid: str) -> float:
        return desired_speed_estimate(self._v0_evidence.get(vid), self.v_free, self.sf_mean)

    def _platoon(self, sim: Any, vid: str, x0: float, lead_info) -> dict | None:
        """The vehicles ahead in the ego's lane (V2V): leader, its leader, ... up to
        ``leader.platoon_size`` within ``queue.bsm_range_m``, each at its route position (the
        coordinate of the stop lines; a member off the ego route ends the chain, placed by the
        gaps along its lane)."""
        lc = self.cfg.leader
        ids: list[str] = []
        xf: list[float] = []
        vs: list[float] = []
        lens: list[float] = []
        rear_gap, front_of_cur = float(lead_info[1]) + self.idm.min_gap_m, x0
        lid = lead_info[0]
        while lid and len(ids) < lc.platoon_size:
            length = float(sim.vehicle.getLength(lid))
            x_route = self.info.route_pos(sim.vehicle.getRoadID(lid), sim.vehicle.getLanePosition(lid))
            x_front = float(x_route) if x_route is not None else front_of_cur + rear_gap + length
            if x_front - length - x0 > self.qprm.bsm_range_m:
                break
            ids.append(lid)
            xf.append(x_front)
            vs.append(float(sim.vehicle.getSpeed(lid)))
            lens.append(length)
            if x_route is None:
                break
            nxt = sim.vehicle.getLeader(lid, self.qprm.bsm_range_m)
            if not nxt or not nxt[0]:
                break
            front_of_cur = x_front
            rear_gap = float(nxt[1]) + float(sim.vehicle.getMinGap(lid))
            lid = nxt[0]
        if not ids:
            return None
        return {"ids": ids, "x_front": np.array(xf), "v": np.array(vs), "len": np.array(lens),
                "v_des": np.array([self._v_des(j) for j in ids])}

    def _forecast(self, t_s: float, platoon: dict) -> LeadForecast:
        pl = predict_platoon(self.idm, t_s, platoon["x_front"], platoon["v"], platoon["v_des"],
                             self.pprm.lead_horizon_s, self.idm_signals, platoon["len"], dt_s=self.dt)
        # front first: the immediate leader is the platoon's last vehicle
        return LeadForecast(pl.x_m[:, -1] - pl.length_m[-1], pl.v_mps[:, -1], dt_s=self.dt)

    def _log_leader_check(self, sim: Any, t_s: float, vid: str, platoon: dict, lead: LeadForecast) -> None:
        lid = platoon["ids"][0]
        x_rear0 = float(platoon["x_front"][0] - platoon["len"][0])
        v_l = float(platoon["v"][0])
        a_l = float(sim.vehicle.getAcceleration(lid))
        # legacy predictor: a standing leader waits for the discharge wave from green onset
        start_in = None
        queued = v_l < self.qprm.stop_speed_mps
        if queued:
            k = self._next_signal(x_rear0)
            if k is not None and self.signals[k].pos_m - x_rear0 <= self.qprm.bsm_range_m:
                sg = self.signals[k]
                g = next(((a, b) for a, b in sg.greens(t_s, t_s, "red_onset") if a <= t_s < b), None) \
                    or next((a, b) for a, b in sg.greens(t_s, t_s + 2 * sg.cycle_s, "red_onset") if a >= t_s)
                start_in = max(g[0] + (sg.pos_m - x_rear0) / self.qprm.discharge_wave_mps - t_s, 0.0)
        hs = np.asarray(LEADER_HORIZONS, float)
        xi, vi = lead.at(hs)
        xg, vg = legacy_displacement(hs, v_l, a_l, start_in, self.qprm.accel_mps2, self.v_free)
        road0 = sim.vehicle.getRoadID(lid)
        pos0 = self.info.route_pos(road0, sim.vehicle.getLanePosition(lid))
        if pos0 is None:
            return
        self._lead_pending.append({"t": t_s, "vid": vid, "lid": lid, "gap": x_rear0 - self._pos_of(sim, vid),
                                   "v": v_l, "queued": queued, "pos0": pos0, "n": len(platoon["ids"]),
                                   "idm": (xi - x_rear0, vi), "legacy": (xg, vg), "actual": {}})

    def _pos_of(self, sim: Any, vid: str) -> float:
        p = self.info.route_pos(sim.vehicle.getRoadID(vid), sim.vehicle.getLanePosition(vid))
        return float(p) if p is not None else math.nan

    def _check_leader_forecasts(self, sim: Any, t_s: float) -> None:
        """Fill in what each checked leader did 5 / 10 / 20 s later (dropped once it leaves the
        ego route: its route position is then unknown)."""
        if not self._lead_pending:
            return
        keep = []
        alive: set[str] | None = None                  # read once, when a horizon falls due
        for rec in self._lead_pending:
            el = t_s - rec["t"]
            h = next((h for h in LEADER_HORIZONS if abs(el - h) < 1e-6), None)
            if h is not None:
                if alive is None:
                    alive = set(sim.vehicle.getIDList())
                lid = rec["lid"]
                p = self._pos_of(sim, lid) if lid in alive else math.nan
                # off the ego route (turned, arrived): no truth for this horizon
                rec["actual"][h] = ((p - rec["pos0"], float(sim.vehicle.getSpeed(lid)))
                                    if not math.isnan(p) else (math.nan, math.nan))
            if el >= LEADER_HORIZONS[-1] - 1e-6:
                row = [rec["t"], rec["vid"], rec["lid"], rec["gap"], rec["v"], rec["queued"], rec["pos0"], rec["n"]]
                for j, hh in enumerate(LEADER_HORIZONS):
                    act = rec["actual"].get(hh, (math.nan, math.nan))
                    row += [float(rec["idm"][0][j]), float(rec["idm"][1][j]),
                            float(rec["legacy"][0][j]), float(rec["legacy"][1][j]), act[0], act[1]]
                self._lead_rows.append(tuple(row))
            else:
                keep.append(rec)
        self._lead_pending = keep

    # -- lanes, windows, plans -------------------------------------------------------------------
    def _lane_weights(self, snap: Snapshot, edges: list[str], k_first: int, target: int | None):
        """(queue, carry) weight arrays over the snapshot for each signal from ``k_first`` on: at
        the first, for the ego's target through lane; beyond, the mean over the through lanes."""
        if self._weights_cache[0] is not snap:        # one cache per snapshot (the weights of a
            self._weights_cache = (snap, {})          # snapshot never change; callers only read them)
        cache = self._weights_cache[1]
        key = (k_first, target)
        if key in cache:
            return cache[key]
        codes = self._snapshot_groups(snap, edges)
        out = []
        for k in range(k_first, min(k_first + self.pprm.max_intersections, len(self.approaches))):
            wq, wc = self._weight_table(k, target if k == k_first else None)
            out.append((wq[codes], wc[codes]))
        cache[key] = out
        return out

    def _weight_table(self, k: int, target: int | None) -> tuple[np.ndarray, np.ndarray]:
        """(queue, carry) weights at approach ``k`` of a vehicle in each (edge, lane) group seen so
        far (indexed by group number): for the through lane ``target``, or (None) the mean over
        the approach's through lanes; (0, 0) off the approach. Constant over a run: extended
        only when new groups appear."""
        tab = self._weight_tables.get((k, target))
        if tab is not None and tab[0].size == len(self._group_keys):
            return tab
        ap = self.approaches[k]
        pairs = []
        for edge, lane in self._group_keys:
            w = ap.weights(edge, lane)
            if not w:
                pairs.append((0.0, 0.0))
            elif target is not None:
                pairs.append(w.get(target, (0.0, 0.0)))
            else:
                n_thr = max(len(ap.through_lanes()), 1)
                pairs.append((sum(x[0] for x in w.values()) / n_thr, sum(x[1] for x in w.values()) / n_thr))
        tab = (np.array([q for q, _ in pairs], dtype=float), np.array([c for _, c in pairs], dtype=float))
        self._weight_tables[(k, target)] = tab
        return tab

    def _snapshot_groups(self, snap: Snapshot, edges: list[str]) -> np.ndarray:
        """Each snapshot row's (edge, lane) group number (numbers kept over the run), once per
        snapshot."""
        if self._groups_cache[0] is snap:
            return self._groups_cache[1]
        number = self._group_number
        keys = self._group_keys
        codes = []
        for key in zip(edges, snap.lane.tolist()):
            g = number.get(key)
            if g is None:
                g = number[key] = len(keys)
                keys.append(key)
            codes.append(g)
        out = np.array(codes, dtype=np.intp)
        self._groups_cache = (snap, out)
        return out

    def _windows(self, snap, edges, x0, vid, k_sig, target, horizon_end):
        lw = self._lane_weights(snap, edges, k_sig, target)
        wins = intersection_windows(
            self.signals, snap, x0, -1, horizon_end, self.qprm, self.cfg.window.close_at,
            self.cfg.window.start_margin_s, self.cfg.window.end_margin_s, self.v_free,
            ego_id=vid, max_intersections=self.pprm.max_intersections, lane_weights=lw,
            through_share=self.through_share[k_sig:k_sig + self.pprm.max_intersections])
        return [(s, w) for s, w in wins if s.pos_m - x0 <= self.cfg.control.v2i_range_m]

    def _current_target(self, edge: str, lane: int, ap: Approach) -> int | None:
        thr = ap.through_lanes()
        if edge == ap.bay_edge:
            return lane if lane in thr else None
        if edge == ap.up_edge:
            fed = [j for j in ap.feeds.get(lane, ()) if j in thr]
            return fed[0] if fed else None
        return None

    def _choose_lane(self, sim, vid, snap, edges, i, k_sig, horizon_end, t_s):
        """The through lane at the next signal with the earliest possible crossing; a lane-change
        request towards it when it beats the present one by ``control.lane_gain_s``."""
        ap = self.approaches[k_sig]
        edge, lane = edges[i], int(snap.lane[i])
        cur = self._current_target(edge, lane, ap)
        if edge not in (ap.bay_edge, ap.up_edge):
            return cur, -1
        x0, v0 = float(snap.pos_m[i]), float(snap.v_mps[i])
        v_allow = float(sim.vehicle.getAllowedSpeed(vid))
        from iptm.eco.planner import earliest_arrival_s
        te = t_s + earliest_arrival_s(ap.pos_m - x0, v0, v_allow, self.pprm.a_max_mps2)
        best, best_t, cur_t = cur, math.inf, math.inf
        for j in ap.through_lanes():
            lw = self._lane_weights(snap, edges, k_sig, j)[:1]
            w = intersection_windows([self.signals[k_sig]], snap, x0, -1, horizon_end + 200.0, self.qprm,
                                     self.cfg.window.close_at, self.cfg.window.start_margin_s,
                                     self.cfg.window.end_margin_s, self.v_free, ego_id=vid,
                                     max_intersections=1, lane_weights=lw)[0][1]
            tc = next((max(lo, te) for lo, hi in w if hi >= te), math.inf)
            if j == cur:
                cur_t = tc
            if tc < best_t - 1e-9:
                best, best_t = j, tc
        req = -1
        if best is not None and best != cur and (cur is None or cur_t - best_t >= self.cfg.control.lane_gain_s):
            idx = best if edge == ap.bay_edge else next(
                (u for u, fed in sorted(ap.feeds.items()) if best in fed), None)
            if idx is not None and idx != lane and t_s - self._last_lane_req.get(vid, -math.inf) >= 1.0:
                sim.vehicle.changeLane(vid, int(idx), self.cfg.control.lane_change_duration_s)
                self._last_lane_req[vid] = t_s
                self.n_lane_requests += 1
                req = int(idx)
            return best, req
        return cur if cur is not None else best, req

    def _plan(self, sim, vid, snap, edges, i, t_s, x0, v0, v_allow, lead, target, k_sig, horizon_end):
        p0 = time.perf_counter()
        wins = self._windows(snap, edges, x0, vid, k_sig, target, horizon_end) if k_sig is not None else []
        key = _windows_key(wins, v_allow)
        old = self.plans.get(vid)
        if (old is not None and self._lane_of_plan.get(vid) == target
                and self._still_valid(old, self._keys.get(vid), key, wins, t_s, x0, v0)
                and self._lead_consistent(self._lead_of_plan.get(vid), lead, t_s, old.t0_s)):
            self.n_kept += 1
        else:
            v_ref = None
            if old is not None and lead is not None:
                v_ref = np.interp(t_s + self.planner.tau, old.t_s, old.v_mps)
                v_ref[0] = v0
            plan = self.planner.plan(t_s, x0, v0, wins, v_max_mps=v_allow, leader=lead,
                                     v0_idm_mps=max(v_allow, v0), v_ref=v_ref)
            self.n_plans += 1
            self.n_solves += plan.n_solves
            self.n_leader_plans += lead is not None
            self.n_stop_plans += plan.stops
            self.n_slack_plans += plan.slack_max_m > 0.5
            self.plans[vid] = plan
            self._keys[vid] = key
            self._lead_of_plan[vid] = lead
            self._lane_of_plan[vid] = target
        self.plan_wall_s += time.perf_counter() - p0

    def _lead_consistent(self, old: LeadForecast | None, new: LeadForecast | None, t_s: float,
                         t_old: float) -> bool:
        """The leader is where the plan in force expected it, within ``replan_tol_pos_m`` over
        the next ``replan_max_age_s`` (the plan's remaining life), in either direction (a leader
        that outruns its forecast is a reason to replan, not only one that falls behind)."""
        if old is None and new is None:
            return True
        if old is None or new is None:
            return False
        s = np.arange(0.0, min(self.pprm.lead_horizon_s - (t_s - t_old), self.cfg.control.replan_max_age_s) + 1e-9,
                      1.0)
        x_old, _ = old.at(s + (t_s - t_old))
        x_new, _ = new.at(s)
        return bool(np.all(np.abs(x_new - x_old) <= self.cfg.control.replan_tol_pos_m))

    def _maybe_overtake(self, sim: Any, vid: str, lead: LeadForecast, v_allow: float, edge: str,
                        t_s: float) -> None:
        """Behind a leader predicted to stay slower than the vehicle's allowed speed by more than
        ``control.overtake_speed_gain_mps`` over the leader horizon (moving traffic, not a queue),
        ask for a neighbouring lane that continues the route without a further lane change (SUMO's
        best lanes: never a turn bay) and whose leader is faster; SUMO changes only when the
        target gap is safe."""
        c = self.cfg.control
        if c.overtake_speed_gain_mps <= 0 or edge.startswith(":") or sim.edge.getLaneNumber(edge) < 2:
            return
        _, vl = lead.at(np.arange(0.0, self.pprm.lead_horizon_s + 1e-9, 1.0))
        if np.min(vl) < self.qprm.stop_speed_mps or v_allow - float(np.max(vl)) < c.overtake_speed_gain_mps:
            return
        lane = sim.vehicle.getLaneIndex(vid)
        best = {int(str(b[0]).rsplit("_", 1)[1]): b for b in sim.vehicle.getBestLanes(vid)}
        for side in (1, -1):
            tgt = lane + side
            b = best.get(tgt)
            if b is None or not b[4] or int(b[3]) != 0:
                continue
            others = sim.vehicle.getLeftLeaders(vid) if side > 0 else sim.vehicle.getRightLeaders(vid)
            if any(float(sim.vehicle.getSpeed(oid)) < float(vl[0]) + 0.5 * c.overtake_speed_gain_mps
                   for oid, _ in others):
                continue
            if t_s - self._last_lane_req.get(vid, -math.inf) < 1.0:
                return
            sim.vehicle.changeLane(vid, tgt, c.lane_change_duration_s)
            self._last_lane_req[vid] = t_s
            self.n_overtake_requests += 1
            return

    def _still_valid(self, plan: Plan, old_key: tuple | None, key: tuple, wins: list, t_s: float,
                     x0: float, v0: float) -> bool:
        """Event-triggered replanning: the plan in force is kept while the vehicle tracks it
        (position and speed within tolerance, age below the limit) and the new data does not
        invalidate it: the windows are unchanged, or (for a plan that crosses) each planned
        crossing within the plan still falls inside a new green window of that signal."""
        c = self.cfg.control
        if old_key is None or t_s - plan.t0_s > c.replan_max_age_s:
            return False
        if not (abs(plan.position_at(t_s) - x0) <= c.replan_tol_pos_m
                and abs(plan.speed_at(t_s) - v0) <= c.replan_tol_speed_mps):
            return False
        if old_key == key:
            return True
        if plan.stops or old_key[0] != key[0]:
            return False
        for sig, w in wins:
            if sig.pos_m > plan.x_m[-1]:
                continue                      # beyond the plan: the next replans handle it
            tc = float(np.interp(sig.pos_m, plan.x_m, plan.t_s))
            if not any(lo <= tc <= hi for lo, hi in w):
                return False
        return True

    def _estimate_queues(self, snap: Snapshot, edges: list[str], t_s: float) -> None:
        h = self.cfg.metrics.validation_horizon_s
        e_arr = np.asarray(edges)
        for ap, sig in zip(self.approaches, self.signals):
            on_edge = e_arr == ap.bay_edge
            for li in ap.through_lanes():
                lane_id = f"{ap.bay_edge}_{li}"
                m = on_edge & (snap.lane == li) & (snap.pos_m <= sig.pos_m)
                d = sig.pos_m - snap.pos_m[m]
                order = np.argsort(d, kind="stable")
                d, v = d[order], snap.v_mps[m][order]
                if d.size == 0:
                    self._queue_rows.append((t_s, lane_id, sig.name, 0.0, 0.0, h))
                    continue
                cr = predict_crossings(sig, t_s, d, v, self.qprm, v_free_mps=self.v_free)
                now = queue_length_m(cr, sig, t_s, t_s, d, v, self.qprm)
                fut = queue_length_m(cr, sig, t_s, t_s + h, d, v, self.qprm)
                self._queue_rows.append((t_s, lane_id, sig.name, now, fut, h))

    def on_end(self, sim: Any) -> None:
        log.info("eco hook: %d plans solved (%d QPs), %d kept (still valid), planning (windows + QPs) "
                 "%.1f s, %d stop plans, %d with slack, %d lane requests, %d overtake requests; hook "
                 "total %.1f s", self.n_plans, self.n_solves, self.n_kept, self.plan_wall_s,
                 self.n_stop_plans, self.n_slack_plans, self.n_lane_requests, self.n_overtake_requests,
                 self.hook_wall_s)

    # -- results -------------------------------------------------------------------------------
    def plan_table(self) -> pd.DataFrame:
        return pd.DataFrame(self._plan_rows, columns=PLAN_COLUMNS)

    def observations(self) -> pd.DataFrame:
        df = pd.DataFrame(self._obs_rows, columns=OBS_COLUMNS)
        return df.astype({"veh_id": "string", "edge": "string", "leader_id": "string",
                          "signal_state": "string", "controlled": bool, "plan_stops": bool})

    def leader_checks(self) -> pd.DataFrame:
        return pd.DataFrame(self._lead_rows, columns=LEADER_COLUMNS).astype(
            {"veh_id": "string", "leader_id": "string", "leader_queued": bool})

    def queue_estimates(self) -> pd.DataFrame:
        return pd.DataFrame(self._queue_rows, columns=QUEUE_EST_COLUMNS)

    def stats(self) -> dict[str, Any]:
        ticks = self.n_plans + self.n_kept
        return {"n_plans": self.n_plans, "n_qp_solves": self.n_solves, "plan_wall_s": round(self.plan_wall_s, 3),
                "plan_ms_per_tick": round(1e3 * self.plan_wall_s / max(ticks, 1), 3),
                "hook_wall_s": round(self.hook_wall_s, 3), "n_stop_plans": self.n_stop_plans,
                "n_plans_with_slack": self.n_slack_plans, "n_plans_kept": self.n_kept,
                "n_leader_plans": self.n_leader_plans, "n_lane_requests": self.n_lane_requests,
                "n_overtake_requests": self.n_overtake_requests}
