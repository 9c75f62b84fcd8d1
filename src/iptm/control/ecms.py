"""Adaptive equivalent consumption minimisation strategy (A-ECMS): the non-predictive reference
of the HEV energy-management literature (Paganelli et al. 2002; adaptive SOC feedback after
Onori, Serrao and Rizzoni, "Hybrid Electric Vehicles: Energy Management Strategies", Springer
2016, ch. 6; thermal co-states after Serrao, Onori and Rizzoni, "ECMS as a realization of
Pontryagin's minimum principle", 2009, and Kum, Peng and Bucknor 2011).

Every step, with nothing known beyond the current step's demand and the trip's length (the
destination, as a navigation system knows it: no speed preview), the controller picks the engine
request that minimises the equivalent fuel of the step, the Hamiltonian of Pontryagin's principle
with the states' co-states replaced by feedback laws::

    J(u) = m_fuel(u) dt + s(t) P_chem(u) dt / LHV - c_cl(T_cl) dT_cl(u) - c_cat(T_cat) dT_cat(u)

over the same candidates as the DP (engine off, or on at a grid of powers from idle to what the
pack can absorb). P_chem = U_oc(SOC) I is the chemical power the pack gives up (negative when
charging); dT_cl(u), dT_cat(u) are the temperature changes the plant's own model makes over the step with
candidate u (:func:`iptm.sim.plant.advance` in one RK4 step, with the plant's switching and limits
from :func:`iptm.sim.plant.resolve_arrays`).

- **SOC**: s(t) = s0 + kp (SOC_ref - SOC) + ki * integral (SOC_ref - SOC) dt, SOC_ref = SOC_init;
  ``s0`` defaults (``null``) to 1 / (eta_eng,best * eta_path), the fuel of replacing pack energy
  at the engine's best efficiency through the electric path. Over the last ``end_approach_m`` of
  the trip the proportional gain rises linearly to ``kp_end`` and the integral freezes, so that
  the trip ends in the common terminal window (``constraints.soc_end_rel_tol``): by default the
  gain that saturates s at ``s_max`` when the SOC error is the window itself. Each candidate's
  SOC change is priced at s of the mid-point between the SOC and its next SOC
  (``price_at_midpoint``: the feedback law integrated over the step), so that the stiff end gain
  stops a charge or discharge where s(SOC_next) meets the engine's marginal cost instead of
  jumping across the window in one step.
- **Heat** (thermal awareness): while the coolant is less than ``t_cl_need_c`` above its floor
  (or the catalyst less than ``t_cat_need_c`` above its light-off floor) a degree of it is worth
  c = ``heat_value_scale`` x the heat price, ramping linearly from 0 at the top of the band to c
  at the floor. The price (``heat_price``) is what a degree costs when the floor forces the engine
  on: ``engine``, the equivalent fuel (fuel + s0 pack energy) of the cheapest engine-on candidate
  at rest at the floor per degree it adds (:func:`engine_heat_cost_g_per_c`: that candidate
  charges the pack at an efficient load), or ``idle``, the fuel an idling engine burns per degree
  (:func:`idle_heat_cost_g_per_c`; at the paper's -7 C 21x the engine price for the coolant, 7x
  for the catalyst; priced so, the A-ECMS runs the engine for heat and over-charges the pack on
  the winter UDDS at 7 of the 9 gains ``tune_ecms`` tried, conf/ecms). Engine operation that
  charges the pack at an efficient load then also pays in heat, instead of a forced zero-load
  idle. Over the terminal approach the heat value fades to zero.
- **Limits** (the MPC's: ``constraints`` tightened by ``mpc.backoff``, soft with the exact
  penalties of ``mpc.penalties``): a candidate's next state outside the SOC box or below the
  coolant floor (once reached) or the catalyst floor (once lit) adds its penalty to J. Not the
  coolant ceiling: at 24 C on the HWFET the plant's radiator (2 kW/K above the thermostat) lets a
  cruising engine pass the paper's 90 C, and a ceiling held by a one-step controller starves the
  engine (SOC -21 % over the cycle); on the winter corridor trips the coolant stays below 60 C.
"""
from __future__ import annotations

from typing import Any, Literal, NamedTuple

import numpy as np
from pydantic import Field

