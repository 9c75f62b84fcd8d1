"""Queue / green-window estimation on a synthetic single intersection with hand-computed numbers."""

import numpy as np
import pytest

from iptm.config.schema import ConfigError
from iptm.eco.config import QueueModel
from iptm.eco.queue import (SignalTiming, Snapshot, green_windows,
                            intersection_windows, predict_crossings, queue_length_m)

# h = 2 s, l_s = 2 s, L_jam = 7.5 m, w2 = 5 m/s
PRM = QueueModel(sat_headway_s=2.0, startup_lost_s=2.0, jam_spacing_m=7.5, discharge_wave_mps=5.0,
                 stop_speed_mps=1.39, v_min_approach_mps=3.0, bsm_range_m=300.0, delay_tol_s=1.0,
                 accel_mps2=1.5, yellow_pass_s=0.0)
# red [0, 40), green [40, 95), yellow [95, 100); stop line at 400 m
SIG = SignalTiming("A", 400.0, 100.0, 0.0, 40.0, 55.0, 5.0)


def test_signal_timing_states_and_intervals():
    assert SIG.state(0.0) == "r" and SIG.state(39.9) == "r"
    assert SIG.state(40.0) == "g" and SIG.state(94.9) == "g"
    assert SIG.state(95.0) == "y" and SIG.state(100.0) == "r"
    assert SIG.greens(10.0, 150.0, "yellow_onset") == [(40.0, 95.0), (140.0, 195.0)]
    assert SIG.greens(10.0, 150.0, "red_onset") == [(40.0, 100.0), (140.0, 200.0)]
    assert SIG.greens(50.0, 60.0, "yellow_onset") == [(40.0, 95.0)]   # current green included
    assert SIG.reds(-5.0, 120.0) == [(0.0, 40.0), (100.0, 140.0)]


def test_signal_from_record_red_onset_includes_offset():
    # traffic stage: main green starts at the offset (22 s), red onset = 22 + 55 + 5 = 82
    rec = dict(name="B", pos_m=900.0, cycle_s=100.0, offset_s=22.0, red_onset_s=82.0,
               red_s=40.0, green_s=55.0, yellow_s=5.0)
    s = SignalTiming.from_record(rec)
    assert s.red_onset_s == 82.0 and s.state(82.0) == "r" and s.state(122.0) == "g"
    assert s.state(22.0) == "g" and s.state(77.0) == "y"
    with pytest.raises(ConfigError, match="yellow_s"):
        SignalTiming.from_record({k: v for k, v in rec.items() if k != "yellow_s"})


