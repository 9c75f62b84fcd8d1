"""Multi-horizon economic MPC for the power split (paper section 4, Eq. 7-12; SPEC section 6).

Problem solved every second (stages k = 0..N-1: ``n_short`` stages of 1 s, then long stages to
the predicted trip end, from :class:`iptm.forecast.preview.Preview`: of ``dt2_s`` after the short
range (the paper), or with ``long_grid.anchor = trip`` ending at multiples of ``dt2_s`` of trip
time, and of ``far_s`` beyond ``far_after_s``; see ``_long_stages``)::

    min  sum_k dt_k m_fuel(P_eng,k, T_cl,k)  +  L1 penalties on the slacks  (+ 1e-5 g/kW^2 P_bat^2)
    s.t. x_{k+1} = RK4_{dt_k}(x_k, P_bat,k)         x = (SOC, T_cl, T_cat)
         0 <= P_eng,k = P_trac,k + P_aux - P_bat,k <= P_eng,max,  -P_chg,max <= P_bat,k,
         battery power actually drawn <= P_dis,max
         SOC_min <= SOC_{k+1} <= SOC_max,  T_cl,min <= T_cl,{k+1} <= T_cl,max,  T_cat,{k+1} >= T_cat,min
            (soft: exact-penalty slacks; the catalyst floor only once T_cat has reached it)
         0.99 SOC_init <= SOC_N <= 1.01 SOC_init (soft, at the predicted trip end)

Engine on/off inside the NLP (the "documented method"): the engine is on with the smooth indicator
``on = logistic((P_eng - P_on) / w)`` where ``P_on`` is the plant's own threshold
(``plant.engine_on_min_w``: a battery command leaving less than that for the engine turns it off).
The engine *delivers* ``on * P_eng``; the battery supplies the rest (so below the threshold the
battery covers the whole demand, exactly what the plant does), fuel is ``on * alpha(T_cl) *
f_OOL(P_eng)`` (idle fuel included in f_OOL, so the idle-fuel jump becomes a smooth step), and the
catalyst follows ``on * (engine-on Eq. 6) + (1 - on) * (engine-off Eq. 6)``. In the first
``hull_long_stages`` long stages, ``long_stage_model = hull`` replaces the indicator by the stage's
mean engine power on the convex hull of engine-off and the OOL (``_stage_function``). The remaining kinks
(OOL tables, alpha clip, heater and thermostat switches) use the models' ``smooth`` variants. The
first stage's battery power goes to the plant as ``Command(p_bat_w=...)``; the plant applies the
true switching (engine on iff the engine's share is at least ``P_on``) and all limits.

The NLP is built once per run (CasADi SX, parametric in the initial state, the stage durations,
traction powers, speeds, and the constraint levels). The long horizon shrinks as the trip goes on;
instead of rebuilding, solvers for a few long-stage capacities (n_max, n_max/2, ... >=
``min_long_stages``) are prebuilt before the loop, each solve uses the smallest that fits, and
the unused tail stages get zero duration (identity dynamics, no fuel), so the terminal state is the
state at the predicted end. Variables and constraints are stage-ordered (x_k, u_k, then dynamics k,
path k), which FATROP's structure detection needs. Each solve is warm started from the previous
solution shifted in time by 1 s (primal x0 and the multipliers lam_x0, lam_g0, mapped stage by
stage through absolute time).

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
import math
import os
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from iptm.control import nlp_cache
from iptm.control.mpc_config import MPCConfig
from iptm.control.rule_based import RuleBasedController, RuleBasedParams
from iptm.forecast.preview import Preview, PreviewBuilder
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, PlantState
from iptm.vehicle import models as m
from iptm.vehicle import ops
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)

NX = 3                                   # SOC, T_cl (C), T_cat (C)
# controls per stage: indicator: P_bat (kW), then the slacks of SOC, T_cl, T_cat; decision: P_eng
# (kW), engine on-share, then the slacks. The last stage's SOC slack also softens the terminal
# window (one variable fewer per stage than a terminal slack of its own: smaller Riccati blocks)
NU = {"indicator": 4, "decision": 5}
IS = {"indicator": 1, "decision": 2}     # index of the first slack in u
X_SCALE = np.array([1.0, 10.0, 100.0])   # decision state = physical / scale
NSP = 4                                  # stage parameters: dt, P_trac (kW), v, mask
NGP = 7                                  # global parameters after x0: soc lo/hi, cl lo/hi, cat, end lo/hi
NG_PATH = 7                              # eng, p_bat drawn, soc lo/hi, cl lo/hi, cat
X_LB = np.array([0.005, -60.0, -60.0]) / X_SCALE   # physical validity only (not the constraints)
X_UB = np.array([0.995, 160.0, 2000.0]) / X_SCALE
CAT_OFF = -1.0e4                          # catalyst floor value when the floor is not active
PROGRESS_EVERY = 100                      # steps between progress log lines
OK_STATUS = {"Solve_Succeeded", "Solved_To_Acceptable_Level", "Feasible_Point_Found"}


def best_efficiency_power_w(p: VehicleParams) -> float:
    """The engine power of least fuel per unit of work on the warm OOL (argmin f(P) / P), W: the
    point where the line from the origin (engine off) touches the fuel curve."""
    grid = np.linspace(500.0, p.engine.p_max_w, 4000)
    return float(grid[np.argmin(np.asarray(m.fuel_rate_warm_gps(p, grid)) / grid)])


def _stage_function(p: VehicleParams, p_aux_w: float, t_amb_c: float, heating: bool,
                    cfg: MPCConfig, long: bool = False) -> ca.Function:
    """One stage: (x_dec, u, stage params) -> (x_next_dec, fuel g, P_eng kW, P_bat drawn kW).

    ``engine_switching == "indicator"``: u[0] = P_bat (kW), on = logistic indicator of P_eng;
    ``"decision"``: u[0] = P_eng when on (kW), u[1] = on in [0, 1] (share of the stage the engine
    runs), P_bat follows from the bus balance.

    ``long`` with ``long_stage_model == "hull"`` (indicator only): P_eng is the stage's *mean*
    engine power, delivered by running the engine at the best-efficiency point P* for the share
    P_eng / P* of the stage and off otherwise (the battery buffers within the stage), or at P_eng
    all the time above P*. Fuel is then the convex hull of {off} and the warm fuel curve, a line
    from the origin tangent at P* (a long stage lasts dt2_s: the engine can run part of it, which
    the on/off indicator of a stage's mean demand cannot express; it made the 10 s long horizon
    see engine work dearer than it is, and the MPC charged early, issue 14). The catalyst sees the
    on-share, the battery and the coolant the stage's mean powers and fuel (the battery buffering
    within the stage is not modelled: modelled by time shares, it cancelled the gain, issue 14)."""
    sm = cfg.smoothing
    xd = ca.SX.sym("x", NX)
    u = ca.SX.sym("u", NU[cfg.engine_switching])
    sp = ca.SX.sym("sp", NSP)
    dt, p_trac, v = sp[0], sp[1] * 1e3, sp[2]
    hull = long and cfg.long_stage_model == "hull"
    p_run = None
    if cfg.engine_switching == "indicator":
        p_eng = p_trac + p_aux_w - u[0] * 1e3
        if hull:
            p_star = best_efficiency_power_w(p)
            on = p_eng / p_star - ops.relu(p_eng / p_star - 1.0, sm.power_w / p_star)
            p_run = p_star + ops.relu(p_eng - p_star, sm.power_w)   # engine power while it runs
        else:
            on = ops.step(p_eng - sm.engine_on_center_w, sm.engine_on_w)
    else:
        p_eng = u[0] * 1e3
        on = u[1]
    p_eng_del = p_eng if hull else on * p_eng
    p_drawn = p_trac + p_aux_w - p_eng_del
    # keep the battery model's square root real during iterations (the limit itself is a constraint)
    p_cap = 0.98 * float(np.min(np.asarray(p.battery.u_oc_v)[np.asarray(p.battery.soc_grid) >= 0.3]) ** 2
                         / (4.0 * p.battery.r_dis_ohm))
    p_soc = p_drawn - ops.relu(p_drawn - p_cap, sm.power_w)
    p_op = p_eng if p_run is None else p_run    # the engine's operating point while on
    omega = m.engine_speed_radps(p, p_op, sm.power_w)
    tau = m.engine_torque_nm(p, p_op, sm.power_w)

    f_warm = m.fuel_rate_warm_gps(p, p_op, sm.power_w)

    def rhs(x):
        soc, t_cl, t_cat = x[0], x[1], x[2]
        fuel = on * m.alpha(p, t_cl, sm.temp_c) * f_warm
        d_soc = m.soc_derivative(p, soc, p_soc)
        d_cl = m.coolant_derivative(p, t_cl, t_amb_c, v, p_eng_del, fuel, heating, sm.temp_c)
        d_cat = m.catalyst_derivative(p, t_cat, t_amb_c, v, omega, tau, on, sm.temp_c)
        return ca.vertcat(d_soc, d_cl, d_cat), fuel

    x = xd * X_SCALE
    k1, fuel0 = rhs(x)
    if cfg.integrator == "euler":
        x_next = x + dt * k1
    else:
        k2, _ = rhs(x + 0.5 * dt * k1)
        k3, _ = rhs(x + 0.5 * dt * k2)
        k4, _ = rhs(x + dt * k3)
        x_next = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("stage", [xd, u, sp], [x_next / X_SCALE, fuel0 * dt, p_eng * 1e-3, p_drawn * 1e-3],
                       ["x", "u", "sp"], ["x_next", "fuel_g", "p_eng_kw", "p_drawn_kw"])


@dataclass
class _NLP:
    """One prebuilt solver for ``n`` stages (``n_short`` of 1 s + ``n - n_short`` long)."""
    n: int
    solvers: dict[str, ca.Function]   # "warm", "cold" (departure), "retry<i>" (fallback.retries)
    xi: np.ndarray        # (n+1, NX) indices of the states in w
    ui: np.ndarray        # (n, nu) indices of the controls in w
    gi_dyn: np.ndarray    # (n, NX)
    gi_path: np.ndarray   # (n, NG_PATH)
    gi_init: np.ndarray   # (NX,)
    gi_end: np.ndarray    # (2,)
    nw: int
    ng: int
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    key: str | None = None          # structure hash (compile.mode = cached)
    compiled: bool = False          # solvers run the cached compiled library
    opts: dict = field(default_factory=dict)   # nlpsol options of each solver (for a reload)
    expr: dict | None = None        # the (mapped, MX) NLP: what compile_missing generates code from


@dataclass
class _Solution:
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


def _status(solver: ca.Function, kind: str) -> tuple[str, bool, int]:
    st = solver.stats()
    status = str(st.get("return_status", "unknown"))
    success = bool(st.get("success", False)) or status in OK_STATUS
    if kind == "fatrop":  # fatrop reports an integer code (0 = converged)
        status = "Solve_Succeeded" if success else f"fatrop_return_{status}_{st.get('unified_return_status', '')}"
    iters = int(st.get("iter_count", -1)) if st.get("iter_count") is not None else -1
    return status, success, iters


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
        self.stage_fn = _stage_function(vehicle, self.p_aux_w, conditions.t_amb_c, conditions.heating, cfg)
        self.stage_fn_long = _stage_function(vehicle, self.p_aux_w, conditions.t_amb_c, conditions.heating,
                                             cfg, long=True)
        # long-stage capacities: from the first preview (with slack for a slower forecast)
        n_long0 = len(self._long_stages(preview.at(0))[0])
        cap = max(int(math.ceil(n_long0 * (1 + cfg.capacity_margin))) + 1, cfg.min_long_stages)
        if cfg.capacities == "trip":
            caps = [cap]
            while caps[-1] / cfg.bucket_factor >= cfg.min_long_stages:
                caps.append(int(math.ceil(caps[-1] / cfg.bucket_factor)))
        else:   # a fixed ladder: trips of similar length share NLP structures (and compiled code)
            caps = [cfg.min_long_stages]
            while caps[-1] < cap:
                caps.append(max(caps[-1] + 1, int(math.ceil(caps[-1] * cfg.bucket_factor))))
        self.cache_dir = nlp_cache.cache_dir(cfg.compile.cache_dir)
        t0 = time.perf_counter()
        self.nlps = {c: self._build(cfg.h_r + c) for c in sorted(set(caps))}
        self.build_s = time.perf_counter() - t0
        self.compile_s = 0.0
        n_comp = sum(n.compiled for n in self.nlps.values())
        log.info("MPC (%s, H_r=%d): built %d NLPs with long capacities %s in %.2f s (%d compiled)",
                 cfg.solver, cfg.h_r, len(self.nlps), sorted(self.nlps), self.build_s, n_comp)
        missed = [f"n={n.n} key {n.key[:12]}" for n in self.nlps.values() if n.key and not n.compiled]
        if missed:
            log.warning("NLP cache miss in %s for %d of %d NLPs (%s): they run interpreted (same results, "
                        "slower solves); the pipeline's mpc_compile rule compiles them", self.cache_dir,
                        len(missed), len(self.nlps), ", ".join(missed))

    # --- NLP construction ---------------------------------------------------------------------

    def _stage_terms(self, long: bool = False) -> ca.Function:
        """Everything one stage adds to the NLP: (x_k, u_k, sp_k, gp) -> (x_next, objective term,
        path constraints, next SOC). Mapped over the short and over the long stages, so the NLP
        (and its compiled code) holds each variant once, whatever the number of stages."""
        cfg, pen = self.cfg, self.cfg.penalties
        nu, i_s = NU[cfg.engine_switching], IS[cfg.engine_switching]
        x, u = ca.SX.sym("x", NX), ca.SX.sym("u", nu)
        sp, gp = ca.SX.sym("sp", NSP), ca.SX.sym("gp", NX + NGP)
        soc_lo, soc_hi, cl_lo, cl_hi, cat_lo = (gp[NX + i] for i in range(5))
        xn, fuel, p_eng_kw, p_drawn_kw = (self.stage_fn_long if long else self.stage_fn)(x, u, sp)
        mask = sp[3]
        wt = mask + pen.masked_stage_factor * (1 - mask)
        f = fuel + wt * (pen.soc_g * u[i_s] + pen.t_cl_g_per_c * u[i_s + 1] + pen.t_cat_g_per_c * u[i_s + 2])
        f += pen.p_bat_reg_g_per_kw2 * (sp[0] + 1e-2) * u[0] ** 2
        y = xn * X_SCALE
        # indicator: P_eng (kW) in [0, max]; decision: P_bat drawn (kW) >= -P_chg,max
        first = sp[1] + self.p_aux_w * 1e-3 - u[0] if cfg.engine_switching == "indicator" else p_drawn_kw
        path = ca.vertcat(
            first,                                                    # see lbg/ubg below
            p_drawn_kw,                                               # <= P_dis,max (kW)
            y[0] + u[i_s] - soc_lo, soc_hi - y[0] + u[i_s],           # >= 0
            (y[1] + u[i_s + 1] - cl_lo) / 10.0, (cl_hi - y[1] + u[i_s + 1]) / 10.0,
            (y[2] + u[i_s + 2] - cat_lo) / 100.0)
        return ca.Function("stage_terms", [x, u, sp, gp], [xn, f, path, y[0]])

    def _build(self, n: int) -> _NLP:
        """The NLP of ``n`` stages. Variables and constraints are stage-ordered (x_k, u_k; then
        dynamics k, [initial condition], path k, [terminal window]), which FATROP's structure
        detection needs; the stage terms are one mapped function (``_stage_terms``)."""
        cfg = self.cfg
        nu, i_s = NU[cfg.engine_switching], IS[cfg.engine_switching]
        nz = NX + nu
        nw = n * nz + NX
        w = ca.MX.sym("w", nw)
        pp = ca.MX.sym("p", NX + NGP + n * NSP)
        gp = pp[:NX + NGP]
        sp = ca.reshape(pp[NX + NGP:], NSP, n)
        z = ca.reshape(w[:n * nz], nz, n)
        xs = ca.horzcat(z[:NX, :], w[n * nz:])
        us = z[NX:, :]
        # stages 0..h-1 are the short ones (1 s); of the long ones, the first hull_long_stages use
        # the long-stage model, the rest the short stages' model
        terms = []
        for a, b_, long in self._segments(n):
            terms.append(self._stage_terms(long).map(b_ - a, "serial")(xs[:, a:b_], us[:, a:b_], sp[:, a:b_], gp))
        xn, fk, path, soc_next = (ca.horzcat(*(t[i] for t in terms)) for i in range(4))
        end_lo, end_hi = gp[NX + 5], gp[NX + 6]
        u_last = us[:, n - 1]
        soc_end = soc_next[0, n - 1]
        # the terminal window is softened by the last stage's SOC slack, at soc_end_g on top of
        # that stage's own SOC penalty
        end = ca.vertcat(soc_end + u_last[i_s] - end_lo, end_hi - soc_end + u_last[i_s])
        init = xs[:, 0] - gp[:NX] / X_SCALE
        g_all = ca.vertcat(ca.vec(xs[:, 1:] - xn), init, ca.vec(path), end)
        o_init, o_path, o_end = NX * n, NX * n + NX, NX * n + NX + NG_PATH * n
        xi = np.zeros((n + 1, NX), int)
        ui = np.zeros((n, nu), int)
        gi_dyn = np.zeros((n, NX), int)
        gi_path = np.zeros((n, NG_PATH), int)
        gi_init = np.zeros(NX, int)
        gi_end = np.zeros(2, int)
        perm, eq = [], []
        for k in range(n):
            xi[k] = k * nz + np.arange(NX)
            ui[k] = k * nz + NX + np.arange(nu)
            gi_dyn[k] = len(perm) + np.arange(NX); perm += list(range(k * NX, (k + 1) * NX)); eq += [True] * NX
            if k == 0:
                gi_init[:] = len(perm) + np.arange(NX); perm += list(range(o_init, o_init + NX)); eq += [True] * NX
            gi_path[k] = len(perm) + np.arange(NG_PATH)
            perm += list(range(o_path + k * NG_PATH, o_path + (k + 1) * NG_PATH)); eq += [False] * NG_PATH
            if k == n - 1:
                gi_end[:] = len(perm) + np.arange(2); perm += [o_end, o_end + 1]; eq += [False, False]
        xi[n] = n * nz + np.arange(NX)
        ng = len(perm)
        nlp = {"x": w, "p": pp, "f": ca.sum2(fk) + cfg.penalties.soc_end_g * u_last[i_s], "g": g_all[perm]}
        key, lib = None, None
        if cfg.compile.mode == "cached":
            cc = cfg.compile
            key = nlp_cache.structure_key(ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]]),
                                          cfg.solver, cc.compiler, cc.flags)
            lib = nlp_cache.lookup(self.cache_dir, key)
        opts = dict(cfg.solver_options.get("common", {}))
        opts.setdefault("print_time", False)
        sub = dict(cfg.solver_options.get(cfg.solver, {}))
        if cfg.solver == "ipopt":
            opts["ipopt"] = sub
        else:
            opts.update({"structure_detection": "auto", "equality": eq, "fatrop": sub})
        # interpreted: the mapped MX NLP expanded to SX, or kept mapped (compile.interpreted)
        opts.setdefault("expand", cfg.compile.interpreted == "expanded")
        if cfg.jit:
            opts.update({"jit": True, "compiler": "shell",
                         "jit_options": {"flags": ["-O1"], "verbose": False}})
        # the departure solve gets a larger iteration budget: same NLP, own solver; the retries
        # after a failed warm solve their own budgets and tolerances (fallback.retries)
        warm_sub = dict(sub)
        if cfg.warm_bound_push is not None and cfg.solver == "fatrop":
            # warm starts sit on their bounds (zero slacks): keep them there, not pushed inside
            warm_sub.update(bound_push=cfg.warm_bound_push, bound_frac=cfg.warm_bound_push)
        subs = {"warm": warm_sub, "cold": {**sub, "max_iter": int(sub.get("max_iter", 100) * cfg.cold_iter_factor)}}
        for i, r in enumerate(cfg.fallback.retries):
            subs[f"retry{i}"] = {**(warm_sub if r.start != "cold" else sub), "max_iter": r.max_iter,
                                 **({"tol": r.tol} if r.tol is not None else {})}
        all_opts = {name: {**opts, cfg.solver: sb} for name, sb in subs.items()}
        src = nlp if lib is None else str(lib)
        if lib is not None:
            for o in all_opts.values():
                o.pop("expand", None)
        solvers = {name: ca.nlpsol(f"mpc{n}_{name}", cfg.solver, src, o) for name, o in all_opts.items()}
        b = self.p.battery
        lbx = np.zeros(nw); ubx = np.full(nw, np.inf)
        for k in range(n + 1):
            lbx[xi[k]] = X_LB; ubx[xi[k]] = X_UB
        ind = cfg.engine_switching == "indicator"
        for k in range(n):
            lbx[ui[k][0]] = -b.p_chg_max_w * 1e-3 if ind else 0.0
            ubx[ui[k][0]] = (b.p_dis_max_w if ind else self.p.engine.p_max_w) * 1e-3
            if not ind:
                lbx[ui[k][1]], ubx[ui[k][1]] = 0.0, 1.0
        lbg = np.zeros(ng); ubg = np.zeros(ng)
        for k in range(n):
            gp_ = gi_path[k]
            lbg[gp_] = [0.0 if ind else -b.p_chg_max_w * 1e-3, -np.inf, 0, 0, 0, 0, 0]
            ubg[gp_] = [self.p.engine.p_max_w * 1e-3 if ind else np.inf, b.p_dis_max_w * 1e-3,
                        np.inf, np.inf, np.inf, np.inf, np.inf]
        lbg[gi_end] = 0.0; ubg[gi_end] = np.inf
        return _NLP(n, solvers, xi, ui, gi_dyn, gi_path, gi_init, gi_end, nw, ng, lbx, ubx,
                    lbg, ubg, key=key, compiled=lib is not None, opts=all_opts, expr=nlp)

    def _is_long_model(self, k: int) -> bool:
        """Whether stage k uses the long-stage model (``long_stage_model``, ``hull_long_stages``)."""
        cfg = self.cfg
        if cfg.long_stage_model == "indicator" or k < cfg.h_r:
            return False
        n_hull = cfg.hull_stages(self.preview.mode)
        return n_hull is None or k < cfg.h_r + n_hull

    def _segments(self, n: int) -> list[tuple[int, int, bool]]:
        """Runs of consecutive stages of one model: (first, end, long model)."""
        out: list[tuple[int, int, bool]] = []
        for k in range(n):
            lm = self._is_long_model(k)
            if out and out[-1][2] == lm:
                out[-1] = (out[-1][0], k + 1, lm)
            else:
                out.append((k, k + 1, lm))
        return out

    def compile_missing(self) -> float:
        """Compile every prebuilt NLP the cache lacks (compile.mode = cached), load the compiled
        solvers, and return the compile seconds. Never called from a run: an explicit step."""
        if self.cfg.compile.mode != "cached":
            raise ValueError("mpc.compile.mode is 'off': nothing to compile")
        cc, total = self.cfg.compile, 0.0
        for _cap, nlp in self.nlps.items():
            if nlp.compiled:
                continue
            lib = nlp_cache.lookup(self.cache_dir, nlp.key)
            if lib is None:
                # code from the mapped (not expanded) NLP: the stage terms appear once in it
                gen = ca.nlpsol(f"gen{nlp.n}", self.cfg.solver, nlp.expr, {**nlp.opts["warm"], "expand": False})
                lib, sec = nlp_cache.compile_solver(gen, nlp.key, self.cache_dir, cc.compiler, cc.flags,
                                                    {"n_stages": nlp.n, "h_r": self.cfg.h_r, "solver": self.cfg.solver})
                total += sec
            nlp.solvers = {name: ca.nlpsol(f"mpc{nlp.n}_{name}", self.cfg.solver, str(lib),
                                           {k: v for k, v in o.items() if k != "expand"})
                           for name, o in nlp.opts.items()}
            nlp.compiled = True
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

    def _stages(self, pv: Preview) -> tuple[_NLP, np.ndarray]:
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

    def _initial_guess(self, nlp: _NLP, sp: np.ndarray, x0: np.ndarray, t_now: float,
                       levels: np.ndarray):
        if self._prev is not None:
            return self._shifted(nlp, sp, x0, t_now)
        # cold: roll the NLP's own model out under the rule-based controller (charge sustaining,
        # thermally safe), slacks set to the violations of that rollout
        i_s = IS[self.cfg.engine_switching]
        w0 = np.zeros(nlp.nw)
        x = x0 / X_SCALE
        rule = RuleBasedController(self.baseline, self.p, self.soc_target)
        on_prev, t = False, t_now
        for k in range(nlp.n):
            y_phys = x * X_SCALE
            demand = sp[k, 1] * 1e3 + self.p_aux_w
            st = PlantState(k, t, 0.0, sp[k, 2], float(y_phys[0]), float(y_phys[1]), float(y_phys[2]),
                            on_prev, sp[k, 1] * 1e3, self.p_aux_w, self.t_amb_c)
            r = rule.command(k, st)
            if r.p_eng_w is not None:
                p_eng = r.p_eng_w if r.engine_on else 0.0
                on_prev = bool(r.engine_on)
            else:
                p_eng = demand - r.p_bat_w
                on_prev = p_eng > 0
            p_bat = np.clip(demand - p_eng, -self.p.battery.p_chg_max_w, self.p.battery.p_dis_max_w)
            if self.cfg.engine_switching == "indicator":
                u = np.array([p_bat * 1e-3, 0, 0, 0])
            else:
                u = np.array([(demand - p_bat) * 1e-3 if on_prev else 0.0, 1.0 if on_prev else 0.0, 0, 0, 0])
            w0[nlp.xi[k]] = x
            xn = np.asarray((self.stage_fn_long if self._is_long_model(k) else self.stage_fn)(x, u, sp[k])[0]).ravel()
            y = xn * X_SCALE
            u[i_s] = max(levels[0] - y[0], y[0] - levels[1], 0.0)
            u[i_s + 1] = max(levels[2] - y[1], y[1] - levels[3], 0.0)
            u[i_s + 2] = max(levels[4] - y[2], 0.0)
            w0[nlp.ui[k]] = u
            x = np.clip(xn, X_LB, X_UB)
            t += sp[k, 0]
        w0[nlp.xi[nlp.n]] = x
        y = x * X_SCALE
        j = nlp.ui[nlp.n - 1][i_s]
        w0[j] = max(w0[j], levels[5] - y[0], y[0] - levels[6], 0.0)
        return w0, np.zeros(nlp.nw), np.zeros(nlp.ng)

    def _shifted(self, nlp: _NLP, sp: np.ndarray, x0: np.ndarray, t_now: float):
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
              start: tuple | None = None):
        """Solve the NLP of step k from ``state`` without changing the controller (no stats, no
        stored plan). ``warm``: start from the shifted previous solution (default: the config's
        ``warm_start``) or from the cold rule-based rollout; ``start`` = (x0, lam_x0, lam_g0)
        instead (a failed solve's last iterate). ``solver``: which of the NLP's solvers (default
        "warm" for a warm start, else "cold"; "retry<i>" for fallback.retries[i]). Returns (nlp,
        stage params, result dict or None, solution vector or None, status, success, iterations,
        solve ms)."""
        pv = self.preview.at(k, state.p_trac_w)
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
            status, success, iters = _status(fn, self.cfg.solver)
            w = np.asarray(res["x"]).ravel()
            success = success and bool(np.all(np.isfinite(w)))
        except RuntimeError as err:  # evaluation errors inside the solver
            solve_ms = (time.perf_counter() - t0) * 1e3
            status, success, iters, res, w = f"exception: {err}"[-160:], False, -1, None, None
        self.last_cpu_ms = (time.process_time() - c0) * 1e3
        return nlp, sp, pv, res, w, status, success, iters, solve_ms

    def depart(self, state: PlantState) -> bool:
        """The first (cold) solve, done before departure from the initial state: a real controller
        solves while parked. Stored as the plan the step-0 solve warm-starts from; its time is
        recorded apart from the on-road steps. Returns whether it succeeded."""
        nlp, sp, pv, res, w, status, success, iters, solve_ms = self.solve(0, state, warm=False)
        st = self.stats
        st.departure_ms, st.departure_cpu_ms = solve_ms, self.last_cpu_ms
        st.departure_iters, st.departure_status = iters, status
        if success:
            self._store(nlp, res, w, sp, state.t_s)
        log.info("MPC departure solve: %s, %d iterations, %.1f ms", status, iters, solve_ms)
        return success

    def command(self, k: int, state: PlantState) -> Command:
        if k == 0 and self._prev is None and self.cfg.departure_solve and self.cfg.warm_start:
            self.depart(state)
        nlp, sp, pv, res, w, status, success, iters, solve_ms = self.solve(k, state)
        cpu_ms = self.last_cpu_ms
        retried = 0
        if self._prev is not None and self.cfg.warm_start:
            # a failed warm-started solve: the retries, cheapest first, until one succeeds
            for i, r in enumerate(self.cfg.fallback.retries):
                if success:
                    break
                last = None
                if r.start == "last" and res is not None and w is not None and np.all(np.isfinite(w)):
                    last = (w, np.asarray(res["lam_x"]).ravel(), np.asarray(res["lam_g"]).ravel())
                nlp, sp, pv, res, w, status, success, it2, ms2 = self.solve(
                    k, state, warm=r.start != "cold", solver=f"retry{i}", start=last)
                iters, solve_ms, retried = iters + max(it2, 0), solve_ms + ms2, i + 1
                cpu_ms += self.last_cpu_ms
                self.stats.retries += 1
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

    def _store(self, nlp: _NLP, res, w: np.ndarray, sp: np.ndarray, t_now: float) -> _Solution:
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
