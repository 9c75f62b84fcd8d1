"""Plant simulator: closed forms, balances, re-integration from the trajectory, limits."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from iptm.control.rule_based import RuleBasedController
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import TRAJECTORY_COLUMNS, Command, simulate
from iptm.vehicle import models as m


# fitted values of the vehicle file read as plain yaml (independent of iptm.vehicle)
RAW = yaml.safe_load((Path(__file__).resolve().parents[2] / "conf" / "vehicle" / "prius_2016.yaml").read_text())
K_CL = RAW["thermal"]["k_coolant"]
M_C = RAW["thermal"]["m_c_j_per_k"]


class Fixed:
    """A controller that always sends the same command."""
    def __init__(self, **kw):
        self.kw = kw

    def command(self, k, state):
        return Command(**self.kw)


@pytest.fixture(scope="module")
def udds_run(setup, baseline_params):
    tr = load_cycle("udds")
    ctl = RuleBasedController(baseline_params, setup.vehicle, setup.conditions.soc0)
    return simulate(setup.vehicle, tr.v_mps.to_numpy(), setup.conditions, setup.constraints, ctl, setup.plant)


def test_columns_and_terminal_row(udds_run):
    t = udds_run.trajectory
    assert list(t.columns[: len(TRAJECTORY_COLUMNS)]) == TRAJECTORY_COLUMNS
    assert len(t) == 1370 and np.allclose(np.diff(t.t_s), 1.0)
    last = t.iloc[-1]
    assert last.fuel_gps == 0 and last.p_bat_w == 0 and not last.engine_on


def test_fuel_integral_equals_summary(udds_run):
    assert udds_run.trajectory.fuel_gps.sum() * 1.0 == pytest.approx(udds_run.summary["fuel_g"], rel=1e-12)


def test_bus_power_balance(udds_run, setup):
    t = udds_run.trajectory.iloc[:-1]
    aux = m.aux_power_w(setup.vehicle, setup.conditions.heating)
    assert np.allclose(t.p_bat_w, t.p_trac_w - t.p_eng_w + aux, atol=1e-6)


def _coolant_rhs_by_hand(t_cl, fuel_gps, p_eng_w, v_mps, t_amb):
    """Eq. 3 with the conf/vehicle values typed in, independent of iptm.vehicle: coolant share
    K_CL of the waste heat (the rest leaves as exhaust), exhaust heat recirculation 0.5 * 0.85 of
    the exhaust share below 71 C fading to 0 at 80 C, convection (15 + 1.5 v) W/K, radiator
    2000 W/K above 88 C, heater min(0.8 * 0.065 kg/s * 1006 J/kgK * (T_cl - T_amb)+,
    (55 + 0.065 * 1006) W/K * (22 - T_amb)+), capacity M_C."""
    waste = 43.0e6 * fuel_gps * 1e-3 - p_eng_w
    opened = min(max((t_cl - 71.0) / 9.0, 0.0), 1.0)
    q_ehr = 0.5 * 0.85 * (1.0 - opened) * (1.0 - K_CL) * waste
    q_air = (15.0 + 1.5 * v_mps) * (t_cl - t_amb) + 2000.0 * max(t_cl - 88.0, 0.0)
    q_heat = min(0.8 * 0.065 * 1006.0 * max(t_cl - t_amb, 0.0), (55.0 + 0.065 * 1006.0) * max(22.0 - t_amb, 0.0))
    return (K_CL * waste + q_ehr - q_air - q_heat) / M_C


def _reintegrate_coolant(t):
    """Integrate T_cl second by second with solve_ivp from the trajectory's own input columns
    (fuel, engine power, speed held over each step, as the plant holds them)."""
    out = [t.t_cl_c.iloc[0]]
    for k in range(len(t) - 1):
        r = t.iloc[k]
        y = solve_ivp(lambda _, y, r=r: [_coolant_rhs_by_hand(y[0], r.fuel_gps, r.p_eng_w, r.v_mps, r.t_amb_c)],
                      (0, 1), [out[-1]], rtol=1e-10, atol=1e-10).y[0, -1]
        out.append(y)
    return np.array(out)


def test_coolant_matches_independent_integration(udds_run):
    """The plant's T_cl (RK4 on the shared model) equals an independent solve_ivp integration of
    Eq. 3 written out by hand (paper winter state, UDDS, heating on)."""
    t = udds_run.trajectory
    assert np.max(np.abs(_reintegrate_coolant(t) - t.t_cl_c.to_numpy())) < 1e-5


def test_cold_start_warm_up_matches_independent_integration(setup):
    """From a -7 C cold start at a steady 30 m/s, battery idle (engine ~15 kW), the coolant crosses
    every regime of the model (heater capacity-limited, then demand-limited; recirculation on, fading, bypassed; thermostat
    open): the plant and an independent integration agree, and the warm-up is monotone."""
    cond = setup.conditions.model_copy(update={"t_amb_c": -7.0, "t_cl0_c": -7.0, "t_cat0_c": -7.0})
    res = simulate(setup.vehicle, np.full(1501, 30.0), cond, setup.constraints,
                   Fixed(p_bat_w=0.0, engine_on=True), setup.plant)
    t = res.trajectory
    assert t.t_cl_c.iloc[-1] > 88.0 and t.t_cl_c.iloc[150] < 60.0
    ref = _reintegrate_coolant(t)
    assert np.max(np.abs(ref - t.t_cl_c.to_numpy())) < 1e-4
    assert np.all(np.diff(t.t_cl_c.to_numpy()[:1000]) > 0)


def test_heat_bookkeeping(udds_run, setup):
    """The per-step heat energies are those of the flows: fuel heat is LHV times each step's fuel,
    and the flows sum to M C (T_end - T_0)."""
    h, t = udds_run.heat, udds_run.trajectory
    net = (h.q_fuel_j - h.p_eng_j - h.q_exh_j - h.q_air_j - h.q_heat_j).sum()
    assert net == pytest.approx(M_C * (t.t_cl_c.iloc[-1] - t.t_cl_c.iloc[0]), rel=1e-9, abs=1e-3)
    assert np.allclose(h.q_fuel_j, 43.0e6 * t.fuel_gps.iloc[:-1].to_numpy() * 1e-3, rtol=1e-12)
    assert (h.q_ehr_j >= 0).all() and (h.q_heat_j >= 0).all()


def test_reintegration_of_eq2_and_eq6_matches_columns(udds_run, vehicle):
    """Independent integration of Eq. 2 (SOC) and Eq. 6 (T_cat) from the trajectory's own
    input columns, held over each second, reproduces the simulator's soc and t_cat_c."""
    t = udds_run.trajectory
    c = vehicle.catalyst
    u = np.interp  # U_oc table lookup written out independently of iptm.vehicle
    grid, uoc = vehicle.battery.soc_grid, vehicle.battery.u_oc_v
    soc, tcat = [t.soc.iloc[0]], [t.t_cat_c.iloc[0]]
    for k in range(len(t) - 1):
        r = t.iloc[k]
        res_ohm = 0.42 if r.p_bat_w > 0 else 0.44

        def rhs(_, y, r=r, res_ohm=res_ohm):
            uo = u(y[0], grid, uoc)
            dsoc = -(uo - math.sqrt(uo**2 - 4 * res_ohm * r.p_bat_w)) / (2 * res_ohm * 6.5 * 3600)
            dT = y[1] - r.t_amb_c
            if r.engine_on:
                w, tq = r.omega_radps, r.tau_nm
                dcat = ((c.a1 + c.a2 * r.v_mps) * dT + c.a3 * w + c.a4 * w**2 + c.a5 * tq
                        + c.a6 * tq**2 + c.a7 * w**2 * tq + c.a8)
            else:
                dcat = c.b1 * dT + c.b2
            return [dsoc, dcat]
        y = solve_ivp(rhs, (0, 1), [soc[-1], tcat[-1]], rtol=1e-10, atol=1e-12).y[:, -1]
        soc.append(y[0])
        tcat.append(y[1])
    assert np.max(np.abs(np.array(soc) - t.soc)) < 1e-7
    assert np.max(np.abs(np.array(tcat) - t.t_cat_c)) < 1e-4


