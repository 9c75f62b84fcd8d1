"""Rule stats_savings: per-ego savings, their mean and CI per bin and overall, and the figure."""
import pandas as pd

from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.pipeline.stats import StatsSetup, savings_stats, trip_savings
from iptm.report.tables import raw_fuel_soc_tol
from iptm.report.stats_figures import savings_ci_figure
from iptm.report.style import save

if "snakemake" not in globals():  # run on its own: python workflow/scripts/stats_savings.py [--help]
    snakemake = mock_snakemake("stats_savings")

log = setup_logging(snakemake)
st_cfg = StatsSetup.from_config(snakemake.params.cfg)   # the config's typed groups, once
out = snakemake.output
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)
trips = trip_savings(pd.read_csv(snakemake.input.summary), st_cfg, soc_tol)
st = savings_stats(trips, st_cfg.stats)
for r in st[st.scope == "all"].itertuples():
    log.info("%s H_r=%d: mean %.2f %% [%.2f, %.2f] over %d trips (paper %s)", r.saving, r.h_r, r.mean_pct,
             r.ci_lo_pct, r.ci_hi_pct, r.n, r.paper_pct)
atomic_write_text(trips.to_csv(index=False, float_format="%.4f"), out.trips)
atomic_write_text(st.to_csv(index=False, float_format="%.4f"), out.stats)
save(savings_ci_figure(st), out.png, out.pdf)
