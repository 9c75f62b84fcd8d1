"""Vehicle power and thermal models (SPEC section 2, paper Eq. 1-6).

Every function takes floats, numpy arrays or CasADi symbols. The keyword ``smooth`` (None for the
plant's true switching) selects the differentiable variant for the MPC; ``engine_on`` is a 0/1
number for the plant and may be any expression in [0, 1] in an optimisation.
Units: W, J, kg, s, m/s, rad/s, N m, degrees C, SOC as a fraction.
"""
from __future__ import annotations

import math

import numpy as np

from iptm.vehicle import ops
from iptm.vehicle.params import VehicleParams

RPM_TO_RADPS = 2.0 * math.pi / 60.0


# --- road load and traction -------------------------------------------------------------------

def road_load_force_n(p: VehicleParams, v_mps):
    """F = f0 + f1 v + f2 v^2 (grade 0). f0 acts only while moving (no creep at standstill)."""
    rl = p.road_load
    moving = ops.step(v_mps - 1e-3)
    return rl.f0_n * moving + rl.f1_n_per_mps * v_mps + rl.f2_n_per_mps2 * v_mps**2


def wheel_power_w(p: VehicleParams, v_from_mps, v_to_mps, dt_s: float = 1.0):
    """Mean power at the wheels over a step from v_from to v_to at constant acceleration.

    Uses the mid-step speed, so m*a*v_mid*dt equals the kinetic-energy change exactly."""
    a = (v_to_mps - v_from_mps) / dt_s
    v_mid = 0.5 * (v_from_mps + v_to_mps)
    return (p.mass_kg * a + road_load_force_n(p, v_mid)) * v_mid


def aux_power_w(p: VehicleParams, heating: bool = True):
    a = p.aux
    return a.base_w + a.coolant_pump_w + (a.blower_w if heating else 0.0)


def traction_power_w(p: VehicleParams, p_wheel_w, smooth: float | None = None):
    """Electrical-bus traction power P_trac from wheel power, before the battery charge limit.

    Motoring: P_wheel / eta; braking: eta * P_wheel, limited by MG2 (regeneration beyond MG2 goes
    to the friction brakes). Returns (p_trac_w, p_friction_w >= 0 at the wheels).
    The battery charge limit is applied by the plant, which knows P_eng and P_aux."""
    eta = p.electric.eta_path
    drive = ops.relu(p_wheel_w, smooth)
    brake = drive - p_wheel_w  # >= 0
    regen_wheel = brake - ops.relu(brake - p.electric.mg2_p_max_w / eta, smooth)
    friction = brake - regen_wheel
    return drive / eta - eta * regen_wheel, friction


# --- engine -----------------------------------------------------------------------------------

def _ool_tables(p: VehicleParams):
    e = p.engine
    p_w = [0.0] + [k * 1e3 for k in e.ool_p_kw]
    rpm = [e.idle_rpm] + list(e.ool_rpm)
    tau = [0.0] + list(e.ool_tau_nm)
    fuel = [e.idle_fuel_gps] + [k * b / 3600.0 for k, b in zip(e.ool_p_kw, e.ool_bsfc_g_per_kwh)]
    return p_w, rpm, tau, fuel


def engine_speed_radps(p: VehicleParams, p_eng_w, smooth: float | None = None):
    """Engine speed on the OOL at power P (idle speed at P = 0), rad/s."""
    p_w, rpm, _, _ = _ool_tables(p)
    return RPM_TO_RADPS * ops.piecewise_linear(p_eng_w, p_w, rpm, smooth)


def engine_torque_nm(p: VehicleParams, p_eng_w, smooth: float | None = None):
    """Engine brake torque on the OOL at power P (0 at idle), N m."""
    p_w, _, tau, _ = _ool_tables(p)
    return ops.piecewise_linear(p_eng_w, p_w, tau, smooth)


_LN10 = math.log(10.0)


def _walther_constants(nu40_cst: float, nu100_cst: float) -> tuple[float, float]:
    """ASTM D341 (Walther): log10 log10(nu + 0.7) = A - B log10(T/K), through two points."""
    y40 = math.log10(math.log10(nu40_cst + 0.7))
    y100 = math.log10(math.log10(nu100_cst + 0.7))
    x40, x100 = math.log10(313.15), math.log10(373.15)
    b = (y40 - y100) / (x100 - x40)
    return y40 + b * x40, b