def test_constant_power_discharge_closed_form(setup):
    """Flat U_oc: SOC falls linearly at I/C with I from the quadratic of Eq. 2."""
    veh = setup.vehicle.model_copy(update={"battery": setup.vehicle.battery.model_copy(
        update={"u_oc_v": [216.0] * 11})})
    v = np.full(201, 15.0)
    res = simulate(veh, v, setup.conditions, setup.constraints,
                   Fixed(p_eng_w=0.0, engine_on=False), setup.plant)
    p_bat = res.trajectory.p_bat_w.iloc[0]
    f = 81.278 + 2.9398 * 15 + 0.30701 * 225
    assert p_bat == pytest.approx(f * 15 / 0.9 + 680.0)
    i = (216.0 - math.sqrt(216.0**2 - 4 * 0.42 * p_bat)) / (2 * 0.42)
    assert res.summary["soc_end"] == pytest.approx(0.6 - 200 * i / (6.5 * 3600), abs=1e-12)


@pytest.mark.parametrize("cmd", [dict(p_bat_w=1e6), dict(p_bat_w=-1e6), dict(p_eng_w=1e6, engine_on=True),
                                 dict(p_eng_w=-5e3, engine_on=True)])
def test_limits_never_exceeded(setup, cmd):
    tr = load_cycle("us06")
    res = simulate(setup.vehicle, tr.v_mps.to_numpy()[:300], setup.conditions, setup.constraints,
                   Fixed(**cmd), setup.plant)
    t = res.trajectory
    assert t.p_bat_w.max() <= 27000 + 1e-6 and t.p_bat_w.min() >= -25000 - 1e-6
    assert t.p_eng_w.max() <= 71000 + 1e-6 and t.p_eng_w.min() >= 0
    assert res.summary["plant_overrides"]  # the plant says when it overrode the controller


