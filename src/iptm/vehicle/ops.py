"""Math that works on floats, numpy arrays and CasADi symbols alike.

Each physical model is written once against these helpers. ``smooth=None`` gives the true
switching (``max``, ``if_else``) used by the plant; ``smooth=eps > 0`` replaces the kinks by
C-infinity approximations (softplus / logistic of width ``eps`` in the argument's unit) for
gradient-based optimisation in the MPC.
"""
from __future__ import annotations

import bisect
import math
from typing import Any, Sequence

import casadi as ca
import numpy as np

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)
# Python and numpy scalars take plain-Python fast paths (same values, no array machinery): the
# plant evaluates every model on scalars several times per step.
_SCALARS = (float, int, np.floating)


def is_symbolic(x: Any) -> bool:
    return isinstance(x, _CASADI_TYPES)


def sqrt(x):
    if isinstance(x, _SCALARS):
        return math.sqrt(x) if x >= 0 else math.nan
    return ca.sqrt(x) if is_symbolic(x) else np.sqrt(x)


def exp(x):
    if isinstance(x, _SCALARS):
        return math.exp(x) if x < 709.0 else math.inf
    return ca.exp(x) if is_symbolic(x) else np.exp(x)


def log(x):
    if isinstance(x, _SCALARS):
        return math.log(x) if x > 0 else (-math.inf if x == 0 else math.nan)
    return ca.log(x) if is_symbolic(x) else np.log(x)


def log1p_exp(x):
    """log(1 + e^x), overflow-safe for numpy."""
    if is_symbolic(x):
        return ca.log1p(ca.exp(-ca.fabs(x))) + ca.fmax(x, 0)
    return np.logaddexp(0.0, x)


def relu(x, smooth: float | None = None):
    """max(x, 0); smooth: eps * log(1 + exp(x / eps)) (error <= eps*ln2 at x = 0)."""
    if smooth:
        return smooth * log1p_exp(x / smooth)
    if isinstance(x, _SCALARS):
        return x if not x < 0 else 0.0     # NaN passes through, as np.maximum does
    return ca.fmax(x, 0) if is_symbolic(x) else np.maximum(x, 0.0)


def step(x, smooth: float | None = None):
    """Heaviside 1[x > 0]; smooth: logistic of width eps."""
    if smooth:
        z = x / smooth
        return 0.5 * (1 + (ca.tanh(z / 2) if is_symbolic(z) else np.tanh(z / 2)))
    if is_symbolic(x):
        return ca.if_else(x > 0, 1.0, 0.0)
    return np.where(np.asarray(x) > 0, 1.0, 0.0) if np.ndim(x) else float(x > 0)


def clip(x, lo, hi, smooth: float | None = None):
    """min(max(x, lo), hi) through two relus (smooth when asked)."""
    return lo + relu(x - lo, smooth) - relu(x - hi, smooth)


def piecewise_linear(x, xs: Sequence[float], ys: Sequence[float], smooth: float | None = None):
    """Piecewise-linear interpolant through (xs, ys), extrapolated linearly beyond both ends,
    written as a sum of ramps so that it is one expression for every backend:
    y = y0 + s0 (x - x0) + sum_k (s_k - s_{k-1}) max(x - x_k, 0)."""
    if smooth is None and not is_symbolic(x):
        return _interp_extrapolate(x, xs, ys)
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    slopes = np.diff(ys) / np.diff(xs)
    y = ys[0] + slopes[0] * (x - xs[0])
    for k in range(1, len(slopes)):
        y = y + (slopes[k] - slopes[k - 1]) * relu(x - xs[k], smooth)
    return y


def _interp_extrapolate(x, xs, ys):
    """Numeric fast path of piecewise_linear (same values): np.interp with linear extrapolation."""
    if isinstance(x, _SCALARS):
        i = min(max(bisect.bisect_right(xs, x) - 1, 0), len(xs) - 2)
        x0, x1, y0, y1 = float(xs[i]), float(xs[i + 1]), float(ys[i]), float(ys[i + 1])
        return y0 + (y1 - y0) / (x1 - x0) * (x - x0)
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    xa = np.asarray(x, float)
    y = np.interp(xa, xs, ys)
    lo, hi = xa < xs[0], xa > xs[-1]
    y = np.where(lo, ys[0] + (ys[1] - ys[0]) / (xs[1] - xs[0]) * (xa - xs[0]), y)
    y = np.where(hi, ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (xa - xs[-1]), y)
    return float(y) if np.ndim(x) == 0 else y
