"""Eco-driving runs of the corridor: no planning, SUMO's GLOSA device, and our planner; the ego
counterfactual (same seed and departure, the ego driving eco).

The simulation itself is the traffic stage's ``iptm.traffic.simulate.run_simulation``; the
options it does not build itself, ``--queue-output`` (validation of the queue estimator) and the
``device.glosa`` options (the GLOSA reference), go through its ``extra_args``.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Literal, Sequence

import pandas as pd

from iptm.eco.config import EcoConfig
from iptm.eco.sumo_hook import EcoDrivingHook

log = logging.getLogger(__name__)

Mode = Literal["normal", "glosa", "eco"]
MODES: tuple[str, ...] = ("normal", "glosa", "eco")


def glosa_args(eco: EcoConfig, veh_ids: Iterable[str]) -> list[str]:
    ids = sorted(veh_ids)
    if not ids:
        raise ValueError("GLOSA run without vehicles to equip")
    g = eco.glosa
    args = ["--device.glosa.explicit", ",".join(ids), "--device.glosa.range", f"{g.range_m}",
            "--device.glosa.max-speedfactor", f"{g.max_speedfactor}",
            "--device.glosa.min-speed", f"{g.min_speed_mps}"]
    if g.use_queue:
        args += ["--device.glosa.use-queue", "true"]
    return args


@dataclass
class RunResult:
    trajectories: pd.DataFrame
    summary: dict[str, Any]
    plans: pd.DataFrame | None
    queue_est: pd.DataFrame | None
    observations: pd.DataFrame | None = None     # per observed (eco-tagged) vehicle and step
    leader_checks: pd.DataFrame | None = None    # leader forecasts beside what the leaders did


def run_mode(traffic_cfg: Any, net_dir: Path | str, signals: dict[str, Any], eco: EcoConfig,
             mode: Mode, switch_to_eco: Iterable[str] = (), record_ids: Iterable[str] = (),
             queue_output: Path | str | None = None, sumo_log: Path | str | None = None,
             control: str = "all", stop_after: Iterable[str] = ()) -> RunResult:
    """One corridor simulation. ``normal``: the eco-tagged vehicles drive like everyone else;
    ``glosa``: they carry SUMO's GLOSA device; ``eco``: they follow our plans (hook)."""
    from iptm.traffic.simulate import load_demand_info, run_simulation

    if mode not in MODES:
        raise ValueError(f"mode={mode!r}; allowed: {', '.join(MODES)}")
    switch = frozenset(switch_to_eco)
    extra: list[str] = []
    hooks = []
    if mode == "glosa":
        if switch:
            raise ValueError("switch_to_eco is meaningless in a GLOSA run (GLOSA equips by id)")
        extra += glosa_args(eco, load_demand_info(net_dir)["eco_ids"])
    elif mode == "normal" and (switch or tuple(record_ids)):
        raise ValueError("mode 'normal' drives nobody eco: switch_to_eco/record_ids must be empty")
    # in normal / GLOSA runs the hook drives nobody: it observes the eco-tagged vehicles and logs
    # queue estimates
    hook = EcoDrivingHook(eco, record_ids=record_ids, validate_queues=queue_output is not None,
                          control=control if mode == "eco" else "none")
    hooks.append(hook)
    if queue_output is not None:
        extra += ["--queue-output", str(queue_output),
                  "--queue-output.period", f"{eco.metrics.validation_period_s}"]
    wall0 = time.perf_counter()
    out = run_simulation(traffic_cfg, net_dir, signals, hooks=hooks,
                         switch_to_eco=switch if mode == "eco" else (), sumo_log=sumo_log,
                         extra_args=extra, stop_after=stop_after)
    return _run_result(out, hook, mode, wall0, queue_output is not None)


def _run_result(out, hook: EcoDrivingHook, mode: Mode, wall0: float, queues: bool) -> RunResult:
    summary = dict(out.summary)
    summary.update({"mode": mode, "wall_total_s": round(time.perf_counter() - wall0, 3)})
    summary.update({f"eco_{k}": v for k, v in hook.stats().items()})
    return RunResult(out.trajectories, summary,
                     hook.plan_table() if mode == "eco" else None,
                     hook.queue_estimates() if queues else None,
                     hook.observations(), hook.leader_checks() if mode == "eco" else None)


def ego_trip(traj: pd.DataFrame, veh_id: str) -> pd.DataFrame:
    """The 1 Hz trip of one vehicle (t_s from 0 at corridor entry, pos_m, v_mps), extracted
    exactly as the traffic stage extracts ``trip_normal.parquet``."""
    from iptm.forecast.binning import trips
    from iptm.traffic.ego import ego_trip as _ego_trip

    g = traj[traj["veh_id"] == veh_id]
    if g.empty:
        raise ValueError(f"vehicle {veh_id!r} has no trajectory in this run")
    return _ego_trip(trips(g, 1.0), veh_id)


