"""Schema of the MPC config group (``conf/mpc/*.yaml``), see iptm.control.mpc for the method."""
from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class Smoothing(Strict):
    """Widths of the smooth approximations the NLP uses (the plant always switches exactly)."""
    engine_on_center_w: float = Field(gt=0)  # engine on iff P_eng >= this (NLP: logistic centre), W
    engine_on_w: float = Field(gt=0)      # logistic on-indicator width, W
    power_w: float = Field(gt=0)          # kinks of the OOL tables (speed, torque, fuel) in P_eng, W
    temp_c: float = Field(gt=0)           # kinks in T_cl (alpha, heater on/off, thermostat), C


class Penalties(Strict):
    """Exact-penalty (L1) weights of the soft constraints, grams of fuel per unit of violation."""
    soc_g: float = Field(gt=0)            # per unit SOC, every stage
    t_cl_g_per_c: float = Field(gt=0)     # per C below/above the coolant window, every stage
    t_cat_g_per_c: float = Field(gt=0)    # per C below the catalyst floor, every stage
    soc_end_g: float = Field(gt=0)        # per unit SOC outside the terminal window
    masked_stage_factor: float = Field(gt=0, le=1)  # weight of a zero-duration (masked) tail stage
    p_bat_reg_g_per_kw2: float = Field(ge=0)        # tiny quadratic regulariser on P_bat (kW)


class Backoff(Strict):
    """Tightening of the constraints inside the MPC against the plant/model mismatch."""
    soc: float = Field(ge=0, le=0.05)
    t_cl_c: float = Field(ge=0, le=5)
    t_cat_c: float = Field(ge=0, le=20)
    soc_end_rel: float = Field(ge=0, le=0.01)  # terminal window shrunk by this share of SOC_init


class Retry(Strict):
    """One retry after a failed warm-started solve: from the shifted previous solution (the failed
    solve's own start), from the failed solve's last iterate and multipliers (``last``; the
    shifted solution when the last iterate is not finite), or from the cold rule-based rollout,
    with its own iteration budget and (optionally relaxed) tolerance. The retries run in order
    until one succeeds; their time adds to the step's."""
    start: Literal["shifted", "last", "cold"]
    max_iter: int = Field(ge=1, le=1000)
    tol: float | None = Field(default=None, gt=0, le=1.0)   # None: the solver's own tolerance


class Fallback(Strict):
    """What the controller does when a solve fails (status not success, non-finite output, or
    an exception inside the solver): first the ``retries``, cheapest first; if they fail too,
    ``shifted_plan`` applies the previous plan's input for this second while one exists (at most
    ``max_plan_age`` s old), else the charge-sustaining rule-based controller; ``rule`` always
    uses the rule-based controller."""
    policy: Literal["shifted_plan", "rule"]
    retries: list[Retry] = Field(max_length=6)
    max_plan_age: int = Field(ge=0, le=60)


class LongGrid(Strict):
    """Durations of the long-horizon stages (after the ``h_r`` short stages of 1 s).

    ``uniform``: stages of ``dt2_s`` to the predicted trip end (the paper). ``graded``: stage i
    (i = 0, 1, ...) lasts ``min(max_s, round(first_s * growth**i))`` s (fine near the receding
    horizon, coarser towards the trip end; the last stage ends at the predicted trip end); the
    preview is then built at 1 s and the MPC merges it into these stages (energy-preserving).

    ``anchor`` (uniform only): ``now``: the long stages start at the end of the short range, so
    their boundaries slide by 1 s every solve (the paper's receding grid); ``trip``: boundaries at
    whole multiples of ``dt2_s`` of trip time (the first long stage lasts 1..dt2_s s), so the
    stages of one solve are the stages of the next, the demand aggregated in each stage does
    not change from one second to the next, and the shifted warm start lands on the same stages."""
    kind: Literal["uniform", "graded"]
    anchor: Literal["now", "trip"] = "now"
    far_after_s: int | None = Field(default=None, ge=0)   # trip anchor: after this many s of long
    far_s: int = Field(default=20, ge=1)                  # horizon, stages of far_s (multiple of dt2_s)
    first_s: int = Field(ge=1, le=60)
    growth: float = Field(ge=1.0, le=4.0)
    max_s: int = Field(ge=1, le=600)

    @model_validator(mode="after")
    def _order(self):
        if self.max_s < self.first_s:
            raise ValueError(f"long_grid.max_s={self.max_s} < long_grid.first_s={self.first_s}; "
                             "the longest stage must be at least the first")
        if self.kind == "graded" and (self.anchor != "now" or self.far_after_s is not None):
            raise ValueError(f"long_grid.kind='graded' with anchor={self.anchor!r}, far_after_s={self.far_after_s}: "
                             "a graded grid is anchored at the end of the short range; allowed: "
                             "long_grid.anchor=now and long_grid.far_after_s=null")
        if self.far_after_s is not None and self.anchor != "trip":
            raise ValueError(f"long_grid.far_after_s={self.far_after_s} needs anchor 'trip' (got "
                             f"{self.anchor!r}); allowed with anchor 'now': far_after_s null")
        return self

    def durations(self, total_s: int) -> list[int]:
        """Graded stage durations (whole seconds) covering exactly ``total_s`` s."""
        out, t, i = [], 0, 0
        while t < total_s:
            d = int(min(self.max_s, max(self.first_s, round(self.first_s * self.growth ** i))))
            d = min(d, total_s - t)
            out.append(d)
            t += d
            i += 1
        return out


