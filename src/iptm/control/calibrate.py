"""Fit the plant's cold-engine and thermal parameters to the public test data of its vehicle.

    python -m iptm.control.calibrate             # print the search, the fit and every target's residual
    python -m iptm.control.calibrate --write     # ... and write the fit to conf/vehicle/ and conf/calibration/
    python -m iptm.control.calibrate vehicle.mass_kg=1600   # Hydra overrides of the composed config

On the controllers' floor, beside :mod:`iptm.control.tune_baseline`: the fit drives the plant
(:mod:`iptm.sim.calibration`, which takes the driver as an argument) with the rule-based baseline.

Method (every number in conf/calibration/default.yaml, ``fit`` and ``targets``):

- Parameters: the vehicle keys listed in ``fit.parameters``, each with a prior (the cited value
  in conf/vehicle, mean and standard deviation) and bounds.
- Objective (maximum a posteriori with Gaussian priors): sum over the targets with role ``fit`` of
  (residual / tol)^2, plus sum over the parameters of ((value - prior) / sigma)^2. Residuals are
  those of :mod:`iptm.sim.calibration` (relative for composites, absolute for bag ratios, the
  shortfall below the bound for the warm-up), each scaled by its target's tolerance.
- Search: bounded least squares (scipy ``least_squares``, trust-region reflective, forward
  differences of ``diff_step`` prior sigmas) on the stacked scaled residuals, from the vehicle
  file's current values; deterministic. Each evaluation runs the procedures the fitted targets
  need on the plant with the rule-based baseline of conf/baseline (4-bag FTP at 75 F and at 20 F,
  whose cold start gives the warm-up).
- Result: the fitted values rounded to ``fit.significant_digits``; then every procedure runs once
  more at the rounded values, and every target (fitted, held out, check) is reported with its
  residual. ``--write`` puts the values into the vehicle file (the keys' lines; a block at its end
  records command, date, objective and residuals) and the table into
  ``conf/calibration/fit_<vehicle>.csv``.

The baseline's thresholds are tuned on the plant (``python -m iptm.control.tune_baseline``) and
the fit runs the baseline: after a fit, re-tune, then fit again until neither moves (README).
"""
from __future__ import annotations

import argparse
import datetime as dt
import functools
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
import yaml
from scipy.optimize import least_squares

from iptm.config import load_config, validate_group
from iptm.control.rule_based import RuleBasedController
from iptm.control.tune_baseline import write_values
from iptm.io import atomic_write_text
from iptm.sim.calibration_config import TARGETS, CalibrationConfig
from iptm.sim.calibration import (calibration_table, procedures_for,
                                  public_targets, residual, run_procedures, target_values)
from iptm.vehicle.params import VehicleParams

CONF = Path(__file__).resolve().parents[3] / "conf"
FIT_BLOCK = ("# --- calibration fit (written by iptm.control.calibrate) ---", "# --- end of calibration fit ---")


def vehicle_choice(overrides: list[str]) -> str:
    """The vehicle file the composed config uses: a ``vehicle=<name>`` override, else the default
    of conf/config.yaml."""
    for o in overrides:
        if o.startswith("vehicle=") or o.startswith("+vehicle="):
            return o.split("=", 1)[1]
    defaults = yaml.safe_load((CONF / "config.yaml").read_text())["defaults"]
    return next(d["vehicle"] for d in defaults if isinstance(d, dict) and "vehicle" in d)


def get_path(tree: Mapping[str, Any], key: str) -> Any:
    node: Any = tree
    for part in key.split("."):
        node = node[part]
    return node


def set_paths(tree: Mapping[str, Any], values: Mapping[str, float]) -> dict[str, Any]:
    """A copy of a nested dict with the dotted keys replaced."""
    out = yaml.safe_load(yaml.safe_dump(dict(tree)))
    for key, v in values.items():
        *head, leaf = key.split(".")
        node = out
        for part in head:
            node = node[part]
        if leaf not in node:
            raise KeyError(f"fit parameter {key}: no such vehicle key")
        node[leaf] = float(v)
    return out


def round_sig(x: float, digits: int) -> float:
    if x == 0 or not math.isfinite(x):
        return float(x)
    return float(f"{x:.{digits}g}")


@dataclass
class FitEvaluation:
    values: dict[str, float]
    targets: dict[str, float]
    residuals: dict[str, float]
    objective: float
    prior_term: float


