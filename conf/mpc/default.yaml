# Multi-horizon economic MPC (paper section 4, Eq. 7-12; SPEC section 6). Method: src/iptm/control/mpc.py (receding horizon), mpc_nlp.py (the NLP)
solver: fatrop           # fatrop | ipopt (both ship with casadi 3.8); benchmarks/mpc_solve.py compares them
h_r: 5                   # short receding horizon, steps (paper Scenario I/II: H_r = 5; sweep: 20)
dt1_s: 1.0               # short-range step (paper: delta_t1 = 1 s)
dt2_s: 10.0              # long-range step to the predicted trip end (paper: delta_t2 = 10 s)
engine_switching: indicator   # indicator: on = logistic(P_eng) with P_bat the decision (paper's
                              # variable); decision: on-share in [0, 1] and P_eng are decisions
                              # (allows engine-on at low load for heat); see src/iptm/control/mpc_stage.py
long_stage_model: hull        # engine in the long (dt2_s) stages: indicator (as in the short stages,
                              # the paper) | hull (mean engine power; the engine runs at its
                              # best-efficiency point for part of the stage: fuel on the convex
                              # hull of engine-off and the OOL; see src/iptm/control/mpc_stage.py).
                              # Paper runs, exact preview: gap to the DP -0.62..+0.35 % with hull and
                              # the grid below, +0.25..+1.33 % with indicator (docs/notes/mpc_long_horizon.md)
hull_long_stages:             # hull: the first this many long stages only (null: all), per preview.
  exact: null                 # A known demand profile: every long stage can run the engine part of
                              # the time at its best point. With the indicator beyond 6 stages the far
                              # stages' mean demand (below the on-threshold in stop-and-go) keeps the
                              # engine off there, the plan drives them on the battery and charges early:
                              # bin 8 eco exact, raw fuel over the converged DP, H_r 5 / 20: +1.33 /
                              # +3.65 % with 6, +0.57 / +0.54 % with all (benchmarks/mpc_solve.py)
  estimated: 6                # A forecast that ends the trip 80-120 s late: all-hull defers the engine
                              # work into stages that never come and recharges late (bin 8 eco, H_r 20:
                              # +11.4 % with all, +2.9 % with 6 = far_after_s / dt2_s)
integrator: euler
jit: false               # compile the NLP to C with the system compiler (faster solves, slower build)
long_grid:               # long-horizon stages after the H_r short ones (see MPCConfig.LongGrid)
  kind: uniform          # uniform: dt2_s stages (paper); graded: first_s * growth^i s, capped at max_s.
                         # graded 1 s x 1.25^i <= 10 s measured slower and no closer to the optimum
                         # than uniform (docs/notes/mpc_long_horizon.md)
  first_s: 1             # graded: first long stage (s)
  growth: 1.25           # graded: ratio of consecutive stage durations
  max_s: 10              # graded: longest stage (s)
  anchor: trip           # uniform: now (boundaries slide with the short range, the paper) | trip
                         # (boundaries at multiples of dt2_s of trip time: the same stages every
                         # solve; mean exact-preview gap to the DP +0.48 % vs +0.82 % with now,
                         # docs/notes/mpc_long_horizon.md)
  far_after_s: 60        # anchor trip: beyond this many s of long horizon, stages of far_s
  far_s: 20              #   (boundaries at multiples of far_s of trip time; null: dt2_s to the end).
                         # 20 s: same exact gaps as dt2_s to the end, 9.2 vs 14.4 ms worst-run median;
                         # 30 s: 7.6 ms but one exact run +3.1 % (docs/notes/mpc_long_horizon.md, on an
                         # older, cheaper stage model: the same run now takes 36 ms CPU median, fresh
                         # clone of 3fa093b, results/runs/bin8-eco-mpc-estimated-hr20/summary.json)
compile:                 # compiled NLP cached on disk by structure hash (iptm.control.nlp_cache)
  mode: cached           # off | cached (a cache miss runs the interpreted NLP and logs it); the
                         # pipeline's mpc_compile rule compiles every structure of the sweep ahead
  cache_dir: null        # null: $IPTM_NLP_CACHE or ~/.cache/iptm/nlp
  ahead_trip_s: 600      # mpc_compile builds the long-stage ladder of trips up to this long (the
                         # paper egos' trips: 359-452 s, results/tables/eco_comparison.csv)
  compiler: gcc
  flags: ["-O2"]         # ours: about 10 s per NLP structure; no -ffast-math (results stay IEEE).
                         # Code of the SX-expanded NLP instead: slower and far slower to build (one
                         # 54-stage NLP, cold solve, 117 iterations: mapped -O2 2.1 ms per iteration;
                         # expanded -O0/-O1/-O2/-O3 3.3/2.7/2.7/2.8 ms at 54/151/281/337 s of gcc CPU;
                         # both bitwise equal to their interpreted NLP)
  interpreted: mapped    # without a compiled library: mapped (the compiled code's own operations:
                         # bitwise the same run with or without the cache; 6.9 ms per iteration on
                         # the NLP above, 2.1x expanded's 3.3 ms, 3.3x compiled) | expanded (SX, as mpc=legacy)
departure_solve: true    # solve the first (cold) problem before departure, not as an on-road step
                         # (a real controller solves while parked; step 0 warm-starts from it)
capacities: ladder       # trip: n_max from the first preview, n_max/f, ...; ladder: fixed
                         # min_long_stages * f^i (trips of similar length share structures, so
                         # the compiled cache serves every trip)
