"""Snakemake's own cost per job, by job scheduler: a synthetic workflow shaped like a sweep.

    nice -n 10 .venv/bin/python benchmarks/snakemake_scheduler.py [--egos 50] [--job-s 1.0] \\
        [--jobs 2] [--schedulers ilp greedy] [--timespans default 1000/60s]

The workflow (written to a temporary folder) has the shape of ``sweep=bins_all``: one traffic job,
one job per ego (the counterfactual), then per ego ``--per-ego`` jobs (its closed-loop, DP and
A-ECMS runs, each with ``--inputs`` code files as inputs and a params function, as the real run
rule) and a final table over all of them; every job sleeps ``--job-s`` seconds and uses no CPU, so
the wall time above the ideal (the jobs' sleep packed onto ``--jobs`` slots) is Snakemake's:
scheduling, DAG updates, spawning the job. While jobs wait for a free slot Snakemake re-runs its
job selection every ``--max-jobs-per-timespan`` timespan (default 1 s), refreshing the sizes of
every ready job's inputs and re-evaluating their params: ``--timespans`` compares settings.
Printed per scheduler: wall, ideal, overhead per job,
the CPU time of the Snakemake process itself (``getrusage`` of a wrapper) and of its children (the
jobs' shells, and with ``ilp`` the CBC solver PuLP runs as a subprocess for every selection). The
scheduler is chosen with ``--scheduler`` (Snakemake's default is ``ilp``).

Timing figures depend on the machine's load: the load average is printed with them.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SNAKEFILE = """
EGOS = list(range({egos}))
PER = list(range({per_ego}))
CODE = [f"code/m{{i}}.py" for i in range({inputs})]   # a run's code inputs (the real runs have ~40)

def slices(wc):           # a params function, evaluated for every ready job at every selection
    return {{"k": int(wc.k), "config": {{f"key{{i}}": i for i in range(50)}}}}

rule all:
    input: "table.txt"

rule code:
    output: CODE
    shell: "for f in {{output}}; do echo > $f; done"

rule traffic:
    input: CODE
    output: "traffic.txt"
    shell: "sleep {job_s}; echo > {{output}}"

rule ego:
    input: "traffic.txt"
    output: "ego/{{e}}.txt"
    shell: "sleep {job_s}; echo > {{output}}"

rule run:
    input: "ego/{{e}}.txt", CODE
    output: "runs/{{e}}_{{k}}.txt"
    params: cfg=slices
    shell: "sleep {job_s}; echo > {{output}}"

rule table:
    input: expand("runs/{{e}}_{{k}}.txt", e=EGOS, k=PER)
    output: "table.txt"
    shell: "sleep {job_s}; echo > {{output}}"
"""

_WRAP = r"""
import atexit, json, resource, sys
out = sys.argv.pop(1)
def _dump():
    r = resource.getrusage(resource.RUSAGE_SELF)
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    json.dump({"cpu_s": r.ru_utime + r.ru_stime, "children_cpu_s": c.ru_utime + c.ru_stime}, open(out, "w"))
atexit.register(_dump)
from snakemake.cli import main
sys.argv[0] = "snakemake"
sys.exit(main())
"""


def run(workdir: Path, scheduler: str, jobs: int, timespan: str | None) -> dict:
    usage = workdir / f"usage_{scheduler}.json"
    t0 = time.time()
    load0 = os.getloadavg()[0]
    extra = ["--max-jobs-per-timespan", timespan] if timespan else []
    proc = subprocess.run([sys.executable, "-c", _WRAP, str(usage), "-j", str(jobs), "--scheduler", scheduler,
                           *extra, "--quiet", "all"], cwd=workdir, capture_output=True, text=True)
    wall = time.time() - t0
    if proc.returncode != 0:
        raise SystemExit(f"snakemake ({scheduler}) failed:\n{proc.stderr[-3000:]}")
    u = json.loads(usage.read_text())
    return {"scheduler": scheduler, "wall_s": wall, "smk_cpu_s": u["cpu_s"], "children_cpu_s": u["children_cpu_s"],
            "load": (load0 + os.getloadavg()[0]) / 2}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--egos", type=int, default=50)
    ap.add_argument("--per-ego", type=int, default=14, help="jobs per ego (bins_all: 10 runs + 2 DP + 2 ECMS)")
    ap.add_argument("--job-s", type=float, default=1.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--schedulers", nargs="+", default=["ilp", "greedy"])
    ap.add_argument("--inputs", type=int, default=40, help="code input files of every run job")
    ap.add_argument("--timespans", nargs="+", default=["default"],
                    help="--max-jobs-per-timespan values to try (default: Snakemake's 100/1s)")
    a = ap.parse_args(argv)
    n = 3 + a.egos * (1 + a.per_ego)
    ideal = a.job_s * (2 + a.egos / a.jobs + a.egos * a.per_ego / a.jobs)
    print(f"{n} jobs of {a.job_s:g} s at -j{a.jobs}: ideal wall {ideal:.0f} s")
    for sched, span in ((s_, t_) for s_ in a.schedulers for t_ in a.timespans):
        with tempfile.TemporaryDirectory(prefix="smk_sched_") as d:
            wd = Path(d)
            (wd / "Snakefile").write_text(SNAKEFILE.format(egos=a.egos, per_ego=a.per_ego, job_s=a.job_s,
                                                           inputs=a.inputs))
            r = run(wd, sched, a.jobs, None if span == "default" else span)
        over = (r["wall_s"] - ideal) * a.jobs / n
        print(f"{sched:>7} {span:>8}: wall {r['wall_s']:.0f} s, overhead {over:.2f} s per job-slot, "
              f"Snakemake's own CPU "
              f"{r['smk_cpu_s']:.0f} s ({r['smk_cpu_s'] / n:.2f} s per job, {100 * r['smk_cpu_s'] / r['wall_s']:.0f} % "
              f"of a core), its children's (the jobs' shells; the ILP solver, CBC, runs as a child too) "
              f"{r['children_cpu_s']:.0f} s; load {r['load']:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
