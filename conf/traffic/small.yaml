# CI / test size: the Plymouth corridor with 35 min of demand (same network and code path; the
# through vehicles still fill every bin, so bins 7 and 8 get egos). Runs in a few seconds.
defaults:
  - plymouth
  - _self_
name: small
demand_duration_s: 2100.0     # 35 min of demand: bins 7 and 8 then have normal vehicles departing after the 10 min fill (ego.min_depart_s)
clearance_s: 600.0            # the run stops earlier, once every through vehicle has arrived
n_eco: 7                      # scaled with the demand (paper: 50 in 4 h)
progress_every_s: 300.0
