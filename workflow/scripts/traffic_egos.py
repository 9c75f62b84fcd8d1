"""Rule traffic_egos: the egos of each configured bin, their normal trips and forecasts, the ego table."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.traffic.stage import egos  # noqa: E402

setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
stops = validate_group("eco", p.eco).metrics
egos(validate_group("ego", p.ego), validate_group("forecast", p.forecast), validate_group("traffic", p.traffic),
     snakemake.input.trajectories, snakemake.input.summary, snakemake.input.arrivals,  # noqa: F821
     p.ego_root, validate_group("vehicle", p.vehicle), snakemake.output.table,  # noqa: F821
     stop_speed_mps=stops.stop_speed_mps, stop_release_mps=stops.stop_release_mps)
