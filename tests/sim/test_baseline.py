"""Rule-based baseline: warm-up mode and load levelling, over standard cycles and the paper's ego
trips (charge sustaining; the warm-up mode reaching its exit temperatures)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from iptm.config import load_config, validate_group
from iptm.control.rule_based import RuleBasedController
from iptm.control.tune_baseline import final_deceleration_start, load_tune_config, nec_fuel_energy_rel
from iptm.sim import PlantSetup
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import PlantState, simulate

REPO = Path(__file__).resolve().parents[2]
TUNE = load_tune_config()


def run(setup, prm, v):
    ctl = RuleBasedController(prm, setup.vehicle, setup.conditions.soc0)
    return simulate(setup.vehicle, np.asarray(v, float), setup.conditions, setup.constraints, ctl, setup.plant)


def ambient_setup(name: str, **cond) -> PlantSetup:
    amb = TUNE.ambients[name]
    ov = [f"conditions.t_amb_c={amb.t_amb_c}", f"conditions.heating={str(amb.heating).lower()}"]
    ov += [f"conditions.{k}={v}" for k, v in cond.items()]
    return PlantSetup.from_config(load_config(ov))


def state(**kw) -> PlantState:
    base = dict(k=0, t_s=0.0, pos_m=0.0, v_mps=10.0, soc=0.6, t_cl_c=70.0, t_cat_c=400.0, engine_on=False,
                p_trac_w=2000.0, p_aux_w=680.0, t_amb_c=-7.0)
    return PlantState(**{**base, **kw})


def test_warmup_mode_enters_on_the_paper_rule_and_exits_with_hysteresis(setup, baseline_params):
    r = baseline_params
    ctl = RuleBasedController(r, setup.vehicle, 0.6)
    assert ctl.command(0, state()).info["mode"] == "ev"  # warm, low demand, SOC at target
    cmd = ctl.command(1, state(t_cl_c=r.t_cl_on_c))  # the paper's rule: T_cl <= 50 C forces the engine on
    assert cmd.info["mode"] == "warmup" and cmd.engine_on
    # hand value: at the target SOC the warm-up load is p_warm_w (demand 2.68 kW below it)
    assert cmd.p_eng_w == pytest.approx(r.p_warm_w)
    # between the entry and exit temperatures the mode holds (hysteresis) ...
    mid = 0.5 * (r.t_cl_on_c + r.t_cl_exit_c)
    assert ctl.command(2, state(t_cl_c=mid)).info["mode"] == "warmup"
    # ... until both needs are met
    assert ctl.command(3, state(t_cl_c=r.t_cl_exit_c, t_cat_c=r.t_cat_exit_c - 1)).info["mode"] == "warmup"
    assert ctl.command(4, state(t_cl_c=r.t_cl_exit_c, t_cat_c=r.t_cat_exit_c)).info["mode"] != "warmup"
    # and the catalyst rule alone starts it too
    assert ctl.command(5, state(t_cat_c=r.t_cat_on_c)).info["mode"] == "warmup"


def test_engine_starts_below_the_soc_floor_and_may_stop_at_the_target(setup, baseline_params):
    """Load levelling: with a small request the engine starts only once SOC falls below
    SOC_0 (1 - soc_on_rel), and may stop again once SOC is back at SOC_0 (1 - soc_off_rel)."""
    r = baseline_params
    floor = 0.6 * (1 - r.soc_on_rel)
    ctl = RuleBasedController(r, setup.vehicle, 0.6)
    assert ctl.command(0, state(soc=floor + 1e-4, p_trac_w=0.0)).info["mode"] == "ev"
    cmd = ctl.command(1, state(soc=floor - 1e-4, p_trac_w=0.0))
    assert cmd.info["mode"] == "load_leveling" and cmd.p_eng_w == pytest.approx(
        max(680.0 + r.k_soc_w * (0.6 - (floor - 1e-4)), r.p_eng_min_w))
    assert ctl.command(2, state(soc=0.5999 * (1 - r.soc_off_rel), p_trac_w=0.0)).info["mode"] == "load_leveling"
    assert ctl.command(3, state(soc=0.6 * (1 - r.soc_off_rel), p_trac_w=0.0)).info["mode"] == "ev"


def test_catalyst_heating_comes_first_at_the_catalyst_heating_load(setup, baseline_params):
    """Below light-off the warm-up heats the catalyst: the engine runs at p_cat_heat_w whatever the
    demand (the pack drives the car), then the warm-up load takes over once T_cat is lit."""
    r = baseline_params
    ctl = RuleBasedController(r, setup.vehicle, 0.6)
    for k, demand in enumerate((0.0, 15e3, 30e3)):
        cmd = ctl.command(k, state(t_cl_c=-7.0, t_cat_c=r.t_cat_on_c - 10.0, p_trac_w=demand))
        assert cmd.info["mode"] == "cat_heating" and cmd.engine_on and cmd.p_eng_w == r.p_cat_heat_w
    cmd = ctl.command(3, state(t_cl_c=-7.0, t_cat_c=r.t_cat_on_c))
    assert cmd.info["mode"] == "warmup" and cmd.p_eng_w == pytest.approx(r.p_warm_w)


def test_warmup_charge_ceiling_after_a_cold_start_and_on_a_warm_engine(setup, baseline_params):
    """After a cold start (coolant below t_cl_cold_start_c) the warm-up load charges the pack up to
    SOC_0 + soc_warm_rise, fading to zero over the last soc_warm_band; a warm-up that restarts on a
    warm engine charges only up to SOC_0 + soc_warm_band."""
    r = baseline_params
    band, rise = r.soc_warm_band, r.soc_warm_rise
    cold = RuleBasedController(r, setup.vehicle, 0.6)
    cold.command(0, state(t_cl_c=r.t_cl_cold_start_c - 1.0))
    assert cold.soc_warm_ceiling == pytest.approx(0.6 + rise)
    assert cold.warmup_charge_w(0.6 + rise - band) == pytest.approx(r.p_warm_w)
    assert cold.warmup_charge_w(0.6 + rise - 0.25 * band) == pytest.approx(0.25 * r.p_warm_w)
    assert cold.warmup_charge_w(0.6 + rise) == pytest.approx(0.0, abs=1e-9)
    warm = RuleBasedController(r, setup.vehicle, 0.6)
    warm.command(0, state(t_cl_c=r.t_cl_on_c))
    assert warm.soc_warm_ceiling == pytest.approx(0.6 + band)
    assert warm.warmup_charge_w(0.6) == pytest.approx(r.p_warm_w)
    assert warm.warmup_charge_w(0.6 + 0.75 * band) == pytest.approx(0.25 * r.p_warm_w)
    # above the ceiling the engine follows the load-levelling request: demand + k (SOC_0 - SOC)
    soc = 0.6 + rise + band
    p_trac = 1.5 * r.k_soc_w * (rise + band)  # large enough that the request stays positive
    cmd = cold.command(1, state(t_cl_c=40.0, soc=soc, p_trac_w=p_trac))
    assert cmd.p_eng_w == pytest.approx(p_trac + 680.0 + r.k_soc_w * (0.6 - soc))
    # at rest above the ceiling: zero-load idle (the engine stays on for heat, the pack is full)
    cmd = cold.command(2, state(t_cl_c=40.0, soc=soc, p_trac_w=0.0, v_mps=0.0))
    assert cmd.engine_on and cmd.p_eng_w == 0.0


@pytest.mark.parametrize("ambient", ["winter", "mild"])
def test_charge_sustaining_on_udds(baseline_params, ambient):
    """Within +-1 % of SOC_0 up to the final stop, and SAE J1711's charge balance at the end (the
    final stop from 36 km/h returns about 1.5 % SOC, see conf/tune_baseline.yaml)."""
    st = ambient_setup(ambient)
    v = load_cycle("udds").v_mps.to_numpy()
    res = run(st, baseline_params, v)
    s, traj = res.summary, res.trajectory
    i = final_deceleration_start(v)
    assert abs(traj.soc.iloc[i] / s["soc_init"] - 1) <= 0.01
    assert abs(nec_fuel_energy_rel(st.vehicle, s["soc_init"], s["soc_end"], s["fuel_g"])) <= 0.01
    # 12 km: 2-5 l/100 km for a Prius-class HEV (EPA city 51 mpg = 4.6 l/100 km at 24 C)
    assert 150 < s["fuel_g"] < 500


def test_final_stop_returns_the_kinetic_energy_the_tuner_allows_for(setup, baseline_params):
    """The SOC rise over UDDS's final deceleration against a hand value: kinetic energy at its start
    through the regen path (MG2 and inverter once, battery charge resistance), less drag."""
    v = load_cycle("udds").v_mps.to_numpy()
    res = run(setup, baseline_params, v)
    i = final_deceleration_start(v)
    d_soc = res.trajectory.soc.iloc[-1] - res.trajectory.soc.iloc[i]
    vp = setup.vehicle
    e_kin = 0.5 * vp.mass_kg * v[i] ** 2
    e_per_soc = vp.battery.capacity_c * 216.8  # U_oc at SOC 0.6 (conf/vehicle)
    upper = e_kin * vp.electric.eta_path / e_per_soc
    # drag, rolling resistance and the 680 W of accessories over the ~20 s take the rest
    assert 0.4 * upper < d_soc < upper


def test_charge_nec_hand_value(vehicle):
    """J1711 ratio for a hand case: SOC 0.60 -> 0.61 (C_bat x mean U_oc x dSOC) over 100 g of fuel."""
    e = vehicle.battery.capacity_c * 0.5 * (216.8 + 216.8 + 0.1 * (217.5 - 216.8)) * 0.01
    assert nec_fuel_energy_rel(vehicle, 0.60, 0.61, 100.0) == pytest.approx(e / (0.1 * 43.0e6), rel=1e-3)


def test_final_deceleration_start_on_hand_traces():
    assert final_deceleration_start([0, 1, 2, 3, 2, 1, 0, 0]) == 3
    assert final_deceleration_start([0, 3, 3, 2, 0]) == 1     # a plateau before the stop counts
    assert final_deceleration_start([0, 1, 2, 3]) == 3        # ends at speed: the last sample
    assert final_deceleration_start([0, 0, 0]) == 0


@pytest.mark.parametrize("ambient", ["mild", "winter"])
def test_warmup_from_a_cold_start_reaches_its_exit_temperatures(baseline_params, ambient):
    """Cold start at 24 C and at -7 C with heating (T_cl0 = T_cat0 = ambient, UDDS): catalyst
    heating first until light-off, then the warm-up load, charging the pack meanwhile, until both
    exit temperatures are reached; the mode ends exactly then (issue 19: the baseline reaches its
    warm-up exit on the -7 C UDDS)."""
    amb = TUNE.ambients[ambient].t_amb_c
    st = ambient_setup(ambient, t_cl0_c=amb, t_cat0_c=amb)
    r = baseline_params
    traj = run(st, r, load_cycle("udds").v_mps.to_numpy()).trajectory.iloc[:-1]
    mode = traj["mode"].to_numpy()
    heat = np.nonzero(mode != "cat_heating")[0][0]
    assert heat > 10 and (traj.t_cat_c.iloc[:heat] < r.t_cat_on_c).all() and traj.t_cat_c.iloc[heat] >= r.t_cat_on_c
    done = np.nonzero((traj.t_cl_c >= r.t_cl_exit_c).to_numpy() & (traj.t_cat_c >= r.t_cat_exit_c).to_numpy())[0]
    assert len(done), f"exit never reached: T_cl max {traj.t_cl_c.max():.1f} C"
    first = done[0]
    assert (mode[heat:first] == "warmup").all() and mode[first] not in ("warmup", "cat_heating")
    assert traj.engine_on.iloc[:first].all()
    # while warming after the catalyst is lit, the pack charges whenever the warm-up load exceeds the demand
    ctl = RuleBasedController(r, st.vehicle, 0.6)
    ctl.command(0, state(t_cl_c=amb, t_cat_c=amb))          # latch the cold start, as the run did
    w = traj.iloc[heat:first]
    charge = np.array([ctl.warmup_charge_w(x) for x in w.soc])
    low = w[(charge > w.p_trac_w + st.vehicle.aux.base_w + 800) & (w.p_trac_w >= 0)]
    assert len(low) > 10 and (low.p_bat_w < 0).all()
    # the engine charges the pack only within its window: never above SOC_0 + soc_warm_rise
    # (braking may regenerate beyond it)
    engine_charging = w[(w.p_trac_w >= 0) & (w.p_bat_w < 0)]
    assert engine_charging.soc.max() <= 0.6 + r.soc_warm_rise + 1e-3


# --- the paper's ego trips (written by `snakemake all` on the paper config; CI runs it first) ---

EGO_TRIPS = sorted((REPO / "results" / "ego").glob("bin*/trip_*.parquet"))


@pytest.mark.skipif(not EGO_TRIPS, reason="paper ego trips not built: run `snakemake -j2 all` first")
@pytest.mark.parametrize("trip", EGO_TRIPS, ids=lambda p: f"{p.parent.name}-{p.stem}")
def test_charge_sustaining_on_every_paper_ego_trip(trip):
    """The pipeline's charge-sustaining rule (conf/tolerances.yaml charge_sustaining, which
    `snakemake check` applies to every rule run): the baseline ends every paper trip within it.
    The baseline's SOC floor holds SOC_0 (1 - soc_on_rel) while driving, but a trip that ends
    soon after SOC crosses the floor ends a little below it, so the floor is not the bound."""
    cfg = load_config()
    band = yaml.safe_load((REPO / "conf" / "tolerances.yaml").read_text())["charge_sustaining"]["soc_end_rel"]
    st = PlantSetup.from_config(cfg)
    v = pd.read_parquet(trip)["v_mps"].to_numpy(float)
    s = run(st, validate_group("baseline", cfg["baseline"]), v).summary
    assert abs(s["soc_end"] / s["soc_init"] - 1) <= band, f"SOC {s['soc_init']:.4f} -> {s['soc_end']:.4f}"
