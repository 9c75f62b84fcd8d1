"""Plant simulator: a 1 Hz speed trace, an initial state and a controller -> trajectory + summary.

Each step k covers [t_k, t_k + dt). The speed goes linearly from v_k to v_{k+1}; the wheel power is
the exact mean over the step (iptm.vehicle.models.wheel_power_w). The controller sees the state at
t_k and this step's traction demand and returns a Command; the plant applies the true switching
models and the physical limits (engine 0..P_max on the OOL, battery discharge/charge limits, MG2
regen limit with friction brakes taking the rest), holds the inputs over the step and integrates
SOC (Eq. 2), T_cl (Eq. 3) and T_cat (Eq. 6) with RK4 substeps. Where a limit overrides the
controller, the override is counted. Row k of the trajectory holds the state at t_k and the inputs
over the step; the last row is the terminal state with zero inputs (docs/interfaces.md).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pandas as pd

from iptm.sim.metrics import summarize
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)

TRAJECTORY_COLUMNS = ["t_s", "pos_m", "v_mps", "p_trac_w", "p_eng_w", "p_bat_w", "engine_on",
                      "omega_radps", "tau_nm", "fuel_gps", "soc", "t_cl_c", "t_cat_c", "t_amb_c"]


@dataclass(frozen=True)
class PlantState:
    """What a controller sees at step k (states at t_k, demand over [t_k, t_k + dt))."""
    k: int
    t_s: float
    pos_m: float
    v_mps: float
    soc: float
    t_cl_c: float
    t_cat_c: float
    engine_on: bool          # engine state over the previous step
    p_trac_w: float          # bus traction demand of this step (before the battery charge limit)
    p_aux_w: float
    t_amb_c: float


@dataclass(frozen=True)
class Command:
    """Either a battery power request (``p_bat_w``, terminal, + discharging) or an engine request
    (``p_eng_w`` with ``engine_on``). ``engine_on=True`` with a battery request asks for at least
    idle. ``info`` values land in the trajectory as extra columns."""
    p_bat_w: float | None = None
    p_eng_w: float | None = None
    engine_on: bool | None = None
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if (self.p_bat_w is None) == (self.p_eng_w is None):
            raise ValueError(f"Command needs exactly one of p_bat_w, p_eng_w; got "
                             f"p_bat_w={self.p_bat_w}, p_eng_w={self.p_eng_w}")
        for name in ("p_bat_w", "p_eng_w"):
            val = getattr(self, name)
            if val is not None and not math.isfinite(val):
                raise ValueError(f"Command.{name}={val}: must be finite")


class Controller(Protocol):
    def command(self, k: int, state: PlantState) -> Command: ...


@dataclass
class SimResult:
    trajectory: pd.DataFrame
    summary: dict[str, Any]
    heat: pd.DataFrame   # per step, energy of each coolant heat flow over the step (J)


@dataclass(frozen=True)
class StepInputs:
    """Inputs held over one step after the plant's limits."""
    p_trac_w: float
    p_eng_w: float
    p_bat_w: float
    engine_on: bool
    overrides: tuple[str, ...]
    shortfall_w: float


def resolve_arrays(p: VehicleParams, plant: PlantSettings, p_eng_req, on_req, p_trac_w, p_aux_w, soc):
    """Vectorised core of :func:`resolve_command` for engine requests (numpy broadcasting over any
    shapes of the request, the demand and SOC): the true switching and the physical limits.

    ``on_req`` is the engine state asked for (bool array), ``p_eng_req`` its power. Returns a dict
    of arrays: p_trac_w (delivered), p_eng_w, p_bat_w, engine_on, shortfall_w, and the override
    flags forced_on, discharge_limit, charge_limit."""
    e, b = p.engine, p.battery
    on = np.asarray(on_req, bool)
    p_eng = np.where(on, np.clip(p_eng_req, 0.0, e.p_max_w), 0.0)
    p_trac = np.asarray(p_trac_w, float) + 0.0 * p_eng
    p_bat = p_trac + p_aux_w - p_eng
    # pack protection: no discharge below the BMS window, no charge above it
    soc = np.asarray(soc, float)
    p_dis_max = np.where(soc > b.soc_bms_min, m.battery_power_max_w(p, soc), 0.0)
    p_chg_max = np.where(soc < b.soc_bms_max, b.p_chg_max_w, 0.0)
    # the battery cannot deliver: the engine must (start and) help
    dis = p_bat > p_dis_max
    need = np.where(dis, p_bat - p_dis_max, 0.0)
    forced = dis & ~on
    on = on | dis
    p_eng_new = np.minimum(p_eng + need, e.p_max_w)
    shortfall = np.where(dis, p_eng + need - p_eng_new, 0.0)
    p_eng = np.where(dis, p_eng_new, p_eng)
    p_bat = p_trac + p_aux_w - p_eng - shortfall
    # too much charging: throttle the engine first, then regeneration (friction brakes take it)
    chg = p_bat < -p_chg_max
    excess = np.where(chg, -p_chg_max - p_bat, 0.0)
    cut = np.minimum(excess, p_eng)
    p_eng = p_eng - cut
    p_trac = p_trac + (excess - cut)
    p_bat = np.where(chg, p_trac + p_aux_w - p_eng, p_bat)
    return {"p_trac_w": p_trac - shortfall, "p_eng_w": p_eng, "p_bat_w": p_bat, "engine_on": on,
            "shortfall_w": shortfall, "forced_on": forced, "discharge_limit": dis, "charge_limit": chg}


