"""Rule tolerance_check: results/tables/verdicts.csv (paper bands + regression vs our reference)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.check import run_checks  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
inp = snakemake.input  # noqa: F821
tol = yaml.safe_load(Path(inp.tolerances).read_text())
ref_path = Path(snakemake.params.reference)  # noqa: F821
reference = pd.read_csv(ref_path) if ref_path.is_file() else None
if reference is None:
    log.info("no regression reference at %s: paper bands only", ref_path)
table, failures = run_checks(pd.read_csv(inp.claims), pd.read_csv(inp.summary), reference, tol)
for f in failures:
    log.error("FAIL %s", f)
atomic_write_text(table.to_csv(index=False), snakemake.output.csv)  # noqa: F821
