"""Rules `run_<drive>`, `optimum_run`, `spread_run`: closed-loop runs (ego trip, drive, controller,
preview, H_r) -> RES/runs/<run_id>/, one folder per run.

snakemake.params.runs maps each run id (iptm.run.spec.parse_run_id says what the run is) to its
config (iptm.run.config.run_config); a batch of rule run_<drive> holds every run of one ego trip
(iptm.pipeline.workflow.RunBatch), the other rules one run. Inputs: the trip, and the forecast and
eco plans when a run needs them (RunSpec.needs_forecast, needs_plans: what
iptm.pipeline.workflow.run_inputs gives it as a job of its own). Each run starts from its own config
and trip: none sees another's state.
"""
from pathlib import Path

from iptm.io import atomic_write_json, read_parquet
from iptm.pipeline.provenance import provenance
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.run.execute import execute_run
from iptm.run.setup import RunSetup
from iptm.run.spec import parse_run_id

if "snakemake" not in globals():  # run on its own: python workflow/scripts/run_case.py [--help]
    snakemake = mock_snakemake("run_normal", trip="bin7")

log = setup_logging(snakemake)
inp, out = snakemake.input, snakemake.output
runs = snakemake.params.runs
folders = {Path(f).parent for f in out}
if {d.name for d in folders} != set(runs):
    raise ValueError(f"outputs {sorted(str(d) for d in folders)} are not one folder per run of {sorted(runs)}")
trace = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
forecast = read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]) if "forecast" in inp.keys() else None
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if "plans" in inp.keys() else None
prov = provenance(".")  # package versions and git commit of the checkout
for out_dir in sorted(folders):
    rid = out_dir.name
    spec = parse_run_id(rid)   # what it reads is what it would as a job of its own (run_inputs)
    execute_run(RunSetup.of(spec, runs[rid]), trace, forecast if spec.needs_forecast else None,
                plans if spec.needs_plans else None, out_dir)
    atomic_write_json(prov, out_dir / "provenance.json")
    log.info("wrote %s", out_dir)