class Compile(Strict):
    """Compiled NLP (C code of the NLP functions, built with the system C compiler into a shared
    library), cached on disk under the NLP's structure hash (see iptm.control.nlp_cache).
    ``cached``: a solver loads the library of its structure if the cache holds it, else runs the
    interpreted NLP and logs the miss (compiling is a step of its own, the pipeline's
    ``mpc_compile`` rule, iptm.control.nlp_compile; never done while a run builds its
    controller); ``off``: always interpreted."""
    mode: Literal["off", "cached"]
    cache_dir: str | None = None   # None: $IPTM_NLP_CACHE, else $XDG_CACHE_HOME/iptm/nlp (~/.cache)
    compiler: str = "gcc"
    flags: list[str]
    ahead_trip_s: int = Field(default=600, ge=10, le=7200)   # mpc_compile covers trips up to this long
    interpreted: Literal["expanded", "mapped"] = "expanded"  # the NLP without compiled code: SX-expanded
    # (faster) or mapped stage functions (the same operations as the compiled code)


class MPCConfig(Strict):
    solver: Literal["ipopt", "fatrop"]
    h_r: int = Field(ge=1, le=120)          # short receding horizon, steps of dt1_s
    dt1_s: float = Field(gt=0)              # short-range step (paper: 1 s)
    dt2_s: float = Field(gt=0)              # long-range step (paper: 10 s)
    engine_switching: Literal["indicator", "decision"]  # see iptm.control.mpc
    long_stage_model: Literal["indicator", "hull"] = "indicator"  # engine in the long stages (see
    # iptm.control.mpc_stage.stage_function): as in the short ones, or the convex hull of off and the OOL
    hull_long_stages: int | None | dict[Literal["exact", "estimated"], int | None] = None  # hull: only
    # the first this many long stages (None: all of them), or per preview kind; the later ones use
    # the short stages' indicator
    integrator: Literal["euler", "rk4"]   # one step per stage, inputs held
    jit: bool                               # compile the NLP functions to C (needs a C compiler)
    long_grid: LongGrid
    compile: Compile
    departure_solve: bool                   # solve the first problem before departure (not an on-road step)
    capacities: Literal["trip", "ladder"]   # prebuilt long capacities from the trip, or a fixed ladder
    min_long_stages: int = Field(ge=1)      # smallest long-horizon capacity of a prebuilt NLP
    bucket_factor: float = Field(gt=1)      # prebuilt capacities shrink by this factor
    capacity_margin: float = Field(ge=0, le=2)  # largest capacity = (1 + margin) x first preview's long stages
    smoothing: Smoothing
    penalties: Penalties
    backoff: Backoff
    fallback: Fallback
    warm_start: bool
    cold_iter_factor: float = Field(ge=1, le=20)  # iteration budget of the departure solve / warm solves
    warm_bound_push: float | None = Field(default=None, gt=0, le=0.5)  # FATROP bound_push and bound_frac
    # of the warm-started solves only (None: the solver's own); cold solves keep the solver's
    infeasible_slack_tol: float = Field(gt=0)  # plan violation (SOC units or C) above which a solve is "infeasible"
    solver_options: dict[str, Any]          # passed to nlpsol (ipopt.* / fatrop.* keys)

    def hull_stages(self, preview: str) -> int | None:
        """How many long stages use the hull model with this preview kind (None: all)."""
        h = self.hull_long_stages
        return h.get(preview) if isinstance(h, dict) else h  # type: ignore[call-overload]

    @property
    def preview_dt2_s(self) -> float:
        """Long-range step of the preview the MPC needs: dt2_s (uniform grid anchored now) or 1 s
        (graded, or anchored to trip time: the MPC merges the 1 s preview into its own stages)."""
        lg = self.long_grid
        return self.dt2_s if lg.kind == "uniform" and lg.anchor == "now" else 1.0

    @model_validator(mode="after")
    def _steps(self):
        lg = self.long_grid
        if lg.far_after_s is not None and (lg.far_s % self.dt2_s or lg.far_s < self.dt2_s):
            raise ValueError(f"long_grid.far_s={lg.far_s} must be a whole multiple of dt2_s={self.dt2_s}")
        h = self.hull_long_stages
        bad = [v for v in (h.values() if isinstance(h, dict) else [h]) if v is not None and v < 0]
        if bad or (isinstance(h, dict) and set(h) != {"exact", "estimated"}):
            raise ValueError(f"hull_long_stages={h!r}: allowed: an integer >= 0, null (all long stages), or "
                             "{exact: ..., estimated: ...} of those")
        if self.long_stage_model == "hull" and self.engine_switching != "indicator":
            raise ValueError(f"long_stage_model='hull' needs engine_switching='indicator' (got "
                             f"{self.engine_switching!r}); allowed with 'decision': long_stage_model='indicator'")
        if self.dt1_s != 1.0:
            raise ValueError(f"dt1_s={self.dt1_s}: the MPC runs at the plant's 1 s step; only 1.0 allowed")
        if abs(self.dt2_s / self.dt1_s - round(self.dt2_s / self.dt1_s)) > 1e-9 or self.dt2_s < self.dt1_s:
            raise ValueError(f"dt2_s={self.dt2_s} must be a whole multiple of dt1_s={self.dt1_s}")
        allowed = {"ipopt", "fatrop", "common"}
        bad = [k for k in self.solver_options if k not in allowed]
        if bad:
            raise ValueError(f"solver_options keys {bad} not allowed; allowed: {sorted(allowed)}")
        return self
