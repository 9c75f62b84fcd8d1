"""Rule-based baseline: load-levelling power split with a warm-up mode (SPEC section 6, paper
section 5 after Liu and Peng 2005), shaped like the warm-up of production power-split hybrids.

Two modes, one SOC feedback:

- **Warm-up.** The paper's thermal rule (T_cl <= ``t_cl_on_c`` or T_cat <= ``t_cat_on_c``) starts
  it; it ends once both needs are met, with hysteresis: T_cl >= ``t_cl_exit_c`` and
  T_cat >= ``t_cat_exit_c``. Two phases, as in a Toyota hybrid's cold start:

  1. *Catalyst heating* while T_cat < ``t_cat_on_c`` (below light-off): the engine runs at the
     catalyst-heating load ``p_cat_heat_w`` (its ECU retards the ignition, so it delivers almost
     no power: the plant charges the extra fuel, iptm.vehicle.models.catalyst_heating_fuel_gps)
     and the pack drives the car (Gen-3 warm-up stage S1a: ~50 s, "the engine does not have
     enough power to drive Prius or charge battery", PriusChat "Gen3 warming up stages").
  2. *Warm-up load* once the catalyst is lit: the engine runs at ``p_warm_w`` on its operating
     line, or at the load-levelling request if that is higher; what traction does not use charges
     the pack, up to a warm-up charge ceiling (the charge fades out over the last
     ``soc_warm_band`` below it). After a cold start (coolant below ``t_cl_cold_start_c`` when the
     mode began: Gen-3 warm-up stage S1a starts "when the start coolant temperature is below 40C")
     the ceiling is SOC_0 + ``soc_warm_rise``, the pack taking the warm-up charge within its
     window; when the mode restarts on a warm engine that has cooled to the thermal rule, only
     SOC_0 + ``soc_warm_band``, so re-heating stays charge sustaining. Above the ceiling the engine
     follows the load-levelling request, down to a zero-load idle where that request is not
     positive (it stays on for heat).

- **Load levelling** otherwise. Request p_req = bus demand (traction + aux) + k_soc (SOC_0 - SOC).
  The engine starts when p_req exceeds ``p_on_w`` or SOC falls below SOC_0 (1 - ``soc_on_rel``),
  stops again when p_req drops below ``p_off_w`` and SOC is back at or above SOC_0 (1 -
  ``soc_off_rel``) (hysteresis in both); when on it delivers p_req on the operating line, at least
  ``p_eng_min_w``. A controller that cannot know when a trip ends ends it within the terminal SOC
  band only if it never lets SOC leave the band while driving: ``soc_on_rel`` is that band's
  lower edge.

The SOC reference is the initial SOC, constant. An earlier version lowered it with speed, keeping
room for the kinetic energy a final stop would return; on trips that end at speed (the corridor
egos) that final braking never comes and three of four runs ended 2-3 % below SOC_0. With a constant
reference the controller needs no knowledge of how the trip ends. The thresholds in
conf/baseline/ come from ``python -m iptm.control.tune_baseline`` on standard cycles only.
"""
from __future__ import annotations

from typing import Any

from pydantic import Field, model_validator

from iptm.config.schema import Strict
from iptm.sim.plant import Command, PlantState
from iptm.vehicle.params import VehicleParams


class RuleBasedParams(Strict):
    p_on_w: float = Field(ge=0)
    p_off_w: float = Field(ge=0)
    soc_on_rel: float = Field(ge=0, lt=1)
    soc_off_rel: float = Field(ge=0, lt=1)
    k_soc_w: float = Field(ge=0)
    p_eng_min_w: float = Field(ge=0)
    t_cl_on_c: float
    t_cat_on_c: float
    t_cl_exit_c: float
    t_cat_exit_c: float
    t_cl_cold_start_c: float
    p_cat_heat_w: float = Field(ge=0)
    p_warm_w: float = Field(ge=0)
    soc_warm_rise: float = Field(gt=0, le=0.3)
    soc_warm_band: float = Field(gt=0, le=0.1)

    @model_validator(mode="after")
    def _hysteresis(self):
        if self.p_off_w > self.p_on_w:
            raise ValueError(f"p_off_w={self.p_off_w} must not exceed p_on_w={self.p_on_w}")
        if self.soc_off_rel > self.soc_on_rel:
            raise ValueError(f"soc_off_rel={self.soc_off_rel} must not exceed soc_on_rel={self.soc_on_rel} "
                             "(the engine turns off nearer the target than it turns on)")
        if self.t_cl_exit_c <= self.t_cl_on_c:
            raise ValueError(f"t_cl_exit_c={self.t_cl_exit_c} must exceed t_cl_on_c={self.t_cl_on_c} "
                             "(warm-up exits with hysteresis)")
        if self.t_cat_exit_c <= self.t_cat_on_c:
            raise ValueError(f"t_cat_exit_c={self.t_cat_exit_c} must exceed t_cat_on_c={self.t_cat_on_c} "
                             "(warm-up exits with hysteresis)")
        if self.t_cl_cold_start_c > self.t_cl_on_c:
            raise ValueError(f"t_cl_cold_start_c={self.t_cl_cold_start_c} must not exceed t_cl_on_c="
                             f"{self.t_cl_on_c} (a cold start is a warm-up that begins colder)")
        if self.soc_warm_band > self.soc_warm_rise:
            raise ValueError(f"soc_warm_band={self.soc_warm_band} must not exceed soc_warm_rise="
                             f"{self.soc_warm_rise} (the charge fades out below the ceiling)")
        return self


