# Dynamic-programming optimum of a whole known trip (SPEC 10.1). Method: src/iptm/optimum/dp.py.
# Grid spacings and interpolation are ours, from the convergence study on the paper's bin 8 eco trip,
# the worst (benchmarks/dp_optimum.py; optimum fuel of the policy on the plant, one axis at a time
# from this file's grid with linear interpolation: 75.09 g): T_cl 1 / 0.5 / 0.25 C uniform to 62 C
# 74.10 / 74.00 / 73.98 g (linear interpolation smears the value of a state that moves tenths of a
# degree per step: first order in the spacing); the same grid with monotone-cubic (pchip) T_cl
# 73.97 g, pchip at 1 C 73.96 g; then SOC 0.0005 73.97 g, T_cat 4 C and controls 250 W < 0.02 %.
# The pipeline re-checks every trip at every spacing / check_refine (tables/optimum_convergence.csv).
soc_step: 0.001          # SOC grid spacing, uniform from constraints.soc_min to soc_max
soc_band: 0.1            # documented reduction: the SOC grid covers SOC_0 +- 0.1 only (within the
                         # 0.4-0.8 box). Evidence: on the paper trips the DP's SOC stays within
                         # 0.587-0.621 (bin 8 normal, full box); the gap table reports each DP
                         # run's distance to the band edges (a band that binds would show there).
                         # null: the whole constraint box
t_cl: {step: 2.0, growth: 1.15, max: 100.0, uniform_to: null}  # C, from min(t_cl_min, T_cl0), coarser where
                                                # alpha is flat (> 60 C); kinks are grid nodes
t_cat: {step: 8.0, growth: 1.12, max: 1000.0, uniform_to: null}  # C, from min(t_cat_min, T_cat0); fine at the
                                                # 250 C floor, coarse where it cannot bind
p_eng_step_w: 500.0      # engine-power spacing of the control grid when on (from idle)
p_eng_growth: 1.03       # spacing growth with power (the OOL's fuel is near linear above 15 kW)
interpolation: {soc: linear, t_cl: pchip, t_cat: linear}   # per axis: linear | pchip
                         # (pchip: monotone cubic, one temperature axis; see the header)
check_refine: 1.5        # optimum_convergence: the DP again at every spacing / 1.5 (controls too)
refine: 1.0              # divides every spacing above (benchmarks/dp_optimum.py sweeps it)
dtype: float32           # value functions (fuel totals ~300 g: float32 resolves 1e-4 g)
penalties:               # the MPC's exact penalties (same soft constraints as the MPC)
  soc_g: ${mpc.penalties.soc_g}
  t_cl_g_per_c: ${mpc.penalties.t_cl_g_per_c}
  t_cat_g_per_c: ${mpc.penalties.t_cat_g_per_c}
  soc_end_g: ${mpc.penalties.soc_end_g}
