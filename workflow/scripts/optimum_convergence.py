"""Rule optimum_convergence: the DP's grid convergence table (default vs refined grid, every trip)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_text  # noqa: E402
from iptm.optimum.convergence import convergence_table  # noqa: E402

sm = snakemake  # noqa: F821
log = setup_logging(sm)
table = convergence_table(zip(sm.input.default, sm.input.refined))
atomic_write_text(table.to_csv(index=False, float_format="%.4f"), sm.output.csv)
for r in table[table.level == "refined"].itertuples():
    log.info("%s %s: refined grid %s moves the optimum %+.3f %% (raw), %+.3f %% (corrected)", r.trip, r.drive,
             r.grid, r.dfuel_pct, r.dfuel_corr_pct)
