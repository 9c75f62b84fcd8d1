"""Identify the catalyst model (paper Eq. 6) from logged drives by constrained least squares.

A logged drive is a table (parquet or CSV) with columns ``t_s, v_mps, omega_radps, tau_nm,
engine_on, t_amb_c, t_cat_c`` (s, m/s, rad/s, N m, 0/1, C, C). Row k holds the measured T_cat at
t_k and the inputs over [t_k, t_k+1) (the plant's convention, docs/interfaces.md).

Eq. 6 is linear in its parameters theta = (a1..a8, b1, b2): T_cat' = phi(x) . theta, with the
regressor phi obtained from ``iptm.vehicle.models.catalyst_derivative`` itself (its value for unit
parameter vectors, without the plant's floor band), so the fit is of exactly Eq. 6 as the plant and
the MPC use it, except within ``catalyst.off_floor_band_c`` of ambient on the engine-off branch,
where the plant fades b2 out so that a parked catalyst never cools below ambient (issue 10).

- Equation error (derivative form): over each sample interval, the trapezoidal rule gives
  T_{k+1} - T_k = dt_k phi(T_mid, u_k) . theta with T_mid = (T_k + T_{k+1}) / 2 (second-order
  accurate; Eq. 6 is affine in T_cat). ``window_steps`` consecutive intervals are summed into one
  row (T_{k+w} - T_k = integral), which averages sensor noise. Solved by ``scipy.optimize.lsq_linear``
  with the parameter bounds of the config, on column-scaled regressors.
- Output error: simulate Eq. 6 from each drive's first measured T_cat (exactly, inputs held) and
  minimise the sum of squared prediction errors over all samples with ``scipy.optimize.least_squares``
  (trf, bounds), started from the equation-error solution.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import least_squares, lsq_linear

from iptm.catalyst_id.config import PARAM_NAMES, Bounds, FitConfig
from iptm.io import atomic_write_text
from iptm.vehicle.models import catalyst_derivative
from iptm.vehicle.params import Catalyst

log = logging.getLogger(__name__)

DRIVE_COLUMNS = ("t_s", "v_mps", "omega_radps", "tau_nm", "engine_on", "t_amb_c", "t_cat_c")


class DriveError(ValueError):
    """A logged drive is malformed; the message names the drive, the column and what is allowed."""


# --- logged drives ----------------------------------------------------------------------------

def check_drive(df: pd.DataFrame, name: str = "drive") -> pd.DataFrame:
    """Validate a logged drive and return it with float columns and a 0/1 float ``engine_on``."""
    missing = [c for c in DRIVE_COLUMNS if c not in df.columns]
    if missing:
        raise DriveError(f"{name}: missing column(s) {missing}; a logged drive needs "
                         f"{list(DRIVE_COLUMNS)} (has {list(df.columns)})")
    if len(df) < 3:
        raise DriveError(f"{name}: {len(df)} rows; need at least 3 samples")
    out = df.copy()
    for c in DRIVE_COLUMNS:
        col = out[c]
        if c == "engine_on" and col.dtype == bool:
            col = col.astype(float)
        try:
            vals = pd.to_numeric(col, errors="raise").to_numpy(float)
        except (ValueError, TypeError):
            num = pd.to_numeric(col, errors="coerce")
            bad_rows = np.flatnonzero(num.isna().to_numpy() & col.notna().to_numpy())
            i = int(bad_rows[0]) if len(bad_rows) else 0
            raise DriveError(f"{name}: column {c!r} is not numeric: row {i} holds {col.iloc[i]!r} "
                             f"({len(bad_rows)} such row(s)); allowed: numbers") from None
        bad = ~np.isfinite(vals)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DriveError(f"{name}: column {c!r} has {int(bad.sum())} NaN/inf value(s), first at "
                             f"row {i} (t_s={out['t_s'].iloc[i]!r}); all values must be finite")
        out[c] = vals
    dt = np.diff(out["t_s"].to_numpy())
    if (dt <= 0).any():
        i = int(np.flatnonzero(dt <= 0)[0])
        raise DriveError(f"{name}: t_s is not strictly increasing at row {i + 1} "
                         f"(t_s {out['t_s'].iloc[i]} -> {out['t_s'].iloc[i + 1]}); time must increase")
    on = out["engine_on"].to_numpy()
    if not np.isin(on, (0.0, 1.0)).all():
        bad = on[~np.isin(on, (0.0, 1.0))][0]
        raise DriveError(f"{name}: engine_on has value {bad}; allowed 0/1 or false/true")
    for c in ("v_mps", "omega_radps"):
        if (out[c] < 0).any():
            raise DriveError(f"{name}: column {c!r} has negative value {out[c].min()}; must be >= 0")
    return out


# column -> unit, the checks' (lo, hi) keys (None: no bound on that side) and what a value above
# / below the allowed range most likely is (the unit mistakes a logger makes)
_RANGES = {
    "v_mps": ("m/s", (None, "v_max_mps"), "km/h? divide by 3.6; mph? multiply by 0.447", ""),
    "omega_radps": ("rad/s", (None, "omega_max_radps"), "rpm? multiply by 2 pi / 60 = 0.1047", ""),
    "tau_nm": ("N m", ("tau_min_nm", "tau_max_nm"),
               "not the engine's brake torque in N m (the wheels' or a motor-generator's?)",
               "not the engine's brake torque in N m (the wheels' or a motor-generator's?)"),
    "t_amb_c": ("C", ("t_amb_min_c", "t_amb_max_c"), "kelvin? subtract 273.15", "kelvin? subtract 273.15"),
    "t_cat_c": ("C", ("t_cat_min_c", "t_cat_max_c"), "kelvin? subtract 273.15", ""),
}


def check_plausible(d: pd.DataFrame, name: str, checks) -> None:
    """Units and ranges a logged drive must have (``checks``: the config's DriveChecks): the
    sampling step, every column within its unit's range and the engine's limits, the engine's
    speed while it runs. The first problem found stops with a message naming the column, its
    values, what is allowed (and the config key) and the unit it looks like."""
    dt = float(np.median(np.diff(d["t_s"].to_numpy(float))))
    if not checks.dt_min_s <= dt <= checks.dt_max_s:
        hint = ("t_s looks like it is not in seconds (kiloseconds?)" if dt < checks.dt_min_s
                else "t_s looks like it is not in seconds (milliseconds?), or the log is too coarse")
        raise DriveError(f"{name}: median sampling step {dt:.6g} s outside the allowed "
                         f"{checks.dt_min_s}..{checks.dt_max_s} s: {hint}")
    for col, (unit, (lo_key, hi_key), hint_hi, hint_lo) in _RANGES.items():
        lo = 0.0 if lo_key is None else float(getattr(checks, lo_key))
        hi = float(getattr(checks, hi_key))
        a, b = float(d[col].min()), float(d[col].max())
        if a < lo or b > hi:
            # temperatures: kelvin shows as a shift up, even when only the low end is out
            hint = hint_hi if b > hi or (unit == "C" and a > 200) else hint_lo
            keys = "/".join(f"catalyst_id.fit.checks.{k}" for k in (lo_key, hi_key) if k)
            raise DriveError(f"{name}: column {col!r} spans {a:.1f}..{b:.1f} {unit}, outside the allowed "
                             f"{lo:g}..{hi:g} {unit} ({keys})" + (f": {hint}" if hint else ""))
    on = d["engine_on"].to_numpy() > 0.5
    if on.any():
        med = float(np.median(d["omega_radps"].to_numpy(float)[on]))
        if med < checks.omega_on_median_min_radps:
            raise DriveError(f"{name}: column 'omega_radps' has a median of {med:.1f} rad/s while engine_on = 1, "
                             f"below the allowed {checks.omega_on_median_min_radps:g} rad/s "
                             "(catalyst_id.fit.checks.omega_on_median_min_radps): rev/s (Hz)? multiply by "
                             "2 pi; or engine_on is not the engine's state")


def read_drive(path: str | Path, checks=None) -> pd.DataFrame:
    """Read and validate one logged drive (``.parquet`` or ``.csv``); with ``checks`` (the
    config's DriveChecks) also its sampling step and temperature ranges."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"logged drive {str(path)!r} does not exist")
    suffix = path.suffix.lower()
    if suffix == ".parquet":
        try:
            df = pd.read_parquet(path)
        except Exception as err:  # pyarrow raises several types for corrupt files
            raise DriveError(f"cannot read parquet {str(path)!r}: {err}") from None
    elif suffix == ".csv":
        try:
            df = pd.read_csv(path)
        except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as err:
            raise DriveError(f"cannot read CSV {str(path)!r}: {err}; a logged drive needs a header "
                             f"row with {list(DRIVE_COLUMNS)} and one row per sample") from None
        if "engine_on" in df.columns and df["engine_on"].dtype == object:
            low = df["engine_on"].astype(str).str.strip().str.lower()
            mapping = {"true": 1.0, "false": 0.0, "1": 1.0, "0": 0.0, "1.0": 1.0, "0.0": 0.0}
            if low.isin(list(mapping)).all():
                df["engine_on"] = low.map(mapping)
    else:
        raise DriveError(f"logged drive {str(path)!r}: suffix {path.suffix!r} not supported; "
                         "allowed .parquet or .csv")
    out = check_drive(df, str(path))
    if checks is not None:
        check_plausible(out, str(path), checks)
    return out


# --- Eq. 6 as a linear-in-parameters model ----------------------------------------------------

def catalyst_from_vector(theta: Sequence[float]) -> Catalyst:
    return Catalyst(**{k: float(v) for k, v in zip(PARAM_NAMES, theta, strict=True)})


def vector_from_catalyst(cat: Catalyst) -> np.ndarray:
    return np.array([getattr(cat, k) for k in PARAM_NAMES], float)


def _eq6(theta, t_cat, t_amb, v, omega, tau, on):
    """``catalyst_derivative`` with parameter vector ``theta`` (only p.catalyst is read)."""
    p = SimpleNamespace(catalyst=SimpleNamespace(**dict(zip(PARAM_NAMES, theta)), off_floor_band_c=None))
    return catalyst_derivative(p, t_cat, t_amb, v, omega, tau, on)


def regressors(t_cat, t_amb, v, omega, tau, on) -> np.ndarray:
    """phi (n x 10) with T_cat' = phi . theta, from Eq. 6 as implemented (unit parameter vectors)."""
    eye = np.eye(len(PARAM_NAMES))
    cols = [np.broadcast_to(_eq6(e, t_cat, t_amb, v, omega, tau, on), np.shape(t_cat))
            for e in eye]
    return np.column_stack(cols).astype(float)


def _inputs(d: pd.DataFrame):
    return (d["t_amb_c"].to_numpy(float), d["v_mps"].to_numpy(float),
            d["omega_radps"].to_numpy(float), d["tau_nm"].to_numpy(float),
            d["engine_on"].to_numpy(float))


def simulate_eq6(theta: Sequence[float], drive: pd.DataFrame, t_cat0_c: float | None = None) -> np.ndarray:
    """Predicted T_cat at every sample, from ``t_cat0_c`` (default: the first measured value).

    With the inputs held over each interval, Eq. 6 is T' = lam (T - T_amb) + c with constant lam, c,
    so each step is solved exactly: T_{k+1} = T_amb + (T_k - T_amb) e^{lam dt} + c (e^{lam dt} - 1)/lam.
    lam and c are evaluated through ``catalyst_derivative`` (c at T = T_amb, lam as its slope)."""
    t_amb, v, omega, tau, on = _inputs(drive)
    t = drive["t_s"].to_numpy(float)
    c = _eq6(theta, t_amb, t_amb, v, omega, tau, on)
    lam = _eq6(theta, t_amb + 1.0, t_amb, v, omega, tau, on) - c
    dt = np.diff(t)
    lam, c, ta = lam[:-1], c[:-1], t_amb[:-1]
    with np.errstate(over="ignore", invalid="ignore"):
        decay = np.exp(lam * dt)
        small = np.abs(lam * dt) < 1e-8
        gain = np.where(small, dt * (1 + 0.5 * lam * dt), np.expm1(lam * dt) / np.where(small, 1.0, lam))
    drive_term = c * gain
    out = np.empty(len(t))
    x = float(drive["t_cat_c"].iloc[0]) if t_cat0_c is None else float(t_cat0_c)
    out[0] = x
    xs = [x]
    for a_k, d_k, b_k in zip(ta.tolist(), decay.tolist(), drive_term.tolist()):  # sequential
        x = a_k + (x - a_k) * d_k + b_k
        xs.append(x)
    out[:] = xs
    return out


# --- fitting ----------------------------------------------------------------------------------

def _bounds_arrays(bounds: Bounds) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([-np.inf if getattr(bounds, k).lo is None else getattr(bounds, k).lo
                   for k in PARAM_NAMES])
    hi = np.array([np.inf if getattr(bounds, k).hi is None else getattr(bounds, k).hi
                   for k in PARAM_NAMES])
    return lo, hi


def equation_error_rows(drive: pd.DataFrame, window_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows (A, y) of the windowed trapezoidal derivative form for one drive."""
    t_amb, v, omega, tau, on = _inputs(drive)
    t = drive["t_s"].to_numpy(float)
    temp = drive["t_cat_c"].to_numpy(float)
    dt = np.diff(t)
    t_mid = 0.5 * (temp[:-1] + temp[1:])
    phi = regressors(t_mid, t_amb[:-1], v[:-1], omega[:-1], tau[:-1], on[:-1]) * dt[:, None]
    dy = np.diff(temp)
    n = len(dt)
    starts = np.arange(0, n, window_steps)
    a = np.add.reduceat(phi, starts, axis=0)
    y = np.add.reduceat(dy, starts)
    return a, y


@dataclass
class FitResult:
    theta: np.ndarray
    method: str
    drives: list[str]
    n_samples: int
    rms_c: float                               # rms output (simulation) error over the fit drives
    details: dict = field(default_factory=dict)

    @property
    def catalyst(self) -> Catalyst:
        return catalyst_from_vector(self.theta)

    def as_dict(self) -> dict:
        return {"method": self.method, "drives": self.drives, "n_samples": self.n_samples,
                "rms_output_error_c": self.rms_c,
                "params": dict(zip(PARAM_NAMES, map(float, self.theta))), **self.details}


def _require_excitation(drives: Sequence[pd.DataFrame], names: Sequence[str]) -> None:
    on = np.concatenate([d["engine_on"].to_numpy(float)[:-1] for d in drives])
    if on.sum() < len(PARAM_NAMES):
        raise DriveError(f"identification drives {list(names)} have {int(on.sum())} engine-on "
                         "samples; a1..a8 need at least 10 (more in practice, over varied speed/torque)")
    if (1 - on).sum() < 2:
        raise DriveError(f"identification drives {list(names)} have {int((1 - on).sum())} engine-off "
                         "samples; b1, b2 need at least 2 (more in practice, over varied T_cat)")


def fit_equation_error(drives: Sequence[pd.DataFrame], cfg: FitConfig,
                       names: Sequence[str] | None = None) -> FitResult:
    """Constrained linear least squares on the windowed derivative form."""
    names = list(names or [f"drive{i}" for i in range(len(drives))])
    if not drives:
        raise DriveError("no identification drives given")
    _require_excitation(drives, names)
    rows = [equation_error_rows(d, cfg.window_steps) for d in drives]
    a = np.vstack([r[0] for r in rows])
    y = np.concatenate([r[1] for r in rows])
    scale = np.linalg.norm(a, axis=0)
    dead = [PARAM_NAMES[j] for j in np.flatnonzero(scale == 0)]
    if dead:
        raise DriveError(f"identification drives {names}: parameters {dead} have no excitation "
                         "(their regressor is zero on every sample)")
    lo, hi = _bounds_arrays(cfg.bounds)
    a_s = a / scale
    res = lsq_linear(a_s, y, bounds=(lo * scale, hi * scale), method="bvls", tol=1e-12,
                     lsmr_tol=None, max_iter=None)
    theta = res.x / scale
    sv = np.linalg.svd(a_s, compute_uv=False)
    active = [PARAM_NAMES[j] for j in np.flatnonzero(res.active_mask)]
    rms = _rms_output_error(theta, drives)
    log.info("equation error fit: %d rows, cond %.3g, active bounds %s, rms output error %.2f C",
             len(y), sv[0] / sv[-1], active, rms)
    return FitResult(theta, "equation_error", names, int(sum(len(d) for d in drives)), rms,
                     {"equation_error": {"rows": int(len(y)), "window_steps": cfg.window_steps,
                                         "condition_number": float(sv[0] / sv[-1]),
                                         "active_bounds": active,
                                         "rms_residual_c": float(np.sqrt(np.mean(res.fun ** 2))),
                                         "status": int(res.status)}})


def _rms_output_error(theta, drives: Sequence[pd.DataFrame]) -> float:
    err = np.concatenate([simulate_eq6(theta, d) - d["t_cat_c"].to_numpy(float) for d in drives])
    return float(np.sqrt(np.mean(err ** 2))) if np.all(np.isfinite(err)) else math.inf


def parameter_scale(drives: Sequence[pd.DataFrame]) -> np.ndarray:
    """Natural size of each parameter: 1 / rms of its regressor over the drives (C/s per unit of
    the parameter), i.e. the change of each parameter that moves T_cat' by ~1 C/s."""
    rows = [regressors(d["t_cat_c"].to_numpy(float), *_inputs(d)) for d in drives]
    rms = np.sqrt(np.mean(np.vstack(rows) ** 2, axis=0))
    return 1.0 / np.where(rms > 0, rms, 1.0)


def fit_output_error(drives: Sequence[pd.DataFrame], cfg: FitConfig, theta0: np.ndarray,
                     names: Sequence[str] | None = None) -> FitResult:
    """Simulation-error least squares from ``theta0`` (each drive simulated from its first sample),
    in parameters scaled by :func:`parameter_scale`."""
    names = list(names or [f"drive{i}" for i in range(len(drives))])
    lo, hi = _bounds_arrays(cfg.bounds)
    scale = parameter_scale(drives)
    z_lo, z_hi = lo / scale, hi / scale
    # trf needs a start strictly inside the bounds: move it 1e-6 (scaled units) off an active bound
    z0 = np.clip(np.asarray(theta0, float) / scale, z_lo + 1e-6, z_hi - 1e-6)
    narrow = z_lo + 1e-6 > z_hi - 1e-6          # a bound interval narrower than the nudge
    z0[narrow] = 0.5 * (z_lo[narrow] + z_hi[narrow])
    meas = [d["t_cat_c"].to_numpy(float) for d in drives]
    n_eval = 0

    def resid(z):
        nonlocal n_eval
        n_eval += 1
        theta = z * scale
        r = np.concatenate([simulate_eq6(theta, d) - y for d, y in zip(drives, meas)])
        return np.where(np.isfinite(r), r, 1e6)

    res = least_squares(resid, z0, bounds=(z_lo, z_hi), method="trf", x_scale=1.0,
                        ftol=cfg.tol, xtol=cfg.tol, gtol=cfg.tol, max_nfev=cfg.max_nfev)
    theta = res.x * scale
    rms = _rms_output_error(theta, drives)
    log.info("output error fit: %d evaluations, status %d (%s), rms %.3f C", n_eval, res.status,
             res.message, rms)
    return FitResult(theta, "output_error", names, int(sum(len(d) for d in drives)), rms,
                     {"output_error": {"nfev": int(res.nfev), "status": int(res.status),
                                       "message": str(res.message),
                                       "active_bounds": [PARAM_NAMES[j] for j in
                                                         np.flatnonzero(res.active_mask)]}})


def identify(drives: Sequence[pd.DataFrame], cfg: FitConfig,
             names: Sequence[str] | None = None) -> FitResult:
    """Fit Eq. 6 by the configured method; ``both`` keeps the output-error result and records the
    equation-error one in ``details``."""
    names = list(names or [f"drive{i}" for i in range(len(drives))])
    drives = [check_drive(d, n) for d, n in zip(drives, names, strict=True)]
    eq = fit_equation_error(drives, cfg, names)
    if cfg.method == "equation_error":
        return eq
    oe = fit_output_error(drives, cfg, eq.theta, names)
    oe.details["equation_error"] = {**eq.details["equation_error"],
                                    "params": dict(zip(PARAM_NAMES, map(float, eq.theta))),
                                    "rms_output_error_c": eq.rms_c}
    if cfg.method == "both":
        oe.method = "both (output error from the equation-error start)"
    return oe


# --- parameter file ---------------------------------------------------------------------------

def params_yaml(cat: Catalyst, header: Iterable[str] = ()) -> str:
    """The ``catalyst:`` block of a vehicle file (conf/vehicle/*.yaml), with comment header."""
    lines = [f"# {h}" for h in header]
    lines.append("catalyst:                   # Eq. 6 (omega rad/s, tau N m, V m/s, T C)")
    for k in PARAM_NAMES:
        lines.append(f"  {k}: {float(getattr(cat, k))!r}")
    return "\n".join(lines) + "\n"


def write_params(cat: Catalyst, path: str | Path, header: Iterable[str] = ()) -> Path:
    return atomic_write_text(params_yaml(cat, header), path)


def hydra_overrides(cat: Catalyst) -> list[str]:
    """Command-line overrides that load these parameters into the composed vehicle config."""
    return [f"vehicle.catalyst.{k}={float(getattr(cat, k))!r}" for k in PARAM_NAMES]


def load_params(path: str | Path) -> Catalyst:
    """Read a parameter file written by :func:`write_params` (or any YAML with a ``catalyst:``
    block of a1..a8, b1, b2)."""
    from omegaconf import OmegaConf

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"catalyst parameter file {str(path)!r} does not exist")
    data = OmegaConf.to_container(OmegaConf.load(path))
    if not isinstance(data, dict) or "catalyst" not in data:
        raise ValueError(f"{str(path)!r}: expected a top-level 'catalyst:' block with "
                         f"{', '.join(PARAM_NAMES)}")
    try:
        return Catalyst.model_validate(data["catalyst"])
    except Exception as err:
        raise ValueError(f"{str(path)!r}: invalid catalyst block: {err}") from None
