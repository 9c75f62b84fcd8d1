# What `snakemake all` builds: the paper's experiments (SPEC section 8).
name: paper
bins: [7, 8]              # the paper's ego vehicles
runs:
  - {cases: [A, B, C, II, III, IV], h_r: [5]}   # Scenarios I and II at H_r = 5 s
  - {cases: [III, IV], h_r: [20]}               # H_r sweep (paper: 5 vs 20 s)
# `controllers: [<entry>]` (not set here) would run entries of the controller catalogue
# (conf/controller/, the config's `controllers`) in every case as well: docs/controller_plugin.md
