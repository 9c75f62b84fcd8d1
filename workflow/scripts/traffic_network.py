"""Rule traffic_network: build the SUMO corridor, its signal programs and the demand."""
from iptm.config import validate_group
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.traffic.stage import build

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_network.py [--help]
    snakemake = mock_snakemake("traffic_network")

setup_logging(snakemake)
build(validate_group("traffic", snakemake.params.traffic), snakemake.output.network, snakemake.output.signals)
