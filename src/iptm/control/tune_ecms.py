"""Choose the A-ECMS feedback gains on standard cycles only (never on the corridor trips).

    .venv/bin/python -m iptm.control.tune_ecms [--grid kp=3,10,30 ki_per_s=0,0.01,0.03] [overrides]

For each point of a grid over conf/ecms keys (default: the SOC feedback gains kp x ki_per_s): the
A-ECMS on UDDS and HWFET, at -7 C with heating (conf/conditions
paper_winter) and at 24 C without, from the paper's initial state; prints every combination's
SOC-corrected fuel and SOC error per run, and chooses the least total SOC-corrected fuel among the
points that are charge sustaining on every run by the baseline tuner's criteria
(conf/tune_baseline.yaml, ``iptm.control.tune_baseline``): |SOC / SOC_0 - 1| within its band at
the start of each cycle's final deceleration to rest (a final stop returns the car's kinetic
energy to the pack, whatever the controller held before), and SAE J1711's charge balance at the
end of the cycles it lists. The common terminal window (``constraints.soc_end_rel_tol``) is the
terminal approach's job (``end_approach_m``, ``kp_end``: the last metres of a trip), not the
feedback's: ``--band window --grid kp_end=... end_approach_m=...`` holds the approach to that
window at the same point of the cycles. The chosen values go to conf/ecms/default.yaml by hand,
with this command as their source.
"""
from __future__ import annotations

import argparse
import itertools

from iptm.config import load_config, validate_group
from iptm.control.ecms import ECMSController
from iptm.control.tune_baseline import final_deceleration_start, load_tune_config, nec_fuel_energy_rel
from iptm.sim import PlantSetup
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import simulate


def evaluate(setups, traces, ecms_cfg: dict, tune, window: float) -> tuple[float, bool, list[str]]:
    """Total SOC-corrected fuel over every (ambient, cycle), whether every run is charge
    sustaining, and one printable cell per run."""
    prm = validate_group("ecms", ecms_cfg)
    tot, ok, cells = 0.0, True, []
    for st in setups.values():
        for cyc, v in traces.items():
            ctl = ECMSController.for_trip(prm, st.vehicle, st.plant, st.constraints, st.conditions, v)
            res = simulate(st.vehicle, v, st.conditions, st.constraints, ctl, st.plant)
            s, traj = res.summary, res.trajectory
            fd = float(traj["soc"].iloc[final_deceleration_start(v)]) / s["soc_init"] - 1.0
            good = abs(fd) <= window + 1e-12
            if cyc in tune.constraints.nec_cycles:
                good = good and abs(nec_fuel_energy_rel(st.vehicle, s["soc_init"], s["soc_end"], s["fuel_g"])) \
                    <= tune.constraints.nec_fuel_energy_rel + 1e-12
            tot += s["fuel_corr_g"]
            ok = ok and good
            cells.append(f"{s['fuel_corr_g']:7.1f}g {100 * fd:+5.2f}%{'' if good else '!'}")
    return tot, ok, cells


def _grid(items: list[str]) -> dict[str, list[float]]:
    out = {}
    for it in items:
        key, _, vals = it.partition("=")
        if not vals:
            raise SystemExit(f"--grid {it!r}: write key=v1,v2,... (a conf/ecms key)")
        out[key] = [float(v) for v in vals.split(",")]
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", nargs="+", default=["kp=3,10,30", "ki_per_s=0,0.01,0.03,0.1"],
                    help="key=v1,v2,... per conf/ecms key; the full product is evaluated")
    ap.add_argument("--band", choices=["baseline", "window"], default="baseline",
                    help="SOC band before the final stop: the baseline tuner's (the feedback gains) or the "
                         "common terminal window constraints.soc_end_rel_tol (the terminal approach)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. ecms.kp_end=300")
    a = ap.parse_args(argv)
    grid = _grid(a.grid)
    tune = load_tune_config()
    cfg = load_config(a.overrides)
    traces = {c: load_cycle(c).v_mps.to_numpy(float) for c in tune.cycles}
    setups = {name: PlantSetup.from_config({**cfg, "conditions": {**dict(cfg["conditions"]), "t_amb_c": amb.t_amb_c,
                                                                   "heating": amb.heating}})
              for name, amb in tune.ambients.items()}
    window = (tune.constraints.soc_rel_before_final_stop if a.band == "baseline"
              else float(cfg["constraints"]["soc_end_rel_tol"]))
    cols = [f"{c}@{n}" for n in setups for c in traces]
    print(f"A-ECMS on {', '.join(cols)}; charge sustaining: |SOC/SOC_0 - 1| <= {100 * window:g} % before "
          f"the final stop, J1711 on {tune.constraints.nec_cycles}; fixed: {a.overrides or 'conf/ecms'}")
    print(" ".join(f"{k:>10}" for k in grid) + f" {'fuel_corr g':>12} " + " ".join(f"{c:>17}" for c in cols))
    best = None
    for point in itertools.product(*grid.values()):
        vals = dict(zip(grid, point))
        tot, ok, cells = evaluate(setups, traces, {**dict(cfg["ecms"]), **vals}, tune, window)
        print(" ".join(f"{v:>10g}" for v in point) + f" {tot:>12.2f} " + " ".join(f"{c:>17}" for c in cells),
              flush=True)
        if ok and (best is None or tot < best[1]):
            best = (vals, tot)
    print("chosen (values, total corrected fuel g):" if best else "no point is charge sustaining on every run", best)


if __name__ == "__main__":
    main()
