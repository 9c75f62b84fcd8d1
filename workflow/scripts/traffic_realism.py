"""Rule traffic_realism: the corridor's realism report."""
from iptm.config import validate_group
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.traffic.stage import realism

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_realism.py [--help]
    snakemake = mock_snakemake("traffic_realism")

sm = snakemake
setup_logging(sm)
o = sm.output
stops = validate_group("eco", sm.params.eco).metrics
realism(validate_group("traffic", sm.params.traffic), sm.input.trajectories, sm.input.summary,
        sm.input.signals, sm.input.arrivals, sm.input.network, sm.input.queue_xml, o.lane_groups,
        o.ego_signals, o.bins, o.remark3, o.json, o.png, o.pdf,
        stop_speed_mps=stops.stop_speed_mps, stop_release_mps=stops.stop_release_mps)
