"""Eco-trajectory planner: a speed profile that crosses each signal ahead inside a green window,
behind the predicted vehicle ahead, and that SUMO's car-following model will let the vehicle drive.

Formulation (a convex QP on a time grid, solved with a CasADi conic solver):

* decision: speeds ``v_0..v_N`` on a time grid ``t0 + tau_k`` (``v_0`` = current speed): steps of
  ``dt_s`` over the first ``fine_s`` seconds (the short-range preview), then ``coarse_dt_s`` to the
  horizon; constant acceleration within a step, so position is exactly
  ``x(t0 + tau_k + s) = x_k + v_k s + (v_{k+1} - v_k) s^2 / (2 h_k)``, linear in the speeds;
* cost: ``sum a_k^2 h_k + w_jerk sum jerk^2 h + w_speed sum (v_k - v_des,k)^2 h``: integrated
  squared acceleration (the energy proxy of the eco-driving literature) with a pull to the
  desired speed (the vehicle's allowed speed; 0 while a planned stop waits for green), plus a
  little jerk for comfort;
* bounds: ``0 <= v <= v_max``, ``a_min <= a <= a_max`` (comfort, config);
* green window ``[lo, hi]`` at a stop line ``X`` (:mod:`iptm.eco.queue`: ``lo`` is when the
  queue ahead has discharged): ``x(lo) <= X - gap`` (not across before it opens) and
  ``x(hi) >= X`` (across before it closes); because speed is never negative these two linear
  constraints are exactly "the crossing time lies in the window". The pull to the allowed speed
  makes the plan cross as early in the window as the queue lets it, at the highest speed that
  still keeps behind ``lo``: it glides only as much as the window needs;
* planned stop, when no window is reachable within the horizon or the first one needs a mean
  approach speed below ``v_crawl_min_mps`` (a crawl towards a red): the vehicle drives on
  normally and stops at the line, braking at ``stop_decel_mps2``; the desired speed is 0 from
  the earliest such stop (accelerate to the allowed speed, cruise, brake: a closed form from the
  present state, so it never moves later as the vehicle slows: no creep) until the window opens.
  Window constraints carry penalized slacks (L1 + L2, exact for a large weight), so the QP is
  always feasible; a window whose slack stays above tolerance is replaced by the next one.

Leader awareness: the simulator's IDM (SUMO, safe-speed check on) caps the commanded speed at its
own next speed. Two additions keep the plan inside what IDM will let the vehicle do, given the
predicted trajectory of the vehicle ahead (:class:`LeadForecast`, from the IDM platoon predictor
:func:`iptm.eco.idm.predict_platoon`):

* gap: ``x(tau_k) + gamma (s0 + T v_k) <= x_rear,lead(tau_k)`` on the 1 s grid up to
  ``lead_horizon_s`` (``gamma = follow_gap_factor`` >= 1: IDM's desired gap at gamma = 1); one
  shared penalized slack keeps it feasible when the present gap is already short;
* following: behind a leader predicted to move (faster than ``follow_v_min_mps``), a quadratic
  pull ``w_follow sum (gap_k - c s_eq(v_lead,k))^2`` towards ``c = follow_target_factor`` times
  IDM's equilibrium gap at the leader's speed, ``s_eq = (s0 + T v) / sqrt(1 - (v / v0)^delta)``:
  the plan does not hang back (a slack gap is filled by vehicles cutting in and costs its place at
  the next signal); a standing leader (a queue ahead) exerts no pull, so the plan may still glide
  towards it;
* IDM acceleration: ``a_k <= a_idm (1 - (v_k / v0)^delta) - a_idm (s*_k / s_k)^2`` on the fine
  grid: the free-road term is concave in ``v_k``, so its piecewise-linear interpolant at a few
  speeds (below it) is the minimum of its pieces, one linear row per piece; the interaction term
  ``(s* / s)^2`` at the planned gap ``s_k`` and speed difference to the predicted leader is
  linearised around the plan itself (the QP is solved once without it, then again with it where
  it matters, ``(s*/s)^2 > idm_interaction_min``), so a plan far behind its leader is not held
  back and one close behind it accelerates only as IDM would.

The window choice starts, per signal, from the first window that closes after the earliest
possible arrival (full comfort acceleration to v_max, closed form), and moves to later windows
while the QP cannot meet it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from iptm.eco.config import Planner
from iptm.eco.idm import IdmParams
from iptm.eco.queue import SignalTiming

__all__ = ["IdmParams", "LeadForecast", "Plan", "Planner", "SpeedPlanner", "earliest_arrival_s",
           "earliest_stop_s", "time_grid"]


@dataclass(frozen=True)
class LeadForecast:
    """Predicted vehicle ahead: its rear bumper ``x_rear_m[k]`` (route position) and speed
    ``v_mps[k]`` at ``t0 + k dt_s``, k = 0..K; held at its last speed beyond."""
    x_rear_m: np.ndarray
    v_mps: np.ndarray
    dt_s: float = 1.0

    @classmethod
    def constant_speed(cls, x_rear_m: float, v_mps: float, horizon_s: float = 60.0) -> "LeadForecast":
        k = np.arange(int(horizon_s) + 1, dtype=float)
        return cls(x_rear_m + v_mps * k, np.full(k.size, float(v_mps)))

    def at(self, tau_s) -> tuple[np.ndarray, np.ndarray]:
        tau = np.asarray(tau_s, float)
        kk = np.arange(self.x_rear_m.size) * self.dt_s
        x = np.interp(tau, kk, self.x_rear_m)
        v = np.interp(tau, kk, self.v_mps)
        beyond = tau > kk[-1]
        x = np.where(beyond, self.x_rear_m[-1] + self.v_mps[-1] * (tau - kk[-1]), x)
        return x, v


IDM_BREAKS = (0.0, 0.5, 0.7, 0.85, 0.95, 1.0)   # fractions of v0 at which the IDM bound is interpolated


@dataclass(frozen=True)
class Plan:
    t0_s: float
    t_s: np.ndarray        # grid, absolute time
    v_mps: np.ndarray
    x_m: np.ndarray
    targets: tuple         # per constrained signal: (name, pos_m, lo, hi) or (name, pos_m, 'stop')
    slack_max_m: float
    status: str            # solver return status
    stops: bool            # the plan stops before a signal
    n_solves: int = 1      # QP solves it took (window choices tried, IDM linearisation)
    lead_slack_m: float = 0.0

    def speed_at(self, t_s: float) -> float:
        return float(np.interp(t_s, self.t_s, self.v_mps))

    def position_at(self, t_s: float) -> float:
        return float(_position_at(self, t_s))

    def preview(self, h_max: int, dt_s: float = 1.0) -> np.ndarray:
        """Planned speed at t0 + k dt_s, k = 0..h_max (held at the last value beyond the plan)."""
        tk = self.t0_s + dt_s * np.arange(h_max + 1)
        return np.interp(tk, self.t_s, self.v_mps)


def _position_at(plan: Plan, t_s: float) -> float:
    t = min(max(t_s, plan.t_s[0]), plan.t_s[-1])
    k = int(min(max(np.searchsorted(plan.t_s, t, side="right") - 1, 0), len(plan.t_s) - 2))
    h = plan.t_s[k + 1] - plan.t_s[k]
    d = t - plan.t_s[k]
    vk, vk1 = plan.v_mps[k], plan.v_mps[k + 1]
    return plan.x_m[k] + vk * d + (vk1 - vk) * d * d / (2 * h)


def time_grid(prm: Planner) -> np.ndarray:
    """Plan grid tau_k (s from the plan start): ``dt_s`` steps up to ``fine_s``, then steps of
    ``coarse_dt_s`` (the last one shortened) up to ``horizon_s``."""
    fine_end = min(prm.fine_s, prm.horizon_s)
    n_f = int(round(fine_end / prm.dt_s))
    tau = list(prm.dt_s * np.arange(n_f + 1))
    while tau[-1] < prm.horizon_s - 1e-9:
        tau.append(min(tau[-1] + prm.coarse_dt_s, prm.horizon_s))
    return np.asarray(tau, dtype=float)


def earliest_arrival_s(dist_m: float, v0_mps: float, v_max_mps: float, a_max_mps2: float) -> float:
    """Minimum time to cover ``dist_m`` from ``v0`` accelerating at ``a_max`` up to ``v_max``
    (closed form; ``v0 > v_max`` cruises at v0)."""
    if dist_m <= 0:
        return 0.0
    if v0_mps >= v_max_mps:
        return dist_m / v0_mps
    d_acc = (v_max_mps**2 - v0_mps**2) / (2 * a_max_mps2)
    if dist_m <= d_acc:
        return (-v0_mps + math.sqrt(v0_mps**2 + 2 * a_max_mps2 * dist_m)) / a_max_mps2
    return (v_max_mps - v0_mps) / a_max_mps2 + (dist_m - d_acc) / v_max_mps


def earliest_stop_s(dist_m: float, v0_mps: float, v_max_mps: float, a_max_mps2: float,
                    b_mps2: float) -> float:
    """Time to come to rest exactly ``dist_m`` ahead from ``v0``: accelerate at ``a_max`` (up to
    ``v_max``), cruise, brake at ``b``; if even braking now needs more than ``b``, brake uniformly
    (closed form). Finite for any ``v0 >= 0`` and ``dist_m > 0``: a stop plan never crawls."""
    if dist_m <= 0:
        return 0.0
    v0 = max(v0_mps, 0.0)
    if v0 * v0 / (2 * b_mps2) >= dist_m:
        return 2.0 * dist_m / max(v0, 1e-9)
    vp = math.sqrt((dist_m + v0 * v0 / (2 * a_max_mps2)) / (1 / (2 * a_max_mps2) + 1 / (2 * b_mps2)))
    vp_c = max(min(vp, v_max_mps), v0)
    d_acc = (vp_c**2 - v0**2) / (2 * a_max_mps2)
    d_brk = vp_c**2 / (2 * b_mps2)
    cruise = max(dist_m - d_acc - d_brk, 0.0) / max(vp_c, 1e-9)
    return (vp_c - v0) / a_max_mps2 + cruise + vp_c / b_mps2


def _to_dm(m: np.ndarray) -> "ca.DM | np.ndarray":
    """A matrix for the QP call, handed over by its nonzeros only: casadi copies an ndarray
    element by element (the planner's largest cost after the solve itself) and fills the
    structural zeros of a sparse DM itself. The same values reach the solver, as long as no entry
    is a negative zero (a structural zero is +0): such a matrix goes over whole."""
    nz = m != 0
    if np.signbit(m[~nz]).any():
        return m
    col, row = np.nonzero(nz.T)                     # column-major, as casadi stores them
    colind = np.zeros(m.shape[1] + 1, dtype=np.int64)
    np.cumsum(np.bincount(col, minlength=m.shape[1]), out=colind[1:])
    return ca.DM(ca.Sparsity(m.shape[0], m.shape[1], colind.tolist(), row.tolist()), m.T[nz.T].tolist())


class SpeedPlanner:
    """Builds the QP solver once (fixed shape) and plans from any state."""

    def __init__(self, prm: Planner, idm: IdmParams | None = None):
        self.prm = prm
        self.idm = idm
        if (prm.leader_aware or prm.idm_accel_bound) and idm is None:
            raise ValueError("leader_aware / idm_accel_bound planning needs the IDM parameters (idm=...)")
        self.tau = time_grid(prm)
        self.n = len(self.tau) - 1
        if self.n < 2:
            raise ValueError(f"horizon_s={prm.horizon_s} with dt_s={prm.dt_s} gives {self.n} steps; need >= 2")
        n = self.n
        hk = np.diff(self.tau)
        self.h = hk
        self.m = 2 * prm.max_intersections + 1      # window rows (and slacks)
        nv = n + 1
        # leader rows: fine-grid points 1..K_lead; IDM rows: fine steps x pieces
        self.k_lead = int(np.sum((self.tau > 1e-9) & (self.tau <= prm.lead_horizon_s + 1e-9))) if prm.leader_aware else 0  # noqa: E501
        n_fine = int(np.sum(self.tau[1:] <= prm.fine_s + 1e-9))
        self.k_idm = min(n_fine, n) if prm.idm_accel_bound else 0
        self.n_pieces = len(IDM_BREAKS) - 1
        # slacks: windows (m), then one shared for the leader gap, one shared for the IDM rows
        self.i_lead = nv + self.m if self.k_lead else None
        self.i_idm = nv + self.m + (1 if self.k_lead else 0) if self.k_idm else None
        self.nx = nv + self.m + (1 if self.k_lead else 0) + (1 if self.k_idm else 0)
        self.n_rows = n + self.m + self.k_lead + self.k_idm * self.n_pieces
        d1 = np.diff(np.eye(nv), axis=0)             # a_k h_k = v_{k+1} - v_k
        acc = d1 / hk[:, None]                       # a_k
        hbar = 0.5 * (hk[1:] + hk[:-1])
        jerk = np.diff(acc, axis=0) / hbar[:, None]  # (a_{k+1} - a_k) / hbar
        wq = np.zeros(nv)                            # trapezoid weights of the speed term
        wq[1:] += 0.5 * hk
        wq[:-1] += 0.5 * hk
        wq[0] = 0.0                                  # v_0 is fixed
        self._wq = wq
        hv = 2.0 * (acc.T @ (hk[:, None] * acc) + prm.w_jerk * jerk.T @ (hbar[:, None] * jerk)
                    + prm.w_speed * np.diag(wq))
        h = np.zeros((self.nx, self.nx))
        h[:nv, :nv] = hv
        h[nv:nv + self.m, nv:nv + self.m] = 2.0 * prm.w_slack * np.eye(self.m)
        for i in (self.i_lead, self.i_idm):
            if i is not None:
                h[i, i] = 2.0 * prm.w_lead_slack
        self._h = h
        # cumulative trapezoid: x_k = x0 + P[k] @ v
        p = np.zeros((nv, nv))
        for k in range(1, nv):
            p[k] = p[k - 1]
            p[k, k - 1] += hk[k - 1] / 2
            p[k, k] += hk[k - 1] / 2
        self._p = p
        a = np.zeros((self.n_rows, self.nx))
        a[:n, :nv] = d1
        self._a_acc = a[:n].copy()
        opts = {"error_on_fail": False}
        if prm.solver == "qpoases":
            opts.update({"printLevel": "none", "sparse": False})
        elif prm.solver == "osqp":
            opts.update({"osqp": {"verbose": False, "eps_abs": 1e-6, "eps_rel": 1e-6,
                                  "max_iter": 20000, "polish": True}})
        elif prm.solver == "highs":
            opts.update({"highs": {"output_flag": False}})
        elif prm.solver == "qrqp":
            opts.update({"print_iter": False, "print_header": False, "print_info": False})
        self._qp = ca.conic("eco_qp", prm.solver,
                            {"h": ca.DM(h).sparsity(), "a": ca.Sparsity.dense(self.n_rows, self.nx)},
                            opts)

    def _row_position(self, s_rel: float) -> np.ndarray:
        """Coefficients c with x(t0 + s_rel) = x0 + c @ v (exact for piecewise-constant accel)."""
        s = min(max(s_rel, 0.0), float(self.tau[-1]))
        k = int(min(max(np.searchsorted(self.tau, s, side="right") - 1, 0), self.n - 1))
        h = self.h[k]
        d = s - self.tau[k]
        c = self._p[k].copy()
        c[k] += d - d * d / (2 * h)
        c[k + 1] += d * d / (2 * h)
        return c

    def interaction(self, v: np.ndarray, gap: np.ndarray, v_lead: np.ndarray):
        """IDM's interaction term ``a (s*/s)^2`` and its derivatives in v and s at bumper gap
        ``gap`` behind a leader at ``v_lead``."""
        idm = self.idm
        two = 2.0 * math.sqrt(idm.accel_mps2 * idm.decel_mps2)
        dyn = v * idm.tau_s + v * (v - v_lead) / two
        pos = dyn > 0
        s_star = idm.min_gap_m + np.where(pos, dyn, 0.0)
        ds_dv = np.where(pos, idm.tau_s + (2 * v - v_lead) / two, 0.0)
        s = np.maximum(gap, 0.5)
        val = idm.accel_mps2 * (s_star / s) ** 2
        d_v = 2 * idm.accel_mps2 * s_star / s ** 2 * ds_dv
        d_s = -2 * idm.accel_mps2 * s_star ** 2 / s ** 3
        return val, d_v, d_s

    def _solve(self, t0: float, x0: float, v0: float, v_max: float, cons: list,
               v_des: np.ndarray, lead: LeadForecast | None = None, v0_idm: float | None = None,
               v_ref: np.ndarray | None = None):
        prm, n = self.prm, self.n
        nv = n + 1
        a = np.zeros((self.n_rows, self.nx))
        a[:n] = self._a_acc
        lba = np.full(self.n_rows, -np.inf)
        uba = np.full(self.n_rows, np.inf)
        r0 = n + self.m
        if self.k_lead and lead is not None:
            g = prm.follow_gap_factor
            ks = np.arange(1, self.k_lead + 1)
            xl, _ = lead.at(self.tau[ks])
            rows = r0 + np.arange(ks.size)         # one row per grid point, elementwise as per row
            a[rows, :nv] = self._p[ks]
            a[rows, ks] += g * self.idm.tau_s
            a[rows, self.i_lead] = -1.0
            uba[rows] = xl - x0 - g * self.idm.min_gap_m
        r0 += self.k_lead
        if self.k_idm:
            vref = max(float(v0_idm if v0_idm is not None else v_max), 0.1)
            fb = np.array([self.idm.accel_mps2 * (1 - b ** self.idm.delta) for b in IDM_BREAKS])
            vb = vref * np.asarray(IDM_BREAKS)
            lin = None
            if lead is not None and v_ref is not None:
                x_ref = x0 + self._p @ v_ref
                xl, vl = lead.at(self.tau)
                val, d_v, d_s = self.interaction(v_ref, xl - x_ref, vl)
                lin = (val, d_v, d_s, x_ref, xl)
            # row (k, j), k = fine step, j = piece: (v_{k+1} - v_k) / h_k <= fb_j + slope_j (v_k - vb_j)
            # - I(v_k, s_k); built for all rows at once, each entry by the same operations in the
            # same order as row by row
            kk = np.arange(self.k_idm)
            slope = (fb[1:] - fb[:-1]) / (vb[1:] - vb[:-1])
            rows = r0 + kk[:, None] * self.n_pieces + np.arange(self.n_pieces)[None, :]
            hk = self.h[kk][:, None]
            a[rows, (kk + 1)[:, None]] = 1.0 / hk
            a[rows, kk[:, None]] = -1.0 / hk - slope[None, :]
            uba[rows] = np.broadcast_to(fb[:-1] - slope * vb[:-1], rows.shape)
            if lin is not None:
                use = kk[lin[0][kk] > prm.idm_interaction_min * self.idm.accel_mps2]
                if use.size:
                    val, d_v, d_s, x_ref = (q[use][:, None] for q in lin[:4])
                    ru, ku = rows[use], use[:, None]
                    # I ~ val + d_v (v_k - vr_k) + d_s (s_k - s_ref), s_k = xl - x0 - P_k v
                    a[ru, ku] += d_v
                    a[ru, :nv] -= d_s[:, :, None] * self._p[use][:, None, :]
                    uba[ru] -= val - d_v * v_ref[use][:, None] + d_s * (x_ref - x0)
            a[rows, self.i_idm] = -1.0
        lba[:n] = prm.a_min_mps2 * self.h
        uba[:n] = prm.a_max_mps2 * self.h
        for r, (kind, s_rel, bound) in enumerate(cons):
            row = n + r
            a[row, :nv] = self._row_position(s_rel)
            if kind == "le":                                   # x0 + c v - s <= X
                a[row, nv + r] = -1.0
                uba[row] = bound - x0
            else:                                              # x0 + c v + s >= X
                a[row, nv + r] = 1.0
                lba[row] = bound - x0
        lbx = np.zeros(self.nx)
        ubx = np.full(self.nx, np.inf)
        ubx[:nv] = np.maximum(v_max, v0 + prm.a_min_mps2 * self.tau)
        lbx[0] = ubx[0] = v0
        ubx[nv + len(cons):nv + self.m] = 0.0                 # unused slacks
        if self.i_lead is not None and lead is None:
            ubx[self.i_lead] = 0.0
        g = np.zeros(self.nx)
        g[:nv] = -2.0 * prm.w_speed * self._wq * v_des
        g[nv:nv + self.m] = prm.w_slack
        for i in (self.i_lead, self.i_idm):
            if i is not None:
                g[i] = prm.w_lead_slack
        hess = self._h
        if self.k_lead and lead is not None and prm.w_follow > 0:
            # behind a moving leader, close up to IDM's equilibrium gap at its speed (no hanging
            # back: a slack gap is filled by others); a standing leader (a queue) exerts no pull
            ks = np.arange(1, self.k_lead + 1)
            xl, vl = lead.at(self.tau[ks])
            vd = max(float(v0_idm if v0_idm is not None else v_max), 0.1)
            moving = vl > prm.follow_v_min_mps
            if moving.any():
                ks, xl, vl = ks[moving], xl[moving], vl[moving]
                s_eq = prm.follow_target_factor * (self.idm.min_gap_m + self.idm.tau_s * vl) / np.sqrt(
                    np.maximum(1.0 - (np.minimum(vl, vd) / vd) ** self.idm.delta, 0.1))
                pk = self._p[ks]                                # x_k - x0 = P_k v
                r = xl - x0 - s_eq
                hess = hess.copy()
                hess[:nv, :nv] += 2.0 * prm.w_follow * pk.T @ pk
                g[:nv] += -2.0 * prm.w_follow * (r @ pk)
        sol = self._qp(h=_to_dm(hess), g=g, a=_to_dm(a), lba=lba, uba=uba, lbx=lbx, ubx=ubx,
                       x0=np.concatenate([np.full(nv, v0), np.zeros(self.nx - nv)]))
        stats = self._qp.stats()
        x = np.asarray(sol["x"]).ravel()
        v = np.clip(x[:nv], 0.0, None)
        slack = x[nv:nv + len(cons)] if cons else np.zeros(0)
        lead_slack = float(x[self.i_lead]) if self.i_lead is not None and lead is not None else 0.0
        return v, slack, lead_slack, str(stats.get("return_status", "")), bool(stats.get("success", False))

    def _idm_violated(self, v: np.ndarray, x0: float, lead: LeadForecast | None, v0_idm: float) -> bool:
        """The plan accelerates beyond IDM's bound (interaction term at its own gap) somewhere on
        the fine grid."""
        if not self.k_idm or lead is None:
            return False
        x = x0 + self._p @ v
        xl, vl = lead.at(self.tau)
        val, _, _ = self.interaction(v, xl - x, vl)
        k = np.arange(self.k_idm)
        a_plan = (v[k + 1] - v[k]) / self.h[k]
        a_idm = self.idm.accel_mps2 * (1 - (v[k] / max(v0_idm, 0.1)) ** self.idm.delta) - val[k]
        return bool(np.any((a_plan > a_idm + 0.05) & (val[k] > self.prm.idm_interaction_min * self.idm.accel_mps2)))

    def plan(self, t0_s: float, x0_m: float, v0_mps: float,
             windows: Sequence[tuple[SignalTiming, Sequence[tuple[float, float]]]],
             v_max_mps: float | None = None, slack_tol_m: float = 0.5,
             leader: LeadForecast | None = None, v0_idm_mps: float | None = None,
             v_ref: np.ndarray | None = None) -> Plan:
        """Plan from (t0, x0, v0) through the signals ahead, each with its green windows
        (absolute times), as returned by :func:`iptm.eco.queue.intersection_windows`, behind
        the predicted ``leader``. ``v_ref``: speeds on this plan's grid to linearise IDM's
        interaction term around (e.g. the plan in force); without it the first QP solution is
        used."""
        prm = self.prm
        v_max = min(prm.v_max_mps, v_max_mps) if v_max_mps is not None else prm.v_max_mps
        v0 = max(0.0, float(v0_mps))
        v0_idm = float(v0_idm_mps if v0_idm_mps is not None else v_max)
        t_end = t0_s + float(self.tau[-1])
        sigs = [(s, sorted(w)) for s, w in windows if s.pos_m > x0_m][: prm.max_intersections]
        # initial choice: first window closing after the earliest possible arrival
        choice = []
        for s, w in sigs:
            te = t0_s + earliest_arrival_s(s.pos_m - x0_m, v0, v_max, prm.a_max_mps2)
            idx = next((i for i, (lo, hi) in enumerate(w) if hi >= te), len(w))
            choice.append(idx)
        tries = 0
        n_solves = 0
        while True:
            cons, targets, owner = [], [], []
            stop_here = False
            v_des = np.full(self.n + 1, v_max)
            for i, ((s, w), idx) in enumerate(zip(sigs, choice)):
                if stop_here:
                    break
                x_line = s.pos_m
                stop_line = x_line - prm.stop_gap_m
                lo, hi = (w[idx] if idx < len(w) else (math.inf, math.inf))
                reach = (x_line - x0_m) / max(lo - t0_s, 1e-9)
                if lo >= t_end or (i == 0 and lo > t0_s and reach < prm.v_crawl_min_mps):
                    # no window reachable without crawling: drive on, stop at the line, wait
                    t_stop = t0_s + earliest_stop_s(max(stop_line - x0_m, 0.0), v0, v_max,
                                                    prm.a_max_mps2, prm.stop_decel_mps2)
                    waiting = self.tau >= t_stop - t0_s - 1e-9
                    if lo < t_end:
                        waiting &= self.tau <= lo - t0_s + 1e-9
                    v_des[waiting] = 0.0
                    cons.append(("le", min(lo, t_end) - t0_s, stop_line))
                    owner.append(i)
                    if hi <= t_end:
                        cons.append(("ge", hi - t0_s, x_line))
                        owner.append(i)
                    targets.append((s.name, s.pos_m, "stop"))
                    stop_here = True
                    continue
                if lo > t0_s:
                    cons.append(("le", lo - t0_s, stop_line))
                    owner.append(i)
                if hi <= t_end:
                    cons.append(("ge", hi - t0_s, x_line))
                    owner.append(i)
                targets.append((s.name, s.pos_m, lo, hi))
            v, slack, lead_slack, status, ok = self._solve(t0_s, x0_m, v0, v_max, cons, v_des, leader,
                                                          v0_idm, v_ref)
            n_solves += 1
            if v_ref is None and self._idm_violated(v, x0_m, leader, v0_idm):
                v, slack, lead_slack, status, ok = self._solve(t0_s, x0_m, v0, v_max, cons, v_des, leader,
                                                              v0_idm, v)
                n_solves += 1
            bad = [owner[r] for r in range(len(cons)) if slack[r] > slack_tol_m]
            if not bad or tries >= prm.max_window_tries:
                break
            i = bad[0]
            choice[i] += 1                 # try that signal's next window
            for j in range(i + 1, len(choice)):   # downstream choices re-derived from it
                s, w = sigs[j]
                prev_lo = sigs[i][1][choice[i]][0] if choice[i] < len(sigs[i][1]) else t_end
                te = prev_lo + (s.pos_m - sigs[i][0].pos_m) / v_max
                choice[j] = max(choice[j], next((k for k, (lo, hi) in enumerate(w) if hi >= te), len(w)))
            tries += 1
        t = t0_s + self.tau
        x = x0_m + self._p @ v
        return Plan(t0_s=t0_s, t_s=t, v_mps=v, x_m=x, targets=tuple(targets),
                    slack_max_m=float(slack.max()) if slack.size else 0.0,
                    status=status if ok else f"failed:{status}",
                    stops=any(tg[2] == "stop" for tg in targets), n_solves=n_solves,
                    lead_slack_m=lead_slack)
