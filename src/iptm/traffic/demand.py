"""Demand: explicit vehicles with seeded Poisson departures and routes drawn from the turning
ratios (the analytic equivalent of ``jtrrouter``: every path from an origin has the product of its
turning fractions as probability).

Origins: the ego-route entry, the opposite-direction entry and every side street. A vehicle that
enters at the ego entry and goes straight through every intersection is a *through vehicle* of the
ego route (id ``thr{n:05d}``, numbered by departure); ``n_eco`` of them, drawn with the seed, are
tagged eco-driving (vehicle param ``eco=1`` and the ``eco_ids`` list of ``demand.json``).

Time profile: the demand period is cut into slots of ``demand_slot_s``; in slot ``i`` every origin
sends exactly ``round(vph x demand_profile[i] x slot hours)`` vehicles (the last slot shortened to
the demand end) at independent uniform times within the slot, i.e. Poisson arrivals conditioned
on the configured hourly count. Departure times are seeded numpy draws, so vehicle ids and
departures do not depend on SUMO's RNG; SUMO's own seed drives the per-vehicle speed factors.
"""
from __future__ import annotations

import json
import logging
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from iptm.traffic.config import TrafficConfig
from iptm.traffic.movements import turn_fractions, turn_targets
from iptm.traffic.network import ego_route as _ego_route
from iptm.traffic.network import expand_edge

log = logging.getLogger(__name__)

ROUTES_FILE = "demand.rou.xml"
DEMAND_JSON = "demand.json"
VTYPE = "car"


@dataclass(frozen=True)
class RoutePath:
    edges: tuple[str, ...]
    prob: float


def check_legs(cfg: TrafficConfig) -> None:
    """A turn towards a side leg that does not exist must have fraction 0."""
    for k, inter in enumerate(cfg.intersections, start=1):
        legs = {"L": inter.side_left, "R": inter.side_right}
        for heading in ("ego", "opp", "L", "R"):
            if heading in legs and legs[heading] is None:
                continue
            for move, frac in turn_fractions(cfg, k, heading).items():
                _, after = turn_targets(cfg, k, heading)[move]
                if after in legs and legs[after] is None and frac > 0:
                    raise ValueError(
                        f"intersection {inter.name!r}: {heading}-approach turns {move} with fraction "
                        f"{frac} into side leg {after} which does not exist (allowed: 0, or add "
                        f"side_{'left' if after == 'L' else 'right'})")


def enumerate_paths(cfg: TrafficConfig, first_edge: str, k: int, heading: str) -> list[RoutePath]:
    """All paths of a vehicle on ``first_edge`` arriving at intersection ``k`` with ``heading``."""
    n = len(cfg.intersections)
    out: list[RoutePath] = []

    def walk(edges: tuple[str, ...], k: int, heading: str, p: float) -> None:
        if heading in ("ego", "opp") and (k < 1 or k > n):
            out.append(RoutePath(edges, p))
            return
        fr = turn_fractions(cfg, k, heading)
        tg = turn_targets(cfg, k, heading)
        for move in ("left", "through", "right"):
            f = fr[move]
            if f <= 0:
                continue
            edge, after = tg[move]
            if after in ("L", "R"):
                out.append(RoutePath(edges + (edge,), p * f))
            else:
                walk(edges + (edge,), k + 1 if after == "ego" else k - 1, after, p * f)

    walk((first_edge,), k, heading, 1.0)
    return out


def origins(cfg: TrafficConfig) -> list[tuple[str, float, list[RoutePath]]]:
    """(origin name, veh/h, paths) for every origin."""
    n = len(cfg.intersections)
    res = [("ego", cfg.ego_entry_vph, enumerate_paths(cfg, "ego_0", 1, "ego")),
           ("opp", cfg.opposite_entry_vph, enumerate_paths(cfg, f"opp_{n}", n, "opp"))]
    for k, inter in enumerate(cfg.intersections, start=1):
        for side, leg in (("L", inter.side_left), ("R", inter.side_right)):
            if leg is not None and leg.vph > 0:
                res.append((f"J{k}{side}", leg.vph, enumerate_paths(cfg, f"J{k}_{side}_in", k, side)))
    return res


def slot_bounds(cfg: TrafficConfig) -> list[tuple[float, float]]:
    """[start, end) of each demand slot that lies within the demand period."""
    out = []
    for i in range(len(cfg.demand_profile)):
        a = i * cfg.demand_slot_s
        if a >= cfg.demand_duration_s - 1e-9:
            break
        out.append((a, min(a + cfg.demand_slot_s, cfg.demand_duration_s)))
    return out


def slot_count(vph: float, factor: float, dur_s: float) -> int:
    """Vehicles an origin of ``vph`` sends in a slot of ``dur_s`` with profile ``factor``."""
    return int(round(vph * factor * dur_s / 3600.0))


