"""Lanes of the ego route's signal approaches: which stop-line lane a connected vehicle will queue
in, and whether it goes on through the signal.

A BSM tells the lane index a vehicle is in, not where it is going. Edges of one approach can
have different lane counts (a two-lane link, then a three-lane bay before the stop line whose
outer lanes may be turn-only), so a lane index means nothing across edges. Each approach is
described by its connections (as ``netconvert`` built them): which bay lanes each upstream lane
feeds, and which directions each bay lane serves. From these and the approach's turning
fractions (public counts, ``conf/traffic``), every (edge, lane) of the approach gets, per
through lane at the stop line, two weights:

* ``queue``: the probability that a vehicle there stands in that through lane's queue;
* ``carry``: the probability that it stands there *and* goes on through the signal (a right
  turner in a shared through-right lane delays the queue but does not reach the next signal).

Assumptions (stated, not measured per vehicle): the approach's volume splits evenly over the
upstream lanes, turners use the lanes that serve their turn, a lane that feeds several through
lanes splits evenly between them, and a through vehicle in a lane that leads only to a turn bay
merges into the neighbouring through lane. The eco vehicle itself knows its route: it chooses its
through lane (:meth:`Approach.through_lanes`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence


@dataclass(frozen=True)
class Approach:
    """One signal approach of the ego route. ``feeds[i]``: bay lanes that upstream lane ``i``
    continues into; ``dirs[j]``: directions ('s', 'r', 'l') served by bay lane ``j``;
    ``f_left`` / ``f_right``: turning fractions of the ego approach at this signal."""
    signal: str
    pos_m: float
    bay_edge: str
    up_edge: str | None
    feeds: Mapping[int, tuple[int, ...]]
    dirs: Mapping[int, frozenset[str]]
    f_left: float
    f_right: float
    _w: dict = field(default_factory=dict, compare=False, repr=False)

    def through_lanes(self) -> tuple[int, ...]:
        return tuple(sorted(j for j, d in self.dirs.items() if "s" in d))

    def _p_turn(self, move: str, lane_share: float) -> float:
        """P(vehicle turns ``move`` | it is in a lane serving that turn) for a lane carrying
        ``lane_share`` of the approach volume."""
        f = self.f_left if move == "l" else self.f_right
        return min(1.0, f / max(lane_share, 1e-9))

    def weights(self, edge: str, lane: int) -> dict[int, tuple[float, float]]:
        """{through lane j at the stop line: (queue weight, carry weight)} of a vehicle on
        ``edge`` (the bay or the upstream edge of this approach) in lane ``lane``."""
        key = (edge, lane)
        if key in self._w:
            return self._w[key]
        thr = self.through_lanes()
        out: dict[int, tuple[float, float]] = {}
        if edge == self.bay_edge:
            d = self.dirs.get(lane, frozenset())
            if "s" in d:
                share = 1.0 / max(len(self.feeds) or len(thr), 1)
                p_r = self._p_turn("r", share) if "r" in d else 0.0
                p_l = self._p_turn("l", share) if "l" in d else 0.0
                out[lane] = (1.0, max(0.0, 1.0 - p_r - p_l))
        elif edge == self.up_edge:
            share = 1.0 / max(len(self.feeds), 1)
            fed = self.feeds.get(lane, ())
            thr_fed = [j for j in fed if "s" in self.dirs.get(j, frozenset())]
            turns = {m for j in fed for m in self.dirs.get(j, frozenset()) if m in "rl"}
            p_turn = sum(self._p_turn(m, share) for m in turns)
            p_thr = max(0.0, 1.0 - p_turn)
            if thr_fed:
                # a shared through-turn lane holds its turners in the queue too
                shared = [j for j in thr_fed if self.dirs[j] & {"r", "l"}]
                for j in thr_fed:
                    wq = (p_thr + (p_turn if j in shared else 0.0)) / len(thr_fed)
                    out[j] = (wq, p_thr / len(thr_fed))
            elif thr:
                # only a turn bay ahead: its through vehicles merge into the nearest through lane
                j = min(thr, key=lambda t: min(abs(t - f) for f in fed) if fed else t)
                out[j] = (p_thr, p_thr)
        elif thr:
            # inside the junction before this approach: lane unknown, spread over the through lanes
            out = {j: (1.0 / len(thr), 1.0 / len(thr)) for j in thr}
        self._w[key] = out
        return out


def approaches_from_sumo(sim: Any, route_edges: Sequence[str], route_start_m: Mapping[str, float],
                         signals: Sequence[Any], turns: Sequence[tuple[float, float]]) -> list[Approach]:
    """Approaches of the ego route from a running SUMO (``sim`` = libsumo): for each signal the
    route edge ending at its stop line (the bay) and the one before it; ``turns[k]`` = (left,
    right) fractions of the ego approach at signal k."""
    bays = []
    for sig in signals:
        ends = [e for e in route_edges if not e.startswith(":")
                and abs(route_start_m[e] + sim.lane.getLength(f"{e}_0") - sig.pos_m) < 0.5]
        if not ends:
            raise ValueError(f"no ego-route edge ends at the stop line of {sig.name!r} (pos_m={sig.pos_m})")
        bays.append(ends[-1])
    out = []
    for k, (sig, bay) in enumerate(zip(signals, bays)):
        i = route_edges.index(bay)
        nxt = route_edges[i + 1] if i + 1 < len(route_edges) else None
        # the edge before the bay belongs to this approach unless it ends at another stop line
        up = route_edges[i - 1] if i > 0 and route_edges[i - 1] not in bays else None
        dirs: dict[int, frozenset[str]] = {}
        for j in range(sim.edge.getLaneNumber(bay)):
            ds = set()
            for link in sim.lane.getLinks(f"{bay}_{j}"):
                to_edge = sim.lane.getEdgeID(link[0])
                d = str(link[6]).lower()
                ds.add("s" if to_edge == nxt else ("l" if d in ("l", "t") else ("r" if d == "r" else d)))
            dirs[j] = frozenset(ds)
        feeds: dict[int, tuple[int, ...]] = {}
        if up is not None:
            for j in range(sim.edge.getLaneNumber(up)):
                feeds[j] = tuple(sorted(int(str(link[0]).rsplit("_", 1)[1])
                                        for link in sim.lane.getLinks(f"{up}_{j}")
                                        if sim.lane.getEdgeID(link[0]) == bay))
        fl, fr = turns[k]
        out.append(Approach(signal=sig.name, pos_m=sig.pos_m, bay_edge=bay, up_edge=up, feeds=feeds,
                            dirs=dirs, f_left=float(fl), f_right=float(fr)))
    return out
