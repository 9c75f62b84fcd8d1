"""Rule tolerance_check: results/tables/verdicts.csv (paper bands + regression vs our reference)."""
from pathlib import Path

import pandas as pd
import yaml

from iptm.io import atomic_write_text
from iptm.report.check import run_checks
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.readme import readme_checks

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_check.py [--help]
    snakemake = mock_snakemake("tolerance_check")

log = setup_logging(snakemake)
inp = snakemake.input
tol = yaml.safe_load(Path(inp.tolerances).read_text())
refs = list(inp.reference)  # an input when tests/reference/ has one for this traffic and sweep
reference = pd.read_csv(refs[0]) if refs else None
if reference is None:
    log.info("no regression reference for this traffic config and sweep: paper bands only")
table, failures = run_checks(pd.read_csv(inp.claims), pd.read_csv(inp.summary), reference, tol)
if inp.readme:  # the default config: README.md's generated blocks show this run's results
    readme, generated = (Path(f).read_text() for f in inp.readme)
    rows = readme_checks(readme, generated, tol)
    table = pd.concat([table, rows], ignore_index=True)
    failures += [f"readme {r.item}: {r.ours}" for r in rows.itertuples() if r.verdict == "FAIL"]
for f in failures:
    log.error("FAIL %s", f)
atomic_write_text(table.to_csv(index=False), snakemake.output.csv)
