"""The MPC's nonlinear program (paper section 4, Eq. 7-12; SPEC section 6): the stage-ordered
problem over the stages of :mod:`iptm.control.mpc_stage`, its bounds, its solvers, and its cold
initial guess. The receding-horizon loop that solves it every
second is :mod:`iptm.control.mpc`.

Stages k = 0..N-1 (``h_r`` short stages of 1 s, then the long ones to the predicted trip end)::

    min  sum_k dt_k m_fuel(P_eng,k, T_cl,k)  +  L1 penalties on the slacks  (+ 1e-5 g/kW^2 P_bat^2)
    s.t. x_{k+1} = RK4_{dt_k}(x_k, P_bat,k)         x = (SOC, T_cl, T_cat)
         0 <= P_eng,k = P_trac,k + P_aux - P_bat,k <= P_eng,max,  -P_chg,max <= P_bat,k,
         battery power actually drawn <= P_dis,max
         SOC_min <= SOC_{k+1} <= SOC_max,  T_cl,min <= T_cl,{k+1} <= T_cl,max,  T_cat,{k+1} >= T_cat,min
            (soft: exact-penalty slacks; the catalyst floor only once T_cat has reached it)
         0.99 SOC_init <= SOC_N <= 1.01 SOC_init (soft, at the predicted trip end)

The NLP is CasADi, parametric in the initial state, the constraint levels and, per stage, the
duration, traction power, speed and a mask (``NSP``), so one NLP serves a whole run; stages of zero
duration are the identity without fuel, which lets an NLP of ``n`` stages carry a shorter horizon.
Variables and constraints are stage-ordered (x_k, u_k; then dynamics k, path k), which FATROP's
structure detection needs. The stage terms are one mapped function per stage model, so the NLP
(and its compiled code, :mod:`iptm.control.nlp_cache`) holds each once whatever the number of stages.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Iterable

import casadi as ca
import numpy as np

from iptm.control import nlp_cache
from iptm.control.mpc_config import MPCConfig
from iptm.control.mpc_stage import IS, NSP, NU, NX, X_SCALE, stage_function
from iptm.control.rule_based import RuleBasedController
from iptm.sim.plant import PlantState
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)

NGP = 7                                  # global parameters after x0: soc lo/hi, cl lo/hi, cat, end lo/hi
NG_PATH = 7                              # eng, p_bat drawn, soc lo/hi, cl lo/hi, cat
X_LB = np.array([0.005, -60.0, -60.0]) / X_SCALE   # physical validity only (not the constraints)
X_UB = np.array([0.995, 160.0, 2000.0]) / X_SCALE
OK_STATUS = {"Solve_Succeeded", "Solved_To_Acceptable_Level", "Feasible_Point_Found"}


@dataclass
class StageNLP:
    """One prebuilt solver for ``n`` stages (``h_r`` short + ``n - h_r`` long) and where each
    stage's variables and constraints sit in the NLP's vectors."""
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
class _Layout:
    """Stage order of the NLP's vectors: indices of each stage's states and controls in w and of
    its constraints in g, the permutation of the constraints built block by block into that order,
    and which of them are equalities (FATROP's structure detection)."""
    xi: np.ndarray
    ui: np.ndarray
    gi_dyn: np.ndarray
    gi_path: np.ndarray
    gi_init: np.ndarray
    gi_end: np.ndarray
    perm: list[int]
    eq: list[bool]


def _layout(n: int, nu: int) -> _Layout:
    """Variables (x_k, u_k, ..., x_n) and constraints (dynamics k, [initial condition], path k,
    [terminal window]) in stage order; the constraints are built as blocks (all dynamics, initial,
    all path, terminal), ``perm`` takes them into stage order."""
    nz = NX + nu
    o_init, o_path, o_end = NX * n, NX * n + NX, NX * n + NX + NG_PATH * n
    lay = _Layout(np.zeros((n + 1, NX), int), np.zeros((n, nu), int), np.zeros((n, NX), int),
                  np.zeros((n, NG_PATH), int), np.zeros(NX, int), np.zeros(2, int), [], [])
    perm, eq = lay.perm, lay.eq
    for k in range(n):
        lay.xi[k] = k * nz + np.arange(NX)
        lay.ui[k] = k * nz + NX + np.arange(nu)
        lay.gi_dyn[k] = len(perm) + np.arange(NX); perm += list(range(k * NX, (k + 1) * NX)); eq += [True] * NX
        if k == 0:
            lay.gi_init[:] = len(perm) + np.arange(NX); perm += list(range(o_init, o_init + NX)); eq += [True] * NX
        lay.gi_path[k] = len(perm) + np.arange(NG_PATH)
        perm += list(range(o_path + k * NG_PATH, o_path + (k + 1) * NG_PATH)); eq += [False] * NG_PATH
        if k == n - 1:
            lay.gi_end[:] = len(perm) + np.arange(2); perm += [o_end, o_end + 1]; eq += [False, False]
    lay.xi[n] = n * nz + np.arange(NX)
    return lay


def solver_status(solver: ca.Function, kind: str) -> tuple[str, bool, int]:
    """(return status, success, iterations) of the solver's last call."""
    st = solver.stats()
    status = str(st.get("return_status", "unknown"))
    success = bool(st.get("success", False)) or status in OK_STATUS
    if kind == "fatrop":  # fatrop reports an integer code (0 = converged)
        status = "Solve_Succeeded" if success else f"fatrop_return_{status}_{st.get('unified_return_status', '')}"
    iters = int(st.get("iter_count", -1)) if st.get("iter_count") is not None else -1
    return status, success, iters


def capacities(cfg: MPCConfig, n_long0: int) -> list[int]:
    """Long-stage capacities of the NLPs to prebuild, for a run whose first preview has ``n_long0``
    long stages. The long horizon shrinks as the trip goes on; instead of rebuilding, each solve
    uses the smallest prebuilt NLP that fits (its unused tail stages get zero duration)."""
    cap = max(int(math.ceil(n_long0 * (1 + cfg.capacity_margin))) + 1, cfg.min_long_stages)
    if cfg.capacities == "trip":   # n_max (with slack for a slower forecast), n_max / f, ...
        caps = [cap]
        while caps[-1] / cfg.bucket_factor >= cfg.min_long_stages:
            caps.append(int(math.ceil(caps[-1] / cfg.bucket_factor)))
    else:   # a fixed ladder: trips of similar length share NLP structures (and compiled code)
        caps = [cfg.min_long_stages]
        while caps[-1] < cap:
            caps.append(max(caps[-1] + 1, int(math.ceil(caps[-1] * cfg.bucket_factor))))
    return sorted(set(caps))


class NLPBuilder:
    """Builds the MPC's NLPs of one run (one vehicle, ambient, heating and config): the stage
    functions, and per stage count an NLP with its solvers, from compiled code when the cache
    (``mpc.compile``) holds its structure."""

    def __init__(self, vehicle: VehicleParams, p_aux_w: float, t_amb_c: float, heating: bool,
                 cfg: MPCConfig, preview_mode: str):
        self.p, self.cfg, self.p_aux_w, self.t_amb_c = vehicle, cfg, p_aux_w, t_amb_c
        self.n_hull = cfg.hull_stages(preview_mode)
        self.stage_fn = stage_function(vehicle, p_aux_w, t_amb_c, heating, cfg)
        self.stage_fn_long = stage_function(vehicle, p_aux_w, t_amb_c, heating, cfg, long=True)
        self.cache_dir = nlp_cache.cache_dir(cfg.compile.cache_dir)

    def is_long_model(self, k: int) -> bool:
        """Whether stage k uses the long-stage model (``long_stage_model``, ``hull_long_stages``)."""
        cfg = self.cfg
        if cfg.long_stage_model == "indicator" or k < cfg.h_r:
            return False
        return self.n_hull is None or k < cfg.h_r + self.n_hull

    def segments(self, n: int) -> list[tuple[int, int, bool]]:
        """Runs of consecutive stages of one model: (first, end, long model)."""
        out: list[tuple[int, int, bool]] = []
        for k in range(n):
            lm = self.is_long_model(k)
            if out and out[-1][2] == lm:
                out[-1] = (out[-1][0], k + 1, lm)
            else:
                out.append((k, k + 1, lm))
        return out

    def stage_terms(self, long: bool = False) -> ca.Function:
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
            first,                                                    # see _bounds
            p_drawn_kw,                                               # <= P_dis,max (kW)
            y[0] + u[i_s] - soc_lo, soc_hi - y[0] + u[i_s],           # >= 0
            (y[1] + u[i_s + 1] - cl_lo) / 10.0, (cl_hi - y[1] + u[i_s + 1]) / 10.0,
            (y[2] + u[i_s + 2] - cat_lo) / 100.0)
        # cse: the OOL tables share their ramps (speed, torque and fuel of one P_eng): each
        # softplus once. The derivative functions casadi builds from it differ in operation order,
        # so the solutions move in their last bits (not bitwise the NLP without cse)
        return ca.Function("stage_terms", [x, u, sp, gp], [xn, f, path, y[0]], {"cse": True})

    def build_all(self, caps: Iterable[int]) -> dict[int, StageNLP]:
        """The NLPs of ``h_r`` short stages and each long capacity, by capacity; says which ones
        the compiled-code cache lacks (they run interpreted)."""
        nlps = {c: self.build(self.cfg.h_r + c) for c in caps}
        missed = [f"n={n.n} key {n.key[:12]}" for n in nlps.values() if n.key and not n.compiled]
        if missed:
            log.warning("NLP cache miss in %s for %d of %d NLPs (%s): they run interpreted (same results, "
                        "slower solves); the pipeline's mpc_compile rule compiles them", self.cache_dir,
                        len(missed), len(nlps), ", ".join(missed))
        return nlps

    def build(self, n: int) -> StageNLP:
        """The NLP of ``n`` stages with its solvers (compiled ones if the cache has its key)."""
        cfg = self.cfg
        nlp, lay = self._problem(n)
        key, lib = None, None
        if cfg.compile.mode == "cached":
            cc = cfg.compile
            key = nlp_cache.structure_key(ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]]),
                                          cfg.solver, cc.compiler, cc.flags)
            lib = nlp_cache.lookup(self.cache_dir, key)
        all_opts = self._solver_options(lay.eq)
        src = nlp if lib is None else str(lib)
        if lib is not None:
            for o in all_opts.values():
                o.pop("expand", None)
        solvers = {name: ca.nlpsol(f"mpc{n}_{name}", cfg.solver, src, o) for name, o in all_opts.items()}
        nw, ng = n * (NX + NU[cfg.engine_switching]) + NX, len(lay.perm)
        lbx, ubx, lbg, ubg = self._bounds(n, nw, ng, lay)
        return StageNLP(n, solvers, lay.xi, lay.ui, lay.gi_dyn, lay.gi_path, lay.gi_init, lay.gi_end, nw, ng,
                        lbx, ubx, lbg, ubg, key=key, compiled=lib is not None, opts=all_opts, expr=nlp)

    def _problem(self, n: int) -> tuple[dict, _Layout]:
        """The symbolic NLP of ``n`` stages (MX: w, p, f, g in stage order) and its layout; the
        stage terms are one mapped function per run of stages of one model (``stage_terms``)."""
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
        for a, b_, long in self.segments(n):
            terms.append(self.stage_terms(long).map(b_ - a, "serial")(xs[:, a:b_], us[:, a:b_], sp[:, a:b_], gp))
        xn, fk, path, soc_next = (ca.horzcat(*(t[i] for t in terms)) for i in range(4))
        end_lo, end_hi = gp[NX + 5], gp[NX + 6]
        u_last = us[:, n - 1]
        soc_end = soc_next[0, n - 1]
        # the terminal window is softened by the last stage's SOC slack, at soc_end_g on top of
        # that stage's own SOC penalty
        end = ca.vertcat(soc_end + u_last[i_s] - end_lo, end_hi - soc_end + u_last[i_s])
        init = xs[:, 0] - gp[:NX] / X_SCALE
        g_all = ca.vertcat(ca.vec(xs[:, 1:] - xn), init, ca.vec(path), end)
        lay = _layout(n, nu)
        nlp = {"x": w, "p": pp, "f": ca.sum2(fk) + cfg.penalties.soc_end_g * u_last[i_s], "g": g_all[lay.perm]}
        return nlp, lay

    def _solver_options(self, eq: list[bool]) -> dict[str, dict]:
        """nlpsol options of each solver of an NLP: "warm" (the receding-horizon solves), "cold"
        (the departure solve: same NLP, a larger iteration budget) and "retry<i>" (the budgets and
        tolerances of ``fallback.retries``)."""
        cfg = self.cfg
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
        warm_sub = dict(sub)
        if cfg.warm_bound_push is not None and cfg.solver == "fatrop":
            # warm starts sit on their bounds (zero slacks): keep them there, not pushed inside
            warm_sub.update(bound_push=cfg.warm_bound_push, bound_frac=cfg.warm_bound_push)
        subs = {"warm": warm_sub, "cold": {**sub, "max_iter": int(sub.get("max_iter", 100) * cfg.cold_iter_factor)}}
        for i, r in enumerate(cfg.fallback.retries):
            subs[f"retry{i}"] = {**(warm_sub if r.start != "cold" else sub), "max_iter": r.max_iter,
                                 **({"tol": r.tol} if r.tol is not None else {})}
        return {name: {**opts, cfg.solver: sb} for name, sb in subs.items()}

    def _bounds(self, n: int, nw: int, ng: int, lay: _Layout) -> tuple[np.ndarray, ...]:
        """lbx, ubx, lbg, ubg: the states' physical validity box, the controls' limits, and the path
        constraints' levels (the first is P_eng in [0, P_eng,max] with the indicator, the battery
        power drawn >= -P_chg,max with the decision; the second the battery power drawn <=
        P_dis,max; the soft ones >= 0)."""
        b, ind = self.p.battery, self.cfg.engine_switching == "indicator"
        lbx = np.zeros(nw); ubx = np.full(nw, np.inf)
        for k in range(n + 1):
            lbx[lay.xi[k]] = X_LB; ubx[lay.xi[k]] = X_UB
        for k in range(n):
            lbx[lay.ui[k][0]] = -b.p_chg_max_w * 1e-3 if ind else 0.0
            ubx[lay.ui[k][0]] = (b.p_dis_max_w if ind else self.p.engine.p_max_w) * 1e-3
            if not ind:
                lbx[lay.ui[k][1]], ubx[lay.ui[k][1]] = 0.0, 1.0
        lbg = np.zeros(ng); ubg = np.zeros(ng)
        for k in range(n):
            gp_ = lay.gi_path[k]
            lbg[gp_] = [0.0 if ind else -b.p_chg_max_w * 1e-3, -np.inf, 0, 0, 0, 0, 0]
            ubg[gp_] = [self.p.engine.p_max_w * 1e-3 if ind else np.inf, b.p_dis_max_w * 1e-3,
                        np.inf, np.inf, np.inf, np.inf, np.inf]
        lbg[lay.gi_end] = 0.0; ubg[lay.gi_end] = np.inf
        return lbx, ubx, lbg, ubg

    def cold_guess(self, nlp: StageNLP, sp: np.ndarray, x0: np.ndarray, t_now: float, levels: np.ndarray,
                   rule: RuleBasedController) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A start for a solve without a previous solution, (w0, lam_x0, lam_g0): the NLP's own
        model rolled out under the rule-based controller ``rule`` (charge sustaining, thermally
        safe), the slacks set to the violations of that rollout, the multipliers zero."""
        i_s = IS[self.cfg.engine_switching]
        w0 = np.zeros(nlp.nw)
        x = x0 / X_SCALE
        on_prev, t = False, t_now
        for k in range(nlp.n):
            u, on_prev = self._rule_controls(rule, k, t, x * X_SCALE, sp[k], on_prev)
            w0[nlp.xi[k]] = x
            xn = np.asarray((self.stage_fn_long if self.is_long_model(k) else self.stage_fn)(x, u, sp[k])[0]).ravel()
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

    def _rule_controls(self, rule: RuleBasedController, k: int, t: float, y_phys: np.ndarray,
                       sp_k: np.ndarray, on_prev: bool) -> tuple[np.ndarray, bool]:
        """Stage k's controls (slacks zero) from the rule-based command at the physical state
        ``y_phys``, and whether the engine runs."""
        demand = sp_k[1] * 1e3 + self.p_aux_w
        st = PlantState(k, t, 0.0, sp_k[2], float(y_phys[0]), float(y_phys[1]), float(y_phys[2]),
                        on_prev, sp_k[1] * 1e3, self.p_aux_w, self.t_amb_c)
        r = rule.command(k, st)
        if r.p_eng_w is not None:
            p_eng = r.p_eng_w if r.engine_on else 0.0
            on_prev = bool(r.engine_on)
        else:
            p_eng = demand - r.p_bat_w
            on_prev = p_eng > 0
        p_bat = np.clip(demand - p_eng, -self.p.battery.p_chg_max_w, self.p.battery.p_dis_max_w)
        if self.cfg.engine_switching == "indicator":
            return np.array([p_bat * 1e-3, 0, 0, 0]), on_prev
        return np.array([(demand - p_bat) * 1e-3 if on_prev else 0.0, 1.0 if on_prev else 0.0, 0, 0, 0]), on_prev

    def compile_missing(self, nlps: Iterable[StageNLP]) -> float:
        """Compile every NLP of ``nlps`` the cache lacks (compile.mode = cached), load the compiled
        solvers into them, and return the compile seconds."""
        if self.cfg.compile.mode != "cached":
            raise ValueError("mpc.compile.mode is 'off': nothing to compile")
        cc, total = self.cfg.compile, 0.0
        for nlp in nlps:
            if nlp.compiled:
                continue
            assert nlp.key is not None and nlp.expr is not None   # built with compile.mode = cached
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
        return total
