"""The libsumo run: every through vehicle completes, trajectories are physical, the same seed
gives identical output and another seed different traffic, and step hooks act on vehicles."""
import numpy as np
import pandas as pd
import pytest

from conftest import small_cfg
from iptm.traffic.simulate import TRAJ_COLUMNS, StepHook, run_simulation

pytestmark = pytest.mark.slow


def test_trajectories_physical(tcfg, built, sim_run):
    traj, summ = sim_run.trajectories, sim_run.summary
    assert list(traj.columns) == TRAJ_COLUMNS
    assert summ["n_through_arrived"] == summ["n_through_demand"] > 20
    assert summ["n_collisions"] == 0 and summ["n_teleported_through"] == 0
    for vid, g in traj.groupby("veh_id"):
        t, pos, v = g["t_s"].to_numpy(), g["pos_m"].to_numpy(), g["v_mps"].to_numpy()
        assert np.all(np.diff(t) == 1.0)                      # 1 Hz, no gaps
        assert t[0] == g["depart_s"].iloc[0]                 # first sample at departure
        assert np.all(np.diff(pos) >= -1e-9)                 # never backwards
        assert np.all(v >= 0) and v.max() <= tcfg.speed_limit_mps * 2.0
        # SUMO's default (Euler) position update: each 1 s step advances by the new speed
        assert np.allclose(np.diff(pos), v[1:], atol=1e-6)
        assert pos[-1] > summ["route_length_m"] - 40         # reached the exit
    eco = traj.groupby("veh_id")["eco"].first()
    assert set(eco[eco].index) == set(summ["eco_ids"]) and eco.sum() == tcfg.n_eco


def test_same_seed_identical_other_seed_different(tcfg, built, sim_run, tmp_path):
    from iptm.traffic.stage import build

    d, signals = built
    again = run_simulation(tcfg, d / "network", signals)
    pd.testing.assert_frame_equal(again.trajectories, sim_run.trajectories)
    cfg1 = small_cfg("traffic.demand_duration_s=600", "traffic.n_eco=3", "seed=1")
    sig1 = build(cfg1, tmp_path / "network", tmp_path / "signals.json")
    other = run_simulation(cfg1, tmp_path / "network", sig1)
    assert not other.trajectories.equals(sim_run.trajectories)


class CapSpeed(StepHook):
    """Caps every eco vehicle at 5 m/s from its departure on; logs what the protocol hands over."""

    def __init__(self):
        self.started = False
        self.steps = 0
        self.info = None

    def on_start(self, sim, net_info):
        self.started = True
        self.info = net_info

    def on_step(self, sim, t_s):
        self.steps += 1
        for vid in sim.simulation.getDepartedIDList():
            if vid in self.info.eco_ids:
                sim.vehicle.setMaxSpeed(vid, 5.0)


def test_hook_drives_eco_vehicles_and_switch(tcfg, built, sim_run):
    d, signals = built
    base = sim_run.trajectories
    normal = sorted(set(base["veh_id"]) - set(sim_run.summary["eco_ids"]))
    ego = normal[len(normal) // 2]
    hook = CapSpeed()
    out = run_simulation(tcfg, d / "network", signals, hooks=[hook], switch_to_eco=[ego])
    assert hook.started and hook.steps == out.summary["steps"]
    assert hook.info.switched_ids == frozenset([ego]) and ego in hook.info.eco_ids
    # route positions of the hook's map: stop line 1 at the end of the approach edge
    s1 = signals["intersections"][0]["pos_m"]
    bay0 = hook.info.route_pos("ego_0_bay", 0.0)
    assert bay0 < s1 <= bay0 + tcfg.left_bay_m
    assert hook.info.route_pos("ego_1", 0.0) > s1              # after the junction's internal lane
    assert hook.info.route_pos("opp_3", 10.0) is None
    traj = out.trajectories
    capped = traj[traj["eco"]]
    assert set(capped["veh_id"]) == set(sim_run.summary["eco_ids"]) | {ego}
    # a vehicle enters at up to ~18 m/s and brakes at <= 4.5 m/s2: capped after 4 s
    assert capped.groupby("veh_id")["v_mps"].apply(lambda v: v.iloc[4:].max()).max() <= 5.0 + 1e-6
    # same departure for the switched vehicle, and a slower trip than its normal run
    a = base[base["veh_id"] == ego]
    b = traj[traj["veh_id"] == ego]
    assert a["depart_s"].iloc[0] == b["depart_s"].iloc[0]
    assert len(b) > len(a)
    with pytest.raises(ValueError, match="not through vehicles"):
        run_simulation(tcfg, d / "network", signals, switch_to_eco=["nobody"])


def test_a_branch_reads_its_files_without_moving_the_parents_place(tmp_path):
    """After os.fork parent and child share each open file's offset. SUMO reads its route file as
    the run goes, so a branch (a forked child) that read on would make the parent skip vehicles;
    the child gets its own file description first. Without it the parent's offset here would be
    100 + 1000 after the child's read."""
    import os

    from iptm.traffic.simulate import _own_read_offsets

    f = tmp_path / "routes.xml"
    f.write_bytes(bytes(range(256)) * 20)
    fd = os.open(f, os.O_RDONLY)
    try:
        assert len(os.read(fd, 100)) == 100
        pid = os.fork()
        if pid == 0:            # the child: own offset, starting where the parent's was
            code = 1
            try:
                _own_read_offsets()
                code = 0 if os.read(fd, 1000) == (bytes(range(256)) * 20)[100:1100] else 2
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0
        assert os.lseek(fd, 0, os.SEEK_CUR) == 100
        assert os.read(fd, 4) == bytes([100, 101, 102, 103])
    finally:
        os.close(fd)
