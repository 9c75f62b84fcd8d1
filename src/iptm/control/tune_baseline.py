"""Choose the rule-based baseline's thresholds by minimising fuel on standard cycles.

    python -m iptm.control.tune_baseline                  # print the search and its result
    python -m iptm.control.tune_baseline --write          # ... and write the result to conf/baseline/
    python -m iptm.control.tune_baseline vehicle.mass_kg=1600   # Hydra overrides of the config

Method (conf/tune_baseline.yaml holds every number):

- Runs: each standard cycle (UDDS, HWFET) at each ambient (-7 C with heating, 24 C without), from
  the initial state of conf/conditions/ (SOC_0, T_cl0, T_cat0) with that ambient, and the
  ``cold_start`` cycles (UDDS) from a cold start at each ambient (T_cl0 = T_cat0 = ambient). Never
  a corridor trip: the ego trips are what the baseline is compared on, not what it is fitted to.
- Objective: SOC-corrected fuel per km (``fuel_corr_g``, iptm.sim.metrics), EPA-weighted over the
  cycles (55 % city, 45 % highway), a cold-started cycle weighted with the FTP's 0.43 cold / 0.57
  warm, averaged over the ambients. With the plant's cold-engine penalty this prices the warm-up:
  a higher warm-up load leaves the cold region sooner.
- Constraints: charge sustaining on the warm-start runs, |SOC / SOC_0 - 1| <=
  ``soc_rel_before_final_stop`` at the start of every cycle's final deceleration to rest, and SAE
  J1711's charge balance (|net battery energy change| <= 1 % of the fuel energy) at the end of the
  cycles listed (why both: conf/tune_baseline.yaml); the cold-start UDDS at the
  ``warmup_exit_ambients`` must leave the warm-up mode and, with ``warmup_target``, deliver the
  production warm-up of conf/calibration (coolant at or above ~40 C 1.5 mi into the 20 F cold
  start: owners' logs; a fuel-only objective would warm up less than production cars do, which
  also heat the cabin and defrost). An infeasible point is printed but never chosen.
- Search: coordinate search over grids (``stages``): a full grid over each stage's keys, the
  others held at the best feasible point so far, starting from conf/baseline/. Deterministic; about
  70 points x 4 runs, a few minutes on one core.
"""
from __future__ import annotations

import argparse
import datetime as dt
import itertools
import math
import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml
from pydantic import Field, ValidationError, model_validator

from iptm.config import load_config, validate_group
from iptm.config.schema import Strict
from iptm.control.rule_based import RuleBasedController, RuleBasedParams
from iptm.io import atomic_write_text
from iptm.sim import PlantSetup
from iptm.sim.cycles import CYCLES, load_cycle
from iptm.sim.metrics import nec_fuel_energy_rel
from iptm.sim.plant import simulate

CONF = Path(__file__).resolve().parents[3] / "conf"
TUNE_FILE = CONF / "tune_baseline.yaml"
BASELINE_FILE = CONF / "baseline" / "load_leveling.yaml"


class Ambient(Strict):
    t_amb_c: float = Field(ge=-50, le=60)
    heating: bool


class TuneConstraints(Strict):
    soc_rel_before_final_stop: float = Field(gt=0, lt=1)
    nec_fuel_energy_rel: float = Field(gt=0, lt=1)
    nec_cycles: list[str]
    warmup_exit_ambients: list[str] = Field(default_factory=list)
    warmup_target: bool = False   # ... whose cold start must also meet conf/calibration's warm-up target


class ColdStart(Strict):
    """Cold-start runs (T_cl0 = T_cat0 = ambient) of ``cycles`` at every ambient, weighted with
    ``share`` against the same cycle's run from conf/conditions' initial state."""
    share: float = Field(gt=0, lt=1)
    cycles: list[str] = Field(min_length=1)


