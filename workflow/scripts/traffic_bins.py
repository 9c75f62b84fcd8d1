"""Rule traffic_bins: arrival-phase bins and the bin speed profiles."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.traffic.stage import binning  # noqa: E402

setup_logging(snakemake)  # noqa: F821
binning(validate_group("forecast", snakemake.params.forecast), snakemake.input.trajectories, snakemake.input.summary,  # noqa: F821
        snakemake.input.signals, snakemake.output.arrivals, snakemake.output.profiles,  # noqa: F821
        snakemake.output.stops)  # noqa: F821
