"""Rule plant_calibration: ours vs public data (table + figure)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from functools import partial  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.control.rule_based import RuleBasedController  # noqa: E402
from iptm.io import atomic_write_text  # noqa: E402
from iptm.report.calibration_figure import plot_calibration  # noqa: E402
from iptm.report.style import save  # noqa: E402
from iptm.sim.calibration import calibrate, markdown_table  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
vp = validate_group("vehicle", cfg["vehicle"])
cons = validate_group("constraints", cfg["constraints"])
plant = validate_group("plant", cfg["plant"])
base = validate_group("baseline", cfg["baseline"])
cal = validate_group("calibration", cfg["calibration"])
table, runs = calibrate(vp, partial(RuleBasedController, base), cons, plant, cal)  # the baseline drives
for r in table.itertuples():
    log.info("%s: ours %s, public %s, residual %s (%s)", r.quantity, r.ours, r.public, r.residual, r.source)
out = snakemake.output  # noqa: F821
atomic_write_text(table.to_csv(index=False, float_format="%.6g"), out.table)
atomic_write_text(markdown_table(table) + "\n", out.markdown)
save(plot_calibration(table, runs, vp, cal), out.png, out.pdf)
