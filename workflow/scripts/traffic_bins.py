"""Rule traffic_bins: arrival-phase bins and the bin speed profiles."""
from iptm.config import validate_group
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.traffic.stage import binning

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_bins.py [--help]
    snakemake = mock_snakemake("traffic_bins")

setup_logging(snakemake)
binning(validate_group("forecast", snakemake.params.forecast), snakemake.input.trajectories, snakemake.input.summary,
        snakemake.input.signals, snakemake.output.arrivals, snakemake.output.profiles,
        snakemake.output.stops)
