"""Deterministic dynamic programming: the fuel optimum of a whole known trip (SPEC section 10.1).

Problem (the MPC's, Eq. 7-12, with the whole trip known exactly and the plant itself as model)::

    min  sum_k fuel_k  +  L1 penalties (the MPC's weights) on the constraint violations of x_{k+1}
    s.t. x_{k+1} = plant step(x_k, u_k)       x = (SOC, T_cl, T_cat), 1 s steps
         0.4 <= SOC <= 0.8,  40 <= T_cl <= 90 C,  T_cat >= 250 C once it has reached 250 C,
         |SOC_N / SOC_init - 1| <= constraints.soc_end_rel_tol (terminal, same penalty form)

The control at every step is the engine request: off, or on at a power on a grid from 0 (idle)
to what the pack can still absorb (``p_trac + p_aux + p_chg_max``, capped by the engine's
maximum); the plant's own :func:`iptm.sim.plant.resolve_arrays` applies its switching and
limits and :func:`iptm.sim.plant.advance` integrates the step, both evaluated over the whole
state grid at once (numpy broadcasting): the DP's model is the plant, not a copy of it.

Backward recursion on a rectilinear grid of the three states (non-uniform in the temperatures:
fine near the constraints, coarser above), the value function interpolated in the next state.
The plant's SOC equation does not involve the temperatures and its thermal equations neither SOC
nor the battery power (checked against the joint plant step at the first step,
:meth:`DPProblem.check_coupling`), so one step splits: the next SOC over (SOC, control), and the
fuel and next (T_cl, T_cat) of each distinct resolved engine input over the full temperature
product (a model in which coolant and catalyst interact is exact). The backward step is then, per
control, a sparse operator along SOC (the stencil of each state's next SOC) followed by a sparse
operator along the flattened temperatures (the stencil of each next (T_cl, T_cat) of that engine
input): linear in every grid size. If a model change couples SOC and the temperatures, the joint
step over the whole product with pointwise interpolation is used instead (slower, logged).

Interpolation (``dp.interpolation``): linear per axis, or monotone cubic Hermite (pchip) on one
temperature axis. The temperatures move tenths of a degree per step, a fraction of a cell: linear
interpolation then smears the value function (numerical diffusion, first order in the spacing:
V_0 sat 7 % above its own policy on the bin 8 eco trip at a 2-4 C coolant spacing). Pchip is
third order where the value is smooth and never overshoots its nodes, so the minimum over the
controls cannot exploit a spurious dip (a plain cubic did, measured). Next states beyond the
grid are clamped for the interpolation (the penalties use the exact next state). The catalyst
floor's latch ("once it has reached 250 C") is a second value layer when the trip starts below
light-off.

The optimum fuel is what the DP policy achieves on the plant: :class:`DPPolicy` re-optimises the
control at the plant's actual state every step against the stored value functions (the state is
tracked exactly, never snapped to the grid), and is run by the ordinary plant loop
(:func:`iptm.sim.plant.simulate`). Its value (the objective of the trajectory it drives) is
reported beside V_0(x_0), the grid's estimate: their gap is the value function's own error.
"""
from __future__ import annotations

import logging
import resource
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from iptm.optimum.config import Axis, DPConfig
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, PlantState, advance, engine_outputs, resolve_arrays
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)


def axis_grid(lo: float, axis: Axis, refine: float = 1.0, nodes=()) -> np.ndarray:
    """Grid from ``lo``: spacing ``axis.step / refine`` up to ``axis.uniform_to`` (from ``lo`` when
    None), then growing by ``axis.growth`` per point up to ``axis.max`` (the last point is
    ``axis.max``). ``nodes`` inside the range become grid points (the kinks of the costs and
    models: constraint levels, the initial state, the terminal window), replacing the nearest
    regular point when closer than a quarter spacing."""
    if not axis.max > lo:
        raise ValueError(f"grid max={axis.max} must be above its lower end {lo}")
    pts, h = [float(lo)], axis.step / refine
    grow_from = lo if axis.uniform_to is None else axis.uniform_to
    while pts[-1] + 0.5 * h < axis.max:
        pts.append(pts[-1] + h)
        if pts[-1] >= grow_from - 1e-9:
            h *= axis.growth ** (1.0 / refine)
    pts[-1] = float(axis.max)
    g = list(pts)
    fixed = {g[0], g[-1]}
    for x in sorted({float(x) for x in nodes}):
        if not g[0] < x < g[-1] or x in fixed:
            continue
        i = int(np.argmin(np.abs(np.asarray(g) - x)))
        gap = (g[min(i + 1, len(g) - 1)] - g[max(i - 1, 0)]) / 2
        if abs(g[i] - x) < 0.25 * gap and g[i] not in fixed:
            g[i] = x
        else:
            g = sorted(g + [x])
        fixed.add(x)
    return np.asarray(g)


