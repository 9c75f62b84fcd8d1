"""Rule `run`: one closed-loop run (ego trip, drive, controller, preview, H_r) -> RES/runs/<run_id>/.

The run id (wildcard) says what the run is (iptm.run.spec.parse_run_id); snakemake.params.cfg is
the run's config (iptm.run.config.run_config); inputs: trip (+ forecast, plans when the run needs them).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import atomic_write_json, read_parquet  # noqa: E402
from iptm.pipeline.provenance import provenance  # noqa: E402
from iptm.run.execute import execute_run  # noqa: E402
from iptm.run.spec import parse_run_id  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
spec = parse_run_id(snakemake.wildcards.run_id)  # noqa: F821
inp = snakemake.input  # noqa: F821
trace = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
forecast = read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]) if "forecast" in inp.keys() else None
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if "plans" in inp.keys() else None
out = snakemake.output  # noqa: F821
out_dir = Path(out.summary).parent
if any(Path(f).parent != out_dir for f in out):
    raise ValueError(f"outputs of run {spec.run_id} must share one folder; got {list(out)}")
execute_run(spec, snakemake.params.cfg, trace, forecast, plans, out_dir)  # noqa: F821
atomic_write_json(provenance("."), out.provenance)  # package versions and git commit of the checkout
log.info("wrote %s", out_dir)
