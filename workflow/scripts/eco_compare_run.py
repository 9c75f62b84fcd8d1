"""Rule eco_compare_run: one corridor run (normal / glosa / eco) of the eco-driving comparison."""
from iptm.eco.stage import EcoSetup, compare_run
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_compare_run.py [--help]
    snakemake = mock_snakemake("eco_compare_run", mode="normal")

sm = snakemake
setup_logging(sm)
compare_run(EcoSetup.from_config(sm.params), sm.wildcards.mode, sm.input.network, sm.input.signals,
            sm.output.trajectories, sm.output.summary, sm.output.queue_est, sm.output.queue_xml,
            sumo_log=sm.log.sumo, out_observations=sm.output.observations)
