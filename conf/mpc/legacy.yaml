# The paper's MPC formulation, for comparison: `mpc=legacy` (receding dt2_s = 10 s long stages, the
# on/off indicator in every stage, interpreted SX NLP, no departure solve). benchmarks/mpc_solve.py
# runs it beside conf/mpc/default.yaml in the same process ("old" vs "new"); what the default
# changes and why: docs/notes/mpc_long_horizon.md.
defaults:
  - default
  - _self_
long_grid: {kind: uniform, anchor: now, far_after_s: null}   # dt2_s = 10 s stages to the trip end
long_stage_model: indicator       # the long stages' engine as in the short ones
compile: {mode: "off", interpreted: expanded}   # interpreted, SX-expanded NLP
departure_solve: false            # the first, cold solve is step 0's
capacities: trip
warm_bound_push: null             # FATROP's own bound push on every solve
