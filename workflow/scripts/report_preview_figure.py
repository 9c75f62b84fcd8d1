"""Rule preview_figure: the multi-range preview of one ego trip at one instant."""
from iptm.config import validate_group
from iptm.forecast.preview import PreviewBuilder
from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.style import save
from iptm.report.trajectory_figures import preview_figure
from iptm.vehicle import models as m

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_preview_figure.py [--help]
    snakemake = mock_snakemake("preview_figure")

setup_logging(snakemake)
rp = validate_group("report", snakemake.params.report)
cfg = snakemake.params.cfg
veh = validate_group("vehicle", cfg["vehicle"])
cond = validate_group("conditions", cfg["conditions"])
inp = snakemake.input
trip = read_parquet(inp.trip, ["t_s", "pos_m", "v_mps"])
plans = read_parquet(inp.plans, ["t_s", "k", "v_mps"]) if rp.preview_drive == "eco" else None
pb = PreviewBuilder(veh, trip, rp.preview_h_r, float(cfg["mpc"]["dt2_s"]), float(m.aux_power_w(veh, cond.heating)),
                    rp.preview_mode, forecast=read_parquet(inp.forecast, ["t_rel_s", "v_mean_mps"]),
                    eco_plans=plans)
fig = preview_figure(pb, trip, rp.preview_t_s,
                     f"Ego of bin #{rp.preview_bin} ({rp.preview_drive}), multi-range preview at t = "
                     f"{rp.preview_t_s:.0f} s: short range H_r = {rp.preview_h_r} s at 1 s, long range at "
                     f"{cfg['mpc']['dt2_s']:.0f} s ({rp.preview_mode})")
save(fig, snakemake.output.png, snakemake.output.pdf)
