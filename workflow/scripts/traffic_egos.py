"""Rule traffic_egos: the egos of each configured bin, their normal trips and forecasts, the ego table."""
from iptm.config import validate_group
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.traffic.stage import egos

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_egos.py [--help]
    snakemake = mock_snakemake("traffic_egos")

setup_logging(snakemake)
p = snakemake.params
stops = validate_group("eco", p.eco).metrics
egos(validate_group("ego", p.ego), validate_group("forecast", p.forecast), validate_group("traffic", p.traffic),
     snakemake.input.trajectories, snakemake.input.summary, snakemake.input.arrivals,
     p.ego_root, validate_group("vehicle", p.vehicle), snakemake.output.table,
     stop_speed_mps=stops.stop_speed_mps, stop_release_mps=stops.stop_release_mps)
