"""Rule eco_ego: the ego counterfactual (same seed and departure, the ego driving eco)."""
from iptm.eco.stage import EcoSetup, ego
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_ego.py [--help]
    snakemake = mock_snakemake("eco_ego", trip="bin7")

sm = snakemake
setup_logging(sm)
ego(EcoSetup.from_config(sm.params), sm.input.network, sm.input.signals, sm.input.ego,
    sm.output.trip, sm.output.plans, sm.output.summary, sumo_log=sm.log.sumo)
