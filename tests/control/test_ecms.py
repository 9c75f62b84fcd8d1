"""A-ECMS: the MPC's limits, heat valued instead of a forced idle, the SOC feedback and its
terminal approach, charge sustaining on the cycles it was tuned on."""
import numpy as np
import pytest

from iptm.config import load_config, validate_group
from iptm.control.ecms import ECMSController, default_equivalence_factor, idle_heat_cost_g_per_c
from iptm.control.tune_baseline import final_deceleration_start
from iptm.sim import PlantSetup
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import PlantState, simulate
from iptm.vehicle import models as m

MILD = ["conditions.t_amb_c=24", "conditions.heating=false", "conditions.t_cl0_c=90", "conditions.t_cat0_c=400"]


def _controller(overrides=(), v=None):
    cfg = load_config(list(overrides))
    s = PlantSetup.from_config(cfg)
    v = load_cycle("udds").v_mps.to_numpy() if v is None else v
    return ECMSController.for_trip(validate_group("ecms", cfg["ecms"]), s.vehicle, s.plant, s.constraints,
                                   s.conditions, v), s, v


@pytest.fixture(scope="module")
def udds_winter():
    ctl, s, v = _controller()
    return simulate(s.vehicle, v, s.conditions, s.constraints, ctl, s.plant), ctl, s


@pytest.mark.parametrize("overrides", [[], MILD])
def test_ecms_is_charge_sustaining_before_the_final_stop(overrides, udds_winter):
    """The tuning's criterion (iptm.control.tune_ecms, the baseline tuner's band): SOC within 1 %
    of SOC_0 at the start of UDDS's final deceleration to rest, at -7 C with heating and at 24 C."""
    if overrides:
        ctl, s, v = _controller(overrides)
        res = simulate(s.vehicle, v, s.conditions, s.constraints, ctl, s.plant)
    else:
        res, _, s = udds_winter
        v = load_cycle("udds").v_mps.to_numpy()
    soc = res.trajectory.soc.to_numpy()
    fd = soc[final_deceleration_start(v)] / soc[0] - 1
    from iptm.control.tune_baseline import load_tune_config
    assert abs(fd) <= load_tune_config().constraints.soc_rel_before_final_stop + 1e-12
    assert not [x for x in res.summary["violations"] if x["constraint"] in ("soc_min", "soc_max")]


def test_ecms_keeps_the_mpcs_thermal_limits(udds_winter):
    """A winter UDDS from the paper's state (T_cl 50 C, T_cat 250 C): the coolant never below its
    40 C floor, the catalyst never below light-off (both floors bind from t = 0)."""
    res, ctl, s = udds_winter
    t = res.trajectory
    c = s.constraints
    assert t.t_cl_c.min() >= c.t_cl_min_c - 1e-9 and t.t_cat_c.min() >= c.t_cat_min_c - 1e-9
    assert not [x for x in res.summary["violations"] if x["constraint"].startswith("t_")]
    assert (t["mode"] == "ecms_limit").any()        # the limits did change some choices


def test_idle_heat_cost_by_hand(setup):
    """Fuel per degree an idle engine adds at the floors, against an Euler step of the models'
    own derivatives (the plant integrates RK4: the same to well within 1 % over one second)."""
    p, c, plant, cond = setup.vehicle, setup.constraints, setup.plant, setup.conditions
    g_cl, g_cat = idle_heat_cost_g_per_c(p, plant, cond.t_amb_c, cond.heating, c.t_cl_min_c, c.t_cat_min_c, 0.6)
    fuel = float(m.fuel_rate_gps(p, 0.0, c.t_cl_min_c, 1.0))
    omega, tau = float(m.engine_speed_radps(p, 0.0)), float(m.engine_torque_nm(p, 0.0))
    d_cl = (m.coolant_derivative(p, c.t_cl_min_c, cond.t_amb_c, 0.0, 0.0, fuel, cond.heating)
            - m.coolant_derivative(p, c.t_cl_min_c, cond.t_amb_c, 0.0, 0.0, 0.0, cond.heating))
    d_cat = (m.catalyst_derivative(p, c.t_cat_min_c, cond.t_amb_c, 0.0, omega, tau, 1.0)
             - m.catalyst_derivative(p, c.t_cat_min_c, cond.t_amb_c, 0.0, 0.0, 0.0, 0.0))
    assert g_cl == pytest.approx(fuel / float(d_cl), rel=0.01)
    assert g_cat == pytest.approx(fuel / float(d_cat), rel=0.01)
    assert 1.0 < g_cl < 5.0 and 0.01 < g_cat < 0.1        # g per C: a 70 kJ/K coolant, a fast catalyst


