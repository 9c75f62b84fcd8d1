"""Vehicle models against hand computations from SPEC section 2 and the paper's Appendix."""
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from iptm.vehicle import models as m

# the vehicle file read as plain yaml (the fitted values change with a re-fit; the formulas below
# are typed in independently of iptm.vehicle)
RAW = yaml.safe_load((Path(__file__).resolve().parents[2] / "conf" / "vehicle" / "prius_2016.yaml").read_text())
N_EXP = RAW["engine"]["alpha"]["viscosity_exponent"]
E_PER_K = RAW["engine"]["alpha"]["enrichment_per_k"]
CAT_FUEL = RAW["engine"]["catalyst_heating"]["extra_fuel_gps"]


def test_catalyst_derivative_engine_on_hand_computed(vehicle):
    t_cat, t_amb, v, w, tau = 300.0, -7.0, 10.0, 200.0, 100.0
    # Eq. 6 with the Appendix parameters typed in by hand
    expected = ((-1.6065e-2 + -1.8535e-06 * v) * (t_cat - t_amb) + 9.8852e-3 * w
                + -8.2564e-05 * w**2 + 5.1029e-3 * tau + -1.6444e-4 * tau**2
                + 1.5473e-6 * w**2 * tau + 6.8078)
    # -4.93765 + 1.97704 - 3.30256 + 0.51029 - 1.64440 + 6.18920 + 6.80780
    assert expected == pytest.approx(5.59972, abs=1e-5)
    assert m.catalyst_derivative(vehicle, t_cat, t_amb, v, w, tau, 1.0) == pytest.approx(expected, rel=1e-12)


def test_catalyst_derivative_engine_off_hand_computed(vehicle):
    # far above ambient (T - T_amb = 307 K > 50 K band): Eq. 6 as printed, b1 (T_cat - T_amb) + b2
    assert m.catalyst_derivative(vehicle, 300.0, -7.0, 10.0, 0.0, 0.0, 0.0) == pytest.approx(-0.507, abs=1e-12)
    # inside the band the constant fades: 20 K above ambient -> -1e-3 * 20 - 0.2 * 20 / 50
    assert m.catalyst_derivative(vehicle, 13.0, -7.0, 10.0, 0.0, 0.0, 0.0) == pytest.approx(-0.1, abs=1e-12)
    assert m.catalyst_derivative(vehicle, -7.0, -7.0, 10.0, 0.0, 0.0, 0.0) == 0.0
    assert m.catalyst_derivative(vehicle, -17.0, -7.0, 10.0, 0.0, 0.0, 0.0) > 0


def test_catalyst_never_below_ambient_when_parked(vehicle):
    """An hour parked from 300 C at 24 C ambient, integrated independently (solve_ivp, tight
    tolerances): the catalyst approaches ambient from above and never goes below it. With the
    printed branch (no floor) it falls far below ambient within the hour."""
    from scipy.integrate import solve_ivp
    t_amb = 24.0
    sol = solve_ivp(lambda _, y: [m.catalyst_derivative(vehicle, y[0], t_amb, 0.0, 0.0, 0.0, 0.0)],
                    (0, 3600), [300.0], rtol=1e-10, atol=1e-10, dense_output=True, max_step=5.0)
    y = sol.sol(np.linspace(0, 3600, 3601))[0]
    assert y.min() >= t_amb - 1e-6 and y[-1] < t_amb + 1.0 and np.all(np.diff(y) <= 1e-9)
    printed = vehicle.catalyst.model_copy(update={"off_floor_band_c": None})
    veh_printed = vehicle.model_copy(update={"catalyst": printed})
    y_p = solve_ivp(lambda _, y: [m.catalyst_derivative(veh_printed, y[0], t_amb, 0.0, 0.0, 0.0, 0.0)],
                    (0, 3600), [300.0], rtol=1e-10, atol=1e-10).y[0, -1]
    assert y_p < t_amb - 50     # the unfloored branch overshoots ambient (what the floor fixes)


def test_road_load_power_at_constant_speed(vehicle):
    v = 20.0
    # EPA target coefficients 18.272 lbf, 0.29545 lbf/mph, 0.013793 lbf/mph^2 in SI: 262.9 N at 20 m/s
    lbf, mph = 4.4482216152605, 0.44704
    force = 18.272 * lbf + 0.29545 * lbf / mph * v + 0.013793 * lbf / mph**2 * v**2
    assert force == pytest.approx(262.88, abs=0.01)
    assert m.wheel_power_w(vehicle, v, v) == pytest.approx(force * v, rel=1e-4)
    p_trac, friction = m.traction_power_w(vehicle, force * v)
    assert p_trac == pytest.approx(force * v / 0.9) and friction == 0.0


