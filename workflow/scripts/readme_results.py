"""Rule readme_results: RES/README_results.md, the README's result blocks from this run's tables."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.report import readme  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
tol = yaml.safe_load(Path(inp.tolerances).read_text())
blocks = {"reproduction_status": readme.reproduction_status(pd.read_csv(inp.claims), tol),
          "optimum_gap": readme.optimum_gap(pd.read_csv(inp.gap)),
          "optimum_convergence": readme.optimum_convergence(pd.read_csv(inp.convergence)),
          "plant_calibration": readme.plant_calibration(pd.read_csv(inp.calibration))}
if inp.stats:
    blocks["stats_savings"] = readme.stats_savings(pd.read_csv(inp.stats[0]))
if inp.conditions:
    blocks["conditions_savings"] = readme.conditions_savings(pd.read_csv(inp.conditions[0]))
atomic_write_text(readme.render(blocks, src=str(out.md)), out.md)
log.info("README blocks: %s", ", ".join(blocks))
