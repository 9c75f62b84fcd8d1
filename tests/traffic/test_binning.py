"""Arrival prediction, phase bins, bin profiles, forecast (ego excluded) and ego rules on
synthetic trips with hand-computed answers."""
import numpy as np
import pandas as pd
import pytest

from iptm.config import load_config, validate_group
from iptm.forecast.binning import (bin_profiles, forecast_for, load_forecast, phase_and_bin,
                                   predict_arrivals, stop_stats, trips)
from iptm.traffic.ego import choose_ego, ego_trip


@pytest.fixture(scope="module")
def fcfg():
    return validate_group("forecast", load_config()["forecast"])


@pytest.fixture(scope="module")
def ecfg():
    return validate_group("ego", load_config()["ego"])


SIGNALS = {"cycle_s": 100.0, "intersections": [{"pos_m": 290.0, "red_onset_s": 62.0}]}


def test_paper_example_45s_after_red_is_bin5():
    # paper section 3.2: arriving 45 s after the signal turns red -> bin #5
    phase, b = phase_and_bin(62.0 + 45.0, red_onset_s=62.0, cycle_s=100.0, bin_width_s=10.0, n_bins=10)
    assert phase == pytest.approx(45.0)
    assert b == 5


def test_bin_edges_and_wrap():
    arr = np.array([62.0, 71.999, 72.0, 161.999, 162.0, 62.0 - 0.5, 62.0 - 1000.0 + 45.0])
    phase, b = phase_and_bin(arr, 62.0, 100.0, 10.0, 10)
    assert list(b) == [1, 1, 2, 10, 1, 10, 5]
    assert phase[-1] == pytest.approx(45.0)


def _vehicle(vid, depart, v_of_t, t_end, eco=False):
    t = np.arange(0, t_end + 1, 1.0)
    v = np.array([v_of_t(x) for x in t])
    pos = np.concatenate([[5.0], 5.0 + np.cumsum((v[1:] + v[:-1]) / 2)])
    return pd.DataFrame({"veh_id": vid, "t_s": depart + t, "pos_m": pos, "v_mps": v, "eco": eco,
                         "depart_s": depart})


