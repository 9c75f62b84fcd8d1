"""The movements at the corridor's intersections, from config: the approaches, where each turn
leads, its turning fraction, and which stop-line lanes serve it. The demand draws its routes from
these, the network builds its connections from them, and the signal timing sizes its splits by
them; they depend on the config alone.
"""
from __future__ import annotations

from iptm.traffic.config import TrafficConfig

APPROACHES = ("ego", "opp", "L", "R")


def turn_targets(cfg: TrafficConfig, k: int, heading: str) -> dict[str, tuple[str | None, str]]:
    """At intersection ``k`` (1-based), for a vehicle travelling ``heading`` ('ego'/'opp' along the
    corridor, or arriving from side 'L'/'R'): movement -> (next edge or None if it continues along
    the corridor, heading after the move)."""
    nxt_ego = f"ego_{k}"                 # J_k -> J_{k+1} (or exit)
    nxt_opp = f"opp_{k - 1}"             # J_k -> J_{k-1} (or entry)
    if heading == "ego":
        return {"left": (f"J{k}_L_out", "L"), "right": (f"J{k}_R_out", "R"), "through": (nxt_ego, "ego")}
    if heading == "opp":
        return {"left": (f"J{k}_R_out", "R"), "right": (f"J{k}_L_out", "L"), "through": (nxt_opp, "opp")}
    if heading == "L":   # coming from the ego's left side, driving towards its right
        return {"left": (nxt_ego, "ego"), "right": (nxt_opp, "opp"), "through": (f"J{k}_R_out", "R")}
    if heading == "R":
        return {"left": (nxt_opp, "opp"), "right": (nxt_ego, "ego"), "through": (f"J{k}_L_out", "L")}
    raise ValueError(heading)


def turn_fractions(cfg: TrafficConfig, k: int, heading: str) -> dict[str, float]:
    """Turning fractions (left / right / through) at intersection ``k`` (1-based) of traffic
    travelling ``heading`` (as in :func:`turn_targets`), from config."""
    inter = cfg.intersections[k - 1]
    if heading == "ego":
        t = inter.ego_turns
    elif heading == "opp":
        t = inter.opposite_turns
    else:
        leg = inter.side_left if heading == "L" else inter.side_right
        assert leg is not None
        t = leg.turns
    return {"left": t.left, "right": t.right, "through": t.through}


def approach_lanes(cfg: TrafficConfig, k: int, app: str) -> int:
    """Lanes of approach ``app`` of intersection ``k`` (0-based) before any bay."""
    inter = cfg.intersections[k]
    if app in ("ego", "opp"):
        return cfg.lanes
    leg = inter.side_left if app == "L" else inter.side_right
    if leg is None:
        raise ValueError(f"intersection {inter.name!r} has no side leg {app}")
    return leg.lanes


def lane_use(cfg: TrafficConfig, k: int, app: str) -> list[str]:
    """Movements served by each stop-line lane of an approach, from the right (``l``/``s``/``r``).

    A side leg's ``lane_use`` from config wins; otherwise: the through lanes serve through, the
    rightmost also the right turn, and the left bay the left turn; a leg without through traffic
    (a T junction) turns right from its through lanes; an approach without left turns uses its bay
    lane as a through lane and turns right from an exclusive rightmost lane. Movements with zero
    turning fraction get no lane. The network is built with exactly these connections."""
    inter = cfg.intersections[k]
    if app in ("L", "R"):
        leg = inter.side_left if app == "L" else inter.side_right
        if leg is not None and leg.lane_use is not None:
            return list(leg.lane_use)
    fr = turn_fractions(cfg, k + 1, app)
    has = {m[0]: fr[name] > 1e-12 for m, name in (("l", "left"), ("s", "through"), ("r", "right"))}
    n = approach_lanes(cfg, k, app)
    bay = cfg.left_bay_m > 0
    if not bay:
        lanes = ["s" if has["s"] else "" for _ in range(n)]
        if has["r"]:
            lanes[0] += "r"
        if has["l"]:
            lanes[-1] += "l"
        return ["".join(sorted(u)) or "s" for u in lanes]
    if has["l"]:
        thr = ["s"] * n if has["s"] else ["r"] * n
        if has["s"] and has["r"]:
            thr[0] = "rs"
        return thr + ["l"]
    if has["r"] and has["s"]:
        return ["r"] + ["s"] * n
    return (["s"] if has["s"] else ["r"]) * (n + 1)
