"""One run = (ego trip, drive normal|eco, controller rule|mpc|dp|ecms, preview exact|estimated, H_r,
initial state) -> ``RES/runs/<run_id>/{trajectory.parquet, summary.json, config.yaml}``.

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

import numpy as np
import pandas as pd
import yaml

from iptm.config import validate_group
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.run.config import GROUPS
from iptm.run.spec import RunSpec
from iptm.sim.plant import SimResult, simulate
from iptm.vehicle import models as m

log = logging.getLogger(__name__)


@dataclass
class RunResult:
    run_id: str
    trajectory: pd.DataFrame
    summary: dict[str, Any]
    config: dict[str, Any]


def _solve_stats(ms: list[float]) -> dict[str, float | None]:
    if not ms:
        return {"solve_ms_median": None, "solve_ms_p95": None, "solve_ms_max": None}
    a = np.asarray(ms, float)
    return {"solve_ms_median": float(np.median(a)), "solve_ms_p95": float(np.percentile(a, 95)),
            "solve_ms_max": float(a.max())}


def execute_run(spec: RunSpec, cfg: Mapping[str, Any], trace: pd.DataFrame,
                forecast: pd.DataFrame | None = None, eco_plans: pd.DataFrame | None = None,
                out_dir: str | Path | None = None) -> RunResult:
    """Simulate one run on the plant and (if ``out_dir``) write its three files there.

    ``cfg`` is the run's config, ``run_config(spec, composed_config)``: exactly the groups its
    controller reads, as plain dicts. ``trace`` is the driven 1 Hz trace (``t_s, pos_m, v_mps``)."""
    from iptm.control.rule_based import RuleBasedController

    groups = GROUPS[spec.controller]
    if sorted(cfg) != sorted(groups):
        raise ValueError(f"run {spec.run_id}: config has groups {sorted(cfg)}; a {spec.controller} run "
                         f"takes exactly {list(groups)}: pass iptm.run.config.run_config(spec, cfg)")
    vp = validate_group("vehicle", cfg["vehicle"])
    cond = validate_group("conditions", cfg["conditions"])
    cons = validate_group("constraints", cfg["constraints"])
    plant = validate_group("plant", cfg["plant"])
    base = validate_group("baseline", cfg["baseline"])
    for col in ("t_s", "v_mps"):
        if col not in trace.columns:
            raise ValueError(f"run {spec.run_id}: trace lacks column {col!r}; has {list(trace.columns)}")
    if spec.drive == "eco" and spec.controller == "mpc" and eco_plans is None:
        log.warning("run %s: eco drive without eco plans: the short range is the driven eco trace", spec.run_id)
    resolved: dict[str, Any] = {"run": {**asdict(spec), "run_id": spec.run_id}}
    resolved.update({g: dict(cfg[g]) for g in groups})
    t0, c0 = time.perf_counter(), time.process_time()
    mpc_stats = None
    extra_stats: dict[str, Any] = {}
    if spec.controller == "rule":
        ctl = RuleBasedController(base, vp, cond.soc0)
    elif spec.controller == "ecms":
        from iptm.control.ecms import ECMSController
        ctl = ECMSController.for_trip(validate_group("ecms", cfg["ecms"]), vp, plant, cons, cond,
                                      trace["v_mps"].to_numpy(float))
    elif spec.controller == "dp":
        from iptm.optimum.dp import DPPolicy, DPProblem
        problem = DPProblem(vp, cond, cons, plant, validate_group("dp", cfg["dp"]), trace["v_mps"].to_numpy(float))
        sol = problem.solve()
        extra_stats = sol.stats   # the policy adds its value to it while the plant runs it
        ctl = DPPolicy(problem, sol)
    else:
        from iptm.control.mpc import MPCController
        from iptm.forecast.preview import PreviewBuilder
        mcfg = validate_group("mpc", cfg["mpc"])
        if mcfg.h_r != spec.h_r:
            raise ValueError(f"run {spec.run_id}: mpc.h_r = {mcfg.h_r} differs from the run's H_r = {spec.h_r} "
                             "(run_config writes it): pass iptm.run.config.run_config(spec, cfg)")
        resolved["mpc"] = mcfg.model_dump()
        p_aux = float(m.aux_power_w(vp, cond.heating))
        pb = PreviewBuilder(vp, trace, mcfg.h_r, mcfg.preview_dt2_s, p_aux, spec.preview,  # type: ignore[arg-type]
                            forecast=forecast, eco_plans=eco_plans if spec.drive == "eco" else None)
        ctl = MPCController(vp, cond, cons, plant, mcfg, pb, base)
        mpc_stats = ctl.stats
    res: SimResult = simulate(vp, trace["v_mps"].to_numpy(float), cond, cons, ctl, plant)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    summary = dict(res.summary)
    # cpu_s: this process's CPU time (a contended machine inflates wall_s, not cpu_s)
    summary.update({"run_id": spec.run_id, "wall_s": wall, "cpu_s": cpu, **asdict(spec), **extra_stats})
    if mpc_stats is not None:
        it = np.asarray(mpc_stats.iterations, float)
        summary.update(_solve_stats(mpc_stats.solve_ms))
        summary.update({k.replace("solve_ms", "solve_cpu_ms"): v
                        for k, v in _solve_stats(mpc_stats.solve_cpu_ms).items()})
        summary.update({"fallbacks": int(mpc_stats.fallbacks),
                        "fallback_kinds": dict(sorted(mpc_stats.fallback_kinds.items())),
                        "infeasible_solves": int(mpc_stats.infeasible),
                        "retries": int(mpc_stats.retries),
                        "retry_kinds": dict(sorted(mpc_stats.retry_kinds.items())),
                        "solver": resolved["mpc"]["solver"],
                        "solver_iterations_median": float(np.median(it)) if len(it) else None,
                        "solver_iterations_max": float(it.max()) if len(it) else None,
                        "nlp_build_s": float(ctl.build_s),
                        "nlp_compiled": f"{sum(n.compiled for n in ctl.nlps.values())}/{len(ctl.nlps)}",
                        "mpc_departure_ms": mpc_stats.departure_ms,
                        "mpc_departure_cpu_ms": mpc_stats.departure_cpu_ms,
                        "mpc_departure_iters": mpc_stats.departure_iters,
                        "load1_mean": float(np.mean(mpc_stats.load1)) if mpc_stats.load1 else None,
                        "load1_max": float(np.max(mpc_stats.load1)) if mpc_stats.load1 else None})
    else:
        summary.update(_solve_stats([]))
        summary.update({k.replace("solve_ms", "solve_cpu_ms"): v for k, v in _solve_stats([]).items()})
        summary.update({"fallbacks": 0, "infeasible_solves": 0})
    log.info("run %s: fuel %.1f g (corrected %.1f g), SOC %.3f -> %.3f, fallbacks %d, %.1f s",
             spec.run_id, summary["fuel_g"], summary["fuel_corr_g"], summary["soc_init"],
             summary["soc_end"], summary["fallbacks"], wall)
    if out_dir is not None:
        d = Path(out_dir)
        atomic_write_parquet(res.trajectory, d / "trajectory.parquet")
        atomic_write_json(summary, d / "summary.json")
        atomic_write_text(yaml.safe_dump(resolved, sort_keys=True), d / "config.yaml")
    return RunResult(spec.run_id, res.trajectory, summary, resolved)
