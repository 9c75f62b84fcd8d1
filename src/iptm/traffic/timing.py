"""Fixed-time signal timing generated from the demand, as a traffic engineer would set it
(issue 11): per intersection the phasing (protected corridor lefts where the volumes call for
them, side streets together, split or one leg leading), the splits of the common cycle from
critical lane-by-lane flow ratios (Webster's rule), and the offsets for two-way progression
(bandwidth maximisation over both corridor directions by coordinate search).

Everything derives from :class:`iptm.traffic.config.TrafficConfig`: movement flows are the flows the
demand generator produces (the same origins, paths and turning fractions, :func:`movement_flows`),
taken at the design hour (the largest profile factor) and divided by the peak-hour factor; where
that design flow is over capacity, at the design hour's own flow (the simulated demand is uniform
within each hour, so the peak-hour factor's 15-minute peak does not occur); where even that is
over capacity, the phases share the cycle at equal v/c (Webster), or, with
``timing.arterial_priority_x``, the corridor phases are timed for that v/c and the side streets
get the rest. The lanes are those the network is built with (:func:`iptm.traffic.movements.lane_use`):
flow ratios are lane by lane (:func:`lane_flow_ratio`), so a shared lane whose turners exceed its
share counts as the de facto turn lane it is (HCM).

Phasing, per intersection (phases with a change interval ``yellow_s + all_red_s`` after them):

* ``lead`` (no change interval, the lead direction keeps its green into the main phase):
  ``ego_lead`` / ``opposite_lead`` (that corridor direction's through and left protected; the other
  direction red) or ``dual_lead`` (both corridor lefts protected together, throughs red), only where
  a corridor left needs protection (volume >= ``protect_left_vph`` or left x opposing through >=
  ``protect_cross_product``; FHWA Signal Timing Manual / HCM guidance, values in conf/traffic);
* ``main``: both corridor directions, lefts permissive;
* side streets: ``together`` (both legs, lefts permissive), ``split`` (each leg alone, its left
  protected, a change interval each) or ``lead_L`` / ``lead_R`` (one leg alone with its left
  protected, then both together without a change interval between), whichever needs the least
  green (sum of critical flow ratios times the cycle plus the change intervals).

Splits: effective green = displayed green (lost time per phase = start-up 2 s + change interval -
2 s extension = change interval, HCM), so the green to share is ``cycle - n_change x (yellow +
all_red)``; each phase gets it in proportion to its critical flow ratio ``y = v / s`` (Webster),
with at least ``min_green_s``.

Offsets: MAXBAND's objective (Little, Kelson and Gartner 1981) ``b + k b_opp`` with ``k`` the
ratio of the directions' through volumes (summed over the signals) and its target-ratio
constraint ``b_opp >= k b`` (for ``k <= 1``), maximised over integer offsets by coordinate search
from several starts instead of the mixed-integer program (a documented equivalent for six signals
with fixed splits and one progression speed).

Bandwidth (one direction): the widest window of departure times from its first signal such that a
vehicle at ``progression_speed_mps`` meets green (not yellow) at every signal, on a 0.5 s grid.
"""
from __future__ import annotations

import itertools
import json
import math
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
import numpy as np

from iptm.traffic.config import TrafficConfig
from iptm.traffic.movements import lane_use, turn_fractions, turn_targets

LEADS = ("none", "ego_lead", "opposite_lead", "dual_lead")


@dataclass(frozen=True)
class IntersectionPlan:
    name: str
    lead: str                 # one of LEADS
    lead_s: float             # protected lead duration (0: none)
    main_green_s: float       # both corridor directions
    side_mode: str            # together | split
    side_greens_s: tuple      # (together,) or (left leg, right leg) for split (legs that exist)
    side_legs: tuple          # ("L", "R"), ("R",) ... order of side_greens_s
    offset_s: float           # SUMO program offset (phase 0 start)
    y: dict = field(default_factory=dict)        # critical flow ratios per phase
    flows_vph: dict = field(default_factory=dict)  # design flows per approach / movement

    @property
    def n_change(self) -> int:
        """Change intervals per cycle: after the corridor phases, after each split side phase
        (together / lead: one for the side streets)."""
        return 1 + (len(self.side_greens_s) if self.side_mode == "split" else 1)

    def ego_green(self) -> tuple[float, float]:
        """(start within cycle relative to the offset, duration) of the ego through green."""
        if self.lead == "ego_lead":
            return 0.0, self.lead_s + self.main_green_s
        return self.lead_s, self.main_green_s

    def opp_green(self) -> tuple[float, float]:
        if self.lead == "opposite_lead":
            return 0.0, self.lead_s + self.main_green_s
        return self.lead_s, self.main_green_s


