# Catalyst model (Eq. 6) identification and validation (SPEC 10.4).
# The paper identifies a1..a8, b1, b2 from test-vehicle drives by constrained least squares and
# validates on other drives (Table 1). Its data are not public: the stand-in below generates
# "logged" drives from a documented higher-fidelity catalyst model (SIMULATED, not measured).
fit:
  method: both            # equation_error | output_error | both (both: output-error result kept)
  window_steps: 10        # equation error summed over 10 s windows (T(t+10)-T(t) = integral of Eq. 6);
                          # 1 = pure derivative form. Longer windows average sensor noise (our choice)
  max_nfev: 200           # output-error solver evaluations (scipy least_squares, trf)
  tol: 1.0e-10            # ftol = xtol = gtol of the output-error solve
  checks:                 # plausibility of the logged drives and of the fit (the tool refuses and
                          # says what looks wrong, e.g. time in ks or T_cat in kelvin)
    dt_min_s: 0.01        # median sampling step: vehicle loggers record at 1-100 Hz (CAN, OBD)...
    dt_max_s: 10.0        # ... a coarser log cannot resolve Eq. 6's ~60 s time constant (Appendix a1)
    # the engine's and the vehicle's limits (Toyota Prius Gen3 / 2ZR-FXE specifications; set your
    # vehicle's): a value beyond them is a unit mistake (km/h or mph, rpm, ...) or a wrong column
    v_max_mps: 50.0       # top speed 180 km/h; a log in km/h or mph exceeds it on any highway
    omega_max_radps: 545.0  # rated speed 5200 rpm (73 kW at 5200 rpm) = 544.5 rad/s, which the
                            # hybrid control does not exceed; a log in rpm runs to thousands
    omega_on_median_min_radps: 52.0  # half the 1000 rpm warm idle (conf/vehicle/prius_gen3.yaml):
                            # an engine that runs mostly below it is logged in rev/s (Hz), not rad/s
    tau_min_nm: -50.0     # motored friction torque of a 1.8 L engine, ~20 N m (fmep 1.5 bar, Heywood
                          # ch. 13), with margin
    tau_max_nm: 160.0     # peak torque 142 N m, +~10 % for the error of a logged torque estimate
    t_cat_min_c: -50.0    # coldest ambient a vehicle is certified for is about -40 C
    t_cat_max_c: 1100.0   # TWC substrate limit (cordierite washcoat ageing above ~1000-1100 C)
    t_amb_min_c: -50.0
    t_amb_max_c: 60.0     # hottest plausible ambient air
    max_fit_rms_c: 30.0   # our choice: 2-6 x the paper's Table 1 MAE (5.6-14.9 C); a worse fit is
                          # not a usable model (wrong units, wrong sensor, missing engine state)
    warm_gap_warn_c: 150.0  # warning when no drive's T_cat ever comes within 150 C of the ambient
                            # (no cold start, or T_cat in kelvin: a cold soak gives T_cat = T_amb)
  bounds:                 # constraints that keep Eq. 6 physically stable (our choice, satisfied
                          # by the Appendix parameters): heat loss grows with T_cat - T_amb
    a1: {lo: null, hi: 0.0}     # engine-on convective loss coefficient <= 0 (Appendix -1.6065e-2)
    a2: {lo: null, hi: 0.0}     # more vehicle speed -> more loss, <= 0 (Appendix -1.8535e-6)
    a3: {lo: null, hi: null}
    a4: {lo: null, hi: null}
    a5: {lo: null, hi: null}
    a6: {lo: null, hi: null}
    a7: {lo: null, hi: null}
    a8: {lo: null, hi: null}
    b1: {lo: null, hi: -1.0e-5} # engine-off cooling strictly stable (time constant < 28 h); Appendix -1.0e-3
    b2: {lo: null, hi: 0.0}     # engine off there is no heat source: at T_cat = T_amb, T_cat' = b2 <= 0
                                # (Appendix -0.200)
metrics:
  normalize_by: mean_abs  # normalized MAE = MAE / mean |measured T_cat|; our reading of Table 1
                          # (14.9 C / 3.6 % = 414 C, 5.6 C / 1.2 % = 467 C: the drives' mean temperatures)
