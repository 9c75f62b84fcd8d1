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
    B saves 13.49 / 9.72 % (12.16 / 8.09 %) in bins 7 / 8 instead of 1-6 %. Against the DP optimum of
    the same trips (runs bin7/8-normal-dp, raw) the baseline A is 17.2 / 14.2 % above it and B 1.4 /
    3.1 %; A-ECMS, non-predictive with the same thermal rule, is 19.5 / 18.5 % above it. The rule runs
    hold T_cl at 49.5-52.5 / 49.4-53.4 C (summary.csv t_cl_min_c / t_cl_max_c) with the engine on 64 /
    59 % of the trip, because the paper's thermal rule (T_cl <= 50 C starts the warm-up mode) keeps
    firing at -7 C with the cabin heated; the DP runs the engine 28 / 29 % of the trip. So the baseline
    pays for holding the coolant at 50 C, which the heater core (52.3 W/K x (T_cl + 7 C), capped at the
    cabin's 3.49 kW) drains; the paper's baseline was within about 3 % of its MPC, ours is not.
  R4: >-
    III saves 16.46 / 10.10 % over II (mean 13.28 %, raw) instead of 1-5 %. The eco trips are no longer
    long (R3 passes: 385 / 369 s against the normal trips' 384 / 378 s), so the gap is the baseline's:
    against the DP optimum of the same eco trips (runs bin7/8-eco-dp, raw) II is 22.3 / 17.6 % above it
    with the engine on 69 / 58 % of the trip (DP 26 / 25 %) and T_cl held at 49.4-51.6 / 48.6-52.6 C,
    III 2.1 / 5.7 % above it. The cause is R1's: the paper's thermal rule (T_cl <= 50 C starts the
    warm-up mode) keeps firing at -7 C with the cabin heated, which the paper's baseline did not pay.
  R9: >-
    IV saves 21.35 / 17.69 % over I (mean 19.52 %, raw) instead of 8-16 %. It compounds the two gains
    measured against the rule baseline: eco-driving (II vs I 7.23 / 8.37 %, R3) and the MPC's over the
    rule (R1, R4). Against the DP optima (raw) I is 17.2 / 14.2 % above the normal trips' optimum and
    IV 3.7 / 5.6 % above the eco trips', which is itself 11.1 / 11.0 % below the normal trips' (74.79
    vs 84.09 g, 80.14 vs 90.07 g). Hypothesis: the excess over the band is the baseline's thermal-rule
    overhead (R1), which inflates every saving measured against case I.
  R5: >-
    IV uses more fuel than III in bin 7 (+1.48 %) but 0.07 % less in bin 8 (84.67 vs 84.73 g, H_r 5),
    so "IV above III in every bin" fails by 0.06 g; the larger penalty is bin 7's, as in the paper.
    Both bin-8 MPC runs sit 5.6-5.7 % above the DP optimum of that eco trip (80.14 g) against 2.1-3.7 %
    in bin 7: hypothesis, the bin-8 eco trip's MPC is far enough from the optimum that the exact
    preview's advantage is below the MPC's own suboptimality.
  R8: >-
    Bin 8: |IV - III| 0.06 g at H_r 5 -> 1.29 g at H_r 20; IV (estimated preview) uses less than III
    (exact) at H_r 20 (82.78 vs 84.07 g). Bin 7 follows the paper (1.13 -> 0.62 g). At H_r 5 the two
    bin-8 runs coincide (R5); III at H_r 20 is still 4.9 % above the DP optimum (80.14 g): hypothesis,
    as in R5, the bin-8 eco trip's MPC suboptimality exceeds the preview's effect.
  R11: >-
    The four bin-8 eco MPC runs leave T_cat 1.37 C below its 250 C bound for 3 s at the trip start: the
    trip starts with T_cat exactly at the bound (T_cat0 = 250 C) while braking from 18 m/s with the engine
    off (regeneration), the catalyst cools 0.46 C/s, and the MPC starts the engine at t = 3 s
    (trajectory of bin8-eco-mpc-exact-hr5); the same 1.369 C / 3 s in every preview, so it is the first
    steps' decision, not the preview's. No other T or SOC excess.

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
