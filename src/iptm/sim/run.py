"""One run = (ego trip, drive normal|eco, controller rule|mpc|dp|ecms, preview exact|estimated, H_r,
initial state) -> ``RES/runs/<run_id>/{trajectory.parquet, summary.json, config.yaml}``.

Inputs are plain DataFrames so that any trace can be run: an ego trip (``trip_normal.parquet`` or
``trip_eco.parquet``: ``t_s, pos_m, v_mps``), the bin forecast (``forecast.parquet``) for the
estimated preview, and the eco plans (``eco_plans.parquet``) for the eco short range. The initial
state and ambient come from the ``conditions`` group.
"""
from __future__ import annotations

import logging
import re
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal, Mapping

import numpy as np
import pandas as pd
import yaml

from iptm.config import validate_group
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.sim.plant import SimResult, simulate
from iptm.vehicle import models as m

log = logging.getLogger(__name__)

_LABEL = re.compile(r"^[A-Za-z0-9_.]+$")
GROUPS = ("vehicle", "conditions", "constraints", "plant", "baseline", "mpc")
CONTROLLERS = ("rule", "mpc", "dp", "ecms")
# controllers without preview or horizon: <trip>-<drive>-<controller>[-tag]; the config group
# each one needs beyond the plant's (dp: the grid; ecms: its gains)
NO_PREVIEW = {"rule": None, "dp": "dp", "ecms": "ecms"}


@dataclass(frozen=True)
class RunSpec:
    """What a run is. ``trip`` labels the ego trip (``bin7``, ``udds``); ``tag`` an optional
    variant (e.g. the conditions name of a cold-start run)."""
    trip: str
    drive: Literal["normal", "eco"]
    controller: Literal["rule", "mpc", "dp", "ecms"]
    preview: Literal["exact", "estimated"] | None = None
    h_r: int | None = None
    tag: str | None = None

    def __post_init__(self):
        if not _LABEL.match(self.trip):
            raise ValueError(f"trip label {self.trip!r}: use letters, digits, '_' or '.'")
        if self.drive not in ("normal", "eco"):
            raise ValueError(f"drive={self.drive!r}; allowed: normal, eco")
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller={self.controller!r}; allowed: {', '.join(CONTROLLERS)}")
        if self.controller == "mpc":
            if self.preview not in ("exact", "estimated"):
                raise ValueError(f"preview={self.preview!r} for an MPC run; allowed: exact, estimated")
            if self.h_r is None or int(self.h_r) < 1:
                raise ValueError(f"h_r={self.h_r} for an MPC run; must be an integer >= 1")
        elif self.preview is not None or self.h_r is not None:
            raise ValueError(f"a {self.controller} run takes no preview/h_r (got preview={self.preview!r}, "
                             f"h_r={self.h_r})")
        if self.tag is not None and not _LABEL.match(self.tag):
            raise ValueError(f"tag {self.tag!r}: use letters, digits, '_' or '.'")

    @property
    def run_id(self) -> str:
        return run_id(self.trip, self.drive, self.controller, self.preview, self.h_r, self.tag)


def run_id(trip: str, drive: str, controller: str, preview: str | None = None,
           h_r: int | None = None, tag: str | None = None) -> str:
    """Readable run id: ``bin7-eco-mpc-estimated-hr5``, ``bin7-normal-rule`` (also ``-dp``,
    ``-ecms``), optional ``-<tag>``."""
    parts = [trip, drive, controller]
    if controller == "mpc":
        parts += [str(preview), f"hr{int(h_r)}"]
    if tag:
        parts.append(tag)
    return "-".join(parts)


def parse_run_id(rid: str) -> RunSpec:
    """Inverse of :func:`run_id` (for Snakemake wildcards)."""
    parts = rid.split("-")
    try:
        if len(parts) >= 3 and parts[2] in NO_PREVIEW:
            return RunSpec(parts[0], parts[1], parts[2], tag=parts[3] if len(parts) > 3 else None)  # type: ignore[arg-type]
        if len(parts) >= 5 and parts[2] == "mpc" and parts[4].startswith("hr"):
            return RunSpec(parts[0], parts[1], "mpc", parts[3], int(parts[4][2:]),  # type: ignore[arg-type]
                           parts[5] if len(parts) > 5 else None)
    except ValueError as err:
        raise ValueError(f"run id {rid!r}: {err}") from None
    raise ValueError(f"run id {rid!r} is not <trip>-<normal|eco>-<rule|dp|ecms>[-tag] or "
                     f"<trip>-<normal|eco>-mpc-<exact|estimated>-hr<N>[-tag]")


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

    ``cfg`` holds at least the groups vehicle, conditions, constraints, plant, baseline (and mpc
    for an MPC run) as plain dicts. ``trace`` is the driven 1 Hz trace (``t_s, pos_m, v_mps``)."""
    from iptm.control.rule_based import RuleBasedController

    extra = NO_PREVIEW.get(spec.controller)
    need = [g for g in GROUPS if g != "mpc" or spec.controller == "mpc"] + ([extra] if extra else [])
    missing = [g for g in need if g not in cfg]
    if missing:
        raise ValueError(f"run {spec.run_id}: config lacks groups {missing}")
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
    for g in GROUPS[:-1] + ((extra,) if extra else ()):
        resolved[g] = dict(cfg[g])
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
        mcfg = validate_group("mpc", {**dict(cfg["mpc"]), "h_r": int(spec.h_r)})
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