def _coolant_kinks(p: VehicleParams) -> list[float]:
    """Coolant temperatures where the plant's models switch (those the vehicle config has):
    the warm-engine end of alpha, the thermostat, the exhaust-heat valve's travel."""
    return [float(p.engine.alpha.t_warm_c), float(p.thermal.thermostat_c),
            float(p.thermal.ehr.t_open_start_c), float(p.thermal.ehr.t_open_full_c)]


def trip_demand_w(p: VehicleParams, v_mps: np.ndarray, dt_s: float) -> np.ndarray:
    """Bus traction demand of every step of a 1 Hz trace (what the plant hands its controller)."""
    v = np.asarray(v_mps, float)
    p_wheel = m.wheel_power_w(p, v[:-1], v[1:], dt_s)
    return np.asarray(m.traction_power_w(p, p_wheel)[0], float)


def control_grid(cfg: DPConfig, p: VehicleParams, demand_w: float) -> tuple[np.ndarray, np.ndarray]:
    """Engine requests of one step: (P_eng, on). First the engine off, then on at 0 (idle), then
    on at powers spaced ``p_eng_step_w / refine`` (growing by ``p_eng_growth``) up to the most the
    pack can absorb, ``demand + p_chg_max`` (the plant would cut more), capped at P_max."""
    top = min(p.engine.p_max_w, max(demand_w + p.battery.p_chg_max_w, 0.0))
    pts, h = [0.0], cfg.p_eng_step_w / cfg.refine
    while pts[-1] + 0.5 * h < top:
        pts.append(pts[-1] + h)
        h *= cfg.p_eng_growth ** (1.0 / cfg.refine)
    if top > 0:
        pts[-1] = top
    pe = np.concatenate([[0.0], pts])
    on = np.concatenate([[False], np.ones(len(pts), bool)])
    return pe, on


