"""Rule optimum_refine: the DP of one trip at a refined grid (dp.check_refine), its policy on the plant."""
import json

from iptm.config import validate_group
from iptm.io import atomic_write_text, read_parquet
from iptm.optimum.convergence import refined_run
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.sim import PlantSetup

if "snakemake" not in globals():  # run on its own: python workflow/scripts/optimum_refine.py [--help]
    snakemake = mock_snakemake("optimum_refine", trip="bin7", drive="normal")

sm = snakemake
log = setup_logging(sm)
v = read_parquet(sm.input.trip, ["t_s", "v_mps"])["v_mps"].to_numpy(float)
dp = validate_group("dp", sm.params.cfg["dp"])
out = refined_run(PlantSetup.from_config(sm.params.cfg), dp, v, dp.check_refine)
atomic_write_text(json.dumps(out, indent=1, sort_keys=True), sm.output.json)
log.info("refined DP (x%s): grid %sx%sx%s, fuel %.3f g, V0 %.3f g, policy %.3f g, %.0f s CPU",
         sm.params.cfg["dp"]["check_refine"], out["dp_grid_soc"], out["dp_grid_t_cl"], out["dp_grid_t_cat"],
         out["fuel_g"], out["dp_value0_g"], out["dp_policy_value_g"], out["total_cpu_s"])
