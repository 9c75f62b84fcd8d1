"""Rule optimum_gap: every run's gap to the DP optimum of its trip (table, two figures), and the
30 s windows where the exact-preview MPC loses most against the DP (table)."""
import json
from pathlib import Path

import pandas as pd

from iptm.config import validate_group
from iptm.io import atomic_write_text, read_parquet
from iptm.optimum.convergence import grid_errors
from iptm.run.gap import cumulative_difference, gap_table, loss_windows
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report import optimum_figures as fg
from iptm.report.style import save
from iptm.run.spec import parse_run_id

if "snakemake" not in globals():  # run on its own: python workflow/scripts/optimum_gap.py [--help]
    snakemake = mock_snakemake("optimum_gap")

log = setup_logging(snakemake)
inp, out, p = snakemake.input, snakemake.output, snakemake.params
gap = gap_table(inp.summaries, p.cfg["case"]["cases"], grid_errors(pd.read_csv(inp.convergence)))
for r in gap[gap.below_dp].itertuples():
    log.warning("%s: %.2f %% below the DP optimum of its trip, beyond the DP's grid error (%.3f %%)", r.run_id,
                -r.gap_pct, r.dp_grid_error_pct)
for r in gap[~gap.in_window].itertuples():
    log.warning("%s ends outside the common terminal window: SOC_end %+.2f %% of SOC_init (window +-%.2f %%)",
                r.run_id, r.soc_end_rel_pct, r.window_pct)
veh = validate_group("vehicle", p.cfg["vehicle"])
summ = {Path(f).parent.name: json.loads(Path(f).read_text()) for f in inp.summaries}
traj = {Path(f).parent.name: read_parquet(f) for f in inp.trajectories}
# the DP's SOC grid band (conf/dp soc_band): how close each DP trajectory came to a band edge
# that is not a constraint (a band that binds would change the optimum)
cons = p.cfg["constraints"]
for rid, t in sorted(traj.items()):
    if not rid.endswith("-dp"):
        continue
    lo, hi = summ[rid]["dp_soc_grid_min"], summ[rid]["dp_soc_grid_max"]
    m_lo = t.soc.min() - lo if lo > cons["soc_min"] + 1e-9 else float("inf")
    m_hi = hi - t.soc.max() if hi < cons["soc_max"] - 1e-9 else float("inf")
    log.info("%s: SOC %.4f-%.4f on the grid %.3f-%.3f (margin to a band edge %.4f)", rid,
             t.soc.min(), t.soc.max(), lo, hi, min(m_lo, m_hi))
    if min(m_lo, m_hi) < 0.02:
        log.warning("%s: the DP's SOC comes within 0.02 of its grid band: widen dp.soc_band", rid)
    gap.loc[gap.run_id == rid, "dp_soc_band_margin"] = min(m_lo, m_hi)
atomic_write_text(gap.to_csv(index=False, float_format="%.4f"), out.csv)
curves, windows, rows = {}, {}, []
for rid, t in sorted(traj.items()):
    spec = parse_run_id(rid)
    if spec.controller != "mpc" or spec.preview != "exact" or spec.tag:
        continue  # as gap_table: the DP optimum is the untagged trip's (a conditions sweep's runs have tags)
    trip, drive = spec.trip, spec.drive
    dp_id = f"{trip}-{drive}-dp"
    curves[rid] = cumulative_difference(veh, t, traj[dp_id], summ[dp_id]["eta_engine_mean"])
    windows[rid] = loss_windows(curves[rid])
    g = gap[gap.run_id == rid].iloc[0]
    log.info("%s: %.2f %% above DP (corrected %.2f %%); largest 30 s losses (start s, g): %s", rid,
             g.gap_pct, g.gap_corr_pct, ", ".join(f"{t0:.0f} s +{d:.2f} g" for t0, d in windows[rid]))
    for rank, (t0, d) in enumerate(windows[rid], 1):
        sl = slice(int(t0), int(t0) + 30)
        rows.append({"run_id": rid, "rank": rank, "t_start_s": t0, "t_end_s": t0 + 30, "loss_corr_g": d,
                     "gap_corr_g": g.gap_corr_g, "mpc_engine_on_s": int(t.engine_on.iloc[sl].sum()),
                     "dp_engine_on_s": int(traj[dp_id].engine_on.iloc[sl].sum()),
                     "mpc_fuel_g": float(t.fuel_gps.iloc[sl].sum()),
                     "dp_fuel_g": float(traj[dp_id].fuel_gps.iloc[sl].sum()),
                     "mpc_dsoc": float(t.soc.iloc[int(t0) + 30] - t.soc.iloc[int(t0)]) if int(t0) + 30 < len(t) else float("nan"),
                     "dp_dsoc": float(traj[dp_id].soc.iloc[int(t0) + 30] - traj[dp_id].soc.iloc[int(t0)]) if int(t0) + 30 < len(t) else float("nan")})
atomic_write_text(pd.DataFrame(rows).to_csv(index=False, float_format="%.4f"), out.loss)
save(fg.gap_bars(gap), *[f for f in out.figs if "optimum_gap." in f])
save(fg.mpc_vs_dp(curves, windows), *[f for f in out.figs if "optimum_mpc_vs_dp." in f])