def test_bad_speed_trace_is_rejected(setup):
    with pytest.raises(ValueError, match="speeds must be finite and >= 0"):
        simulate(setup.vehicle, np.array([0.0, -1.0, 2.0]), setup.conditions, setup.constraints,
                 Fixed(p_bat_w=0.0), setup.plant)


def test_command_needs_exactly_one_request():
    with pytest.raises(ValueError, match="exactly one"):
        Command(p_bat_w=1.0, p_eng_w=2.0)


def _oil_nu_by_hand(t_c):
    """ASTM D341 through 45 mm2/s at 40 C and 8.5 at 100 C."""
    y40, y100 = math.log10(math.log10(45.7)), math.log10(math.log10(9.2))
    x40, x100 = math.log10(313.15), math.log10(373.15)
    b = (y40 - y100) / (x100 - x40)
    return 10 ** (10 ** (y40 + b * x40 - b * math.log10(t_c + 273.15))) - 0.7


def _fuel_by_hand(p_eng_w, t_cl, t_cat):
    """Engine-on fuel written out from the vehicle file: OOL table (idle 0.10 g/s at 0 W) times the
    cold-oil friction and enrichment factors below 60 C, plus the catalyst-heating fuel below
    250 C (full below 200 C)."""
    e = RAW["engine"]
    pk = [0.0] + [1e3 * x for x in e["ool_p_kw"]]
    fuel = [0.10] + [x * b / 3600.0 for x, b in zip(e["ool_p_kw"], e["ool_bsfc_g_per_kwh"])]
    te = min(t_cl, 60.0)
    al = e["alpha"]
    alpha = ((1 + 0.2 * ((_oil_nu_by_hand(te) / _oil_nu_by_hand(60.0)) ** al["viscosity_exponent"] - 1))
             * (1 + al["enrichment_per_k"] * (60.0 - te)))
    cat = e["catalyst_heating"]["extra_fuel_gps"] * min(max((250.0 - t_cat) / 50.0, 0.0), 1.0)
    return alpha * float(np.interp(p_eng_w, pk, fuel)) + cat


def test_baseline_cold_start_warm_up_against_independent_integration(setup, baseline_params):
    """The baseline on a -7 C cold-start UDDS with heating: every engine-on step's fuel is the
    hand-written cold-engine fuel at that step's T_cl and T_cat (so the catalyst-heating phase
    pays its extra fuel and the penalty fades as the engine warms), and the coolant re-integrated
    independently (solve_ivp of Eq. 3 by hand) from those inputs follows the plant's T_cl."""
    cond = setup.conditions.model_copy(update={"t_amb_c": -7.0, "t_cl0_c": -7.0, "t_cat0_c": -7.0})
    ctl = RuleBasedController(baseline_params, setup.vehicle, cond.soc0)
    t = simulate(setup.vehicle, load_cycle("udds").v_mps.to_numpy()[:600], cond, setup.constraints, ctl,
                 setup.plant).trajectory
    on = t.iloc[:-1][t.engine_on.iloc[:-1]]
    assert len(on) > 300 and (t["mode"].iloc[0] == "cat_heating")
    hand = np.array([_fuel_by_hand(r.p_eng_w, r.t_cl_c, r.t_cat_c) for r in on.itertuples()])
    assert np.allclose(on.fuel_gps.to_numpy(), hand, rtol=1e-9, atol=1e-12)
    assert (t.fuel_gps[~t.engine_on] == 0).all()
    assert np.max(np.abs(_reintegrate_coolant(t) - t.t_cl_c.to_numpy())) < 1e-4