def oil_viscosity_cst(p: VehicleParams, t_c):
    """Kinematic viscosity of the engine oil at t_c (C), mm^2/s, by ASTM D341 through the oil's
    40 C and 100 C values (engine oil taken at the coolant temperature)."""
    al = p.engine.alpha
    a, b = _walther_constants(al.oil_nu40_cst, al.oil_nu100_cst)
    inner = a - b * ops.log(t_c + 273.15) / _LN10          # log10 log10(nu + 0.7)
    return ops.exp(_LN10 * ops.exp(_LN10 * inner)) - 0.7


def alpha(p: VehicleParams, t_cl_c, smooth: float | None = None):
    """Cold-engine fuel multiplier of the coolant temperature (paper Eq. 4-5):

        alpha = [1 + phi ((nu(T_e)/nu(T_w))^n - 1)] [1 + e (T_w - T_e)],  T_e = min(T_cl, T_w).

    First factor: fuel at a given brake power scales with indicated power P_b + P_f, and the
    friction P_f of a cold engine grows with oil viscosity as nu^n (Shayler et al.), so with
    phi = P_f / (P_b + P_f) of the warm engine the fuel ratio is 1 + phi ((nu/nu_w)^n - 1). Second:
    warm-up enrichment and cold-wall heat loss, a fuel share e per K of coolant below warm (linear,
    as ECU warm-up enrichment tables are). Both are 1 at and above T_w (the paper: the penalty
    vanishes near 60 C), continuous, and non-increasing in T_cl (strictly while either term is
    active), defined for any T_cl above -273 C. ``smooth`` (C) rounds the kink at T_w for the MPC.
    The catalyst-heating fuel, which depends on T_cat, is :func:`catalyst_heating_fuel_gps`."""
    al = p.engine.alpha
    t_e = t_cl_c - ops.relu(t_cl_c - al.t_warm_c, smooth)
    nu_w = float(oil_viscosity_cst(p, al.t_warm_c))
    ratio_pow = ops.exp(al.viscosity_exponent * (ops.log(oil_viscosity_cst(p, t_e)) - math.log(nu_w)))
    friction = 1.0 + al.friction_share * (ratio_pow - 1.0)
    return friction * (1.0 + al.enrichment_per_k * (al.t_warm_c - t_e))


def catalyst_heating_fuel_gps(p: VehicleParams, t_cat_c, smooth: float | None = None):
    """Extra fuel (g/s, engine on) of catalyst heating: after a cold start the engine ECU retards
    the ignition until the catalyst lights off, burning fuel for exhaust heat at almost no brake
    power. ``extra_fuel_gps`` at and below light-off - band, fading linearly to 0 at light-off;
    non-increasing and continuous in T_cat. ``smooth`` (C) rounds both ends of the fade."""
    ch = p.engine.catalyst_heating
    share = ops.clip((ch.t_light_off_c - t_cat_c) / ch.band_c, 0.0, 1.0,
                     None if smooth is None else smooth / ch.band_c)
    return ch.extra_fuel_gps * share


def fuel_rate_warm_gps(p: VehicleParams, p_eng_w, smooth: float | None = None):
    """Warm fuel rate on the OOL (idle fuel at P = 0, then BSFC-line points), g/s."""
    p_w, _, _, fuel = _ool_tables(p)
    return ops.piecewise_linear(p_eng_w, p_w, fuel, smooth)


def fuel_rate_gps(p: VehicleParams, p_eng_w, t_cl_c, engine_on, smooth: float | None = None,
                  t_cat_c=None):
    """Eq. 4-5 plus catalyst heating: m_fuel = alpha(T_cl) f_fuel(P_eng) + m_cat(T_cat) with the
    engine on, 0 with it off. ``t_cat_c=None`` leaves the catalyst-heating fuel out (a model
    without the catalyst state)."""
    fuel = alpha(p, t_cl_c, smooth) * fuel_rate_warm_gps(p, p_eng_w, smooth)
    if t_cat_c is not None:
        fuel = fuel + catalyst_heating_fuel_gps(p, t_cat_c, smooth)
    return engine_on * fuel


