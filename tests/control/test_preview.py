"""Multi-range preview: stage layout, energy-preserving stage means, re-alignment to the
remaining distance, eco plans in the short range."""
import numpy as np
import pandas as pd
import pytest

from iptm.forecast.preview import PreviewBuilder, smoothed_forecast
from iptm.sim.cycles import load_cycle, trace_frame
from iptm.vehicle import models as m

P_AUX = 680.0


@pytest.fixture(scope="module")
def trace():
    return load_cycle("udds").iloc[:301].reset_index(drop=True)


def test_exact_stages_layout_and_energy(vehicle, trace):
    pb = PreviewBuilder(vehicle, trace, h_r=5, dt2_s=10, p_aux_w=P_AUX, mode="exact")
    k = 37
    pv = pb.at(k)
    n_left = len(trace) - 1 - k
    assert pv.n_short == 5 and np.all(pv.stage_dt_s[:5] == 1.0)
    assert np.all(pv.stage_dt_s[5:-1] == 10.0) and 0 < pv.stage_dt_s[-1] <= 10
    assert pv.stage_dt_s.sum() == n_left and pv.t_end_pred_s == trace["t_s"].iloc[-1]
    # energy preserving: stage mean x duration sums to the 1 Hz demand's energy, stage by stage
    v = trace["v_mps"].to_numpy()[k:]
    p1 = pb.bus_demand_w(v)
    edges = np.concatenate([[0], np.cumsum(pv.stage_dt_s)]).astype(int)
    for i in range(len(pv.stage_dt_s)):
        assert pv.stage_p_trac_w[i] * pv.stage_dt_s[i] == pytest.approx(p1[edges[i]:edges[i + 1]].sum(), rel=1e-12, abs=1e-6)
    # the 1 Hz demand is the model's: one step by hand
    pw = m.wheel_power_w(vehicle, v[0], v[1], 1.0)
    assert p1[0] == pytest.approx(float(m.traction_power_w(vehicle, pw)[0]))
    # near the end the short range shrinks and there is no long stage
    pv_end = pb.at(len(trace) - 3)
    assert pv_end.n_short == 2 and pv_end.n_long == 0


def test_demand_bounded_to_what_the_bus_absorbs(vehicle):
    v = np.concatenate([np.linspace(0, 30, 16), [0.0, 0.0]])   # brutal stop from 30 m/s
    pb = PreviewBuilder(vehicle, trace_frame(v), 5, 10, P_AUX, "exact")
    p1 = pb.bus_demand_w(v)
    assert p1.min() == pytest.approx(-(vehicle.battery.p_chg_max_w + P_AUX))


def test_estimated_covers_exactly_the_remaining_distance(vehicle, trace):
    fc = smoothed_forecast(trace, 30)
    fc = fc.assign(v_mean_mps=fc["v_mean_mps"] * 1.1)            # a profile 10 % "too long"
    pb = PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "estimated", forecast=fc)
    pos = trace["pos_m"].to_numpy()
    for k in (0, 50, 120, 200, 290):
        v, n_short = pb.predicted_speed(k)
        covered = np.sum(0.5 * (v[1:] + v[:-1]))
        # within one step of travel at the final speed (the end falls inside the last second)
        assert abs(covered - (pos[-1] - pos[k])) <= max(v[-2:].max(), 1.0) + 1e-6, k


def test_estimated_with_the_true_trace_as_forecast_is_the_exact_preview(vehicle, trace):
    fc = pd.DataFrame({"t_rel_s": trace["t_s"], "v_mean_mps": trace["v_mps"]})
    ex = PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "exact").predicted_speed(0)[0]
    es = PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "estimated", forecast=fc).predicted_speed(0)[0]
    n = min(len(ex), len(es))
    assert abs(len(ex) - len(es)) <= 1
    assert np.max(np.abs(ex[:n] - es[:n])) < 0.05


def test_eco_plan_is_the_short_range(vehicle, trace):
    rows = [{"t_s": float(t), "k": k, "v_mps": 7.0 + 0.1 * k} for t in range(0, 300) for k in range(0, 21)]
    pb = PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "exact", eco_plans=pd.DataFrame(rows))
    v, n_short = pb.predicted_speed(100)
    assert v[0] == trace["v_mps"].iloc[100]                      # now: the measured speed
    assert np.allclose(v[1:6], 7.0 + 0.1 * np.arange(1, 6))       # then the plan issued now
    assert np.allclose(v[6:], trace["v_mps"].to_numpy()[106:])   # long range: the driven trace


def test_bad_inputs_name_the_value(vehicle, trace):
    with pytest.raises(ValueError, match="h_r=0"):
        PreviewBuilder(vehicle, trace, 0, 10, P_AUX)
    with pytest.raises(ValueError, match="needs the bin forecast"):
        PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "estimated")
    with pytest.raises(ValueError, match="preview mode 'psychic'"):
        PreviewBuilder(vehicle, trace, 5, 10, P_AUX, "psychic")
    with pytest.raises(ValueError, match="1 Hz"):
        PreviewBuilder(vehicle, trace.iloc[::2], 5, 10, P_AUX)