class TuneConfig(Strict):
    cycles: dict[str, float] = Field(min_length=1)
    ambients: dict[str, Ambient] = Field(min_length=1)
    cold_start: ColdStart | None = None
    constraints: TuneConstraints
    stages: list[dict[str, list[float]]] = Field(min_length=1)

    @model_validator(mode="after")
    def _check(self):
        for c, w in self.cycles.items():
            if c not in CYCLES:
                raise ValueError(f"cycles: {c!r} is not a standard cycle; allowed: {', '.join(CYCLES)}")
            if not w > 0:
                raise ValueError(f"cycles.{c}={w}: weights must be > 0")
        bad = [c for c in self.constraints.nec_cycles if c not in self.cycles]
        if bad:
            raise ValueError(f"constraints.nec_cycles={bad}: not among cycles {list(self.cycles)}")
        cold = self.cold_start.cycles if self.cold_start else []
        if [c for c in cold if c not in self.cycles]:
            raise ValueError(f"cold_start.cycles={cold}: each must be among cycles {list(self.cycles)}")
        bad = [a for a in self.constraints.warmup_exit_ambients if a not in self.ambients]
        if bad or (self.constraints.warmup_exit_ambients and "udds" not in cold):
            raise ValueError(f"constraints.warmup_exit_ambients={self.constraints.warmup_exit_ambients}: "
                             f"each must be among ambients {list(self.ambients)}, checked on a cold-start "
                             "udds (cold_start.cycles)")
        keys = set(RuleBasedParams.model_fields)
        for i, st in enumerate(self.stages):
            for k, vals in st.items():
                if k not in keys:
                    raise ValueError(f"stages[{i}].{k}: not a baseline parameter; allowed: {', '.join(sorted(keys))}")
                if not vals:
                    raise ValueError(f"stages[{i}].{k}: empty grid")
        return self


def load_tune_config(path: Path = TUNE_FILE) -> TuneConfig:
    try:
        return TuneConfig.model_validate(yaml.safe_load(Path(path).read_text()))
    except ValidationError as err:
        raise ValueError(f"{path}: {err}") from None


@dataclass(frozen=True)
class RunScore:
    cycle: str
    ambient: str              # "<ambient>" from conf/conditions' initial state, "<ambient>-cold" a cold start
    fuel_g: float
    fuel_corr_g: float
    distance_km: float
    soc_end_rel: float        # SOC_end / SOC_0 - 1
    soc_fd_rel: float         # SOC / SOC_0 - 1 at the start of the final deceleration to rest
    nec_rel: float            # net battery energy change / fuel energy (+ = the pack gained)
    engine_on_ratio: float
    warmup_share: float
    ok: bool


@dataclass(frozen=True)
class Evaluation:
    params: dict[str, float]
    runs: tuple[RunScore, ...]
    objective_g_per_km: float
    feasible: bool


