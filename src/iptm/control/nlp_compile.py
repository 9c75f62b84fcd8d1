"""Compile the MPC's NLPs of a sweep ahead of its runs (the pipeline's ``mpc_compile`` rule).

An NLP's structure (:mod:`iptm.control.nlp_cache`: the serialized NLP, hence the vehicle, the
ambient and heating of the run's conditions, the MPC config with its horizon H_r, and the number
of long stages) does not depend on the trip: speeds, traction powers, stage durations, the initial
state and the constraint levels are parameters. With ``mpc.capacities: ladder`` the long-stage
capacities are fixed (``min_long_stages`` x ``bucket_factor``^i); a trip uses those up to the one
that holds its first preview. So the NLPs of every run of a sweep are known before the traffic
simulation has produced a single trip: one controller per (conditions, H_r) on a synthetic trace
of ``mpc.compile.ahead_trip_s`` seconds builds the ladder up to the capacity of such a trip, and
compiling what the cache lacks covers every trip up to that length (a longer trip runs its
largest NLP interpreted, and its log says so).

Cached by structure hash (``mpc.compile.cache_dir``, default ``~/.cache/iptm/nlp``): a second
run, or a second checkout of the same code, compiles nothing. Without the configured C compiler
on the machine nothing is compiled and the runs use the interpreted NLP: one log line says so.
"""
from __future__ import annotations

import logging
import os
import shutil
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import pandas as pd

from iptm.config.schema import Groups
from iptm.control.mpc_config import MPCConfig
from iptm.control.rule_based import RuleBasedParams
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)


def synthetic_trace(duration_s: int, v_mps: float = 10.0) -> pd.DataFrame:
    """A 1 Hz trace of ``duration_s`` seconds at constant speed (only its length matters here)."""
    t = np.arange(int(duration_s) + 1, dtype=float)
    return pd.DataFrame({"t_s": t, "pos_m": v_mps * t, "v_mps": np.full(len(t), v_mps)})


@dataclass(frozen=True)
class CompileSetup(Groups):
    """The config groups an MPC's NLPs are built from, besides the run's conditions and H_r (the
    ``mpc_compile`` rule's params)."""
    vehicle: VehicleParams
    constraints: Constraints
    plant: PlantSettings
    baseline: RuleBasedParams
    mpc: MPCConfig


def controller_for(setup: CompileSetup, cond: Conditions, h_r: int, trace: pd.DataFrame,
                   preview: str = "exact"):
    """The MPC controller a run with these config groups, conditions, horizon and preview kind
    builds (its NLPs); an estimated preview gets the trace itself as its forecast."""
    from iptm.control.mpc import MPCController
    from iptm.forecast.preview import PreviewBuilder
    vp = setup.vehicle
    # the run's H_r, as iptm.run.config.run_config writes it (validated: h_r's bounds)
    mcfg = MPCConfig.model_validate({**setup.mpc.model_dump(), "h_r": int(h_r)})
    fc = None
    if preview == "estimated":
        fc = pd.DataFrame({"t_rel_s": trace.t_s - trace.t_s.iloc[0], "v_mean_mps": trace.v_mps})
    pb = PreviewBuilder(vp, trace, mcfg.h_r, mcfg.preview_dt2_s, float(m.aux_power_w(vp, cond.heating)),
                        preview, forecast=fc)  # type: ignore[arg-type]
    return MPCController(vp, cond, setup.constraints, setup.plant, mcfg, pb, setup.baseline)


def compile_ahead(setup: CompileSetup, variants: Sequence[tuple[int, Conditions, str]]) -> dict[str, Any]:
    """Compile every NLP structure of the runs ``variants`` = [(H_r, conditions, preview kind),
    ...] that the cache lacks (the preview kind can set the stage models,
    ``mpc.hull_long_stages``). Returns a report: compiler, cache folder, and per structure its key,
    stages, whether it was compiled now or found in the cache."""
    cc = setup.mpc.compile
    report: dict[str, Any] = {"mode": cc.mode, "compiler": cc.compiler, "flags": list(cc.flags),
                              "ahead_trip_s": cc.ahead_trip_s, "structures": []}
    if cc.mode != "cached":
        log.info("mpc.compile.mode = %s: the MPC runs the interpreted NLP, nothing to compile", cc.mode)
        report["status"] = "off"
        return report
    found = shutil.which(cc.compiler)
    if found is None:
        log.warning("no C compiler %r on this machine (PATH): nothing compiled, the MPC runs the "
                    "interpreted NLP (same results, slower solves); install one (Debian: apt-get "
                    "install gcc) or set mpc.compile.compiler", cc.compiler)
        report["status"] = "no compiler"
        return report
    report["compiler_path"] = found
    trace = synthetic_trace(cc.ahead_trip_s)
    t0 = time.perf_counter()
    seen: set[str] = set()
    for h_r, cond, preview in variants:
        ctl = controller_for(setup, cond, h_r, trace, preview)
        before = {n.key: n.compiled for n in ctl.nlps.values()}
        sec = ctl.compile_missing()
        for n in ctl.nlps.values():
            if n.key in seen:       # the same structure for another preview kind
                continue
            seen.add(n.key)
            report["structures"].append({"key": n.key, "h_r": int(h_r), "preview": preview, "stages": n.n,
                                         "t_amb_c": cond.t_amb_c, "heating": cond.heating,
                                         "compiled_now": not before[n.key]})
        log.info("H_r %d, %s preview, T_amb %.1f C: %d NLPs (%d found in the cache, %d compiled in %.1f s)", h_r,
                 preview, cond.t_amb_c, len(before), sum(before.values()), sum(not v for v in before.values()), sec)
    report["cache_dir"] = str(ctl.cache_dir) if variants else None
    report["seconds"] = time.perf_counter() - t0
    report["status"] = "compiled"
    report["load1"] = os.getloadavg()[0]
    return report
