"""Run the corridor in SUMO through ``libsumo``, one step at a time, with optional step hooks.

Hook protocol (the eco-driving stage plugs in here)
----------------------------------------------------
A hook is any object with these methods (subclass :class:`StepHook`, whose methods do nothing):

``on_start(sim, net_info)``
    called once after SUMO has loaded, before the first step. ``sim`` is the ``libsumo`` module
    (``sim.vehicle``, ``sim.trafficlight``, ``sim.simulation`` ...); ``net_info`` is a
    :class:`NetInfo`: the signal table (``signals.json`` content), the ego route, the route-position
    map (``net_info.route_pos(road_id, lane_pos)``), the step length, and the vehicle sets
    ``eco_ids`` (every vehicle that drives eco in this run: the tagged ones plus ``switch_to_eco``)
    and ``switched_ids`` (the normal vehicles switched to eco in this run, e.g. one ego).
``on_step(sim, t_s)``
    called after every ``simulationStep()``; ``t_s`` is the simulation time just reached. The
    state read now is the state at ``t_s``; commands given now (``sim.vehicle.setSpeed`` ...) act
    from the next step on. Vehicles in ``eco_ids`` that departed at ``t_s`` are in
    ``sim.simulation.getDepartedIDList()``. Signals: SUMO switches them at the start of a step,
    so ``sim.trafficlight.getRedYellowGreenState`` read in ``on_step(t_s)`` is the state in force
    during ``[t_s - dt, t_s)``; a switch due at ``t_s`` shows after the next step. The fixed-time
    plan is in ``net_info.signals`` (ego direction turns red at ``red_onset_s`` + m ``cycle_s``,
    verified against SUMO in ``tests/traffic/test_network.py``).
``on_end(sim)``
    called once after the last step, before SUMO closes.
``on_branch(sim, net_info, branch)``
    called in a forked branch of the run (:class:`Branch`) before its first step of its own;
    ``net_info`` then holds the branch's vehicle sets (its ``switch_to_eco`` added).

Without a hook every vehicle, eco-tagged or not, drives with the car-following model (the default).
A rerun with ``switch_to_eco={ego_id}`` and the same config (seed, demand) reproduces the same
background traffic and the same departure of that vehicle; only the hooks decide how it drives.

Branches: a run given ``branches`` carries counterfactuals of itself. At the start of the step
that reaches a branch's ``at_s`` the process forks (``os.fork``); the child holds SUMO's whole
state and the hooks', so up to there the branch *is* this run, to the last bit, with no state file
in between (SUMO's saved states leave out some vehicle state: docs/sweeps.md). The child switches
the branch's vehicles to eco-driving, runs until its ``stop_after`` vehicles have left and hands
its output to ``branch.finish``; the parent waits for it and goes on. A run with the same config
and ``switch_to_eco`` from the start gives the same output, as long as none of the switched
vehicles has departed before ``at_s`` (``tests/eco/test_sumo.py``). A carrier run ends after its
last branch.

Recording: every through vehicle of the ego route is subscribed to speed and odometer at its
departure; its route position is the lane position at departure plus the odometer. Samples are
taken at whole seconds of simulation time. Teleported through vehicles and those still on the road
at the end are listed in the summary (their trips are not complete).
"""
from __future__ import annotations

import dataclasses
import fcntl
import json
import logging
import os
import stat
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np
import pandas as pd

from iptm.traffic.config import TrafficConfig
from iptm.traffic.demand import DEMAND_JSON, ROUTES_FILE
from iptm.traffic.network import NET_FILE, route_positions

log = logging.getLogger(__name__)

TRAJ_COLUMNS = ["veh_id", "t_s", "pos_m", "v_mps", "eco", "depart_s"]


class StepHook:
    """Base class of a step hook; override what you need (see the module docstring)."""

    def on_start(self, sim: Any, net_info: "NetInfo") -> None:  # noqa: D102
        pass

    def on_step(self, sim: Any, t_s: float) -> None:  # noqa: D102
        pass

    def on_end(self, sim: Any) -> None:  # noqa: D102
        pass

    def on_branch(self, sim: Any, net_info: "NetInfo", branch: "Branch") -> None:  # noqa: D102
        pass


@dataclass(frozen=True)
class NetInfo:
    """What a hook knows about the corridor and the run."""

    signals: dict[str, Any]
    route_edges: list[str]
    route_start_m: dict[str, float]
    route_length_m: float
    step_length_s: float
    speed_limit_mps: float
    eco_ids: frozenset[str]
    switched_ids: frozenset[str]
    through_ids: frozenset[str]
    config: TrafficConfig = field(repr=False)

    def route_pos(self, road_id: str, lane_pos: float) -> float | None:
        """Position along the ego route of a point ``lane_pos`` into edge ``road_id`` (normal or
        internal junction edge of the ego route); None if the edge is not on the ego route."""
        start = self.route_start_m.get(road_id)
        return None if start is None else start + lane_pos


