"""Rule traffic_simulate: the corridor's base run, eco-tagged vehicles driving their plans."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.eco.stage import compare_run  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
compare_run(sm.params.traffic, sm.params.eco, "eco", sm.input.network, sm.input.signals,
            sm.output.trajectories, sm.output.summary, sm.output.queue_est, sm.output.queue_xml,
            sumo_log=sm.log.sumo, out_observations=sm.output.observations,
            out_leader=sm.output.leader)
