"""Does a SUMO run resumed from a saved state continue as the uninterrupted run does?

    nice -n 10 .venv/bin/python benchmarks/sumo_state_fork.py --results results_small 600 1400

The evidence for forking the ego counterfactuals from the base run (docs/sweeps.md): the corridor
of a results folder (``traffic/network``), normal driving (no eco hook), run A from 0 to T1 saving
SUMO's state with its random-number generators at T0 (``--save-state.rng``,
``--save-state.precision 17``), run B loaded from that state at T0 to T1; every vehicle's lane,
lane position and speed at every step after T0 compared. Prints how many samples differ and by
how much. Read-only but for the state file in a temporary folder.
"""
from __future__ import annotations

import argparse
import collections
import tempfile
import time
from pathlib import Path

from iptm.config import load_config
from iptm.eco.stage import _models
from iptm.traffic.simulate import _sumo_args


def _record(sim, t_from: float, t_to: float, save_at: float | None = None, state: Path | None = None) -> dict:
    out = {}
    while True:
        t = sim.simulation.getTime()
        if save_at is not None and abs(t - save_at) < 1e-9:
            sim.simulation.saveState(str(state))
        if t >= t_to - 1e-9:
            return out
        sim.simulationStep()
        t = sim.simulation.getTime()
        if t > t_from:
            for v in sim.vehicle.getIDList():
                out[(t, v)] = (sim.vehicle.getLaneID(v), sim.vehicle.getLanePosition(v), sim.vehicle.getSpeed(v))


def main(argv: list[str] | None = None) -> int:
    import libsumo as sim

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", type=Path, required=True)
    ap.add_argument("--traffic", default="traffic=small")
    ap.add_argument("t0", type=float)
    ap.add_argument("t1", type=float)
    a = ap.parse_args(argv)
    cfg = load_config([a.traffic] if a.traffic else [])
    tcfg, _ = _models(cfg["traffic"], cfg["eco"])
    args = _sumo_args(tcfg, a.results / "traffic" / "network", None) + ["--save-state.rng",
                                                                         "--save-state.precision", "17"]
    with tempfile.TemporaryDirectory() as d:
        state = Path(d) / "state.xml.gz"
        c = time.process_time()
        sim.start(args)
        ra = _record(sim, a.t0, a.t1, a.t0, state)
        sim.close()
        print(f"run A 0 -> {a.t1:g} s: CPU {time.process_time() - c:.1f} s")
        b_args = list(args)
        b_args[b_args.index("--begin") + 1] = f"{a.t0:g}"
        c = time.process_time()
        sim.start(b_args + ["--load-state", str(state)])
        rb = _record(sim, a.t0, a.t1)
        sim.close()
        print(f"run B {a.t0:g} -> {a.t1:g} s from A's state: CPU {time.process_time() - c:.1f} s")
    diff = sorted(k for k in set(ra) | set(rb) if ra.get(k) != rb.get(k))
    print(f"{len(ra)} vehicle samples after {a.t0:g} s; {len(diff)} differ")
    if diff:
        both = [k for k in diff if k in ra and k in rb]
        lane = sum(ra[k][0] != rb[k][0] for k in both)
        dpos = max((abs(ra[k][1] - rb[k][1]) for k in both), default=0.0)
        dv = max((abs(ra[k][2] - rb[k][2]) for k in both), default=0.0)
        times = collections.Counter(k[0] for k in diff)
        print(f"  only in one run: {len(diff) - len(both)}; other lane: {lane}; max |position| difference "
              f"{dpos:.3g} m, max |speed| difference {dv:.3g} m/s; at t = {min(times):g}..{max(times):g} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