def test_wheel_power_is_kinetic_energy_change_plus_losses(vehicle):
    # 0 -> 10 m/s in 1 s: m a v_mid + F(v_mid) v_mid with v_mid = 5
    p = m.wheel_power_w(vehicle, 0.0, 10.0)
    assert p == pytest.approx(0.5 * 1530.9 * 100 + (81.278 + 2.9398 * 5 + 0.30701 * 25) * 5, rel=1e-12)


def test_regen_limited_by_mg2_rest_friction(vehicle):
    p_trac, friction = m.traction_power_w(vehicle, -100e3)
    regen_wheel = 53e3 / 0.9
    assert p_trac == pytest.approx(-0.9 * regen_wheel)
    assert friction == pytest.approx(100e3 - regen_wheel)


def test_engine_ool_points_and_idle(vehicle):
    assert m.engine_speed_radps(vehicle, 30e3) == pytest.approx(2610 * 2 * math.pi / 60)
    assert m.engine_torque_nm(vehicle, 30e3) == pytest.approx(110.0)
    assert m.fuel_rate_warm_gps(vehicle, 30e3) == pytest.approx(30 * 218 / 3600)
    assert m.fuel_rate_warm_gps(vehicle, 0.0) == pytest.approx(0.10)
    assert m.engine_speed_radps(vehicle, 0.0) == pytest.approx(1000 * 2 * math.pi / 60)
    # between table points: linear in power
    assert m.fuel_rate_warm_gps(vehicle, 35e3) == pytest.approx(0.5 * (30 * 218 + 40 * 225) / 3600)
    assert m.fuel_rate_gps(vehicle, 30e3, 80.0, 0.0) == 0.0


def _oil_nu_by_hand(t_c):
    """ASTM D341 through 45 mm2/s at 40 C and 8.5 at 100 C, typed in independently of the code."""
    y40, y100 = math.log10(math.log10(45.7)), math.log10(math.log10(9.2))
    x40, x100 = math.log10(313.15), math.log10(373.15)
    b = (y40 - y100) / (x100 - x40)
    a = y40 + b * x40
    return 10 ** (10 ** (a - b * math.log10(t_c + 273.15))) - 0.7


def test_oil_viscosity_walther_hand_values(vehicle):
    # the two defining points are reproduced, and the Walther line gives ~560 mm2/s at -7 C
    assert m.oil_viscosity_cst(vehicle, 40.0) == pytest.approx(45.0, rel=1e-9)
    assert m.oil_viscosity_cst(vehicle, 100.0) == pytest.approx(8.5, rel=1e-9)
    assert m.oil_viscosity_cst(vehicle, -7.0) == pytest.approx(_oil_nu_by_hand(-7.0), rel=1e-9)
    assert 500 < _oil_nu_by_hand(-7.0) < 620


def _alpha_by_hand(t):
    """Friction of cold oil times warm-up enrichment, typed in: 1 at and above 60 C."""
    te = min(t, 60.0)
    friction = 1 + 0.2 * ((_oil_nu_by_hand(te) / _oil_nu_by_hand(60.0)) ** N_EXP - 1)
    return friction * (1 + E_PER_K * (60.0 - te))


def test_alpha_cold_penalty_hand_values(vehicle):
    for t in (-20.0, -7.0, 20.0, 40.0, 59.0):
        assert m.alpha(vehicle, t) == pytest.approx(_alpha_by_hand(t), rel=1e-9)
    assert m.alpha(vehicle, 60.0) == pytest.approx(1.0)
    assert m.alpha(vehicle, 90.0) == pytest.approx(1.0)
    # the oil-friction factor alone with Shayler's exponent 0.24 is ~23 % at -7 C, ~9 % at 20 C
    # (the prior of the fit); the fitted curve is at least that cold penalty
    shayler = 1 + 0.2 * ((_oil_nu_by_hand(-7.0) / _oil_nu_by_hand(60.0)) ** 0.24 - 1)
    assert 1.20 < shayler < 1.27
    assert m.alpha(vehicle, -7.0) > 1.2 and m.alpha(vehicle, 20.0) > 1.05


def test_catalyst_heating_fuel_hand_values_monotone_continuous(vehicle):
    """Full extra fuel at and below light-off - band (250 - 50 C), none at and above 250 C, linear
    between; non-increasing and without jumps in T_cat."""
    f = lambda t: float(m.catalyst_heating_fuel_gps(vehicle, t))  # noqa: E731
    assert f(-7.0) == pytest.approx(CAT_FUEL) and f(200.0) == pytest.approx(CAT_FUEL)
    assert f(225.0) == pytest.approx(0.5 * CAT_FUEL) and f(250.0) == 0.0 and f(600.0) == 0.0
    t = np.linspace(-20.0, 400.0, 42001)
    q = np.asarray(m.catalyst_heating_fuel_gps(vehicle, t))
    d = np.diff(q)
    assert np.all(d <= 1e-15) and np.max(np.abs(d)) <= CAT_FUEL / 50.0 * 0.01 + 1e-12


