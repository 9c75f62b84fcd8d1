"""Cost estimate of a sweep from the Snakemake benchmark TSVs of a (reduced) run that was done.

    .venv/bin/python benchmarks/sweep_cost.py --measured results_red [--traffic results_bins] \\
        [--jobs 2] [hydra overrides of the sweep to estimate, default: sweep=bins_all]

Job classes: closed-loop runs (rule-based; MPC per H_r), the optimum references (DP and A-ECMS
runs on the sweep's optimum trips, ``sweep.optimum``; the refined DPs of the convergence check,
``optimum_refine`` on ``sweep.convergence_bins``), ego counterfactuals (eco_egos), the traffic
stage and the rest. Each class's cost per job is the mean *process CPU time* of its
measured jobs (robust to a contended machine, unlike wall time): the job's own ``cpu_s``
(summary.json of a run / of an ego counterfactual, a refined DP's ``total_cpu_s``:
``time.process_time`` around the work) plus the
job's start-up (imports), the median of ``cpu_time`` - ``cpu_s`` over the jobs short enough for
Snakemake's benchmark to sample them to the end (it samples every 0.5 s for 15 s, then every 30 s,
so its ``cpu_time`` misses up to 30 s of a longer job's end); a job without ``cpu_s`` (older
results) falls back to its ``cpu_time`` scaled by wall / (time of the last sample). The runs of a
batch (rules run_<drive>: one job makes every run of one ego trip) share its job's wall and
benchmark CPU by their own CPU. The ego
counterfactuals (one job: a carrier run forked before each ego departs) cost the simulated time
they need (the carrier to the last departure, each branch from its fork to its ego's exit) at the
CPU cost per simulated second measured there; with ``--traffic`` (a results dir whose
``tables/egos.csv`` lists the estimated sweep's egos, e.g. a run of the traffic stage only) at the
real departures (and, without a measured eco_egos job, at the CPU per simulated second of that
dir's base run: it drives the same eco vehicles).
Not counted: the jobs outside runs, optimum references, egos and traffic (GLOSA comparison runs,
catalyst tool, figures, tables), a few minutes of CPU.
Estimated wall time at ``--jobs`` j: the traffic stage (serial) + (everything else) / j, i.e.
perfect packing of independent jobs on j otherwise idle cores. Prints the table; no file written.
"""
from __future__ import annotations

import argparse
import json
import os
import re
from pathlib import Path

import pandas as pd

from iptm.config import load_config
from iptm.pipeline.workflow import (BATCH_CONTROLLERS_EXCLUDED, TRIP_PATTERN, RunBatch, convergence_trips,
                                    optimum_trips)
from iptm.run.spec import parse_run_id
from iptm.run.sweep import SweepSetup, expand, sweep_trips
from iptm.traffic.ego import representative

SERIAL = ("traffic_network", "traffic_simulate", "traffic_bins", "traffic_egos")


def _tsv(p: Path) -> dict[str, float]:
    d = pd.read_csv(p, sep="\t").iloc[-1]
    return {"wall_s": float(d["s"]), "tsv_cpu_s": float(d["cpu_time"]), "load": float(d["mean_load"])}


