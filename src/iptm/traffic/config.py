"""Schemas of the traffic corridor (``conf/traffic/*.yaml``) and the ego-vehicle rule
(``conf/ego/*.yaml``). Units are in the field names; the sources of the defaults are in the YAML.

Geometry convention: every position is measured along the *ego route* (the through route of the
ego direction) from the corridor entry, ``pos_m = 0``. ``intersections`` are listed in the order
the ego meets them (intersection 1 first). ``ego_heading`` only orients the network on the map
(``westbound``: the ego drives towards -x, so the map has west on the left as on a real map).
"""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class Turns(Strict):
    """Turning fractions of one approach; through = 1 - left - right."""

    left: float = Field(ge=0, le=1)
    right: float = Field(ge=0, le=1)

    @model_validator(mode="after")
    def _sum(self):
        if self.left + self.right > 1 + 1e-9:
            raise ValueError(f"left={self.left} + right={self.right} exceeds 1 (through would be < 0)")
        return self

    @property
    def through(self) -> float:
        return max(0.0, 1.0 - self.left - self.right)


class SideStreet(Strict):
    """One side-street leg of an intersection (``left``/``right`` of the ego direction)."""

    vph: float = Field(ge=0, description="entering volume, veh/h")
    lanes: int = Field(ge=1, le=4)
    length_m: float = Field(gt=10)
    turns: Turns
    lane_use: list[str] | None = Field(default=None, description=(
        "movements of each stop-line lane from the right, letters of l/s/r (e.g. [r, rs, l]); "
        "lanes + 1 entries with a left bay, else lanes; None: iptm.traffic.network.lane_use's default"))

    @model_validator(mode="after")
    def _lane_use(self):
        if self.lane_use is not None:
            bad = [u for u in self.lane_use if not u or set(u) - set("lsr")]
            if bad:
                raise ValueError(f"lane_use={self.lane_use}: entries {bad} must be non-empty strings of "
                                 f"l, s, r (left, straight, right)")
            t = self.turns
            for m, f in (("l", t.left), ("s", t.through), ("r", t.right)):
                if f > 0 and not any(m in u for u in self.lane_use):
                    raise ValueError(f"lane_use={self.lane_use} serves no lane for movement {m!r}, "
                                     f"which has fraction {f} (allowed: a lane with {m!r}, or fraction 0)")
        return self


class Intersection(Strict):
    name: str = Field(min_length=1)
    pos_m: float = Field(gt=0, description="junction centre along the ego route from entry")
    main_green_s: float | None = Field(default=None, gt=0, description=(
        "green of the corridor (both directions); only with timing.method = explicit"))
    opposite_lead_s: float = Field(default=0.0, ge=0, description=(
        "protected green for the opposite direction (its lefts included) just before the main "
        "green; the ego direction is red meanwhile; only with timing.method = explicit"))
    offset_s: float | None = Field(default=None, description="explicit offset; None = generated")
    ego_turns: Turns
    opposite_turns: Turns
    side_left: SideStreet | None = None
    side_right: SideStreet | None = None


class CarFollowing(Strict):
    model: Literal["IDM", "Krauss", "EIDM", "ACC"]
    accel_mps2: float = Field(gt=0)
    decel_mps2: float = Field(gt=0)
    emergency_decel_mps2: float = Field(gt=0)
    tau_s: float = Field(gt=0, description="desired time headway")
    min_gap_m: float = Field(ge=0)
    length_m: float = Field(gt=0)
    delta: float = Field(gt=0, description="IDM acceleration exponent")
    sigma: float = Field(ge=0, le=1, description="driver imperfection (ignored by IDM)")
    speed_factor_mean: float = Field(gt=0)
    speed_factor_dev: float = Field(ge=0)


class Timing(Strict):
    """How the fixed-time plan is generated (iptm.traffic.timing)."""

    method: Literal["webster", "explicit"]
    offsets: Literal["two_way", "one_way"]
    sat_flow_vphpl: float = Field(gt=0, le=3000)
    peak_hour_factor: float = Field(gt=0, le=1)
    min_green_s: float = Field(gt=0, le=60)
    protected_left_factor: float = Field(gt=0, le=1)
    right_turn_equivalent: float = Field(ge=1, le=3)
    left_critical_headway_s: float = Field(gt=0, le=15)
    left_followup_headway_s: float = Field(gt=0, le=10)
    protect_left_vph: float = Field(gt=0)
    protect_cross_product: float = Field(gt=0)
    allow_split_side: bool
    arterial_priority_x: float | None = Field(default=None, gt=0, le=1.5, description=(
        "where even the peak hour's flow is over capacity, the corridor phases are timed for this v/c "
        "and side streets get the rest; None: Webster for every phase however over capacity"))
    opposite_band_weight: float | None = Field(default=None, gt=0, description=(
        "MAXBAND weight k of the opposite band; None = opposite / ego through volume"))
    offset_step_s: float = Field(gt=0, le=10)
    offset_restarts: int = Field(ge=0, le=100)


