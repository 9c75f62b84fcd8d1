"""One stage of the MPC's NLP (:mod:`iptm.control.mpc_nlp`): the vehicle model with the engine's
on/off inside the NLP, integrated over the stage, as a CasADi function of the stage's scaled state,
controls and parameters.

Engine on/off inside the NLP (the "documented method"): the engine is on with the smooth indicator
``on = logistic((P_eng - P_on) / w)`` where ``P_on`` is the plant's own threshold
(``plant.engine_on_min_w``: a battery command leaving less than that for the engine turns it off).
The engine *delivers* ``on * P_eng``; the battery supplies the rest (so below the threshold the
battery covers the whole demand, exactly what the plant does), fuel is ``on * alpha(T_cl) *
f_OOL(P_eng)`` (idle fuel included in f_OOL, so the idle-fuel jump becomes a smooth step), and the
catalyst follows ``on * (engine-on Eq. 6) + (1 - on) * (engine-off Eq. 6)``. In the first
``hull_long_stages`` long stages, ``long_stage_model = hull`` replaces the indicator by the stage's
mean engine power on the convex hull of engine-off and the OOL (:func:`stage_function`). The
remaining kinks (OOL tables, alpha clip, heater and thermostat switches) use the models' ``smooth``
variants.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from iptm.control.mpc_config import MPCConfig
from iptm.vehicle import models as m
from iptm.vehicle import ops
from iptm.vehicle.params import VehicleParams

NX = 3                                   # SOC, T_cl (C), T_cat (C)
# controls per stage: indicator: P_bat (kW), then the slacks of SOC, T_cl, T_cat; decision: P_eng
# (kW), engine on-share, then the slacks. The last stage's SOC slack also softens the terminal
# window (one variable fewer per stage than a terminal slack of its own: smaller Riccati blocks)
NU = {"indicator": 4, "decision": 5}
IS = {"indicator": 1, "decision": 2}     # index of the first slack in u
X_SCALE = np.array([1.0, 10.0, 100.0])   # decision state = physical / scale
NSP = 4                                  # stage parameters: dt, P_trac (kW), v, mask


def best_efficiency_power_w(p: VehicleParams) -> float:
    """The engine power of least fuel per unit of work on the warm OOL (argmin f(P) / P), W: the
    point where the line from the origin (engine off) touches the fuel curve."""
    grid = np.linspace(500.0, p.engine.p_max_w, 4000)
    return float(grid[np.argmin(np.asarray(m.fuel_rate_warm_gps(p, grid)) / grid)])


def stage_function(p: VehicleParams, p_aux_w: float, t_amb_c: float, heating: bool,
                   cfg: MPCConfig, long: bool = False) -> ca.Function:
    """One stage: (x_dec, u, stage params) -> (x_next_dec, fuel g, P_eng kW, P_bat drawn kW).

    ``engine_switching == "indicator"``: u[0] = P_bat (kW), on = logistic indicator of P_eng;
    ``"decision"``: u[0] = P_eng when on (kW), u[1] = on in [0, 1] (share of the stage the engine
    runs), P_bat follows from the bus balance.

    ``long`` with ``long_stage_model == "hull"`` (indicator only): P_eng is the stage's *mean*
    engine power, delivered by running the engine at the best-efficiency point P* for the share
    P_eng / P* of the stage and off otherwise (the battery buffers within the stage), or at P_eng
    all the time above P*. Fuel is then the convex hull of {off} and the warm fuel curve, a line
    from the origin tangent at P* (a long stage lasts dt2_s: the engine can run part of it, which
    the on/off indicator of a stage's mean demand cannot express; it made the 10 s long horizon
    see engine work dearer than it is, and the MPC charged early, issue 14). The catalyst sees the
    on-share, the battery and the coolant the stage's mean powers and fuel (the battery buffering
    within the stage is not modelled: modelled by time shares, it cancelled the gain, issue 14)."""
    sm = cfg.smoothing
    xd = ca.SX.sym("x", NX)
    u = ca.SX.sym("u", NU[cfg.engine_switching])
    sp = ca.SX.sym("sp", NSP)
    dt, p_trac, v = sp[0], sp[1] * 1e3, sp[2]
    hull = long and cfg.long_stage_model == "hull"
    p_run = None
    if cfg.engine_switching == "indicator":
        p_eng = p_trac + p_aux_w - u[0] * 1e3
        if hull:
            p_star = best_efficiency_power_w(p)
            on = p_eng / p_star - ops.relu(p_eng / p_star - 1.0, sm.power_w / p_star)
            p_run = p_star + ops.relu(p_eng - p_star, sm.power_w)   # engine power while it runs
        else:
            on = ops.step(p_eng - sm.engine_on_center_w, sm.engine_on_w)
    else:
        p_eng = u[0] * 1e3
        on = u[1]
    p_eng_del = p_eng if hull else on * p_eng
    p_drawn = p_trac + p_aux_w - p_eng_del
    # keep the battery model's square root real during iterations (the limit itself is a constraint)
    p_cap = 0.98 * float(np.min(np.asarray(p.battery.u_oc_v)[np.asarray(p.battery.soc_grid) >= 0.3]) ** 2
                         / (4.0 * p.battery.r_dis_ohm))
    p_soc = p_drawn - ops.relu(p_drawn - p_cap, sm.power_w)
    p_op = p_eng if p_run is None else p_run    # the engine's operating point while on
    omega = m.engine_speed_radps(p, p_op, sm.power_w)
    tau = m.engine_torque_nm(p, p_op, sm.power_w)

    f_warm = m.fuel_rate_warm_gps(p, p_op, sm.power_w)

    def rhs(x):
        soc, t_cl, t_cat = x[0], x[1], x[2]
        fuel = on * m.alpha(p, t_cl, sm.temp_c) * f_warm
        d_soc = m.soc_derivative(p, soc, p_soc)
        d_cl = m.coolant_derivative(p, t_cl, t_amb_c, v, p_eng_del, fuel, heating, sm.temp_c)
        d_cat = m.catalyst_derivative(p, t_cat, t_amb_c, v, omega, tau, on, sm.temp_c)
        return ca.vertcat(d_soc, d_cl, d_cat), fuel

    x = xd * X_SCALE
    k1, fuel0 = rhs(x)
    if cfg.integrator == "euler":
        x_next = x + dt * k1
    else:
        k2, _ = rhs(x + 0.5 * dt * k1)
        k3, _ = rhs(x + 0.5 * dt * k2)
        k4, _ = rhs(x + dt * k3)
        x_next = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("stage", [xd, u, sp], [x_next / X_SCALE, fuel0 * dt, p_eng * 1e-3, p_drawn * 1e-3],
                       ["x", "u", "sp"], ["x_next", "fuel_g", "p_eng_kw", "p_drawn_kw"])
