"""The IDM platoon predictor: SUMO's discretisation of IDM against a fine independent integration
of the continuous model, stops at red, queue discharge; the legacy predictor it replaced fails
the same checks (issue 18: a queued leader restarted at 1.5 m/s^2, a braking one was held at its
low speed)."""
import numpy as np
import pytest

from iptm.eco.idm import IdmParams, Signal, idm_accel, idm_step_speed, legacy_displacement, predict_platoon

IDM = IdmParams(accel_mps2=2.6, delta=4.0, tau_s=1.0, min_gap_m=2.5, decel_mps2=4.5, length_m=5.0)
V0 = 17.88


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """A straight one-lane road through one fixed-time signal (stop line at 300 m), SUMO's IDM
    with the corridor's parameters and speed factor 1 (no deviation): eight vehicles 2 s apart queue at red
    [0, 60) and leave at green [60, 150)."""
    import subprocess
    import sys
    from pathlib import Path

    d = tmp_path_factory.mktemp("straight")
    (d / "n.nod.xml").write_text('<nodes><node id="A" x="0" y="0"/><node id="B" x="300" y="0" type="traffic_light"/>'
                                 '<node id="C" x="900" y="0"/></nodes>')
    (d / "e.edg.xml").write_text('<edges><edge id="AB" from="A" to="B" numLanes="1" speed="17.88"/>'
                                 '<edge id="BC" from="B" to="C" numLanes="1" speed="17.88"/></edges>')
    (d / "t.tll.xml").write_text('<tlLogics><tlLogic id="B" type="static" programID="0" offset="0">'
                                 '<phase duration="60" state="r"/><phase duration="90" state="G"/>'
                                 '<phase duration="4" state="y"/></tlLogic></tlLogics>')
    netconvert = str(Path(sys.executable).with_name("netconvert"))
    subprocess.run([netconvert, "-n", str(d / "n.nod.xml"), "-e", str(d / "e.edg.xml"), "-i", str(d / "t.tll.xml"),
                    "-o", str(d / "s.net.xml"), "--no-turnarounds", "true", "--no-warnings", "true"], check=True)
    veh = "".join(f'<vehicle id="v{i}" type="t" depart="{2 * i}" departSpeed="max"><route edges="AB BC"/></vehicle>'
                  for i in range(8))
    (d / "r.rou.xml").write_text(f'<routes><vType id="t" carFollowModel="IDM" accel="{IDM.accel_mps2}" '
                                 f'decel="{IDM.decel_mps2}" tau="{IDM.tau_s}" minGap="{IDM.min_gap_m}" '
                                 f'length="{IDM.length_m}" delta="{IDM.delta}" sigma="0" speedFactor="1" speedDev="0"/>{veh}</routes>')
    import libsumo as sim
    if sim.isLoaded():
        sim.close()
    sim.start(["sumo", "-n", str(d / "s.net.xml"), "-r", str(d / "r.rou.xml"), "--no-step-log", "true",
               "--no-warnings", "true", "--default.carfollowmodel", "IDM"])
    rec = {}
    try:
        while sim.simulation.getTime() < 140:
            sim.simulationStep()
            t = sim.simulation.getTime()
            for vid in sim.vehicle.getIDList():
                road, x = sim.vehicle.getRoadID(vid), sim.vehicle.getLanePosition(vid)
                if road == "BC":
                    x += 300.0 + sim.lane.getLength(":B_0_0")
                elif road.startswith(":"):
                    x += 300.0
                rec[(vid, t)] = (x, sim.vehicle.getSpeed(vid))
    finally:
        sim.close()
    return rec, 300.0


def _state(rec, t, ids):
    return [rec[(v, t)][0] for v in ids], [rec[(v, t)][1] for v in ids]


def test_step_speed_is_sumo_iterated_idm():
    # one SUMO step of 1 s = 4 sub-steps of 0.25 s of the continuous IDM acceleration, free road
    v, v_next = 10.0, 10.0
    for _ in range(4):
        v_next += 0.25 * float(idm_accel(IDM, v_next, np.inf, 0.0, V0))
    assert float(idm_step_speed(IDM, 1.0, v, 1e9, V0, V0, min_gap=False)) == pytest.approx(v_next, abs=1e-6)
    # at IDM's desired gap behind an equal-speed leader the interaction term cancels the free term's 1
    assert float(idm_accel(IDM, 10.0, IDM.min_gap_m + 10.0 * IDM.tau_s, 10.0, 1e9)) == pytest.approx(0.0, abs=1e-9)