def test_predicted_arrival_constant_speed(fcfg):
    # 10 m/s from pos 5 m at depart 1000 s: reaches the V2I range start (290 - 150 = 140 m) at
    # t = 1000 + 13.5 s, projects 150 m / 10 m/s = 15 s -> arrival 1028.5 s
    traj = _vehicle("a", 1000.0, lambda t: 10.0, 60)
    arr = predict_arrivals(traj, SIGNALS, fcfg)
    assert arr["arrival_s"].iloc[0] == pytest.approx(1028.5)
    assert arr["phase_s"].iloc[0] == pytest.approx((1028.5 - 62.0) % 100.0)
    assert arr["bin"].iloc[0] == int(((1028.5 - 62.0) % 100.0) // 10) + 1 == 7


def test_projection_speed_floor(fcfg):
    # standing at the range start: arrival projected at the floor speed, not infinity
    traj = _vehicle("s", 0.0, lambda t: 10.0 if t < 13.5 else 0.0, 40)
    arr = predict_arrivals(traj, SIGNALS, fcfg)
    assert np.isfinite(arr["arrival_s"].iloc[0])


def test_profile_is_member_mean(fcfg):
    # three members of one bin with different lengths; hand mean/std at chosen times
    parts = [_vehicle("a", 0.0, lambda t: 10.0, 30), _vehicle("b", 100.0, lambda t: 12.0, 20),
             _vehicle("c", 200.0, lambda t: 8.0 + 0.1 * t, 40)]
    traj = pd.concat(parts, ignore_index=True)
    tm = trips(traj, 1.0)
    arrivals = pd.DataFrame({"veh_id": ["a", "b", "c"], "depart_s": [0.0, 100.0, 200.0],
                             "arrival_s": [0, 0, 0], "phase_s": [35, 36, 37], "bin": [4, 4, 4]})
    prof = bin_profiles(tm, arrivals, fcfg)
    assert set(prof["bin"]) == {4}
    row = prof[prof["t_rel_s"] == 10.0].iloc[0]
    vals = np.array([10.0, 12.0, 9.0])
    assert row["v_mean_mps"] == pytest.approx(vals.mean())
    assert row["v_std_mps"] == pytest.approx(vals.std(ddof=0))
    assert row["n"] == 3
    row = prof[prof["t_rel_s"] == 25.0].iloc[0]          # b has left the corridor
    assert row["n"] == 2 and row["v_mean_mps"] == pytest.approx((10.0 + 10.5) / 2)
    assert prof["t_rel_s"].max() == 40.0
    # the forecast of ego "a" is the mean of b and c only
    fc = forecast_for(tm, arrivals, fcfg.model_copy(update={"min_members": 2}), 4, "a")
    assert fc.loc[fc["t_rel_s"] == 10.0, "v_mean_mps"].iloc[0] == pytest.approx((12.0 + 9.0) / 2)
    assert fc["n"].max() == 2
    with pytest.raises(ValueError, match="fewer than min_members=3"):
        forecast_for(tm, arrivals, fcfg, 4, "a")
    with pytest.raises(ValueError, match="is not a member of bin 5"):
        forecast_for(tm, arrivals, fcfg, 5, "a")
    assert list(load_forecast(fc).columns) == ["t_rel_s", "v_mean_mps", "v_std_mps", "n"]


def test_load_forecast_rejects_bad_input():
    with pytest.raises(ValueError, match="missing columns"):
        load_forecast(pd.DataFrame({"t_rel_s": [0.0, 1.0]}))
    bad = pd.DataFrame({"t_rel_s": [0.0, 2.0, 1.0], "v_mean_mps": [1, 1, 1], "v_std_mps": 0, "n": 3})
    with pytest.raises(ValueError, match="increase strictly"):
        load_forecast(bad)


def test_ego_rules(ecfg):
    # four typical trips around 10 m/s and one outlier at 4 m/s, all departing after min_depart_s
    speeds = {"a": 10.0, "b": 10.5, "c": 9.5, "d": 10.2, "o": 4.0}
    parts = [_vehicle(k, 1000.0 + 10 * i, (lambda v: lambda t: v)(v), 30) for i, (k, v) in enumerate(speeds.items())]
    traj = pd.concat(parts, ignore_index=True)
    tm = trips(traj, 1.0)
    arrivals = pd.DataFrame({"veh_id": list(speeds), "depart_s": [1000.0 + 10 * i for i in range(5)],
                             "arrival_s": 0.0, "phase_s": 65.0, "bin": 7})
    vid, rule = choose_ego(tm, arrivals, 7, ecfg, eco_ids=[], demand_duration_s=14400)
    assert vid == "a" and rule.startswith("medoid")  # summed |dv|: a 7.2, d 7.4, c 7.7, b 8.3, o 24.2
    q1 = ecfg.model_copy(update={"rule": "quantile", "quantile": 1.0})
    assert choose_ego(tm, arrivals, 7, q1, [], 14400)[0] == "o"
    assert choose_ego(tm, arrivals, 7, ecfg, eco_ids=["a"], demand_duration_s=14400)[0] == "d"
    late = ecfg.model_copy(update={"min_depart_s": 5000.0})
    with pytest.raises(ValueError, match="none of its 5 vehicles"):
        choose_ego(tm, arrivals, 7, late, [], 14400)
    trip = ego_trip(tm, "d")
    assert trip["t_s"].iloc[0] == 0.0 and np.all(np.diff(trip["t_s"]) == 1.0)
    assert trip["v_mps"].iloc[5] == pytest.approx(10.2)


def test_stop_stats_hand_computed():
    # "r" drives 10 m/s to 200 m (pos 5 + 19.5 s), stands 20 s, drives on; "g" never stops
    def v_r(t):
        return 0.0 if 20 <= t < 40 else 10.0
    traj = pd.concat([_vehicle("r", 0.0, v_r, 60), _vehicle("g", 0.0, lambda t: 10.0, 60)])
    tm = trips(traj, 1.0)
    arrivals = pd.DataFrame({"veh_id": ["r", "g"], "depart_s": 0.0, "arrival_s": 0.0,
                             "phase_s": [5.0, 65.0], "bin": [1, 7]})
    st = stop_stats(tm, arrivals, stop_line_m=290.0, approach_m=200.0, v_stop_mps=0.5).set_index("bin")
    assert st.loc[1, "stop_share"] == 1.0 and st.loc[1, "stop_s_mean"] == pytest.approx(20.0)
    assert st.loc[7, "stop_share"] == 0.0 and st.loc[7, "stop_s_mean_of_stopped"] == 0.0
