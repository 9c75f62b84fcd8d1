"""Rule `run`: one closed-loop run (ego trip, drive, controller, preview, H_r) -> RES/runs/<run_id>/.

The run id (wildcard) says what the run is (iptm.run.spec.parse_run_id); snakemake.params.cfg is
the run's config (iptm.run.config.run_config); inputs: trip (+ forecast, plans when the run needs them).
"""
from pathlib import Path

from iptm.io import atomic_write_json, read_parquet
from iptm.pipeline.provenance import provenance
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.run.execute import execute_run
from iptm.run.setup import RunSetup
from iptm.run.spec import parse_run_id

if "snakemake" not in globals():  # run on its own: python workflow/scripts/run_case.py [--help]
    snakemake = mock_snakemake("run", run_id="bin7-normal-rule")

log = setup_logging(snakemake)
spec = parse_run_id(snakemake.wildcards.run_id)
inp = snakemake.input
trace = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
forecast = read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]) if "forecast" in inp.keys() else None
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if "plans" in inp.keys() else None
out = snakemake.output
out_dir = Path(out.summary).parent
if any(Path(f).parent != out_dir for f in out):
    raise ValueError(f"outputs of run {spec.run_id} must share one folder; got {list(out)}")
execute_run(RunSetup.of(spec, snakemake.params.cfg), trace, forecast, plans, out_dir)
atomic_write_json(provenance("."), out.provenance)  # package versions and git commit of the checkout
log.info("wrote %s", out_dir)
