"""DP optimum: grid convergence, time and memory on one paper trip (prints a table; not a test).

    .venv/bin/python benchmarks/dp_optimum.py                      # bin7 normal, refine 0.5 .. 1.41
    .venv/bin/python benchmarks/dp_optimum.py --trip results/ego/bin8/trip_eco.parquet --refine 1 2

Each refinement runs in its own process (so the peak RSS is that refinement's): the DP's
backward pass at ``dp.refine = r`` (every spacing of conf/dp divided by r), then its policy on
the plant. Columns: grid sizes (SOC x T_cl x T_cat, most controls of a step), V_0 (the grid's
estimate of the objective: fuel + penalties), the policy's value (the same objective of the
trajectory the policy drives on the plant) and the gap V_0 - policy (the value function's own
interpolation error), the optimum fuel (raw and SOC-corrected), its change against the previous
refinement, wall and CPU seconds of the DP solve, peak RSS, the load average.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time


def one(trip: str, refine: float, overrides: list[str]) -> dict:
    import pandas as pd

    from iptm.config import load_config, validate_group
    from iptm.optimum.dp import DPPolicy, DPProblem
    from iptm.sim import PlantSetup
    from iptm.sim.plant import simulate

    cfg = load_config([f"dp.refine={refine}", *overrides])
    s = PlantSetup.from_config(cfg)
    v = pd.read_parquet(trip)["v_mps"].to_numpy(float)
    t0, c0 = time.perf_counter(), time.process_time()
    pb = DPProblem(s.vehicle, s.conditions, s.constraints, s.plant, validate_group("dp", cfg["dp"]), v)
    sol = pb.solve()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    r = simulate(s.vehicle, v, s.conditions, s.constraints, DPPolicy(pb, sol), s.plant).summary
    return {"refine": refine, "grid": "x".join(str(len(g)) for g in pb.grids),
            "controls": sol.stats["dp_controls_max"], "value0_g": sol.value0_g,
            "policy_g": sol.stats["dp_policy_value_g"], "fuel_g": r["fuel_g"],
            "fuel_corr_g": r["fuel_corr_g"], "soc_end": r["soc_end"], "violations": len(r["violations"]),
            "solve_wall_s": wall, "solve_cpu_s": cpu,
            "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "load1": os.getloadavg()[0]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trip", default="results/ego/bin7/trip_normal.parquet")
    ap.add_argument("--refine", type=float, nargs="+", default=[0.5, 0.71, 1.0, 1.41])
    ap.add_argument("--one", type=float, help=argparse.SUPPRESS)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. dp.soc_step=0.001")
    a = ap.parse_args()
    if a.one is not None:
        print(json.dumps(one(a.trip, a.one, a.overrides)))
        return
    print(f"DP grid convergence on {a.trip} (overrides: {a.overrides or 'none'})")
    hdr = (f"{'refine':>6} {'grid SxCxT':>12} {'ctrl':>4} {'V0 g':>8} {'policy g':>8} {'V0-pol':>7} "
           f"{'fuel g':>8} {'corr g':>8} "
           f"{'d fuel %':>8} {'d corr %':>8} {'SOC_end':>7} {'viol':>4} {'wall s':>7} {'cpu s':>7} "
           f"{'RSS MiB':>7} {'load':>5}")
    print(hdr)
    prev = None
    for r in a.refine:
        out = subprocess.run([sys.executable, __file__, "--trip", a.trip, "--one", str(r), *a.overrides],
                             capture_output=True, text=True, check=True)
        row = json.loads(out.stdout.strip().splitlines()[-1])
        df = (100 * (row["fuel_g"] / prev["fuel_g"] - 1)) if prev else float("nan")
        dc = (100 * (row["fuel_corr_g"] / prev["fuel_corr_g"] - 1)) if prev else float("nan")
        print(f"{row['refine']:>6.2f} {row['grid']:>12} {row['controls']:>4d} {row['value0_g']:>8.2f} "
              f"{row['policy_g']:>8.2f} {row['value0_g'] - row['policy_g']:>7.2f} "
              f"{row['fuel_g']:>8.2f} {row['fuel_corr_g']:>8.2f} {df:>8.2f} {dc:>8.2f} {row['soc_end']:>7.4f} "
              f"{row['violations']:>4d} {row['solve_wall_s']:>7.1f} {row['solve_cpu_s']:>7.1f} "
              f"{row['peak_rss_mib']:>7.0f} {row['load1']:>5.1f}", flush=True)
        prev = row


if __name__ == "__main__":
    main()
