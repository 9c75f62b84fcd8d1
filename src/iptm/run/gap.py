"""Gap of every run to the DP optimum of its trip, where the MPC loses along the trip, and the
MPC's closed-loop spread over solvers and initialisations (tables and figures)."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd

from iptm.run.spec import parse_run_id
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

GAP_COLUMNS = ["trip", "drive", "case", "run_id", "controller", "preview", "h_r", "fuel_g", "fuel_corr_g",
               "soc_end", "soc_end_rel_pct", "window_pct", "in_window", "dp_fuel_g", "dp_fuel_corr_g",
               "gap_g", "gap_pct", "gap_corr_g", "gap_corr_pct", "dp_grid_error_pct", "below_dp"]


def _case_names(cases: Mapping[str, Any] | None, drive: str, controller: str, preview: str | None) -> str:
    if controller in ("dp", "ecms"):
        return controller.upper()
    if controller not in ("rule", "mpc"):   # a plug-in controller: the name of its entry
        return controller
    if not cases:
        return ""
    names = [n for n, c in cases.items() if c["drive"] == drive and c["controller"] == controller
             and c["preview"] == (preview or "none")]
    return "/".join(names)


def _load(files: Iterable[str | Path]) -> dict[str, dict]:
    out = {}
    for f in files:
        f = Path(f)
        out[f.parent.name] = json.loads(f.read_text())
    return out


def gap_table(summary_files: Iterable[str | Path], cases: Mapping[str, Any] | None = None,
              grid_error_pct: Mapping[tuple[str, str], float] | None = None) -> pd.DataFrame:
    """One row per run (tagged runs excluded) with the DP optimum of its (trip, drive).

    Each run says which terminal window it met: ``soc_end_rel_pct`` = 100 (SOC_end / SOC_init - 1),
    ``window_pct`` the common window it was held to (``constraints.soc_end_rel_tol``, from its
    summary), ``in_window``. ``grid_error_pct`` (trip, drive) -> the DP's own grid error on raw
    fuel (its change under refinement, the convergence table); ``below_dp`` flags a run whose raw
    fuel is below the DP's by more than that error (a DP that is not the optimum)."""
    runs = _load(summary_files)
    dp = {(s["trip"], s["drive"]): s for s in runs.values() if s.get("controller") == "dp" and not s.get("tag")}
    rows = []
    for rid, s in runs.items():
        spec = parse_run_id(rid)
        if spec.tag:
            continue
        ref = dp.get((spec.trip, spec.drive))
        if ref is None:
            raise ValueError(f"run {rid}: no DP optimum of trip {spec.trip} ({spec.drive}) among the inputs")
        row = {"trip": spec.trip, "drive": spec.drive,
               "case": _case_names(cases, spec.drive, spec.controller, spec.preview), "run_id": rid,
               "controller": spec.controller, "preview": spec.preview or "none", "h_r": spec.h_r or 0,
               "fuel_g": s["fuel_g"], "fuel_corr_g": s["fuel_corr_g"], "soc_end": s["soc_end"],
               "dp_fuel_g": ref["fuel_g"], "dp_fuel_corr_g": ref["fuel_corr_g"]}
        row["gap_g"] = row["fuel_g"] - row["dp_fuel_g"]
        row["gap_pct"] = 100.0 * row["gap_g"] / row["dp_fuel_g"]
        row["gap_corr_g"] = row["fuel_corr_g"] - row["dp_fuel_corr_g"]
        row["gap_corr_pct"] = 100.0 * row["gap_corr_g"] / row["dp_fuel_corr_g"]
        rel = 100.0 * (s["soc_end"] / s["soc_init"] - 1.0) if "soc_init" in s else float("nan")
        win = 100.0 * s["soc_end_window_rel"] if s.get("soc_end_window_rel") is not None else float("nan")
        row.update(soc_end_rel_pct=rel, window_pct=win, in_window=bool(abs(rel) <= win + 1e-9))
        err = (grid_error_pct or {}).get((spec.trip, spec.drive), float("nan"))
        row.update(dp_grid_error_pct=err, below_dp=bool(row["gap_pct"] < -abs(err)) if np.isfinite(err) else False)
        rows.append(row)
    df = pd.DataFrame(rows, columns=GAP_COLUMNS)
    order = {"dp": 0, "rule": 1, "ecms": 2, "mpc": 3}
    df["_o"] = df.controller.map(order).fillna(len(order))   # plug-in controllers last
    return df.sort_values(["trip", "drive", "_o", "preview", "h_r"]).drop(columns="_o").reset_index(drop=True)


