# State constraints of the MPC (paper Eq. 7-12) and the limits results are checked against.
soc_min: 0.4
soc_max: 0.8
t_cl_min_c: 40.0
t_cl_max_c: 90.0
t_cat_min_c: 250.0        # enforced when T_cat starts at or above light-off
soc_end_rel_tol: 0.003    # the terminal window every controller of a comparison meets:
                          # |SOC_end / SOC_init - 1| <= this. The paper's rule is SOC_end = SOC_init
                          # (Eq. 12, relaxed to +-1 %); ours is tighter because a +-1 % window is worth
                          # +-2.2 g of fuel on a corridor trip (0.006 SOC x 5.1 MJ of pack energy at the
                          # trip's engine and path efficiencies), as much as the gaps the comparison
                          # measures. The DP and the MPC hold it as their terminal constraint (the MPC
                          # aims inside it by mpc.backoff.soc_end_rel), the A-ECMS with its terminal
                          # approach (conf/ecms), the rule-based baseline with its SOC feedback.
# Tolerances when the plant's violations are judged (SPEC section 11, R11)
margin_t_c: 0.5
margin_soc: 0.005