@dataclass(frozen=True)
class SignalPlan:
    intersections: tuple
    bandwidth_ego_s: float
    bandwidth_opp_s: float
    design_factor: float
    method: str

    def to_dict(self) -> dict:
        return {"method": self.method, "design_factor": self.design_factor,
                "bandwidth_ego_s": self.bandwidth_ego_s, "bandwidth_opposite_s": self.bandwidth_opp_s,
                "intersections": [asdict(i) for i in self.intersections]}


# ---------------------------------------------------------------------------------------------
def movement_flows(cfg: TrafficConfig, factor: float = 1.0) -> list[dict[str, dict[str, float]]]:
    """Flow (veh/h, origin volumes x ``factor``) of every movement at every intersection:
    ``flows[k][approach][move]`` with approach in ego / opp / L / R and move in left / through /
    right; computed from the origins and turning fractions exactly as the demand draws routes."""
    n = len(cfg.intersections)
    flows = [{a: {"left": 0.0, "through": 0.0, "right": 0.0} for a in ("ego", "opp", "L", "R")}
             for _ in range(n)]

    def push(k: int, heading: str, q: float) -> None:
        if q <= 0 or k < 1 or k > n:
            return
        fr = turn_fractions(cfg, k, heading)
        tg = turn_targets(cfg, k, heading)
        for move, f in fr.items():
            if f <= 0:
                continue
            flows[k - 1][heading][move] += q * f
            _, after = tg[move]
            if after == "ego":
                push(k + 1, "ego", q * f)
            elif after == "opp":
                push(k - 1, "opp", q * f)

    push(1, "ego", cfg.ego_entry_vph * factor)
    push(n, "opp", cfg.opposite_entry_vph * factor)
    for k, inter in enumerate(cfg.intersections, start=1):
        for side, leg in (("L", inter.side_left), ("R", inter.side_right)):
            if leg is not None:
                push(k, side, leg.vph * factor)
    return flows


def permitted_left_sat_vph(v_opp_vph: float, t_c_s: float, t_f_s: float) -> float:
    """Saturation flow of a permitted left turn filtering through an opposing flow (HCM
    permitted-left model: random opposing arrivals, critical headway t_c, follow-up t_f)."""
    if v_opp_vph <= 1e-9:
        return 3600.0 / t_f_s
    q = v_opp_vph / 3600.0
    return v_opp_vph * math.exp(-q * t_c_s) / (1.0 - math.exp(-q * t_f_s))


def _green_mask(start: float, dur: float, t: np.ndarray, c: float) -> np.ndarray:
    return np.mod(t - start, c) < dur - 1e-9


def _longest_circular_run(mask: np.ndarray) -> int:
    if mask.all():
        return int(mask.size)
    if not mask.any():
        return 0
    k = int(np.argmin(mask))                     # a False position
    m = np.roll(mask, -k)
    best = run = 0
    for v in m:
        run = run + 1 if v else 0
        best = max(best, run)
    return best


def bandwidths(cfg: TrafficConfig, plans, offsets, res_s: float = 0.5) -> tuple[float, float]:
    """(ego, opposite) bandwidths in s for these intersection plans and offsets."""
    c = cfg.cycle_s
    tau = np.arange(0.0, c, res_s)
    pos = np.array([i.pos_m for i in cfg.intersections])
    v = cfg.progression_speed_mps
    me = np.ones_like(tau, dtype=bool)
    mo = np.ones_like(tau, dtype=bool)
    for k, (p, off) in enumerate(zip(plans, offsets)):
        s, d = p.ego_green()
        me &= _green_mask(off + s, d, tau + (pos[k] - pos[0]) / v, c)
        s, d = p.opp_green()
        mo &= _green_mask(off + s, d, tau + (pos[-1] - pos[k]) / v, c)
    return _longest_circular_run(me) * res_s, _longest_circular_run(mo) * res_s


