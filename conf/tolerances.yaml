# Reproduction bands (SPEC section 11) and regression tolerances, checked by the `check` rule
# (iptm.pipeline.check) on results/tables/summary.csv and claims.csv.
#
# (a) claims: the paper's value and the band ours must fall in. A miss fails the check unless the
#     claim is listed under known_misses with its analysis; known misses stay visible in
#     claims.csv with verdict `miss`.
claims:
  R1:
    description: "Case B vs A fuel saving (normal driving, MPC exact preview)"
    paper: "bin 7: 2.3 %, bin 8: 3.1 %"
    band: {min: 1.0, max: 6.0}
  R2:
    description: "Case C vs A (MPC with estimated long-range preview)"
    paper: "bin 7: 0.8 %, bin 8: 3.1 % (unaffected)"
    band: {close_bin: 8, close_points: 0.7, worse_bin: 7}
  R3:
    description: "Case II vs I (eco-driving, rule-based)"
    paper: "bin 7: 9.5 %, bin 8: 10.3 %"
    band: {min: 5.0, max: 15.0}
  R4:
    description: "Case III vs II (MPC exact preview, eco-driving), mean over bins"
    paper: "2.4 % on average"
    band: {min: 1.0, max: 5.0}
  R5:
    description: "Case IV vs III (estimated preview penalty)"
    paper: "bin 7: +1.5 %, bin 8: +0.3 %"
    band: {larger_bin: 7, smaller_bin: 8}
  R6:
    description: "Case IV vs II, bin 7"
    paper: "only 0.7 % lower"
    band: {bin: 7}
  R7:
    description: "Engine-on time ratio, MPC vs rule-based"
    paper: "cut roughly by half"
    band: {max_ratio: 0.7}
  R8:
    description: "H_r 5 -> 20 s: Case IV moves close to Case III"
    paper: "Case IV moves close to Case III"
    band: {h_r: [5, 20]}
  R9:
    description: "Overall (eco + iPTM, Case IV) vs Case I, mean over bins"
    paper: "11-12 % on average"
    band: {min: 8.0, max: 16.0}
  R10:
    description: "MPC vs rule-based trajectories: SOC peak and its time, T_cl peak, EV share over the second half, which ends hotter"
    paper: "SOC rises to ~0.8 within ~50 s; T_cl ~60 C early; EV mode over the second half; rule-based ends hotter (T_cl, T_cat)"
  R11:
    description: "All MPC cases: SOC in [0.4, 0.8], T_cl in [40, 90] C, T_cat >= 250 C, SOC_end within +-1 %"
    paper: "all constraints met"
    band: {margin_t_c: 0.5, margin_soc: 0.005, soc_end_rel: 0.01}
  R12:
    description: "MPC compute per iteration (benchmark; not failed on, machine-dependent)"
    paper: "worst case 0.8 s per iteration (i7-8700), at trip start"
    band: {median_ms: 10.0, max_ms: 100.0}
  R13:
    description: "T_cat model validation (Table 1)"
    paper: "MAE 14.9 / 14.1 / 17.1 / 5.6 C; normalized 3.6 / 3.1 / 3.9 / 1.2 %"

# Fuel basis of the claims (iptm.pipeline.tables): a pair of runs is compared on raw fuel when
# both end within +-raw_fuel_soc_end_rel of their SOC_init (the paper compares raw fuel of
# charge-sustaining runs, SPEC section 6: +-1 %), otherwise on SOC-corrected fuel; claims.csv
# gives the other basis beside and says in `basis` which one was used.
scoring:
  raw_fuel_soc_end_rel: 0.01

# Charge-sustaining check (iptm.pipeline.check): every run of these controllers must end within
# +-soc_end_rel of its SOC_init (SPEC section 6 and R11: +-1 %), or `snakemake check` fails.
charge_sustaining:
  soc_end_rel: 0.01
  controllers: [rule, mpc]

# claims whose verdict depends on the machine, not the results: reported, never failed on
benchmark_claims: [R12]
# claims that read every run there is, whatever its case (constraints, solve time, catalyst model):
# a check whose only evaluated claims are these evaluated no case comparison, and fails
case_free_claims: [R11, R12, R13]

