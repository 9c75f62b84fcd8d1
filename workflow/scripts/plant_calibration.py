"""Rule plant_calibration: ours vs public data (table + figure)."""
from functools import partial

from iptm.config import validate_group
from iptm.control.rule_based import RuleBasedController
from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.calibration_figure import plot_calibration
from iptm.report.style import save
from iptm.sim.calibration import calibrate, markdown_table

if "snakemake" not in globals():  # run on its own: python workflow/scripts/plant_calibration.py [--help]
    snakemake = mock_snakemake("plant_calibration")

log = setup_logging(snakemake)
cfg = snakemake.params.cfg
vp = validate_group("vehicle", cfg["vehicle"])
cons = validate_group("constraints", cfg["constraints"])
plant = validate_group("plant", cfg["plant"])
base = validate_group("baseline", cfg["baseline"])
cal = validate_group("calibration", cfg["calibration"])
table, runs = calibrate(vp, partial(RuleBasedController, base), cons, plant, cal)  # the baseline drives
for r in table.itertuples():
    log.info("%s: ours %s, public %s, residual %s (%s)", r.quantity, r.ours, r.public, r.residual, r.source)
out = snakemake.output
atomic_write_text(table.to_csv(index=False, float_format="%.6g"), out.table)
atomic_write_text(markdown_table(table) + "\n", out.markdown)
save(plot_calibration(table, runs, vp, cal), out.png, out.pdf)