# The long horizon shrinks: NLPs are prebuilt once per run for long-stage capacities
# n_max, n_max/f, n_max/f^2, ... >= min_long_stages; each solve uses the smallest one that fits
# and zero-duration (masked) tail stages fill the rest. Ours (solve-time trade-off).
min_long_stages: 8
bucket_factor: 1.4       # 1.4 vs 2: median solve 18 vs 20 ms, max 89 vs 115 ms (UDDS 400 s, fatrop)
capacity_margin: 0.1     # room for a forecast that predicts a later trip end (beyond: tail stages merge)
smoothing:               # ours: widths of the smooth model variants inside the NLP
  engine_on_center_w: 5000.0  # engine on iff its power share >= this (the MPC sends engine requests);
                              # indicator 3.4 % at 0 W, 96.6 % at 10 kW (the OOL's first point)
  engine_on_w: 1500.0    # logistic width. Wider = smoother landscape: on UDDS 300 s the fatrop/ipopt
                         # local optima differ by 0.75 % (vs 4.4 % at 2500/500 W); benchmarks/mpc_solve.py
  power_w: 300.0         # OOL table kinks (speed, torque, fuel vs P_eng)
  temp_c: 0.5            # alpha(T_cl) clip, heater on above 40 C, thermostat at 88 C
penalties:               # exact (L1) penalties, g of fuel per unit violation; ours, chosen well above
                         # the multipliers of the hard problem (~400 g per unit SOC, ~3 g/C T_cl)
  soc_g: 20000.0
  t_cl_g_per_c: 200.0
  t_cat_g_per_c: 20.0
  soc_end_g: 20000.0
  masked_stage_factor: 0.01   # zero-duration tail stages repeat the last state's constraints
  p_bat_reg_g_per_kw2: 1.0e-5 # keeps flat directions (engine off: P_bat has no effect) regular
backoff:                 # ours: constraint tightening inside the MPC (plant margins are SPEC 11)
  soc: 0.002
  t_cl_c: 0.5
  t_cat_c: 2.0           # T_cat moves ~3 K/s with the engine on: larger back-off than T_cl
  soc_end_rel: 0.001     # aim inside the common terminal window (constraints.soc_end_rel_tol, +-0.3 %)
                         # by this share of SOC_init (so at +-0.2 %): on the paper runs the plant ends
                         # up to 0.07 % of SOC_init below the plan's terminal SOC (an eco plan's short
                         # range). Every 0.1 % of SOC_init the MPC ends above the DP (which ends at
                         # the window's lower edge) costs it about 0.2 g of raw fuel on a corridor trip
fallback:
  policy: shifted_plan   # shifted_plan | rule (see MPCConfig.Fallback)
  retries:               # after a failed warm-started solve, in order until one succeeds (their
                         # time adds to the step's). From the last iterate at tol 1e-3: in the paper
                         # sweep (fresh clone of 3fa093b) 90 of 99 such retries solved, within 40
                         # iterations. A cold retry (100 iterations) after it ran 9 times there and
                         # solved none (each then fell back to the shifted plan), at up to 100
                         # iterations (~200 ms) per step: not used, so a step waits for at most
                         # max_iter + 40 iterations (benchmarks/mpc_solve.py, bin8-eco-mpc-estimated-hr20:
                         # max 203 -> 102 iterations, same fuel and fallbacks)
    - {start: last, max_iter: 40, tol: 1.0e-3}
  max_plan_age: 10
warm_start: true         # x0, lam_x0, lam_g0 from the previous solution shifted by 1 s
cold_iter_factor: 3.0    # the departure solve (cold, before the trip) gets 3x max_iter
warm_bound_push: 1.0e-8  # FATROP bound_push = bound_frac of warm-started solves (cold: FATROP's 1e-2).
                         # 1e-2 pushes a warm-started zero SOC slack to 0.01 SOC = 200 g of penalty;
                         # iterations (median/p95/max) with 1e-8 vs 1e-2: 13/28/54 vs 15/31/46 on the
                         # worst run, 12/23/33 vs 15/27/125 on bin8-eco-exact-hr20 (benchmarks/
                         # mpc_solve.py). On cold solves 1e-8 ended in worse local optima (UDDS
                         # t = 60 s: +9 %)
infeasible_slack_tol: 1.0e-3   # a plan violating a (backed-off) level by more (SOC units or C) counts as infeasible
solver_options:
  common: {}
  ipopt:
    print_level: 0
    sb: "yes"
    max_iter: 100
    tol: 1.0e-4            # objective in g: 1e-4 moves trip fuel by < 0.1 % vs 1e-6 (benchmark)
    acceptable_tol: 1.0e-3
    acceptable_iter: 5
    mu_strategy: adaptive
    warm_start_init_point: "yes"
    warm_start_bound_push: 1.0e-6
    warm_start_mult_bound_push: 1.0e-6
    mu_init: 1.0e-3
  fatrop:
    print_level: 0
    max_iter: 60           # warm solves: p95 25-42, largest success 73 iterations on the paper runs;
                           # a longer one retries from its last iterate (fallback.retries)
    tol: 1.0e-4            # 1e-4 vs 1e-6: 11 vs 16 iterations, trip fuel within 0.1 % (UDDS 200 s)
    mu_init: 1.0e-2        # 1e-3 cuts iterations a little more but ends the exact-preview bin8-eco
                           # H_r 20 run 2.1-2.2 % above the optimum vs 1.1 % (benchmarks/mpc_solve.py)

