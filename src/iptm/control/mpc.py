"""The receding-horizon economic MPC of the power split (paper section 4; SPEC section 6): every
second, the NLP of :mod:`iptm.control.mpc_nlp` over ``h_r`` short stages of 1 s and the long stages
to the predicted trip end, from :class:`iptm.forecast.preview.Preview` (of ``dt2_s`` after the
short range, the paper; or with ``long_grid.anchor = trip`` ending at multiples of ``dt2_s`` of
trip time, and of ``far_s`` beyond ``far_after_s``; see ``_long_stages``). The first stage's
battery power goes to the plant as the engine request; the plant applies the true switching
(engine on iff the engine's share is at least ``P_on``) and all limits.

NLPs for a few long-stage capacities (n_max, n_max/2, ... >= ``min_long_stages``) are prebuilt
before the loop; each solve uses the smallest that fits, and the unused tail stages get zero
duration (identity dynamics, no fuel), so the terminal state is the state at the predicted end.
Each solve is warm started from the previous solution shifted in time by 1 s (primal x0 and the
multipliers lam_x0, lam_g0, mapped stage by stage through absolute time).

Fallback: a solve whose status is not success, whose output is not finite, or that raises, is a
failure; a failed warm-started solve gets the retries of ``fallback.retries`` in order (cheapest
first: from the shifted previous solution with a relaxed tolerance and a few iterations, then a
cold start with a bounded budget; their time adds to the step's). If they fail too, the
controller applies the previous plan's battery power for this second (if that
plan is at most ``fallback.max_plan_age`` s old and the policy is ``shifted_plan``), otherwise the
charge-sustaining rule-based controller's command. Failures are logged and counted. A solve that
succeeds with positive slacks (the hard problem is infeasible, e.g. an unreachable T_cat floor) is
applied as is (it minimises the violation) and counted as ``infeasible``.
"""
from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass, field

import numpy as np

from iptm.control.mpc_config import MPCConfig
from iptm.control.mpc_nlp import NLPBuilder, StageNLP, capacities, solver_status
from iptm.control.mpc_stage import NSP, NX, X_SCALE
from iptm.control.rule_based import RuleBasedController, RuleBasedParams
from iptm.forecast.preview import Preview, PreviewBuilder
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, PlantState
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)

CAT_OFF = -1.0e4                          # catalyst floor value when the floor is not active
PROGRESS_EVERY = 100                      # steps between progress log lines


@dataclass
class _Solution:
    """A solve's plan and multipliers by stage, what the next solve warm-starts from."""
    t_nodes: np.ndarray   # absolute node times (n+1,)
    x: np.ndarray         # (n+1, NX) decision-scaled
    u: np.ndarray         # (n, nu)
    lam_u: np.ndarray     # (n, nu)
    lam_x_state: np.ndarray  # (n+1, NX)
    lam_dyn: np.ndarray   # (n, NX)
    lam_path: np.ndarray  # (n, NG_PATH)
    lam_init: np.ndarray
    lam_end: np.ndarray
    t_solved: float


@dataclass
class MPCStats:
    """What a run's summary reports of the MPC's solves."""
    solve_ms: list[float] = field(default_factory=list)       # wall time of each step's solve(s)
    solve_cpu_ms: list[float] = field(default_factory=list)   # process CPU time of the same
    statuses: list[str] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    fallbacks: int = 0
    fallback_kinds: dict[str, int] = field(default_factory=dict)
    infeasible: int = 0
    retries: int = 0
    retry_kinds: dict[str, int] = field(default_factory=dict)   # retries run, by fallback.retries index
    load1: list[float] = field(default_factory=list)   # the machine's 1-min load average during the run
    departure_ms: float | None = None      # the solve done before departure (not an on-road step)
    departure_cpu_ms: float | None = None
    departure_iters: int | None = None
    departure_status: str | None = None
    departure_retries: int = 0             # fallback.retries the departure solve needed