def fuel_per_soc_g(p: VehicleParams, soc: float, eta_eng: float) -> float:
    """Fuel equivalent of one unit of SOC at ``soc`` (the SOC correction's rate, metrics.py)."""
    e = p.battery.capacity_c * float(m.open_circuit_voltage_v(p, soc))
    return e / (p.engine.lhv_j_per_kg * eta_eng * p.electric.eta_path) * 1e3


def cumulative_difference(p: VehicleParams, run: pd.DataFrame, dp: pd.DataFrame, eta_eng: float) -> pd.DataFrame:
    """Cumulative fuel of ``run`` minus the DP's along the trip (g), raw and with the SOC
    difference at each time valued like the SOC correction (corrected: positive = the run is
    behind the DP at that moment, counting the pack's energy)."""
    n = min(len(run), len(dp))
    t = run["t_s"].to_numpy()[:n]
    fr = np.concatenate([[0.0], np.cumsum(run["fuel_gps"].to_numpy()[: n - 1])])
    fd = np.concatenate([[0.0], np.cumsum(dp["fuel_gps"].to_numpy()[: n - 1])])
    ds = dp["soc"].to_numpy()[:n] - run["soc"].to_numpy()[:n]
    k = fuel_per_soc_g(p, float(run["soc"].iloc[0]), eta_eng)
    return pd.DataFrame({"t_s": t, "diff_g": fr - fd, "diff_corr_g": fr - fd + k * ds})


def loss_windows(cum: pd.DataFrame, width_s: int = 30, n: int = 3) -> list[tuple[float, float]]:
    """The ``n`` non-overlapping windows of ``width_s`` where the corrected difference grows most:
    (start time s, growth g)."""
    d = cum["diff_corr_g"].to_numpy()
    if len(d) <= width_s:
        return [(0.0, float(d[-1] - d[0]))]
    inc = d[width_s:] - d[:-width_s]
    out, used = [], np.zeros(len(inc), bool)
    for _ in range(n):
        cand = np.where(used, -np.inf, inc)
        i = int(np.argmax(cand))
        if not np.isfinite(cand[i]):
            break
        out.append((float(cum["t_s"].iloc[i]), float(inc[i])))
        used[max(0, i - width_s + 1): i + width_s] = True
    return out


def spread_table(base_files: Iterable[str | Path], variant_files: Iterable[str | Path],
                 base_variant: str) -> pd.DataFrame:
    """Per MPC case: closed-loop fuel (raw and corrected) of each solver/initialisation variant,
    max - min, standard deviation; ``base_variant`` names the config's own (the untagged runs)."""
    runs = _load(base_files)
    var = _load(variant_files)
    rows = []
    for rid, s in sorted(runs.items()):
        vals = {base_variant: s}
        for vid, vs in var.items():
            spec = parse_run_id(vid)
            if spec.tag is not None and vid == f"{rid}-{spec.tag}":
                vals[spec.tag] = vs
        row: dict[str, Any] = {"run_id": rid, "n_variants": len(vals)}
        for col in ("fuel_g", "fuel_corr_g"):
            a = np.array([v[col] for v in vals.values()], float)
            for name, v in sorted(vals.items()):
                row[f"{col}_{name}"] = v[col]
            row[f"{col}_spread_g"] = float(a.max() - a.min())
            row[f"{col}_spread_pct"] = float(100 * (a.max() - a.min()) / a.mean())
            row[f"{col}_std_g"] = float(a.std(ddof=1)) if len(a) > 1 else 0.0
        row["fallbacks_max"] = max(int(v.get("fallbacks", 0)) for v in vals.values())
        rows.append(row)
    return pd.DataFrame(rows)