def test_fuel_rate_monotone_and_continuous_in_both_states(vehicle):
    """At a fixed engine power the cold-engine fuel never rises as either state warms, and a
    0.05 K step in either changes it by less than 0.1 %."""
    tcl = np.linspace(-20.0, 100.0, 2401)[:, None]
    tcat = np.linspace(-20.0, 400.0, 8401)[None, :][:, ::20]
    for p_eng in (0.0, 8e3, 30e3):
        f = np.asarray(m.fuel_rate_gps(vehicle, p_eng, tcl, 1.0, t_cat_c=tcat))
        assert np.all(np.diff(f, axis=0) <= 1e-12) and np.all(np.diff(f, axis=1) <= 1e-12)
        assert np.max(np.abs(np.diff(f, axis=0)) / f[1:]) < 1e-3
    # the T_cat argument is what adds the catalyst-heating fuel, and only with the engine on
    base = float(m.fuel_rate_gps(vehicle, 8e3, 20.0, 1.0))
    assert float(m.fuel_rate_gps(vehicle, 8e3, 20.0, 1.0, t_cat_c=20.0)) == pytest.approx(base + CAT_FUEL)
    assert float(m.fuel_rate_gps(vehicle, 8e3, 20.0, 0.0, t_cat_c=20.0)) == 0.0


def test_alpha_continuous_and_monotone_on_minus20_to_100(vehicle):
    t = np.linspace(-20.0, 100.0, 12001)          # 0.01 K grid
    a = np.asarray(m.alpha(vehicle, t))
    assert np.all(np.isfinite(a)) and np.all(a >= 1.0 - 1e-12)
    d = np.diff(a)
    assert np.all(d <= 1e-12)                      # non-increasing everywhere
    assert np.all(d[t[1:] < 59.99] < 0)            # strictly decreasing below T_w = 60 C
    assert np.max(np.abs(d)) < 1e-3                # no jump: steps of 0.01 K change alpha < 0.1 %
    # continuous at T_w from both sides
    assert abs(float(m.alpha(vehicle, 60.0 - 1e-7)) - float(m.alpha(vehicle, 60.0 + 1e-7))) < 1e-8


def test_heater_output_hand_calculation(vehicle):
    """Heater core eps m c_p (T_cl - T_amb), capped by (UA + m c_p)(T_set - T_amb), by hand."""
    eps, mdot, cp, ua, t_set = 0.8, 0.065, 1006.0, 55.0, 22.0
    t_amb = -7.0
    demand = (ua + mdot * cp) * (t_set - t_amb)          # 55 + 65.39 W/K times 29 K = 3491.3 W
    assert demand == pytest.approx(3491.31, abs=0.01)
    assert m.heater_demand_w(vehicle, t_amb) == pytest.approx(demand)
    # cold coolant: capacity-limited, 0.8 * 65.39 * 27 = 1412.4 W at 20 C
    assert m.heater_heat_w(vehicle, 20.0, t_amb) == pytest.approx(eps * mdot * cp * 27.0)
    assert m.heater_heat_w(vehicle, 20.0, t_amb) == pytest.approx(1412.42, abs=0.01)
    # warm coolant: demand-limited (capacity 0.8 * 65.39 * 92 = 4812.7 W > demand)
    assert m.heater_capacity_w(vehicle, 85.0, t_amb) == pytest.approx(4812.70, abs=0.01)
    assert m.heater_heat_w(vehicle, 85.0, t_amb) == pytest.approx(demand)
    # coolant colder than the inlet air gives nothing; heating off or a warm day draws nothing
    assert m.heater_heat_w(vehicle, -10.0, t_amb) == 0.0
    assert m.heater_heat_w(vehicle, 85.0, t_amb, heating=False) == 0.0
    assert m.heater_heat_w(vehicle, 85.0, 24.0) == 0.0


def test_heater_smooth_variant_is_close_and_differentiable(vehicle):
    x = ca.SX.sym("t")
    q = m.heater_heat_w(vehicle, x, -7.0, smooth=0.5)
    f = ca.Function("f", [x], [q, ca.gradient(q, x)])
    # the crossover of capacity and demand (T_cl = 59.74 C) has a finite, intermediate slope
    t_x = -7.0 + 3491.31 / (0.8 * 0.065 * 1006.0)
    val, grad = (float(v) for v in f(t_x))
    assert 0 < grad < 0.8 * 0.065 * 1006.0
    for t in (20.0, 85.0):
        assert float(f(t)[0]) == pytest.approx(float(m.heater_heat_w(vehicle, t, -7.0)), abs=1.0)


