"""Queue and green-window estimation from SPaT and connected-vehicle (BSM-like) snapshots.

What a connected vehicle can know: the fixed-time signal timing of each intersection (SPaT) and,
from Basic Safety Messages, the position along the route, the speed and the lane of the connected
vehicles on the approach. Nothing here reads a simulator's internal queue counters.

Model (a documented simplification of Wu and Liu's shockwave profile model, SPM):

* Each connected vehicle ``j`` ahead of the eco vehicle in its lane, ordered from the stop line
  upstream, has a free arrival time at the stop line ``a_j``: the time to cover its distance
  ``d_j`` accelerating at ``accel_mps2`` from its speed up to the free-flow speed (so a vehicle
  pulling away from a queue is not projected at its momentary low speed); a vehicle slower than
  ``stop_speed_mps`` is standing in the queue (``a_j = t_now``).
* Vehicles are served first-in first-out at the saturation headway ``h``: the predicted stop-line
  crossing is ``c_j = max(a_j, c_{j-1} + h)``; if that instant is not in a green interval (the
  discharge continues until red onset), or the vehicle reached the stop line during red, it
  waits and crosses at ``g + l_s + h`` (first of a new queue) or later. With ``n`` vehicles
  queued at green onset ``g`` the ``n``-th therefore crosses at ``g + l_s + n h`` (HCM start-up
  lost time ``l_s`` plus ``n`` saturation headways), which is the point-queue form of the SPM's
  discharge at saturation flow.
* Spatial queue (for the queue-length estimate): a delayed vehicle with rank ``n`` in its cycle's
  queue stands with its rear ``n * L_jam`` from the stop line, from the time it reaches that
  position until the SPM discharge wave (speed ``w2``) reaches it, ``g + (n - 1) L_jam / w2``.
  The queue length at a time is the rear of the farthest standing vehicle.
* The green window of the eco vehicle at an intersection is, for each green interval ``[g, e)``,
  ``[max(g + m_s, c_last + h), e - m_e]``: it opens when the last vehicle ahead has crossed
  (the queue has discharged) and closes at yellow (or red) onset, less margins. Downstream
  intersections use the same model with each vehicle's arrival propagated from its predicted
  crossing upstream at free-flow speed.

Simplifications, stated: fixed-time signals (the corridor's are), FIFO within a lane (lane changes
after the snapshot and vehicles entering from side streets are not foreseen), and a point queue
for crossing times with the spatial queue used only for the queue-length estimate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Literal, Mapping, Sequence

import numpy as np

from iptm.config.schema import ConfigError
from iptm.eco.config import QueueModel


@dataclass(frozen=True)
class SignalTiming:
    """Fixed-time signal of one intersection for the ego direction.

    One cycle, starting at a red onset: red ``[0, red_s)``, green ``[red_s, red_s + green_s)``,
    yellow ``[red_s + green_s, cycle_s)``. ``red_onset_s`` is the absolute simulation time of one
    red onset (any one: the pattern repeats every ``cycle_s``)."""

    name: str
    pos_m: float
    cycle_s: float
    red_onset_s: float
    red_s: float
    green_s: float
    yellow_s: float

    def __post_init__(self):
        if not self.cycle_s > 0:
            raise ConfigError(f"signal {self.name!r}: cycle_s={self.cycle_s} must be > 0")
        for key in ("red_s", "green_s", "yellow_s"):
            if getattr(self, key) < 0:
                raise ConfigError(f"signal {self.name!r}: {key}={getattr(self, key)} must be >= 0")
        total = self.red_s + self.green_s + self.yellow_s
        if abs(total - self.cycle_s) > 1e-6:
            raise ConfigError(
                f"signal {self.name!r}: red_s + green_s + yellow_s = {total} must equal "
                f"cycle_s = {self.cycle_s}")

    @classmethod
    def from_record(cls, rec: Mapping) -> "SignalTiming":
        """From one entry of ``RES/traffic/signals.json``'s ``intersections`` list. There
        ``red_onset_s`` is the time of the ego direction's red onset within the cycle with the
        tlLogic offset already included (``(offset_s + green_s + yellow_s) mod cycle_s``: the main
        green starts at the offset), so the absolute red onsets are ``red_onset_s + n cycle_s``."""
        keys = ("name", "pos_m", "cycle_s", "red_onset_s", "red_s", "green_s", "yellow_s")
        missing = [k for k in keys if k not in rec]
        if missing:
            raise ConfigError(f"signal record {dict(rec)!r} lacks {missing}; required: "
                              f"{', '.join(keys)}")
        return cls(name=str(rec["name"]), pos_m=float(rec["pos_m"]), cycle_s=float(rec["cycle_s"]),
                   red_onset_s=float(rec["red_onset_s"]), red_s=float(rec["red_s"]),
                   green_s=float(rec["green_s"]), yellow_s=float(rec["yellow_s"]))

    def phase_s(self, t_s: float) -> float:
        """Time since the last red onset, in [0, cycle_s)."""
        return (t_s - self.red_onset_s) % self.cycle_s

    def state(self, t_s: float) -> str:
        """'r', 'g' or 'y' at time t_s."""
        ph = self.phase_s(t_s)
        if ph < self.red_s:
            return "r"
        return "g" if ph < self.red_s + self.green_s else "y"

    def greens(self, t_from_s: float, t_to_s: float,
               close_at: Literal["yellow_onset", "red_onset"] = "red_onset") -> list[tuple[float, float]]:
        """Green intervals ``(g, e)`` overlapping ``[t_from_s, t_to_s]``, ``e`` at yellow or red
        onset; ``g`` may lie before ``t_from_s`` (the current green)."""
        if self.green_s <= 0:
            return []
        n0 = math.floor((t_from_s - self.red_onset_s) / self.cycle_s) - 1
        out = []
        n = n0
        while True:
            r0 = self.red_onset_s + n * self.cycle_s
            g = r0 + self.red_s
            e = g + self.green_s + (self.yellow_s if close_at == "red_onset" else 0.0)
            if g > t_to_s:
                break
            if e > t_from_s:
                out.append((g, e))
            n += 1
        return out

    def reds(self, t_from_s: float, t_to_s: float) -> list[tuple[float, float]]:
        """Red intervals (red onset, green onset) overlapping ``[t_from_s, t_to_s]``."""
        n = math.floor((t_from_s - self.red_onset_s) / self.cycle_s) - 1
        out = []
        while True:
            r0 = self.red_onset_s + n * self.cycle_s
            if r0 > t_to_s:
                break
            if r0 + self.red_s > t_from_s and self.red_s > 0:
                out.append((r0, r0 + self.red_s))
            n += 1
        return out


@dataclass(frozen=True)
class Crossings:
    """Predicted stop-line crossings of the vehicles ahead (ordered from the stop line)."""

    arrival_s: np.ndarray   # free arrival at the stop line
    crossing_s: np.ndarray  # predicted crossing
    queued: np.ndarray      # bool: stands in a queue before crossing
    rank: np.ndarray        # int: 1-based position in its cycle's queue (0 if not queued)
    green_s: np.ndarray     # green onset of the interval it crosses in


def _green_containing(sig: SignalTiming, t: float, pass_s: float = 0.0) -> tuple[float, float] | None:
    """The green interval ``(g, e)`` a crossing at ``t`` falls in: from green onset to yellow
    onset plus ``pass_s`` (a discharging vehicle too close to stop at yellow onset still
    crosses; one that can stop does, as SUMO's drivers do); None in red and the rest of yellow."""
    # sig.greens(t - pass_s, t, "yellow_onset") scanned in place (this is the crossing loop's
    # inner call): the same onsets, the same arithmetic, the first interval that contains t
    if sig.green_s <= 0:
        return None
    t_from = t - pass_s
    n = math.floor((t_from - sig.red_onset_s) / sig.cycle_s) - 1
    while True:
        g = sig.red_onset_s + n * sig.cycle_s + sig.red_s
        if g > t:
            return None
        e = g + sig.green_s + 0.0
        if e > t_from:
            e = min(e + pass_s, g + sig.green_s + sig.yellow_s)
            if g <= t < e:
                return g, e
        n += 1


def _next_green(sig: SignalTiming, t: float) -> tuple[float, float]:
    for g, e in sig.greens(t, t + 2 * sig.cycle_s, "red_onset"):
        if g >= t:
            return g, e
    raise ConfigError(f"signal {sig.name!r} has no green (green_s={sig.green_s})")


def free_arrival_s(t_now_s: float, dist_m: np.ndarray, v_mps: np.ndarray, prm: QueueModel,
                   v_free_mps: float | None) -> np.ndarray:
    """Free stop-line arrival of each vehicle: standing ones are at the queue now; moving ones
    accelerate at ``accel_mps2`` up to ``v_free_mps`` (closed form), or, without a free-flow
    speed, keep their speed (floored at ``v_min_approach_mps``)."""
    d = np.asarray(dist_m, dtype=float)
    v = np.asarray(v_mps, dtype=float)
    standing = v < prm.stop_speed_mps
    if v_free_mps is None:
        tt = d / np.maximum(v, prm.v_min_approach_mps)
    else:
        a, vf = prm.accel_mps2, float(v_free_mps)
        v = np.maximum(v, 1e-3)
        vv = np.minimum(v, vf)
        d_acc = (vf**2 - vv**2) / (2 * a)
        t_short = (-vv + np.sqrt(vv**2 + 2 * a * d)) / a
        t_long = (vf - vv) / a + (d - d_acc) / vf
        tt = np.where(v >= vf, d / v, np.where(d <= d_acc, t_short, t_long))
    return np.where(standing, t_now_s, t_now_s + tt)


def predict_crossings(sig: SignalTiming, t_now_s: float, dist_m: Sequence[float],
                      v_mps: Sequence[float], prm: QueueModel,
                      arrival_s: Sequence[float] | None = None,
                      v_free_mps: float | None = None,
                      weights: Sequence[float] | None = None) -> Crossings:
    """Predicted crossing of each vehicle ahead, ordered by distance to the stop line (ascending).

    ``dist_m``: distance of each vehicle's front to the stop line (>= 0); ``v_mps``: its speed.
    ``arrival_s`` (optional) replaces the free arrival computed from distance and speed (used to
    propagate predictions to downstream intersections); ``v_free_mps`` enables the accelerating
    projection of :func:`free_arrival_s`. ``weights``: the probability that each vehicle queues
    in the lane considered (:mod:`iptm.eco.lanes`; default 1): a vehicle holds the stop line for
    ``weight x sat_headway_s``, so the crossings are the expected discharge of the lane."""
    d = np.asarray(dist_m, dtype=float)
    v = np.asarray(v_mps, dtype=float)
    if d.shape != v.shape:
        raise ValueError(f"dist_m has shape {d.shape}, v_mps has {v.shape}; they must match")
    if d.size and (np.any(np.diff(d) < 0) or d[0] < 0):
        raise ValueError("dist_m must be >= 0 and sorted ascending (nearest the stop line first)")
    n = d.size
    standing = v < prm.stop_speed_mps
    if arrival_s is None:
        a = free_arrival_s(t_now_s, d, v, prm, v_free_mps)
    else:
        a = np.asarray(arrival_s, dtype=float)
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != d.shape:
        raise ValueError(f"weights has shape {w.shape}, dist_m has {d.shape}; they must match")
    h0, ls, yp = prm.sat_headway_s, prm.startup_lost_s, prm.yellow_pass_s
    c = np.empty(n)
    queued = np.zeros(n, dtype=bool)
    rank = np.zeros(n, dtype=int)
    gon = np.empty(n)
    prev_c = -math.inf
    prev_rank, prev_g = 0, math.nan
    # the loop on Python floats (the same values as the arrays' float64, faster to index)
    a_l, w_l, st_l = a.tolist(), w.tolist(), standing.tolist()
    for j in range(n):
        h = w_l[j] * h0
        t = max(a_l[j], prev_c + h)
        ge = _green_containing(sig, t, yp)
        if ge is None:                      # reaches the line in red/after discharge: waits
            g, _ = _next_green(sig, t)
            t = max(g + ls + h, prev_c + h)
            ge = _green_containing(sig, t, yp)
            if ge is None:                  # the queue did not clear in this green
                g, _ = _next_green(sig, t)
                t = g + ls + h
                ge = (g, g)
        elif st_l[j] and a_l[j] < ge[0] + ls + h:  # standing at green onset: start-up lost time
            t = max(t, ge[0] + ls + h)
        c[j] = t
        gon[j] = ge[0]
        is_q = bool(st_l[j] or t > a_l[j] + prm.delay_tol_s)
        queued[j] = is_q
        if is_q:
            rank[j] = prev_rank + 1 if (prev_rank > 0 and prev_g == ge[0]) else 1
            prev_rank, prev_g = rank[j], ge[0]
        else:
            prev_rank, prev_g = 0, ge[0]
        prev_c = t
    return Crossings(arrival_s=a, crossing_s=c, queued=queued, rank=rank, green_s=gon)


def green_windows(sig: SignalTiming, t_now_s: float, t_to_s: float, last_crossing_s: float,
                  prm: QueueModel, close_at: Literal["yellow_onset", "red_onset"],
                  start_margin_s: float, end_margin_s: float) -> list[tuple[float, float]]:
    """Green windows ``(lo, hi)`` of the eco vehicle between ``t_now_s`` and ``t_to_s``.

    ``last_crossing_s``: predicted crossing of the last vehicle ahead in its lane (``-inf`` if
    none). A window opens once the queue ahead has discharged (``last + h``) and never before
    green onset plus margin; it closes at ``close_at`` less ``end_margin_s``."""
    out = []
    for g, e in sig.greens(t_now_s, t_to_s, close_at):
        lo = max(g + start_margin_s, last_crossing_s + prm.sat_headway_s, t_now_s)
        hi = e - end_margin_s
        if hi > lo:
            out.append((lo, hi))
    return out


def queue_length_m(cr: Crossings, sig: SignalTiming, t_now_s: float, t_s: float,
                   dist_m: Sequence[float], v_mps: Sequence[float], prm: QueueModel) -> float:
    """Estimated queue length (stop line to the rear of the farthest standing vehicle) at time
    ``t_s >= t_now_s`` from the crossing prediction of one lane. At ``t_s = t_now_s`` this is the
    nowcast from the standing vehicles in the snapshot; later times use the SPM queue growth
    (vehicles reach their queue position) and the discharge wave."""
    # on Python floats (the same values as the float64 arrays, faster to index one by one)
    d = np.asarray(dist_m, dtype=float).tolist()
    v = np.asarray(v_mps, dtype=float).tolist()
    L, w2 = prm.jam_spacing_m, prm.discharge_wave_mps
    best = 0.0
    rank, green = cr.rank.tolist(), cr.green_s.tolist()
    for j in np.flatnonzero(cr.queued).tolist():
        n = int(rank[j])
        pos_rear = n * L
        stand_pos = (n - 1) * L       # front of the vehicle when standing
        if v[j] < prm.stop_speed_mps:
            join = t_now_s
        else:
            join = t_now_s + max(0.0, d[j] - stand_pos) / max(v[j], prm.v_min_approach_mps)
        start = green[j] + (n - 1) * L / w2
        if join <= t_s < max(start, join):
            best = max(best, pos_rear)
    return best


@dataclass(frozen=True)
class Snapshot:
    """BSM-like snapshot of connected vehicles: position along the ego route, speed, lane index
    (0 = rightmost) and id. Vehicles not on the ego route are left out by the caller."""

    t_s: float
    veh_id: tuple[str, ...]
    pos_m: np.ndarray
    v_mps: np.ndarray
    lane: np.ndarray

    @classmethod
    def build(cls, t_s: float, veh_id: Iterable[str], pos_m, v_mps, lane) -> "Snapshot":
        ids = tuple(veh_id)
        p = np.asarray(pos_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        ln = np.asarray(lane, dtype=int)
        if not (len(ids) == p.size == v.size == ln.size):
            raise ValueError(f"snapshot arrays differ in length: ids {len(ids)}, pos {p.size}, "
                             f"v {v.size}, lane {ln.size}")
        return cls(t_s, ids, p, v, ln)

    def rows_of(self, veh_id: str) -> list[int]:
        """Rows of ``veh_id`` in the snapshot (none or one; an id index built once per snapshot)."""
        index = self.__dict__.get("_rows")
        if index is None:
            index = {vid: [i] for i, vid in enumerate(self.veh_id)}
            if len(index) < len(self.veh_id):          # an id listed twice: every row of it
                index = {}
                for i, vid in enumerate(self.veh_id):
                    index.setdefault(vid, []).append(i)
            object.__setattr__(self, "_rows", index)
        return index.get(veh_id, [])


def intersection_windows(signals: Sequence[SignalTiming], snap: Snapshot, ego_pos_m: float,
                         ego_lane: int, t_to_s: float, prm: QueueModel,
                         close_at: Literal["yellow_onset", "red_onset"], start_margin_s: float,
                         end_margin_s: float, v_free_mps: float, ego_id: str | None = None,
                         max_intersections: int = 3,
                         lane_weights: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                         through_share: Sequence[float] | None = None,
                         ) -> list[tuple[SignalTiming, list[tuple[float, float]]]]:
    """Green windows of the eco vehicle at the next ``max_intersections`` signals ahead.

    The vehicles considered at each signal are those ahead of the ego that are heard (within
    ``bsm_range_m`` of the signal's roadside unit or of the ego), each with the probability that
    it queues in the ego's stop-line lane there: ``lane_weights[i] = (queue, carry)``, arrays over
    the snapshot's vehicles for the i-th signal ahead (:mod:`iptm.eco.lanes`); without them, a
    vehicle counts fully when it is in lane ``ego_lane`` and not at all otherwise. Each vehicle's
    arrival at the following signal is its predicted crossing plus the spacing at
    ``v_free_mps``; it is carried there with its ``carry`` weight (turners do not arrive), and from
    there on with the signal's ``through_share`` (default 1)."""
    ahead_sigs = [s for s in sorted(signals, key=lambda s: s.pos_m) if s.pos_m > ego_pos_m]
    ahead_sigs = ahead_sigs[:max_intersections]
    mask = snap.pos_m > ego_pos_m
    if ego_id is not None:
        mask[snap.rows_of(ego_id)] = False
    pos = snap.pos_m[mask]
    v = snap.v_mps[mask]
    out = []
    # vehicles upstream of the signal being processed: their arrival there and weight
    carried_arr = np.empty(0)
    carried_w = np.empty(0)
    prev_pos = ego_pos_m
    for i, s in enumerate(ahead_sigs):
        if lane_weights is None:
            wq_all = (snap.lane[mask] == ego_lane).astype(float)
            wc_all = wq_all
        else:
            wq_all = np.asarray(lane_weights[i][0], float)[mask]
            wc_all = np.asarray(lane_weights[i][1], float)[mask]
        heard = (pos >= s.pos_m - prm.bsm_range_m) | (pos <= ego_pos_m + prm.bsm_range_m)
        seg = (pos > prev_pos) & (pos <= s.pos_m) & heard & (wq_all > 0)
        d_seg = s.pos_m - pos[seg]
        v_seg = v[seg]
        a_seg = free_arrival_s(snap.t_s, d_seg, v_seg, prm, v_free_mps)
        # carried vehicles are upstream of the segment's vehicles (they were behind them)
        d_all = np.concatenate([d_seg, np.full(carried_arr.size, s.pos_m - prev_pos)])
        v_all = np.concatenate([v_seg, np.full(carried_arr.size, v_free_mps)])
        a_all = np.concatenate([a_seg, carried_arr])
        w_all = np.concatenate([wq_all[seg], carried_w])
        c_all = np.concatenate([wc_all[seg], carried_w * (through_share[i] if through_share else 1.0)])
        order = np.lexsort((a_all, d_all))
        cr = predict_crossings(s, snap.t_s, d_all[order], v_all[order], prm, a_all[order],
                               weights=w_all[order])
        last = float(cr.crossing_s.max()) if cr.crossing_s.size else -math.inf
        out.append((s, green_windows(s, snap.t_s, t_to_s, last, prm, close_at, start_margin_s,
                                     end_margin_s)))
        nxt = [x for x in ahead_sigs if x.pos_m > s.pos_m]
        if nxt:
            gap = nxt[0].pos_m - s.pos_m
            keep = c_all[order] > 0
            carried_arr = cr.crossing_s[keep] + gap / v_free_mps
            carried_w = c_all[order][keep]
            ordc = np.argsort(carried_arr, kind="stable")      # they leave in crossing order
            carried_arr, carried_w = carried_arr[ordc], carried_w[ordc]
        prev_pos = s.pos_m
    return out
