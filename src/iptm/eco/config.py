"""Schema of the eco-driving config group (``conf/eco/*.yaml``). Units are in the field names."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class QueueModel(Strict):
    """Queue and green-window estimation (simplified shockwave profile model, see iptm.eco.queue)."""

    sat_headway_s: float = Field(gt=0, le=10)
    startup_lost_s: float = Field(ge=0, le=10)
    jam_spacing_m: float = Field(gt=0, le=30)
    discharge_wave_mps: float = Field(gt=0, le=30)
    stop_speed_mps: float = Field(ge=0, le=5)
    v_min_approach_mps: float = Field(gt=0, le=30)
    bsm_range_m: float = Field(gt=0, le=2000)
    delay_tol_s: float = Field(ge=0, le=10)
    accel_mps2: float = Field(gt=0, le=5)
    yellow_pass_s: float = Field(ge=0, le=10, description=(
        "a discharging vehicle still crosses this long after yellow onset (it cannot stop)"))


class GreenWindow(Strict):
    close_at: Literal["yellow_onset", "red_onset"]
    start_margin_s: float = Field(ge=0, le=20)
    end_margin_s: float = Field(ge=0, le=20)


class Planner(Strict):
    dt_s: float = Field(ge=0.5, le=5, description="fine grid step (the 1 s preview is interpolated)")
    fine_s: float = Field(ge=0, le=600)
    coarse_dt_s: float = Field(ge=1, le=30)
    horizon_s: float = Field(gt=0, le=600)
    h_max: int = Field(ge=20, le=600)
    max_intersections: int = Field(ge=1, le=20)
    a_max_mps2: float = Field(ge=0.5, le=5)
    a_min_mps2: float = Field(le=-0.5, ge=-9)
    v_max_mps: float = Field(ge=5, le=60)
    w_speed: float = Field(gt=0, description="> 0: without a pull to the allowed speed a plan has no reason to move")
    w_jerk: float = Field(ge=0)
    w_slack: float = Field(ge=10, description=(
        "window-slack penalty; its L1 part is exact only above the window rows' multipliers, about 1 per m "
        "with these cost weights (below 1 the plan crosses in red: 3 m early at 0.3, 100 m at 0.001)"))
    stop_gap_m: float = Field(ge=0, le=50)
    v_crawl_min_mps: float = Field(ge=0, le=30)
    max_window_tries: int = Field(ge=1, le=10)
    solver: Literal["qpoases", "osqp", "qrqp", "highs", "daqp", "proxqp"]
    leader_aware: bool
    lead_horizon_s: float = Field(ge=1, le=120)
    follow_gap_factor: float = Field(ge=1, le=5)
    w_lead_slack: float = Field(gt=0)
    idm_accel_bound: bool
    idm_interaction_min: float = Field(ge=0, le=1, description=(
        "IDM's interaction term (s*/s)^2 is bounded where it exceeds this"))
    stop_decel_mps2: float = Field(ge=0.5, le=5, description="deceleration of a planned stop")
    w_follow: float = Field(ge=0, description="pull towards IDM's equilibrium gap behind a moving leader [1/(m^2 s)]")
    follow_v_min_mps: float = Field(ge=0, le=30, description="a leader slower than this exerts no pull")
    follow_target_factor: float = Field(ge=1, le=5, description="the pull's target gap: this x IDM's equilibrium gap")

    @model_validator(mode="after")
    def _horizon(self):
        if self.h_max * 1.0 > self.horizon_s:
            raise ValueError(f"h_max={self.h_max} steps of 1 s exceed horizon_s={self.horizon_s}")
        return self


class Control(Strict):
    replan_period_s: float = Field(gt=0, le=60)
    replan_tol_pos_m: float = Field(ge=0, le=50)
    replan_tol_speed_mps: float = Field(ge=0, le=10)
    replan_max_age_s: float = Field(ge=0, le=600)
    background: Literal["normal", "eco"]
    v2i_range_m: float = Field(gt=0, le=5000)
    leader_range_m: float = Field(gt=0, le=1000)
    overtake_speed_gain_mps: float = Field(ge=0, le=20, description="0 disables overtaking requests")
    lane_choice: bool
    lane_gain_s: float = Field(ge=0, le=60, description="crossing-time gain that justifies a lane change")
    lane_change_duration_s: float = Field(gt=0, le=60)


class Leader(Strict):
    """The IDM platoon predictor of the vehicles ahead (iptm.eco.idm)."""
    platoon_size: int = Field(ge=1, le=30)
    idm_stepping_s: float = Field(gt=0, le=1)
    check_period_s: float = Field(ge=0, le=600, description="0: no leader-forecast check")
    stop_offset_m: float = Field(ge=0, le=10, description="the first vehicle at a red stands this short of the line")
    v0_min_frac: float = Field(gt=0, lt=1, description=(
        "desired-speed evidence only from speeds above this fraction of the limit"))


class Glosa(Strict):
    range_m: float = Field(gt=0, le=5000)
    max_speedfactor: float = Field(ge=1, le=2)
    min_speed_mps: float = Field(ge=0, le=30)
    use_queue: bool


class Metrics(Strict):
    stop_speed_mps: float = Field(ge=0, le=5)
    stop_release_mps: float = Field(gt=0, le=10)
    validation_period_s: float = Field(gt=0, le=600)
    validation_horizon_s: float = Field(ge=0, le=120)
    follow_tol_mps: float = Field(gt=0, le=2)
    slow_speed_mps: float = Field(gt=0, le=20, description="'slow' below this speed")
    queued_gap_m: float = Field(ge=0, le=100, description=(
        "a slow vehicle is queued when its leader is this close beyond its IDM desired gap and slow too"))
    cutin_gap_m: float = Field(gt=0, le=1000, description="a first leader appearing closer than this cut in")

    @model_validator(mode="after")
    def _hyst(self):
        if not self.stop_release_mps > self.stop_speed_mps:
            raise ValueError(f"stop_release_mps={self.stop_release_mps} must exceed "
                             f"stop_speed_mps={self.stop_speed_mps}")
        return self


class EcoConfig(Strict):
    queue: QueueModel
    window: GreenWindow
    planner: Planner
    control: Control
    leader: Leader
    glosa: Glosa
    metrics: Metrics
