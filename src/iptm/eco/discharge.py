"""Queue discharge of the simulated corridor, measured: when does the n-th vehicle standing at
green onset cross the stop line? The queue model's ``sat_headway_s`` and ``startup_lost_s``
(``conf/eco``) are read off this: the crossing of the n-th is ``g + l_s + n h``.

    python -m iptm.eco.discharge RES/traffic [--until 3600]

runs the corridor built in ``RES/traffic/network`` (``signals.json`` beside it) without eco
vehicles for ``--until`` seconds and prints, per ego-direction approach lane, the median crossing
time after green onset by queue position, and the least-squares fit of ``l_s + n h`` over the
first ten positions.
"""
from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

log = logging.getLogger(__name__)


def measure(traffic_dir: Path | str, until_s: float) -> pd.DataFrame:
    """(signal, lane, rank, t_after_green_s) of every vehicle standing in a queue of an
    ego-direction approach at green onset, in a SUMO run of ``until_s`` seconds."""
    import libsumo as sim

    from iptm.eco.queue import SignalTiming
    from iptm.traffic.demand import ROUTES_FILE
    from iptm.traffic.network import NET_FILE

    d = Path(traffic_dir)
    signals = json.loads((d / "signals.json").read_text())
    sigs = [SignalTiming.from_record(r) for r in signals["intersections"]]
    route = signals["route_edges"]
    # the ego-route edge ending at signal k's stop line (iptm.traffic.network.approach_edge)
    bays = [f"ego_{k}_bay" if f"ego_{k}_bay" in route else f"ego_{k}" for k in range(len(sigs))]
    if sim.isLoaded():
        sim.close()
    sim.start(["sumo", "-n", str(d / "network" / NET_FILE), "-r", str(d / "network" / ROUTES_FILE),
               "--no-step-log", "true", "--no-warnings", "true", "--end", f"{until_s}",
               "--default.carfollowmodel", "IDM"])
    rows = []
    queues: dict[tuple[int, int], list[str | None]] = {}
    g_on: dict[int, float] = {}
    last = {k: s.state(0.0) for k, s in enumerate(sigs)}
    try:
        while sim.simulation.getTime() < until_s:
            sim.simulationStep()
            t = sim.simulation.getTime()
            for k, (s, bay) in enumerate(zip(sigs, bays)):
                st = s.state(t - 1.0)            # the state in force over [t - 1, t)
                if st == "g" and last[k] == "r":
                    g_on[k] = t - 1.0
                    for li in range(sim.edge.getLaneNumber(bay)):
                        lane = f"{bay}_{li}"
                        vs = [v for v in sim.lane.getLastStepVehicleIDs(lane) if sim.vehicle.getSpeed(v) < 0.1]
                        vs.sort(key=lambda v: -sim.vehicle.getLanePosition(v))
                        queues[(k, li)] = list(vs)
                last[k] = st
            for (k, li), vs in queues.items():
                for n, v in enumerate(vs):
                    if v is None:
                        continue
                    if v not in sim.vehicle.getIDList() or sim.vehicle.getRoadID(v) != bays[k]:
                        rows.append((sigs[k].name, li, n + 1, t - g_on[k]))
                        vs[n] = None
    finally:
        sim.close()
    return pd.DataFrame(rows, columns=["signal", "lane", "rank", "t_after_green_s"])


def fit(df: pd.DataFrame, max_rank: int = 10) -> tuple[float, float]:
    """Least-squares (l_s, h) of ``t = l_s + rank h`` over ranks 1..max_rank."""
    m = df["rank"] <= max_rank
    a = np.c_[np.ones(int(m.sum())), df.loc[m, "rank"].to_numpy(float)]
    ls, h = np.linalg.lstsq(a, df.loc[m, "t_after_green_s"].to_numpy(float), rcond=None)[0]
    return float(ls), float(h)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("traffic_dir", help="RES/traffic (network/ and signals.json)")
    ap.add_argument("--until", type=float, default=3600.0, help="simulated seconds (default 3600)")
    a = ap.parse_args(argv)
    df = measure(a.traffic_dir, a.until)
    med = df.groupby(["signal", "lane", "rank"])["t_after_green_s"].median().unstack("rank")
    print(med.iloc[:, :10].to_string())
    ls, h = fit(df)
    later = df[df["rank"] >= 2]
    ls2, h2 = fit(later)
    print(f"fit ranks 1-10: l_s = {ls:.2f} s, h = {h:.2f} s; ranks 2-10: l_s = {ls2:.2f} s, h = {h2:.2f} s "
          f"({len(df)} crossings)")


if __name__ == "__main__":
    main()
