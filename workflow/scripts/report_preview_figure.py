"""Rule preview_figure: the multi-range preview of one ego trip at one instant."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.config import validate_group  # noqa: E402
from iptm.forecast.preview import PreviewBuilder  # noqa: E402
from iptm.io import read_parquet  # noqa: E402
from iptm.report.style import save  # noqa: E402
from iptm.report.trajectory_figures import preview_figure  # noqa: E402
from iptm.vehicle import models as m  # noqa: E402

setup_logging(snakemake)  # noqa: F821
rp = validate_group("report", snakemake.params.report)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
veh = validate_group("vehicle", cfg["vehicle"])
cond = validate_group("conditions", cfg["conditions"])
inp = snakemake.input  # noqa: F821
trip = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if rp.preview_drive == "eco" else None
pb = PreviewBuilder(veh, trip, rp.preview_h_r, float(cfg["mpc"]["dt2_s"]), float(m.aux_power_w(veh, cond.heating)),
                    rp.preview_mode, forecast=read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]),
                    eco_plans=plans)
fig = preview_figure(pb, trip, rp.preview_t_s,
                     f"Ego of bin #{rp.preview_bin} ({rp.preview_drive}), multi-range preview at t = "
                     f"{rp.preview_t_s:.0f} s: short range H_r = {rp.preview_h_r} s at 1 s, long range at "
                     f"{cfg['mpc']['dt2_s']:.0f} s ({rp.preview_mode})")
save(fig, snakemake.output.png, snakemake.output.pdf)  # noqa: F821
