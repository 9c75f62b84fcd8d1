# Beyond the paper (SPEC 10.2): statistics over every bin. Five egos per bin at the 10/30/50/70/90 %
# quantiles of the bin's traction energy (ours: spread evenly over the bin, the extremes left out so
# that the picked trips are not its two outliers), the paper's cases at H_r = 5 and 20 s (the two
# horizons of the paper's H_r study). 10 bins x 5 egos x (2 rule + 8 MPC) = 500 runs; egos and
# eco counterfactuals: 50. Results: tables/stats_savings.csv, figures/stats_savings.{png,pdf}.
name: bins_all
bins: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
ego_energy_quantiles: [0.1, 0.3, 0.5, 0.7, 0.9]
# DP optimum and A-ECMS (the gap to the optimum, optimum_gap.csv) on each bin's representative ego
# (q50) only: 20 DP + 20 A-ECMS runs instead of 100 + 100 (a DP costs about an MPC run of CPU); the
# savings statistics read the closed-loop runs only. `sweep.optimum=all` for every ego.
optimum: representative
# The DP's grid-convergence check (the DP again on the refined grid, optimum_refine, 73 s CPU per
# trip) on the paper's bins only: 4 refined DPs instead of 20. Ours, a full run of this sweep (all 20
# optimum trips checked): the default grid within -0.081 .. +0.063 % of its refinement on every trip
# (tables/optimum_convergence.csv), for 1,457 s CPU, 13 % of the sweep's. Bins 1-6, 9, 10 then
# have no stated grid error in optimum_gap.csv (NaN). `sweep.convergence_bins=null` checks every trip.
convergence_bins: [7, 8]
runs:
  - {cases: [A, B, C, II, III, IV], h_r: [5, 20]}
