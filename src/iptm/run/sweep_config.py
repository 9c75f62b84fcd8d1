"""Schemas of the case catalogue (conf/case/) and of sweeps (conf/sweep/)."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict
from iptm.control.mpc_config import MPCConfig


class Case(Strict):
    label: str                                   # the paper's name, shown in figures and tables
    drive: Literal["normal", "eco"]
    controller: Literal["rule", "mpc"]
    preview: Literal["exact", "estimated", "none"]

    @model_validator(mode="after")
    def _preview(self):
        if (self.controller == "rule") != (self.preview == "none"):
            raise ValueError(f"preview={self.preview!r} with controller={self.controller!r}: the "
                             "rule-based controller takes preview 'none', the MPC 'exact' or 'estimated'")
        return self


class CaseConfig(Strict):
    cases: dict[str, Case] = Field(min_length=1)


class SweepBlock(Strict):
    cases: list[str] = Field(min_length=1)
    h_r: list[int] = Field(min_length=1)   # within the MPC's limits (SweepConfig._horizons)


def _mpc_h_r_bounds() -> tuple[int, int | None]:
    """The bounds of ``mpc.h_r`` as its schema declares them."""
    lo, hi = 1, None
    for m in MPCConfig.model_fields["h_r"].metadata:
        lo = getattr(m, "ge", None) or lo
        hi = getattr(m, "le", None) or hi
    return lo, hi


class ConditionVariant(Strict):
    """One condition of a conditions sweep (SPEC 10.3): the ambient, and the start: ``warm`` keeps
    the conditions group's initial state (paper: T_cl 50 C, T_cat 250 C), ``cold`` starts engine
    and catalyst at ambient (T_cl0 = T_cat0 = t_amb_c). ``heating`` overrides the cabin heating
    demand (None: the conditions group's)."""
    t_amb_c: float = Field(ge=-50, le=60)
    start: Literal["warm", "cold"]
    heating: bool | None = None

    @property
    def tag(self) -> str:
        """Run-id tag: ``warm_m20``, ``cold_p25`` (m: minus, p: plus or zero)."""
        t = self.t_amb_c
        return f"{self.start}_{'m' if t < 0 else 'p'}{abs(t):g}"


class SweepConfig(Strict):
    """A sweep: bins x the ego trips of each bin (conf/ego; ``ego_energy_quantiles`` gives several
    egos per bin) x blocks of cases and horizons x conditions (empty: the conditions group only;
    otherwise each variant, a variant equal to the conditions group running untagged); the DP and
    A-ECMS references on every ego trip or on each bin's representative ego (``optimum``), the
    DP's grid-convergence check on those of some bins (``convergence_bins``) or all."""
    name: str
    bins: list[int] = Field(min_length=1)
    runs: list[SweepBlock] = Field(min_length=1)
    ego_energy_quantiles: list[float] = Field(default_factory=list)
    conditions: list[ConditionVariant] = Field(default_factory=list)
    # which ego trips get the DP optimum and A-ECMS references (optimum_gap): every ego trip of the
    # sweep, or each bin's representative ego only (the one the per-bin figures draw)
    optimum: Literal["all", "representative"] = "all"
    # the bins whose optimum trips also get the DP on the refined grid (dp.check_refine), for the
    # convergence table and the gap table's stated grid error; null: every optimum trip. A listed
    # bin the sweep does not run has no trip to check (`sweep=bins_all sweep.bins=[7]` checks bin 7)
    convergence_bins: list[int] | None = None
    # controllers of the catalogue (the config's ``controllers``, conf/controller/, e.g. a user's
    # plug-in) run in every case of the sweep beside the cases' own: one without a preview on each
    # (trip, drive, condition) of the runs, one with a preview on each run that has a preview (its
    # preview and H_r); their runs join the summary and gap tables and figures by the entry's name
    controllers: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _bins(self):
        # the upper end (forecast.n_bins) is a cross-group rule: iptm.config.cross
        bad = [b for b in self.bins if b < 1]
        if bad:
            raise ValueError(f"bins={bad}: bins are numbered from 1")
        if len(set(self.bins)) != len(self.bins):
            raise ValueError(f"bins={self.bins} contain duplicates")
        if len(set(self.controllers)) != len(self.controllers):
            raise ValueError(f"controllers={self.controllers} contain duplicates")
        cb = self.convergence_bins
        if cb is not None and (len(set(cb)) != len(cb) or any(b < 1 for b in cb)):
            raise ValueError(f"convergence_bins={cb}: allowed: null (every optimum trip) or distinct bins "
                             f"numbered from 1 (the upper end: iptm.config.cross)")
        tags = [c.tag for c in self.conditions]
        dup = sorted({t for t in tags if tags.count(t) > 1})
        if dup:
            raise ValueError(f"conditions: {dup} listed more than once")
        return self

    @model_validator(mode="after")
    def _horizons(self):
        """Every horizon of the runs is one the MPC takes (mpc.h_r's limits)."""
        lo, hi = _mpc_h_r_bounds()
        errs = []
        for i, blk in enumerate(self.runs):
            bad = [h for h in blk.h_r if h < lo or (hi is not None and h > hi)]
            if bad:
                errs.append(f"sweep.runs[{i}].h_r = {list(blk.h_r)}: horizons {bad} outside the MPC's "
                            f"limits; allowed: {lo} <= h_r <= {hi} (as mpc.h_r)")
        if errs:
            raise ValueError("; ".join(errs))
        return self

    @property
    def horizons(self) -> list[int]:
        """The sweep's short horizons H_r, ascending."""
        return sorted({int(h) for blk in self.runs for h in blk.h_r})