class Tuner:
    """Evaluates baseline parameter sets on the standard cycles (traces and plants built once)."""

    def __init__(self, cfg: Mapping[str, Any], tune: TuneConfig):
        self.tune = tune
        self.base = dict(cfg["baseline"])
        self.traces = {c: load_cycle(c).v_mps.to_numpy(float) for c in tune.cycles}
        # (ambient, cold start) -> plant setup; the cold start begins with T_cl = T_cat = ambient
        self.setups: dict[tuple[str, bool], PlantSetup] = {}
        for name, amb in tune.ambients.items():
            for cold in (False, True) if tune.cold_start else (False,):
                cond = {**dict(cfg["conditions"]), "t_amb_c": amb.t_amb_c, "heating": amb.heating}
                if cold:
                    cond.update(t_cl0_c=amb.t_amb_c, t_cat0_c=amb.t_amb_c)
                self.setups[(name, cold)] = PlantSetup.from_config({**cfg, "conditions": cond})
        # the production warm-up the cold starts at warmup_exit_ambients must deliver: coolant at or
        # above public.warmup_t_cl_c this far into the cold start (conf/calibration, owners' logs)
        pub = cfg["calibration"]["public"]
        self.warmup_target = (float(pub["warmup_miles"]) * 1609.344, float(pub["warmup_t_cl_c"]))
        self.evaluations: list[Evaluation] = []

    def evaluate(self, params: Mapping[str, float]) -> Evaluation:
        """Every run: the warm-start ones must be charge sustaining; a cold start is scored on its
        SOC-corrected fuel (its warm-up charge is spent after it, as in the FTP's hot bags), and
        at ``warmup_exit_ambients`` its cold-start UDDS must reach the warm-up exit (and, with
        ``warmup_target``, the coolant of the calibration's warm-up target)."""
        prm: RuleBasedParams = validate_group("baseline", {**self.base, **params})
        c = self.tune.constraints
        cold_cycles = self.tune.cold_start.cycles if self.tune.cold_start else []
        runs = []
        for (amb, cold), st in self.setups.items():
            for cyc, v in self.traces.items():
                if cold and cyc not in cold_cycles:
                    continue
                ctl = RuleBasedController(prm, st.vehicle, st.conditions.soc0)
                res = simulate(st.vehicle, v, st.conditions, st.constraints, ctl, st.plant)
                s, traj = res.summary, res.trajectory
                soc_rel = s["soc_end"] / s["soc_init"] - 1.0
                fd_rel = float(traj["soc"].iloc[final_deceleration_start(v)]) / s["soc_init"] - 1.0
                nec = nec_fuel_energy_rel(st.vehicle, s["soc_init"], s["soc_end"], s["fuel_g"])
                mode = traj["mode"].iloc[:-1]
                warm_modes = mode.isin(["warmup", "cat_heating"])
                if cold:
                    ok = amb not in c.warmup_exit_ambients or not bool(warm_modes.all())
                    if ok and c.warmup_target and amb in c.warmup_exit_ambients:
                        at_m, t_min = self.warmup_target
                        ok = float(np.interp(at_m, traj["pos_m"], traj["t_cl_c"])) >= t_min
                else:
                    ok = abs(fd_rel) <= c.soc_rel_before_final_stop + 1e-12
                    if cyc in c.nec_cycles:
                        ok = ok and abs(nec) <= c.nec_fuel_energy_rel + 1e-12
                runs.append(RunScore(cyc, f"{amb}-cold" if cold else amb, s["fuel_g"], s["fuel_corr_g"],
                                     s["distance_km"], soc_rel, fd_rel, nec, s["engine_on_ratio"],
                                     float(warm_modes.mean()), ok))
        ev = Evaluation(dict(params), tuple(runs), self.objective(runs), all(r.ok for r in runs))
        self.evaluations.append(ev)
        return ev

    def objective(self, runs: list[RunScore]) -> float:
        """SOC-corrected g/km, EPA-weighted over the cycles, averaged over the ambients; a cycle
        with cold starts counts share x cold start + (1 - share) x warm start (40 CFR 600.113's
        cold/hot weighting)."""
        w = self.tune.cycles
        g = {(r.cycle, r.ambient): r.fuel_corr_g / r.distance_km for r in runs}
        cs = self.tune.cold_start
        per_amb = []
        for a in self.tune.ambients:
            tot = 0.0
            for cyc, wc in w.items():
                val = g[(cyc, a)]
                if cs and cyc in cs.cycles:
                    val = cs.share * g[(cyc, f"{a}-cold")] + (1.0 - cs.share) * val
                tot += wc * val
            per_amb.append(tot / sum(w.values()))
        return float(sum(per_amb) / len(per_amb))


def final_deceleration_start(v_mps) -> int:
    """Index of the sample where the trace's final deceleration to rest begins (the last sample
    of a trace that does not end at rest)."""
    v = list(v_mps)
    i = len(v) - 1
    if v[i] > 0:
        return i
    while i > 0 and v[i - 1] == 0:
        i -= 1
    while i > 0 and v[i - 1] >= v[i]:
        i -= 1
    return i


def _fmt_params(p: Mapping[str, float]) -> str:
    return " ".join(f"{k}={v:g}" for k, v in p.items())