# claim id -> analysis of why a faithful implementation misses the band. Measured on the paper
# config (traffic=plymouth, sweep=paper, seed 0), 2026-12-15, after issues 10-14 (winter plant with
# heater core, EHR and cold-oil alpha; warm-up baseline; PM-peak corridor with two-way timing and
# leader-aware eco plans; DP optimum and A-ECMS; compiled MPC with the trip-anchored long horizon
# and its hull engine model near). Every number is in
# results/tables/{claims,summary,optimum_gap,eco_comparison,eco_following_egos,mpc_spread}.csv
# after `snakemake -j2 all` (mpc_spread.csv: `snakemake -j1 spread`). Nothing was tuned toward the
# bands; these stay visible in claims.csv with verdict `miss`. Every pair is compared on raw fuel
# (all 16 runs end within +-1 % SOC); corrected values in brackets.
known_misses:
  # R1-R4 and R8 re-measured 2026-12-17 on issue 19's plant (2016 Prius, fitted cold engine,
  # production warm-up baseline): results/tables/{claims,summary}.csv and results/runs/*/ of
  # `snakemake -j1 all`. R3 and R4 give the new headline numbers; their supporting eco-trip
  # figures are the 2026-12-15 analysis (eco_comparison.csv did not move: same traffic). R5 passes
  # now (IV above III by +0.58 / +0.48 %, larger in bin 7) and has no entry.
  R1: >-
    B saves 8.11 / 11.60 % (6.80 / 10.49 %) in bins 7 / 8 instead of 1-6 %. Against the DP optimum of
    the same trips (raw fuel) the baseline A is 13.4 / 15.0 % above it and B 4.2 / 1.7 %; A-ECMS,
    non-predictive with the same thermal rule, is 14.4 / 19.2 % above it. The rule runs hold T_cl at
    49.5-53.1 C (summary.json t_cl_min_c / t_cl_max_c) with the engine on 55 / 55 % of the trip,
    because the paper's thermal rule (T_cl <= 50 C starts the warm-up mode) keeps firing at -7 C
    with the cabin heated; the DP lets T_cl fall to 48.3 / 46.6 C with the engine on 28 / 27 %, B to
    47.9 / 45.1 C with 31 / 26 %. So the baseline pays for holding the coolant at 50 C, which the
    heater core (52.3 W/K x (T_cl + 7 C), capped at the cabin's 3.49 kW) drains; the paper's baseline
    was within about 3 % of its MPC, ours is not. In bin 7 the exact-preview MPC pre-heats (SOC
    0.60 -> 0.75 and T_cl to 60.9 C by 109-123 s, trajectory.parquet) and ends 4.2 % above the DP,
    more than the estimated preview C (2.6 %); hypothesis: it heats past what the 359 s trip needs.
  R2: >-
    Bin 8: C saves 11.32 % vs B's 11.60 % (10.07 vs 10.49 %), 0.28 points apart: that half of the band
    (0.7 points) now holds. Bin 7: C saves 9.51 % vs B's 8.11 % (7.94 vs 6.80 %), so the half "C saves
    less than B in bin 7" misses: B is 4.2 % above the DP optimum of the trip, C 2.6 % (raw; R1 says
    why B's pre-heating overshoots). The forecast still ends the trips late: the predicted trip end
    is 64 / 122 s after the true one in bins 7 / 8 (median over the trip's solves, mpc_t_end_pred_s
    of bin{7,8}-normal-mpc-estimated-hr5's trajectory).
  R3: >-
    Eco-driving (rule-based) costs 5.13 / 6.37 % (5.30 / 6.47 %) instead of saving 5-15 % (II 105.64 /
    97.82 g vs I 100.49 / 91.96 g, engine on 69 / 75 % of the eco trips; the rest is the 2026-12-15 analysis). The eco
    egos drive their plans (SUMO held the command below in 0.44 / 0.45 % of steps,
    eco_following_egos.csv) but their trips take 452 / 448 s instead of 359 / 370 s (+25.9 / +21.1 %,
    eco_comparison.csv) for a traction saving of -0.8 / +11.5 %; over the 50 eco vehicles traction
    falls 3.3 % and travel time rises 33.4 % (stops 1.46 -> 0.78 per trip). The eco trips are cheaper
    at best: their DP optimum is 4.9 / 7.2 % below the normal trips' (83.9 vs 88.2 g, 73.9 vs 79.6 g,
    optimum_gap.csv). The baseline spends the extra trip time holding T_cl above 50 C at -7 C with the
    cabin heated: engine on 70 / 77 % of the eco trips vs 52 / 54 % of the normal ones (summary.csv).
    The slow eco trips come from the leader-aware planner (issue 11), which keeps a time gap to the
    V2V-predicted leader and then misses greens behind slower vehicles: an open planner weakness.
  R4: >-
    III saves 18.59 / 22.28 % over II (mean 20.44 %, raw) instead of 1-5 %: II is the baseline on the
    long eco trips (R3), which holds T_cl above 50 C through their extra time (engine on 69 / 75 %);
    III (MPC, exact preview) runs the engine 0.24 / 0.22 of those trips at H_r 5 (summary.csv).
  R8: >-
    Bin 7: |IV - III| 0.50 g at H_r 5 -> 0.29 g at H_r 20, as the paper says; bin 8: 0.36 -> 0.44 g
    (corrected 0.53 -> 0.76 g), against it. The bin-8 differences are 0.5-0.6 % of the trip's fuel
    (III 76.02 / 75.09 g, IV 76.39 / 75.53 g, summary.csv). Hypothesis: the bin-8 forecast ends the
    eco trip late (R2: its normal trip's predicted end is 122 s late), and a longer H_r carries more
    of that wrong trip end into IV's plan; not checked against the trajectories.

# (b) regression against our own committed reference (tests/reference/*.csv), per column:
# relative tolerance on |ours - reference| / |reference|, plus an absolute floor
regression:
  columns:
    fuel_corr_g: {rel: 0.002, abs: 0.05}
    fuel_g: {rel: 0.002, abs: 0.05}
    engine_on_ratio: {rel: 0.0, abs: 0.01}
    soc_end: {rel: 0.0, abs: 0.002}
    t_cat_mean_c: {rel: 0.0, abs: 1.0}   # time-mean T_cat (t_cat_min_c equals T_cat0 in every paper run)

# README check (iptm.report.readme, the tolerance check of the default config): the README's
# generated result blocks must equal this run's, text exactly and every number within
# abs + rel x |value|; the last digit of a rounded number may move between a compiled and an
# interpreted NLP's solution (same solution to solver tolerance), nothing else.
readme_numbers: {rel: 0.002, abs: 0.02}
