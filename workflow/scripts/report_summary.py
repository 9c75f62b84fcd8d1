"""Rule summary_table: results/tables/summary.csv, one row per run."""
from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.tables import summary_table

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_summary.py [--help]
    snakemake = mock_snakemake("summary_table")

setup_logging(snakemake)
df = summary_table(snakemake.input.summaries)
atomic_write_text(df.to_csv(index=False, float_format="%.6g"), snakemake.output.csv)
