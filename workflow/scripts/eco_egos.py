"""Rule eco_egos: every ego's counterfactual (same seed and departure, the ego driving eco), all
forked from one run of the corridor."""
from iptm.eco.stage import EcoSetup, egos
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_egos.py [--help]
    snakemake = mock_snakemake("eco_egos")

sm = snakemake
setup_logging(sm)
egos(EcoSetup.from_config(sm.params), sm.input.network, sm.input.signals, sm.input.ego,
     sm.output.trip, sm.output.plans, sm.output.summary, sm.output.carrier, sumo_log=sm.log.sumo)
