"""Rule eco_ego: the ego counterfactual (same seed and departure, the ego driving eco)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.eco.stage import ego  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ego(sm.params.traffic, sm.params.eco, sm.input.network, sm.input.signals, sm.input.ego,
    sm.output.trip, sm.output.plans, sm.output.summary, sumo_log=sm.log.sumo)
