# Eco-driving: queue / green-window estimation from CV data + SPaT, and the eco-trajectory planner
# (SPEC section 5; paper section "Short-Range Speed Prediction via Eco-trajectory Planning").
queue:
  sat_headway_s: 2.0         # HCM 6th ed.: base saturation flow 1900 veh/h/ln -> 1.9 s; SUMO IDM discharge ~2 s
  startup_lost_s: 3.0        # SUMO's IDM discharge measured on the corridor: the n-th vehicle queued at green
                             # onset crosses at g + 3 + 2 n s (n >= 2; g + 4 s the first), i.e. l1 = 3 s with
                             # h = 2 s (HCM 6th ed. default l1 = 2 s); `python -m iptm.eco.discharge`
  jam_spacing_m: 7.5         # SUMO passenger default length 5 m + minGap 2.5 m (jam density 133 veh/km/ln)
  discharge_wave_mps: 5.0    # Wu and Liu (2011) SPM discharge wave, typical 16-20 km/h (~4.5-5.5 m/s)
  stop_speed_mps: 1.39       # 5 km/h: SUMO queue-output's "experimental" halting threshold
  v_min_approach_mps: 3.0    # floor on the speed used to project a moving CV's stop-line arrival
  bsm_range_m: 300.0         # DSRC V2X range, ~300 m (US DOT CV pilot deployment guidance)
  delay_tol_s: 1.0           # a CV predicted later than its free arrival by more than this is queued
  accel_mps2: 1.5            # a moving CV's arrival is projected accelerating at this to the speed limit
                             # (HCM/ITE typical passenger-car acceleration from a queue, 1.5 m/s^2)
  yellow_pass_s: 1.0         # SUMO drivers stop at yellow if they can brake with their decel (4.5 m/s^2): at a
                             # discharge speed of 8-12 m/s that is 7-16 m, about 1 s of travel before the line
window:
  close_at: yellow_onset     # eco vehicles plan to cross in green (SUMO drivers stop at yellow if they can)
  start_margin_s: 1.0        # safety margin after green onset / queue clearance
  end_margin_s: 1.0          # safety margin before the window closes
planner:
  dt_s: 1.0                  # planning grid step over the first fine_s; paper delta_t1 = 1 s
  fine_s: 30.0               # 1 s steps this far ahead (covers h_max), then coarse_dt_s steps
  coarse_dt_s: 3.0           # beyond fine_s (fewer QP variables: 60 instead of 120 for 120 s)
  horizon_s: 120.0           # plan length; about two intersection spacings at 50 km/h
  h_max: 30                  # steps (1 s) of the reported short-range plan; >= 20 covers H_r = 20
  max_intersections: 3       # signals ahead constrained in one plan
  a_max_mps2: 1.5            # comfort acceleration (eco-driving literature: 1-2 m/s^2)
  a_min_mps2: -2.0           # comfort deceleration (ITE: 3.4 m/s^2 is the max comfortable; eco uses less)
  v_max_mps: 20.0            # cap on planned speed; the lane speed limit also applies (SUMO lane maxSpeed)
  w_speed: 0.02              # weight on (v - v_des)^2 relative to a^2 [1/s^2]
  w_jerk: 0.5                # weight on jerk^2 relative to a^2 [s^2]
  w_slack: 1000.0            # penalty on window-constraint slack [per m and per m^2]; large = hard constraint (schema: >= 10)
  stop_gap_m: 1.0            # plan to stop this far before the stop line when no window is reachable
  v_crawl_min_mps: 5.0       # a window needing a lower mean approach speed is not "reachable": stop (= SUMO glosa.min-speed default)
  max_window_tries: 4        # later windows tried per plan when one is infeasible
  solver: daqp               # CasADi conic plugin for the QP (daqp ~5 ms, qpoases ~12 ms per plan here)
  stop_decel_mps2: 1.5       # a planned stop brakes at this (eco-driving literature: 1-2 m/s^2, = a_max)
  # Leader awareness: plans SUMO's IDM will not override (iptm.eco.planner docstring)
  leader_aware: true         # gap constraint to the leader's predicted trajectory (IDM platoon, iptm.eco.idm)
  lead_horizon_s: 30.0       # constrained this far ahead (the 1 s grid = fine_s); replanned every second
  follow_gap_factor: 1.0     # planned gap >= this x IDM's desired gap (s0 + T v); IDM's own interaction
                             # term is bounded separately (idm_accel_bound), so 1 does not hang back
  w_lead_slack: 1000.0       # penalty on violating the gap or the IDM bound [per unit^2 and per unit]
  idm_accel_bound: true      # planned acceleration <= IDM's at that speed and planned gap (free road + interaction)
  w_follow: 0.001            # pull towards IDM's equilibrium gap behind a moving leader: 10 m too far back for
                             # 10 s weighs 1, as 0.3 m/s^2 held for 10 s (the a^2 term)
  follow_v_min_mps: 5.0      # a leader slower than this (standing in or joining a queue) exerts no pull
  follow_target_factor: 1.0  # target gap of the pull: this x IDM's equilibrium gap (room to smooth the leader out)
  idm_interaction_min: 0.02  # the interaction term is bounded where (s*/s)^2 > 2 % (gap < 7 x the desired gap)
