"""One run = (ego trip, drive normal|eco, controller, preview exact|estimated, H_r, initial state)
-> ``RES/runs/<run_id>/{trajectory.parquet, summary.json, config.yaml}``. The controller is an
entry of the controller catalogue (rule, mpc, ecms or a plug-in; iptm.control.protocol), or the
DP optimum.

Inputs are plain DataFrames so that any trace can be run: an ego trip (``trip_normal.parquet`` or
``trip_eco.parquet``: ``t_s, pos_m, v_mps``), the bin forecast (``forecast.parquet``) for the
estimated preview, and the eco plans (``eco_plans.parquet``) for the eco short range. The config is
the run's own, :func:`iptm.run.config.run_config` (the initial state and ambient are its conditions).
"""
from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping

import pandas as pd
import yaml

from iptm.control.plugin_config import ControllerEntry
from iptm.control.protocol import Controller, PlantLoop, RunContext, make_controller
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.run.config import DP_GROUPS
from iptm.run.setup import RunSetup
from iptm.run.spec import RunSpec
from iptm.sim.plant import SimResult, simulate
from iptm.vehicle import models as m
from iptm.sim.metrics import solve_stats

log = logging.getLogger(__name__)

# The classes of the project's controller entries (conf/controller/), named here so that a rule
# running them depends on their code: the entries load them by name, and code_deps
# (iptm.pipeline.workflow) follows module strings. tests/run/test_plugin.py checks they agree.
BUILTIN_CONTROLLERS = {"rule": "iptm.control.rule_based:RuleBasedPlugin",
                       "ecms": "iptm.control.ecms:ECMSPlugin",
                       "mpc": "iptm.control.mpc_plugin:MPCPlugin"}


@dataclass
class RunResult:
    run_id: str
    trajectory: pd.DataFrame
    summary: dict[str, Any]
    config: dict[str, Any]


def _class_dt2(spec: RunSpec, entry: ControllerEntry, ctl: Controller, models: Mapping[str, Any]) -> int:
    """The preview's long stage of a controller whose entry leaves it to the class (its
    ``preview_dt2_s(models)``, given the run's typed groups)."""
    fn = getattr(ctl, "preview_dt2_s", None)
    if not callable(fn):
        raise ValueError(f"run {spec.run_id}: controllers.{spec.controller}.preview_dt2_s is null and "
                         f"{entry.cls} has no preview_dt2_s(models); allowed: an integer >= 1 s in the entry")
    return int(fn(models))


def execute_run(run: RunSetup, trace: pd.DataFrame,
                forecast: pd.DataFrame | None = None, eco_plans: pd.DataFrame | None = None,
                out_dir: str | Path | None = None) -> RunResult:
    """Simulate one run on the plant and (if ``out_dir``) write its three files there.

    ``run`` is the run's typed config, :class:`iptm.run.setup.RunSetup` (``run_setup(spec, cfg)``,
    or ``RunSetup.of(spec, run_cfg)`` of a run config ``run_config(spec, cfg)``: exactly the groups
    its controller reads, and (any run but the DP's) its controller's entry as group ``controller``,
    iptm.control.protocol). ``trace`` is the driven 1 Hz trace (``t_s, pos_m, v_mps``)."""
    spec, cfg, entry = run.spec, run.config, run.entry
    vp, cond, cons, plant = run.plant.vehicle, run.plant.conditions, run.plant.constraints, run.plant.plant
    groups = DP_GROUPS if entry is None else (*entry.groups, "controller")
    for col in ("t_s", "v_mps"):
        if col not in trace.columns:
            raise ValueError(f"run {spec.run_id}: trace lacks column {col!r}; has {list(trace.columns)}")
    if spec.drive == "eco" and spec.preview is not None and eco_plans is None:
        log.warning("run %s: eco drive without eco plans: the short range is the driven eco trace", spec.run_id)
    resolved: dict[str, Any] = {"run": {**asdict(spec), "run_id": spec.run_id}}
    resolved.update({g: dict(cfg[g]) for g in groups})
    t0, c0 = time.perf_counter(), time.process_time()
    extra_stats: dict[str, Any] = {}
    ctl: Controller | None = None
    if entry is None:
        from iptm.optimum.dp import DPPolicy, DPProblem
        problem = DPProblem(vp, cond, cons, plant, run.models["dp"], trace["v_mps"].to_numpy(float))
        sol = problem.solve()
        extra_stats = sol.stats   # the policy adds its value to it while the plant runs it
        loop: Any = DPPolicy(problem, sol)
    else:
        ctl = make_controller(spec.controller, entry)
        pb = None
        if entry.preview:
            from iptm.forecast.preview import PreviewBuilder
            dt2 = entry.preview_dt2_s if entry.preview_dt2_s is not None else _class_dt2(spec, entry, ctl, run.models)
            pb = PreviewBuilder(vp, trace, int(spec.h_r), dt2, float(m.aux_power_w(vp, cond.heating)),  # type: ignore[arg-type]
                                spec.preview, forecast=forecast,  # type: ignore[arg-type]
                                eco_plans=eco_plans if spec.drive == "eco" else None)
        ctl.reset(RunContext(spec.run_id, vp, cond, cons, plant, {g: cfg[g] for g in entry.groups}, trace,
                             spec.drive, spec.preview, spec.h_r, pb, {g: run.models[g] for g in entry.groups}))
        loop = PlantLoop(ctl, pb)
    if "mpc" in resolved:   # the MPC's settings as it ran them (its schema's defaults filled in)
        resolved["mpc"] = run.models["mpc"].model_dump()
    res: SimResult = simulate(vp, trace["v_mps"].to_numpy(float), cond, cons, loop, plant)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    summary = dict(res.summary)
    # cpu_s: this process's CPU time (a contended machine inflates wall_s, not cpu_s)
    summary.update({"run_id": spec.run_id, "wall_s": wall, "cpu_s": cpu, **asdict(spec), **extra_stats})
    # a controller without solves reports none (the tables' columns); its own stats follow
    base: dict[str, Any] = {**solve_stats([]),
                            **{k.replace("solve_ms", "solve_cpu_ms"): v for k, v in solve_stats([]).items()},
                            "fallbacks": 0, "infeasible_solves": 0}
    stats = dict(ctl.stats()) if ctl is not None else {}
    summary.update(stats if set(base) <= set(stats) else {**base, **stats})
    log.info("run %s: fuel %.1f g (corrected %.1f g), SOC %.3f -> %.3f, fallbacks %d, %.1f s",
             spec.run_id, summary["fuel_g"], summary["fuel_corr_g"], summary["soc_init"],
             summary["soc_end"], summary["fallbacks"], wall)
    if out_dir is not None:
        d = Path(out_dir)
        atomic_write_parquet(res.trajectory, d / "trajectory.parquet")
        atomic_write_json(summary, d / "summary.json")
        atomic_write_text(yaml.safe_dump(resolved, sort_keys=True), d / "config.yaml")
    return RunResult(spec.run_id, res.trajectory, summary, resolved)
