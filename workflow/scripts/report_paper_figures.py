"""Rule paper_figures: fuel summary, engine-on ratio and H_r comparison figures."""
from pathlib import Path

import pandas as pd

from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.tables import raw_fuel_soc_tol
from iptm.report import paper_figures as pf
from iptm.report.style import save
from iptm.run.sweep import SweepSetup

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_paper_figures.py [--help]
    snakemake = mock_snakemake("paper_figures")

setup_logging(snakemake)
p = snakemake.params
summary = pd.read_csv(snakemake.input.summary)
out = Path(p.outdir)
bins = [b if t == f"bin{b}" else t for b, t in zip(p.bins, p.trips)]  # the bins' (representative) egos
h_r = min(p.horizons)  # per-case figures at the sweep's shortest horizon (paper: 5 s)
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)  # the claims' fuel basis
sweep = SweepSetup.from_config(p.cfg)   # the config's typed groups, once
for name, fig in (("fuel_summary", pf.fuel_bars(summary, sweep, bins, h_r, soc_tol)),
                  ("engine_on_ratio", pf.engine_on_bars(summary, sweep, bins, h_r)),
                  ("horizon_comparison", pf.horizon_bars(summary, sweep, bins, p.horizons, soc_tol))):
    save(fig, out / f"{name}.png", out / f"{name}.pdf")
