"""Trip metrics and the queue-output comparison, on hand-computed numbers."""
import numpy as np
import pandas as pd
import pytest

from iptm.config import load_config, validate_group
from iptm.eco.metrics import queue_errors, read_queue_output, trip_metrics
from iptm.sim.metrics import count_stops, traction_energy_j


@pytest.fixture(scope="module")
def vp():
    return validate_group("vehicle", load_config()["vehicle"])


def test_count_stops_hysteresis():
    v = [0, 5, 5, 0.2, 0.1, 4, 5, 0.3, 0.6, 0.2, 6]
    # start at rest is not a stop; 0.2 after 5 -> stop 1; 0.3 after 5 -> stop 2; the wiggle
    # 0.6/0.2 below the release speed is the same stop
    assert count_stops(np.array(v), 0.5, 3.0) == 2
    assert count_stops(np.array([10.0, 10.0]), 0.5, 3.0) == 0


def test_traction_energy_hand_computed(vp):
    rl = vp.road_load
    f10 = rl.f0_n + rl.f1_n_per_mps * 10 + rl.f2_n_per_mps2 * 100
    # two 1 s steps at a constant 10 m/s
    assert traction_energy_j(vp, np.array([10.0, 10.0, 10.0])) == pytest.approx(2 * f10 * 10)
    # 0 -> 10 m/s in 1 s: m a v_mid + F(5) * 5; then braking to 0 adds nothing
    f5 = rl.f0_n + rl.f1_n_per_mps * 5 + rl.f2_n_per_mps2 * 25
    e = vp.mass_kg * 10 * 5 + f5 * 5
    assert traction_energy_j(vp, np.array([0.0, 10.0, 0.0])) == pytest.approx(e)


def test_trip_metrics_columns(vp):
    t = np.arange(5.0)
    df = pd.DataFrame({"veh_id": ["a"] * 5, "t_s": t, "pos_m": 10.0 * t, "v_mps": [10.0] * 5})
    tm = trip_metrics(df, vp, route_length_m=40.0, stop_speed_mps=0.5, release_mps=3.0)
    row = tm.iloc[0]
    assert row["travel_time_s"] == 4.0 and row["stops"] == 0 and row["complete"]
    assert row["distance_m"] == 40.0


def test_read_queue_output_fills_missing_lanes_with_zero(tmp_path):
    p = tmp_path / "q.xml"
    p.write_text("""<queue-export>
  <data timestep="5.00"><lanes>
    <lane id="A_0" queueing_time="3.00" queueing_length="13.50" queueing_length_experimental="13.50"/>
    <lane id="X_0" queueing_time="3.00" queueing_length="99.00" queueing_length_experimental="0"/>
  </lanes></data>
  <data timestep="10.00"><lanes/></data>
</queue-export>""")
    q = read_queue_output(p, ["A_0", "A_1"])
    got = {(r.t_s, r.lane_id): r.q_true_m for r in q.itertuples()}
    assert got == {(5.0, "A_0"): 13.5, (5.0, "A_1"): 0.0, (10.0, "A_0"): 0.0, (10.0, "A_1"): 0.0}
    with pytest.raises(FileNotFoundError, match="queue-output"):
        read_queue_output(tmp_path / "none.xml", ["A_0"])


def test_queue_errors_hand_computed():
    truth = pd.DataFrame({"t_s": [5.0, 5.0, 15.0, 15.0], "lane_id": ["A", "B", "A", "B"],
                          "q_true_m": [15.0, 0.0, 6.0, 0.0]})
    est = pd.DataFrame({"t_s": [5.0, 5.0], "lane_id": ["A", "B"], "signal": ["s", "s"],
                        "est_now_m": [22.5, 0.0], "est_pred_m": [7.5, 7.5], "horizon_s": [10.0, 10.0]})
    e = queue_errors(est, truth)
    assert e["queue_now_n"] == 2 and e["queue_now_mae_m"] == pytest.approx(3.75)
    assert e["queue_now_bias_m"] == pytest.approx(3.75)
    assert e["queue_now_nonzero_n"] == 1 and e["queue_now_nonzero_mae_m"] == pytest.approx(7.5)
    # prediction for t = 15: errors +1.5 (A) and +7.5 (B)
    assert e["queue_pred_mae_m"] == pytest.approx(4.5)
    assert e["queue_pred_rmse_m"] == pytest.approx(np.sqrt((1.5**2 + 7.5**2) / 2))