def _runs_2d(m: np.ndarray) -> np.ndarray:
    """Longest circular run of True per row of a boolean matrix."""
    n = m.shape[1]
    d = np.concatenate([m, m], axis=1).astype(np.int32)
    # run length ending at each position: cumulative count reset at False
    idx = np.arange(2 * n)[None, :]
    last_false = np.maximum.accumulate(np.where(d == 0, idx, -1), axis=1)
    run = idx - last_false
    out = np.minimum(run.max(axis=1), n)
    return out


def _optimise_offsets(cfg: TrafficConfig, plans, w_opp: float, seed: int) -> tuple[list[float], float, float]:
    """Coordinate search of offsets (signal 1 fixed at ``first_offset_s``; candidates every
    ``offset_step_s``) maximising b_ego + w_opp b_opp, both bands non-zero when possible; several
    starts (the two one-way waves and seeded random sets), each iterated to a fixed point."""
    tm = cfg.timing
    c = cfg.cycle_s
    n = len(plans)
    res = 0.5
    tau = np.arange(0.0, c, res)
    pos = np.array([i.pos_m for i in cfg.intersections])
    v = cfg.progression_speed_mps
    cand = np.arange(0.0, c, tm.offset_step_s)
    # masks[k][dir]: candidates x tau
    me, mo = [], []
    for k, p in enumerate(plans):
        s, d = p.ego_green()
        te = tau + (pos[k] - pos[0]) / v
        me.append(np.mod(te[None, :] - cand[:, None] - s, c) < d - 1e-9)
        s, d = p.opp_green()
        to = tau + (pos[-1] - pos[k]) / v
        mo.append(np.mod(to[None, :] - cand[:, None] - s, c) < d - 1e-9)
    i0 = int(np.argmin(np.abs(cand - cfg.first_offset_s)))

    def scores(be, bo):
        # MAXBAND: maximise b + k b_opp subject to b_opp >= k b (k <= 1; mirrored for k > 1),
        # both bands non-zero; violations are penalised so the search still moves towards them
        if w_opp <= 1.0:
            ratio_bad = bo < w_opp * be - 1e-9
        else:
            ratio_bad = be < bo / w_opp - 1e-9
        return be + w_opp * bo - 1e3 * ((be <= 0) | (bo <= 0)) - 1e2 * ratio_bad

    def total(ix):
        ae = np.logical_and.reduce([me[k][ix[k]] for k in range(n)])
        ao = np.logical_and.reduce([mo[k][ix[k]] for k in range(n)])
        be, bo = _runs_2d(ae[None]) * res, _runs_2d(ao[None]) * res
        return float(scores(be, bo)[0]), float(be[0]), float(bo[0])

    starts = []
    wave = [(cfg.first_offset_s + (pos[k] - pos[0]) / v - plans[k].ego_green()[0]) % c for k in range(n)]
    g1 = plans[0].opp_green()[0]
    wave_o = [(cfg.first_offset_s + g1 - (pos[k] - pos[0]) / v - plans[k].opp_green()[0]) % c
              for k in range(n)]
    for w in (wave, wave_o):
        starts.append([int(np.argmin(np.abs(cand - (x % c)))) for x in w])
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x0FF5E7]))
    for _ in range(tm.offset_restarts):
        starts.append(list(rng.integers(0, cand.size, size=n)))
    best = None
    for st in starts:
        ix = [int(x) for x in st]
        ix[0] = i0
        cur = total(ix)[0]
        for _ in range(50):
            improved = False
            for k in range(1, n):
                oe = np.logical_and.reduce([me[j][ix[j]] for j in range(n) if j != k])
                oo = np.logical_and.reduce([mo[j][ix[j]] for j in range(n) if j != k])
                sc = scores(_runs_2d(oe[None, :] & me[k]) * res, _runs_2d(oo[None, :] & mo[k]) * res)
                j = int(np.argmax(sc))
                if sc[j] > cur + 1e-9:
                    cur, ix[k], improved = float(sc[j]), j, True
            if not improved:
                break
        s_, be, bo = total(ix)
        if best is None or s_ > best[0] + 1e-9:
            best = (s_, [float(cand[i]) for i in ix], be, bo)
    return best[1], best[2], best[3]


