"""Rule traffic_network: build the SUMO corridor, its signal programs and the demand."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.traffic.stage import build  # noqa: E402

setup_logging(snakemake)  # noqa: F821
build(validate_group("traffic", snakemake.params.traffic), snakemake.output.network, snakemake.output.signals)  # noqa: F821
