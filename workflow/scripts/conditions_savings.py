"""Rule conditions_savings: savings per condition and bin, and the figure of savings vs ambient."""
import pandas as pd

from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.pipeline.stats import StatsSetup, conditions_table, trip_savings
from iptm.run.sweep import horizons
from iptm.report.tables import raw_fuel_soc_tol
from iptm.report.stats_figures import conditions_figure
from iptm.report.style import save

if "snakemake" not in globals():  # run on its own: python workflow/scripts/conditions_savings.py [--help]
    snakemake = mock_snakemake("conditions_savings")

log = setup_logging(snakemake)
cfg = StatsSetup.from_config(snakemake.params.cfg)   # the config's typed groups, once
out = snakemake.output
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)
table = conditions_table(trip_savings(pd.read_csv(snakemake.input.summary), cfg, soc_tol), cfg)
log.info("savings per condition:\n%s", table.round(2).to_string(index=False))
atomic_write_text(table.to_csv(index=False, float_format="%.4f"), out.table)
h0 = horizons(cfg)[0]   # the figure at the sweep's shortest horizon
save(conditions_figure(table[table.h_r.isin([0, h0])]), out.png, out.pdf)