def _split_greens(avail: float, ys: list[float], g_min: float) -> list[float]:
    """Share ``avail`` s in proportion to ``ys`` with a floor of ``g_min`` (iteratively)."""
    ys = [max(y, 1e-6) for y in ys]
    if g_min * len(ys) > avail + 1e-9:
        raise ValueError(f"timing.min_green_s={g_min} x {len(ys)} phases exceeds the {avail} s of green "
                         f"in the cycle (allowed: min_green_s <= {avail / len(ys):.1f})")
    fixed: dict[int, float] = {}
    while True:
        free = [i for i in range(len(ys)) if i not in fixed]
        rest = avail - sum(fixed.values())
        tot = sum(ys[i] for i in free)
        g = {i: rest * ys[i] / tot for i in free}
        low = [i for i in free if g[i] < g_min]
        if not low:
            out = [fixed.get(i, g.get(i)) for i in range(len(ys))]
            return [round(x, 1) for x in out]
        for i in low:
            fixed[i] = g_min


def lane_flow_ratio(use: list[str], flows: dict, sat_vphpl: float, right_equivalent: float) -> float:
    """Critical flow ratio of an approach's through and right-turn lanes, lane by lane (HCM: a
    shared lane whose turners exceed its even share is a de facto turn lane). ``use``: the
    movements of each stop-line lane (:func:`iptm.traffic.movements.lane_use`). Drivers spread over
    the lanes that serve their movement so as to equalise them, so the ratio is the largest, over
    every set S of those lanes, of the flow that can use only lanes in S (right turns in
    through-car equivalents) over the saturation flow of S."""
    lanes = [j for j, u in enumerate(use) if set(u) & {"s", "r"}]
    dem = {"s": flows["through"], "r": flows["right"] * right_equivalent}
    serves = {m: frozenset(j for j in lanes if m in use[j]) for m in ("s", "r")}
    worst = 0.0
    for r in range(1, len(lanes) + 1):
        for sub in itertools.combinations(lanes, r):
            ss = set(sub)
            q = sum(dem[m] for m in ("s", "r") if dem[m] > 0 and serves[m] and serves[m] <= ss)
            worst = max(worst, q / (len(sub) * sat_vphpl))
    return worst


SIDE_MODES = ("together", "split", "lead_L", "lead_R")


