# Threshold search of the rule-based baseline (python -m iptm.control.tune_baseline; the module's
# docstring describes the method). Standard cycles only, never the corridor trips. Not a Hydra
# group: read by the tuner alone. The start point is conf/baseline/ of the composed config, the
# initial state (SOC_0, T_cl0, T_cat0) that of conf/conditions/, ambient and heating from below.
cycles:                       # cycle -> weight of its fuel per km in the objective
  udds: 0.55                  # EPA city/highway combination 55/45 (40 CFR 600.210, combined fuel economy)
  hwfet: 0.45
ambients:                     # each ambient weighs equally
  winter: {t_amb_c: -6.7, heating: true}    # EPA 20 F cold test (heater and defroster on)
  mild: {t_amb_c: 24.0, heating: false}     # EPA FTP/HWFET test temperature band (20-30 C)
cold_start:                   # cold starts (T_cl0 = T_cat0 = ambient) of these cycles at each ambient,
  share: 0.43                 # weighted 0.43 cold / 0.57 warm start as the FTP's bags (40 CFR 600.113)
  cycles: [udds]
constraints:
  # The paper config's terminal rule: every run ends within +-0.3 % of SOC_0 on the corridor
  # trips, which end at speed (SPEC section 6 had +-1 %). A causal controller cannot know when a
  # trip ends, and a final stop returns the car's kinetic energy to the pack: UDDS ends braking
  # from 36 km/h (+1.5 % SOC with this vehicle), HWFET from 95 km/h (+6 %), whatever the
  # controller held before. So on the cycles the band binds at the start of the final
  # deceleration to rest (what the controller held while driving; for a trip ending at speed that
  # is its SOC_end) ...
  soc_rel_before_final_stop: 0.003
  # ... and the cycles listed must also meet SAE J1711's charge-balance tolerance at their end:
  # |net battery energy change| <= 1 % of the cycle's fuel energy (SAE J1711 JUN2010). Not
  # HWFET: its final stop alone returns about 1.2 % of its fuel energy.
  nec_fuel_energy_rel: 0.01
  nec_cycles: [udds]
  # ... and the cold-start UDDS at these ambients must end the warm-up mode (the baseline must
  # reach its warm-up exit on the 20 F UDDS) and deliver the production warm-up: the coolant at
  # or above conf/calibration's public.warmup_t_cl_c (40 C) public.warmup_miles (1.5 mi) into the
  # cold start (owners' logs). A fuel-only objective would warm up less than a production hybrid,
  # which also heats the cabin and clears the windshield. A cold start is not held to charge
  # sustaining: its warm-up charge is spent after it, as in the FTP's hot-start bags; its fuel is
  # SOC-corrected.
  warmup_exit_ambients: [winter]
  warmup_target: true
# Coordinate search: each stage is a full grid over its keys with the other keys at the best
# feasible point so far (the start point first). Values span what is physical: warm-up loads on
# the efficient part of the operating line (10-24 kW; conf/vehicle ool_*); coolant exit from just
# above the paper's 50 C to 60 C (the cold-fuel penalty alpha vanishes at 60 C, conf/vehicle); a
# warm-up charge ceiling 2-10 % SOC above SOC_0 (the MPC's window ends at 0.8); catalyst exit
# light-off + 25 or + 75 C.
stages:
  - k_soc_w: [400000.0, 600000.0, 900000.0, 1200000.0]
    p_on_w: [6000.0, 8000.0, 12000.0]
  - p_warm_w: [10000.0, 14000.0, 18000.0, 24000.0]
    t_cl_exit_c: [51.0, 55.0, 60.0]
    soc_warm_rise: [0.02, 0.05, 0.1]
  - p_eng_min_w: [6000.0, 10000.0, 14000.0]
    t_cat_exit_c: [275.0, 325.0]