def _row(ev: Evaluation, keys: list[str]) -> str:
    runs = " ".join(f"{r.fuel_corr_g:6.1f}g/{100 * r.soc_fd_rel:+5.1f}/{100 * r.soc_end_rel:+5.1f}%"
                    f"{'' if r.ok else '!'}" for r in ev.runs)
    return (" ".join(f"{ev.params[k]:>10g}" for k in keys)
            + f"  {ev.objective_g_per_km:8.3f}  {'yes' if ev.feasible else ' no'}  {runs}")


def search(tuner: Tuner, out=sys.stdout) -> Evaluation:
    """Coordinate search over the stages' grids; prints every evaluation. Returns the best feasible
    evaluation (the start point if no grid point is feasible)."""
    tune = tuner.tune
    tuned_keys = list(dict.fromkeys(k for st in tune.stages for k in st))
    best_params = {k: float(tuner.base[k]) for k in tuned_keys}
    start = tuner.evaluate(best_params)
    runs_head = " ".join(f"{r.cycle}@{r.ambient}" for r in start.runs)
    print(f"start point (conf/baseline): {_fmt_params(best_params)}", file=out)
    print(f"  objective {start.objective_g_per_km:.3f} g/km, feasible: {start.feasible}", file=out)
    best = start if start.feasible else None
    for i, stage in enumerate(tune.stages):
        keys = list(stage)
        print(f"\nstage {i + 1}: grid over {', '.join(keys)} "
              f"({math.prod(len(v) for v in stage.values())} points); runs: fuel_corr / SOC/SOC_0 - 1 before "
              f"the final stop / at the end "
              f"({runs_head}; ! = violates charge sustaining)", file=out)
        print(" ".join(f"{k:>10s}" for k in keys) + "  obj g/km  feas", file=out)
        stage_best = None
        for combo in itertools.product(*stage.values()):
            params = {**best_params, **dict(zip(keys, combo))}
            try:
                ev = tuner.evaluate(params)
            except ValueError as err:  # e.g. p_off_w > p_on_w: skipped, not scored
                print(" ".join(f"{params[k]:>10g}" for k in keys) + f"  invalid: {str(err).splitlines()[-1]}", file=out)
                continue
            print(_row(ev, keys), file=out)
            if ev.feasible and (stage_best is None or ev.objective_g_per_km < stage_best.objective_g_per_km):
                stage_best = ev
        if stage_best is None:
            print(f"stage {i + 1}: no feasible point; keeping {_fmt_params({k: best_params[k] for k in keys})}", file=out)  # noqa: E501
            continue
        if best is None or stage_best.objective_g_per_km < best.objective_g_per_km:
            best = stage_best
            best_params = dict(stage_best.params)
        print(f"stage {i + 1} best: {_fmt_params({k: best_params[k] for k in keys})} -> "
              f"{best.objective_g_per_km:.3f} g/km", file=out)
    if best is None:
        print("\nNO FEASIBLE POINT: the start point is kept (not charge sustaining on the cycles)", file=out)
        return start
    return best


