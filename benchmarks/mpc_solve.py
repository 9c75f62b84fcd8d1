"""Benchmark of the MPC on the paper's runs (issue 14): time per step, iterations, fuel gap.

For every MPC run of the paper sweep (``conf/sweep/paper.yaml``: bins 7 and 8, cases B, C, III, IV
at H_r 5 and III, IV at H_r 20), on the ego trips of a pipeline run's results (``--results``,
``results/ego/bin<b>/``), each configuration given (default ``old`` = ``mpc=legacy``, the issue 5
MPC, and ``new`` = ``conf/mpc/default.yaml``) runs the closed loop on the plant in this process.
Printed per run and configuration: solve time per on-road step (wall median / p95 / max, and the
process CPU time beside it), iterations (median / p95 / max), the departure solve (done before the
trip, not an on-road step), NLP build and compile time, fallbacks, SOC-corrected fuel and its gap to
the optimum of the same trip.

The optimum: the DP of ``iptm.control.dp`` when that module exists (issue 12), else the ideal
closed loop: the new MPC with 1 s long stages and exact preview (the whole-trip 1 s NLP re-solved
every second on the plant, from the true trip; for an eco trip without the eco plans, i.e. the
driven eco trace is the preview). ``--compile`` first compiles the NLPs missing from the cache
(configurations with ``mpc.compile.mode=cached``); compile time is reported, never inside a step.

    nice .venv/bin/python benchmarks/mpc_solve.py --results results [--runs bin7-eco-mpc-estimated-hr20]
        [--config old=mpc=legacy --config new=] [--compile] [--csv results/benchmarks/mpc_solve.csv]
"""
from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from iptm.config import load_config, validate_group
from iptm.control.gap import trajectory_gap_pct
from iptm.io import atomic_write_parquet, atomic_write_text, read_parquet
from iptm.run.sweep import SweepSetup, expand
from iptm.run.setup import run_setup
from iptm.run.execute import execute_run
from iptm.run.spec import RunSpec
from iptm.vehicle import models as m

# the ideal closed loop: the whole-trip NLP at 1 s re-solved every second
# (1 s stages to the trip end: no coarser far stages, the short stages' engine model in every stage)
IDEAL = ["mpc.long_grid.kind=uniform", "mpc.dt2_s=1", "mpc.long_grid.far_after_s=null",
         "mpc.long_stage_model=indicator", "mpc.capacities=trip", "mpc.compile.mode=off",
         "mpc.departure_solve=true"]


CONF_DIR: str | None = None

# --levers: one change at a time from the default (conf/mpc/default.yaml), ranked by their effect
# on the solve time per step, the iterations and the fuel
LEVERS = {
    "interpreted": ["mpc.compile.mode=off"],
    "warm tol 1e-3": ["mpc.solver_options.fatrop.tol=1e-3"],
    "warm max_iter 40": ["mpc.solver_options.fatrop.max_iter=40"],
    "no warm bound push": ["mpc.warm_bound_push=null"],
    "mu_init 1e-3": ["mpc.solver_options.fatrop.mu_init=1e-3"],
    "far stages 30 s": ["mpc.long_grid.far_s=30"],
    "far stages after 40 s": ["mpc.long_grid.far_after_s=40"],
    "no hull model": ["mpc.long_stage_model=indicator"],
    "cold retry only (300 it)": ["mpc.fallback.retries=[{start: cold, max_iter: 300}]"],
    "+ cold retry (100 it)": ["mpc.fallback.retries=[{start: last, max_iter: 40, tol: 1.0e-3}, "
                              "{start: cold, max_iter: 100}]"],
    "warm 40 + retry 30 it": ["mpc.solver_options.fatrop.max_iter=40",
                              "mpc.fallback.retries=[{start: last, max_iter: 30, tol: 1.0e-3}]"],
    "no iterative refinement": ["+mpc.solver_options.fatrop.linsol_it_ref=false"],
}


def _split_overrides(text: str) -> list[str]:
    """NAME=a,b,c's overrides: split at the commas outside brackets and braces (a list value
    such as ``mpc.fallback.retries=[{start: last, max_iter: 40}]`` stays one override)."""
    out, depth, cur = [], 0, ""
    for ch in text:
        depth += (ch in "[{") - (ch in "]}")
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    return [o for o in [*out, cur] if o]


def _load(overrides):
    return load_config(overrides, config_dir=CONF_DIR)


def _inputs(res: Path, spec: RunSpec):
    ego = res / "ego" / spec.trip
    trace = read_parquet(ego / f"trip_{spec.drive}.parquet", ["t_s", "pos_m", "v_mps"])
    fc = read_parquet(ego / "forecast.parquet", ["t_rel_s", "v_mean_mps"]) if spec.preview == "estimated" else None
    plans = (read_parquet(ego / "eco_plans.parquet", ["t_s", "k", "v_mps"])
             if spec.drive == "eco" and spec.controller == "mpc" else None)
    return trace, fc, plans


