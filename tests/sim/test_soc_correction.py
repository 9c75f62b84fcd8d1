"""SOC correction against a hand computation."""
import pandas as pd
import pytest

from iptm.sim.metrics import battery_chemical_energy_j, soc_corrected_fuel_g


def test_battery_energy_in_a_linear_ocv_segment(vehicle):
    # between SOC 0.6 and 0.7 U_oc goes 216.8 -> 217.5 V: energy = C * mean U * dSOC
    e = battery_chemical_energy_j(vehicle, 0.7, 0.6)
    assert e == pytest.approx(6.5 * 3600 * 0.5 * (216.8 + 217.5) * 0.1, rel=1e-9)


def test_soc_correction_hand_computed(vehicle):
    # 2 steps: 20 kW for 1 s on 1.2 g of fuel, then 1 s idle on 0.1 g; SOC 0.6 -> 0.59
    traj = pd.DataFrame({"p_eng_w": [20e3, 0.0, 0.0], "fuel_gps": [1.2, 0.1, 0.0],
                         "soc": [0.6, 0.595, 0.59]})
    corr, eta = soc_corrected_fuel_g(vehicle, traj, 1.0)
    assert eta == pytest.approx(20e3 / (1.2e-3 * 43e6))  # idle fuel is not in the efficiency
    e = 6.5 * 3600 * 0.01 * (216.8 - 0.5 * 0.1 * (216.8 - 215.9))  # U_oc mean over 0.59..0.6
    assert corr == pytest.approx(1.3 + e / (43e6 * eta * 0.9) * 1e3, rel=1e-6)
