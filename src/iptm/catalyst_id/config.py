"""Schema of the ``catalyst_id`` config group (conf/catalyst_id/*.yaml).

Three parts: the fit (``fit``: method, parameter bounds, equation-error window), the validation
metrics (``metrics``) and the documented stand-in that generates "logged" drives when no test data
are at hand (``standin``: higher-fidelity catalyst model, sensor, and the list of drives).
Units are in the field names; every default and its source is in conf/catalyst_id/default.yaml.
"""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict

PARAM_NAMES = ("a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8", "b1", "b2")


class Bound(Strict):
    """Closed interval for one Eq. 6 parameter; ``null`` = unbounded on that side."""
    lo: float | None = None
    hi: float | None = None

    @model_validator(mode="after")
    def _order(self):
        if self.lo is not None and self.hi is not None and not self.lo <= self.hi:
            raise ValueError(f"lo={self.lo} must not exceed hi={self.hi}")
        return self


class Bounds(Strict):
    a1: Bound
    a2: Bound
    a3: Bound
    a4: Bound
    a5: Bound
    a6: Bound
    a7: Bound
    a8: Bound
    b1: Bound
    b2: Bound


class DriveChecks(Strict):
    """Plausibility of logged drives and of the fit: every column against its unit and the
    engine's limits; the tool says what looks wrong (a unit, by name)."""
    dt_min_s: float = Field(gt=0)        # median sampling step allowed
    dt_max_s: float = Field(gt=0)
    v_max_mps: float = Field(gt=0)       # vehicle speed: 0..v_max
    omega_max_radps: float = Field(gt=0)  # engine speed: 0..omega_max (the engine's speed limit)
    omega_on_median_min_radps: float = Field(ge=0)  # median engine speed while engine_on = 1
    tau_min_nm: float                    # engine brake torque: tau_min..tau_max
    tau_max_nm: float
    t_cat_min_c: float
    t_cat_max_c: float
    t_amb_min_c: float
    t_amb_max_c: float
    max_fit_rms_c: float = Field(gt=0)   # a fit with a larger rms simulation error is refused
    warm_gap_warn_c: float = Field(gt=0)  # warn when no drive's T_cat comes this close to T_amb

    @model_validator(mode="after")
    def _order(self):
        for lo, hi in (("dt_min_s", "dt_max_s"), ("t_cat_min_c", "t_cat_max_c"), ("t_amb_min_c", "t_amb_max_c"),
                       ("tau_min_nm", "tau_max_nm"), ("omega_on_median_min_radps", "omega_max_radps")):
            if not getattr(self, lo) < getattr(self, hi):
                raise ValueError(f"{lo}={getattr(self, lo)} must be below {hi}={getattr(self, hi)}")
        return self


class FitConfig(Strict):
    # equation_error: constrained linear least squares on the (windowed, trapezoidal) derivative
    # form; output_error: simulation-error least squares started from the equation-error solution;
    # both: report both, keep the output-error result.
    method: Literal["equation_error", "output_error", "both"]
    window_steps: int = Field(ge=1, le=600)
    bounds: Bounds
    max_nfev: int = Field(ge=1, le=100000)
    tol: float = Field(gt=0, lt=1)
    checks: DriveChecks


class MetricsConfig(Strict):
    # normalized MAE = MAE / normalizer * 100; "mean_abs": mean |measured T_cat| (C),
    # "range": max - min of the measured T_cat
    normalize_by: Literal["mean_abs", "range"]


class Exhaust(Strict):
    afr: float = Field(gt=0)
    cp_j_per_kg_k: float = Field(gt=0)
    t_base_c: float
    t_c_per_nm: float = Field(ge=0)
    t_c_per_radps: float = Field(ge=0)
    t_max_c: float


class Pipe(Strict):
    m_c_j_per_k: float = Field(gt=0)
    ha_gas_ref_w_per_k: float = Field(ge=0)
    m_ref_gps: float = Field(gt=0)
    ha_exponent: float = Field(ge=0, le=1)
    ha_amb_w_per_k: float = Field(ge=0)


class Monolith(Strict):
    m_c_j_per_k: float = Field(gt=0)
    ha_gas_w_per_k: float = Field(gt=0)
    ha_amb_w_per_k: float = Field(ge=0)
    ha_amb_w_per_k_per_mps: float = Field(ge=0)
    exo_fuel_fraction: float = Field(ge=0, lt=1)
    light_off_c: float
    light_off_width_c: float = Field(gt=0)


class Sensor(Strict):
    lag_s: float = Field(ge=0)
    noise_std_c: float = Field(ge=0)


class DriveSpec(Strict):
    """One stand-in "logged" drive: a speed trace (standard cycles back to back, or an ego trip
    parquet under the results root) driven by the rule-based baseline on the plant."""
    name: str = Field(pattern=r"^[A-Za-z0-9_\-]+$")
    role: Literal["identify", "validate"]
    cycles: list[Literal["udds", "hwfet", "us06"]] = Field(default_factory=list)
    trip: str | None = None
    t_amb_c: float = Field(ge=-50, le=60)
    t_cat0_c: float = Field(ge=-50, le=1100)
    t_pipe0_c: float = Field(ge=-50, le=1100)
    t_cl0_c: float = Field(ge=-50, le=130)
    soc0: float = Field(ge=0.3, le=0.85)

    @model_validator(mode="after")
    def _one_source(self):
        if bool(self.cycles) == (self.trip is not None):
            raise ValueError(f"drive {self.name!r}: give exactly one of cycles (list of "
                             f"udds/hwfet/us06) or trip (parquet path under the results root); "
                             f"got cycles={self.cycles}, trip={self.trip!r}")
        return self


class StandinModel(Strict):
    """The stand-in catalyst model and its sensor (everything but the drive list)."""
    seed_offset: int = Field(ge=0)
    substeps: int = Field(ge=1, le=1000)
    exhaust: Exhaust
    pipe: Pipe
    monolith: Monolith
    sensor: Sensor


class StandinConfig(StandinModel):
    drives: list[DriveSpec] = Field(min_length=2)

    @model_validator(mode="after")
    def _roles(self):
        names = [d.name for d in self.drives]
        if len(set(names)) != len(names):
            raise ValueError(f"drive names must be unique; got {names}")
        roles = {d.role for d in self.drives}
        if roles != {"identify", "validate"}:
            raise ValueError(f"need at least one identify and one validate drive; roles {sorted(roles)}")
        return self


class CatalystIdConfig(Strict):
    fit: FitConfig
    metrics: MetricsConfig
    standin: StandinConfig
