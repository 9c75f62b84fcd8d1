"""Rule claims_table: results/tables/claims.csv, every claim with paper value, ours, band, verdict."""
from pathlib import Path

import pandas as pd
import yaml

from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.tables import claims_table
from iptm.run.sweep import SweepSetup

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_claims.py [--help]
    snakemake = mock_snakemake("claims_table")

log = setup_logging(snakemake)
inp = snakemake.input
tol = yaml.safe_load(Path(inp.tolerances).read_text())
claims = claims_table(pd.read_csv(inp.summary), SweepSetup.from_config(snakemake.params.cfg), tol,
                      pd.read_csv(inp.catalyst))
for row in claims.itertuples():
    log.info("%s %s: ours %s [%s]", row.claim, row.verdict, row.ours, row.band)
atomic_write_text(claims.to_csv(index=False), snakemake.output.csv)
