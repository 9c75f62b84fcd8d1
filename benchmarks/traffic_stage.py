"""Benchmark of the traffic stage on a config (default: the full 4 h Plymouth run).

    .venv/bin/python benchmarks/traffic_stage.py [hydra overrides ...] [--out DIR]

Prints the wall time of each step (network + demand, simulation, binning, egos, figures), the
output sizes, the per-bin stop behaviour at intersection 1 (paper Remark 3) and the spread of the
bin profiles (paper: bin 7 larger than bin 8).
"""
from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from iptm.config import load_config, validate_group
from iptm.forecast.binning import complete_trajectories, stop_stats, trips
from iptm.report.traffic_figures import binned_profiles_figure, corridor_map_figure
from iptm.traffic import stage
from iptm.traffic.network import NET_FILE


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("overrides", nargs="*")
    ap.add_argument("--out", default="results_bench/traffic")
    a = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    cfg = load_config(a.overrides)
    res = Path(a.out)
    tr = res / "traffic"
    times = {}
    tcfg, fcfg = validate_group("traffic", cfg["traffic"]), validate_group("forecast", cfg["forecast"])
    stops = validate_group("eco", cfg["eco"]).metrics
    t0 = time.perf_counter()
    stage.build(tcfg, tr / "network", tr / "signals.json")
    times["network+demand"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    summ = stage.simulate(tcfg, tr / "network", tr / "signals.json", tr / "trajectories.parquet",
                          tr / "sim_summary.json", sumo_log=tr / "sumo.log")
    times["simulation"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    arrivals, profiles = stage.binning(fcfg, tr / "trajectories.parquet", tr / "sim_summary.json",
                                       tr / "signals.json", res / "bins/arrivals.parquet",
                                       res / "bins/profiles.parquet", res / "bins/stops_intersection1.csv")
    times["binning"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    chosen = stage.egos(validate_group("ego", cfg["ego"]), fcfg, tcfg, tr / "trajectories.parquet",
                        tr / "sim_summary.json", res / "bins/arrivals.parquet", res / "ego",
                        validate_group("vehicle", cfg["vehicle"]), stop_speed_mps=stops.stop_speed_mps,
                        stop_release_mps=stops.stop_release_mps)
    times["egos"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    signals = json.loads((tr / "signals.json").read_text())
    binned_profiles_figure(profiles, res / "figures/binned_speed_profiles", signals=signals,
                           min_n=cfg["forecast"]["plot_min_n"])
    corridor_map_figure(tr / "network" / NET_FILE, signals, res / "figures/corridor_map")
    times["figures"] = time.perf_counter() - t0

    print("\n== traffic stage benchmark:", " ".join(a.overrides) or "(defaults)")
    for k, v in times.items():
        print(f"  {k:16s} {v:7.1f} s wall")
    print(f"  simulation: {summ['t_end_s']:.0f} s simulated, {summ['n_through_arrived']}/"
          f"{summ['n_through_demand']} through vehicles arrived, {summ['n_teleported_through']} teleported, "
          f"{summ['n_collisions']} collisions")
    for p in [tr / "trajectories.parquet", res / "bins/arrivals.parquet", res / "bins/profiles.parquet"]:
        print(f"  {p}: {p.stat().st_size / 1e6:.2f} MB")
    traj = complete_trajectories(pd.read_parquet(tr / "trajectories.parquet"), summ["incomplete_ids"])
    print(f"  trajectory rows: {len(traj)}")
    tm = trips(traj, 1.0)
    st = stop_stats(tm, arrivals, signals["intersections"][0]["pos_m"])
    print("\n  Remark 3, stops within 200 m before stop line 1 (v < 0.5 m/s):")
    print(st.round(2).to_string(index=False))
    fcfg = validate_group("forecast", cfg["forecast"])
    print("\n  profile spread (mean of v_std over samples with >= plot_min_n trips):")
    for b in range(1, fcfg.n_bins + 1):
        p = profiles[(profiles["bin"] == b) & (profiles["n"] >= fcfg.plot_min_n)]
        early, late = p[p["t_rel_s"] < 150], p[p["t_rel_s"] >= 150]
        print(f"  bin {b:2d}: n={int(p['n'].max()):4d}  std all {p['v_std_mps'].mean():.2f}  "
              f"t<150 s {early['v_std_mps'].mean():.2f}  t>=150 s {late['v_std_mps'].mean():.2f} m/s  "
              f"mean trip {np.mean([len(tm[v]) for v in arrivals.loc[arrivals['bin'] == b, 'veh_id']]):.0f} s")
    print("\n  egos:", chosen)


if __name__ == "__main__":
    main()
