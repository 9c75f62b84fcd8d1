# Plant calibration (src/iptm/sim/calibration.py runs the procedures and scores the targets;
# src/iptm/control/calibrate.py fits the plant's cold-engine and thermal parameters to them). One
# vehicle, one data set: the 2016 Toyota Prius (conf/vehicle/prius_2016.yaml) and its rows of the EPA
# test car list. Never the corridor or the paper's savings.
ftp:                        # FTP-75, 4 bags as a hybrid is tested (SAE J1711): UDDS (bags 1-2) from a
                            # cold soak, 10-min soak, UDDS again (bags 3-4)
  t_warm_c: 23.9            # 75 F, FTP test temperature (40 CFR 86.130)
  t_cold_c: -6.7            # 20 F cold FTP (40 CFR 86 subpart C); heater and defroster on since the
                            # 5-cycle rule (71 FR 77872, 2006): run with heating on
  bag1_s: 505               # bag 1 = first 505 s of the UDDS (40 CFR 86 App. I); bag 3 repeats it
  soak_s: 600               # 10-minute soak, engine and accessories off, vehicle parked
  weight_cold: 0.43         # 0.43 cold-start (bags 1+2), 0.57 hot-start (bags 3+4), 40 CFR 600.114
  soc0: 0.6                 # initial SOC (the paper's; EPA tests a hybrid at its stabilised SOC)
  cold_road_load:           # the 20 F test's target coefficients in the same rows (16-ZV2H, 16-ZV3H
    f0_n: 90.308            # Cold CO): A 20.302 lbf, B 0.32827 lbf/mph, C 0.015326 lbf/mph^2, i.e.
    f1_n_per_mps: 3.2664    # 1.111 x the 75 F coefficients
    f2_n_per_mps2: 0.34113
hwfet:
  t_c: 23.9                 # HWFET at 75 F; the test follows a HWFET prep run (40 CFR 600.111):
  prep: true                # the prep starts from a 75 F soak and the test starts from its end state
us06:
  t_c: 23.9                 # US06 at 75 F after a US06 prep run (hot test, 40 CFR 86.159)
  prep: true
warmup:                     # coolant warm-up of the 20 F FTP's cold start (UDDS, heating on)
  miles: [0.5, 1.0, 1.5, 2.0, 3.0]   # distances at which T_cl is reported
  reference_loads_kw: [10.0, 15.0]  # besides the baseline: the engine held on at these loads (the pack
                            # takes the rest), to separate the thermal model from the baseline's
                            # warm-up behaviour; ours, not public data
fuel_density_kg_per_l: 0.743  # EPA Tier 2 certification gasoline (~0.743 kg/L at 15 C)
public:
  # EPA "Data on Cars Used for Testing Fuel Economy", model year 2016 file (16tstcar.csv, as mirrored
  # in github.com/Constancellc/EPA-Code, EPA/16tstcar.csv): every "PRIUS" (liftback, ETW 3375 lb) row
  # tested on the road-load targets of conf/vehicle (75 F: 18.272 lbf, 0.29545 lbf/mph, 0.013793
  # lbf/mph^2; 20 F: 20.302, 0.32827, 0.015326). Test vehicles 16-ZV1H, 16-ZV3H (EPA-run 75 F tests)
  # and 16-ZV2H, 16-ZV3H (manufacturer-run Cold CO). A target is the mean over these tests, their
  # range beside it. Bag fuel economies as listed (FE Bag 1-4, mpg); bag 4 of the Cold CO tests is
  # not listed, but Toyota runs them with 4 bags: their composites are 6-8 % above the 3-bag formula
  # of the listed bags (conventional cars' Cold CO rows: median 1.000), so ours is the 4-bag one.
  source: "EPA test car list MY2016 PRIUS"
  ftp_75f:                  # "Federal fuel 2-day exhaust (w/can load)", RND_ADJ_FE and FE Bag 1-4
    - {test_number: GTYX91002968, vehicle_id: 16-ZV1H, fe_mpg: 78.0,
       bags_mpg: [50.706949, 126.290781, 62.722496, 114.351591]}
    - {test_number: GTYX91002962, vehicle_id: 16-ZV3H, fe_mpg: 77.3,
       bags_mpg: [52.598860, 119.334916, 60.311089, 114.212726]}
  ftp_20f:                  # "Cold CO" (20 F FTP), RND_ADJ_FE and FE Bag 1-3
    - {test_number: GTYX10038690, vehicle_id: 16-ZV2H, fe_mpg: 56.3,
       bags_mpg: [33.771077, 70.842484, 49.008423]}
    - {test_number: GTYX10038686, vehicle_id: 16-ZV3H, fe_mpg: 55.4,
       bags_mpg: [35.941745, 59.791312, 56.258024]}
  hwfet:                    # "HWFE"
    - {test_number: GTYX91002966, vehicle_id: 16-ZV1H, fe_mpg: 71.2}
    - {test_number: GTYX91002961, vehicle_id: 16-ZV3H, fe_mpg: 76.1}
  us06:                     # "US06"
    - {test_number: GTYX91002958, vehicle_id: 16-ZV1H, fe_mpg: 48.6}
    - {test_number: GTYX91002960, vehicle_id: 16-ZV3H, fe_mpg: 48.6}
  warmup_t_cl_c: 40.0       # coolant at or above ~40 C after 1-1.5 mi of urban driving from about
  warmup_miles: 1.5         # -7 C: Prius owners' OBD logs (PriusChat winter warm-up threads, Gen 3;
                            # no Gen-4 or laboratory warm-up log obtained: the weakest target here)
  warmup_source: "Prius owners' OBD logs, ~40 C after 1-1.5 mi from -7 C (PriusChat; anecdotal, Gen 3)"
  peak_bte: 0.40            # Toyota 2016 Prius release: 2ZR-FXE maximum thermal efficiency 40 %
  fastsim_prius_eff:        # NREL FASTSim, fastsim-core/resources/vehicles/2016_TOYOTA_Prius_Two.yaml:
                            # engine efficiency vs fraction of rated power (71 kW), FASTSim's curve
    p_max_kw: 71.0
    frac: [0.005, 0.015, 0.04, 0.06, 0.10, 0.14, 0.20, 0.40, 0.60, 0.80, 1.0]
    eff: [0.10, 0.26, 0.33, 0.355, 0.37, 0.38, 0.38, 0.35, 0.34, 0.33, 0.32]
  bsfc_points_kw: [5.0, 10.0, 20.0, 30.0, 50.0]   # powers at which the OOL's BSFC is compared
