"""Rule traffic_realism: the corridor's realism report (issue 11)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.traffic.stage import realism  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
o = sm.output
stops = validate_group("eco", sm.params.eco).metrics
realism(validate_group("traffic", sm.params.traffic), sm.input.trajectories, sm.input.summary,
        sm.input.signals, sm.input.arrivals, sm.input.network, sm.input.queue_xml, o.lane_groups,
        o.ego_signals, o.bins, o.remark3, o.json, o.png, o.pdf,
        stop_speed_mps=stops.stop_speed_mps, stop_release_mps=stops.stop_release_mps)