@dataclass
class SimOutput:
    trajectories: pd.DataFrame
    summary: dict[str, Any]


@dataclass(frozen=True)
class Branch:
    """A counterfactual carried by a run (see the module docstring): from the step that reaches
    ``at_s`` on, ``switch_to_eco`` drive eco (``record_ids``: the hooks record them, as a run's
    ``record_ids`` do); it ends when ``stop_after`` have left. ``finish(output)`` runs in the
    forked child with the branch's :class:`SimOutput`: it writes what the branch is for."""

    at_s: float
    switch_to_eco: frozenset[str]
    stop_after: frozenset[str]
    finish: Callable[[SimOutput], None] = field(repr=False)
    record_ids: frozenset[str] = frozenset()


_IN_BRANCH = False      # True in a forked branch process: it must never return into the caller


def _flush_output() -> None:
    """Write out what Python buffers (log handlers, stdout, stderr): before a fork it would be
    written twice, and a branch ends with os._exit, which does not flush."""
    for h in logging.getLogger().handlers:
        h.flush()
    sys.stdout.flush()
    sys.stderr.flush()


def _exit_branch(code: int) -> None:
    """End a branch process without running the parent's cleanup (SUMO's close, atexit, the
    caller's code after run_simulation): the parent owns those."""
    _flush_output()
    os._exit(code)


def _own_read_offsets() -> None:
    """In a forked child: its own open file description, at the same offset, for every regular
    file the process has open for reading. After a fork, parent and child share each open file's
    offset; SUMO reads its route file as the run goes (``--route-steps`` ahead), so a child's
    reading would move the parent's place in the file and the parent would skip vehicles."""
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        try:
            st = os.fstat(fd)
            path = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:                 # the listing's own descriptor, closed by now
            continue
        if not stat.S_ISREG(st.st_mode) or fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE != os.O_RDONLY:
            continue
        if not os.path.exists(path):
            raise RuntimeError(f"file {path!r} (descriptor {fd}) was deleted: the branch cannot "
                               "read it on its own")
        own = os.open(path, os.O_RDONLY)
        os.lseek(own, os.lseek(fd, 0, os.SEEK_CUR), os.SEEK_SET)
        os.dup2(own, fd, inheritable=os.get_inheritable(fd))
        os.close(own)


def _run_branch(branch: Branch) -> bool:
    """Fork for ``branch``: True in the child; in the parent, wait for the child and raise if it
    failed (its traceback is in the log, written by the child)."""
    _flush_output()
    pid = os.fork()
    if pid == 0:
        global _IN_BRANCH
        _IN_BRANCH = True
        _own_read_offsets()
        return True
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise RuntimeError(f"branch at t={branch.at_s} s switching {sorted(branch.switch_to_eco)} "
                           f"failed (exit code {code}); its traceback is in the log above")
    return False


def _sumo_args(cfg: TrafficConfig, net_dir: Path, sumo_log: Path | None) -> list[str]:
    t_end = cfg.demand_duration_s + cfg.clearance_s
    args = ["sumo", "-n", str(net_dir / NET_FILE), "-r", str(net_dir / ROUTES_FILE),
            "--step-length", f"{cfg.step_length_s}", "--seed", str(cfg.seed),
            "--begin", "0", "--end", f"{t_end}", "--no-step-log", "true",
            "--time-to-teleport", f"{cfg.time_to_teleport_s}", "--collision.action", "warn",
            "--default.carfollowmodel", cfg.car_following.model]
    if sumo_log is not None:
        args += ["--error-log", str(sumo_log)]
    else:
        args += ["--no-warnings", "true"]
    return args


def _by_origin(ids: Sequence[str]) -> dict[str, int]:
    """Vehicle counts per origin (the id prefix: thr = ego-route through, ego, opp, J<k><L|R>)."""
    out: dict[str, int] = {}
    for vid in ids:
        o = "thr" if vid.startswith("thr") else vid.rsplit("_", 1)[0]
        out[o] = out.get(o, 0) + 1
    return dict(sorted(out.items()))


def load_demand_info(net_dir: Path | str) -> dict[str, Any]:
    p = Path(net_dir) / DEMAND_JSON
    if not p.exists():
        raise FileNotFoundError(f"demand file {p} is missing: build the network and demand first")
    return json.loads(p.read_text())