def _controller(spec: RunSpec, cfg, trace, fc, plans):
    """The controller execute_run would build for this run (for compiling its NLPs)."""
    from iptm.control.mpc import MPCController
    from iptm.forecast.preview import PreviewBuilder
    vp = validate_group("vehicle", cfg["vehicle"])
    cond = validate_group("conditions", cfg["conditions"])
    mcfg = validate_group("mpc", {**dict(cfg["mpc"]), "h_r": int(spec.h_r)})
    pb = PreviewBuilder(vp, trace, mcfg.h_r, mcfg.preview_dt2_s, float(m.aux_power_w(vp, cond.heating)),
                        spec.preview, forecast=fc, eco_plans=plans if spec.drive == "eco" else None)
    return MPCController(vp, cond, validate_group("constraints", cfg["constraints"]),
                         validate_group("plant", cfg["plant"]), mcfg, pb, validate_group("baseline", cfg["baseline"]))


def _dp_optimum(cfg, trace):
    """Trajectory of the DP optimum (issue 12: ``iptm.optimum.dp``, or ``iptm.control.dp``), its
    policy run on the plant; None when no DP module is installed."""
    try:
        from iptm.optimum.dp import DPPolicy, DPProblem
    except ImportError:
        try:
            from iptm.control.dp import DPPolicy, DPProblem  # type: ignore[no-redef]
        except ImportError:
            return None
    from iptm.sim.plant import simulate
    g = {k: validate_group(k, cfg[k]) for k in ("vehicle", "conditions", "constraints", "plant", "dp")}
    v = trace["v_mps"].to_numpy(float)
    pb = DPProblem(g["vehicle"], g["conditions"], g["constraints"], g["plant"], g["dp"], v)
    sol = pb.solve()
    return simulate(g["vehicle"], v, g["conditions"], g["constraints"], DPPolicy(pb, sol), g["plant"]).trajectory


class _PlanReplay:
    """Plant controller applying one plan open loop: the whole-trip 1 s NLP solved once at
    departure from the true trip (exact preview), second by second."""

    def __init__(self, ctl):
        self.ctl, self.plan = ctl, None

    def command(self, k, state):
        if k == 0:
            if not self.ctl.depart(state):
                raise RuntimeError(f"whole-trip NLP failed: {self.ctl.stats.departure_status}")
            self.plan = self.ctl._prev.u
        return self.ctl._engine_command(self.plan[k], state, {})


def _nlp_optimum(spec: RunSpec, cfg, trace):
    """The whole-trip 1 s NLP optimum of the MPC's own model on the true trip, its plan re-simulated
    on the plant (trajectory, model objective g, solve s)."""
    from iptm.sim.plant import simulate
    ctl = _controller(spec, cfg, trace, None, None)
    rp = _PlanReplay(ctl)
    res = simulate(ctl.p, trace["v_mps"].to_numpy(float), validate_group("conditions", cfg["conditions"]),
                   validate_group("constraints", cfg["constraints"]), rp, validate_group("plant", cfg["plant"]))
    return res.trajectory, ctl.stats


def _stats(r, s) -> dict:
    tr = r.trajectory.iloc[:-1]
    it = tr["mpc_iter"].to_numpy(float)
    return {
        "ms_med": s["solve_ms_median"], "ms_p95": s["solve_ms_p95"], "ms_max": s["solve_ms_max"],
        "cpu_med": s["solve_cpu_ms_median"], "cpu_p95": s["solve_cpu_ms_p95"], "cpu_max": s["solve_cpu_ms_max"],
        "it_med": float(np.median(it)), "it_p95": float(np.percentile(it, 95)), "it_max": float(it.max()),
        "dep_ms": s.get("mpc_departure_ms"), "dep_it": s.get("mpc_departure_iters"),
        "build_s": s["nlp_build_s"], "nlp_compiled": s.get("nlp_compiled"), "fallbacks": s["fallbacks"],
        "infeasible": s["infeasible_solves"], "fuel_g": s["fuel_g"], "fuel_corr_g": s["fuel_corr_g"],
        "soc_end": s["soc_end"], "violations": ";".join(f"{v['constraint']}:{v['magnitude']:.3g}" for v in s["violations"]),  # noqa: E501
    }


