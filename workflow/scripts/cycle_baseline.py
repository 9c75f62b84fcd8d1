"""Rule cycle_baseline: rule-based baseline on a standard cycle -> run directory."""
import yaml

from iptm.config import validate_group
from iptm.control.rule_based import RuleBasedController
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.sim import PlantSetup
from iptm.sim.cycles import load_cycle
from iptm.sim.plant import simulate

if "snakemake" not in globals():  # run on its own: python workflow/scripts/cycle_baseline.py [--help]
    snakemake = mock_snakemake("cycle_baseline")

log = setup_logging(snakemake)
cfg = snakemake.params.cfg
s = PlantSetup.from_config(cfg)
cyc = validate_group("cycle", cfg["cycle"])
trace = load_cycle(cyc.name, cyc.repeat)
ctl = RuleBasedController(validate_group("baseline", cfg["baseline"]), s.vehicle, s.conditions.soc0)
res = simulate(s.vehicle, trace.v_mps.to_numpy(), s.conditions, s.constraints, ctl, s.plant)
log.info("cycle %s: fuel %.1f g (corrected %.1f g), SOC %.4f -> %.4f", cyc.name,
         res.summary["fuel_g"], res.summary["fuel_corr_g"], res.summary["soc_init"], res.summary["soc_end"])
out = snakemake.output
atomic_write_parquet(res.trajectory, out.trajectory)
atomic_write_json(res.summary, out.summary)
atomic_write_text(yaml.safe_dump(cfg, sort_keys=False), out.config)