control:
  replan_period_s: 1.0       # replanning rate (new BSM/SPaT every second)
  replan_tol_pos_m: 1.0      # ... but the plan in force is kept while the vehicle is within this of it,
  replan_tol_speed_mps: 0.3  #     and this in speed, and its green windows have not moved (0 = always re-solve)
  replan_max_age_s: 10.0     #     and it is younger than this
  background: eco            # how the 50 eco-tagged vehicles drive in the ego counterfactual; must match the
                             # traffic stage's base run (traffic_simulate drives them eco, SPEC 3)
  v2i_range_m: 600.0         # SPaT received within this distance of a stop line
  leader_range_m: 150.0      # vehicle ahead taken into the plan within this gap (well inside the 300 m DSRC range)
  overtake_speed_gain_mps: 2.0  # behind a leader predicted this much slower than its allowed speed, ask SUMO for
                             # a neighbouring lane that continues the route (SUMO's own speed-gain incentive
                             # is gone when the command keeps station)
  lane_choice: true          # at the approach, the through lane whose queue lets it cross earliest
  lane_gain_s: 2.0           # ... when it gains at least one saturation headway (queue.sat_headway_s)
  lane_change_duration_s: 3.0  # how long a lane-change request stays in force (SUMO changeLane duration)
leader:                      # IDM platoon predictor of the vehicles ahead (iptm.eco.idm)
  platoon_size: 20           # vehicles ahead in the lane stepped together (within queue.bsm_range_m)
  idm_stepping_s: 0.25       # SUMO's IDM integration sub-step (its `stepping` default), so the predictor
                             # integrates exactly as the simulation does
  check_period_s: 5.0        # every this many s the forecast is logged beside what the leader did
  stop_offset_m: 1.0         # SUMO 1.28: the first vehicle at a red stands 1.0 m short of the stop line
                             # (measured: route positions 0.97-1.01 m before Green's and Nixon's lines)
  v0_min_frac: 0.5           # desired speeds are read off IDM's free-road law above half the limit, where
                             # (v / v0)^4 is not lost in the acceleration's rounding
glosa:                       # SUMO device.glosa (sumo.dlr.de/docs/Simulation/GLOSA.html)
  range_m: 300.0             # device.glosa.range; same as the DSRC range above (SUMO default 100 m)
  max_speedfactor: 1.1       # device.glosa.max-speedfactor (SUMO default 1.1)
  min_speed_mps: 5.0         # device.glosa.min-speed (SUMO default 5 m/s)
  use_queue: false           # device.glosa.use-queue: SUMO 1.28 segfaults with it on this corridor (sumo CLI rc 245, libsumo SIGSEGV), so off
metrics:
  stop_speed_mps: 0.5        # a stop begins below this speed
  stop_release_mps: 3.0      # and ends above this one (hysteresis)
  validation_period_s: 5.0   # queue estimator checked against --queue-output every this many s
  validation_horizon_s: 10.0 # and its prediction this far ahead
  follow_tol_mps: 0.5        # a step is "off the plan" if SUMO drove more than this off the command
  slow_speed_mps: 5.0        # "slow" below 18 km/h (tables/eco_following.csv: time below 5 m/s not queued)
  queued_gap_m: 10.0         # slow but queued: the leader within IDM's desired gap + this, and slow itself
  cutin_gap_m: 50.0          # a leader appearing this close where there was none changed into the lane (one
                             # approached from ahead appears at control.leader_range_m)
