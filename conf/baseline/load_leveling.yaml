# Rule-based baseline (SPEC section 6): load levelling + warm-up mode (src/iptm/control/rule_based.py).
# The paper gives only the thermal rule that starts the warm-up mode; the other values are ours.
# The values of the keys tuned by `python -m iptm.control.tune_baseline --write` (settings in
# conf/tune_baseline.yaml) are written by it; the block at the end records how and what it found.
p_on_w: 6000.0        # engine on above this request (bus demand + SOC feedback)
p_off_w: 6000.0        # engine off below this request (hysteresis)
soc_on_rel: 0.003      # engine on below SOC_0 (1 - this): the paper config's terminal SOC band (+-0.3 %
                       # of SOC_0), held while driving since the controller cannot know the trip end
soc_off_rel: 0.0       # ... and may turn off only at or above SOC_0 (1 - this)
k_soc_w: 1200000.0      # SOC feedback: W of extra engine request per unit SOC below SOC_0
p_eng_min_w: 10000.0    # engine power floor in load levelling (keeps it off the low-load end of the OOL)
t_cl_on_c: 50.0        # paper: engine forced on if T_cl <= 50 C (from experimental data): starts warm-up
t_cat_on_c: 250.0      # paper: ... or T_cat <= 250 C (Shahbakhti et al. 2015): starts warm-up
t_cl_exit_c: 51.0      # warm-up ends once T_cl >= this ...
t_cat_exit_c: 275.0    # ... and T_cat >= this (hysteresis above the paper's thresholds)
t_cl_cold_start_c: 40.0  # a warm-up that begins below this coolant temperature is a cold start (Gen-3
                       # warm-up stage S1a starts "when the start coolant temperature is below 40C",
                       # PriusChat "Gen3 warming up stages")
p_cat_heat_w: 0.0     # engine load while heating the catalyst (T_cat < t_cat_on_c): zero-load idle, the
                      # ignition retarded (Gen-3 warm-up stage S1a: "the engine does not have enough
                      # power to drive Prius or charge battery", PriusChat "Gen3 warming up stages")
p_warm_w: 18000.0     # warm-up engine load on the OOL once the catalyst is lit
soc_warm_rise: 0.1    # after a cold start the warm-up load charges the pack up to SOC_0 + this (a
                       # production hybrid charges within its window while warming up)
soc_warm_band: 0.001   # ... the charge fading out over this band below that ceiling (the load is
                       # continuous in SOC: no chatter); a warm-up on a warm engine charges only up
                       # to SOC_0 + this, inside the paper config's +-0.3 % terminal SOC band
# --- tuning result (written by iptm.control.tune_baseline) ---
# command: python -m iptm.control.tune_baseline --write
# date: 2026-12-17 07:17 UTC
# objective: SOC-corrected fuel per km, EPA 55/45 UDDS/HWFET, UDDS 0.43 cold start / 0.57 warm,
#   mean of the ambients, subject to charge sustaining and the 20 F production warm-up
#   (conf/tune_baseline.yaml); coordinate grid search, 55 points
# result: 24.753 g/km, feasible: True; values above: k_soc_w=1.2e+06 p_on_w=6000 p_warm_w=18000 t_cl_exit_c=51 soc_warm_rise=0.1 p_eng_min_w=10000 t_cat_exit_c=275
#
# | cycle | ambient | fuel g | SOC-corrected g | g/km | SOC/SOC_0 - 1 before final stop | SOC_end/SOC_0 - 1 | J1711 NEC / fuel energy | engine on | warm-up share | constraints met |
# |---|---|---|---|---|---|---|---|---|---|
# | udds | winter | 314.0 | 310.3 | 25.88 | +0.12 % | +1.68 % | +0.38 % | 0.58 | 0.42 | yes |
# | hwfet | winter | 406.2 | 390.0 | 23.63 | +0.00 % | +7.84 % | +1.37 % | 0.73 | 0.01 | yes |
# | udds | winter-cold | 419.3 | 415.5 | 34.65 | +0.13 % | +1.66 % | +0.28 % | 0.92 | 0.90 | yes |
# | udds | mild | 252.5 | 249.6 | 20.82 | -0.11 % | +1.40 % | +0.39 % | 0.26 | 0.01 | yes |
# | hwfet | mild | 398.0 | 381.3 | 23.10 | -0.00 % | +8.10 % | +1.44 % | 0.72 | 0.01 | yes |
# | udds | mild-cold | 289.0 | 286.1 | 23.86 | -0.11 % | +1.40 % | +0.34 % | 0.30 | 0.09 | yes |
# --- end of tuning result ---
