"""Rule conditions_savings: savings per condition and bin, and the figure of savings vs ambient."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.stats import conditions_table, trip_savings  # noqa: E402
from iptm.pipeline.sweep import horizons  # noqa: E402
from iptm.pipeline.tables import raw_fuel_soc_tol  # noqa: E402
from iptm.report.stats_figures import conditions_figure  # noqa: E402
from iptm.report.style import save  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
out = snakemake.output  # noqa: F821
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)  # noqa: F821
table = conditions_table(trip_savings(pd.read_csv(snakemake.input.summary), cfg, soc_tol), cfg)  # noqa: F821
log.info("savings per condition:\n%s", table.round(2).to_string(index=False))
atomic_write_text(table.to_csv(index=False, float_format="%.4f"), out.table)
h0 = horizons(cfg)[0]   # the figure at the sweep's shortest horizon
save(conditions_figure(table[table.h_r.isin([0, h0])]), out.png, out.pdf)