# --- battery ----------------------------------------------------------------------------------

def open_circuit_voltage_v(p: VehicleParams, soc, smooth: float | None = None):
    """Pack U_oc(SOC), linear interpolation of the INL table (linear extrapolation outside)."""
    b = p.battery
    return ops.piecewise_linear(soc, b.soc_grid, b.u_oc_v, smooth)


def battery_resistance_ohm(p: VehicleParams, p_bat_w, smooth: float | None = None):
    """R_dis when discharging (P_bat > 0), R_chg when charging; smooth blends over ``smooth`` W."""
    b = p.battery
    s = ops.step(p_bat_w, smooth)
    return b.r_chg_ohm + (b.r_dis_ohm - b.r_chg_ohm) * s


def battery_current_a(p: VehicleParams, soc, p_bat_w, smooth: float | None = None):
    """Current drawn for terminal power P_bat: I = (U - sqrt(U^2 - 4 R P)) / (2 R)."""
    u = open_circuit_voltage_v(p, soc, smooth)
    r = battery_resistance_ohm(p, p_bat_w, smooth)
    return (u - ops.sqrt(u**2 - 4.0 * r * p_bat_w)) / (2.0 * r)


def soc_derivative(p: VehicleParams, soc, p_bat_w, smooth: float | None = None):
    """Eq. 2 with the physically consistent sign: SOC' = -I / C_bat (P_bat > 0 discharges)."""
    return -battery_current_a(p, soc, p_bat_w, smooth) / p.battery.capacity_c


def battery_power_max_w(p: VehicleParams, soc):
    """Largest terminal power the pack can deliver: its rating, or 80 % of the matched-load limit
    U^2/(4R) (terminal voltage stays above ~0.72 U_oc, and Eq. 2's square root stays real while
    SOC falls within the step)."""
    u = open_circuit_voltage_v(p, soc)
    return np.minimum(p.battery.p_dis_max_w, 0.8 * u**2 / (4 * p.battery.r_dis_ohm))


# --- coolant (Eq. 3) ----------------------------------------------------------------------------

def heater_capacity_w(p: VehicleParams, t_cl_c, t_amb_c, smooth: float | None = None):
    """Heat the heater core can pass to fresh inlet air: eps * m_air c_p * max(T_cl - T_amb, 0)
    (effectiveness-NTU with the air side as C_min). ``smooth`` in C."""
    h = p.thermal.heater
    return h.effectiveness * h.air_flow_kg_per_s * h.air_cp_j_per_kg_k * ops.relu(t_cl_c - t_amb_c, smooth)


def heater_demand_w(p: VehicleParams, t_amb_c):
    """Steady heat the cabin needs to hold its set point with fresh inlet air at ambient:
    (UA_cabin + m_air c_p) (T_set - T_amb), 0 when ambient is at or above the set point."""
    h = p.thermal.heater
    return (h.cabin_ua_w_per_k + h.air_flow_kg_per_s * h.air_cp_j_per_kg_k) * ops.relu(h.t_set_c - t_amb_c)


def heater_heat_w(p: VehicleParams, t_cl_c, t_amb_c, heating: bool = True, smooth: float | None = None):
    """Q_heat drawn from the coolant: min(capacity(T_cl), demand(T_amb)); 0 with heating off.
    ``smooth`` (C) turns both kinks into softplus of that width in temperature."""
    if not heating:
        return 0.0 * t_cl_c
    h = p.thermal.heater
    cap = heater_capacity_w(p, t_cl_c, t_amb_c, smooth)
    dem = heater_demand_w(p, t_amb_c)
    slope = h.effectiveness * h.air_flow_kg_per_s * h.air_cp_j_per_kg_k
    return cap - ops.relu(cap - dem, None if smooth is None else smooth * slope)