def test_valuing_heat_never_chooses_less_heat():
    """Adding -w dT_cl(u) to every candidate's cost cannot pick a candidate that heats the coolant
    less than the choice without it (revealed preference of an argmin): at states across a
    winter UDDS, the heat-valuing controller's next T_cl (by its own one-step prediction) is never
    below the heat-blind one's."""
    hot, s, v = _controller()
    cold, _, _ = _controller(["ecms.heat_value_scale=0"])
    p, dt = s.vehicle, s.plant.dt_s
    p_aux = float(m.aux_power_w(p, s.conditions.heating))
    more = 0
    for k in range(5, 400, 7):
        p_trac = float(m.traction_power_w(p, m.wheel_power_w(p, v[k], v[k + 1], dt))[0])
        st = PlantState(k, float(k), 0.0, float(v[k]), 0.6, 43.0, 300.0, True, p_trac, p_aux, s.conditions.t_amb_c)
        for ctl in (hot, cold):
            ctl._integral, ctl._cl_latched, ctl._cat_latched = 0.0, True, True
        a, b = hot.command(k, st), cold.command(k, st)
        assert hot.heat_weights(43.0, 300.0)[0] > 0

        def t_next(cmd):
            from iptm.sim.plant import advance, engine_outputs, resolve_command
            u = resolve_command(p, s.plant, cmd, p_trac, p_aux, 0.6)
            om, tau, fuel = engine_outputs(p, u.p_eng_w, u.engine_on, 43.0)
            (_, cl, _), _ = advance(p, hot._predict, 0.6, 43.0, 300.0, u.p_eng_w, u.p_bat_w, u.engine_on, fuel, om, tau,
                                    v[k], s.conditions.t_amb_c, s.conditions.heating)
            return float(cl)
        ta, tb = t_next(a), t_next(b)
        assert ta >= tb - 1e-9
        more += ta > tb + 1e-9
    assert more > 0                                       # and it does heat more somewhere


def test_soc_feedback_and_terminal_approach():
    ctl, _, v = _controller(["ecms.kp=10", "ecms.ki_per_s=0.1", "ecms.kp_end=200", "ecms.end_approach_m=500"])
    s0 = ctl.s0
    # far from the destination: PI on the SOC error
    assert ctl.equivalence_factor(0.59, 1.0, 0.0) == pytest.approx(s0 + 10 * 0.01 + 0.1 * 0.01)
    assert ctl.equivalence_factor(0.61, 1.0, 0.0) < s0          # above target: battery energy cheaper
    # at the destination: the end gain, the integral frozen (it holds 0.01 - 0.01 = 0 here)
    integral = ctl._integral
    assert ctl.equivalence_factor(0.59, 1.0, ctl.trip_m) == pytest.approx(s0 + 200 * 0.01 + 0.1 * integral)
    assert ctl._integral == integral
    # half-way through the approach: half-way between the gains
    assert ctl.equivalence_factor(0.59, 1.0, ctl.trip_m - 250) == pytest.approx(s0 + 105 * 0.01 + 0.1 * integral)
    d = float(np.sum(0.5 * (v[1:] + v[:-1])))
    assert ctl.trip_m == pytest.approx(d)


def test_default_end_gain_saturates_at_the_window():
    """kp_end null: at the destination an SOC error of the common window (0.3 % of SOC_0 = 0.0018
    here) takes s from s0 to s_max = 6 exactly; half that error stops half-way."""
    ctl, s, _ = _controller(["ecms.kp_end=null", "ecms.ki_per_s=0"])
    soc0, tol = s.conditions.soc0, s.constraints.soc_end_rel_tol
    assert ctl.kp_end == pytest.approx((6.0 - ctl.s0) / (tol * soc0), rel=1e-12)
    assert ctl.equivalence_factor(soc0 * (1 - tol), 1.0, ctl.trip_m) == pytest.approx(6.0, rel=1e-9)
    assert ctl.equivalence_factor(soc0 * (1 - tol / 2), 1.0, ctl.trip_m) == pytest.approx((6.0 + ctl.s0) / 2, rel=1e-9)
    assert ctl.equivalence_factor(soc0 * (1 + tol), 1.0, ctl.trip_m) == pytest.approx(max(1.0, 2 * ctl.s0 - 6.0))


def test_default_equivalence_factor_by_hand(vehicle):
    # best OOL BSFC 216 g/kWh -> eta = 3.6e6 / (0.216 * 43e6) = 0.3876; / 0.9 path
    assert default_equivalence_factor(vehicle) == pytest.approx(1 / (3.6e6 / (216e-3 * 43.0e6) * 0.9), rel=1e-12)


