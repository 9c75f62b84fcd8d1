"""Run summary: fuel, SOC-corrected fuel, engine use, state extremes and constraint violations; and
the stops and traction energy of a speed trace (the traffic stage's ego table and the eco comparison
count them alike)."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams


def count_stops(v_mps: np.ndarray, stop_speed_mps: float, release_mps: float) -> int:
    """Number of stops: the speed falls below ``stop_speed_mps`` after having been above
    ``release_mps`` (hysteresis; a trip starting at rest does not count as a stop)."""
    n, moving = 0, False
    for v in np.asarray(v_mps, dtype=float):
        if moving and v < stop_speed_mps:
            n += 1
            moving = False
        elif not moving and v > release_mps:
            moving = True
    return n


def traction_energy_j(vp: VehicleParams, v_mps: np.ndarray, dt_s: float = 1.0) -> float:
    """Positive wheel (traction) energy of a speed trace: sum of max(P_wheel, 0) dt, with the
    road-load model of the vehicle (iptm.vehicle.models.wheel_power_w, exact kinetic energy
    change per step). Braking energy is not credited: this is what eco-driving saves."""
    v = np.asarray(v_mps, dtype=float)
    if v.size < 2:
        return 0.0
    p = m.wheel_power_w(vp, v[:-1], v[1:], dt_s)
    return float(np.sum(np.maximum(p, 0.0)) * dt_s)


def battery_chemical_energy_j(p: VehicleParams, soc_from: float, soc_to: float) -> float:
    """Energy released by the pack going from soc_from to soc_to: C_bat * integral of U_oc dSOC."""
    s = np.linspace(soc_to, soc_from, 201)
    u = np.asarray(m.open_circuit_voltage_v(p, s), float)
    return float(p.battery.capacity_c * np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(s)))


def nec_fuel_energy_rel(vehicle, soc_init: float, soc_end: float, fuel_g: float) -> float:
    """SAE J1711 charge balance: net battery energy change (C_bat x integral of U_oc dSOC, + when the
    pack gained) over the fuel energy of the run."""
    e_fuel = fuel_g * 1e-3 * vehicle.engine.lhv_j_per_kg
    gained = -battery_chemical_energy_j(vehicle, soc_init, soc_end)
    return gained / e_fuel if e_fuel > 0 else math.inf


def soc_corrected_fuel_g(p: VehicleParams, traj: pd.DataFrame, dt_s: float) -> tuple[float, float]:
    """Fuel plus the fuel equivalent of the net battery energy used (SPEC section 7).

    m_eq = E_bat / (LHV * eta_eng * eta_path): the battery energy E_bat drawn over the trip
    (C * integral of U_oc dSOC) would have to be made by the engine at its mean efficiency while
    producing power, eta_eng (engine work / fuel energy over the steps with P_eng > 0; idling
    burns fuel but makes no work, and would not be extended to recharge the pack), and stored
    through the electric path once. With no engine work on the trip the best OOL efficiency is
    used. Negative E_bat (the trip charged the pack) credits fuel. Returns (fuel_corr_g, eta_eng)."""
    fuel_g = float(traj["fuel_gps"].sum() * dt_s)
    lhv = p.engine.lhv_j_per_kg
    working = traj["p_eng_w"] > 0
    w_eng = float(traj.loc[working, "p_eng_w"].sum() * dt_s)
    fuel_working_g = float(traj.loc[working, "fuel_gps"].sum() * dt_s)
    if fuel_working_g > 0 and w_eng > 0:
        eta_eng = w_eng / (fuel_working_g * 1e-3 * lhv)
    else:
        eta_eng = 3.6e6 / (min(p.engine.ool_bsfc_g_per_kwh) * 1e-3 * lhv)
    e_bat = battery_chemical_energy_j(p, float(traj["soc"].iloc[0]), float(traj["soc"].iloc[-1]))
    m_eq = e_bat / (lhv * eta_eng * p.electric.eta_path) * 1e3
    return fuel_g + m_eq, eta_eng


def _exceedance(excess: np.ndarray, dt_s: float, name: str) -> dict[str, Any] | None:
    ex = np.clip(np.nan_to_num(excess, nan=0.0), 0, None)
    if not np.any(ex > 1e-9):
        return None
    return {"constraint": name, "magnitude": float(ex.max()), "duration_s": float((ex > 1e-9).sum() * dt_s)}


def violations(traj: pd.DataFrame, conditions: Conditions, c: Constraints, dt_s: float,
               shortfall_w: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Every constraint exceeded at any sample: name, largest magnitude (unit of the constraint),
    duration. The T_cat and T_cl floors bind from the first sample at or above them (a cold start
    is not a violation until light-off / the coolant floor is reached)."""
    soc, tcl, tcat = (traj[c_].to_numpy(float) for c_ in ("soc", "t_cl_c", "t_cat_c"))
    out = [
        _exceedance(c.soc_min - soc, dt_s, "soc_min"),
        _exceedance(soc - c.soc_max, dt_s, "soc_max"),
        _exceedance(tcl - c.t_cl_max_c, dt_s, "t_cl_max"),
    ]
    warm = np.nonzero(tcl >= c.t_cl_min_c - 1e-9)[0]
    if len(warm):
        out.insert(2, _exceedance(c.t_cl_min_c - tcl[warm[0]:], dt_s, "t_cl_min"))
    lit = np.nonzero(tcat >= c.t_cat_min_c - 1e-9)[0]
    if len(lit):
        out.append(_exceedance(c.t_cat_min_c - tcat[lit[0]:], dt_s, "t_cat_min"))
    s0, s1 = soc[0], soc[-1]
    band = c.soc_end_rel_tol * s0
    if abs(s1 - s0) > band + 1e-12:
        out.append({"constraint": "soc_end", "magnitude": float(abs(s1 - s0) - band), "duration_s": 0.0})
    if shortfall_w is not None:
        out.append(_exceedance(np.asarray(shortfall_w, float), dt_s, "traction_shortfall_w"))
    return [v for v in out if v is not None]


