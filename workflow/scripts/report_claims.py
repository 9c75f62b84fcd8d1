"""Rule claims_table: results/tables/claims.csv, every claim with paper value, ours, band, verdict."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.tables import claims_table  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
inp = snakemake.input  # noqa: F821
tol = yaml.safe_load(Path(inp.tolerances).read_text())
claims = claims_table(pd.read_csv(inp.summary), snakemake.params.cfg, tol, pd.read_csv(inp.catalyst))  # noqa: F821
for row in claims.itertuples():
    log.info("%s %s: ours %s [%s]", row.claim, row.verdict, row.ours, row.band)
atomic_write_text(claims.to_csv(index=False), snakemake.output.csv)  # noqa: F821