def _approach_run(v_cruise, offset, overrides=()):
    """A hand-made trip: 10 s accelerating to ``v_cruise``, then cruising, 700 m in all (no
    final stop: the corridor trips end at speed), started ``offset`` x SOC_0 off target."""
    cfg = load_config(["ecms.heat_value_scale=0", *overrides])
    s = PlantSetup.from_config(cfg)
    v = np.concatenate([np.linspace(0.0, v_cruise, 10), np.full(int(700 / v_cruise), v_cruise)])
    soc_ref = s.conditions.soc0
    start = s.conditions.model_copy(update={"soc0": soc_ref * (1 + offset)})
    ctl = ECMSController(validate_group("ecms", cfg["ecms"]), s.vehicle, s.plant, s.constraints, soc_ref,
                         start.t_amb_c, start.heating, float(np.sum(0.5 * (v[1:] + v[:-1]))))
    res = simulate(s.vehicle, v, start, s.constraints, ctl, s.plant)
    return res.summary["soc_end"] / soc_ref - 1, s.constraints.soc_end_rel_tol


@pytest.mark.parametrize("v_cruise,offset", [(8.0, -0.004), (8.0, 0.004), (12.0, 0.004), (20.0, -0.004)])
def test_terminal_approach_ends_in_the_window_on_a_hand_made_trip(v_cruise, offset):
    """Started 0.4 % of SOC_0 off target, outside the +-0.3 % window, on a trip inside the terminal
    approach (its last 500 m) almost from the start: SOC_end in the window. Each candidate's SOC
    change is priced at s of its mid-point SOC, so the stiff end gain stops the charge or
    discharge where s(SOC_next) meets the engine's marginal cost, within (s_max - s0) / kp_end of
    the target. The heat value is off so that only the SOC decides."""
    rel, tol = _approach_run(v_cruise, offset)
    assert abs(rel) <= tol


def test_step_start_pricing_jumps_across_the_window():
    """Why the mid-point: priced at the step's start, s sits at a bound whenever the SOC is off by
    more than (s_max - s0) / kp_end, and one step at full charge (0.5 % of SOC_0 at 20 m/s) jumps
    across the window (this trip ends at +0.55 %)."""
    rel, tol = _approach_run(20.0, -0.004, ["ecms.price_at_midpoint=false"])
    assert rel > tol


def test_step_factors_are_the_feedback_at_the_mid_point():
    ctl, s, _ = _controller(["ecms.ki_per_s=0"])
    soc0 = s.conditions.soc0
    s_now = ctl.equivalence_factor(soc0 - 0.01, 1.0, 0.0)
    f = ctl.step_factors(soc0 - 0.01, np.array([soc0 - 0.01, soc0 - 0.008, soc0 + 0.5]))
    assert f[0] == pytest.approx(s_now)
    assert f[1] == pytest.approx(s_now - ctl.prm.kp * 0.001)
    assert f[2] == ctl.prm.s_min                          # clipped to the bounds


def test_engine_heat_price_is_cheaper_than_idle_and_zero_when_warm(setup):
    """Forcing the engine on at a thermal floor (at rest, the paper's winter) costs the A-ECMS less
    per degree at its best engine-on candidate than an idle does: that candidate charges the pack
    at an efficient load, its fuel mostly buys pack energy worth s0; it is still a cost (> 0).
    Above the need bands a degree is worth nothing, whichever price."""
    from iptm.control.ecms import engine_heat_cost_g_per_c
    p, c, plant, cond = setup.vehicle, setup.constraints, setup.plant, setup.conditions
    idle = idle_heat_cost_g_per_c(p, plant, cond.t_amb_c, cond.heating, c.t_cl_min_c, c.t_cat_min_c, 0.6)
    eng = engine_heat_cost_g_per_c(p, plant, cond.t_amb_c, cond.heating, c.t_cl_min_c, c.t_cat_min_c, 0.6,
                                   default_equivalence_factor(p), 500.0)
    assert 0 < eng[0] < idle[0] and 0 < eng[1] < idle[1]
    ctl, _, _ = _controller(["ecms.heat_price=engine"])
    assert ctl.heat_value == pytest.approx(eng)
    warm = (c.t_cl_min_c + ctl.prm.t_cl_need_c + 0.1, c.t_cat_min_c + ctl.prm.t_cat_need_c + 0.1)
    assert ctl.heat_weights(*warm) == (0.0, 0.0)
    assert all(w > 0 for w in ctl.heat_weights(c.t_cl_min_c + 1, c.t_cat_min_c + 1))