def resolve_command(p: VehicleParams, plant: PlantSettings, cmd: Command, p_trac_w: float,
                    p_aux_w: float, soc: float) -> StepInputs:
    """Apply the true switching and the physical limits to a controller command."""
    if cmd.p_bat_w is not None:
        p_eng = p_trac_w + p_aux_w - cmd.p_bat_w
        on = bool(cmd.engine_on) or p_eng >= plant.engine_on_min_w
    else:
        p_eng = float(cmd.p_eng_w)
        on = bool(cmd.engine_on) if cmd.engine_on is not None else p_eng > 0
    r = resolve_arrays(p, plant, p_eng, on, p_trac_w, p_aux_w, soc)
    overrides = tuple(name for flag, name in (("forced_on", "engine_forced_on"),
                                              ("discharge_limit", "battery_discharge_limit"),
                                              ("charge_limit", "battery_charge_limit")) if bool(r[flag]))
    return StepInputs(float(r["p_trac_w"]), float(r["p_eng_w"]), float(r["p_bat_w"]),
                      bool(r["engine_on"]), overrides, float(r["shortfall_w"]))


def engine_outputs(p: VehicleParams, p_eng_w, engine_on, t_cl_c, t_cat_c=None):
    """Engine speed (rad/s), torque (N m) and fuel rate (g/s: alpha(T_cl) and the catalyst-heating
    fuel at T_cat, both at the step's start and held) of the inputs a step applies; zero with the
    engine off. ``t_cat_c=None`` leaves the catalyst-heating fuel out. Works on arrays."""
    on = np.asarray(engine_on, float)
    omega = m.engine_speed_radps(p, p_eng_w) * on
    tau = m.engine_torque_nm(p, p_eng_w) * on
    fuel = m.fuel_rate_gps(p, p_eng_w, t_cl_c, on, t_cat_c=t_cat_c)
    return omega, tau, fuel


def _derivatives(p: VehicleParams, x, p_eng_w, p_bat_w, on, fuel_gps, omega, tau, v_mps,
                 t_amb_c: float, heating: bool):
    soc, t_cl, t_cat = x[0], x[1], x[2]
    q = m.coolant_heat_flows_w(p, t_cl, t_amb_c, v_mps, p_eng_w, fuel_gps, heating)
    dsoc = m.soc_derivative(p, soc, p_bat_w)
    dcl = m.coolant_net_heat_w(q) / p.thermal.m_c_j_per_k
    dcat = m.catalyst_derivative(p, t_cat, t_amb_c, v_mps, omega, tau, on)
    # accumulated energies of each heat flow (J), integrated by the same RK4 as the states
    return (dsoc, dcl, dcat, q["q_fuel"], q["p_eng"], q["q_exh"], q["q_air"], q["q_heat"], q["q_ehr"])


def advance(p: VehicleParams, plant: PlantSettings, soc, t_cl_c, t_cat_c, p_eng_w, p_bat_w,
            engine_on, fuel_gps, omega, tau, v_mps, t_amb_c: float, heating: bool):
    """One plant step: RK4 with ``plant.substeps`` substeps over ``plant.dt_s``, inputs held.

    Works on numpy arrays of any broadcastable shapes (the DP calls it over its grid). Returns
    (soc, t_cl, t_cat) at the step's end and the energies (J) of the coolant heat flows q_fuel,
    p_eng, q_exh, q_air, q_heat, q_ehr over the step."""
    h = plant.dt_s / plant.substeps
    on = np.asarray(engine_on, float)
    zero = 0.0 * np.asarray(t_cl_c, float)
    xs = (soc, t_cl_c, t_cat_c, zero, zero, zero, zero, zero, zero)

    def f(y):
        return _derivatives(p, y, p_eng_w, p_bat_w, on, fuel_gps, omega, tau, v_mps, t_amb_c, heating)

    for _ in range(plant.substeps):
        k1 = f(xs)
        k2 = f(tuple(a + 0.5 * h * b for a, b in zip(xs, k1)))
        k3 = f(tuple(a + 0.5 * h * b for a, b in zip(xs, k2)))
        k4 = f(tuple(a + h * b for a, b in zip(xs, k3)))
        xs = tuple(a + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(xs, k1, k2, k3, k4))
    return xs[:3], xs[3:]