def run_simulation(cfg: TrafficConfig, net_dir: Path | str, signals: dict[str, Any],
                   hooks: Sequence[StepHook] = (), switch_to_eco: Iterable[str] = (),
                   sumo_log: Path | str | None = None, extra_args: Sequence[str] = (),
                   stop_after: Iterable[str] = (), branches: Sequence[Branch] = ()) -> SimOutput:
    """Simulate the corridor built in ``net_dir`` (network + demand) and return the 1 Hz
    trajectories of the ego-route through vehicles plus a run summary. ``extra_args`` are appended
    to the SUMO command line (e.g. ``--device.glosa.explicit ...``, ``--queue-output ...``).
    ``stop_after``: through vehicles whose trips are all the run is for (an ego counterfactual);
    the run ends once every one of them has arrived or teleported. Exact for their trips: what
    happens after a vehicle has left cannot change its trip (the simulation is causal).
    ``branches``: counterfactuals this run carries (module docstring); the run then ends after the
    last one, and its own output covers the run up to there."""
    try:
        return _simulate(cfg, net_dir, signals, hooks, switch_to_eco, sumo_log, extra_args,
                         stop_after, branches)
    except BaseException:
        if _IN_BRANCH:          # a branch's failure: report it and end the child, never return
            traceback.print_exc()
            _exit_branch(1)
        raise


