# Adaptive ECMS (src/iptm/control/ecms.py): the literature's non-predictive reference.
s0: null            # equivalence factor; null = 1 / (eta_eng,best * eta_path) (Onori, Serrao and
                    # Rizzoni 2016, ch. 6: the physical starting value; 2.87 for the Prius config)
# SOC feedback gains: the least SOC-corrected fuel on UDDS + HWFET at -7 C heated and 24 C among
# the points charge sustaining by the baseline tuner's band (1 % before the final stop, J1711 on
# UDDS): `python -m iptm.control.tune_ecms --grid kp=10,30,100 ki_per_s=0,0.01,0.03,0.1`, then
# `--grid kp=3,10 ki_per_s=0.1,0.3` around its edge; 1282.95 g, SOC -0.09 / -0.40 / +0.20 / -0.26 %
# (kp 3: 1283.88 g, ki 0.3: 1284.78 g; ki 0.03, or kp 3 with ki 0.3: out of the band). Standard
# cycles only, never the corridor trips.
kp: 10.0            # SOC feedback, per unit SOC error
ki_per_s: 0.1       # integral feedback, per unit SOC error and second
s_min: 1.0          # bounds of the equivalence factor (anti-windup); ours, wide around s0
s_max: 6.0
p_eng_step_w: 500.0 # candidate engine-power spacing from idle (as the DP's control grid)
end_approach_m: 500.0   # terminal approach over the trip's last 500 m (the destination is known;
                        # about 40 s at the corridor's speeds)
kp_end: null            # gain at the destination; null: (s_max - s0) / (soc_end_rel_tol x SOC_0),
                        # s at its bound at an SOC error of the window (1740 per unit SOC here)
t_cl_need_c: 8.0        # coolant heat has value within 8 C above the floor (constraints.t_cl_min_c)
t_cat_need_c: 50.0      # catalyst heat within 50 C above light-off (constraints.t_cat_min_c)
heat_value_scale: 1.0   # x the fuel an idling engine burns per degree (the plant's own step)
limits:                 # the MPC's soft state limits: its back-off and its exact penalties
  soc: ${mpc.backoff.soc}
  t_cl_c: ${mpc.backoff.t_cl_c}
  t_cat_c: ${mpc.backoff.t_cat_c}
  soc_g: ${mpc.penalties.soc_g}
  t_cl_g_per_c: ${mpc.penalties.t_cl_g_per_c}
  t_cat_g_per_c: ${mpc.penalties.t_cat_g_per_c}
