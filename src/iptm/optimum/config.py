"""Schema of the DP config group (``conf/dp/*.yaml``), see iptm.optimum.dp for the method."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class Axis(Strict):
    """A state-grid axis: spacing ``step`` from its lower end up to ``uniform_to`` (None: only the
    first spacing), each further spacing ``growth`` times the previous (1 = uniform), up to
    ``max`` (beyond it the value is held: clamped)."""
    step: float = Field(gt=0)
    growth: float = Field(ge=1, le=2)
    max: float
    uniform_to: float | None = None


class DPPenalties(Strict):
    """Exact (L1) penalties of the soft constraints, g of fuel per unit violation, per step: the
    MPC's (conf/mpc penalties, interpolated into conf/dp), so both solve the same problem."""
    soc_g: float = Field(gt=0)
    t_cl_g_per_c: float = Field(gt=0)
    t_cat_g_per_c: float = Field(gt=0)
    soc_end_g: float = Field(gt=0)


class Interpolation(Strict):
    """How the value function is interpolated along each state axis between grid nodes. With
    states that move a fraction of a cell per step (the temperatures: tenths of a degree per
    second), linear interpolation smears the value by about V'' h / 2 per unit of state travel
    (numerical diffusion, first order in the spacing h). ``pchip``: monotone cubic Hermite
    (shape-preserving: no overshoot below the node values, which the DP's minimum would exploit),
    on one temperature axis at most."""
    soc: Literal["linear"]
    t_cl: Literal["linear", "pchip"]
    t_cat: Literal["linear", "pchip"]

    @model_validator(mode="after")
    def _one(self):
        if self.t_cl == "pchip" and self.t_cat == "pchip":
            raise ValueError("interpolation: t_cl and t_cat are both 'pchip'; allowed: pchip on one "
                             "temperature axis at most")
        return self


class DPConfig(Strict):
    soc_step: float = Field(gt=0, le=0.1)  # SOC grid spacing, uniform over [soc_min, soc_max]
    soc_band: float | None = Field(default=None, gt=0, le=1)  # grid only over SOC_0 +- band (null: the box)
    t_cl: Axis                     # coolant grid from min(t_cl_min, T_cl0), C
    t_cat: Axis                    # catalyst grid from min(t_cat_min, T_cat0), C
    p_eng_step_w: float = Field(gt=0)     # engine-power spacing of the control grid (engine on)
    p_eng_growth: float = Field(ge=1, le=2)  # each further spacing this times the previous
    refine: float = Field(gt=0, le=8)     # divides every spacing (grid convergence studies)
    check_refine: float = Field(gt=1, le=4)  # the pipeline's convergence check: refine x this
    interpolation: Interpolation
    penalties: DPPenalties
    dtype: str = Field(pattern=r"^float(32|64)$")  # value-function precision
