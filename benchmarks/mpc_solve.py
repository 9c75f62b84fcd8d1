"""Benchmark of the MPC (issue 5 targets: median <= 10 ms, max <= 100 ms per iteration on 2 cores).

Runs the closed loop on a standard cycle (default: the whole UDDS) for each solver x H_r given,
with the rule-based baseline on the same trace, and prints per-iteration solve time (median, p95,
max), iterations, fallbacks, wall time per run and the SOC-corrected fuel saving vs the baseline.
The "estimated" preview uses a 30 s moving average of the trace as the stand-in bin forecast.

    .venv/bin/python benchmarks/mpc_solve.py --solvers fatrop ipopt --h-r 5 20 [--seconds 1369]
"""
from __future__ import annotations

import argparse
import logging
import os

from iptm.config import load_config
from iptm.forecast.preview import smoothed_forecast
from iptm.sim.cycles import load_cycle
from iptm.sim.run import RunSpec, execute_run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", nargs="+", default=["fatrop", "ipopt"], choices=["fatrop", "ipopt"])
    ap.add_argument("--h-r", nargs="+", type=int, default=[5, 20])
    ap.add_argument("--cycle", default="udds")
    ap.add_argument("--seconds", type=int, default=0, help="first N s of the cycle (0: all)")
    ap.add_argument("--preview", default="exact", choices=["exact", "estimated"])
    ap.add_argument("--override", nargs="*", default=[], help="Hydra overrides")
    a = ap.parse_args()
    print(f"load average at start: {os.getloadavg()} on {os.cpu_count()} CPUs (solve_ms is wall time)")
    logging.basicConfig(level=logging.WARNING)
    trace = load_cycle(a.cycle)
    if a.seconds:
        trace = trace.iloc[:a.seconds + 1].reset_index(drop=True)
    fc = smoothed_forecast(trace, 30)
    rule = execute_run(RunSpec(a.cycle, "normal", "rule"), load_config(a.override), trace)
    f0 = rule.summary["fuel_corr_g"]
    print(f"{a.cycle} ({len(trace) - 1} s), rule-based: fuel {rule.summary['fuel_g']:.1f} g, "
          f"corrected {f0:.1f} g, SOC_end {rule.summary['soc_end']:.4f}, "
          f"engine-on {rule.summary['engine_on_ratio']:.2f}, wall {rule.summary['wall_s']:.1f} s")
    for solver in a.solvers:
        for h in a.h_r:
            cfg = load_config([f"mpc.solver={solver}", *a.override])
            r = execute_run(RunSpec(a.cycle, "normal", "mpc", a.preview, h), cfg, trace, forecast=fc)
            s = r.summary
            print(f"{solver:6s} H_r={h:2d} {a.preview}: solve ms median {s['solve_ms_median']:.1f} "
                  f"p95 {s['solve_ms_p95']:.1f} max {s['solve_ms_max']:.1f} (CPU: median "
                  f"{s['solve_cpu_ms_median']:.1f} p95 {s['solve_cpu_ms_p95']:.1f} max "
                  f"{s['solve_cpu_ms_max']:.1f}); iterations median "
                  f"{s['solver_iterations_median']:.0f} max {s['solver_iterations_max']:.0f}; fallbacks "
                  f"{s['fallbacks']} infeasible {s['infeasible_solves']}; build {s['nlp_build_s']:.1f} s; "
                  f"wall {s['wall_s']:.1f} s; fuel {s['fuel_g']:.1f} g corrected {s['fuel_corr_g']:.1f} g "
                  f"(saving {100 * (1 - s['fuel_corr_g'] / f0):+.2f} %), SOC_end {s['soc_end']:.4f}, "
                  f"engine-on {s['engine_on_ratio']:.2f}, violations "
                  f"{[(v['constraint'], round(v['magnitude'], 4)) for v in s['violations']]}", flush=True)


if __name__ == "__main__":
    main()
