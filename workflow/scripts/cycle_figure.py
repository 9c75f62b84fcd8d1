"""Rule cycle_figure: speed, SOC, T_cl, T_cat of the baseline cycle run."""
from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.states import plot_states
from iptm.report.style import save

if "snakemake" not in globals():  # run on its own: python workflow/scripts/cycle_figure.py [--help]
    snakemake = mock_snakemake("cycle_figure")

setup_logging(snakemake)
traj = read_parquet(snakemake.input.trajectory)
fig = plot_states({"rule-based baseline": traj}, snakemake.params.constraints, snakemake.params.title)
save(fig, snakemake.output.png, snakemake.output.pdf)
