# Reproduction bands (SPEC section 11) and regression tolerances, checked by the `check` rule
# (iptm.report.check) on results/tables/summary.csv and claims.csv.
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

# Fuel basis of the claims (iptm.report.tables): a pair of runs is compared on raw fuel when
# both end within +-raw_fuel_soc_end_rel of their SOC_init (the paper compares raw fuel of
# charge-sustaining runs, SPEC section 6: +-1 %), otherwise on SOC-corrected fuel; claims.csv
# gives the other basis beside and says in `basis` which one was used.
scoring:
  raw_fuel_soc_end_rel: 0.01

# Charge-sustaining check (iptm.report.check): every run of these controllers must end within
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
# config (traffic=plymouth, sweep=paper, seed 0): the 2016 Prius plant with its fitted cold engine
# and production warm-up baseline, the corridor that serves its demand and the eco planner that
# times the greens, the converged DP and the common +-0.3 % terminal window. Every number is in
# results/tables/{claims,summary,optimum_gap}.csv or results/runs/<run_id>/ after
# `snakemake -j2 all`. Nothing was tuned toward the bands; these stay visible in claims.csv with
# verdict `miss`. Every pair is compared on raw fuel (all runs end within the +-0.3 % window,
# optimum_gap.csv in_window); corrected values in brackets.
known_misses:
  R1: >-
    B saves 12.94 / 11.46 % (12.47 / 11.04 %) in bins 7 / 8 instead of 1-6 %. Against the DP optimum
    of the same trips (optimum_gap.csv, raw) B is only 0.58 / 0.81 % above it, the rule-based
    baseline A 15.53 / 13.85 %: the miss is the baseline's, not the MPC's. A runs the engine 61 / 57 % of
    the trip and holds T_cl at 49.6-52.3 / 49.5-53.1 C (runs/bin{7,8}-normal-rule/trajectory.parquet),
    because the paper's thermal rule (T_cl <= 50 C starts the warm-up mode) keeps firing at -7 C with
    the cabin heated (heater core 52.3 W/K x (T_cl + 7 C), capped at 3.49 kW); the DP lets T_cl fall
    to 46.0 / 46.0 C with the engine on 28 / 27 %. The paper's baseline was within about 3 % of its
    MPC; ours holds the coolant at the rule's threshold against a heater load the paper's vehicle
    data may not include (hypothesis: the paper's cabin heating was lighter or absent).
  R2: >-
    Bin 7: C saves 11.70 % vs B's 12.94 %, "C saves less than B" holds; bin 8: C 9.60 % vs B 11.46 %,
    1.86 points apart instead of <= 0.7. Against the DP (optimum_gap.csv, raw) C is 2.01 / 2.93 % above
    the optimum, B 0.58 / 0.81 %. The estimated forecast ends the trip late: the MPC's predicted trip
    end (median of mpc_t_end_pred_s over the trip's solves, trajectory.parquet of
    bin{7,8}-normal-mpc-estimated-hr5) is 457 / 459 s against the true 384 / 382 s, 73 / 77 s late in
    bins 7 / 8, so the plan spreads engine work over time the trip does not have. The forecast is
    the bin's mean CV profile (SPEC); with our corridor's bins 7 and 8 its end is later than these
    egos' (hypothesis: the egos are faster than their bin's mean).
  R3: >-
    Bin 7: eco-driving saves 5.43 % under the rule-based controller, within the band; bin 8: -3.36 %
    (eco uses more fuel). Bin 8's ego (thr00247) loses time on its eco trip: 445 s against 382 s
    (+16.5 %), with 14 cut-ins against 5.44 per trip over the 50 eco-tagged vehicles, and a traction
    saving of 0.76 % against their 15.2 % (eco_comparison.csv). The rule's thermal mode then holds
    the engine on over the longer trip: 69 % of 446 s against 57 % of 383 s (engine_on_ratio,
    summary.csv). The trip itself is not dearer: at the optimum eco-driving saves 6.5 % on it (DP
    84.03 against 89.90 g, optimum_gap.csv), and II is 25.90 % above its DP against I's 13.85 %.
    It is one ego: over five egos per bin (sweep=bins_all, tables/stats_savings.csv, II vs I) bin
    8 saves 7.13 % [1.45, 12.81] (95 % CI) and all 50 egos 7.95 % [6.23, 9.68], with single egos
    from -4.5 to +23.0 % (tables/stats_trip_savings.csv); bin means pass in every bin (claims.csv of
    that sweep). The paper's two egos are within that spread, and so is this one.
  R4: >-
    III saves 17.87 / 20.36 % over II (mean 19.11 %, raw) instead of 1-5 %. II is the rule baseline on
    the eco trips, 22.53 / 25.90 % above their DP optimum with the engine on 69 / 69 % of the trip; III
    is 0.64 / 0.27 % above it (optimum_gap.csv). The cause is R1's: the baseline's thermal rule, not
    the MPC, sets the saving; in bin 8 also R3's longer eco trip.
  R5: >-
    IV uses more fuel than III in both bins (+2.48 / +5.88 %), so the sign holds, but the larger
    penalty is bin 8's, not bin 7's. IV (estimated preview) is 3.13 / 6.17 % above the eco trips' DP
    optimum against III's 0.64 / 0.27 %; the forecast's trip end is 483 s for bin 8's 445 s eco trip
    and 460 s for bin 7's 385 s (median mpc_t_end_pred_s of bin{7,8}-eco-mpc-estimated-hr5): the
    late-end effect of R2, in bin 8 on the trip R3 describes.
  R9: >-
    IV saves 20.40 / 12.84 % over I (mean 16.62 %, raw) instead of 8-16 %. It compounds eco-driving
    (II vs I 5.43 / -3.36 %, R3) with the MPC's saving over the rule baseline, which carries the
    baseline's thermal-rule overhead (R1, R4: I is 15.53 / 13.85 % above its DP optimum). The mean
    is over the band by bin 7's saving; bin 8's is lowered by R3's ego.
  R11: >-
    The bin-8 eco MPC runs leave T_cat 1.37 C below its 250 C bound (t_cat_min_c 248.63,
    summary.csv) at the trip start: the trip starts with T_cat exactly at the bound (T_cat0 = 250 C)
    while braking engine-off, the catalyst cools, and the MPC starts the engine a few seconds in; the
    same 1.37 C in every preview and horizon, so it is the first steps' decision with the soft
    bound's penalty, not the preview. SOC stays within its limits and ends within 0.27 % of
    SOC_init.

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
