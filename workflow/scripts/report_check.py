"""Rule tolerance_check: results/tables/verdicts.csv (paper bands + regression vs our reference)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.check import run_checks  # noqa: E402
from iptm.report.readme import readme_checks  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
inp = snakemake.input  # noqa: F821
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
atomic_write_text(table.to_csv(index=False), snakemake.output.csv)  # noqa: F821