def unique_rows(pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(pairs, axis=0, return_inverse=True)`` for (n, 2) rows: the distinct rows in
    lexicographic order and each row's index among them, by a stable lexsort of the two columns
    (np.unique's structured-view sort of the rows was a tenth of the DP's time)."""
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    srt = pairs[order]
    new = np.ones(len(srt), bool)
    new[1:] = np.any(srt[1:] != srt[:-1], axis=1)
    inv = np.empty(len(pairs), np.intp)
    inv[order] = np.cumsum(new) - 1
    return srt[new], inv


def _locate(grid: np.ndarray, q):
    """Cell index and weight of the upper node for linear interpolation (clamped to the grid)."""
    qc = np.clip(q, grid[0], grid[-1])
    i = np.clip(np.searchsorted(grid, qc, side="right") - 1, 0, len(grid) - 2)
    w = (qc - grid[i]) / (grid[i + 1] - grid[i])
    return i, w


def pchip_slopes(v: np.ndarray, grid: np.ndarray, axis: int) -> np.ndarray:
    """Node derivatives of the monotone piecewise-cubic Hermite interpolant of ``v`` along
    ``axis`` (Fritsch and Butland 1984, as scipy.interpolate.PchipInterpolator): the weighted
    harmonic mean of the neighbouring secant slopes where they agree in sign, 0 where they do
    not (a local extremum), shape-preserving one-sided three-point values at the ends. The
    interpolant then stays within its cell's node values: no overshoot for the DP's minimum to
    exploit."""
    v = np.moveaxis(v, axis, -1)
    h = np.diff(grid)
    delta = np.diff(v, axis=-1) / h
    d = np.zeros_like(v)
    if len(grid) == 2:
        d[...] = delta
        return np.moveaxis(d, -1, axis)
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    dl, dr = delta[..., :-1], delta[..., 1:]
    same = (np.sign(dl) * np.sign(dr)) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        d[..., 1:-1] = np.where(same, (w1 + w2) / (w1 / dl + w2 / dr), 0.0)

    def end(h0, h1, m0, m1):
        e = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        e = np.where(np.sign(e) != np.sign(m0), 0.0, e)
        return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(e) > np.abs(3 * m0)), 3 * m0, e)
    d[..., 0] = end(h[0], h[1], delta[..., 0], delta[..., 1])
    d[..., -1] = end(h[-1], h[-2], delta[..., -1], delta[..., -2])
    return np.moveaxis(d, -1, axis)


def stencil(grid: np.ndarray, q, kind: str = "linear"):
    """Interpolation weights on a 1-D grid at queries ``q`` (clamped to the grid): ``linear``:
    the cell's two node values; ``pchip``: the cubic Hermite form on the cell's two node values
    and their :func:`pchip_slopes`. Returns (node indices, weights, channel) of shape
    q.shape + (m,): channel 0 weighs a node value, 1 a node slope."""
    i, w = _locate(grid, q)
    if kind == "linear":
        return np.stack([i, i + 1], axis=-1), np.stack([1.0 - w, w], axis=-1), np.zeros(i.shape + (2,), int)
    h = grid[i + 1] - grid[i]
    t2, t3 = w * w, w * w * w
    wts = np.stack([2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2, h * (t3 - 2 * t2 + w), h * (t3 - t2)], axis=-1)
    return np.stack([i, i + 1, i, i + 1], axis=-1), wts, np.broadcast_to(np.array([0, 0, 1, 1]), i.shape + (4,))


def augmented(V: np.ndarray, grids, kinds) -> np.ndarray:
    """The node data interpolation reads: V (Ns, Nc, Nt), and its slopes along the one axis
    interpolated ``pchip`` (if any) as a second channel: (channels, Ns, Nc, Nt)."""
    axes = [a for a, k in enumerate(kinds) if k == "pchip"]
    if not axes:
        return V[None]
    return np.stack([V, pchip_slopes(V, grids[axes[0]], axes[0]).astype(V.dtype)])


def interp3(U: np.ndarray, grids, s, c, t, kinds=("linear", "linear", "linear")) -> np.ndarray:
    """Interpolation at broadcastable query arrays (clamped) from node data ``U`` (Ns, Nc, Nt) or
    :func:`augmented` (channels, Ns, Nc, Nt): the tensor product of each axis's :func:`stencil`."""
    U = U[None] if U.ndim == 3 else U
    (i, wi, ci), (j, wj, cj), (l, wl, cl) = (stencil(g, q, k) for g, q, k in zip(grids, (s, c, t), kinds))
    shape = np.broadcast_shapes(i.shape[:-1], j.shape[:-1], l.shape[:-1])
    out = np.zeros(shape)
    for a in range(i.shape[-1]):
        for b in range(j.shape[-1]):
            for d in range(l.shape[-1]):
                ch = ci[..., a] + cj[..., b] + cl[..., d]
                out = out + wi[..., a] * wj[..., b] * wl[..., d] * U[ch, i[..., a], j[..., b], l[..., d]]
    return out


@dataclass
class DPSolution:
    grids: tuple[np.ndarray, np.ndarray, np.ndarray]   # SOC, T_cl (C), T_cat (C)
    values: list[np.ndarray]       # V_k, k = 0..N: arrays (layers, Ns, Nc, Nt); layer -1 = latched
    demand_w: np.ndarray           # bus traction demand per step
    latched0: bool                 # catalyst floor active from the start
    value0_g: float                # V_0(x_0): the grid's estimate of the optimum (fuel + penalties)
    stats: dict = field(default_factory=dict)


class DPProblem:
    """The DP of one trip: grids, stage costs, the backward recursion, and the policy."""

    def __init__(self, vehicle: VehicleParams, conditions: Conditions, constraints: Constraints,
                 plant: PlantSettings, cfg: DPConfig, v_mps):
        self.p, self.cond, self.c, self.plant, self.cfg = vehicle, conditions, constraints, plant, cfg
        self.v = np.asarray(v_mps, float)
        self.dt = plant.dt_s
        self.p_aux = float(m.aux_power_w(vehicle, conditions.heating))
        self.demand = trip_demand_w(vehicle, self.v, self.dt)
        c, r = constraints, cfg.refine
        soc0 = conditions.soc0
        self.soc_range = (c.soc_min, c.soc_max)
        if cfg.soc_band is not None:  # documented reduction: the grid covers SOC_0 +- band only
            self.soc_range = (max(c.soc_min, soc0 - cfg.soc_band), min(c.soc_max, soc0 + cfg.soc_band))
        soc_hi = Axis(step=cfg.soc_step, growth=1.0, max=self.soc_range[1])
        tol = c.soc_end_rel_tol
        self.soc_end = (soc0 * (1 - tol), soc0 * (1 + tol))
        self.grids = (axis_grid(self.soc_range[0], soc_hi, r, nodes=(soc0, *self.soc_end)),
                      axis_grid(min(c.t_cl_min_c, conditions.t_cl0_c), cfg.t_cl, r,
                                nodes=(conditions.t_cl0_c, c.t_cl_min_c, c.t_cl_max_c,
                                       *_coolant_kinks(vehicle))),
                      axis_grid(min(c.t_cat_min_c, conditions.t_cat0_c), cfg.t_cat, r,
                                nodes=(conditions.t_cat0_c, c.t_cat_min_c)))
        self.latched0 = conditions.t_cat0_c >= c.t_cat_min_c - 1e-9
        self.dtype = np.dtype(cfg.dtype)
        self.kinds = (cfg.interpolation.soc, cfg.interpolation.t_cl, cfg.interpolation.t_cat)
        self._split = self.check_coupling()
        if not self._split:
            log.warning("DP: the plant step couples SOC and the temperatures: evaluating it over the "
                        "whole grid product (slower)")

    def interp(self, V: np.ndarray, s, c, t) -> np.ndarray:
        """V (Ns, Nc, Nt) at states (broadcastable arrays), as the backward recursion interpolates."""
        return interp3(augmented(V, self.grids, self.kinds), self.grids, s, c, t, self.kinds)

    # --- costs ----------------------------------------------------------------------------------

    def _pen_soc(self, s):
        """SOC outside [soc_min, soc_max], or outside the grid's band when ``soc_band`` narrows
        it (the band is then a constraint of the reduced problem: it must not bind, which the
        gap table checks; without the penalty the clamped value function would make leaving
        the band look free)."""
        lo, hi = self.soc_range
        return self.cfg.penalties.soc_g * (np.maximum(lo - s, 0.0) + np.maximum(s - hi, 0.0))

    def _pen_cl(self, t):
        c, pen = self.c, self.cfg.penalties
        return pen.t_cl_g_per_c * (np.maximum(c.t_cl_min_c - t, 0.0) + np.maximum(t - c.t_cl_max_c, 0.0))

    def _pen_cat(self, t):
        return self.cfg.penalties.t_cat_g_per_c * np.maximum(self.c.t_cat_min_c - t, 0.0)

    def _pen_end(self, s):
        """The terminal window's penalty (SOC_N outside SOC_init x (1 +- soc_end_rel_tol))."""
        lo, hi = self.soc_end
        return self.cfg.penalties.soc_end_g * (np.maximum(lo - s, 0.0) + np.maximum(s - hi, 0.0))

    def terminal_value(self) -> np.ndarray:
        s = self.grids[0]
        vt = self._pen_end(s)
        shape = (len(s), len(self.grids[1]), len(self.grids[2]))
        return np.broadcast_to(vt[:, None, None], shape).astype(self.dtype)

    # --- one step over the grid, through the plant ------------------------------------------------

    def _backward_step(self, k: int, v_next: np.ndarray) -> np.ndarray:
        if not self._split:
            return self._backward_step_joint(k, v_next)
        S, C, T = self.grids
        ns, nc, nt = len(S), len(C), len(T)
        nct = nc * nt
        dt = self.dtype
        pe, _, sn, uniq, inv = self.soc_transitions(k, S)
        fuel, cn, tn = self.thermal_transitions(k, uniq, C, T)                 # (Nq, Nc, Nt)
        nq, nu = len(uniq), sn.shape[1]
        cn, tn = cn.reshape(nq, nct), tn.reshape(nq, nct)
        # interpolation in (T_cl, T_cat) of every distinct engine input: the tensor product of
        # the axes' stencils on the flattened temperature grid (a sparse operator per input)
        k_s, k_c, k_t = self.kinds
        j, wj, cj = stencil(C, cn, k_c)                                      # (Nq, Nct, m_c)
        l, wl, cl = stencil(T, tn, k_t)                                      # (Nq, Nct, m_t)
        nnz = j.shape[-1] * l.shape[-1]
        ind = ((cj[..., :, None] + cl[..., None, :]) * nct + j[..., :, None] * nt + l[..., None, :]).reshape(nq, nct * nnz)
        dat = (wj[..., :, None] * wl[..., None, :]).reshape(nq, nct * nnz).astype(dt)
        ptr_t = np.arange(0, nnz * nct + 1, nnz)
        stage = (fuel.reshape(nq, nct) + self._pen_cl(cn)).astype(dt)        # (Nq, Nct)
        pen_cat = self._pen_cat(tn).astype(dt)
        lit = tn >= self.c.t_cat_min_c - 1e-9
        pen_s = self._pen_soc(sn).astype(dt)                                  # (Ns, Nu)
        i, w, _ = stencil(S, sn, k_s)                                        # (Ns, Nu, m_s)
        w = w.astype(dt)
        m_s = i.shape[-1]
        n_layers = v_next.shape[0]
        # node data per layer: values (and the pchip axis's slopes) side by side, (Ns, ch * Nct)
        v2 = [np.ascontiguousarray(np.moveaxis(augmented(v, self.grids, self.kinds), 0, 1).reshape(ns, -1), dtype=dt)
              for v in v_next]
        n_col = v2[0].shape[1]
        # the minimum over controls, held temperature-major (layers, Nct, Ns): the temperature
        # operator's products come out in that layout, so every elementwise step reads memory
        # in order; transposed once at the end
        out = np.full((n_layers, nct, ns), np.inf, dt)
        ptr_s = np.arange(0, m_s * ns + 1, m_s)
        rows_all = np.arange(ns)
        # one CSR object per operator shape, its data and column indices swapped per control and
        # engine input (the same arrays scipy would hold: the products are bitwise those of a
        # freshly built matrix); building ~160 matrices a step spent a quarter of the DP's time
        # in scipy's format checks
        w_u = np.ascontiguousarray(np.moveaxis(w, 1, 0)).reshape(nu, ns * m_s)   # per control, row-major
        i_u = np.ascontiguousarray(np.moveaxis(i, 1, 0)).reshape(nu, ns * m_s).astype(np.int32)
        ind32 = ind.astype(np.int32)
        s_op = sp.csr_matrix((w_u[0], i_u[0], ptr_s), shape=(ns, ns))
        m_t = sp.csr_matrix((dat[0], ind32[0], ptr_t), shape=(nct, n_col))
        stage_t, pen_cat_t, lit_t = stage[..., None], pen_cat[..., None], lit[..., None]   # (Nq, Nct, 1)
        for u in range(nu):
            # SOC first: the rows of V at every state's next SOC (its stencil's nodes)
            s_op.data, s_op.indices = w_u[u], i_u[u]
            a = [s_op @ v for v in v2]                                        # (Ns, Nct) per layer
            qs = inv[:, u]
            groups = [(int(qs[0]), rows_all)] if np.all(qs == qs[0]) else \
                [(int(q), np.flatnonzero(qs == q)) for q in np.unique(qs)]
            for q, rows in groups:
                # every row one input (the usual case): views and in-place minima instead of
                # fancy-indexed copies (the same operations on the same numbers: bitwise equal)
                sel = slice(None) if rows is rows_all else rows
                m_t.data, m_t.indices = dat[q], ind32[q]
                w1 = m_t @ a[-1][sel].T
                w1 += stage_t[q]                                               # (Nct, rows)
                extra = pen_s[sel, u][None, :]
                c1 = w1 + pen_cat_t[q]
                c1 += extra
                cand = [c1]                                                    # latched layer
                if n_layers == 2:   # not lit yet: no floor; latched where the next T_cat reaches it
                    w0 = m_t @ a[0][sel].T
                    w0 += stage_t[q]
                    c0 = np.where(lit_t[q], w1, w0)
                    c0 += extra
                    cand.insert(0, c0)
                for lay, c_ in enumerate(cand):
                    if rows is rows_all:
                        np.minimum(out[lay], c_, out=out[lay])
                    else:
                        out[lay][:, rows] = np.minimum(out[lay][:, rows], c_)
        return np.ascontiguousarray(out.transpose(0, 2, 1)).reshape(n_layers, ns, nc, nt)

    def _backward_step_joint(self, k: int, v_next: np.ndarray) -> np.ndarray:
        """The backward step over the whole grid product (a model change coupled SOC and the
        temperatures): the plant step at every (state, control), trilinear interpolation."""
        S, C, T = self.grids
        ns, nc, nt = len(S), len(C), len(T)
        dt = self.dtype
        _, _, fuel, sn, cn, tn = self.joint(k, S[:, None, None, None], C[None, None, :, None],
                                            T[None, None, None, :])
        nu = np.shape(sn)[1]
        full = (ns, nu, nc, nt)
        sn, cn, tn, fuel = (np.broadcast_to(x, full) for x in (sn, cn, tn, fuel))
        stage = (fuel + self._pen_cl(cn) + self._pen_soc(sn)).astype(dt)
        w1 = interp3(augmented(v_next[-1], self.grids, self.kinds), self.grids, sn, cn, tn, self.kinds).astype(dt)
        layers = []
        for lay in range(v_next.shape[0]):
            if lay == v_next.shape[0] - 1:
                q = w1 + stage + self._pen_cat(tn).astype(dt)
            else:
                w0 = interp3(augmented(v_next[0], self.grids, self.kinds), self.grids, sn, cn, tn,
                             self.kinds).astype(dt)
                q = np.where(tn >= self.c.t_cat_min_c - 1e-9, w1, w0) + stage
            layers.append(q.min(axis=1))
        return np.stack(layers)

    def soc_transitions(self, k: int, soc: np.ndarray):
        """Controls of step k, the plant's next SOC at every (SOC, control), and the distinct
        resolved engine inputs: (p_eng req, on req, soc_next (Ns, Nu), engine inputs (Nq, 2) =
        (p_eng, on), index (Ns, Nu) of each (SOC, control)'s input). Temperatures are placeholders:
        exact while the plant's SOC equation does not involve them (see :meth:`check_coupling`)."""
        pe, on = control_grid(self.cfg, self.p, float(self.demand[k] + self.p_aux))
        s2 = np.asarray(soc, float)[:, None]
        r = resolve_arrays(self.p, self.plant, pe[None, :], on[None, :], self.demand[k], self.p_aux, s2)
        shape = (len(s2), len(pe))
        p_eng, e_on, p_bat = (np.broadcast_to(r[n], shape) for n in ("p_eng_w", "engine_on", "p_bat_w"))
        x0 = (self.cond.t_cl0_c, self.cond.t_cat0_c)
        omega, tau, fuel = engine_outputs(self.p, p_eng, e_on, x0[0])
        (sn, _, _), _ = advance(self.p, self.plant, s2, x0[0], x0[1], p_eng, p_bat, e_on, fuel, omega, tau,
                                self.v[k], self.cond.t_amb_c, self.cond.heating)
        pairs = np.stack([p_eng.ravel(), e_on.ravel().astype(float)], axis=1)
        uniq, inv = unique_rows(pairs)
        return pe, on, np.broadcast_to(sn, shape), uniq, inv.reshape(shape)

    def thermal_transitions(self, k: int, uniq: np.ndarray, tcl: np.ndarray, tcat: np.ndarray):
        """Fuel (g over the step), next T_cl and next T_cat of each distinct engine input at every
        (T_cl, T_cat): arrays (Nq, Nc, Nt). SOC and the battery power are placeholders (exact
        while the thermal equations do not involve them). Over the full temperature product, so
        a model in which the coolant and the catalyst interact is handled exactly."""
        ue, uo = uniq[:, 0][:, None, None], uniq[:, 1][:, None, None] > 0.5
        tcl3, tcat3 = np.reshape(tcl, (1, -1, 1)), np.reshape(tcat, (1, 1, -1))
        omega, tau, fuel = engine_outputs(self.p, ue, uo, tcl3)
        pb_dummy = self.demand[k] + self.p_aux - ue
        (_, cn, tn), _ = advance(self.p, self.plant, self.cond.soc0, tcl3, tcat3, ue, pb_dummy, uo,
                                 fuel, omega, tau, self.v[k], self.cond.t_amb_c, self.cond.heating)
        full = (len(uniq), tcl3.shape[1], tcat3.shape[2])
        return tuple(np.ascontiguousarray(np.broadcast_to(x, full)) for x in (fuel * self.dt, cn, tn))

    def joint(self, k: int, soc, tcl, tcat):
        """The plant step of every control of step k at states broadcast in the layout (soc,
        control, t_cl, t_cat), evaluated jointly: (p_eng req, on req, fuel_g, soc_n, t_cl_n, t_cat_n)."""
        pe, on = control_grid(self.cfg, self.p, float(self.demand[k] + self.p_aux))
        pe4, on4 = pe[None, :, None, None], on[None, :, None, None]
        r = resolve_arrays(self.p, self.plant, pe4, on4, self.demand[k], self.p_aux, soc)
        omega, tau, fuel = engine_outputs(self.p, r["p_eng_w"], r["engine_on"], tcl)
        (sn, cn, tn), _ = advance(self.p, self.plant, soc, tcl, tcat, r["p_eng_w"], r["p_bat_w"],
                                  r["engine_on"], fuel, omega, tau, self.v[k], self.cond.t_amb_c,
                                  self.cond.heating)
        return pe, on, fuel * self.dt, np.asarray(sn), np.asarray(cn), np.asarray(tn)

    def check_coupling(self, k: int = 0, n_sample: int = 7, tol: float = 1e-9) -> bool:
        """True if the split evaluation (:meth:`soc_transitions`, :meth:`thermal_transitions`)
        equals the joint plant step at sample states of step k (every control)."""
        rng = np.random.default_rng(0)
        S, C, T = self.grids
        pick = lambda g: g[np.sort(rng.choice(len(g), min(n_sample, len(g)), replace=False))]
        soc, tcl, tcat = pick(S), pick(C), pick(T)
        _, _, fuel, sn, cn, tn = self.joint(k, soc[:, None, None, None], tcl[None, None, :, None],
                                            tcat[None, None, None, :])
        _, _, sn2, uniq, inv = self.soc_transitions(k, soc)
        fuel2, cn2, tn2 = self.thermal_transitions(k, uniq, tcl, tcat)
        full = (len(soc), sn2.shape[1], len(tcl), len(tcat))
        split = (fuel2[inv], np.broadcast_to(sn2[:, :, None, None], full), cn2[inv], tn2[inv])
        return all(np.allclose(np.broadcast_to(x, full), y, rtol=0, atol=tol)
                   for x, y in zip((fuel, sn, cn, tn), split))

    # --- the recursion --------------------------------------------------------------------------

    def solve(self) -> DPSolution:
        t0, c0 = time.perf_counter(), time.process_time()
        n = len(self.demand)
        vt = self.terminal_value()
        n_layers = 1 if self.latched0 else 2
        values: list[np.ndarray] = [None] * (n + 1)  # type: ignore[list-item]
        values[n] = np.stack([vt] * n_layers)
        for k in range(n - 1, -1, -1):
            values[k] = self._backward_step(k, values[k + 1])
            if (n - k) % 100 == 0:
                log.info("DP backward step %d/%d (%.1f s)", n - k, n, time.perf_counter() - t0)
        S, C, T = self.grids
        x0 = (self.cond.soc0, self.cond.t_cl0_c, self.cond.t_cat0_c)
        v0 = float(self.interp(values[0][-1 if self.latched0 else 0], *x0))
        stats = {"dp_solve_s": time.perf_counter() - t0, "dp_solve_cpu_s": time.process_time() - c0,
                 "dp_grid_soc": len(S), "dp_grid_t_cl": len(C), "dp_grid_t_cat": len(T),
                 "dp_layers": n_layers, "dp_controls_max": int(max(len(control_grid(self.cfg, self.p, float(d + self.p_aux))[0])
                                                                     for d in self.demand)),
                 "dp_value_mb": sum(v.nbytes for v in values) / 2**20,
                 "dp_peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                 "dp_value0_g": v0, "dp_refine": self.cfg.refine,
                 "dp_soc_grid_min": float(S[0]), "dp_soc_grid_max": float(S[-1])}
        log.info("DP: grid %d x %d x %d (x%d layers), %d steps, up to %d controls: %.1f s (cpu %.1f s), "
                 "V0 = %.2f g", len(S), len(C), len(T), n_layers, n, stats["dp_controls_max"],
                 stats["dp_solve_s"], stats["dp_solve_cpu_s"], v0)
        return DPSolution(self.grids, values, self.demand, self.latched0, v0, stats)


class DPPolicy:
    """The DP's policy as a plant controller: at the plant's actual state, the control that
    minimises stage fuel + penalties + interpolated V_{k+1}, among the DP's control grid.

    It also sums what the chosen controls cost on the plant (fuel + the penalties of the exact
    next states, + the terminal penalty): the policy's value, the DP objective of the trajectory
    actually driven, in ``sol.stats["dp_policy_value_g"]`` once the trip is done; beside V_0 (the
    grid's estimate of the same objective) it shows the value function's own interpolation error."""

    def __init__(self, problem: DPProblem, sol: DPSolution):
        self.pb, self.sol = problem, sol
        self._latched = sol.latched0
        self._value = 0.0

    def command(self, k: int, s: PlantState) -> Command:
        pb = self.pb
        if abs(s.p_trac_w - pb.demand[k]) > 1e-6 * max(1.0, abs(s.p_trac_w)):
            raise ValueError(f"DP policy at step {k}: plant demand {s.p_trac_w:.3f} W differs from "
                             f"the DP's {pb.demand[k]:.3f} W (different trace?)")
        if s.t_cat_c >= pb.c.t_cat_min_c - 1e-9:
            self._latched = True
        pe, on, fuel, sn, cn, tn = pb.joint(k, np.array(s.soc).reshape(1, 1, 1, 1),
                                            np.array(s.t_cl_c).reshape(1, 1, 1, 1),
                                            np.array(s.t_cat_c).reshape(1, 1, 1, 1))
        sn, cn, tn, fuel = (np.broadcast_to(a, (1, len(pe), 1, 1)).ravel() for a in (sn, cn, tn, fuel))
        vn = self.sol.values[k + 1]
        stage = fuel + pb._pen_soc(sn) + pb._pen_cl(cn)
        if self._latched:
            stage = stage + pb._pen_cat(tn)
            cost = stage + pb.interp(vn[-1], sn, cn, tn)
        else:
            lit = tn >= pb.c.t_cat_min_c - 1e-9
            cost = stage + np.where(lit, pb.interp(vn[-1], sn, cn, tn), pb.interp(vn[0], sn, cn, tn))
        u = int(np.argmin(cost))
        self._value += float(stage[u])
        if k == len(pb.demand) - 1:   # the trip's last step: its terminal penalty, the total
            self._value += float(pb._pen_end(sn[u]))
            self.sol.stats["dp_policy_value_g"] = self._value
            self.sol.stats["dp_value_gap_g"] = self.sol.value0_g - self._value
        return Command(p_eng_w=float(pe[u]), engine_on=bool(on[u]),
                       info={"dp_cost_to_go_g": float(cost[u])})
