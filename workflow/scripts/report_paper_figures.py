"""Rule paper_figures: fuel summary, engine-on ratio and H_r comparison figures."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import pandas as pd  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.pipeline.tables import raw_fuel_soc_tol  # noqa: E402
from iptm.report import paper_figures as pf  # noqa: E402
from iptm.report.style import save  # noqa: E402

setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
summary = pd.read_csv(snakemake.input.summary)  # noqa: F821
out = Path(p.outdir)
bins = [b if t == f"bin{b}" else t for b, t in zip(p.bins, p.trips)]  # the bins' (representative) egos
h_r = min(p.horizons)  # per-case figures at the sweep's shortest horizon (paper: 5 s)
soc_tol = raw_fuel_soc_tol(snakemake.input.tolerances)  # noqa: F821  (the claims' fuel basis)
for name, fig in (("fuel_summary", pf.fuel_bars(summary, p.cfg, bins, h_r, soc_tol)),
                  ("engine_on_ratio", pf.engine_on_bars(summary, p.cfg, bins, h_r)),
                  ("horizon_comparison", pf.horizon_bars(summary, p.cfg, bins, p.horizons, soc_tol))):
    save(fig, out / f"{name}.png", out / f"{name}.pdf")