def simulate(vehicle: VehicleParams, speed_mps, conditions: Conditions, constraints: Constraints,
             controller: Controller, plant: PlantSettings) -> SimResult:
    """Run ``controller`` on the plant over the 1 Hz (``plant.dt_s``) speed trace ``speed_mps``."""
    v = np.asarray(speed_mps, dtype=float)
    if v.ndim != 1 or len(v) < 2:
        raise ValueError(f"speed trace must be 1-D with at least 2 samples; got shape {v.shape}")
    if not np.all(np.isfinite(v)) or v.min() < 0:
        bad = v[~np.isfinite(v) | (v < 0)][0]
        raise ValueError(f"speed trace has value {bad}: speeds must be finite and >= 0 m/s")
    p, dt, n = vehicle, plant.dt_s, len(v)
    t_amb = conditions.t_amb_c
    p_aux = float(m.aux_power_w(p, conditions.heating))
    x = np.array([conditions.soc0, conditions.t_cl0_c, conditions.t_cat0_c], float)
    pos = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])

    rows: list[dict[str, Any]] = []
    heat_rows: list[np.ndarray] = []
    overrides: dict[str, int] = {}
    shortfall: list[float] = []
    on_prev = False
    for k in range(n - 1):
        p_wheel = float(m.wheel_power_w(p, v[k], v[k + 1], dt))
        p_trac, _ = m.traction_power_w(p, p_wheel)
        state = PlantState(k, k * dt, pos[k], v[k], x[0], x[1], x[2], on_prev, float(p_trac),
                           p_aux, t_amb)
        cmd = controller.command(k, state)
        u = resolve_command(p, plant, cmd, float(p_trac), p_aux, x[0])
        for name in u.overrides:
            overrides[name] = overrides.get(name, 0) + 1
        shortfall.append(u.shortfall_w)
        omega, tau, fuel = (float(a) for a in engine_outputs(p, u.p_eng_w, u.engine_on, x[1], x[2]))
        rows.append({"t_s": k * dt, "pos_m": pos[k], "v_mps": v[k], "p_trac_w": u.p_trac_w,
                     "p_eng_w": u.p_eng_w, "p_bat_w": u.p_bat_w, "engine_on": u.engine_on,
                     "omega_radps": omega, "tau_nm": tau, "fuel_gps": fuel, "soc": x[0],
                     "t_cl_c": x[1], "t_cat_c": x[2], "t_amb_c": t_amb, **cmd.info})
        xn, q = advance(p, plant, x[0], x[1], x[2], u.p_eng_w, u.p_bat_w, u.engine_on, fuel,
                        omega, tau, v[k], t_amb, conditions.heating)
        heat_rows.append(np.array(q, float))
        x = np.array(xn, float)
        on_prev = u.engine_on
        if not (0.0 <= x[0] <= 1.0) or not np.all(np.isfinite(x)):
            raise FloatingPointError(f"plant state left its physical range at t={k * dt + dt:.0f} s: "
                                     f"soc={x[0]:.4f}, t_cl={x[1]:.1f} C, t_cat={x[2]:.1f} C")
    rows.append({"t_s": (n - 1) * dt, "pos_m": pos[-1], "v_mps": v[-1], "p_trac_w": 0.0,
                 "p_eng_w": 0.0, "p_bat_w": 0.0, "engine_on": False, "omega_radps": 0.0,
                 "tau_nm": 0.0, "fuel_gps": 0.0, "soc": x[0], "t_cl_c": x[1], "t_cat_c": x[2],
                 "t_amb_c": t_amb})
    traj = pd.DataFrame(rows)
    extra = [c for c in traj.columns if c not in TRAJECTORY_COLUMNS]
    traj = traj[TRAJECTORY_COLUMNS + extra]
    traj["engine_on"] = traj["engine_on"].astype(bool)
    heat = pd.DataFrame(heat_rows, columns=["q_fuel_j", "p_eng_j", "q_exh_j", "q_air_j", "q_heat_j",
                                            "q_ehr_j"])
    summary = summarize(p, traj, conditions, constraints, plant, overrides, np.array(shortfall))
    return SimResult(traj, summary, heat)
