"""Vehicle parameter schema (conf/vehicle/*.yaml). Units are in the field names."""
from __future__ import annotations

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class RoadLoad(Strict):
    f0_n: float = Field(ge=0)
    f1_n_per_mps: float = Field(ge=0)
    f2_n_per_mps2: float = Field(ge=0)


class Alpha(Strict):
    """Cold-engine fuel multiplier of the coolant temperature (models.alpha): friction of cold oil
    times warm-up enrichment and cold-wall heat loss."""
    friction_share: float = Field(ge=0, lt=1)     # friction / indicated power at the warm reference
    viscosity_exponent: float = Field(gt=0, le=1)  # friction ~ (oil viscosity)^n
    t_warm_c: float = Field(gt=-20, lt=130)       # penalty vanishes at and above this
    oil_nu40_cst: float = Field(gt=0)             # oil kinematic viscosity at 40 C, mm^2/s
    oil_nu100_cst: float = Field(gt=0)            # ... at 100 C
    enrichment_per_k: float = Field(ge=0, le=0.05)  # fuel share per K of coolant below t_warm_c

    @model_validator(mode="after")
    def _order(self):
        if not self.oil_nu40_cst > self.oil_nu100_cst:
            raise ValueError(f"oil_nu40_cst={self.oil_nu40_cst} must be above "
                             f"oil_nu100_cst={self.oil_nu100_cst} (viscosity falls with temperature)")
        return self


class CatalystHeating(Strict):
    """Extra fuel of the engine ECU's catalyst heating (late ignition) while the catalyst is below
    light-off (models.catalyst_heating_fuel_gps)."""
    extra_fuel_gps: float = Field(ge=0, le=5)     # at and below t_light_off_c - band_c
    t_light_off_c: float = Field(gt=0, lt=1100)   # none at and above this
    band_c: float = Field(gt=0, le=500)           # linear fade width below t_light_off_c


class Engine(Strict):
    p_max_w: float = Field(gt=0)
    ool_p_kw: list[float] = Field(min_length=2)
    ool_rpm: list[float]
    ool_tau_nm: list[float]
    ool_bsfc_g_per_kwh: list[float]
    idle_rpm: float = Field(gt=0)
    idle_fuel_gps: float = Field(ge=0)
    lhv_j_per_kg: float = Field(gt=0)
    alpha: Alpha
    catalyst_heating: CatalystHeating

    @model_validator(mode="after")
    def _table(self):
        n = len(self.ool_p_kw)
        for name in ("ool_rpm", "ool_tau_nm", "ool_bsfc_g_per_kwh"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} entries, ool_p_kw has {n}")
        if any(b <= a for a, b in zip(self.ool_p_kw, self.ool_p_kw[1:])) or self.ool_p_kw[0] <= 0:
            raise ValueError(f"ool_p_kw={self.ool_p_kw} must be positive and strictly increasing")
        if any(v <= 0 for v in self.ool_rpm + self.ool_tau_nm + self.ool_bsfc_g_per_kwh):
            raise ValueError("OOL speeds, torques and BSFC must be positive")
        return self


class Electric(Strict):
    eta_path: float = Field(gt=0, le=1)
    mg2_p_max_w: float = Field(gt=0)


class Battery(Strict):
    capacity_ah: float = Field(gt=0)
    n_cells: int = Field(gt=0)
    soc_grid: list[float] = Field(min_length=2)
    u_oc_v: list[float]
    r_dis_ohm: float = Field(gt=0)
    r_chg_ohm: float = Field(gt=0)
    p_dis_max_w: float = Field(gt=0)
    p_chg_max_w: float = Field(gt=0)
    soc_bms_min: float = Field(ge=0, le=1)
    soc_bms_max: float = Field(ge=0, le=1)

    @model_validator(mode="after")
    def _table(self):
        if not self.soc_bms_min < self.soc_bms_max:
            raise ValueError(f"soc_bms_min={self.soc_bms_min} must be below soc_bms_max={self.soc_bms_max}")
        if len(self.u_oc_v) != len(self.soc_grid):
            raise ValueError(f"u_oc_v has {len(self.u_oc_v)} entries, soc_grid has {len(self.soc_grid)}")
        if any(b <= a for a, b in zip(self.soc_grid, self.soc_grid[1:])):
            raise ValueError(f"soc_grid={self.soc_grid} must be strictly increasing")
        if self.soc_grid[0] < 0 or self.soc_grid[-1] > 1:
            raise ValueError(f"soc_grid={self.soc_grid} must lie in [0, 1]")
        if min(self.u_oc_v) <= 0:
            raise ValueError("u_oc_v must be positive")
        return self

    @property
    def capacity_c(self) -> float:
        return self.capacity_ah * 3600.0


class Aux(Strict):
    base_w: float = Field(ge=0)
    blower_w: float = Field(ge=0)
    coolant_pump_w: float = Field(ge=0)


class Heater(Strict):
    """Cabin heating from the coolant: heater core (effectiveness-NTU on the air side) capped by
    the steady demand of a cabin held at its set point with fresh (ambient) inlet air."""
    t_set_c: float = Field(ge=0, le=40)              # cabin set point
    cabin_ua_w_per_k: float = Field(ge=0)            # cabin shell conductance to ambient
    air_flow_kg_per_s: float = Field(gt=0, le=0.5)   # blower air mass flow through the core
    air_cp_j_per_kg_k: float = Field(gt=0)           # specific heat of air
    effectiveness: float = Field(gt=0, le=1)         # heater-core effectiveness (air side C_min)


class ExhaustHeatRecirculation(Strict):
    """Gen-3 Prius exhaust heat recirculation: a heat exchanger after the catalyst passes exhaust
    heat to the coolant while the valve routes the gas through it (coolant cold), bypassed once the
    wax actuator has opened the valve (coolant warm)."""
    recovered_share: float = Field(ge=0, le=1)    # share of the gas heat reaching the exchanger recovered
    postcat_share: float = Field(ge=0, le=1)      # share of the engine-out exhaust heat left after the catalyst
    t_open_start_c: float                         # valve starts to open (bypass) at this coolant temperature
    t_open_full_c: float                          # fully bypassed at and above this

    @model_validator(mode="after")
    def _order(self):
        if not self.t_open_full_c > self.t_open_start_c:
            raise ValueError(f"t_open_full_c={self.t_open_full_c} must be above "
                             f"t_open_start_c={self.t_open_start_c}")
        return self


class Thermal(Strict):
    m_c_j_per_k: float = Field(gt=0)
    k_coolant: float = Field(ge=0, le=1)
    air_w_per_k: float = Field(ge=0)
    air_w_per_k_per_mps: float = Field(ge=0)
    radiator_w_per_k: float = Field(ge=0)
    thermostat_c: float
    heater: Heater
    ehr: ExhaustHeatRecirculation


class Catalyst(Strict):
    a1: float
    a2: float
    a3: float
    a4: float
    a5: float
    a6: float
    a7: float
    a8: float
    b1: float
    b2: float
    # Floor at ambient of the engine-off branch (plant assumption beyond the paper): the constant b2
    # fades linearly to 0 over the last ``off_floor_band_c`` K above ambient. None = Eq. 6 as printed
    # (what catalyst identification fits).
    off_floor_band_c: float | None = Field(default=None, gt=0)


class VehicleParams(Strict):
    mass_kg: float = Field(gt=0)
    road_load: RoadLoad
    engine: Engine
    electric: Electric
    battery: Battery
    aux: Aux
    thermal: Thermal
    catalyst: Catalyst
