"""The run floor: what a run is and how it runs, above the controllers and the plant.

- :mod:`iptm.run.spec`: a run's identity, :class:`RunSpec`, its id string
  (``bin7-eco-mpc-estimated-hr5``) and :func:`parse_run_id`, the one parser of that id;
- :mod:`iptm.run.config`: :func:`run_config`, the config of a run (the groups its controller reads,
  with what the id sets written into them once), used by the rules' params and by Python callers;
- :mod:`iptm.run.execute`: :func:`execute_run`, one closed-loop run on the plant.

This package imports nothing itself, so that a rule reading run ids (the tables) does not depend on
the controllers' code.
"""