def rank_levers(df: pd.DataFrame, base: str) -> None:
    """Each configuration against ``base`` on the same runs: change of the worst run's median and
    largest step (process CPU ms: less sensitive to other jobs on the machine than wall time), of
    the iterations, and of the SOC-corrected fuel; ranked by the median's change."""
    b = df[df.config == base].set_index("run")
    rows = []
    for name, d in df[df.config != base].groupby("config"):
        d = d.set_index("run")
        rows.append({"lever": name, "d_cpu_med_pct": 100 * (d.cpu_med.max() / b.cpu_med.max() - 1),
                     "d_cpu_max_pct": 100 * (d.cpu_max.max() / b.cpu_max.max() - 1),
                     "d_it_med": float((d.it_med - b.it_med.loc[d.index]).mean()),
                     "d_it_max": float(d.it_max.max() - b.it_max.max()),
                     "d_fuel_corr_pct": float((100 * (d.fuel_corr_g / b.fuel_corr_g.loc[d.index] - 1)).mean()),
                     "fallbacks": int(d.fallbacks.sum())})
    r = pd.DataFrame(rows).sort_values("d_cpu_med_pct")
    print(f"\nlevers against '{base}' (worst run's median / max CPU per step, iterations, fuel; load at end "
          f"{os.getloadavg()[0]:.2f}):")
    print(r.to_string(index=False, float_format=lambda x: f"{x:+.2f}"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results", help="a paper pipeline run's results folder (ego trips)")
    ap.add_argument("--runs", nargs="*", default=[], help="run ids (default: every MPC run of the sweep)")
    ap.add_argument("--config", action="append", default=[],
                    help="NAME=override[,override...] (default: old=mpc=legacy and new=)")
    ap.add_argument("--override", nargs="*", default=[], help="Hydra overrides for every configuration")
    ap.add_argument("--conf", default=None, help="config directory (default: the repository's conf/)")
    ap.add_argument("--reference", choices=["auto", "dp", "nlp", "ideal", "none"], default="auto",
                    help="auto: DP if iptm.control.dp exists, else nlp: the whole-trip 1 s NLP optimum "
                         "re-simulated on the plant; ideal: the closed loop re-solving it every second")
    ap.add_argument("--fresh-reference", action="store_true", help="recompute a stored ideal closed loop")
    ap.add_argument("--compile", action="store_true", help="compile missing cached NLPs first")
    ap.add_argument("--levers", action="store_true",
                    help="configurations: the default and one change at a time (LEVERS), ranked at the end")
    ap.add_argument("--csv", default=None, help="write the table here (default RESULTS/benchmarks/mpc_solve.csv)")
    a = ap.parse_args()
    global CONF_DIR
    CONF_DIR = a.conf
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    res = Path(a.results)
    configs = {}
    for c in a.config or ([] if a.levers else ["old=mpc=legacy", "new="]):
        name, _, ov = c.partition("=")
        configs[name] = _split_overrides(ov)
    if a.levers:
        configs = {"default": [], **LEVERS, **configs}
    base = _load(a.override)
    runs = [r for r in expand(SweepSetup.from_config(base)) if r.controller == "mpc"]
    if a.runs:
        runs = [r for r in runs if r.run_id in a.runs]
        if not runs:
            raise SystemExit(f"--runs {a.runs}: none is an MPC run of the sweep")
    print(f"load average at start {os.getloadavg()} on {os.cpu_count()} CPUs; times per on-road step: "
          f"wall ms (process CPU ms)", flush=True)
    rows = []
    compile_s = {}
    if a.compile:
        for name, ov in configs.items():
            cfg = _load([*a.override, *ov])
            if cfg["mpc"]["compile"]["mode"] != "cached":
                continue
            total = 0.0
            for spec in runs:
                trace, fc, plans = _inputs(res, spec)
                ctl = _controller(spec, cfg, trace, fc, plans)
                total += ctl.compile_missing()
            compile_s[name] = total
            print(f"[{name}] compiled the missing NLPs in {total:.1f} s (load {os.getloadavg()[0]:.2f})", flush=True)
    # optima per trip and drive: DP (if installed), the whole-trip 1 s NLP, the ideal closed loop
    from iptm.sim.metrics import soc_corrected_fuel_g
    optimum: dict[tuple[str, str], dict[str, pd.DataFrame]] = {}
    vp = validate_group("vehicle", base["vehicle"])
    kinds = {"auto": ["dp", "nlp"], "dp": ["dp"], "nlp": ["nlp"], "ideal": ["ideal"], "none": []}[a.reference]
    for trip, drive in sorted({(r.trip, r.drive) for r in runs}):
        spec = RunSpec(trip, drive, "mpc", "exact", 5)
        trace, _, _ = _inputs(res, spec)
        cfg = _load([*a.override, *IDEAL])   # conf/mpc/default.yaml at 1 s stages
        # stored by the hash of its config and trip (the DP and the ideal loop take minutes)
        refs = optimum.setdefault((trip, drive), {})
        for kind in kinds:
            t0, c0 = time.perf_counter(), time.process_time()
            # the DP does not read the MPC's group: its store survives MPC changes
            key_cfg = {g: v for g, v in cfg.items() if not (kind == "dp" and g == "mpc")}
            blob = json.dumps(key_cfg, sort_keys=True, default=str) + trace.to_csv()
            h = hashlib.sha256(blob.encode()).hexdigest()[:16]
            store = res / "benchmarks" / "mpc_optimum" / f"{trip}-{drive}-{kind}-{h}.parquet"
            note = "stored"
            if store.is_file() and not a.fresh_reference and kind != "nlp":
                traj = pd.read_parquet(store)
            elif kind == "dp":
                try:
                    traj = _dp_optimum(cfg, trace)
                except Exception as err:  # noqa: BLE001  (the DP of another issue: report, go on)
                    print(f"optimum {trip}-{drive} dp: failed ({type(err).__name__}: {err})", flush=True)
                    continue
            elif kind == "nlp":
                traj, st = _nlp_optimum(spec, cfg, trace)
                note = f"{st.departure_iters} iterations, {st.departure_status}"
            else:
                r = execute_run(run_setup(spec, cfg), trace)
                traj = r.trajectory
                note = f"median solve {r.summary['solve_cpu_ms_median']:.0f} ms CPU, fallbacks {r.summary['fallbacks']}"
            if traj is None:
                print(f"optimum {trip}-{drive} {kind}: not available (no DP module)", flush=True)
                continue
            if kind != "nlp" and note != "stored":
                atomic_write_parquet(traj, store)
            refs[kind] = traj
            print(f"optimum {trip}-{drive} {kind}: fuel_corr {soc_corrected_fuel_g(vp, traj, 1.0)[0]:.2f} g "
                  f"({note}; {time.perf_counter() - t0:.0f} s wall, {time.process_time() - c0:.0f} s CPU)", flush=True)
    for spec in runs:
        trace, fc, plans = _inputs(res, spec)
        for name, ov in configs.items():
            cfg = _load([*a.override, *ov])
            load0 = os.getloadavg()[0]
            r = execute_run(run_setup(spec, cfg), trace, forecast=fc, eco_plans=plans)
            row = {"run": spec.run_id, "config": name, "load1": round(load0, 2), **_stats(r, r.summary),
                   "compile_s": compile_s.get(name)}
            for kind, traj in optimum.get((spec.trip, spec.drive), {}).items():
                row[f"gap_{kind}_pct"] = trajectory_gap_pct(vp, r.trajectory, traj)
            rows.append(row)
            gaps = " ".join(f"{k[4:-4]} {v:+.2f} %" for k, v in row.items() if k.startswith("gap_"))
            print(f"{spec.run_id:28s} {name:6s} ms med {row['ms_med']:6.1f} ({row['cpu_med']:6.1f}) p95 "
                  f"{row['ms_p95']:6.1f} ({row['cpu_p95']:6.1f}) max {row['ms_max']:6.1f} ({row['cpu_max']:6.1f}) | "
                  f"it {row['it_med']:.0f}/{row['it_p95']:.0f}/{row['it_max']:.0f} | departure "
                  f"{row['dep_ms'] or 0:6.1f} ms {row['dep_it'] or 0} it | build {row['build_s']:.1f} s "
                  f"compiled {row['nlp_compiled']} | fb {row['fallbacks']} inf {row['infeasible']} | fuel_corr "
                  f"{row['fuel_corr_g']:.2f} g gap {gaps} | load {load0:.2f}",
                  flush=True)
    df = pd.DataFrame(rows)
    out = Path(a.csv) if a.csv else res / "benchmarks" / "mpc_solve.csv"
    atomic_write_text(df.to_csv(index=False), out)
    print(f"\nwrote {out}; load average at end {os.getloadavg()}")
    if a.levers:
        rank_levers(df, "default")
    for name in configs:
        d = df[df.config == name]
        ex = d[d.run.str.contains("-exact-")]
        gaps = "; ".join(f"gap to {c[4:-4]}: exact-preview runs {ex[c].min():+.2f}..{ex[c].max():+.2f} % "
                         f"(mean {ex[c].mean():+.2f}), all runs {d[c].min():+.2f}..{d[c].max():+.2f} %"
                         for c in d.columns if c.startswith("gap_"))
        print(f"[{name}] worst run median {d.ms_med.max():.1f} ms (CPU {d.cpu_med.max():.1f}), worst max "
              f"{d.ms_max.max():.1f} ms (CPU {d.cpu_max.max():.1f}); iterations median max {d.it_med.max():.0f}; "
              f"fallbacks {int(d.fallbacks.sum())}; {gaps}")


if __name__ == "__main__":
    main()
