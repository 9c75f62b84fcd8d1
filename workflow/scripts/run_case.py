"""Rule `run`: one closed-loop run (ego trip, drive, controller, preview, H_r) -> RES/runs/<run_id>/.

Reads snakemake.input.trip (+ forecast, plans when the run needs them), snakemake.params.spec
(bin, drive, controller, preview, h_r of iptm.pipeline.sweep.RunSpec) and snakemake.params.cfg
(the config groups the run depends on); writes snakemake.output.{trajectory,summary,config}.
"""
from pathlib import Path

from _common import setup_logging

from iptm.io import read_parquet
from iptm.sim.run import RunSpec, execute_run

log = setup_logging(snakemake)  # noqa: F821
sp = dict(snakemake.params.spec)  # noqa: F821
spec = RunSpec(trip=f"bin{int(sp['bin'])}", drive=sp["drive"], controller=sp["controller"],
               preview=None if sp["controller"] == "rule" else sp["preview"],
               h_r=None if sp["controller"] == "rule" else int(sp["h_r"]))
inp = snakemake.input  # noqa: F821
trace = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
forecast = read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]) if "forecast" in inp.keys() else None
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if "plans" in inp.keys() else None
out = snakemake.output  # noqa: F821
out_dir = Path(out.summary).parent
if Path(out.trajectory).parent != out_dir or Path(out.config).parent != out_dir:
    raise ValueError(f"outputs of run {spec.run_id} must share one folder; got {list(out)}")
res = execute_run(spec, snakemake.params.cfg, trace, forecast, plans, out_dir)  # noqa: F821
log.info("wrote %s", out_dir)