def through_probability(cfg: TrafficConfig) -> float:
    """Probability that a vehicle entering at the ego entry drives the whole ego route."""
    return float(np.prod([i.ego_turns.through for i in cfg.intersections]))


def build_demand(cfg: TrafficConfig, out_dir: Path | str) -> dict:
    """Write ``demand.rou.xml`` and ``demand.json`` (eco ids, counts); return the json content."""
    check_legs(cfg)
    out_dir = Path(out_dir)
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 0xD3A4D]))
    ego_route = tuple(_ego_route(cfg))
    vehicles: list[tuple[float, str, tuple[str, ...]]] = []
    counts: dict[str, int] = {}
    thr_departs: list[float] = []
    slots = slot_bounds(cfg)
    for name, vph, paths in origins(cfg):
        ts = []
        for (a, b), f in zip(slots, cfg.demand_profile):
            n_i = slot_count(vph, f, b - a)
            ts.append(rng.uniform(a, b, size=n_i))
        t = np.sort(np.concatenate(ts)) if ts else np.zeros(0)
        n = int(t.size)
        t = np.floor(t / cfg.step_length_s) * cfg.step_length_s
        probs = np.array([p.prob for p in paths])
        probs = probs / probs.sum()
        choice = rng.choice(len(paths), size=n, p=probs)
        counts[name] = n
        expanded = [tuple(x for e in p.edges for x in expand_edge(cfg, e)) for p in paths]
        for j, (tj, cj) in enumerate(zip(t, choice)):
            edges = expanded[cj]
            if name == "ego" and edges == ego_route:
                thr_departs.append(float(tj))
                vehicles.append((float(tj), "thr", edges))
            else:
                vehicles.append((float(tj), f"{name}_{j:05d}", edges))
    # through vehicles numbered by departure
    vehicles.sort(key=lambda v: (v[0], v[1]))
    n_thr = 0
    named: list[tuple[float, str, tuple[str, ...]]] = []
    for tj, vid, edges in vehicles:
        if vid == "thr":
            vid = f"thr{n_thr:05d}"
            n_thr += 1
        named.append((tj, vid, edges))
    if cfg.n_eco > n_thr:
        raise ValueError(f"n_eco={cfg.n_eco} exceeds the {n_thr} through vehicles of the demand "
                         f"(allowed: n_eco <= {n_thr})")
    eco_idx = np.sort(rng.choice(n_thr, size=cfg.n_eco, replace=False)) if cfg.n_eco else []
    eco_ids = [f"thr{i:05d}" for i in eco_idx]
    eco_set = set(eco_ids)

    cf = cfg.car_following
    root = ET.Element("routes")
    ET.SubElement(root, "vType", id=VTYPE, vClass="passenger", carFollowModel=cf.model,
                  accel=f"{cf.accel_mps2}", decel=f"{cf.decel_mps2}",
                  emergencyDecel=f"{cf.emergency_decel_mps2}", tau=f"{cf.tau_s}",
                  minGap=f"{cf.min_gap_m}", length=f"{cf.length_m}", delta=f"{cf.delta}",
                  sigma=f"{cf.sigma}", speedFactor=f"normc({cf.speed_factor_mean},{cf.speed_factor_dev},0.2,2)")
    for tj, vid, edges in named:
        v = ET.SubElement(root, "vehicle", id=vid, type=VTYPE, depart=f"{tj:.2f}", departLane="best",
                          departSpeed="max", departPos="base")
        ET.SubElement(v, "route", edges=" ".join(edges))
        if vid in eco_set:
            ET.SubElement(v, "param", key="eco", value="1")
    ET.indent(root)
    path = out_dir / ROUTES_FILE
    tmp = path.with_name(path.name + ".tmp")
    ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    tmp.replace(path)
    info = {"n_vehicles": len(named), "n_through": n_thr, "eco_ids": eco_ids,
            "origin_counts": counts, "through_probability": through_probability(cfg),
            "expected_through": through_probability(cfg) * sum(
                slot_count(cfg.ego_entry_vph, f, b - a) for (a, b), f in zip(slot_bounds(cfg), cfg.demand_profile)),
            "slots": [{"start_s": a, "end_s": b, "factor": f,
                       "counts": {name: slot_count(vph, f, b - a) for name, vph, _ in origins(cfg)}}
                      for (a, b), f in zip(slot_bounds(cfg), cfg.demand_profile)]}
    jpath = out_dir / DEMAND_JSON
    tmp = jpath.with_name(jpath.name + ".tmp")
    tmp.write_text(json.dumps(info, indent=1))
    tmp.replace(jpath)
    log.info("demand: %d vehicles, %d through on the ego route (expected %.0f), %d eco",
             len(named), n_thr, info["expected_through"], len(eco_ids))
    return info