class TrafficConfig(Strict):
    name: str
    seed: int = Field(ge=0)
    ego_heading: Literal["westbound", "eastbound"]
    lanes: int = Field(ge=1, le=4, description="lanes per direction on the corridor")
    speed_limit_mps: float = Field(gt=0)
    left_bay_m: float = Field(ge=0, description="left-turn bay length on corridor approaches; 0: none")
    side_speed_limit_mps: float = Field(gt=0)
    corridor_length_m: float = Field(gt=0, description="entry to exit along the ego route")
    cycle_s: float = Field(gt=0)
    yellow_s: float = Field(ge=0)
    all_red_s: float = Field(ge=0)
    right_turn_on_red: bool
    progression_speed_mps: float = Field(gt=0, description="green-wave speed for offsets")
    first_offset_s: float = Field(ge=0, description="offset of intersection 1")
    intersections: list[Intersection] = Field(min_length=1)
    ego_entry_vph: float = Field(ge=0, description="volume entering at the ego-route entry")
    opposite_entry_vph: float = Field(ge=0, description="volume entering at the far end")
    demand_duration_s: float = Field(gt=0)
    demand_profile: list[float] = Field(min_length=1, description=(
        "factor on every origin volume per slot of demand_slot_s from the demand start"))
    demand_slot_s: float = Field(gt=0)
    timing: Timing
    clearance_s: float = Field(ge=0, description="extra simulated time after the demand ends")
    n_eco: int = Field(ge=0, description="through vehicles tagged eco-driving")
    step_length_s: float = Field(gt=0, le=1)
    time_to_teleport_s: float = Field(description="SUMO --time-to-teleport; <= 0 disables")
    car_following: CarFollowing
    progress_every_s: float = Field(gt=0, description="sim-time between progress log lines")

    @model_validator(mode="after")
    def _geometry(self):
        poss = [i.pos_m for i in self.intersections]
        names = [i.name for i in self.intersections]
        if len(set(names)) != len(names):
            raise ValueError(f"intersection names must be unique, got {names}")
        for a, b, na, nb in zip(poss, poss[1:], names, names[1:]):
            if not b > a + 20:
                raise ValueError(
                    f"intersection {nb!r} pos_m={b} must lie more than 20 m beyond {na!r} pos_m={a}"
                    " (intersections are listed in the order the ego meets them)")
        if any(f < 0 for f in self.demand_profile):
            raise ValueError(f"demand_profile={self.demand_profile} has a negative factor (allowed: >= 0)")
        if len(self.demand_profile) * self.demand_slot_s < self.demand_duration_s - 1e-9:
            raise ValueError(
                f"demand_profile has {len(self.demand_profile)} slots of demand_slot_s="
                f"{self.demand_slot_s}, fewer than demand_duration_s={self.demand_duration_s} needs "
                f"(allowed: len(demand_profile) * demand_slot_s >= demand_duration_s)")
        explicit = self.timing.method == "explicit"
        for i in self.intersections:
            if explicit and i.main_green_s is None:
                raise ValueError(f"intersection {i.name!r}: timing.method=explicit needs main_green_s")
            if not explicit and (i.main_green_s is not None or i.opposite_lead_s > 0):
                raise ValueError(f"intersection {i.name!r}: main_green_s / opposite_lead_s are "
                                 f"generated with timing.method={self.timing.method!r} (allowed: "
                                 f"leave them out, or timing.method=explicit)")
        for i in self.intersections:
            for leg in (i.side_left, i.side_right):
                if leg is not None and leg.lane_use is not None:
                    want = leg.lanes + (1 if self.left_bay_m > 0 else 0)
                    if len(leg.lane_use) != want:
                        raise ValueError(
                            f"intersection {i.name!r}: lane_use={leg.lane_use} has {len(leg.lane_use)} "
                            f"entries; the leg has {want} stop-line lanes (lanes={leg.lanes}"
                            f"{' + the left bay' if self.left_bay_m > 0 else ''})")
        for i in self.intersections:
            if not i.pos_m < self.corridor_length_m - 20:
                raise ValueError(
                    f"intersection {i.name!r} pos_m={i.pos_m} lies beyond the corridor end "
                    f"(corridor_length_m={self.corridor_length_m}; allowed: pos_m < "
                    f"{self.corridor_length_m - 20})")
            if not explicit:
                if i.offset_s is not None and not 0 <= i.offset_s < self.cycle_s:
                    raise ValueError(f"intersection {i.name!r}: offset_s={i.offset_s} must be in [0, cycle_s)")
                continue
            side = self.cycle_s - i.main_green_s - i.opposite_lead_s - 2 * (self.yellow_s + self.all_red_s)
            if side <= 0:
                raise ValueError(
                    f"intersection {i.name!r}: main_green_s={i.main_green_s} + opposite_lead_s="
                    f"{i.opposite_lead_s} leaves no side green in a cycle_s={self.cycle_s} with "
                    f"yellow_s={self.yellow_s}, all_red_s={self.all_red_s} (allowed: main_green_s + "
                    f"opposite_lead_s < {self.cycle_s - 2 * (self.yellow_s + self.all_red_s)})")
            if i.offset_s is not None and not 0 <= i.offset_s < self.cycle_s:
                raise ValueError(f"intersection {i.name!r}: offset_s={i.offset_s} must be in [0, cycle_s)")
        if self.first_offset_s >= self.cycle_s:
            raise ValueError(f"first_offset_s={self.first_offset_s} must be below cycle_s={self.cycle_s}")
        if abs(round(1.0 / self.step_length_s) * self.step_length_s - 1.0) > 1e-9:
            raise ValueError(
                f"step_length_s={self.step_length_s} must divide 1 s (1, 0.5, 0.25, 0.2, 0.1 ...)"
                " so that the 1 Hz trajectory samples fall on simulation steps")
        return self

    def profile_factor_at(self, t_s: float) -> float:
        i = min(int(t_s // self.demand_slot_s), len(self.demand_profile) - 1)
        return float(self.demand_profile[i])


class EgoBinRule(Strict):
    bin: int = Field(ge=1)
    rule: Literal["medoid", "quantile"]
    quantile: float = Field(default=0.5, ge=0, le=1)


class EgoConfig(Strict):
    """Which vehicle is the ego of a bin.

    ``medoid``: the member whose summed RMS speed distance to the other members is smallest (the
    most typical trip). ``quantile``: the member whose RMS distance to the bin mean profile is at
    the given quantile of the members' distances (0.5: a typical trip; 0.95: an outlier, like the
    paper's bin-7 ego). Candidates are normal (non-eco) through vehicles that completed the
    corridor and departed after ``min_depart_s`` (network loaded) and before
    ``max_depart_s_before_end`` of the demand end.

    ``energy_quantiles`` (statistics sweep, SPEC 10.2): when not empty, each bin gets one ego per
    listed quantile of its candidates' traction energy instead of the single ``rule`` ego (nearest
    rank: the candidate at sorted position ``floor(q (n - 1) + 1/2)``); their trip labels are
    ``bin<b>_q<100 q>`` (:func:`iptm.traffic.ego.ego_label`), the single ego's is ``bin<b>``.
    """

    bins: list[int] = Field(min_length=1)
    rule: Literal["medoid", "quantile"]
    quantile: float = Field(ge=0, le=1)
    per_bin: list[EgoBinRule] = Field(default_factory=list)
    min_depart_s: float = Field(ge=0)
    max_depart_s_before_end: float = Field(ge=0)
    energy_quantiles: list[float] = Field(default_factory=list)

    @model_validator(mode="after")
    def _bins(self):
        if len(set(self.bins)) != len(self.bins):
            raise ValueError(f"ego bins {self.bins} contain duplicates")
        q = self.energy_quantiles
        if any(not 0 <= x <= 1 for x in q) or len(set(q)) != len(q) or list(q) != sorted(q):
            raise ValueError(f"energy_quantiles={q}: must be distinct, increasing and in [0, 1]")
        if len({f"{100 * x:g}" for x in q}) != len(q):
            raise ValueError(f"energy_quantiles={q}: two quantiles give the same label (percent, %g)")
        return self

    def rule_for(self, b: int) -> tuple[str, float]:
        for r in self.per_bin:
            if r.bin == b:
                return r.rule, r.quantile
        return self.rule, self.quantile
