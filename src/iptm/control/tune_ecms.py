"""Choose the A-ECMS feedback gains on standard cycles only (never on the corridor trips).

    .venv/bin/python -m iptm.control.tune_ecms [--kp 3 10 30] [--ki 0 0.01 0.03 0.1] [overrides]

For each (kp, ki) on a grid: the A-ECMS on UDDS and HWFET, at -7 C with heating (conf/conditions
paper_winter) and at 24 C without, from the paper's initial state; prints every combination's
SOC-corrected fuel and SOC error per run, and chooses the least total SOC-corrected fuel among the
combinations that are charge sustaining on every run by the baseline tuner's criteria
(conf/tune_baseline.yaml, ``iptm.control.tune_baseline``), with the common terminal window
(``constraints.soc_end_rel_tol``) in place of its band: |SOC / SOC_0 - 1| within the window at the
start of each cycle's final deceleration to rest (a final stop returns the car's kinetic energy to
the pack, whatever the controller held before; a trip that ends at speed ends there), and SAE
J1711's charge balance at the end of the cycles it lists. The chosen values go to
conf/ecms/default.yaml by hand, with this command as their source.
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


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kp", type=float, nargs="+", default=[3.0, 10.0, 30.0])
    ap.add_argument("--ki", type=float, nargs="+", default=[0.0, 0.01, 0.03, 0.1])
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. ecms.kp_end=300")
    a = ap.parse_args(argv)
    tune = load_tune_config()
    cfg = load_config(a.overrides)
    traces = {c: load_cycle(c).v_mps.to_numpy(float) for c in tune.cycles}
    setups = {name: PlantSetup.from_config({**cfg, "conditions": {**dict(cfg["conditions"]), "t_amb_c": amb.t_amb_c,
                                                                   "heating": amb.heating}})
              for name, amb in tune.ambients.items()}
    window = float(cfg["constraints"]["soc_end_rel_tol"])
    cols = [f"{c}@{n}" for n in setups for c in traces]
    print(f"A-ECMS gains on {', '.join(cols)}; charge sustaining: |SOC/SOC_0 - 1| <= {100 * window:g} % before "
          f"the final stop, J1711 on {tune.constraints.nec_cycles}")
    print(f"{'kp':>6} {'ki':>6} {'fuel_corr g':>12} " + " ".join(f"{c:>17}" for c in cols))
    best = None
    for kp, ki in itertools.product(a.kp, a.ki):
        tot, ok, cells = evaluate(setups, traces, {**dict(cfg["ecms"]), "kp": kp, "ki_per_s": ki}, tune, window)
        print(f"{kp:>6g} {ki:>6g} {tot:>12.2f} " + " ".join(f"{c:>17}" for c in cells), flush=True)
        if ok and (best is None or tot < best[2]):
            best = (kp, ki, tot)
    print("chosen (kp, ki, total corrected fuel g):" if best else "no combination is charge sustaining on every run",
          best)


if __name__ == "__main__":
    main()