from iptm.config.schema import Strict
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, PlantState, advance, engine_outputs, resolve_arrays
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams


class ECMSLimits(Strict):
    """The MPC's soft state limits: its back-off inside the constraints, and its exact (L1)
    penalties, g of fuel per unit of violation of the next state."""
    soc: float = Field(ge=0, le=0.05)
    t_cl_c: float = Field(ge=0, le=5)
    t_cat_c: float = Field(ge=0, le=20)
    soc_g: float = Field(gt=0)
    t_cl_g_per_c: float = Field(gt=0)
    t_cat_g_per_c: float = Field(gt=0)


class ECMSParams(Strict):
    s0: float | None = Field(default=None, gt=0, le=10)   # equivalence factor; null: physical default
    kp: float = Field(ge=0)          # per unit SOC error
    ki_per_s: float = Field(ge=0)    # per unit SOC error and second
    s_min: float = Field(gt=0)       # bounds of s (anti-windup: the integral stops at them)
    s_max: float = Field(gt=0)
    p_eng_step_w: float = Field(gt=0)   # candidate engine powers, spacing from idle
    end_approach_m: float = Field(ge=0)  # terminal approach: the last this many metres of the trip
    kp_end: float | None = Field(default=None, ge=0)   # proportional gain at the trip's end (linear ramp
    # from kp); None: the gain that takes s to its bound s_max at an SOC error of the common window
    t_cl_need_c: float = Field(ge=0)     # coolant heat is worth fuel within this band above its floor
    t_cat_need_c: float = Field(ge=0)    # catalyst heat likewise above its light-off floor
    heat_value_scale: float = Field(ge=0, le=10)  # x the heat price per degree (1: physical)
    heat_price: Literal["idle", "engine"]   # what a degree costs: an idling engine's fuel, or
    # the equivalent fuel of the cheapest forced engine operation (engine_heat_cost_g_per_c)
    price_at_midpoint: bool   # price each candidate's SOC change at s of its mid-point SOC
    limits: ECMSLimits


def default_equivalence_factor(p: VehicleParams) -> float:
    """1 / (eta_eng,best * eta_path): fuel per unit pack energy when the engine at its best OOL
    efficiency later replaces it through the electric path."""
    eta_best = 3.6e6 / (min(p.engine.ool_bsfc_g_per_kwh) * 1e-3 * p.engine.lhv_j_per_kg)
    return 1.0 / (eta_best * p.electric.eta_path)


class CandidateSteps(NamedTuple):
    """Candidate engine requests stepped on the plant (:func:`step_candidates`): the resolved
    commands (:func:`iptm.sim.plant.resolve_arrays`), their fuel rate (g/s), next states and the
    battery's chemical power (W)."""
    r: dict[str, Any]
    fuel_gps: np.ndarray
    soc: np.ndarray
    t_cl_c: np.ndarray
    t_cat_c: np.ndarray
    p_chem_w: np.ndarray

    def equivalent_fuel_g(self, s, dt_s: float, lhv_j_per_kg: float) -> np.ndarray:
        """Each candidate's equivalent fuel over the step (g): fuel dt + s P_chem dt / LHV."""
        return self.fuel_gps * dt_s + s * self.p_chem_w * dt_s / lhv_j_per_kg * 1e3


def step_candidates(p: VehicleParams, plant: PlantSettings, pe: np.ndarray, on: np.ndarray, p_trac_w: float,
                    p_aux_w: float, soc: float, t_cl_c: float, t_cat_c: float, v_mps: float, t_amb_c: float,
                    heating: bool) -> CandidateSteps:
    """Every candidate (engine power ``pe``, on/off ``on``) from one state through one plant step
    (``plant``: its substeps, dt): the plant's switching and limits, its engine outputs, the
    step, and the pack's chemical power at the step's start. The A-ECMS's step and its heat
    prices evaluate candidates this one way."""
    r = resolve_arrays(p, plant, pe, on, p_trac_w, p_aux_w, soc)
    omega, tau, fuel = engine_outputs(p, r["p_eng_w"], r["engine_on"], t_cl_c)
    (sn, cn, tn), _ = advance(p, plant, soc, t_cl_c, t_cat_c, r["p_eng_w"], r["p_bat_w"], r["engine_on"],
                              fuel, omega, tau, v_mps, t_amb_c, heating)
    p_chem = m.open_circuit_voltage_v(p, soc) * m.battery_current_a(p, soc, r["p_bat_w"])
    return CandidateSteps(r, fuel, sn, cn, tn, p_chem)


