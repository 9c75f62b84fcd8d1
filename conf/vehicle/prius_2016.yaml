# Power-split HEV: the 2016 Toyota Prius (Gen 4 liftback, 1.8 L 2ZR-FXE, NiMH pack of the Prius
# Two). One vehicle, one data set: mass and road load are those of the EPA test car list rows this
# plant is calibrated on (conf/calibration/default.yaml: MY2016 PRIUS, test vehicles 16-ZV1H /
# 16-ZV2H / 16-ZV3H, target coefficients 18.272 lbf, 0.29545 lbf/mph, 0.013793 lbf/mph^2), engine,
# motor and battery that car's. The paper's catalyst parameters (Eq. 6) are the paper's vehicle's
# and stay as printed. Keys marked "fitted" are written by `python -m iptm.control.calibrate --write`
# (the block at the end records how); the other values are cited where they stand.
mass_kg: 1530.9             # EPA test car list MY2016 PRIUS: equivalent test weight 3375 lb
road_load:                  # F = f0 + f1 v + f2 v^2 [N], v in m/s; grade 0
  f0_n: 81.278              # EPA test car list MY2016 PRIUS (16-ZV1H, 16-ZV3H EPA tests): target
  f1_n_per_mps: 2.9398      # coefficients A 18.272 lbf, B 0.29545 lbf/mph, C 0.013793 lbf/mph^2
  f2_n_per_mps2: 0.30701    # (the 20 F test's coefficients are in conf/calibration/default.yaml)
engine:
  p_max_w: 71000.0          # Toyota 2016 Prius: 2ZR-FXE 95-97 hp (71 kW) at 5200 rpm, 142 Nm at 3600
                            # rpm (Toyota release, Oct 2015; EPA test car list: rated 96 hp); FASTSim
                            # 2016_TOYOTA_Prius_Two: fc_max_kw 71
  # Optimal operating line (min-BSFC line of a public 2ZR-FXE BSFC table, min 215 g/kWh):
  # power kW -> speed rpm, torque Nm, BSFC g/kWh. The source of the table's numbers is not
  # identified further, and no cited measured map was available to re-derive it from (the
  # EPA/ORNL/ANL benchmarking of the 2010 Prius 1.8 L would be one). Cross-checks
  # in results/tables/plant_calibration.csv: peak 38.8 % brake efficiency vs Toyota's 38.5 % for the
  # 2ZR-FXE; vs NREL FASTSim's 2016 Prius curve within 0-10 % (FASTSim: better below 10 kW, worse
  # above 15 kW). Below 10 kW fuel falls linearly to the idle point (a Willans line: 256 g/kWh at
  # 5 kW), which is what sets how much worse light load is.
  ool_p_kw:     [10, 15, 20, 25, 30, 40, 50, 60, 70]
  ool_rpm:      [1060, 1590, 1910, 2340, 2610, 3420, 3830, 4370, 4980]
  ool_tau_nm:   [90, 90, 100, 102, 110, 112, 125, 131, 134]
  ool_bsfc_g_per_kwh: [220, 216, 216, 217, 218, 225, 231, 239, 243]
  idle_rpm: 1000.0          # typical warm idle of a 1.8 L engine
  idle_fuel_gps: 0.10       # typical warm idle of a 1.8 L engine
  lhv_j_per_kg: 43.0e6      # gasoline lower heating value, 43.0 MJ/kg
  # Cold-engine fuel multiplier alpha(T_cl) of the paper's Eq. 4-5 (models.alpha), with physical
  # structure (the paper takes alpha from Autonomie's thermal HEV model, Kim et al. 2014, whose
  # published form we could not obtain): fuel at a given brake power scales with indicated power
  # (friction of cold oil, Shayler et al.) and with the warm-up enrichment and cold-wall heat loss of
  # a cold engine (linear in how far the coolant is below warm, as ECU warm-up enrichment tables are;
  # Heywood, ICE Fundamentals, 1988, ch. 7 on mixture requirements in warm-up):
  #   alpha = [1 + phi ((nu(T_e)/nu(T_w))^n - 1)] [1 + e (T_w - T_e)],  T_e = min(T_cl, T_w).
  # One thermal state: T_cl is what the coolant sensor sees in the small loop (conf thermal); oil and
  # cylinder walls lag it in a warm-up (Trapy and Damiral, SAE 902089: oil trails coolant by 10-20 K),
  # which the fitted n and e absorb, so alpha is a function of the sensed coolant temperature.
  alpha:
    t_warm_c: 60.0            # the paper (after Kim et al. 2016): the penalty disappears near 60 C
    friction_share: 0.2       # friction / indicated power of the warm engine at the OOL's light-load
                              # points: the OOL table's own Willans line (idle fuel 0.10 g/s, marginal
                              # efficiency 0.455) gives ~2.0 kW friction at 1000 rpm, 16 % of
                              # indicated power at 10 kW and 28 % at 5 kW; Heywood, ICE Fundamentals
                              # (1988) ch. 13: friction is ~10 % (full load) to 100 % (idle) of
                              # indicated work. One significant digit.
    viscosity_exponent: 0.243  # fitted; rubbing friction ~ (oil viscosity)^n, prior 0.24 from Shayler,
                              # Leong and Murphy, SAE 2005-01-1654 (cold, low-speed running); the
                              # Sandoval-Heywood component model, SAE 2003-01-0725, scales the
                              # hydrodynamic terms with 0.5
    oil_nu40_cst: 45.0        # SAE 0W-20 (Toyota's US oil for the 2ZR-FXE): typical product data,
    oil_nu100_cst: 8.5        # ~45 and ~8.5 mm^2/s (SAE J300: 6.9-9.3 at 100 C); extrapolated to
                              # -20 C by ASTM D341 (Walther)
    enrichment_per_k: 0.000483     # fitted; e, fuel share per K of coolant below t_warm_c (warm-up
                              # enrichment and cold-wall heat loss), prior 0 (a stoichiometric SULEV
                              # engine)
  # Catalyst heating (models.catalyst_heating_fuel_gps): after a cold start the engine ECU retards the
  # ignition far after TDC until the catalyst lights off, so the engine burns fuel for exhaust heat
  # and delivers almost no power (Gen-3 warm-up stage S1a, ~50 s: ken1784, PriusChat "Gen3 warming up
  # stages", 2010; FASTSim-hot's catalyst-light-off efficiency factor cat_fc_eta_coeff). Extra fuel
  # on top of alpha f_OOL while T_cat is below light-off, fading out over the last band_c below it.
  catalyst_heating:
    extra_fuel_gps: 0.366      # fitted; prior 0.37 g/s: an owner's ScanGauge reads a fixed 0.60 gal/h
                              # (0.47 g/s) during the catalyst warm-up of a 2010 Prius whatever the
                              # pedal (B. Wilson, fuelzilla.com "motor assist obscure warm-up EV mode",
                              # 2011), less the warm idle 0.10 g/s
    t_light_off_c: 250.0      # the paper's TWC light-off (Shahbakhti et al. 2015), as conf/constraints
    band_c: 50.0              # ours: fade width below light-off (keeps the model smooth for the MPC)
