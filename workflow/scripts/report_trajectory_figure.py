"""Rule trajectory_figure: one bin and scenario, its cases overlaid."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import read_parquet  # noqa: E402
from iptm.report.states import plot_states  # noqa: E402
from iptm.report.style import save  # noqa: E402

setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
runs = {label: read_parquet(f) for label, f in zip(p.labels, snakemake.input.runs)}  # noqa: F821
save(plot_states(runs, p.constraints, p.title), snakemake.output.png, snakemake.output.pdf)  # noqa: F821