def test_platoon_forecast_matches_sumo_through_red_and_discharge_and_the_legacy_model_does_not(straight):
    """Forecasts from the recorded SUMO states (every vehicle of the lane, the signal's SPaT)
    against SUMO's own trajectories 5, 10 and 20 s later: while approaching and queueing (t = 20)
    and through the discharge (t = 55, green at 60)."""
    rec, line = straight
    sig = Signal(pos_m=line, cycle_s=154.0, red_onset_s=0.0, red_s=60.0, green_s=90.0, stop_offset_m=1.0)
    ids = [f"v{i}" for i in range(8)]
    for t0 in (20.0, 55.0):
        x, v = _state(rec, t0, ids)
        pl = predict_platoon(IDM, t0, x, v, V0, 20.0, [sig])
        order = np.argsort(-np.asarray(x), kind="stable")
        for h in (5, 10, 20):
            truth = np.array([rec[(ids[j], t0 + h)][0] for j in order])
            np.testing.assert_allclose(pl.x_m[h], truth, atol=0.5, err_msg=f"t0={t0} h={h}")
    # the last vehicle of the queue at t = 55: the legacy predictor (restart at 1.5 m/s^2 once the
    # discharge wave arrives) is several metres off at 10 and 20 s
    x, v = _state(rec, 55.0, ids)
    last = int(np.argmin(x))
    start_in = 60.0 + (line - x[last]) / 5.0 - 55.0
    dx, _ = legacy_displacement(np.array([10.0, 20.0]), v[last], 0.0, start_in, 1.5, V0)
    true_dx = np.array([rec[(ids[last], 55.0 + h)][0] - x[last] for h in (10, 20)])
    assert np.max(np.abs(dx - true_dx)) > 5.0


def test_braking_leader_stops_at_the_red_line_and_the_legacy_model_runs_it():
    # a vehicle at 12 m/s, 60 m before a line red for the next 40 s
    line = 160.0
    sig = Signal(pos_m=line, cycle_s=100.0, red_onset_s=0.0, red_s=40.0, green_s=55.0, stop_offset_m=1.0)
    pl = predict_platoon(IDM, 0.0, [100.0], [12.0], V0, 30.0, [sig], dt_s=1.0)
    assert pl.x_m[:, 0].max() <= line - 1.0 + 1e-9           # stands short of the line
    assert pl.x_m[-1, 0] > line - 2.0 and pl.v_mps[-1, 0] == 0.0
    # the legacy model keeps the present deceleration 2 s, then the speed it reached: through the red
    dx, _ = legacy_displacement(np.array([20.0]), 12.0, -1.0, None, 1.5, V0)
    assert 100.0 + dx[0] > line


def test_follower_never_closer_than_sumo_allows_and_yellow_rule():
    # a follower 30 m behind a vehicle standing at a red line; stops behind it at about s0
    line = 200.0
    sig = Signal(pos_m=line, cycle_s=100.0, red_onset_s=0.0, red_s=60.0, green_s=35.0)
    pl = predict_platoon(IDM, 0.0, [line - 0.5, line - 0.5 - 5 - 30], [0.0, 10.0], V0, 40.0, [sig])
    gaps = pl.x_m[:, 0] - IDM.length_m - pl.x_m[:, 1]
    assert gaps.min() > 0.5 * IDM.min_gap_m and gaps[-1] == pytest.approx(IDM.min_gap_m, abs=0.6)
    # yellow: a vehicle that can stop (brake gap v^2 / 2b) stops, one too close goes on
    y = Signal(pos_m=line, cycle_s=100.0, red_onset_s=5.0, red_s=40.0, green_s=51.0)   # yellow [1, 5)
    assert y.state(2.0) == "y"
    far = predict_platoon(IDM, 2.0, [line - 40.0], [15.0], V0, 10.0, [y])          # 25 m brake gap < 40 m
    near = predict_platoon(IDM, 2.0, [line - 10.0], [15.0], V0, 10.0, [y])         # 10 m < 25 m: cannot stop
    assert far.x_m[:, 0].max() < line and near.x_m[-1, 0] > line


def test_discharge_fit_hand_values():
    """The queue model's l_s and h are read off measured crossings t = l_s + n h (least squares)."""
    import pandas as pd

    from iptm.eco.discharge import fit

    df = pd.DataFrame({"rank": [1, 2, 3, 4, 1, 2, 3, 4], "t_after_green_s": [5.0, 7.0, 9.0, 11.0, 5.0, 7.0, 9.0, 11.0]})
    assert fit(df) == (pytest.approx(3.0), pytest.approx(2.0))
