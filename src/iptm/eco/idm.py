"""SUMO's Intelligent Driver Model as a predictor: where the vehicles ahead of an eco vehicle will
be over the next seconds, stepped exactly as SUMO steps them.

What an eco vehicle knows (V2V BSMs and SPaT): position, speed and lane of the connected vehicles
ahead of it, and the fixed-time signal timing. What it assumes: every vehicle drives SUMO's IDM
(``MSCFModel_IDM::_v``, Eclipse SUMO 1.x): per simulation step of ``dt`` the speed is integrated
in ``n = dt / stepping`` sub-steps of

    a = a_max (1 - (v / v_des)^delta - (s* / s)^2),   s* = s0 + v T + v (v - v_lead) / (2 sqrt(a_max b)),

with the leader's speed held over the step and the gap shrinking by the closing speed; a red stop
line is a standing obstacle without minimum gap (``stopSpeed``), a free road the same formula with
``s`` infinite (``freeSpeed``); the new speed stays within ``[v - b_max dt, v + a_max dt]`` (SUMO's
``minNextSpeed`` / ``maxNextSpeed``), and positions advance with the new speed (SUMO's default
semi-implicit Euler update). At yellow a vehicle stops if it can with its deceleration ``b``
(brake gap ``v^2 / 2b``), else it drives on, as SUMO's junction logic does; at green the through
movement is free (it has priority).

:func:`predict_platoon` steps a whole lane platoon at once (each vehicle behind the one ahead of
it, the first behind the signals), so a queued leader starts when the queue in front of it has
moved off, not at a guessed restart rate. Not foreseen: lane changes into or out of the lane,
vehicles that will turn, and new arrivals. Its error against the simulation's own trajectories
is measured in every eco run (``iptm.eco.sumo_hook``, ``tables/eco_leader_error.csv``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class IdmParams:
    """The car-following model of the corridor (``conf/traffic`` ``car_following``)."""
    accel_mps2: float
    delta: float
    tau_s: float
    min_gap_m: float
    decel_mps2: float = 4.5
    length_m: float = 5.0
    stepping_s: float = 0.25          # SUMO's IDM ``stepping`` default


def idm_accel(prm: IdmParams, v, gap_m, v_lead, v_des) -> np.ndarray:
    """Continuous IDM acceleration at bumper gap ``gap_m`` (s0 included in s*) behind a leader at
    ``v_lead``; ``gap_m = inf`` is the free road."""
    v = np.asarray(v, float)
    s_star = prm.min_gap_m + np.maximum(0.0, v * prm.tau_s + v * (v - v_lead)
                                        / (2.0 * np.sqrt(prm.accel_mps2 * prm.decel_mps2)))
    inter = np.where(np.isfinite(gap_m), (s_star / np.maximum(gap_m, 1e-3)) ** 2, 0.0)
    return prm.accel_mps2 * (1.0 - (v / np.maximum(v_des, 1e-3)) ** prm.delta - inter)


def idm_step_speed(prm: IdmParams, dt_s: float, v, gap_m, v_lead, v_des, min_gap: bool = True) -> np.ndarray:
    """SUMO's ``_v``: the next speed after one step of ``dt_s`` at bumper gap ``gap_m`` behind a
    leader at ``v_lead`` (``min_gap=False``: a stop line, s0 left out of s*)."""
    n = max(1, int(dt_s / prm.stepping_s + 0.5))
    v = np.asarray(v, float).copy()
    gap = np.asarray(gap_m, float).copy()
    s0 = prm.min_gap_m if min_gap else 0.0
    two = 2.0 * np.sqrt(prm.accel_mps2 * prm.decel_mps2)
    for _ in range(n):
        s = np.maximum(0.0, v * prm.tau_s + v * (v - v_lead) / two) + s0
        gap = np.maximum(gap, 1e-6)
        acc = prm.accel_mps2 * (1.0 - (v / np.maximum(v_des, 1e-6)) ** prm.delta - (s * s) / (gap * gap))
        v = np.maximum(0.0, v + acc * dt_s / n)
        gap = gap - np.maximum(0.0, (v - v_lead) * dt_s / n)
    return v


@dataclass(frozen=True)
class Signal:
    """A stop line on the route with its fixed-time plan (times absolute, see SignalTiming)."""
    pos_m: float
    cycle_s: float
    red_onset_s: float
    red_s: float
    green_s: float
    stop_offset_m: float = 0.0        # where the first vehicle stands, this short of the line

    def state(self, t_s: float) -> str:
        ph = (t_s - self.red_onset_s) % self.cycle_s
        if ph < self.red_s:
            return "r"
        return "g" if ph < self.red_s + self.green_s else "y"


@dataclass(frozen=True)
class Platoon:
    """Predicted trajectories of a platoon: ``x_m[k, j]``, ``v_mps[k, j]`` at ``t0 + k dt``
    (k = 0 is the present) of vehicle ``j`` (0 = the front of the platoon)."""
    t0_s: float
    dt_s: float
    x_m: np.ndarray
    v_mps: np.ndarray
    length_m: np.ndarray


# the non-green signals at time t, per signal set: the forecasts of one step, and of the next
# steps, share most of their times (bounded: cleared when full)
_PHASES: dict[tuple[Signal, ...], dict[float, list[tuple[float, float, bool]]]] = {}


def predict_platoon(prm: IdmParams, t0_s: float, x_m: Sequence[float], v_mps: Sequence[float],
                    v_des_mps: Sequence[float] | float, horizon_s: float, signals: Sequence[Signal] = (),
                    lengths_m: Sequence[float] | float | None = None, dt_s: float = 1.0,
                    front: tuple[float, float] | None = None) -> Platoon:
    """Step the lane platoon ``x_m`` (front positions along the route, any order) forward for
    ``horizon_s`` in SUMO steps of ``dt_s``; each vehicle follows the one ahead of it (the first:
    ``front``, a vehicle known only by its rear position and speed, held at constant speed; none:
    a free road) and stops at red, and at yellow when it can. Returned front first."""
    x0 = np.asarray(x_m, float)
    order = np.argsort(-x0, kind="stable")            # front first
    n = x0.size
    x = [float(q) for q in x0[order]]
    v = [float(q) for q in np.asarray(v_mps, float)[order]]
    vd = [float(q) for q in np.broadcast_to(np.asarray(v_des_mps, float), (n,))[order]]
    ln = [float(q) for q in np.broadcast_to(np.asarray(prm.length_m if lengths_m is None else lengths_m, float),
                                            (n,))[order]]
    steps = int(round(horizon_s / dt_s))
    xs = np.empty((steps + 1, n))
    vs = np.empty((steps + 1, n))
    xs[0], vs[0] = x, v
    sigs = sorted(signals, key=lambda s: s.pos_m)
    a_max, b, delta, tau, s0 = prm.accel_mps2, prm.decel_mps2, prm.delta, prm.tau_s, prm.min_gap_m
    two = 2.0 * math.sqrt(a_max * b)
    it = max(1, int(dt_s / prm.stepping_s + 0.5))
    fx, fv = (front if front is not None else (math.inf, 0.0))
    h = dt_s / it

    def step(v_: float, gap: float, v_lead: float, vd_: float, s0_: float) -> float:
        # idm_step_speed's sub-steps on Python floats, with vd_ = max(v_des, 1e-6): the same
        # operations in the same order (the platoon loop's inner call)
        for _ in range(it):
            s = v_ * tau + v_ * (v_ - v_lead) / two
            s = (s if s > 0.0 else 0.0) + s0_
            if gap < 1e-6:
                gap = 1e-6
            acc = a_max * (1.0 - (v_ / vd_) ** delta - (s * s) / (gap * gap))
            v_ = v_ + acc * h
            if v_ < 0.0:
                v_ = 0.0
            close = (v_ - v_lead) * h
            if close > 0.0:
                gap -= close
        return v_

    phases = _PHASES.get(tuple(sigs))
    if phases is None or len(phases) > 100_000:
        phases = _PHASES[tuple(sigs)] = {}
    brake = 2.0 * b
    lo_drop = b * dt_s
    hi_rise = a_max * dt_s
    v_new = [0.0] * n
    for k in range(steps):
        t = t0_s + k * dt_s
        # the signals not green over [t, t + dt), nearest first (only the next one ahead matters)
        red_or_yellow = phases.get(t)
        if red_or_yellow is None:
            red_or_yellow = phases[t] = [(sg.pos_m, sg.stop_offset_m, st == "r") for sg in sigs
                                         for st in (sg.state(t),) if st != "g"]
        for j in range(n):
            vj = v[j]
            xj = x[j]
            vdj = vd[j]
            vdm = max(vdj, 1e-6)
            if j == 0:
                lr, lv = fx, fv
            else:
                lr, lv = x[j - 1] - ln[j - 1], v[j - 1]
            if math.isfinite(lr):
                vn = step(vj, lr - xj, lv, vdm, s0)
            else:
                vn = math.inf
            # free road (SUMO freeSpeed): IDM towards v_des, from above through its secure gap
            if vj <= vdj:
                vf = step(vj, 1e6, vdj, vdm, 0.0)
            else:
                sec = max(vj * tau + vj * vj / two, 1e-3)
                vf = max(step(vj, sec, 0.0, vdm, 0.0), vdj)
            vn = min(vn, vf)
            for pos, off, red in red_or_yellow:
                d = pos - xj
                if d <= 0.0:
                    continue
                d -= off
                if red or d >= vj * vj / brake:
                    # SUMO's stopSpeed; a stop is never overrun (the position update stays short of it)
                    vs_ = 0.0 if d < 0.01 else min(step(vj, d, 0.0, vdm, 0.0), (d - 0.01) / dt_s)
                    vn = min(vn, vs_)
                break                                  # only the next signal ahead matters
            lo = max(vj - lo_drop, 0.0)
            hi = vj + hi_rise
            v_new[j] = lo if vn < lo else (hi if vn > hi else vn)
        for j in range(n):
            v[j] = v_new[j]
            x[j] += v_new[j] * dt_s
        fx += fv * dt_s
        xs[k + 1], vs[k + 1] = x, v
    return Platoon(t0_s=t0_s, dt_s=dt_s, x_m=xs, v_mps=vs, length_m=np.asarray(ln, float))


def legacy_displacement(s: np.ndarray, v_mps: float, a_mps2: float, start_in_s: float | None,
                        start_accel_mps2: float, v_free_mps: float, accel_horizon_s: float = 2.0):
    """The leader predictor the planner used before this module (kept as the reference of the
    leader-error table): a moving leader keeps its acceleration for ``accel_horizon_s`` (stopping
    at zero speed) and then its speed; a standing one waits ``start_in_s`` (the discharge wave from
    green onset) and then accelerates at ``start_accel_mps2`` to ``v_free_mps``. Returns the
    displacement and the speed at each ``s``."""
    s = np.asarray(s, float)
    if start_in_s is not None:
        u = np.maximum(s - start_in_s, 0.0)
        t_acc = v_free_mps / start_accel_mps2
        ua = np.minimum(u, t_acc)
        x = 0.5 * start_accel_mps2 * ua * ua + v_free_mps * np.maximum(u - t_acc, 0.0)
        return x, start_accel_mps2 * ua
    ta = accel_horizon_s
    if a_mps2 < 0 and v_mps + a_mps2 * ta < 0:
        ta = v_mps / -a_mps2
    t1 = np.minimum(s, ta)
    v1 = max(v_mps + a_mps2 * ta, 0.0)
    x = v_mps * t1 + 0.5 * a_mps2 * t1 * t1 + v1 * np.maximum(s - ta, 0.0)
    return x, np.where(s < ta, v_mps + a_mps2 * s, v1)