class RuleBasedController:
    """``command(k, state) -> Command``; keeps its mode (engine on, warm-up) between calls."""

    def __init__(self, params: RuleBasedParams, vehicle: VehicleParams, soc_target: float):
        for key in ("p_warm_w", "p_cat_heat_w"):
            if getattr(params, key) > vehicle.engine.p_max_w:
                raise ValueError(f"baseline.{key}={getattr(params, key)} exceeds the engine's "
                                 f"p_max_w={vehicle.engine.p_max_w}")
        self.prm = params
        self.soc_target = float(soc_target)
        self.p_eng_max_w = vehicle.engine.p_max_w
        self._on = False
        self._warm = False
        self._cold_start = False    # the current warm-up began below t_cl_cold_start_c

    @property
    def soc_warm_ceiling(self) -> float:
        """SOC up to which the warm-up load charges the pack: SOC_0 + ``soc_warm_rise`` in the
        warm-up of a cold start, else SOC_0 + ``soc_warm_band``."""
        r = self.prm
        return self.soc_target + (r.soc_warm_rise if self._cold_start else r.soc_warm_band)

    def warmup_charge_w(self, soc: float) -> float:
        """Warm-up load: ``p_warm_w`` up to ``soc_warm_band`` below the warm-up charge ceiling,
        fading linearly to zero at the ceiling."""
        r = self.prm
        share = min(max((self.soc_warm_ceiling - soc) / r.soc_warm_band, 0.0), 1.0)
        return r.p_warm_w * share

    def thermal_need(self, s: PlantState) -> bool:
        """The thermal rule: the paper's (T_cl <= ``t_cl_on_c`` or T_cat <= ``t_cat_on_c``) starts
        the warm-up mode, which ends with hysteresis once T_cl >= ``t_cl_exit_c`` and T_cat >=
        ``t_cat_exit_c``. Updates the mode; call once per step (command does; other controllers
        with the same thermal rule, e.g. ECMS, call it on their own instance)."""
        r = self.prm
        if self._warm:
            self._warm = not (s.t_cl_c >= r.t_cl_exit_c and s.t_cat_c >= r.t_cat_exit_c)
        else:
            self._warm = s.t_cl_c <= r.t_cl_on_c or s.t_cat_c <= r.t_cat_on_c
            self._cold_start = self._warm and s.t_cl_c < r.t_cl_cold_start_c
        return self._warm

    def command(self, k: int, s: PlantState) -> Command:
        r = self.prm
        demand = s.p_trac_w + s.p_aux_w
        p_req = demand + r.k_soc_w * (self.soc_target - s.soc)
        if self.thermal_need(s):
            self._on = True  # leaving warm-up, the load-levelling off condition decides
            if s.t_cat_c < r.t_cat_on_c:
                return Command(p_eng_w=r.p_cat_heat_w, engine_on=True, info={"mode": "cat_heating"})
            p_eng = min(max(p_req, self.warmup_charge_w(s.soc), 0.0), self.p_eng_max_w)
            return Command(p_eng_w=p_eng, engine_on=True, info={"mode": "warmup"})
        if self._on:
            self._on = not (p_req < r.p_off_w and s.soc >= self.soc_target * (1.0 - r.soc_off_rel))
        else:
            self._on = p_req > r.p_on_w or s.soc < self.soc_target * (1.0 - r.soc_on_rel)
        if self._on:
            p_eng = min(max(p_req, r.p_eng_min_w), self.p_eng_max_w)
            return Command(p_eng_w=p_eng, engine_on=True, info={"mode": "load_leveling"})
        return Command(p_eng_w=0.0, engine_on=False, info={"mode": "ev"})


class RuleBasedPlugin:
    """The rule-based baseline as a controller of the catalogue (conf/controller/rule.yaml,
    iptm.control.protocol): its thresholds are the run's baseline group, its SOC target SOC_0."""

    def __init__(self) -> None:
        self.ctl: RuleBasedController | None = None

    def reset(self, run: Any) -> None:   # an iptm.control.protocol.RunContext (not imported: a
        # rule that imports this module does not depend on the run floor's types)
        self.ctl = RuleBasedController(run.models["baseline"], run.vehicle,
                                       run.conditions.soc0)

    def step(self, state: PlantState, preview: Any = None) -> Command:
        assert self.ctl is not None, "reset(run) first"
        return self.ctl.command(state.k, state)

    def stats(self) -> dict[str, Any]:
        return {}
