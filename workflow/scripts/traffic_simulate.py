"""Rule traffic_simulate: run the corridor in libsumo (no hook: eco vehicles drive normally)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.traffic.stage import simulate  # noqa: E402

setup_logging(snakemake)  # noqa: F821
simulate(snakemake.params.traffic, snakemake.input.network, snakemake.input.signals,  # noqa: F821
         snakemake.output.trajectories, snakemake.output.summary,  # noqa: F821
         sumo_log=snakemake.log.sumo)  # noqa: F821
