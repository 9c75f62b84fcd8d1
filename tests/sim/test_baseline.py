"""Rule-based baseline over full standard cycles (smoke + charge sustaining + thermal logic)."""
import pytest

from iptm.control.rule_based import RuleBasedController
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import simulate


def run(setup, prm, cycle):
    tr = load_cycle(cycle)
    ctl = RuleBasedController(prm, setup.vehicle, setup.conditions.soc0)
    return simulate(setup.vehicle, tr.v_mps.to_numpy(), setup.conditions, setup.constraints, ctl, setup.plant)


def test_baseline_is_charge_sustaining_on_udds(setup, baseline_params):
    s = run(setup, baseline_params, "udds").summary
    assert abs(s["soc_end"] - s["soc_init"]) <= 0.01 * s["soc_init"]
    assert 250 < s["fuel_g"] < 500  # 12 km in winter: 3-5 l/100 km for a Prius-class HEV
    assert s["fuel_corr_g"] == pytest.approx(s["fuel_g"], rel=0.05)


def test_thermal_logic_keeps_engine_idling_when_cold(setup, baseline_params):
    t = run(setup, baseline_params, "udds").trajectory.iloc[:-1]
    cold_off = t[(t.t_cl_c <= 50) & ~t.engine_on]
    assert cold_off.empty  # never off while T_cl <= 50 C
    assert (t["mode"] == "thermal_idle").any()