def test_bad_timing_is_rejected():
    with pytest.raises(ConfigError, match="must equal"):
        SignalTiming("X", 100.0, 100.0, 0.0, 40.0, 50.0, 5.0)
    with pytest.raises(ConfigError, match="cycle_s"):
        SignalTiming("X", 100.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_standing_queue_green_window_start_is_hand_computed():
    # 5 vehicles standing at the stop line during red (t = 10); green at 40.
    # n-th crosses at g + l_s + n h = 40 + 2 + 2n -> 44, 46, 48, 50, 52; the eco vehicle's window
    # opens one headway after the last: 54 (the green-onset margin, 41, is earlier).
    d = 3.75 + 7.5 * np.arange(5)
    cr = predict_crossings(SIG, 10.0, d, np.zeros(5), PRM)
    np.testing.assert_allclose(cr.crossing_s, [44, 46, 48, 50, 52])
    assert cr.queued.all() and list(cr.rank) == [1, 2, 3, 4, 5]
    w = green_windows(SIG, 10.0, 200.0, cr.crossing_s.max(), PRM, "yellow_onset", 1.0, 1.0)
    assert w == [(54.0, 94.0), (141.0, 194.0)]


def test_arrivals_during_red_join_the_queue_and_free_arrivals_do_not():
    # t = 0. Vehicle 1 at 100 m, 10 m/s -> free arrival 10 s (red): queued, crosses 44.
    # Vehicle 2 at 300 m, 10 m/s -> arrives 30 s (red): queued, rank 2, crosses 46.
    # Vehicle 3 at 700 m, 10 m/s -> arrives 70 s (green, queue gone): free, crosses 70.
    cr = predict_crossings(SIG, 0.0, [100.0, 300.0, 700.0], [10.0, 10.0, 10.0], PRM)
    np.testing.assert_allclose(cr.arrival_s, [10, 30, 70])
    np.testing.assert_allclose(cr.crossing_s, [44, 46, 70])
    assert list(cr.queued) == [True, True, False] and list(cr.rank) == [1, 2, 0]


def test_free_arrival_accelerates_to_the_free_speed():
    from iptm.eco.queue import free_arrival_s
    # 100 m at 2 m/s, free speed 14, 1.5 m/s^2: accelerates 64 m in 8 s, then 36 m at 14 m/s
    a = free_arrival_s(10.0, np.array([100.0, 30.0, 50.0, 20.0]), np.array([2.0, 2.0, 14.0, 0.5]),
                       PRM, 14.0)
    assert a[0] == pytest.approx(10.0 + 8.0 + 36.0 / 14.0)
    # 30 m < 64 m: still accelerating at the line: 30 = 2 t + 0.75 t^2
    assert a[1] == pytest.approx(10.0 + (-2.0 + np.sqrt(4.0 + 90.0)) / 1.5)
    assert a[2] == pytest.approx(10.0 + 50.0 / 14.0)
    assert a[3] == 10.0                       # standing: at the queue now
    # without a free speed: constant speed, floored at v_min_approach
    b = free_arrival_s(0.0, np.array([30.0]), np.array([2.0]), PRM, None)
    assert b[0] == pytest.approx(10.0)


def test_vehicle_reaching_discharging_queue_is_served_at_saturation_headway():
    # 3 standing (44, 46, 48); a 4th at 200 m, 5 m/s arrives at 40 + ... = 40 s -> crosses 50.
    cr = predict_crossings(SIG, 0.0, [3.75, 11.25, 18.75, 200.0], [0, 0, 0, 5.0], PRM)
    np.testing.assert_allclose(cr.crossing_s, [44, 46, 48, 50])
    assert list(cr.rank) == [1, 2, 3, 4]


def test_queue_that_cannot_clear_in_one_green_waits_for_the_next():
    # 30 standing vehicles: crossings 44 + 2k until yellow onset (95: drivers who can stop do);
    # the 27th would cross at 96 -> next green 140 + 2 + 2 = 144, then every 2 s
    d = 3.75 + 7.5 * np.arange(30)
    cr = predict_crossings(SIG, 10.0, d, np.zeros(30), PRM)
    np.testing.assert_allclose(cr.crossing_s[:26], 44 + 2 * np.arange(26))
    np.testing.assert_allclose(cr.crossing_s[26:], [144.0, 146.0, 148.0, 150.0])


def test_queue_length_nowcast_and_discharge_wave():
    # 4 standing: rear of the 4th at 30 m. The discharge wave (5 m/s) reaches the 4th
    # (front 22.5 m from the line) at 40 + 22.5 / 5 = 44.5 s, after which no vehicle stands.
    d = 3.75 + 7.5 * np.arange(4)
    v = np.zeros(4)
    cr = predict_crossings(SIG, 10.0, d, v, PRM)
    assert queue_length_m(cr, SIG, 10.0, 10.0, d, v, PRM) == pytest.approx(30.0)
    assert queue_length_m(cr, SIG, 10.0, 44.4, d, v, PRM) == pytest.approx(30.0)
    assert queue_length_m(cr, SIG, 10.0, 44.6, d, v, PRM) == 0.0
    # a moving vehicle at 100 m, 10 m/s joins at rank 5 (front at 30 m) at t = 10 + 70/10 = 17
    d2, v2 = np.append(d, 100.0), np.append(v, 10.0)
    cr2 = predict_crossings(SIG, 10.0, d2, v2, PRM)
    assert queue_length_m(cr2, SIG, 10.0, 16.9, d2, v2, PRM) == pytest.approx(30.0)
    assert queue_length_m(cr2, SIG, 10.0, 17.1, d2, v2, PRM) == pytest.approx(37.5)


def test_multi_intersection_propagation_hand_computed():
    # A at 400 m as above, 5 standing -> crossings 44..52. B at 1200 m, red onset 30:
    # green [70, 125). Carried arrivals at B: 44..52 + 800 / 13.9 m/s; served FIFO at 2 s:
    # the last crosses at 52 + 57.55 = 109.55 -> B's window opens at 111.55, closes 124.
    sig_b = SignalTiming("B", 1200.0, 100.0, 30.0, 40.0, 55.0, 5.0)
    snap = Snapshot.build(10.0, list("abcde"), 400.0 - 3.75 - 7.5 * np.arange(5), np.zeros(5),
                          np.zeros(5))
    out = intersection_windows([sig_b, SIG], snap, 0.0, 0, 200.0, PRM, "yellow_onset", 1.0, 1.0,
                               v_free_mps=13.9)
    (sa, wa), (sb, wb) = out
    assert sa.name == "A" and wa[0] == (54.0, 94.0)
    assert sb.name == "B"
    assert wb[0][0] == pytest.approx(52.0 + 800.0 / 13.9 + 2.0)
    assert wb[0][1] == pytest.approx(124.0)


def test_other_lane_and_vehicles_behind_are_ignored():
    snap = Snapshot.build(10.0, ["ahead_other_lane", "behind", "ego"], [396.0, 50.0, 100.0],
                          [0.0, 0.0, 10.0], [1, 0, 0])
    (s, w), = intersection_windows([SIG], snap, 100.0, 0, 200.0, PRM, "yellow_onset", 1.0, 1.0,
                                   13.9, ego_id="ego")
    assert w[0] == (41.0, 94.0)   # no queue ahead in the ego lane: green onset + margin


def test_snapshot_length_mismatch_is_an_error():
    with pytest.raises(ValueError, match="differ in length"):
        Snapshot.build(0.0, ["a"], [1.0, 2.0], [0.0], [0])


def test_unsorted_distances_rejected():
    with pytest.raises(ValueError, match="sorted"):
        predict_crossings(SIG, 0.0, [10.0, 5.0], [0.0, 0.0], PRM)


# -- issue 18: yellow is not green; lanes across edges; turners are not carried ---------------
def test_yellow_is_not_green_except_for_a_vehicle_that_cannot_stop():
    from iptm.eco.queue import _green_containing

    # SIG: green [40, 95), yellow [95, 100). The old helper counted the whole yellow as green.
    assert _green_containing(SIG, 97.0) is None
    assert _green_containing(SIG, 90.0) == (40.0, 95.0)
    prm1 = QueueModel(**{**PRM.model_dump(), "yellow_pass_s": 1.0})
    assert _green_containing(SIG, 95.5, prm1.yellow_pass_s) == (40.0, 96.0)
    assert _green_containing(SIG, 96.5, prm1.yellow_pass_s) is None
    # a free vehicle reaching the line at 97 s (yellow) waits for the next green and crosses
    # there as the first of its queue: 140 + l_s + h = 144 (the old model let it cross at 97)
    cr = predict_crossings(SIG, 90.0, [70.0], [10.0], PRM)
    assert cr.arrival_s[0] == pytest.approx(97.0)
    assert cr.crossing_s[0] == pytest.approx(144.0) and cr.queued[0]


def _barton_like():
    """Barton's approach as built: two upstream lanes; the bay's lane 0 turns right only, lanes 1
    and 2 go through (upstream lane 1 feeds both); 18 % turn right."""
    from iptm.eco.lanes import Approach

    return Approach(signal="A", pos_m=400.0, bay_edge="up_bay", up_edge="up", feeds={0: (0,), 1: (1, 2)},
                    dirs={0: frozenset("r"), 1: frozenset("s"), 2: frozenset("s")}, f_left=0.0, f_right=0.18)


def test_lane_weights_hand_values():
    ap = _barton_like()
    assert ap.through_lanes() == (1, 2)
    assert ap.weights("up_bay", 0) == {}                      # right-turn lane: never ahead of a through vehicle
    assert ap.weights("up_bay", 1) == {1: (1.0, 1.0)}
    # upstream lane 0 leads into the right-turn lane: its 1 - 0.18 / 0.5 = 64 % through vehicles
    # merge into through lane 1
    assert ap.weights("up", 0) == {1: (pytest.approx(0.64), pytest.approx(0.64))}
    # upstream lane 1 feeds both through lanes equally
    assert ap.weights("up", 1) == {1: (0.5, 0.5), 2: (0.5, 0.5)}
    # a J1-like approach: lane 0 shared through-right, lane 1 through, lane 2 left (5 % left)
    from iptm.eco.lanes import Approach
    j1 = Approach(signal="B", pos_m=0.0, bay_edge="b", up_edge="u", feeds={0: (0,), 1: (1, 2)},
                  dirs={0: frozenset("sr"), 1: frozenset("s"), 2: frozenset("l")}, f_left=0.05, f_right=0.10)
    # a shared lane's right turners stand in its queue but do not reach the next signal
    assert j1.weights("b", 0) == {0: (1.0, pytest.approx(0.8))}
    assert j1.weights("u", 1) == {1: (pytest.approx(0.9), pytest.approx(0.9))}


def test_queue_across_edges_with_different_lane_counts():
    """Issue 18: the queue was filtered by lane index on every edge alike. The ego in upstream
    lane 0 of a Barton-like approach goes through in bay lane 1; five right turners stand in bay
    lane 0 (the same index): they are not in its queue, two through vehicles in bay lane 1 are."""
    ap = _barton_like()
    edges = ["up_bay"] * 7 + ["up"]
    lanes = [0] * 5 + [1, 1] + [0]
    pos = [396.25 - 7.5 * k for k in range(5)] + [396.25, 388.75, 200.0]
    snap = Snapshot.build(10.0, [f"r{k}" for k in range(5)] + ["t0", "t1", "ego"], pos, [0.0] * 7 + [10.0], lanes)
    w = [ap.weights(e, ln).get(1, (0.0, 0.0)) for e, ln in zip(edges, lanes)]
    lw = [(np.array([q for q, _ in w]), np.array([c for _, c in w]))]
    (s, wins), = intersection_windows([SIG], snap, 200.0, 0, 200.0, PRM, "yellow_onset", 1.0, 1.0, 13.9,
                                      ego_id="ego", lane_weights=lw)
    # two queued through vehicles cross at 44, 46: the window opens at 48
    assert wins[0][0] == pytest.approx(48.0)
    # by lane index (the old filter) the five right turners count: 44..52, window at 54
    (s, old), = intersection_windows([SIG], snap, 200.0, 0, 200.0, PRM, "yellow_onset", 1.0, 1.0, 13.9,
                                     ego_id="ego")
    assert old[0][0] == pytest.approx(54.0)


def test_turners_are_not_carried_to_the_next_signal():
    """Issue 18: vehicles that turn at a signal were carried into the ego's queue at the next.
    Five vehicles stand in a shared through-right lane whose carry weight is 0 (they all turn):
    they delay the window at A, not at B."""
    sig_b = SignalTiming("B", 1200.0, 100.0, 30.0, 40.0, 55.0, 5.0)
    snap = Snapshot.build(10.0, list("abcde"), 400.0 - 3.75 - 7.5 * np.arange(5), np.zeros(5), np.zeros(5))
    ones, zeros = np.ones(5), np.zeros(5)
    lw = [(ones, zeros), (zeros, zeros)]
    (_, wa), (_, wb) = intersection_windows([SIG, sig_b], snap, 0.0, 0, 200.0, PRM, "yellow_onset", 1.0, 1.0,
                                            13.9, lane_weights=lw)
    assert wa[0] == (54.0, 94.0)
    assert (71.0, 124.0) in wb                  # B's green [70, 125): onset + margin, nobody ahead there
    # carried (the old rule): they reach B at 44..52 + 800 / 13.9 and the window opens after them
    (_, _), (_, wb_old) = intersection_windows([SIG, sig_b], snap, 0.0, 0, 200.0, PRM, "yellow_onset", 1.0,
                                               1.0, 13.9, lane_weights=[(ones, ones), (zeros, zeros)])
    assert (pytest.approx(52.0 + 800.0 / 13.9 + 2.0), 124.0) in wb_old