def _last_sample_s(wall: float) -> float:
    """Time of Snakemake's last benchmark sample of a job of this wall time (0.5 s steps for 15 s,
    then every 30 s)."""
    return wall if wall <= 15.0 else 15.0 + 30.0 * ((wall - 15.0) // 30.0)


def _run_class(rid: str) -> str:
    """A run's cost class: its controller, and an MPC run's H_r (the run floor's parser reads the
    id; a tag does not change the class)."""
    spec = parse_run_id(rid)
    return f"run mpc H_r={spec.h_r}" if spec.h_r is not None else f"run {spec.controller}"


def _summary(p: Path) -> dict:
    return json.loads(p.read_text()) if p.is_file() else {}


def batch_runs(res: Path) -> list[dict]:
    """One row per run of the batches (rules run_<drive>, a job per ego trip and condition:
    benchmarks/run_<drive>/<trip>[-<tag>].tsv): the run's own CPU, and its share (by own CPU) of
    the job's wall and benchmark CPU, so that the job's start-up is spread over its runs."""
    by_job: dict[tuple[str, str], list[tuple[str, float]]] = {}
    for f in sorted((res / "runs").glob("*/summary.json")):
        if not re.fullmatch(rf"{TRIP_PATTERN}-.+", f.parent.name):   # not an ego trip's: the cycle demo
            continue
        spec = parse_run_id(f.parent.name)
        if spec.controller in BATCH_CONTROLLERS_EXCLUDED or spec.solver_variant:
            continue
        batch = RunBatch(spec.drive, (), tagged=spec.tag is not None)   # its rule and job name
        job = batch.name.format(trip=spec.trip, tag=spec.tag)
        by_job.setdefault((batch.rule, job), []).append((spec.run_id, float(_summary(f)["cpu_s"])))
    rows = []
    for (rule, job), runs in sorted(by_job.items()):
        p = res / "benchmarks" / rule / f"{job}.tsv"
        if not p.is_file():
            continue
        t, own_sum = _tsv(p), sum(c for _, c in runs)
        for rid, own in runs:
            share = own / own_sum if own_sum > 0 else 1.0 / len(runs)
            rows.append({"job": rid, "class": _run_class(rid), "own_cpu_s": own, "batch": f"{rule}/{job}",
                         "wall_s": t["wall_s"] * share, "tsv_cpu_s": t["tsv_cpu_s"] * share,
                         "batch_wall_s": t["wall_s"], "load": t["load"]})
    return rows


def measured(res: Path) -> pd.DataFrame:
    rows = []
    bench = res / "benchmarks"
    for p in sorted((bench / "runs").glob("*.tsv")):   # a run that is a job of its own: DP, A-ECMS
        s = _summary(res / "runs" / p.stem / "summary.json")
        rows.append({"job": p.stem, "class": _run_class(p.stem), "own_cpu_s": s.get("cpu_s"), **_tsv(p)})
    rows += batch_runs(res)
    for p in sorted((bench / "optimum_refine").glob("*.tsv")):
        s = _summary(res / "optimum" / "refine" / f"{p.stem}.json")
        rows.append({"job": p.stem, "class": "optimum_refine", "own_cpu_s": s.get("total_cpu_s"), **_tsv(p)})
    p = bench / "eco_egos.tsv"
    if p.is_file():
        # the ego counterfactuals: one carrier run, forked just before each ego departs; each
        # branch's summary holds its own CPU and simulated time (from its fork to its ego's exit)
        c = _summary(res / "eco" / "ego" / "carrier.json")
        br = [_summary(f) for f in sorted((res / "eco" / "ego").glob("*/summary.json"))]
        sim_s = float(c["t_end_s"]) + sum(float(b["t_end_s"]) - float(b["ego"]["depart_s"]) for b in br)
        own = float(c["cpu_s"]) + sum(float(b["cpu_s"]) for b in br)
        rows.append({"job": p.stem, "class": "eco_egos", "sim_s": sim_s, "own_cpu_s": own,
                     "n_egos": len(br), **_tsv(p)})
    for name in SERIAL:
        p = bench / f"{name}.tsv"
        if p.is_file():
            s = _summary(res / "traffic" / "sim_summary.json") if name == "traffic_simulate" else {}
            rows.append({"job": name, "class": name, "own_cpu_s": s.get("cpu_s"), **_tsv(p)})
    df = pd.DataFrame(rows)
    own = pd.to_numeric(df["own_cpu_s"], errors="coerce")
    # a batch's runs are sampled to the end only if the whole job is
    job_wall = df["batch_wall_s"].fillna(df["wall_s"]) if "batch_wall_s" in df else df["wall_s"]
    full = (job_wall <= 15.0) & own.notna()
    startup = float((df.loc[full, "tsv_cpu_s"] - own[full]).median()) if full.any() else 0.0
    scaled = df["tsv_cpu_s"] * job_wall / job_wall.map(_last_sample_s)
    df["cpu_s"] = (own + startup).where(own.notna(), scaled)
    df.attrs["startup_cpu_s"] = startup
    return df


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--measured", type=Path, required=True, action="append",
                    help="results dir of a measured run (repeatable: the jobs of all are pooled)")
    ap.add_argument("--traffic", type=Path, help="results dir with tables/egos.csv of the estimated sweep")
    ap.add_argument("--egos", type=Path, help="ego table of the estimated sweep (default: TRAFFIC/tables/egos.csv)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("overrides", nargs="*", default=["sweep=bins_all"])
    a = ap.parse_args()
    parts = [measured(d) for d in a.measured]
    m = pd.concat(parts, ignore_index=True)
    m.attrs["startup_cpu_s"] = float(pd.Series([p.attrs["startup_cpu_s"] for p in parts]).median())
    cfg = load_config(a.overrides)
    sweep = SweepSetup.from_config(cfg)
    runs = expand(sweep)
    # the optimum references, as optimum.smk plans them
    opt = optimum_trips(sweep, runs, representative(sweep_trips(sweep)))
    counts = pd.concat([pd.Series([_run_class(r.run_id) for r in runs]).value_counts(),
                        pd.Series({"run dp": len(opt), "run ecms": len(opt),
                                   "optimum_refine": len(convergence_trips(sweep, opt))})])
    counts = counts[counts > 0]
    rows = []
    for cls, n in counts.items():
        g = m[m["class"] == cls]
        if g.empty:
            raise SystemExit(f"no measured job of class {cls!r} in {[str(d) for d in a.measured]}")
        rows.append({"class": cls, "jobs": int(n), "measured": len(g), "cpu_s_per_job": g.cpu_s.mean(),
                     "wall_s_per_job_measured": g.wall_s.mean(), "cpu_s_total": n * g.cpu_s.mean()})
    eco = m[m["class"] == "eco_egos"]
    n_egos = len({r.trip for r in runs})
    tsim = None
    if a.traffic is not None and (a.traffic / "benchmarks" / "traffic_simulate.tsv").is_file():
        tsim = measured(a.traffic)
        tsim = tsim[tsim["class"] == "traffic_simulate"].iloc[0]
    if len(eco) or tsim is not None:
        if len(eco):
            cpu_per_sim_s, src = eco.cpu_s.sum() / eco.sim_s.sum(), "the measured counterfactuals"
        else:
            # the base run drives the same eco vehicles as a counterfactual: its CPU per simulated s
            t_end = json.loads((a.traffic / "traffic" / "sim_summary.json").read_text())["t_end_s"]
            cpu_per_sim_s, src = tsim.cpu_s / float(t_end), f"{a.traffic} base run"
        if a.traffic is not None:
            # the carrier runs to the last departure; each branch simulates its ego's trip
            egos = pd.read_csv(a.egos or a.traffic / "tables" / "egos.csv")
            sim_s = float(egos.depart_s.max()) + 400.0 * len(egos)    # a trip: ~300-400 s to the exit
            n_egos = len(egos)
        else:
            sim_s = float(eco.sim_s.mean())
        print(f"ego counterfactuals: {cpu_per_sim_s * 1e3:.2f} CPU ms per simulated s ({src}), "
              f"{sim_s:.0f} simulated s for {n_egos} egos (carrier to the last departure + each trip)")
        rows.append({"class": "eco_egos", "jobs": 1, "measured": len(eco),
                     "cpu_s_per_job": cpu_per_sim_s * sim_s,
                     "wall_s_per_job_measured": eco.wall_s.mean() if len(eco) else float("nan"),
                     "cpu_s_total": cpu_per_sim_s * sim_s})
    ser = parts[0][parts[0]["class"].isin(SERIAL)]
    if tsim is not None:
        ser = measured(a.traffic)
        ser = ser[ser["class"].isin(SERIAL)]
    for _, r in ser.iterrows():
        rows.append({"class": r["class"], "jobs": 1, "measured": 1, "cpu_s_per_job": r.cpu_s,
                     "wall_s_per_job_measured": r.wall_s, "cpu_s_total": r.cpu_s})
    t = pd.DataFrame(rows)
    serial = t[t["class"].isin(SERIAL)].cpu_s_total.sum()
    parallel = t[~t["class"].isin(SERIAL)].cpu_s_total.sum()
    t["share_pct"] = 100 * t.cpu_s_total / t.cpu_s_total.sum()
    pd.set_option("display.width", 160)
    print(f"sweep {cfg['sweep']['name']} ({' '.join(a.overrides)}): {len(runs)} runs, {n_egos} egos; "
          f"measured in {', '.join(str(d) for d in a.measured)} (load now {os.getloadavg()[0]:.1f}; job start-up "
          f"{m.attrs['startup_cpu_s']:.2f} CPU s)")
    print(t.round(1).to_string(index=False))
    print(f"CPU total {t.cpu_s_total.sum() / 60:.1f} min; estimated wall at -j{a.jobs} on idle cores: "
          f"{(serial + parallel / a.jobs) / 60:.1f} min (serial traffic stage {serial / 60:.1f} min + "
          f"{parallel / 60:.1f} min / {a.jobs}); what dominates: "
          f"{t.sort_values('cpu_s_total').iloc[-1]['class']}")


if __name__ == "__main__":
    main()