def plan_intersection(cfg: TrafficConfig, k: int, fl: dict, arterial_priority: bool = True) -> IntersectionPlan:
    """Phasing and Webster splits of intersection ``k`` for the movement flows ``fl``; with
    ``arterial_priority`` an intersection over ``timing.arterial_priority_x`` times its corridor
    phases for that v/c and gives the side streets the rest."""
    tm = cfg.timing
    inter = cfg.intersections[k]
    s = tm.sat_flow_vphpl
    chg = cfg.yellow_s + cfg.all_red_s

    def tr_ratio(app: str) -> float:
        return lane_flow_ratio(lane_use(cfg, k, app), fl[app], s, tm.right_turn_equivalent)

    def n_left(app: str) -> int:
        return max(1, sum("l" in u for u in lane_use(cfg, k, app)))

    def perm_sat(v_o: float) -> float:
        return permitted_left_sat_vph(v_o, tm.left_critical_headway_s, tm.left_followup_headway_s)

    ego, opp = fl["ego"], fl["opp"]
    v_o_for_ego = opp["through"] + opp["right"]
    v_o_for_opp = ego["through"] + ego["right"]
    cp_thr = tm.protect_cross_product
    need = {}
    for d, app, v_o in (("ego", ego, v_o_for_ego), ("opp", opp, v_o_for_opp)):
        vl = app["left"]
        need[d] = vl > 0 and (vl >= tm.protect_left_vph or vl * v_o >= cp_thr)
    lead = {(False, False): "none", (True, False): "ego_lead", (False, True): "opposite_lead",
            (True, True): "dual_lead"}[(need["ego"], need["opp"])]
    s_lp = s * tm.protected_left_factor
    yl_e, yl_o = ego["left"] / (n_left("ego") * s_lp), opp["left"] / (n_left("opp") * s_lp)
    y_lead = {"none": 0.0, "ego_lead": yl_e, "opposite_lead": yl_o, "dual_lead": max(yl_e, yl_o)}[lead]
    y_e, y_o = tr_ratio("ego"), tr_ratio("opp")
    if lead == "ego_lead":
        y_e = max(y_e - y_lead, 0.0)     # the ego through also runs in its lead
    elif lead == "opposite_lead":
        y_o = max(y_o - y_lead, 0.0)
    y_main = max(y_e, y_o)
    # permissive corridor lefts (no protection) must fit in the main green: add their ratio
    for d, app, v_o in (("ego", ego, v_o_for_ego), ("opp", opp, v_o_for_opp)):
        if not need[d] and app["left"] > 0:
            y_main = max(y_main, app["left"] / (n_left(d) * perm_sat(v_o)))
    legs = [(side, leg) for side, leg in (("L", inter.side_left), ("R", inter.side_right)) if leg is not None]
    yt, yp, yperm = {}, {}, {}
    for side, _leg in legs:
        other = fl["R" if side == "L" else "L"]
        yt[side] = tr_ratio(side)
        yp[side] = fl[side]["left"] / (n_left(side) * s_lp)
        yperm[side] = fl[side]["left"] / (n_left(side) * perm_sat(other["through"] + other["right"]))
    c = cfg.cycle_s
    # side-street phasing, whichever needs the least green (flow ratios x cycle + change intervals):
    # together (lefts permissive against the other leg), split (each leg alone, its left
    # protected, a change interval each), or one leg leading with its left protected, then both
    # together (no change interval between: the leading leg keeps its green)
    options = {"together": ([max(max(yt[sd], yperm[sd]) for sd, _ in legs)], ("LR",), 1)}
    if len(legs) == 2 and tm.allow_split_side:
        options["split"] = ([max(yt[sd], yp[sd]) for sd, _ in legs], tuple(sd for sd, _ in legs), 2)
        for x, o in (("L", "R"), ("R", "L")):
            rest = max(yt[o], yperm[o], yt[x] - yp[x], 0.0)
            options[f"lead_{x}"] = ([yp[x], rest], (x, "LR"), 1)
    mode = min(options, key=lambda m: (sum(options[m][0]) * c + options[m][2] * chg, SIDE_MODES.index(m)))
    side_ys, side_legs, n_side_chg = options[mode]
    n_change = 1 + n_side_chg
    avail = c - n_change * chg
    ys = ([y_lead] if lead != "none" else []) + [y_main] + side_ys
    n_art = len(ys) - len(side_ys)
    x_webster = sum(ys) * c / avail
    if arterial_priority and tm.arterial_priority_x is not None and x_webster > tm.arterial_priority_x:
        # over capacity: the coordinated corridor phases get the green for
        # v/c = arterial_priority_x, the side streets share the rest (>= min green)
        g_art = [max(tm.min_green_s, y * c / tm.arterial_priority_x) for y in ys[:n_art]]
        rest = avail - sum(g_art)
        if rest < tm.min_green_s * len(side_ys):
            greens = _split_greens(avail, ys, tm.min_green_s)
        else:
            greens = g_art + _split_greens(rest, side_ys, tm.min_green_s)
    else:
        greens = _split_greens(avail, ys, tm.min_green_s)
    if lead != "none":
        lead_s, main_s, side_g = greens[0], greens[1], tuple(greens[2:])
    else:
        lead_s, main_s, side_g = 0.0, greens[0], tuple(greens[1:])
    # whole seconds, the rounding put on the main green
    lead_s = float(round(lead_s))
    side_g = tuple(float(round(g)) for g in side_g)
    main_s = float(avail - lead_s - sum(side_g))
    return IntersectionPlan(
        name=inter.name, lead=lead, lead_s=lead_s, main_green_s=main_s, side_mode=mode,
        side_greens_s=side_g, side_legs=side_legs, offset_s=0.0,
        y={"lead": round(y_lead, 4), "main": round(y_main, 4), "side": [round(y, 4) for y in side_ys],
           "sum": round(sum(ys), 4), "available_share": round(avail / c, 4),
           "x_webster": round(x_webster, 4)},
        flows_vph={a: {m: round(q, 1) for m, q in mv.items()} for a, mv in fl.items()})


def _explicit_plan(cfg: TrafficConfig, k: int) -> IntersectionPlan:
    inter = cfg.intersections[k]
    chg = cfg.yellow_s + cfg.all_red_s
    lead = "opposite_lead" if inter.opposite_lead_s > 0 else "none"
    side = cfg.cycle_s - inter.main_green_s - inter.opposite_lead_s - 2 * chg
    return IntersectionPlan(name=inter.name, lead=lead, lead_s=inter.opposite_lead_s,
                            main_green_s=inter.main_green_s, side_mode="together",
                            side_greens_s=(side,), side_legs=("LR",), offset_s=0.0)


