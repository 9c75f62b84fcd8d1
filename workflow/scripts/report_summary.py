"""Rule summary_table: results/tables/summary.csv, one row per run."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.tables import summary_table  # noqa: E402

setup_logging(snakemake)  # noqa: F821
df = summary_table(snakemake.input.summaries)  # noqa: F821
atomic_write_text(df.to_csv(index=False, float_format="%.6g"), snakemake.output.csv)  # noqa: F821