# Targets: composites within 5 %, bag ratios within 0.08, coolant at or above 40 C 1.5 mi
# into the cold start at 20 F (-6.7 C). role: fit (in the objective of iptm.control.calibrate), held_out (predicted,
# never fitted: shows the fit predicts what it was not fitted to), check (the fitted cold-engine and
# thermal parameters do not act on a hot test: these test the warm plant, unfitted).
targets:
  ftp_75f_mpg: {role: fit, kind: rel, tol: 0.05}
  ftp_20f_mpg: {role: held_out, kind: rel, tol: 0.05}
  bag_ratio_75f: {role: fit, kind: abs, tol: 0.08}
  bag_ratio_20f: {role: fit, kind: abs, tol: 0.08}
  hwfet_mpg: {role: check, kind: rel, tol: 0.05}
  us06_mpg: {role: check, kind: rel, tol: 0.05}
  warmup_t_cl_c: {role: fit, kind: min, tol: 5.0}   # tol: scale of the shortfall in the fit (K)
# The fit (python -m iptm.control.calibrate): maximum a posteriori with Gaussian priors on the vehicle
# keys below (each prior is the cited value, sigma its plausible spread), bounded least squares in
# sigma units from the vehicle file's current values. The fitted values are written to
# conf/vehicle/prius_2016.yaml, the table to conf/calibration/fit_prius_2016.csv.
fit:
  parameter_list:
    - {key: engine.alpha.viscosity_exponent, prior: 0.24, sigma: 0.13, lo: 0.1, hi: 0.8}
                            # Shayler et al. 0.24; Sandoval-Heywood 0.5 lies 2 sigma above
    - {key: engine.alpha.enrichment_per_k, prior: 0.0, sigma: 0.003, lo: 0.0, hi: 0.02}
                            # stoichiometric start prior 0; 1 sigma: +20 % fuel at -7 C
    - {key: engine.catalyst_heating.extra_fuel_gps, prior: 0.37, sigma: 0.15, lo: 0.0, hi: 1.0}
                            # owner's ScanGauge 0.47 g/s total at idle (conf/vehicle), a single log
    - {key: thermal.m_c_j_per_k, prior: 70000.0, sigma: 25000.0, lo: 20000.0, hi: 100000.0}
                            # whole engine (FASTSim-3 Sonata 72 kJ/K); the small loop is below it
    - {key: thermal.k_coolant, prior: 0.5, sigma: 0.1, lo: 0.3, hi: 0.7}
                            # FASTSim-3 max_frac_from_comb 0.5
  max_evaluations: 60        # plant evaluations (each: two 4-bag FTPs, ~5500 s of simulation)
  diff_step: 0.25            # forward-difference step of the Jacobian, in prior sigmas (large: the
                             # baseline's switching makes the targets step-wise at small scales)
  xtol: 0.02                 # stop when a step moves the parameters less than this (sigmas) ...
  ftol: 0.005                # ... or the objective by less than this share
  significant_digits: 3
# Targets the fitted plant misses (target -> analysis; tests/sim/test_calibration.py requires this
# to be exactly the targets outside their tolerance in the calibration table). Nothing was tuned to
# meet a target; the numbers are conf/calibration/fit_prius_2016.csv's.
known_misses:
  warmup_t_cl_c: >-
    The coolant is at 39.7 C 1.5 mi into the 20 F FTP's cold start, 0.33 K short of the owners' ~40 C.
    The fit (python -m iptm.control.calibrate --write, objective 0.1105) scores the shortfall at its
    5 K scale, 0.004 of the objective, and trades it against the priors: from the round-3 values
    on the same baseline (41.2 C, first line of the fit's log) it lowered the friction exponent
    0.265 -> 0.243 and the enrichment 0.00096 -> 0.00048 /K, which cuts the cold engine's fuel and
    so its waste heat. The baseline was tuned (python -m iptm.control.tune_baseline) on the round-3
    plant, where its warm-up constraint (>= 40 C at 1.5 mi, conf/tune_baseline.yaml) held; the
    tune / fit alternation was not run again. Hypothesis: a re-tune on this plant raises the
    warm-up load or exit until the constraint holds, and the next fit moves little.