standin:
  seed_offset: 700        # noise stream seed = seed + seed_offset + drive index
  substeps: 10            # RK4 substeps per 1 s sample
  exhaust:                # engine-out exhaust gas, follows the engine operating point
    afr: 14.7             # stoichiometric gasoline air-fuel ratio; m_exh = (1 + afr) m_fuel
    cp_j_per_kg_k: 1100.0 # burned-gas specific heat at 600-1000 K (Heywood, ICE Fundamentals, ch. 4)
    t_base_c: 300.0       # T_eo = t_base + t_c_per_nm tau + t_c_per_radps omega, capped at t_max:
    t_c_per_nm: 2.5       # ~350 C at warm idle, ~650 C at 20 kW, ~900 C near full load, the range
    t_c_per_radps: 0.5    # of SI engine-out temperatures in Heywood ch. 14 (estimate, not a map)
    t_max_c: 950.0
  pipe:                   # exhaust manifold + downpipe wall between engine and catalyst
    m_c_j_per_k: 2500.0   # ~5 kg of stainless steel at 0.5 kJ/(kg K) (estimate)
    ha_gas_ref_w_per_k: 10.0  # gas-to-wall conductance at m_ref (estimate)
    m_ref_gps: 20.0
    ha_exponent: 0.8      # turbulent pipe flow, h ~ Re^0.8 (Dittus-Boelter)
    ha_amb_w_per_k: 3.0   # wall to ambient (estimate)
  monolith:               # lumped three-way catalyst brick
    m_c_j_per_k: 1500.0   # ~1 L cordierite substrate + washcoat + can (estimate); with the flow
                          # of ~20 g/s at 20 kW this gives the ~60 s engine-on time constant of
                          # the Appendix's a1 = -1.6e-2 1/s
    ha_gas_w_per_k: 150.0 # laminar channel flow, Nu ~ 3.6 over ~2.5 m^2 of channel wall (estimate)
    ha_amb_w_per_k: 2.0   # insulated can under a heat shield; engine-off cooling time constant
    ha_amb_w_per_k_per_mps: 0.05  # ~750 s, the order of the Appendix's b1 = -1.0e-3 1/s
    exo_fuel_fraction: 0.015  # engine-out CO/HC/H2 chemical energy ~1-3 % of the fuel energy,
                              # released once lit off (estimate)
    light_off_c: 250.0    # paper's light-off temperature
    light_off_width_c: 20.0   # logistic width of the conversion efficiency (estimate)
  sensor:                 # catalyst thermocouple as logged
    lag_s: 4.0            # first-order lag of a sheathed thermocouple in exhaust gas (2-10 s)
    noise_std_c: 2.0      # white measurement noise (estimate)
  drives:                 # six "logged" drives: two for identification, four for validation (paper)
    # Cycles are EPA schedules (src/iptm/data/cycles); ego trips can be added with
    # trip: ego/bin7/trip_normal.parquet (path under the results root, produced by the ego stage).
    - {name: a_udds_cold, role: identify, cycles: [udds], t_amb_c: -7.0, t_cat0_c: -7.0, t_pipe0_c: -7.0, t_cl0_c: -7.0, soc0: 0.6}
    - {name: b_us06_hwfet_warm, role: identify, cycles: [us06, hwfet], t_amb_c: 5.0, t_cat0_c: 350.0, t_pipe0_c: 250.0, t_cl0_c: 70.0, soc0: 0.6}
    - {name: c_udds_paper_init, role: validate, cycles: [udds], t_amb_c: -7.0, t_cat0_c: 250.0, t_pipe0_c: 150.0, t_cl0_c: 50.0, soc0: 0.6}
    - {name: d_hwfet_frost, role: validate, cycles: [hwfet], t_amb_c: -15.0, t_cat0_c: 100.0, t_pipe0_c: 50.0, t_cl0_c: 30.0, soc0: 0.55}
    - {name: e_us06_hot, role: validate, cycles: [us06], t_amb_c: 0.0, t_cat0_c: 400.0, t_pipe0_c: 300.0, t_cl0_c: 80.0, soc0: 0.65}
    - {name: f_hwfet_udds_mild, role: validate, cycles: [hwfet, udds], t_amb_c: 10.0, t_cat0_c: 300.0, t_pipe0_c: 200.0, t_cl0_c: 60.0, soc0: 0.6}
