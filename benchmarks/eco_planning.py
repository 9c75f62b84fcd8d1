"""Eco-driving benchmark: planner solve times and the wall-time cost of planning in SUMO.

    .venv/bin/python benchmarks/eco_planning.py                 # planner + small corridor
    .venv/bin/python benchmarks/eco_planning.py --results results   # + the full pipeline's runs

(1) Planner: random approach states on a synthetic three-signal corridor (queue ahead, windows
    from :func:`iptm.eco.queue.intersection_windows`); per plan: windows + QP solve, ms.
(2) SUMO: the small corridor (conf/traffic/small.yaml) without any hook and with the eco hook;
    the ratio of wall times is what planning adds (issue 4 target: < 2x on the 4 h run).
(3) With --results: the same ratio from the full 4 h comparison runs of the pipeline
    (RES/eco/compare/{normal,eco}/summary.json; the normal run carries the queue-logging hook
    only) and the traffic stage's own run (RES/traffic/sim_summary.json, no hook at all).
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from iptm.config import load_config, validate_group
from iptm.eco.planner import SpeedPlanner
from iptm.eco.queue import SignalTiming, Snapshot, intersection_windows


def bench_planner(eco, n: int = 300, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    qp = eco.queue
    pl = SpeedPlanner(eco.planner)
    sigs = [SignalTiming("A", 600.0, 100.0, 0.0, 40.0, 56.0, 4.0),
            SignalTiming("B", 1500.0, 100.0, 57.0, 40.0, 56.0, 4.0),
            SignalTiming("C", 1725.0, 100.0, 71.0, 40.0, 56.0, 4.0)]
    times, stops, solves, solve_ms = [], 0, [], []
    for _ in range(n):
        t0 = float(rng.uniform(0, 100))
        x0 = float(rng.uniform(0, 550))
        v0 = float(rng.uniform(5, 17))
        nq = int(rng.integers(0, 8))
        pos = 600.0 - 3.75 - 7.5 * np.arange(nq)
        snap = Snapshot.build(t0, [f"q{i}" for i in range(nq)], pos, np.zeros(nq), np.zeros(nq))
        w0 = time.perf_counter()
        wins = intersection_windows(sigs, snap, x0, 0, t0 + eco.planner.horizon_s, qp,
                                    eco.window.close_at, eco.window.start_margin_s,
                                    eco.window.end_margin_s, 17.9, max_intersections=3)
        w1 = time.perf_counter()
        plan = pl.plan(t0, x0, v0, wins, 17.9)
        w2 = time.perf_counter()
        times.append(1e3 * (w2 - w0))
        solve_ms.append(1e3 * (w2 - w1) / plan.n_solves)
        solves.append(plan.n_solves)
        stops += plan.stops
    a = np.asarray(times)
    return {"n": n, "solver": eco.planner.solver, "ms_median": float(np.median(a)),
            "ms_p95": float(np.percentile(a, 95)), "ms_max": float(a.max()), "stop_plans": stops,
            "solves_per_plan_mean": float(np.mean(solves)), "ms_per_qp_solve_median": float(np.median(solve_ms))}


def bench_sumo_small() -> dict:
    from iptm.eco.experiments import run_mode
    from iptm.traffic.simulate import run_simulation
    from iptm.traffic.stage import build

    cfg = load_config(["traffic=small"])
    tc = validate_group("traffic", cfg["traffic"])
    eco = validate_group("eco", cfg["eco"])
    with tempfile.TemporaryDirectory() as d:
        signals = build(tc, Path(d) / "net", Path(d) / "signals.json")
        w = time.perf_counter()
        run_simulation(tc, Path(d) / "net", signals)
        wall_plain = time.perf_counter() - w
        w = time.perf_counter()
        r = run_mode(tc, Path(d) / "net", signals, eco, "eco")
        wall_eco = time.perf_counter() - w
    return {"wall_no_hook_s": wall_plain, "wall_eco_s": wall_eco, "ratio": wall_eco / wall_plain,
            **{k: r.summary[k] for k in r.summary if k.startswith("eco_")}}


def from_results(res: Path) -> dict:
    out = {}
    for name, p in (("traffic_no_hook", res / "traffic" / "sim_summary.json"),
                    ("compare_normal", res / "eco" / "compare" / "normal" / "summary.json"),
                    ("compare_glosa", res / "eco" / "compare" / "glosa" / "summary.json"),
                    ("compare_eco", res / "eco" / "compare" / "eco" / "summary.json")):
        if p.exists():
            s = json.loads(p.read_text())
            out[name] = {k: s.get(k) for k in ("wall_s", "eco_n_plans", "eco_n_plans_kept",
                                                "eco_plan_wall_s", "eco_hook_wall_s", "t_end_s")}
    if "traffic_no_hook" in out and "compare_eco" in out:
        out["ratio_eco_vs_no_hook"] = out["compare_eco"]["wall_s"] / out["traffic_no_hook"]["wall_s"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", type=Path, default=None)
    ap.add_argument("--skip-sumo", action="store_true")
    args = ap.parse_args()
    eco = validate_group("eco", load_config()["eco"])
    print("planner:", json.dumps(bench_planner(eco), indent=1))
    if not args.skip_sumo:
        print("small corridor:", json.dumps(bench_sumo_small(), indent=1))
    if args.results is not None:
        print("pipeline runs:", json.dumps(from_results(args.results), indent=1))


if __name__ == "__main__":
    main()
