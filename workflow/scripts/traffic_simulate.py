"""Rule traffic_simulate: the corridor's base run, eco-tagged vehicles driving their plans."""
from iptm.eco.stage import EcoSetup, compare_run
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_simulate.py [--help]
    snakemake = mock_snakemake("traffic_simulate")

sm = snakemake
setup_logging(sm)
compare_run(EcoSetup.from_config(sm.params), "eco", sm.input.network, sm.input.signals,
            sm.output.trajectories, sm.output.summary, sm.output.queue_est, sm.output.queue_xml,
            sumo_log=sm.log.sumo, out_observations=sm.output.observations,
            out_leader=sm.output.leader)