def test_ehr_recirculates_while_cold_and_bypasses_when_warm(vehicle):
    q_exh = 8000.0
    assert m.ehr_heat_w(vehicle, 40.0, q_exh) == pytest.approx(0.5 * 0.85 * q_exh)   # 3400 W
    assert m.ehr_heat_w(vehicle, 75.5, q_exh) == pytest.approx(0.5 * 0.85 * q_exh * 0.5)
    assert m.ehr_heat_w(vehicle, 85.0, q_exh) == 0.0
    # in the coolant balance the recirculated heat moves from the exhaust to the coolant
    # (k_coolant of the waste heat goes to the coolant, the rest is exhaust: k is a fitted value)
    k = vehicle.thermal.k_coolant
    q = m.coolant_heat_flows_w(vehicle, 40.0, -7.0, 10.0, 10e3, 0.7, heating=False)
    waste = 43.0e6 * 0.7e-3 - 10e3
    assert q["q_ehr"] == pytest.approx(0.425 * (1 - k) * waste)
    assert q["q_exh"] + q["q_ehr"] == pytest.approx((1 - k) * waste)
    assert m.coolant_net_heat_w(q) == pytest.approx(k * waste + q["q_ehr"] - (15 + 15) * 47.0)


def test_ocv_table_and_resistance_switch(vehicle):
    assert m.open_circuit_voltage_v(vehicle, 0.6) == pytest.approx(216.8)
    assert m.open_circuit_voltage_v(vehicle, 0.65) == pytest.approx(0.5 * (216.8 + 217.5))
    assert m.battery_resistance_ohm(vehicle, 1000.0) == 0.42
    assert m.battery_resistance_ohm(vehicle, -1000.0) == 0.44


def test_soc_derivative_sign_and_closed_form(vehicle):
    u, r, c = 216.8, 0.42, 6.5 * 3600
    i = (u - math.sqrt(u * u - 4 * r * 10e3)) / (2 * r)
    assert m.soc_derivative(vehicle, 0.6, 10e3) == pytest.approx(-i / c)
    assert m.soc_derivative(vehicle, 0.6, -10e3) > 0


@pytest.mark.parametrize("fn,args", [
    (m.fuel_rate_gps, (23e3, 45.0, 1.0)),
    (m.soc_derivative, (0.63, 7e3)),
    (m.engine_speed_radps, (12e3,)),
    (m.catalyst_derivative, (320.0, -7.0, 12.0, 250.0, 100.0, 1.0)),
    (m.catalyst_derivative, (20.0, -7.0, 12.0, 0.0, 0.0, 0.0)),
    (m.alpha, (-12.0,)),
    (m.catalyst_heating_fuel_gps, (215.0,)),
    (lambda p, pe, tcl, on, tcat: m.fuel_rate_gps(p, pe, tcl, on, t_cat_c=tcat), (5e3, 20.0, 1.0, 120.0)),
    (m.heater_heat_w, (35.0, -7.0)),
    (m.coolant_derivative, (45.0, -7.0, 12.0, 12e3, 0.8)),
])
def test_casadi_and_numpy_give_the_same_values(vehicle, fn, args):
    """One implementation serves both backends: evaluate it with CasADi symbols and compare."""
    syms = [ca.SX.sym(f"x{i}") for i in range(len(args))]
    f = ca.Function("f", syms, [fn(vehicle, *syms)])
    assert float(f(*args)) == pytest.approx(float(fn(vehicle, *args)), rel=1e-10)


def test_smooth_variants_converge_to_true_switching(vehicle):
    for eps in (1.0, 0.1):
        for t in (100.0, 210.0, 240.0, 300.0):
            err = abs(float(m.catalyst_heating_fuel_gps(vehicle, t, smooth=eps)) - float(m.catalyst_heating_fuel_gps(vehicle, t)))
            assert err <= CAT_FUEL * eps / 50.0 + 1e-12
        assert abs(float(m.alpha(vehicle, 30.0, smooth=eps)) - float(m.alpha(vehicle, 30.0))) < 1e-6
    for eps in (100.0, 10.0):
        err = abs(float(m.fuel_rate_warm_gps(vehicle, 10e3, smooth=eps)) - 10 * 220 / 3600)
        assert err < 1e-5 * eps
    pts = np.linspace(-5e3, 5e3, 11)
    s = np.asarray(m.battery_resistance_ohm(vehicle, pts, smooth=50.0))
    assert np.all(np.diff(s) <= 0) and s[0] == pytest.approx(0.44) and s[-1] == pytest.approx(0.42)