def idle_heat_cost_g_per_c(p: VehicleParams, plant: PlantSettings, t_amb_c: float, heating: bool,
                           t_cl_c: float, t_cat_c: float, soc: float) -> tuple[float, float]:
    """Fuel (g) an idling engine burns per degree it adds to the coolant and to the catalyst over
    one plant step, against the engine off, at the given state, at rest: the plant's own step
    (whatever its thermal model). Returns (coolant g/C, catalyst g/C); inf where idling does not
    heat that state."""
    p_aux = float(m.aux_power_w(p, heating))
    pe, on = np.array([0.0, 0.0]), np.array([False, True])
    c = step_candidates(p, plant, pe, on, 0.0, p_aux, soc, t_cl_c, t_cat_c, 0.0, t_amb_c, heating)
    cl, cat = c.t_cl_c, c.t_cat_c
    g = float(c.fuel_gps[1] * plant.dt_s)
    d_cl, d_cat = float(cl[1] - cl[0]), float(cat[1] - cat[0])
    return (g / d_cl if d_cl > 0 else float("inf")), (g / d_cat if d_cat > 0 else float("inf"))


def engine_heat_cost_g_per_c(p: VehicleParams, plant: PlantSettings, t_amb_c: float, heating: bool,
                             t_cl_c: float, t_cat_c: float, soc: float, s: float,
                             p_eng_step_w: float) -> tuple[float, float]:
    """Equivalent fuel (g) per degree of coolant and of catalyst that forcing the engine on costs,
    at rest, at the given state: the cheapest engine-on candidate of the A-ECMS's own step
    (fuel + s P_chem dt / LHV, engine powers from idle in ``p_eng_step_w`` steps up to what the
    pack can absorb) against the engine off, divided by the degrees that candidate adds to each
    state over the step. When a thermal floor forces the engine on, the A-ECMS runs it at that
    point (it charges the pack at an efficient load), not at idle; this is what a degree then
    costs. Returns (coolant g/C, catalyst g/C); inf where that candidate does not heat the state,
    0 where running is not dearer than the engine off."""
    p_aux = float(m.aux_power_w(p, heating))
    top = min(p.engine.p_max_w, p_aux + p.battery.p_chg_max_w)
    n = int(np.ceil(top / p_eng_step_w))
    pe = np.concatenate([[0.0], np.linspace(0.0, top, n + 1)])
    on = np.concatenate([[False], np.ones(n + 1, bool)])
    c = step_candidates(p, plant, pe, on, 0.0, p_aux, soc, t_cl_c, t_cat_c, 0.0, t_amb_c, heating)
    cl, cat = c.t_cl_c, c.t_cat_c
    j = c.equivalent_fuel_g(s, plant.dt_s, p.engine.lhv_j_per_kg)
    j = np.where(np.isfinite(j), j, np.inf)
    i = 1 + int(np.argmin(j[1:]))
    dj = max(float(j[i] - j[0]), 0.0)
    d_cl, d_cat = float(cl[i] - cl[0]), float(cat[i] - cat[0])
    return (dj / d_cl if d_cl > 0 else float("inf")), (dj / d_cat if d_cat > 0 else float("inf"))


