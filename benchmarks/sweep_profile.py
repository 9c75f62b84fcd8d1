"""Where a pipeline run's wall time goes: Snakemake's own CPU, and each rule's jobs.

    nice -n 10 .venv/bin/python benchmarks/sweep_profile.py --out prof.json -- \\
        -j2 all --config results_dir=results_prof 'overrides=["traffic=small","sweep=bins_all","sweep.bins=[7,8]"]'
    .venv/bin/python benchmarks/sweep_profile.py --report prof.json      # print a saved profile again

Everything after ``--`` is passed to Snakemake, which runs in a child process that records its
own resource usage (``getrusage(RUSAGE_SELF)``: the scheduler, DAG updates, job bookkeeping; the
jobs are its children and are not in it). After the run, the jobs of *this* invocation (benchmark
TSVs written since it started, under the results folder named by ``results_dir``) are summed per
rule: jobs, wall time (Snakemake's benchmark ``s``), CPU (``cpu_time``; for closed-loop and
optimum runs the run's own ``cpu_s`` from summary.json, which Snakemake's sampler undercounts for
jobs longer than 15 s), and the busy share of the job slots. ``idle`` = slots x wall - summed job
wall: the time the slots held no job (dependencies, Snakemake between jobs, the start and the end).

Timing figures depend on the machine's load: the load average is printed with them.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from iptm.pipeline.resources import rule_of

# runs Snakemake's CLI and writes its own rusage (not its children's) to the file in argv[1]
_WRAP = r"""
import atexit, json, resource, sys, time
out = sys.argv.pop(1)
t0 = time.time()
def _dump():
    r = resource.getrusage(resource.RUSAGE_SELF)
    with open(out, "w") as f:
        json.dump({"user_s": r.ru_utime, "sys_s": r.ru_stime, "max_rss_mb": r.ru_maxrss / 1024,
                   "wall_s": time.time() - t0}, f)
atexit.register(_dump)
from snakemake.cli import main
sys.argv[0] = "snakemake"
sys.exit(main())
"""


def _results_dir(args: list[str]) -> str:
    for a in args:
        m = re.match(r"^results_dir=(.+)$", a)
        if m:
            return m.group(1)
    return "results"


def _slots(args: list[str]) -> int:
    for i, a in enumerate(args):
        m = re.match(r"^-j(\d+)$|^--jobs=(\d+)$|^--cores=(\d+)$", a)
        if m:
            return int(next(g for g in m.groups() if g))
        if a in ("-j", "--jobs", "--cores", "-c") and i + 1 < len(args) and args[i + 1].isdigit():
            return int(args[i + 1])
    return 1


def job_class(rule: str, job: str) -> str:
    """The rule, with closed-loop runs split by controller and optimum runs into DP and ECMS."""
    if rule in ("run", "optimum_run"):
        m = re.search(r"-(rule|mpc|dp|ecms)\b", job)
        return f"{rule}:{m.group(1)}" if m else rule
    return rule


def jobs_since(res: Path, t0: float) -> pd.DataFrame:
    """One row per benchmark TSV written after ``t0``: job (its path under benchmarks/), wall s, CPU s."""
    root = res / "benchmarks"
    rows = []
    for f in sorted(root.rglob("*.tsv")) if root.is_dir() else []:
        if f.stat().st_mtime < t0:
            continue
        rel = str(f.relative_to(root).with_suffix(""))
        b = pd.read_csv(f, sep="\t").iloc[-1]
        cpu = float(b["cpu_time"])
        summary = res / "runs" / Path(rel).name / "summary.json"
        if rel.startswith("runs/") and summary.is_file():
            own = json.loads(summary.read_text()).get("cpu_s")
            cpu = max(cpu, float(own)) if own is not None else cpu
        rows.append({"job": rel, "wall_s": float(b["s"]), "cpu_s": cpu})
    return pd.DataFrame(rows, columns=["job", "wall_s", "cpu_s"])


def report(p: dict) -> str:
    jobs = pd.DataFrame(p["jobs"], columns=["job", "wall_s", "cpu_s"])
    jobs["rule"] = [job_class(rule_of(j), j) for j in jobs["job"]]
    wall, slots = p["wall_s"], p["slots"]
    smk_cpu = p["snakemake"]["user_s"] + p["snakemake"]["sys_s"]
    lines = [f"snakemake {' '.join(p['args'])}",
             f"wall {wall / 60:.1f} min at {slots} job slot(s); load average at the start {p['load_start']:.1f}, "
             f"at the end {p['load_end']:.1f} (1-min)",
             f"Snakemake's own process: {smk_cpu / 60:.1f} CPU min = {100 * smk_cpu / wall:.0f} % of one core "
             f"over the run (max RSS {p['snakemake']['max_rss_mb']:.0f} MB)"]
    if len(jobs):
        g = jobs.groupby("rule")
        t = pd.DataFrame({"jobs": g.size(), "wall_s_sum": g.wall_s.sum(), "wall_s_mean": g.wall_s.mean(),
                          "cpu_s_sum": g.cpu_s.sum()}).sort_values("wall_s_sum", ascending=False)
        t["share_of_slots_pct"] = 100 * t.wall_s_sum / (slots * wall)
        busy = float(jobs.wall_s.sum())
        lines.append(t.round(1).to_string())
        lines.append(f"{len(jobs)} jobs: summed job wall {busy / 60:.1f} min, CPU {jobs.cpu_s.sum() / 60:.1f} min; "
                     f"slots idle {max(0.0, slots * wall - busy) / 60:.1f} min "
                     f"({100 * max(0.0, 1 - busy / (slots * wall)):.0f} % of {slots} x wall)")
    else:
        lines.append("no job benchmark written during the run")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="save the profile as JSON")
    ap.add_argument("--report", type=Path, help="print a saved profile and exit")
    ap.add_argument("snakemake_args", nargs=argparse.REMAINDER)
    a = ap.parse_args(argv)
    if a.report is not None:
        print(report(json.loads(a.report.read_text())))
        return 0
    args = [x for x in a.snakemake_args if x != "--"]
    if not args:
        ap.error("give the Snakemake arguments after --")
    usage = Path(f".sweep_profile_{os.getpid()}.json")
    t0 = time.time()
    load0 = os.getloadavg()[0]
    rc = subprocess.run([sys.executable, "-c", _WRAP, str(usage), *args]).returncode
    wall = time.time() - t0
    smk = json.loads(usage.read_text()) if usage.is_file() else {"user_s": float("nan"), "sys_s": float("nan"),
                                                                  "max_rss_mb": float("nan")}
    usage.unlink(missing_ok=True)
    res = Path(_results_dir(args))
    p = {"args": args, "returncode": rc, "wall_s": wall, "slots": _slots(args), "load_start": load0,
         "load_end": os.getloadavg()[0], "snakemake": smk,
         "jobs": jobs_since(res, t0 - 1.0).to_dict(orient="records")}
    if a.out is not None:
        a.out.write_text(json.dumps(p, indent=1))
    print(report(p))
    return rc


if __name__ == "__main__":
    raise SystemExit(main())