class Fitter:
    """Evaluates parameter sets on the procedures the fitted targets need."""

    def __init__(self, cfg: Mapping[str, Any], out=sys.stdout):
        self.cfg = cfg
        self.cal: CalibrationConfig = validate_group("calibration", cfg["calibration"])
        self.fit = self.cal.fit
        # the plant is fitted as the pipeline runs it: driven by the rule-based baseline
        self.driver = functools.partial(RuleBasedController, validate_group("baseline", cfg["baseline"]))
        self.cons = validate_group("constraints", cfg["constraints"])
        self.plant = validate_group("plant", cfg["plant"])
        self.keys = list(self.fit.parameters)
        self.public = public_targets(self.cal.public)
        self.fitted = [k for k, t in self.cal.targets.items() if t.role == "fit"]
        self.which = procedures_for(self.cal, {"fit"})
        self.evaluations: list[FitEvaluation] = []
        self.out = out
        for k in self.keys:
            get_path(cfg["vehicle"], k)        # a typo in fit.parameters fails here, naming the key

    def vehicle(self, values: Mapping[str, float]) -> VehicleParams:
        return validate_group("vehicle", set_paths(self.cfg["vehicle"], values))

    def prior_term(self, values: Mapping[str, float]) -> float:
        return float(sum(((values[k] - p.prior) / p.sigma) ** 2 for k, p in self.fit.parameters.items()))

    def evaluate(self, values: Mapping[str, float]) -> FitEvaluation:
        runs = run_procedures(self.vehicle(values), self.driver, self.cons, self.plant, self.cal, self.which,
                              reference=False)
        ours = target_values(runs, self.cal)
        res = {k: residual(self.cal.targets[k], ours[k], self.public[k][0]) for k in self.fitted}
        data = float(sum((res[k] / self.cal.targets[k].tol) ** 2 for k in self.fitted))
        prior = self.prior_term(values)
        ev = FitEvaluation(dict(values), ours, res, data + prior, prior)
        self.evaluations.append(ev)
        print(f"{len(self.evaluations):4d} " + " ".join(f"{values[k]:10.4g}" for k in self.keys)
              + f"  J {ev.objective:8.4f} (prior {prior:6.3f})  "
              + " ".join(f"{k}={ours[k]:.3f}" for k in self.fitted), file=self.out, flush=True)
        return ev


def scaled_residuals(fitter: "Fitter", ev: FitEvaluation) -> np.ndarray:
    """The stacked residual vector whose squared norm is the objective: fitted targets over their
    tolerance, then the parameters' distances from their priors in sigmas."""
    data = [ev.residuals[k] / fitter.cal.targets[k].tol for k in fitter.fitted]
    prior = [(ev.values[k] - p.prior) / p.sigma for k, p in fitter.fit.parameters.items()]
    return np.array(data + prior, float)


def run_fit(fitter: Fitter) -> dict[str, float]:
    """Bounded least squares in prior-sigma units from the current values; returns the best
    evaluated values, rounded as configured."""
    prm = fitter.fit.parameters
    mu = np.array([p.prior for p in prm.values()])
    sd = np.array([p.sigma for p in prm.values()])
    lo = (np.array([p.lo for p in prm.values()]) - mu) / sd
    hi = (np.array([p.hi for p in prm.values()]) - mu) / sd
    start = np.array([float(get_path(fitter.cfg["vehicle"], k)) for k in prm])
    z0 = np.clip((start - mu) / sd, lo, hi)

    def values_of(z):
        return {k: float(np.clip(m_ + s_ * zi, p.lo, p.hi)) for (k, p), m_, s_, zi in zip(prm.items(), mu, sd, z)}

    cache: dict[tuple, np.ndarray] = {}

    def fun(z):
        key = tuple(np.round(z, 10))
        if key not in cache:
            if len(fitter.evaluations) >= fitter.fit.max_evaluations:
                raise _BudgetSpent
            cache[key] = scaled_residuals(fitter, fitter.evaluate(values_of(z)))
        return cache[key]

    f = fitter.fit

    def jac(z):
        """Forward differences with an absolute step of diff_step sigmas (backward at an upper
        bound): the targets are step-wise at small scales, so the step must be large."""
        r0 = fun(z)
        cols = []
        for i in range(len(z)):
            h = f.diff_step if z[i] + f.diff_step <= hi[i] else -f.diff_step
            zi = z.copy()
            zi[i] += h
            cols.append((fun(zi) - r0) / h)
        return np.column_stack(cols)

    print(f"fit {', '.join(fitter.keys)} to {', '.join(fitter.fitted)} (least squares, at most "
          f"{f.max_evaluations} evaluations)", file=fitter.out)
    print("   # " + " ".join(f"{k.rsplit('.', 1)[-1][:10]:>10s}" for k in fitter.keys), file=fitter.out)
    # start at least one difference step inside the bounds: the trust-region-reflective scaling
    # stalls a variable that starts on its bound
    z0 = np.minimum(np.maximum(z0, lo + f.diff_step), hi - f.diff_step)
    try:
        least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                      xtol=f.xtol, ftol=f.ftol, gtol=1e-8)
    except _BudgetSpent:
        print(f"evaluation budget ({f.max_evaluations}) spent", file=fitter.out)
    best = min(fitter.evaluations, key=lambda e: e.objective)   # the optimiser's last point may not be it
    # snap to a thousandth of a sigma (a value the optimiser kept a hair inside its bound lands on
    # it), then round to the configured significant digits
    return {k: round_sig(round(v / (1e-3 * prm[k].sigma)) * 1e-3 * prm[k].sigma, f.significant_digits)
            for k, v in best.values.items()}


