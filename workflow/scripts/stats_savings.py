"""Rule stats_savings: per-ego savings, their mean and CI per bin and overall, and the figure."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.pipeline.stats import savings_stats, trip_savings  # noqa: E402
from iptm.pipeline.tables import raw_fuel_soc_tol  # noqa: E402
from iptm.report.stats_figures import savings_ci_figure  # noqa: E402
from iptm.report.style import save  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
out = snakemake.output  # noqa: F821
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)  # noqa: F821
trips = trip_savings(pd.read_csv(snakemake.input.summary), cfg, soc_tol)  # noqa: F821
st = savings_stats(trips, cfg)
for r in st[st.scope == "all"].itertuples():
    log.info("%s H_r=%d: mean %.2f %% [%.2f, %.2f] over %d trips (paper %s)", r.saving, r.h_r, r.mean_pct,
             r.ci_lo_pct, r.ci_hi_pct, r.n, r.paper_pct)
atomic_write_text(trips.to_csv(index=False, float_format="%.4f"), out.trips)
atomic_write_text(st.to_csv(index=False, float_format="%.4f"), out.stats)
save(savings_ci_figure(st), out.png, out.pdf)
