"""Rule traffic_egos: the egos of each configured bin, their normal trips and forecasts, the ego table."""
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.traffic.stage import egos

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_egos.py [--help]
    snakemake = mock_snakemake("traffic_egos")

setup_logging(snakemake)
p = snakemake.params
egos(p.ego, p.forecast, p.traffic, snakemake.input.trajectories, snakemake.input.summary,
     snakemake.input.arrivals, p.ego_root, p.vehicle, p.eco, snakemake.output.table)