class _BudgetSpent(Exception):
    pass


def fit_table(fitter: Fitter, values: Mapping[str, float], table: pd.DataFrame) -> pd.DataFrame:
    """Parameters (prior, sigma, bounds, fitted) and targets (ours, public, residual, role) in one
    table, as written to conf/calibration/fit_<vehicle>.csv."""
    rows = []
    for k, p in fitter.fit.parameters.items():
        rows.append({"kind": "parameter", "name": k, "value": values[k], "prior": p.prior, "sigma": p.sigma,
                     "lo": p.lo, "hi": p.hi, "public": None, "residual": None, "role": "fitted", "within": None})
    t = table.set_index("target")
    for k in TARGETS:
        if k in t.index:
            r = t.loc[k]
            rows.append({"kind": "target", "name": k, "value": float(r.ours), "prior": None, "sigma": None,
                         "lo": None, "hi": None, "public": float(r.public), "residual": float(r.residual),
                         "role": r.role, "within": bool(r.within)})
    return pd.DataFrame(rows)


def objective_of_table(fitter: Fitter, values: Mapping[str, float], table: pd.DataFrame) -> float:
    t = table.set_index("target")
    return float(sum((t.loc[k, "residual"] / fitter.cal.targets[k].tol) ** 2 for k in fitter.fitted)
                 + fitter.prior_term(values))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides of the composed config")
    ap.add_argument("--write", action="store_true",
                    help="write the fit into conf/vehicle/<vehicle>.yaml and conf/calibration/fit_<vehicle>.csv")
    a = ap.parse_args(argv)
    cfg = load_config(a.overrides)
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    fitter = Fitter(cfg)
    values = run_fit(fitter)
    vp = fitter.vehicle(values)
    runs = run_procedures(vp, fitter.driver, fitter.cons, fitter.plant, fitter.cal)
    table = calibration_table(vp, runs, fitter.cal)
    ft = fit_table(fitter, values, table)
    obj = objective_of_table(fitter, values, table)
    cpu, wall = time.process_time() - t_cpu, time.perf_counter() - t_wall
    load = os.getloadavg()
    pd.set_option("display.width", 200)
    print("\nfitted (rounded): " + " ".join(f"{k}={v:g}" for k, v in values.items()))
    print(f"objective at the rounded values {obj:.4f}")
    print(ft.to_string(index=False))
    print(f"\n{len(fitter.evaluations)} evaluations: CPU {cpu:.0f} s, wall {wall:.0f} s, "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    if a.write:
        name = vehicle_choice(a.overrides)
        vfile = CONF / "vehicle" / f"{name}.yaml"
        cmd = "python -m iptm.control.calibrate --write" + "".join(f" {o}" for o in a.overrides)
        header = [f"command: {cmd}", f"date: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC",
                  "method: maximum a posteriori, Gaussian priors (conf/calibration fit), bounded least squares,",
                  f"  {len(fitter.evaluations)} evaluations; objective {obj:.4f} at the rounded values",
                  f"table: conf/calibration/fit_{name}.csv", "",
                  "| parameter | prior (sigma) | fitted |", "|---|---|---|"]
        header += [f"| {k} | {p.prior:g} ({p.sigma:g}) | {values[k]:g} |" for k, p in fitter.fit.parameters.items()]
        header += ["", "| target | role | ours | public | residual |", "|---|---|---|---|---|"]
        header += [f"| {r.name} | {r.role} | {r.value:.4g} | {r.public:.4g} | {r.residual:+.4f} |"
                   for r in ft[ft.kind == "target"].itertuples()]
        write_values(vfile, values, header, "vehicle", FIT_BLOCK)
        atomic_write_text(ft.to_csv(index=False, float_format="%.6g"), CONF / "calibration" / f"fit_{name}.csv")
        print(f"wrote {vfile} and conf/calibration/fit_{name}.csv")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
