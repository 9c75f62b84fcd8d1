"""Per-rule resources measured from Snakemake's benchmark files (``RES/benchmarks/**.tsv``).

    python -m iptm.pipeline.resources results            # table: rule, jobs, peak RSS, wall, CPU
    python -m iptm.pipeline.resources results --profile  # set-resources block for a cluster profile

A benchmark file belongs to the rule whose ``benchmark:`` wrote it; the rule is recovered from the
file name (``runs/<run_id>.tsv`` -> optimum_run, ``run_eco/bin7.tsv`` -> run_eco,
``eco_compare_run_glosa.tsv`` -> eco_compare_run, ...) by the patterns
below, which follow the rule files. The profile block requests ``headroom`` x the measured peak
memory plus ``overhead_mb`` (rounded up to 100 MB) and ``runtime_factor`` x the longest wall time
(whole minutes, at least ``min_runtime_min``): requests follow measurements, not guesses. The
overhead is Snakemake inside the job's SLURM allocation, which a benchmark file does not count
but a cluster that enforces memory (cgroups) does: the batch script runs one Snakemake process
and that one runs the job under srun in a second (each about 320 MB RSS, measured on the one-node
test cluster of tests/cluster/run_slurm.sh).
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import pandas as pd

# benchmark path (relative to RES/benchmarks, without .tsv) -> rule
PATTERNS: list[tuple[str, str]] = [
    (r"^runs/.+-(dp|ecms)$", "optimum_run"),
    (r"^runs/.+-(fatrop|ipopt)(warm|cold)$", "spread_run"),
    (r"^(run_(normal|eco)(_conditions)?)/.+$", r"\1"),   # a batch: every run of one trip
    (r"^catalyst_id/standin_.+$", "catalyst_standin_drive"),
    (r"^catalyst_id/identify$", "catalyst_identify"),
    (r"^catalyst_id/validate$", "catalyst_validate"),
    (r"^catalyst_id/figure$", "catalyst_figure"),
    (r"^eco_compare_run_.+$", "eco_compare_run"),
    (r"^optimum_refine/.+$", "optimum_refine"),
    (r"^trajectory_figure_bin\d+_.+$", "trajectory_figure"),
    (r"^(\w+)$", r"\1"),  # every other rule: benchmark named after the rule
]


def rule_of(rel: str) -> str:
    for pat, rule in PATTERNS:
        m = re.match(pat, rel)
        if m:
            return m.expand(rule)
    raise ValueError(f"benchmark {rel!r}: no rule pattern matches")


def collect(res: str | Path) -> pd.DataFrame:
    """One row per benchmark file: rule, job, wall s, peak RSS (MB), CPU s."""
    root = Path(res) / "benchmarks"
    rows = []
    for f in sorted(root.rglob("*.tsv")):
        rel = str(f.relative_to(root).with_suffix(""))
        b = pd.read_csv(f, sep="\t")
        rows.append({"rule": rule_of(rel), "job": rel, "wall_s": float(b["s"].max()),
                     "max_rss_mb": float(b["max_rss"].max()), "cpu_s": float(b["cpu_time"].max())})
    if not rows:
        raise FileNotFoundError(f"no benchmark files under {str(root)!r} (run the pipeline first)")
    return pd.DataFrame(rows)


def per_rule(df: pd.DataFrame) -> pd.DataFrame:
    g = df.groupby("rule")
    return pd.DataFrame({"jobs": g.size(), "max_rss_mb": g.max_rss_mb.max(), "wall_s_max": g.wall_s.max(),
                         "wall_s_total": g.wall_s.sum(), "cpu_s_total": g.cpu_s.sum()}).sort_values(
        "max_rss_mb", ascending=False)


def profile_block(table: pd.DataFrame, headroom: float = 1.5, runtime_factor: float = 3.0,
                  min_runtime_min: int = 5, overhead_mb: float = 700.0) -> str:
    lines = ["set-resources:"]
    for rule, r in table.sort_index().iterrows():
        mem = int(math.ceil((r.max_rss_mb * headroom + overhead_mb) / 100.0) * 100)
        rt = max(min_runtime_min, int(math.ceil(r.wall_s_max * runtime_factor / 60.0)))
        lines.append(f"  {rule}: {{mem_mb: {mem}, runtime: {rt}}}   # measured peak {r.max_rss_mb:.0f} MB, "
                     f"longest {r.wall_s_max:.0f} s")
    return "\n".join(lines) + "\n"


def requests_table(set_resources: dict[str, dict[str, int]]) -> str:
    """A profile's set-resources as a markdown table, the rules with equal requests on one row
    (longest runtime first): the README's per-rule requests, checked against the profile by
    tests/pipeline/test_resources.py."""
    by: dict[tuple[int, int], list[str]] = {}
    for rule, r in set_resources.items():
        by.setdefault((int(r["runtime"]), int(r["mem_mb"])), []).append(rule)
    lines = ["| runtime (min) | mem_mb | rules |", "|---|---|---|"]
    for (rt, mem), rules in sorted(by.items(), key=lambda kv: (-kv[0][0], -kv[0][1])):
        lines.append(f"| {rt} | {mem} | {', '.join(f'`{x}`' for x in sorted(rules))} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path)
    ap.add_argument("--profile", action="store_true", help="print a set-resources block")
    ap.add_argument("--headroom", type=float, default=1.5)
    ap.add_argument("--runtime-factor", type=float, default=3.0)
    ap.add_argument("--overhead-mb", type=float, default=700.0,
                    help="added to each memory request: the two Snakemake processes in a SLURM job (default 700)")
    a = ap.parse_args(argv)
    try:
        table = per_rule(collect(a.results))
    except (FileNotFoundError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if a.profile:
        print(profile_block(table, a.headroom, a.runtime_factor, overhead_mb=a.overhead_mb), end="")
    else:
        print(table.to_string(float_format=lambda x: f"{x:.1f}"))
        print(f"\npeak RSS of any job: {table.max_rss_mb.max():.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