def _simulate(cfg: TrafficConfig, net_dir: Path | str, signals: dict[str, Any],
              hooks: Sequence[StepHook], switch_to_eco: Iterable[str], sumo_log: Path | str | None,
              extra_args: Sequence[str], stop_after: Iterable[str],
              branches: Sequence[Branch]) -> SimOutput:
    import libsumo as sim
    import sumolib
    from libsumo import constants as tc

    net_dir = Path(net_dir)
    demand = load_demand_info(net_dir)
    n_thr = int(demand["n_through"])
    through = frozenset(f"thr{i:05d}" for i in range(n_thr))
    switched = frozenset(switch_to_eco)
    unknown = sorted(switched - through)
    if unknown:
        raise ValueError(f"switch_to_eco ids {unknown[:5]} are not through vehicles of this demand "
                         f"(allowed: thr00000 .. thr{n_thr - 1:05d})")
    eco = frozenset(demand["eco_ids"]) | switched
    until = frozenset(stop_after)
    if until - through:
        raise ValueError(f"stop_after ids {sorted(until - through)[:5]} are not through vehicles of this demand")
    for b in branches:
        bad = sorted((b.switch_to_eco | b.stop_after) - through)
        if bad:
            raise ValueError(f"branch at t={b.at_s} s: switch_to_eco/stop_after ids {bad[:5]} are not "
                             "through vehicles of this demand")
        if not b.stop_after:
            raise ValueError(f"branch at t={b.at_s} s has no stop_after vehicles: it would run to the end")
    pending = sorted(branches, key=lambda b: b.at_s)
    branch: Branch | None = None        # set in the forked child of a branch
    net = sumolib.net.readNet(str(net_dir / NET_FILE), withInternal=True)
    route = list(signals["route_edges"])
    start, length = route_positions(net, route)
    info = NetInfo(signals=signals, route_edges=route, route_start_m=start, route_length_m=length,
                   step_length_s=cfg.step_length_s, speed_limit_mps=cfg.speed_limit_mps,
                   eco_ids=eco, switched_ids=switched, through_ids=through, config=cfg)

    t_end = cfg.demand_duration_s + cfg.clearance_s
    steps_per_s = int(round(1.0 / cfg.step_length_s))
    ids: list[str] = []
    ts: list[float] = []
    poss: list[float] = []
    vs: list[float] = []
    depart: dict[str, float] = {}
    pos0: dict[str, float] = {}
    arrived: set[str] = set()
    teleported: set[str] = set()
    n_collisions = 0
    n_teleports_all = 0
    backlog: list[tuple[float, int, int]] = []      # (t, due but not inserted, on the network)
    pending_at_end: list[str] | None = None         # due but not inserted when the demand ends
    backlog_every = 60.0
    next_backlog = backlog_every
    vars_ = [tc.VAR_SPEED, tc.VAR_DISTANCE]

    if sim.isLoaded():
        sim.close()
    sim.start(_sumo_args(cfg, net_dir, Path(sumo_log) if sumo_log else None) + list(extra_args))
    wall0, cpu0 = time.perf_counter(), time.process_time()
    next_log = cfg.progress_every_s
    step = 0
    try:
        for h in hooks:
            h.on_start(sim, info)
        while True:
            while pending and pending[0].at_s <= sim.simulation.getTime() + cfg.step_length_s + 1e-9:
                b = pending.pop(0)
                if _run_branch(b):      # the child: this run from now on with the branch's switch
                    branch, pending = b, []
                    early = sorted(b.switch_to_eco & depart.keys())
                    if early:
                        raise ValueError(f"branch at t={b.at_s} s switches {early}, which departed "
                                         "before it: it would not be the run that switched them")
                    switched, until = switched | b.switch_to_eco, frozenset(b.stop_after)
                    eco = eco | b.switch_to_eco
                    info = dataclasses.replace(info, eco_ids=eco, switched_ids=switched)
                    for h in hooks:
                        h.on_branch(sim, info, b)
                    wall0, cpu0 = time.perf_counter(), time.process_time()
            if branches and branch is None and not pending:
                log.info("sim t=%.0f s: the run's %d branch(es) are done: run ends",
                         sim.simulation.getTime(), len(branches))
                break
            sim.simulationStep()
            step += 1
            t = sim.simulation.getTime()
            for vid in sim.simulation.getDepartedIDList():
                if vid in through:
                    sim.vehicle.subscribe(vid, vars_)
                    depart[vid] = t
                    pos0[vid] = sim.vehicle.getLanePosition(vid)
            for vid in sim.simulation.getArrivedIDList():
                if vid in through:
                    arrived.add(vid)
            for vid in sim.simulation.getStartingTeleportIDList():
                if vid in through:
                    teleported.add(vid)
            n_collisions += sim.simulation.getCollidingVehiclesNumber()
            n_teleports_all += sim.simulation.getStartingTeleportNumber()
            if t >= next_backlog - 1e-9:
                backlog.append((t, len(sim.simulation.getPendingVehicles()), sim.vehicle.getIDCount()))
                next_backlog += backlog_every
            if pending_at_end is None and t >= cfg.demand_duration_s - 1e-9:
                pending_at_end = list(sim.simulation.getPendingVehicles())
            if step % steps_per_s == 0:
                res = sim.vehicle.getAllSubscriptionResults()
                for vid, r in res.items():
                    ids.append(vid)
                    ts.append(t)
                    poss.append(pos0[vid] + r[tc.VAR_DISTANCE])
                    vs.append(r[tc.VAR_SPEED])
            for h in hooks:
                h.on_step(sim, t)
            if t >= next_log:
                el = time.perf_counter() - wall0
                rate = t / el if el > 0 else float("inf")
                log.info("sim t=%.0f/%.0f s, %d vehicles running, %.0f sim-s per wall-s, ETA %.0f s",
                         t, t_end, sim.vehicle.getIDCount(), rate, (t_end - t) / rate)
                next_log += cfg.progress_every_s
            if t >= t_end - 1e-9:
                break
            if until and until <= (arrived | teleported):
                log.info("sim t=%.0f s: the %d vehicle(s) of this run have left: run ends", t, len(until))
                break
            if t >= cfg.demand_duration_s and (len(arrived | teleported) >= n_thr
                                               or sim.simulation.getMinExpectedNumber() == 0):
                break           # every through vehicle is done: the rest does not matter
        if pending:
            raise ValueError(f"branches at t={[b.at_s for b in pending]} s: the run ended at "
                             f"{sim.simulation.getTime()} s, before them")
        for h in hooks:
            h.on_end(sim)
        t_last = sim.simulation.getTime()
        n_pending = len(sim.simulation.getPendingVehicles())   # due but not inserted (blocked entry)
    finally:
        if branch is None:      # a branch's SUMO is the parent's copy: the parent closes its own
            sim.close()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0

    df = pd.DataFrame({"veh_id": pd.Series(ids, dtype="string"), "t_s": np.asarray(ts, float),
                       "pos_m": np.asarray(poss, float), "v_mps": np.asarray(vs, float)})
    df["eco"] = df["veh_id"].isin(eco).astype(bool)
    df["depart_s"] = df["veh_id"].map(depart).astype(float)
    df = df.sort_values(["veh_id", "t_s"], kind="stable").reset_index(drop=True)[TRAJ_COLUMNS]
    incomplete = sorted((set(depart) - arrived) | teleported)
    summary = {
        "seed": cfg.seed, "t_end_s": t_last, "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3), "steps": step,
        "n_through_demand": n_thr, "n_through_departed": len(depart),
        "n_through_arrived": len(arrived), "n_teleported_through": len(teleported),
        "n_collisions": int(n_collisions), "n_pending_insertion_end": n_pending,
        "n_vehicles_demand": int(demand["n_vehicles"]),
        "pending_at_demand_end": len(pending_at_end) if pending_at_end is not None else None,
        "pending_at_demand_end_by_origin": _by_origin(pending_at_end or []),
        "n_teleported_all": int(n_teleports_all),
        "pending_max": max((b[1] for b in backlog), default=0),
        "backlog_series": [list(b) for b in backlog],
        "incomplete_ids": incomplete,
        "eco_ids": sorted(eco), "switched_ids": sorted(switched), "rows": int(len(df)),
        "route_length_m": length,
    }
    log.info("simulation done: %.0f s simulated in %.1f s wall; %d/%d through vehicles arrived, "
             "%d teleported, %d collisions", t_last, wall, len(arrived), n_thr, len(teleported),
             n_collisions)
    out = SimOutput(df, summary)
    if branch is not None:
        branch.finish(out)
        _exit_branch(0)
    return out