def result_table(ev: Evaluation) -> str:
    lines = ["| cycle | ambient | fuel g | SOC-corrected g | g/km | SOC/SOC_0 - 1 before final stop | SOC_end/SOC_0 - 1 | J1711 NEC / fuel energy | engine on | warm-up share | constraints met |",  # noqa: E501
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in ev.runs:
        lines.append(f"| {r.cycle} | {r.ambient} | {r.fuel_g:.1f} | {r.fuel_corr_g:.1f} | "
                     f"{r.fuel_corr_g / r.distance_km:.2f} | {100 * r.soc_fd_rel:+.2f} % | {100 * r.soc_end_rel:+.2f} % | {100 * r.nec_rel:+.2f} % | "  # noqa: E501
                     f"{r.engine_on_ratio:.2f} | {r.warmup_share:.2f} | {'yes' if r.ok else 'NO'} |")
    return "\n".join(lines)


def write_values(path: Path, values: Mapping[str, float], header: list[str], group: str,
                 block: tuple[str, str]) -> None:
    """Write ``values`` (dotted key paths, e.g. ``engine.alpha.viscosity_exponent``) into the yaml
    file of a config group, keeping its comments: each key's line (found by its last name, which
    must occur exactly once in the file) gets the new value; the ``block`` markers enclose
    ``header`` (as comments), replaced or appended. The result must read back to the values and
    validate as the group."""
    text = path.read_text()
    for k, v in values.items():
        leaf = k.rsplit(".", 1)[-1]
        pat = re.compile(rf"^(\s*{re.escape(leaf)}:\s*)([^#\n]*?)(\s*#.*)?$", re.M)
        found = pat.findall(text)
        if len(found) != 1:
            raise ValueError(f"{path}: {len(found)} lines '{leaf}: ...' (for {k}); need exactly one to write into")
        text = pat.sub(lambda mt: f"{mt.group(1)}{float(v)!r}{mt.group(3) or ''}", text, count=1)  # noqa: B023 (used at once)
    begin, end = block
    body = "\n".join([begin, *(f"# {h}" if h else "#" for h in header), end])
    if begin in text:
        text = re.sub(re.escape(begin) + r".*?" + re.escape(end), lambda _: body, text, flags=re.S)
    else:
        text = text.rstrip("\n") + "\n" + body + "\n"
    data = yaml.safe_load(text)
    for k, v in values.items():
        node = data
        for part in k.split("."):
            node = node[part]
        if float(node) != float(v):
            raise ValueError(f"{path}: {k} reads back as {node}, not {v} (the key's line is not under {k})")
    validate_group(group, data)
    atomic_write_text(text, path)


TUNING_BLOCK = ("# --- tuning result (written by iptm.control.tune_baseline) ---", "# --- end of tuning result ---")


def write_back(values: Mapping[str, float], header: list[str], path: Path = BASELINE_FILE) -> None:
    """Write the tuned values and the tuning record into conf/baseline/."""
    write_values(path, values, header, "baseline", TUNING_BLOCK)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides of the composed config (e.g. vehicle.mass_kg=1600)")
    ap.add_argument("--tune-config", type=Path, default=TUNE_FILE, help="search settings (default conf/tune_baseline.yaml)")  # noqa: E501
    ap.add_argument("--write", action="store_true", help="write the result into conf/baseline/load_leveling.yaml")
    a = ap.parse_args(argv)
    cfg = load_config(a.overrides)
    tune = load_tune_config(a.tune_config)
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    tuner = Tuner(cfg, tune)
    best = search(tuner)
    cpu, wall = time.process_time() - t_cpu, time.perf_counter() - t_wall
    load = os.getloadavg()
    print(f"\nresult: {_fmt_params(best.params)}")
    print(f"objective {best.objective_g_per_km:.3f} g/km (SOC-corrected, EPA 55/45, mean of "
          f"{', '.join(tune.ambients)}); feasible: {best.feasible}")
    print(result_table(best))
    print(f"\n{len(tuner.evaluations)} evaluations ({len(tuner.evaluations) * len(best.runs)} runs): "
          f"CPU {cpu:.1f} s, wall {wall:.1f} s, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    if a.write:
        cmd = "python -m iptm.control.tune_baseline --write" + "".join(f" {o}" for o in a.overrides)
        header = [f"command: {cmd}", f"date: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC",
                  "objective: SOC-corrected fuel per km, EPA 55/45 UDDS/HWFET, UDDS 0.43 cold start / 0.57 warm,",
                  "  mean of the ambients, subject to charge sustaining and the 20 F production warm-up",
                  "  (conf/tune_baseline.yaml); coordinate grid search, "
                  f"{len(tuner.evaluations)} points",
                  f"result: {best.objective_g_per_km:.3f} g/km, feasible: {best.feasible}; values above: "
                  + _fmt_params(best.params)]
        header += [""] + result_table(best).splitlines()
        write_back(best.params, header)
        print(f"wrote {BASELINE_FILE}")
    return 0 if best.feasible else 1


if __name__ == "__main__":
    raise SystemExit(main())
