# Root of the config tree: the defaults list composes one config from the groups below.
# Override any value from the command line (Hydra syntax), e.g. vehicle.mass_kg=1600 or
# conditions=cold_start. Every group is validated against its schema (src/iptm/config/schema.py).
defaults:
  - vehicle: prius_2016
  - conditions: paper_winter
  - constraints: paper
  - plant: default
  - baseline: load_leveling
  - cycle: udds
  - calibration: default
  - case: paper
  - sweep: paper
  - eco: default
  - catalyst_id: default
  - traffic: plymouth
  - ego: paper
  - forecast: paper
  - mpc: default
  - report: paper
  - dp: default
  - ecms: default
  - stats: default
  # the controller catalogue (conf/controller/): the project's controllers; add yours in
  # `controllers` (e.g. from a --configfile) and list it in sweep.controllers
  - controller@controllers.rule: rule
  - controller@controllers.mpc: mpc
  - controller@controllers.ecms: ecms
  - _self_

seed: 0   # master seed; every random stream derives from it