class ECMSController:
    """Plant controller (``command(k, state) -> Command``)."""

    def __init__(self, params: ECMSParams, vehicle: VehicleParams, plant: PlantSettings,
                 constraints: Constraints, soc_target: float, t_amb_c: float, heating: bool,
                 trip_m: float | None = None):
        if params.s_min >= params.s_max:
            raise ValueError(f"ecms.s_min={params.s_min} must be below ecms.s_max={params.s_max}")
        self.prm, self.p, self.plant, self.c = params, vehicle, plant, constraints
        # the candidates' next states: the plant's own step, one RK4 step over the second (the
        # thermal time constants are minutes; the plant's substeps are for its switches)
        self._predict = plant.model_copy(update={"substeps": 1})
        self.soc_ref = float(soc_target)
        self.t_amb_c, self.heating = float(t_amb_c), bool(heating)
        self.trip_m = trip_m
        self.s0 = default_equivalence_factor(vehicle) if params.s0 is None else params.s0
        if not params.s_min <= self.s0 <= params.s_max:
            raise ValueError(f"ecms: s0={self.s0:.3f} outside [s_min, s_max] = [{params.s_min}, {params.s_max}]")
        self.kp_end = params.kp_end if params.kp_end is not None else \
            (params.s_max - self.s0) / (constraints.soc_end_rel_tol * self.soc_ref)
        if params.heat_price == "idle":
            c_cl, c_cat = idle_heat_cost_g_per_c(vehicle, plant, t_amb_c, heating, constraints.t_cl_min_c,
                                                 constraints.t_cat_min_c, soc_target)
        else:
            c_cl, c_cat = engine_heat_cost_g_per_c(vehicle, plant, t_amb_c, heating, constraints.t_cl_min_c,
                                                   constraints.t_cat_min_c, soc_target, self.s0,
                                                   params.p_eng_step_w)
        self.heat_value = (params.heat_value_scale * c_cl if np.isfinite(c_cl) else 0.0,
                           params.heat_value_scale * c_cat if np.isfinite(c_cat) else 0.0)
        self._integral = 0.0
        self._s_raw, self._kp_now = self.s0, params.kp
        self._cl_latched = self._cat_latched = False
        self.s_trace: list[float] = []

    @classmethod
    def for_trip(cls, params: ECMSParams, vehicle: VehicleParams, plant: PlantSettings,
                 constraints: Constraints, conditions: Conditions, v_mps) -> "ECMSController":
        """The controller of one trip: its length (the distance the plant integrates from the
        1 Hz trace) is the destination it knows."""
        v = np.asarray(v_mps, float)
        trip_m = float(np.sum(0.5 * (v[1:] + v[:-1])) * plant.dt_s)
        return cls(params, vehicle, plant, constraints, conditions.soc0, conditions.t_amb_c,
                   conditions.heating, trip_m)

    def candidates(self, demand_w: float) -> tuple[np.ndarray, np.ndarray]:
        top = min(self.p.engine.p_max_w, max(demand_w + self.p.battery.p_chg_max_w, 0.0))
        n = int(np.ceil(top / self.prm.p_eng_step_w))
        pe = np.concatenate([[0.0], np.linspace(0.0, top, n + 1)])
        on = np.concatenate([[False], np.ones(n + 1, bool)])
        return pe, on

    def approach(self, pos_m: float) -> float:
        """How far into the terminal approach the vehicle is: 0 before the last ``end_approach_m``
        of the trip, rising linearly to 1 at the destination."""
        r = self.prm
        if self.trip_m is None or r.end_approach_m <= 0:
            return 0.0
        return float(np.clip(1.0 - (self.trip_m - pos_m) / r.end_approach_m, 0.0, 1.0))

    def equivalence_factor(self, soc: float, dt: float, pos_m: float = 0.0) -> float:
        r = self.prm
        err = self.soc_ref - soc
        share = self.approach(pos_m)
        kp = r.kp + share * (self.kp_end - r.kp)
        s = self.s0 + kp * err + r.ki_per_s * (self._integral + (err * dt if share == 0.0 else 0.0))
        if r.s_min < s < r.s_max and share == 0.0:   # integrate only while unsaturated (anti-windup)
            self._integral += err * dt
        self._s_raw, self._kp_now = float(s), float(kp)
        return float(np.clip(s, r.s_min, r.s_max))

    def step_factors(self, soc: float, soc_next) -> np.ndarray:
        """The equivalence factor each candidate's SOC change is priced at: the feedback law
        integrated over the step, i.e. s at the mid-point of SOC and the candidate's next SOC
        (proportional part; the integral is the step's), within [s_min, s_max]. Priced at the
        current SOC alone, a gain as stiff as ``kp_end`` makes the choice bang-bang: s at a bound
        whenever the SOC is off target, one step at full charge or discharge (0.5 % of SOC_0 at
        20 kW) jumps across the whole window. Call after :meth:`equivalence_factor`."""
        r = self.prm
        mid = 0.5 * (np.asarray(soc_next, float) - soc)
        return np.clip(self._s_raw - self._kp_now * mid, r.s_min, r.s_max)

    def heat_weights(self, t_cl_c: float, t_cat_c: float, pos_m: float = 0.0) -> tuple[float, float]:
        """Fuel value (g) of one degree of coolant and of catalyst at the current temperatures.
        It fades to zero over the terminal approach: heat left at the destination buys nothing
        (the co-state of a free terminal state is zero at the final time)."""
        r, c = self.prm, self.c
        fade = 1.0 - self.approach(pos_m)

        def ramp(t, floor, band):
            return 0.0 if band <= 0 else float(np.clip((floor + band - t) / band, 0.0, 1.0))
        return (fade * self.heat_value[0] * ramp(t_cl_c, c.t_cl_min_c, r.t_cl_need_c),
                fade * self.heat_value[1] * ramp(t_cat_c, c.t_cat_min_c, r.t_cat_need_c))

    def command(self, k: int, st: PlantState) -> Command:
        p, c, lm = self.p, self.c, self.prm.limits
        dt = self.plant.dt_s
        s = self.equivalence_factor(st.soc, dt, st.pos_m)
        self.s_trace.append(s)
        self._cl_latched |= st.t_cl_c >= c.t_cl_min_c - 1e-9
        self._cat_latched |= st.t_cat_c >= c.t_cat_min_c - 1e-9
        pe, on = self.candidates(st.p_trac_w + st.p_aux_w)
        # stepped with the one-substep prediction (resolve_arrays reads no plant setting)
        cs = step_candidates(p, self._predict, pe, on, st.p_trac_w, st.p_aux_w, st.soc, st.t_cl_c, st.t_cat_c,
                             st.v_mps, st.t_amb_c, self.heating)
        sn, cn, tn = cs.soc, cs.t_cl_c, cs.t_cat_c
        w_cl, w_cat = self.heat_weights(st.t_cl_c, st.t_cat_c, st.pos_m)
        s_u = self.step_factors(st.soc, sn) if self.prm.price_at_midpoint else s
        j = (cs.equivalent_fuel_g(s_u, dt, p.engine.lhv_j_per_kg)
             - w_cl * (cn - st.t_cl_c) - w_cat * (tn - st.t_cat_c))
        j = np.where(np.isfinite(j), j, np.inf)
        # the MPC's limits on the next state (floors once reached), with its back-off and penalties
        pen = lm.soc_g * (np.maximum(c.soc_min + lm.soc - sn, 0.0) + np.maximum(sn - c.soc_max + lm.soc, 0.0))
        if self._cl_latched:
            pen = pen + lm.t_cl_g_per_c * np.maximum(c.t_cl_min_c + lm.t_cl_c - cn, 0.0)
        if self._cat_latched:
            pen = pen + lm.t_cat_g_per_c * np.maximum(c.t_cat_min_c + lm.t_cat_c - tn, 0.0)
        u_free = int(np.argmin(j))
        u = int(np.argmin(j + pen))
        mode = "ecms" if u == u_free else "ecms_limit"   # a limit changed the choice
        return Command(p_eng_w=float(pe[u]), engine_on=bool(on[u]),
                       info={"ecms_s": s, "ecms_heat_cl_g_per_c": w_cl, "ecms_heat_cat_g_per_c": w_cat,
                             "mode": mode})


class ECMSPlugin:
    """The A-ECMS as a controller of the catalogue (conf/controller/ecms.yaml,
    iptm.control.protocol): its parameters are the run's ecms group; it knows the trip's length."""

    def __init__(self) -> None:
        self.ctl: ECMSController | None = None

    def reset(self, run: Any) -> None:   # an iptm.control.protocol.RunContext (not imported: a
        # rule that imports this module does not depend on the run floor's types)
        self.ctl = ECMSController.for_trip(run.models["ecms"], run.vehicle, run.plant,
                                           run.constraints, run.conditions, run.trace["v_mps"].to_numpy(float))

    def step(self, state: PlantState, preview: Any = None) -> Command:
        assert self.ctl is not None, "reset(run) first"
        return self.ctl.command(state.k, state)

    def stats(self) -> dict[str, Any]:
        return {}