class MPCController:
    """Plant controller (``command(k, state) -> Command``) running the multi-horizon MPC."""

    def __init__(self, vehicle: VehicleParams, conditions: Conditions, constraints: Constraints,
                 plant: PlantSettings, cfg: MPCConfig, preview: PreviewBuilder,
                 baseline: RuleBasedParams, soc_target: float | None = None):
        if preview.h_r != cfg.h_r:
            raise ValueError(f"preview h_r={preview.h_r} differs from mpc.h_r={cfg.h_r}")
        if abs(preview.dt2 - cfg.preview_dt2_s) > 1e-9:
            raise ValueError(f"preview dt2={preview.dt2} differs from the {cfg.long_grid.kind} long grid's "
                             f"preview step {cfg.preview_dt2_s} (mpc.dt2_s={cfg.dt2_s})")
        self.p, self.cfg, self.c, self.plant = vehicle, cfg, constraints, plant
        self.preview = preview
        self.p_aux_w = float(m.aux_power_w(vehicle, conditions.heating))
        self.soc_target = conditions.soc0 if soc_target is None else float(soc_target)
        self.baseline = baseline
        self.t_amb_c = conditions.t_amb_c
        self.rule = RuleBasedController(baseline, vehicle, self.soc_target)
        self.stats = MPCStats()
        self._cat_latched = False
        self._cl_latched = False   # the coolant floor, like the catalyst's, binds once reached (cold start)
        self._prev: _Solution | None = None
        self.last_preview: Preview | None = None
        self.builder = NLPBuilder(vehicle, self.p_aux_w, conditions.t_amb_c, conditions.heating, cfg,
                                  preview.mode)
        self.cache_dir = self.builder.cache_dir
        # long-stage capacities: from the first preview (with slack for a slower forecast)
        caps = capacities(cfg, len(self._long_stages(preview.at(0))[0]))
        t0 = time.perf_counter()
        self.nlps = self.builder.build_all(caps)
        self.build_s = time.perf_counter() - t0
        self.compile_s = 0.0
        log.info("MPC (%s, H_r=%d): built %d NLPs with long capacities %s in %.2f s (%d compiled)",
                 cfg.solver, cfg.h_r, len(self.nlps), sorted(self.nlps), self.build_s,
                 sum(n.compiled for n in self.nlps.values()))

    def compile_missing(self) -> float:
        """Compile every prebuilt NLP the cache lacks (compile.mode = cached), load the compiled
        solvers, and return the compile seconds. Never called from a run: an explicit step
        (the pipeline's mpc_compile rule, iptm.control.nlp_compile)."""
        total = self.builder.compile_missing(self.nlps.values())
        self.compile_s += total
        return total

    # --- per-step inputs ----------------------------------------------------------------------

    def _levels(self, t_cat_c: float, t_cl_c: float | None = None) -> np.ndarray:
        """Constraint levels of the next solve. The catalyst floor binds from light-off on (paper:
        enforced "if T_cat >= 250 C"), the coolant floor likewise from the first time T_cl reaches
        it: a cold start (T_cl0 = T_cat0 = ambient) cannot meet either at t = 0."""
        c, bo = self.c, self.cfg.backoff
        if t_cat_c >= c.t_cat_min_c - 1e-9:
            self._cat_latched = True
        if t_cl_c is None or t_cl_c >= c.t_cl_min_c - 1e-9:
            self._cl_latched = True
        tol = c.soc_end_rel_tol - bo.soc_end_rel
        return np.array([c.soc_min + bo.soc, c.soc_max - bo.soc,
                         c.t_cl_min_c + bo.t_cl_c if self._cl_latched else CAT_OFF,
                         c.t_cl_max_c - bo.t_cl_c, c.t_cat_min_c + bo.t_cat_c if self._cat_latched else CAT_OFF,
                         self.soc_target * (1 - tol), self.soc_target * (1 + tol)])

    def _long_stages(self, pv: Preview) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Durations, mean traction powers (W) and mean speeds of the long stages: the preview's
        (uniform grid anchored now) or the 1 s preview merged into the graded or trip-anchored
        grid (energy-preserving)."""
        n_s = pv.n_short
        dt, pt, vv = pv.stage_dt_s[n_s:], pv.stage_p_trac_w[n_s:], pv.stage_v_mps[n_s:]
        lg = self.cfg.long_grid
        if (lg.kind == "uniform" and lg.anchor == "now") or len(dt) == 0:
            return dt, pt, vv
        if lg.kind == "graded":
            e = np.concatenate([[0], np.cumsum(lg.durations(len(dt)))])
        else:   # boundaries at multiples of dt2_s of trip time (sample k + n_s starts the first
            # stage), beyond far_after_s at multiples of far_s: a stage's boundaries never move
            d2, t0 = int(round(self.cfg.dt2_s)), pv.k + n_s
            far_from = None if lg.far_after_s is None else t0 + lg.far_after_s
            edges, t = [t0], t0
            while t < t0 + len(dt):
                step = d2 if far_from is None or t < far_from else lg.far_s
                t = min((t // step + 1) * step, t0 + len(dt))
                edges.append(t)
            e = np.asarray(edges) - t0
        cp = np.concatenate([[0.0], np.cumsum(pt * dt)])
        cv = np.concatenate([[0.0], np.cumsum(vv * dt)])
        d = np.diff(e).astype(float)
        return d, (cp[e[1:]] - cp[e[:-1]]) / d, (cv[e[1:]] - cv[e[:-1]]) / d

    def _stages(self, pv: Preview) -> tuple[StageNLP, np.ndarray]:
        """Stage parameter matrix (n, NSP) for the smallest prebuilt NLP that fits the preview;
        stages beyond the largest capacity are merged into its last one (energy-preserving)."""
        h = self.cfg.h_r
        n_s = pv.n_short
        ld, lp, lv = self._long_stages(pv)
        dt = np.concatenate([pv.stage_dt_s[:n_s], ld])
        pt = np.concatenate([pv.stage_p_trac_w[:n_s], lp]) * 1e-3
        vv = np.concatenate([pv.stage_v_mps[:n_s], lv])
        n_l = len(ld)
        cap_max = max(self.nlps)
        if n_l > cap_max:
            j = n_s + cap_max - 1
            e_dt = dt[j:].sum()
            pt = np.concatenate([pt[:j], [np.sum(pt[j:] * dt[j:]) / e_dt]])
            vv = np.concatenate([vv[:j], [np.sum(vv[j:] * dt[j:]) / e_dt]])
            dt = np.concatenate([dt[:j], [e_dt]])
            n_l = cap_max
        cap = min(c for c in self.nlps if c >= n_l)
        nlp = self.nlps[cap]
        sp = np.zeros((nlp.n, NSP))
        # short stages fill 0..n_s-1 (masked ones after them if the trip ends within H_r), then long
        sp[:n_s, 0], sp[:n_s, 1], sp[:n_s, 2], sp[:n_s, 3] = dt[:n_s], pt[:n_s], vv[:n_s], 1.0
        sl = slice(h, h + n_l)
        sp[sl, 0], sp[sl, 1], sp[sl, 2], sp[sl, 3] = dt[n_s:], pt[n_s:], vv[n_s:], 1.0
        return nlp, sp

    # --- warm start ----------------------------------------------------------------------------

    def _initial_guess(self, nlp: StageNLP, sp: np.ndarray, x0: np.ndarray, t_now: float,
                       levels: np.ndarray):
        if self._prev is not None:
            return self._shifted(nlp, sp, x0, t_now)
        # cold: the NLP's own model rolled out under a fresh rule-based controller
        rule = RuleBasedController(self.baseline, self.p, self.soc_target)
        return self.builder.cold_guess(nlp, sp, x0, t_now, levels, rule)

    def _shifted(self, nlp: StageNLP, sp: np.ndarray, x0: np.ndarray, t_now: float):
        prev = self._prev
        t_nodes = t_now + np.concatenate([[0.0], np.cumsum(sp[:, 0])])
        mids = 0.5 * (t_nodes[:-1] + t_nodes[1:])
        n_old = len(prev.u)
        j = np.clip(np.searchsorted(prev.t_nodes, mids, side="right") - 1, 0, n_old - 1)
        w0 = np.zeros(nlp.nw); lx = np.zeros(nlp.nw); lg = np.zeros(nlp.ng)
        for i in range(NX):
            w0[nlp.xi[:, i]] = np.interp(t_nodes, prev.t_nodes, prev.x[:, i])
            lx[nlp.xi[:, i]] = np.interp(t_nodes, prev.t_nodes, prev.lam_x_state[:, i])
        w0[nlp.xi[0]] = x0 / X_SCALE
        w0[nlp.ui] = prev.u[j]
        lx[nlp.ui] = prev.lam_u[j]
        lg[nlp.gi_dyn] = prev.lam_dyn[j]
        lg[nlp.gi_path] = prev.lam_path[j]
        lg[nlp.gi_init] = prev.lam_init
        lg[nlp.gi_end] = prev.lam_end
        return w0, lx, lg

    # --- the controller --------------------------------------------------------------------------

    def solve(self, k: int, state: PlantState, warm: bool | None = None, solver: str | None = None,
              start: tuple | None = None, preview: Preview | None = None):
        """Solve the NLP of step k from ``state`` without changing the controller (no stats, no
        stored plan). ``warm``: start from the shifted previous solution (default: the config's
        ``warm_start``) or from the cold rule-based rollout; ``start`` = (x0, lam_x0, lam_g0)
        instead (a failed solve's last iterate). ``solver``: which of the NLP's solvers (default
        "warm" for a warm start, else "cold"; "retry<i>" for fallback.retries[i]). Returns (nlp,
        stage params, result dict or None, solution vector or None, status, success, iterations,
        solve ms). ``preview``: this step's preview (default: built here, the same)."""
        pv = self.preview.at(k, state.p_trac_w) if preview is None else preview
        self.last_preview = pv
        levels = self._levels(state.t_cat_c, state.t_cl_c)
        nlp, sp = self._stages(pv)
        x0 = np.array([state.soc, state.t_cl_c, state.t_cat_c])
        use_warm = self.cfg.warm_start if warm is None else warm
        prev = self._prev
        if not use_warm:
            self._prev = None
        try:
            w0, lx0, lg0 = self._initial_guess(nlp, sp, x0, state.t_s, levels) if start is None else start
        finally:
            self._prev = prev
        pvec = np.concatenate([x0, levels, sp.ravel()])
        self._last_levels = levels
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            fn = nlp.solvers[solver or ("warm" if (use_warm and prev is not None) else "cold")]
            res = fn(x0=w0, p=pvec, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg, lam_x0=lx0, lam_g0=lg0)
            solve_ms = (time.perf_counter() - t0) * 1e3
            status, success, iters = solver_status(fn, self.cfg.solver)
            w = np.asarray(res["x"]).ravel()
            success = success and bool(np.all(np.isfinite(w)))
        except RuntimeError as err:  # evaluation errors inside the solver
            solve_ms = (time.perf_counter() - t0) * 1e3
            status, success, iters, res, w = f"exception: {err}"[-160:], False, -1, None, None
        self.last_cpu_ms = (time.process_time() - c0) * 1e3
        return nlp, sp, pv, res, w, status, success, iters, solve_ms

    def depart(self, state: PlantState, preview: Preview | None = None) -> bool:
        """The first (cold) solve, done before departure from the initial state: a real controller
        solves while parked. Stored as the plan the step-0 solve warm-starts from; its time is
        recorded apart from the on-road steps. Returns whether it succeeded."""
        nlp, sp, pv, res, w, status, success, iters, solve_ms = self.solve(0, state, warm=False, preview=preview)
        cpu_ms = self.last_cpu_ms
        # a failed departure solve retries as an on-road one does (fallback.retries, from its last
        # iterate), still parked: else step 0 has no plan to warm-start from and pays a cold solve
        # of cold_iter_factor x max_iter on the road (bin8-eco-mpc-estimated-hr20: 181 and 166
        # iterations at steps 0 and 1, the worst steps of the paper runs)
        (nlp, sp, pv, res, w, status, success, iters, solve_ms, cpu_ms,
         retried) = self._retry(0, state, preview, nlp, sp, pv, res, w, status, success, iters, solve_ms, cpu_ms)
        st = self.stats
        st.departure_ms, st.departure_cpu_ms = solve_ms, cpu_ms
        st.departure_iters, st.departure_status, st.departure_retries = iters, status, retried
        if success:
            self._store(nlp, res, w, sp, state.t_s)
        log.info("MPC departure solve: %s, %d iterations (%d retries), %.1f ms", status, iters, retried, solve_ms)
        return success

    def _retry(self, k: int, state: PlantState, preview: Preview | None, nlp, sp, pv, res, w, status: str,
               success: bool, iters: int, solve_ms: float, cpu_ms: float):
        """After a failed solve: ``fallback.retries`` in order, cheapest first, until one succeeds
        (from the failed solve's last iterate, the shifted plan or cold, as each says). Returns the
        last solve's (nlp, stage params, preview, result, solution, status, success), the summed
        iterations, wall and CPU ms, and how many retries ran."""
        retried = 0
        for i, r in enumerate(self.cfg.fallback.retries):
            if success:
                break
            last = None
            if r.start == "last" and res is not None and w is not None and np.all(np.isfinite(w)):
                last = (w, np.asarray(res["lam_x"]).ravel(), np.asarray(res["lam_g"]).ravel())
            nlp, sp, pv, res, w, status, success, it2, ms2 = self.solve(
                k, state, warm=r.start != "cold", solver=f"retry{i}", start=last, preview=preview)
            iters, solve_ms, retried = iters + max(it2, 0), solve_ms + ms2, i + 1
            cpu_ms += self.last_cpu_ms
        return nlp, sp, pv, res, w, status, success, iters, solve_ms, cpu_ms, retried

    def command(self, k: int, state: PlantState, preview: Preview | None = None) -> Command:
        """The engine request of step k (``preview``: this step's, else built from the builder)."""
        if k == 0 and self._prev is None and self.cfg.departure_solve and self.cfg.warm_start:
            self.depart(state, preview)
        nlp, sp, pv, res, w, status, success, iters, solve_ms = self.solve(k, state, preview=preview)
        cpu_ms = self.last_cpu_ms
        retried = 0
        if self._prev is not None and self.cfg.warm_start:
            (nlp, sp, pv, res, w, status, success, iters, solve_ms, cpu_ms,
             retried) = self._retry(k, state, preview, nlp, sp, pv, res, w, status, success, iters, solve_ms, cpu_ms)
            self.stats.retries += retried
            for i in range(retried):
                self.stats.retry_kinds[f"retry{i}"] = self.stats.retry_kinds.get(f"retry{i}", 0) + 1
        self.stats.solve_ms.append(solve_ms)
        self.stats.solve_cpu_ms.append(cpu_ms)
        self.stats.statuses.append(status)
        self.stats.iterations.append(iters)
        self._progress(k)
        info = {"solve_ms": solve_ms, "solve_cpu_ms": cpu_ms, "solver_status": status, "mpc_iter": iters,
                # long stages of this solve's NLP (the preview's own n_long counts 1 s steps when
                # the MPC merges a 1 s preview into its grid)
                "mpc_n_long": int(np.count_nonzero(sp[self.cfg.h_r:, 3])),
                "mpc_t_end_pred_s": pv.t_end_pred_s, "mpc_retry": retried}
        if success:
            sol = self._store(nlp, res, w, sp, state.t_s)
            slack = self._plan_violation(sol, self._last_levels)
            if slack > self.cfg.infeasible_slack_tol:
                self.stats.infeasible += 1
            info.update(mpc_fallback="none", mpc_slack_max=slack, mpc_obj_g=float(res["f"]),
                        mpc_soc_end_pred=float(sol.x[-1, 0] * X_SCALE[0]))
            return self._engine_command(sol.u[0], state, info)
        return self._fallback(k, state, info)

    @staticmethod
    def _plan_violation(sol: _Solution, lv: np.ndarray) -> float:
        """Largest violation of the (backed-off) constraint levels along the optimal plan (SOC
        units for SOC, C for temperatures), from its states, not from the slack variables (an
        interior-point solution keeps unneeded slacks at ~mu / weight > 0)."""
        x = sol.x[1:] * X_SCALE
        soc, t_cl, t_cat = x[:, 0], x[:, 1], x[:, 2]
        v = [lv[0] - soc, soc - lv[1], lv[2] - t_cl, t_cl - lv[3], lv[4] - t_cat,
             [lv[5] - soc[-1], soc[-1] - lv[6]]]
        return float(max(0.0, max(np.max(a) for a in v)))

    def _store(self, nlp: StageNLP, res, w: np.ndarray, sp: np.ndarray, t_now: float) -> _Solution:
        lam_x = np.asarray(res["lam_x"]).ravel()
        lam_g = np.asarray(res["lam_g"]).ravel()
        sol = _Solution(t_nodes=t_now + np.concatenate([[0.0], np.cumsum(sp[:, 0])]),
                        x=w[nlp.xi], u=w[nlp.ui], lam_u=lam_x[nlp.ui], lam_x_state=lam_x[nlp.xi],
                        lam_dyn=lam_g[nlp.gi_dyn], lam_path=lam_g[nlp.gi_path],
                        lam_init=lam_g[nlp.gi_init], lam_end=lam_g[nlp.gi_end], t_solved=t_now)
        # zero-duration tail stages collapse onto the end time: keep the node times increasing
        # so that interpolation in the next shift is well defined
        sol.t_nodes = sol.t_nodes + 1e-6 * np.arange(len(sol.t_nodes))
        self._prev = sol
        return sol

    def _progress(self, k: int) -> None:
        """A log line every ``PROGRESS_EVERY`` steps: position in the trip, rate, ETA."""
        if k == 0:
            self._t_loop0 = time.perf_counter()
        n = len(self.preview.v) - 1
        if k % PROGRESS_EVERY == 0 or k + 1 == n:
            self.stats.load1.append(os.getloadavg()[0])   # solve times depend on it: recorded beside them
        if (k + 1) % PROGRESS_EVERY == 0 or k + 1 == n:
            el = time.perf_counter() - self._t_loop0
            rate = (k + 1) / el if el > 0 else float("inf")
            log.info("MPC step %d/%d (%.1f steps/s, ETA %.0f s): solve median %.1f ms, fallbacks %d",
                     k + 1, n, rate, (n - k - 1) / rate, float(np.median(self.stats.solve_ms)),
                     self.stats.fallbacks)

    def _engine_command(self, u: np.ndarray, state: PlantState, info: dict) -> Command:
        """A stage's inputs as the engine request the plant gets. Indicator: the engine share of
        the planned battery power, on iff it is at least the indicator's centre. Decision: on iff
        the planned on-share of the stage is at least one half, at the planned P_eng."""
        if self.cfg.engine_switching == "indicator":
            p_eng = state.p_trac_w + state.p_aux_w - float(u[0]) * 1e3
            on = p_eng >= self.cfg.smoothing.engine_on_center_w
        else:
            p_eng, on = float(u[0]) * 1e3, float(u[1]) >= 0.5
        return Command(p_eng_w=max(p_eng, 0.0) if on else 0.0, engine_on=bool(on), info=info)

    def _fallback(self, k: int, state: PlantState, info: dict) -> Command:
        fb = self.cfg.fallback
        prev = self._prev
        kind = "rule"
        cmd: Command | None = None
        if fb.policy == "shifted_plan" and prev is not None and state.t_s - prev.t_solved <= fb.max_plan_age:
            j = int(np.clip(np.searchsorted(prev.t_nodes, state.t_s + 0.5, side="right") - 1, 0, len(prev.u) - 1))
            kind = "shifted_plan"
            cmd = self._engine_command(prev.u[j], state, {})
        if cmd is None:
            r = self.rule.command(k, state)
            cmd = Command(p_eng_w=r.p_eng_w, engine_on=r.engine_on) if r.p_eng_w is not None else Command(p_bat_w=r.p_bat_w)
        self.stats.fallbacks += 1
        self.stats.fallback_kinds[kind] = self.stats.fallback_kinds.get(kind, 0) + 1
        log.warning("MPC solve failed at t=%.0f s (%s): fallback %s", state.t_s, info["solver_status"], kind)
        info.update(mpc_fallback=kind, mpc_slack_max=float("nan"), mpc_obj_g=float("nan"),
                    mpc_soc_end_pred=float("nan"))
        return Command(p_bat_w=cmd.p_bat_w, p_eng_w=cmd.p_eng_w, engine_on=cmd.engine_on, info=info)