def run_ego(traffic_cfg: Any, net_dir: Path | str, signals: dict[str, Any], eco: EcoConfig,
            veh_id: str, depart_s: float, sumo_log: Path | str | None = None,
            until_exit: bool = True):
    """Ego counterfactual: the same run (seed, demand) with ``veh_id`` switched to eco.
    ``until_exit``: the run ends when the ego leaves the corridor (its trip is the same, the run
    costs on average about half a full one; tests/eco/test_sumo.py checks the equality).
    Returns (trip_eco, plans in trip time, run summary)."""
    res = run_mode(traffic_cfg, net_dir, signals, eco, "eco", switch_to_eco=[veh_id],
                   record_ids=[veh_id], sumo_log=sumo_log, control=_ego_control(eco),
                   stop_after=[veh_id] if until_exit else ())
    return _ego_result(res, traffic_cfg, eco, veh_id, depart_s)


def _ego_control(eco: EcoConfig) -> str:
    return "switched" if eco.control.background == "normal" else "all"


def run_egos(traffic_cfg: Any, net_dir: Path | str, signals: dict[str, Any], eco: EcoConfig,
             egos: Sequence[tuple[str, float]], finish: Callable[[str, tuple], None],
             sumo_log: Path | str | None = None) -> dict[str, Any]:
    """Every ego's counterfactual (:func:`run_ego`, ``until_exit``) from one run: the run without
    any switch carries one branch per ego (``iptm.traffic.simulate.Branch``), forked just before
    the ego departs, so each counterfactual simulates only its own trip instead of the whole run
    up to it. Each branch's result is :func:`run_ego`'s, to the last bit (tests/eco/test_sumo.py);
    ``finish(veh_id, (trip, plans, summary))`` runs in the branch's process (write it there).
    Returns the carrier run's summary."""
    from iptm.traffic.simulate import Branch, run_simulation

    hook = EcoDrivingHook(eco, control=_ego_control(eco))
    wall0 = time.perf_counter()

    def branch(veh_id: str, depart_s: float) -> Branch:
        def done(out) -> None:
            res = _run_result(out, hook, "eco", wall0, False)
            finish(veh_id, _ego_result(res, traffic_cfg, eco, veh_id, depart_s))
        ego = frozenset({veh_id})
        return Branch(at_s=depart_s, switch_to_eco=ego, stop_after=ego, record_ids=ego, finish=done)

    out = run_simulation(traffic_cfg, net_dir, signals, hooks=[hook], sumo_log=sumo_log,
                         branches=[branch(v, d) for v, d in egos])
    return out.summary


def _ego_result(res: RunResult, traffic_cfg: Any, eco: EcoConfig, veh_id: str, depart_s: float):
    dep = float(res.trajectories.loc[res.trajectories["veh_id"] == veh_id, "depart_s"].iloc[0])
    if abs(dep - depart_s) > 1e-6:
        raise RuntimeError(f"ego {veh_id} departed at {dep} s in the eco run, {depart_s} s in the "
                           "normal run: the counterfactual is not the same trip")
    trip = ego_trip(res.trajectories, veh_id)
    plans = ego_plans(res.plans, veh_id, dep)
    from iptm.eco.following import count_cutins, slow_not_queued, vehicle_stats
    summary = dict(res.summary)
    obs = res.observations[res.observations["veh_id"] == veh_id]
    m = eco.metrics
    summary["ego_following"] = {**vehicle_stats(obs, traffic_cfg.car_following, m),
                                "cutins": count_cutins(obs, m.cutin_gap_m),
                                "slow_not_queued_s": slow_not_queued(obs, traffic_cfg.car_following,
                                                                     m.slow_speed_mps, m.queued_gap_m)}
    return trip, plans, summary


def ego_plans(plans: pd.DataFrame, veh_id: str, depart_s: float) -> pd.DataFrame:
    """Plans of one vehicle in trip time: t_s (issue time since corridor entry), k, v_mps."""
    g = plans[plans["veh_id"] == veh_id]
    if g.empty:
        raise ValueError(f"no plans recorded for vehicle {veh_id!r}")
    out = pd.DataFrame({"t_s": g["t_abs_s"].to_numpy(float) - depart_s,
                        "k": g["k"].to_numpy("int64"), "v_mps": g["v_mps"].to_numpy(float)})
    return out.sort_values(["t_s", "k"], kind="stable").reset_index(drop=True)