def ev_share_second_half(steps: pd.DataFrame, dt_s: float) -> float:
    """Share of the steps in the trip's second half (t >= duration / 2) with the engine off."""
    if steps.empty:
        return 0.0
    half = 0.5 * len(steps) * dt_s
    late = steps[steps["t_s"].to_numpy(float) >= half - 1e-9]
    return float((~late["engine_on"].to_numpy(bool)).mean()) if len(late) else 0.0


def summarize(p: VehicleParams, traj: pd.DataFrame, conditions: Conditions, c: Constraints,
              plant: PlantSettings, overrides: dict[str, int] | None = None,
              shortfall_w: np.ndarray | None = None) -> dict[str, Any]:
    dt = plant.dt_s
    steps = traj.iloc[:-1]
    fuel_g = float(traj["fuel_gps"].sum() * dt)
    fuel_corr, eta_eng = soc_corrected_fuel_g(p, traj, dt)
    dist_km = float(traj["pos_m"].iloc[-1] - traj["pos_m"].iloc[0]) / 1e3
    on = steps["engine_on"].to_numpy(bool)
    idle = on & (steps["p_eng_w"].to_numpy(float) < plant.engine_on_min_w)
    fuel_density_g_per_l = 745.0  # gasoline at 15 C, only for the l/100 km figure
    return {
        "fuel_g": fuel_g,
        "fuel_corr_g": fuel_corr,
        "fuel_l_per_100km": (fuel_g / fuel_density_g_per_l) / dist_km * 100 if dist_km > 0 else float("nan"),
        "distance_km": dist_km,
        "duration_s": float(len(steps) * dt),
        "soc_init": float(traj["soc"].iloc[0]),
        "soc_end": float(traj["soc"].iloc[-1]),
        "soc_end_window_rel": float(c.soc_end_rel_tol),   # the common terminal window the run was held to
        "engine_on_ratio": float(on.mean()) if len(on) else 0.0,
        "idle_s": float(idle.sum() * dt),
        "eta_engine_mean": eta_eng,
        "t_cl_min_c": float(traj["t_cl_c"].min()),
        "t_cl_max_c": float(traj["t_cl_c"].max()),
        "t_cat_min_c": float(traj["t_cat_c"].min()),
        "t_cat_max_c": float(traj["t_cat_c"].max()),
        "soc_min": float(traj["soc"].min()),
        "soc_max": float(traj["soc"].max()),
        "t_soc_max_s": float(traj["t_s"].iloc[int(traj["soc"].to_numpy().argmax())]),
        "t_cl_end_c": float(traj["t_cl_c"].iloc[-1]),
        "t_cat_end_c": float(traj["t_cat_c"].iloc[-1]),
        "t_cat_mean_c": float(traj["t_cat_c"].mean()),
        "ev_share_second_half": ev_share_second_half(steps, dt),
        "violations": violations(traj, conditions, c, dt, shortfall_w),
        "plant_overrides": dict(sorted((overrides or {}).items())),
    }


def solve_stats(ms: list[float]) -> dict[str, float | None]:
    """Median, 95th percentile and maximum of per-step solve times (ms); None for a run without
    solves (the same summary keys for every controller)."""
    if not ms:
        return {"solve_ms_median": None, "solve_ms_p95": None, "solve_ms_max": None}
    a = np.asarray(ms, float)
    return {"solve_ms_median": float(np.median(a)), "solve_ms_p95": float(np.percentile(a, 95)),
            "solve_ms_max": float(a.max())}