def _compute(cfg: TrafficConfig) -> SignalPlan:
    tm = cfg.timing
    n = len(cfg.intersections)
    factor = max(cfg.demand_profile) / tm.peak_hour_factor
    if tm.method == "explicit":
        plans = [_explicit_plan(cfg, k) for k in range(n)]
    else:
        # Webster (every phase, side streets included, at the same v/c) at the design flow; where
        # that is over capacity, at the peak hour's own flow (no within-hour peaking: the demand
        # is uniform within each hour); where even that is, arterial priority at the peak hour
        fl = movement_flows(cfg, factor)
        fl_peak = movement_flows(cfg, max(cfg.demand_profile))
        plans = []
        for k in range(n):
            p = plan_intersection(cfg, k, fl[k], arterial_priority=False)
            basis = "design"
            if p.y["x_webster"] > 1.0:
                p = plan_intersection(cfg, k, fl_peak[k], arterial_priority=False)
                basis = "peak_hour"
                if p.y["x_webster"] > 1.0 and tm.arterial_priority_x is not None:
                    p = plan_intersection(cfg, k, fl_peak[k], arterial_priority=True)
                    basis = "peak_hour_arterial_priority"
            plans.append(replace(p, y={**p.y, "basis": basis}))
    explicit_offsets = [i.offset_s for i in cfg.intersections]
    if tm.offsets == "two_way":
        w = tm.opposite_band_weight
        if w is None:   # MAXBAND's k: ratio of the directions' through volumes along the corridor
            f1 = movement_flows(cfg)
            v_e = sum(f["ego"]["through"] + f["ego"]["right"] for f in f1)
            v_o = sum(f["opp"]["through"] + f["opp"]["right"] for f in f1)
            w = v_o / max(v_e, 1e-9)
        offs, be, bo = _optimise_offsets(cfg, plans, w, cfg.seed)
    else:   # one-way wave for the ego direction (the earlier behaviour)
        pos = [i.pos_m for i in cfg.intersections]
        offs = [round(cfg.first_offset_s + (pos[k] - pos[0]) / cfg.progression_speed_mps
                      - plans[k].ego_green()[0]) % cfg.cycle_s for k in range(n)]
        be, bo = bandwidths(cfg, plans, offs)
    offs = [float(e) if e is not None else float(o) for e, o in zip(explicit_offsets, offs)]
    if any(e is not None for e in explicit_offsets):
        be, bo = bandwidths(cfg, plans, offs)
    plans = tuple(replace(p, offset_s=float(o % cfg.cycle_s)) for p, o in zip(plans, offs))
    return SignalPlan(intersections=plans, bandwidth_ego_s=be, bandwidth_opp_s=bo,
                      design_factor=round(factor, 4), method=f"{tm.method}/{tm.offsets}")


@lru_cache(maxsize=16)
def _cached(cfg_json: str) -> SignalPlan:
    return _compute(TrafficConfig.model_validate(json.loads(cfg_json)))


def signal_plan(cfg: TrafficConfig) -> SignalPlan:
    """The signal plan of this config (cached per config)."""
    return _cached(cfg.model_dump_json())


def hcm_delay_s(c_s: float, g_s: float, x: float, cap_vph: float, t_h: float = 0.25,
                k: float = 0.5, i: float = 1.0) -> float:
    """HCM control delay of a lane group without initial queue: uniform d1 + incremental d2
    (pretimed k = 0.5, isolated I = 1, analysis period T = 0.25 h)."""
    gc = g_s / c_s
    d1 = 0.5 * c_s * (1 - gc) ** 2 / (1 - min(1.0, x) * gc)
    d2 = 900 * t_h * ((x - 1) + math.sqrt((x - 1) ** 2 + 8 * k * i * x / (cap_vph * t_h))) if cap_vph > 0 else math.inf
    return d1 + d2


def level_of_service(delay_s: float, x: float | None = None) -> str:
    """HCM signalized-intersection LOS from control delay (and v/c > 1 -> F)."""
    if x is not None and x > 1.0:
        return "F"
    for lim, los in ((10, "A"), (20, "B"), (35, "C"), (55, "D"), (80, "E")):
        if delay_s <= lim:
            return los
    return "F"
