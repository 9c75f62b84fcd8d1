"""Rule cycle_figure: speed, SOC, T_cl, T_cat of the baseline cycle run."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import read_parquet  # noqa: E402
from iptm.report.states import plot_states  # noqa: E402
from iptm.report.style import save  # noqa: E402

setup_logging(snakemake)  # noqa: F821
traj = read_parquet(snakemake.input.trajectory)  # noqa: F821
fig = plot_states({"rule-based baseline": traj}, snakemake.params.constraints, snakemake.params.title)  # noqa: F821
save(fig, snakemake.output.png, snakemake.output.pdf)  # noqa: F821