electric:
  eta_path: 0.90            # MG + inverter, each way; ORNL Prius motor maps peak ~0.95
  mg2_p_max_w: 53000.0      # Toyota 2016 Prius: MG2 53 kW (71 hp); FASTSim 2016_TOYOTA_Prius_Two mc_max_kw 53
battery:                    # NiMH, 168 cells, 6.5 Ah, 1.31 kWh: the 2016 Prius Two keeps the previous
                            # generation's pack chemistry and capacity (Toyota 2016 Prius release; the
                            # other trims have Li-ion); values from INL's test of a 2010 Prius pack
                            # (Gray and Shirk, INL/EXT-13-28025)
  capacity_ah: 6.5
  n_cells: 168
  soc_grid: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  u_oc_v: [170.0, 203.8, 209.0, 212.5, 214.6, 215.9, 216.8, 217.5, 219.1, 222.4, 233.0]  # agrees with ADVISOR NiMH within 1 V
  r_dis_ohm: 0.42           # INL, discharge resistance
  r_chg_ohm: 0.44           # INL, charge resistance
  p_dis_max_w: 27000.0      # pack rating, discharge (Gen-3 NiMH pack; no Gen-4 rating obtained)
  p_chg_max_w: 25000.0      # pack rating, charge (same)
  soc_bms_min: 0.2          # pack protection window the plant enforces (our assumption, no public
  soc_bms_max: 0.9          # source): wider than the MPC's 0.4-0.8 so controller violations stay visible
aux:                        # electrical accessory loads, ADVISOR / FASTSim
  base_w: 400.0
  blower_w: 200.0           # winter blower
  coolant_pump_w: 80.0
