"""Rule readme_results: RES/README_results.md, the README's result blocks from this run's tables."""
from pathlib import Path

import pandas as pd
import yaml

from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report import readme

if "snakemake" not in globals():  # run on its own: python workflow/scripts/readme_results.py [--help]
    snakemake = mock_snakemake("readme_results")

log = setup_logging(snakemake)
inp, out = snakemake.input, snakemake.output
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
