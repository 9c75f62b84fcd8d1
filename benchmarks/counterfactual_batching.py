"""Is one ego counterfactual run carrying several egos the same as one run per ego?

    nice -n 10 .venv/bin/python benchmarks/counterfactual_batching.py --results results_small \\
        [--traffic traffic=small] 200 1250      # departure times (s): the ego-route vehicles nearest

On a results folder with the traffic stage done (``traffic/network``, ``signals.json``,
``trajectories.parquet``), for the ego-route through vehicles departing nearest the given times:
each one's eco counterfactual alone (``iptm.eco.experiments.run_mode``, the run ``eco_ego`` does,
stopped when the ego leaves), then one run with all of them switched. Prints each run's CPU and
end time and, per ego, whether its eco trip in the shared run is bitwise the one of its own run
(else the trip durations and the RMS speed difference). Read-only: nothing is written.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from iptm.config import load_config
from iptm.eco.experiments import ego_trip, run_mode
from iptm.eco.stage import _models


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", type=Path, required=True)
    ap.add_argument("--traffic", default="traffic=small", help="the Hydra override of the results' traffic config")
    ap.add_argument("departures", nargs="+", type=float)
    a = ap.parse_args(argv)
    cfg = load_config([a.traffic] if a.traffic else [])
    tcfg, ecfg = _models(cfg["traffic"], cfg["eco"])
    signals = json.loads((a.results / "traffic" / "signals.json").read_text())
    net = a.results / "traffic" / "network"
    dep = pd.read_parquet(a.results / "traffic" / "trajectories.parquet").groupby("veh_id")["depart_s"].first()
    ids = list(dict.fromkeys(str((dep - t).abs().idxmin()) for t in a.departures))
    control = "switched" if ecfg.control.background == "normal" else "all"

    def run(sw):
        c0, w0 = time.process_time(), time.time()
        r = run_mode(tcfg, net, signals, ecfg, "eco", switch_to_eco=sw, record_ids=sw, control=control,
                     stop_after=sw)
        return r, time.process_time() - c0, time.time() - w0

    print(f"egos {[(i, float(dep[i])) for i in ids]} (load {os.getloadavg()[0]:.1f})")
    solo = {}
    for i in ids:
        r, c, w = run([i])
        solo[i] = ego_trip(r.trajectories, i)
        print(f"alone   {i}: CPU {c:.1f} s, wall {w:.1f} s, run ends at {r.summary.get('t_end_s')} s")
    r, c, w = run(ids)
    print(f"shared  {', '.join(ids)}: CPU {c:.1f} s, wall {w:.1f} s, run ends at {r.summary.get('t_end_s')} s")
    cols = ["t_s", "pos_m", "v_mps"]
    for i in ids:
        b, s = ego_trip(r.trajectories, i), solo[i]
        if len(b) == len(s) and np.array_equal(b[cols].to_numpy(), s[cols].to_numpy()):
            print(f"{i}: bitwise equal")
            continue
        n = min(len(b), len(s))
        rms = float(np.sqrt(np.mean((b.v_mps.to_numpy()[:n] - s.v_mps.to_numpy()[:n]) ** 2)))
        print(f"{i}: differs: trip {len(s) - 1} s alone, {len(b) - 1} s shared; speed RMS difference {rms:.3f} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