thermal:
  # Effective thermal capacity of what the coolant sensor sees and its share of the waste heat
  # (Eq. 3). While the engine is cold the Gen-4's cooling system cuts the coolant flow through the
  # block ("dual cooling system ... reduces the flow of coolant when the engine is cold", Toyota 2016
  # Prius release), so the sensor sees a small loop (head, heater core, EHR), not the whole engine.
  m_c_j_per_k: 70400.0      # fitted; prior 70 kJ/K, the whole engine and coolant of FASTSim-3's
                            # calibrated thermal HEV (2021 Sonata Hybrid: 72.1 kJ/K), an upper value
  k_coolant: 0.496            # fitted; share of the waste heat (Q_fuel - P_eng) into the coolant, the
                            # rest is Q_exh; prior 0.5, FASTSim-3's max_frac_from_comb
  air_w_per_k: 15.0         # Q_air = (air_w_per_k + air_w_per_k_per_mps v)(T_cl - T_amb); FASTSim thermostat data
  air_w_per_k_per_mps: 1.5
  radiator_w_per_k: 2000.0  # radiator once T_cl > thermostat (FASTSim)
  thermostat_c: 88.0
  heater:                   # cabin heating from the coolant (models.heater_heat_w): heater-core
                            # capacity eps m_air c_p (T_cl - T_amb) capped by the cabin's steady demand
                            # (UA + m_air c_p)(T_set - T_amb) with fresh inlet air at ambient
                            # (winter defrost/fresh-air mode); no cabin state (steady demand curve)
    t_set_c: 22.0           # FASTSim-3 HVAC set point of its thermal HEV (2021 Sonata Hybrid thrml: 295.15 K)
    cabin_ua_w_per_k: 55.0  # FASTSim-3 LumpedCabin of the same vehicle: 3.26 m x 1.86 m plate, shell
                            # 10.1 W/m2K in series with 153 W/m2K (stopped) -> 57 W/K; ~48 W/K moving
                            # at 50 km/h (flat-plate film); one value between them
    air_flow_kg_per_s: 0.065  # blower air through the core (~180 m3/h at -7 C): sized so the core
                            # delivers the SPEC's ~4.8 kW at -7 C from 85 C coolant (eps m c_p 92 K);
                            # a mid blower setting of a compact-car HVAC unit
    air_cp_j_per_kg_k: 1006.0   # dry air near 0 C (Incropera and DeWitt, table A.4)
    effectiveness: 0.8      # heater core (cross-flow, air side C_min): engineering practice 0.7-0.9
                            # (epsilon-NTU, Incropera and DeWitt ch. 11); not a measured Prius value
  ehr:                      # Exhaust heat recirculation (models.ehr_heat_w): the 2016 Prius keeps it
                            # ("captures exhaust heat" to warm the engine and cabin, Toyota release);
                            # valve values from the Gen-3 Toyota repair manual (2ZR-FXE, "Exhaust heat
                            # recirculation system"; no Gen-4 manual obtained): heat recirculator in
                            # the front pipe right after the catalyst; valve routes gas through it while
                            # the coolant is cold; the wax actuator rod extends gradually from ~71 C
                            # (cold) to ~80 C (warm), opening the bypass.
    recovered_share: 0.5    # Faurecia EHRS (Barrieu, "EHRS impact on engine warm-up and fuel economy",
                            # DEER presentation): the exchanger recovers ~50 % of the gas heat reaching it
    postcat_share: 0.85     # same source, energy flow of a 2.0 L NA engine at cold start: ~4.6 kW of
                            # ~5.4 kW engine-out exhaust heat is left close after the catalyst
    t_open_start_c: 71.0    # repair manual: "cold (below approximately 71 C)"
    t_open_full_c: 80.0     # repair manual: "warmed up (approximately 80 C or higher)"
catalyst:                   # Eq. 6, Appendix parameters (omega rad/s, tau N m, V m/s, T C)
  a1: -1.6065e-2
  a2: -1.8535e-06
  a3: 9.8852e-3
  a4: -8.2564e-05
  a5: 5.1029e-3
  a6: -1.6444e-4
  a7: 1.5473e-6
  a8: 6.8078
  b1: -1.00e-3
  b2: -0.200
  off_floor_band_c: 50.0    # ours (plant assumption beyond the paper): the printed engine-off branch
                            # has a constant -0.2 K/s (fitted on a hot catalyst) that settles a parked
                            # catalyst 200 K below ambient; it fades linearly to 0 over the last 50 K
                            # above ambient, so the catalyst cools to ambient and never below; above
                            # T_amb + 50 K Eq. 6 as printed
# --- calibration fit (written by iptm.control.calibrate) ---
# command: python -m iptm.control.calibrate --write
# date: 2026-12-17 07:35 UTC
# method: maximum a posteriori, Gaussian priors (conf/calibration fit), bounded least squares,
#   35 evaluations; objective 0.1105 at the rounded values
# table: conf/calibration/fit_prius_2016.csv
#
# | parameter | prior (sigma) | fitted |
# |---|---|---|
# | engine.alpha.viscosity_exponent | 0.24 (0.13) | 0.243 |
# | engine.alpha.enrichment_per_k | 0 (0.003) | 0.000483 |
# | engine.catalyst_heating.extra_fuel_gps | 0.37 (0.15) | 0.366 |
# | thermal.m_c_j_per_k | 70000 (25000) | 70400 |
# | thermal.k_coolant | 0.5 (0.1) | 0.496 |
#
# | target | role | ours | public | residual |
# |---|---|---|---|---|
# | ftp_75f_mpg | fit | 76.74 | 77.65 | -0.0117 |
# | ftp_20f_mpg | held_out | 55.9 | 55.85 | +0.0009 |
# | bag_ratio_75f | fit | 1.192 | 1.192 | +0.0000 |
# | bag_ratio_20f | fit | 1.496 | 1.508 | -0.0120 |
# | hwfet_mpg | check | 75.06 | 73.65 | +0.0192 |
# | us06_mpg | check | 49.29 | 48.6 | +0.0143 |
# | warmup_t_cl_c | fit | 39.67 | 40 | -0.3313 |
# --- end of calibration fit ---
