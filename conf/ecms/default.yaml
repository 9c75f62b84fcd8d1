# Adaptive ECMS (src/iptm/control/ecms.py): the literature's non-predictive reference.
s0: null            # equivalence factor; null = 1 / (eta_eng,best * eta_path) (Onori, Serrao and
                    # Rizzoni 2016, ch. 6: the physical starting value; 2.87 for the Prius config)
# SOC feedback gains: TUNING PENDING (python -m iptm.control.tune_ecms, standard cycles only)
kp: 10.0            # SOC feedback, per unit SOC error
ki_per_s: 0.1       # integral feedback, per unit SOC error and second
s_min: 1.0          # bounds of the equivalence factor (anti-windup); ours, wide around s0
s_max: 6.0
p_eng_step_w: 500.0 # candidate engine-power spacing from idle (as the DP's control grid)
end_approach_m: 500.0   # terminal approach over the trip's last 500 m (the destination is known)
kp_end: 100.0           # proportional gain at the destination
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
