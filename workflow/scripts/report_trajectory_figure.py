"""Rule trajectory_figure: one bin and scenario, its cases overlaid."""
from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.states import plot_states
from iptm.report.style import save

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_trajectory_figure.py [--help]
    snakemake = mock_snakemake("trajectory_figure", b="7", scen="I")

setup_logging(snakemake)
p = snakemake.params
runs = {label: read_parquet(f) for label, f in zip(p.labels, snakemake.input.runs)}
save(plot_states(runs, p.constraints, p.title), snakemake.output.png, snakemake.output.pdf)
