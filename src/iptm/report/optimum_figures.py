"""Figures of the gap to the DP optimum (rule optimum_gap; the gaps: iptm.run.gap)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from iptm.report import style  # noqa: F401  (backend and rc settings)


def _label(row) -> str:
    if row.controller in ("rule", "ecms"):
        return {"rule": "rule-based", "ecms": "A-ECMS"}[row.controller]
    if row.controller != "mpc":   # a plug-in controller: its entry's name (conf/controller/)
        return row.controller + (f" {row.preview}, H_r {int(row.h_r)} s" if row.preview != "none" else "")
    name = f"MPC {row.preview}, H_r {int(row.h_r)} s"
    return f"{row.case}: {name}" if row.case else name


def gap_bars(gap: pd.DataFrame):
    """Gap to the DP optimum (% of DP fuel), raw and SOC-corrected, every run of every trip."""
    g = gap[gap.controller != "dp"].copy()
    g["label"] = [_label(r) for r in g.itertuples()]
    g["trip_drive"] = g.trip + " " + g.drive
    trips = list(dict.fromkeys(g.trip_drive))
    labels = list(dict.fromkeys(g.label))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=False)
    w = 0.8 / max(len(labels), 1)
    cmap = plt.get_cmap("tab10")
    for ax, col, title in zip(axes, ("gap_pct", "gap_corr_pct"), ("raw fuel", "SOC-corrected fuel")):
        for j, lab in enumerate(labels):
            ys = [g[(g.trip_drive == t) & (g.label == lab)][col] for t in trips]
            ys = [float(y.iloc[0]) if len(y) else np.nan for y in ys]
            ax.bar(np.arange(len(trips)) + (j - (len(labels) - 1) / 2) * w, ys, w, label=lab, color=cmap(j % 10))
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xticks(np.arange(len(trips)), trips)
        ax.set_ylabel("fuel above the DP optimum (%)")
        ax.set_title(f"Gap to the DP optimum, {title}")
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    return fig


def mpc_vs_dp(curves: dict[str, pd.DataFrame], windows: dict[str, list[tuple[float, float]]]):
    """Cumulative fuel of each exact-preview MPC run minus the DP's along the trip: raw, and with
    the SOC difference valued like the SOC correction. Shaded: the 30 s windows where it grows most."""
    trips = sorted({k.split("-")[0] + "-" + k.split("-")[1] for k in curves})
    fig, axes = plt.subplots(2, len(trips), figsize=(3.2 * len(trips), 5.2), squeeze=False, sharex="col")
    for c, trip in enumerate(trips):
        for rid, cum in curves.items():
            if not rid.startswith(trip + "-"):
                continue
            lab = f"H_r {rid.split('-hr')[1]} s"
            axes[0, c].plot(cum.t_s, cum.diff_g, label=lab)
            line, = axes[1, c].plot(cum.t_s, cum.diff_corr_g, label=lab)
            for t0, _ in windows.get(rid, [])[:1]:
                axes[1, c].axvspan(t0, t0 + 30, color=line.get_color(), alpha=0.15)
        axes[0, c].set_title(f"{trip}: MPC exact - DP")
        axes[1, c].set_xlabel("time (s)")
        for r in (0, 1):
            axes[r, c].axhline(0, color="k", lw=0.6)
        axes[0, c].legend(fontsize=8)
    axes[0, 0].set_ylabel("cumulative fuel difference (g)")
    axes[1, 0].set_ylabel("... with SOC difference as fuel (g)")
    fig.tight_layout()
    return fig
