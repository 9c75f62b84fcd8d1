# Threshold search of the rule-based baseline (python -m iptm.control.tune_baseline; the module's
# docstring describes the method). Standard cycles only, never the corridor trips. Not a Hydra
# group: read by the tuner alone. The start point is conf/baseline/ of the composed config, the
# initial state (SOC_0, T_cl0, T_cat0) that of conf/conditions/, ambient and heating from below.
cycles:                       # cycle -> weight of its fuel per km in the objective
  udds: 0.55                  # EPA city/highway combination 55/45 (40 CFR 600.210, combined fuel economy)
  hwfet: 0.45
ambients:                     # each ambient weighs equally
  winter: {t_amb_c: -7.0, heating: true}    # EPA 20 F cold test (heater and defroster on)
  mild: {t_amb_c: 24.0, heating: false}     # EPA FTP/HWFET test temperature band (20-30 C)
cold_start:                   # cold starts (T_cl0 = T_cat0 = ambient) of these cycles at each ambient,
  share: 0.43                 # weighted 0.43 cold / 0.57 warm start as the FTP's bags (40 CFR 600.113)
  cycles: [udds]
constraints:
  # SPEC section 6 / the paper: SOC_end within +-1 % of SOC_0 on the corridor trips, which end at
  # speed. A causal controller cannot know when a trip ends, and a final stop returns the car's
  # kinetic energy to the pack: UDDS ends braking from 36 km/h (+1.5 % SOC with this vehicle),
  # HWFET from 95 km/h (+6 %), whatever the controller held before. So on the cycles the +-1 %
  # band binds at the start of the final deceleration to rest (what the controller held while
  # driving; for a trip ending at speed that is its SOC_end) ...
  soc_rel_before_final_stop: 0.01
  # ... and the cycles listed must also meet SAE J1711's charge-balance tolerance at their end:
  # |net battery energy change| <= 1 % of the cycle's fuel energy (SAE J1711 JUN2010). Not
  # HWFET: its final stop alone returns about 1.2 % of its fuel energy.
  nec_fuel_energy_rel: 0.01
  nec_cycles: [udds]
  # ... and the cold-start UDDS at these ambients must end the warm-up mode (issue 19: the baseline
  # reaches its warm-up exit on the -7 C UDDS). A cold start is not held to charge sustaining: its
  # warm-up charge is spent after it, as in the FTP's hot-start bags; its fuel is SOC-corrected.
  warmup_exit_ambients: [winter]
# Coordinate search: each stage is a full grid over its keys with the other keys at the best
# feasible point so far (the start point first). Values span what is physical: warm-up loads on
# the efficient part of the operating line (10-24 kW; conf/vehicle ool_*); coolant exit from just
# above the paper's 50 C to 65 C (the cold-fuel penalty alpha vanishes at 60 C, conf/vehicle); a
# warm-up charge ceiling 2-10 % SOC above SOC_0 (the MPC's window ends at 0.8); catalyst exit
# light-off + 25 or + 75 C.
stages:
  - p_warm_w: [10000.0, 14000.0, 18000.0, 24000.0]
    t_cl_exit_c: [51.0, 52.0, 55.0, 60.0, 65.0]
    soc_warm_rise: [0.02, 0.05, 0.1]
  - k_soc_w: [400000.0, 600000.0, 900000.0]
    p_on_w: [6000.0, 8000.0, 12000.0]
  - p_eng_min_w: [6000.0, 10000.0, 14000.0]
    t_cat_exit_c: [275.0, 325.0]
