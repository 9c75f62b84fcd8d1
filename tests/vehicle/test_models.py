"""Vehicle models against hand computations from SPEC section 2 and the paper's Appendix."""
import math

import casadi as ca
import numpy as np
import pytest

from iptm.vehicle import models as m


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
    # b1 (T_cat - T_amb) + b2 = -1e-3 * 307 - 0.2
    assert m.catalyst_derivative(vehicle, 300.0, -7.0, 10.0, 0.0, 0.0, 0.0) == pytest.approx(-0.507, abs=1e-12)


def test_road_load_power_at_constant_speed(vehicle):
    v = 20.0
    force = 81.3 + 2.94 * v + 0.307 * v**2  # 262.9 N
    assert force == pytest.approx(262.9)
    assert m.wheel_power_w(vehicle, v, v) == pytest.approx(force * v, rel=1e-12)
    p_trac, friction = m.traction_power_w(vehicle, force * v)
    assert p_trac == pytest.approx(force * v / 0.9) and friction == 0.0


def test_wheel_power_is_kinetic_energy_change_plus_losses(vehicle):
    # 0 -> 10 m/s in 1 s: m a v_mid + F(v_mid) v_mid with v_mid = 5
    p = m.wheel_power_w(vehicle, 0.0, 10.0)
    assert p == pytest.approx(0.5 * 1530 * 100 + (81.3 + 2.94 * 5 + 0.307 * 25) * 5)


def test_regen_limited_by_mg2_rest_friction(vehicle):
    p_trac, friction = m.traction_power_w(vehicle, -100e3)
    regen_wheel = 60e3 / 0.9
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


def test_alpha_cold_penalty(vehicle):
    assert m.alpha(vehicle, 20.0) == pytest.approx(1.2)
    assert m.alpha(vehicle, 40.0) == pytest.approx(1 + 0.2 * 0.5**2)
    assert m.alpha(vehicle, 60.0) == pytest.approx(1.0)
    assert m.alpha(vehicle, 90.0) == pytest.approx(1.0)
    assert m.alpha(vehicle, -7.0) == pytest.approx(1.2)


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
])
def test_casadi_and_numpy_give_the_same_values(vehicle, fn, args):
    """One implementation serves both backends: evaluate it with CasADi symbols and compare."""
    syms = [ca.SX.sym(f"x{i}") for i in range(len(args))]
    f = ca.Function("f", syms, [fn(vehicle, *syms)])
    assert float(f(*args)) == pytest.approx(float(fn(vehicle, *args)), rel=1e-10)


def test_smooth_variants_converge_to_true_switching(vehicle):
    for eps in (100.0, 10.0):
        err = abs(float(m.fuel_rate_warm_gps(vehicle, 10e3, smooth=eps)) - 10 * 220 / 3600)
        assert err < 1e-5 * eps
    pts = np.linspace(-5e3, 5e3, 11)
    s = np.asarray(m.battery_resistance_ohm(vehicle, pts, smooth=50.0))
    assert np.all(np.diff(s) <= 0) and s[0] == pytest.approx(0.44) and s[-1] == pytest.approx(0.42)
