"""Rule cycle_baseline: rule-based baseline on a standard cycle -> run directory."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import yaml  # noqa: E402
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.control.rule_based import RuleBasedController  # noqa: E402
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text  # noqa: E402
from iptm.sim import PlantSetup  # noqa: E402
from iptm.sim.cycles import load_cycle  # noqa: E402
from iptm.sim.plant import simulate  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
s = PlantSetup.from_config(cfg)
cyc = validate_group("cycle", cfg["cycle"])
trace = load_cycle(cyc.name, cyc.repeat)
ctl = RuleBasedController(validate_group("baseline", cfg["baseline"]), s.vehicle, s.conditions.soc0)
res = simulate(s.vehicle, trace.v_mps.to_numpy(), s.conditions, s.constraints, ctl, s.plant)
log.info("cycle %s: fuel %.1f g (corrected %.1f g), SOC %.4f -> %.4f", cyc.name,
         res.summary["fuel_g"], res.summary["fuel_corr_g"], res.summary["soc_init"], res.summary["soc_end"])
out = snakemake.output  # noqa: F821
atomic_write_parquet(res.trajectory, out.trajectory)
atomic_write_json(res.summary, out.summary)
atomic_write_text(yaml.safe_dump(cfg, sort_keys=False), out.config)
