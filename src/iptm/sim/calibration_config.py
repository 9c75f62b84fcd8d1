"""Schema of the calibration config group (``conf/calibration/*.yaml``): the test procedures, the
public data they are scored against, the targets and the fit's settings. A light module (pydantic
only), so that validating the config (every Snakemake start) does not import the plant or scipy;
the procedures themselves are :mod:`iptm.sim.calibration`."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict
from iptm.vehicle.params import RoadLoad


class FtpSettings(Strict):
    t_warm_c: float = Field(ge=-40, le=50)
    t_cold_c: float = Field(ge=-40, le=50)
    bag1_s: int = Field(gt=0, lt=1369)
    soak_s: float = Field(ge=0)
    weight_cold: float = Field(gt=0, lt=1)
    soc0: float = Field(gt=0, lt=1)
    cold_road_load: RoadLoad          # target road load of the 20 F test


class CycleTest(Strict):
    t_c: float = Field(ge=-40, le=50)
    prep: bool


class WarmupSettings(Strict):
    miles: list[float] = Field(min_length=1)
    reference_loads_kw: list[float] = Field(default_factory=list)

    @model_validator(mode="after")
    def _range(self):
        if any(d <= 0 or d > 7.4 for d in self.miles):
            raise ValueError(f"miles={self.miles}: each must lie in (0, 7.4] (the UDDS is 7.45 mi)")
        return self


class TestRow(Strict):
    """One row of the EPA test car list: the test, its vehicle and its fuel economy (bags if listed)."""
    test_number: str
    vehicle_id: str
    fe_mpg: float = Field(gt=0)
    bags_mpg: list[float] = Field(default_factory=list)


class EffCurve(Strict):
    p_max_kw: float = Field(gt=0)
    frac: list[float] = Field(min_length=2)
    eff: list[float] = Field(min_length=2)

    @model_validator(mode="after")
    def _table(self):
        if len(self.frac) != len(self.eff):
            raise ValueError(f"frac has {len(self.frac)} entries, eff has {len(self.eff)}")
        if any(b <= a for a, b in zip(self.frac, self.frac[1:])):
            raise ValueError(f"frac={self.frac} must be strictly increasing")
        return self


class PublicData(Strict):
    source: str                        # the data set (EPA test car list file and rows)
    ftp_75f: list[TestRow] = Field(min_length=1)
    ftp_20f: list[TestRow] = Field(min_length=1)
    hwfet: list[TestRow] = Field(min_length=1)
    us06: list[TestRow] = Field(min_length=1)
    warmup_t_cl_c: float               # coolant at or above this ...
    warmup_miles: float = Field(gt=0, le=7.4)   # ... this far into the cold-start UDDS
    warmup_source: str
    peak_bte: float = Field(gt=0, lt=1)
    fastsim_prius_eff: EffCurve
    bsfc_points_kw: list[float] = Field(min_length=1)

    @model_validator(mode="after")
    def _bags(self):
        for name in ("ftp_75f", "ftp_20f"):
            for r in getattr(self, name):
                if len(r.bags_mpg) < 3:
                    raise ValueError(f"{name} row {r.test_number}: bags_mpg needs bags 1-3, got {r.bags_mpg}")
        return self


TARGETS = ("ftp_75f_mpg", "ftp_20f_mpg", "bag_ratio_75f", "bag_ratio_20f", "hwfet_mpg", "us06_mpg",
           "warmup_t_cl_c")


class Target(Strict):
    """How a target is scored: ``rel`` |ours/public - 1| <= tol, ``abs`` |ours - public| <= tol,
    ``min`` ours >= public (tol: the scale of its residual in the fit). ``role``: fitted, held out
    (predicted, never in the objective) or a check (independent of the fitted parameters)."""
    role: Literal["fit", "held_out", "check"]
    kind: Literal["rel", "abs", "min"]
    tol: float = Field(gt=0)


class FitParameter(Strict):
    """A fitted vehicle key (dotted path), its Gaussian prior and its bounds."""
    key: str = Field(pattern=r"^[a-z_0-9]+(\.[a-z_0-9]+)+$")
    prior: float
    sigma: float = Field(gt=0)
    lo: float
    hi: float

    @model_validator(mode="after")
    def _bounds(self):
        if not self.lo <= self.prior <= self.hi:
            raise ValueError(f"{self.key}: prior {self.prior} must lie within [lo, hi] = [{self.lo}, {self.hi}]")
        return self


class FitConfig(Strict):
    """Settings of iptm.control.calibrate (its docstring describes the method)."""
    parameter_list: list[FitParameter] = Field(min_length=1)
    max_evaluations: int = Field(ge=1, le=5000)
    diff_step: float = Field(gt=0, le=2)       # forward-difference step, in prior sigmas
    xtol: float = Field(gt=0)                  # stop: parameter step, in prior sigmas ...
    ftol: float = Field(gt=0)                  # ... or relative objective change
    significant_digits: int = Field(ge=1, le=10)

    @model_validator(mode="after")
    def _unique(self):
        keys = [p.key for p in self.parameter_list]
        if len(set(keys)) != len(keys):
            raise ValueError(f"parameter_list: a key appears twice in {keys}")
        return self

    @property
    def parameters(self) -> dict[str, FitParameter]:
        return {p.key: p for p in self.parameter_list}


class CalibrationConfig(Strict):
    ftp: FtpSettings
    hwfet: CycleTest
    us06: CycleTest
    warmup: WarmupSettings
    fuel_density_kg_per_l: float = Field(gt=0.6, lt=0.9)
    public: PublicData
    targets: dict[str, Target]
    fit: FitConfig
    # target -> analysis of why the fitted plant misses its tolerance; the tests require this set
    # to be exactly the targets the calibration table reports outside their tolerance
    known_misses: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _targets(self):
        if set(self.targets) != set(TARGETS):
            raise ValueError(f"targets {sorted(self.targets)}: must be exactly {list(TARGETS)}")
        unknown = sorted(set(self.known_misses) - set(TARGETS))
        if unknown:
            raise ValueError(f"known_misses {unknown}: not targets; allowed {list(TARGETS)}")
        if sum(t.role == "held_out" for t in self.targets.values()) < 1:
            raise ValueError("targets: hold out at least one (role: held_out)")
        return self
