# Adaptive ECMS (src/iptm/control/ecms.py): the literature's non-predictive reference.
s0: null            # equivalence factor; null = 1 / (eta_eng,best * eta_path) (Onori, Serrao and
                    # Rizzoni 2016, ch. 6: the physical starting value; 2.87 for the Prius config)
# SOC feedback gains: the least SOC-corrected fuel on UDDS + HWFET at -7 C heated and 24 C among
# the points charge sustaining by the baseline tuner's band (conf/tune_baseline.yaml: 0.3 % before
# the final stop, J1711 on UDDS), with the heat price and mid-point pricing below:
# `python -m iptm.control.tune_ecms --grid kp=3,10,30 ki_per_s=0.01,0.03,0.1`, then
# `--grid kp=5,20 ki_per_s=0.03` and `--grid kp=10 ki_per_s=0.02,0.05` around it; 1279.23 g, SOC
# +0.01 / -0.27 / +0.03 / -0.23 % (udds, hwfet at -6.7 C; at 24 C). Feasible besides: kp 10 ki 0.03
# (1279.30 g), kp 30 ki 0.1 (1282.83 g); the others miss the band on HWFET (its SOC where the final
# deceleration begins swings -0.65 .. +2.4 % with the gains). Standard cycles only, never the
# corridor trips.
kp: 10.0            # SOC feedback, per unit SOC error
ki_per_s: 0.05      # integral feedback, per unit SOC error and second
s_min: 1.0          # bounds of the equivalence factor (anti-windup); ours, wide around s0
s_max: 6.0
p_eng_step_w: 500.0 # candidate engine-power spacing from idle (as the DP's control grid)
end_approach_m: 500.0   # terminal approach over the trip's last 500 m (the destination is known;
                        # about 40 s at the corridor's speeds)
kp_end: null            # gain at the destination; null: (s_max - s0) / (soc_end_rel_tol x SOC_0),
                        # s at its bound at an SOC error of the window (1740 per unit SOC here)
t_cl_need_c: 8.0        # coolant heat has value within 8 C above the floor (constraints.t_cl_min_c)
t_cat_need_c: 50.0      # catalyst heat within 50 C above light-off (constraints.t_cat_min_c)
heat_value_scale: 1.0   # x the heat price below (1: the price itself, not tuned). At that price the
                        # term is worth little: `tune_ecms --grid heat_value_scale=0,1` gives 1278.94
                        # against 1279.23 g on the cycles; the MPC's floors (limits) hold the heat
heat_price: engine      # what a degree of coolant or catalyst is worth while it is needed: idle = the
                        # fuel an idling engine burns per degree (the plant's own step); engine = the
                        # equivalent fuel (fuel + s0 x pack energy) of the cheapest forced engine
                        # operation at rest per degree it adds (ecms.engine_heat_cost_g_per_c; at
                        # -7 C 0.11 g/C coolant, 0.0048 g/C catalyst, against idle's 2.31 and 0.032).
                        # Chosen on the standard cycles: `tune_ecms ecms.heat_price=idle` over the
                        # same first grid finds kp 30 ki 0.1 at 1284.52 g its only feasible point
                        # (it runs the engine for heat and over-charges on the winter UDDS, up to
                        # +11.7 % SOC), 5.3 g above the engine price's best
price_at_midpoint: true # price each candidate's SOC change at s of the mid-point of the step's SOC
                        # change (the feedback law integrated over the step); false: s of the SOC
                        # at the step's start (bang-bang with the terminal approach's stiff gain)
limits:                 # the MPC's soft state limits: its back-off and its exact penalties
  soc: ${mpc.backoff.soc}
  t_cl_c: ${mpc.backoff.t_cl_c}
  t_cat_c: ${mpc.backoff.t_cat_c}
  soc_g: ${mpc.penalties.soc_g}
  t_cl_g_per_c: ${mpc.penalties.t_cl_g_per_c}
  t_cat_g_per_c: ${mpc.penalties.t_cat_g_per_c}
