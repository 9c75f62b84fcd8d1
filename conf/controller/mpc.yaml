# The multi-horizon economic MPC (paper section 4, SPEC section 6; iptm.control.mpc, wrapped by iptm.control.mpc_plugin): its
# settings are the mpc group (conf/mpc/); the run id's H_r is written into mpc.h_r.
class: iptm.control.mpc_plugin:MPCPlugin
preview: true
preview_dt2_s: null   # the MPC's long grid sets the preview's long stage (mpc.long_grid)
groups: [vehicle, constraints, plant, baseline, conditions, mpc]
params: {}