def ehr_heat_w(p: VehicleParams, t_cl_c, q_exh_engine_out_w, smooth: float | None = None):
    """Exhaust heat recirculated into the coolant: recovered * postcat * (1 - open(T_cl)) * Q_exh,
    open rising linearly from 0 at t_open_start_c to 1 at t_open_full_c (wax actuator)."""
    e = p.thermal.ehr
    span = e.t_open_full_c - e.t_open_start_c
    opened = ops.clip((t_cl_c - e.t_open_start_c) / span, 0.0, 1.0,
                      None if smooth is None else smooth / span)
    return e.recovered_share * e.postcat_share * (1.0 - opened) * q_exh_engine_out_w


def coolant_heat_flows_w(p: VehicleParams, t_cl_c, t_amb_c, v_mps, p_eng_w, fuel_gps,
                         heating: bool = True, smooth: float | None = None):
    """The heat flows of Eq. 3 (W): q_fuel, p_eng, q_exh (exhaust heat leaving the vehicle, after
    the recirculation), q_ehr (exhaust heat recirculated into the coolant), q_air, q_heat.
    M C T_cl' = q_fuel - p_eng - q_exh - q_air - q_heat (= k W + q_ehr - q_air - q_heat, W the
    waste heat q_fuel - p_eng)."""
    th = p.thermal
    q_fuel = p.engine.lhv_j_per_kg * fuel_gps * 1e-3
    q_exh_out = (1.0 - th.k_coolant) * (q_fuel - p_eng_w)
    q_ehr = ehr_heat_w(p, t_cl_c, q_exh_out, smooth)
    q_air = ((th.air_w_per_k + th.air_w_per_k_per_mps * v_mps) * (t_cl_c - t_amb_c)
             + th.radiator_w_per_k * ops.relu(t_cl_c - th.thermostat_c, smooth))
    q_heat = heater_heat_w(p, t_cl_c, t_amb_c, heating, smooth)
    return {"q_fuel": q_fuel, "p_eng": p_eng_w, "q_exh": q_exh_out - q_ehr, "q_ehr": q_ehr,
            "q_air": q_air, "q_heat": q_heat}


def coolant_net_heat_w(q):
    """Right-hand side of Eq. 3 from the heat flows: q_fuel - P_eng - q_exh - q_air - q_heat."""
    return q["q_fuel"] - q["p_eng"] - q["q_exh"] - q["q_air"] - q["q_heat"]


def coolant_derivative(p: VehicleParams, t_cl_c, t_amb_c, v_mps, p_eng_w, fuel_gps,
                       heating: bool = True, smooth: float | None = None):
    q = coolant_heat_flows_w(p, t_cl_c, t_amb_c, v_mps, p_eng_w, fuel_gps, heating, smooth)
    return coolant_net_heat_w(q) / p.thermal.m_c_j_per_k


# --- catalyst (Eq. 6) ---------------------------------------------------------------------------

def catalyst_derivative(p: VehicleParams, t_cat_c, t_amb_c, v_mps, omega_radps, tau_nm, engine_on,
                        smooth: float | None = None):
    """Eq. 6 (omega rad/s, tau N m, V m/s, T C), blended by engine_on in [0, 1].

    Engine-off branch: b1 (T_cat - T_amb) + b2 * fade, fade = clip((T_cat - T_amb) / band, 0, 1)
    with band = ``catalyst.off_floor_band_c``: as printed above T_amb + band, and the constant b2
    fades out near ambient so a parked catalyst settles at ambient instead of 200 K below it
    (b2 / b1). Without a band (None) the branch is Eq. 6 as printed. ``smooth`` (C) rounds the fade."""
    c = p.catalyst
    d_t = t_cat_c - t_amb_c
    d_on = ((c.a1 + c.a2 * v_mps) * d_t + c.a3 * omega_radps
            + c.a4 * omega_radps**2 + c.a5 * tau_nm + c.a6 * tau_nm**2
            + c.a7 * omega_radps**2 * tau_nm + c.a8)
    band = getattr(c, "off_floor_band_c", None)
    fade = 1.0 if band is None else ops.clip(d_t / band, 0.0, 1.0, None if smooth is None else smooth / band)
    d_off = c.b1 * d_t + c.b2 * fade
    return engine_on * d_on + (1.0 - engine_on) * d_off
