"""Figures of the statistics sweep (savings per bin with confidence intervals, beside the paper's
two-vehicle values) and of the conditions sweep (savings vs ambient, warm and cold start)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from iptm.report.style import plt


def _grid(n: int):
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.1 * rows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()


def _basis_note(table: pd.DataFrame) -> str:
    """raw fuel, or which of the table's groups compared SOC-corrected fuel (a run outside the
    SOC tolerance)."""
    b = table["basis"] if "basis" in table.columns else pd.Series(dtype=str)
    mixed = b[b != "raw"]
    if mixed.empty:
        return "raw fuel, every pair within the SOC tolerance"
    return f"SOC-corrected where a run ends outside the SOC tolerance: {len(mixed)} of {len(b)} groups"


def savings_ci_figure(stats: pd.DataFrame):
    """One panel per saving: mean and CI per bin and over all trips ("all"), one marker per H_r;
    the paper's values (bins 7 and 8, or its mean over them, drawn at "all") as red stars."""
    names = list(dict.fromkeys(stats["saving"]))
    fig, axes = _grid(len(names))
    for ax, name in zip(axes, names):
        g = stats[stats["saving"] == name]
        scopes = sorted({s for s in g["scope"] if s != "all"}, key=int) + ["all"]
        x = {s: i for i, s in enumerate(scopes)}
        hs = sorted(g["h_r"].unique())
        for j, h in enumerate(hs):
            gh = g[g["h_r"] == h]
            off = (j - (len(hs) - 1) / 2) * 0.25
            xs = np.array([x[s] for s in gh["scope"]]) + off
            m = gh["mean_pct"].to_numpy()
            err = np.vstack([m - gh["ci_lo_pct"].to_numpy(), gh["ci_hi_pct"].to_numpy() - m])
            ax.errorbar(xs, m, yerr=np.nan_to_num(err), fmt="o", ms=3.5, capsize=2,
                        label="rule vs rule" if h == 0 else f"H_r = {h} s")
        pp = g.drop_duplicates("scope").set_index("scope")["paper_pct"].dropna()
        if len(pp):
            ax.plot([x[s] for s in pp.index if s in x], [pp[s] for s in pp.index if s in x], "r*", ms=8,
                    label="paper (2 vehicles)")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xticks(range(len(scopes)), [s if s == "all" else f"#{s}" for s in scopes], fontsize=7)
        ax.set_title(f"saving {name}", fontsize=9)
        ax.set_ylabel("saving [%]")
        ax.legend(fontsize=6)
    level = float(stats["level"].iloc[0]) if len(stats) else 0.95
    method = str(stats["method"].iloc[0]) if len(stats) else "t"
    fig.suptitle(f"Fuel saving per bin: mean and {100 * level:.0f} % CI ({method}-interval) over the bin's egos; "
                 f"each ego's pair on the claims' basis ({_basis_note(stats)})", fontsize=9)
    fig.tight_layout()
    return fig


def conditions_figure(table: pd.DataFrame):
    """One panel per saving: saving vs ambient temperature, warm (solid) and cold (dashed) start,
    one colour per bin."""
    names = list(dict.fromkeys(table["saving"]))
    fig, axes = _grid(len(names))
    bins = sorted(table["bin"].unique())
    for ax, name in zip(axes, names):
        g = table[table["saving"] == name]
        for i, b in enumerate(bins):
            for start, ls in (("warm", "-"), ("cold", "--")):
                gg = g[(g["bin"] == b) & (g["start"] == start)].sort_values("t_amb_c")
                if len(gg):
                    ax.plot(gg["t_amb_c"], gg["saving_pct"], ls, marker="o", ms=3, color=f"C{i}",
                            label=f"bin #{b}, {start} start")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel("ambient [C]")
        ax.set_ylabel("saving [%]")
        hs = sorted(g["h_r"].unique())
        ax.set_title(f"saving {name}" + ("" if hs == [0] else f" (H_r = {', '.join(str(h) for h in hs if h)} s)"),
                     fontsize=9)
        ax.legend(fontsize=6)
    fig.suptitle(f"Fuel saving vs ambient; cold: T_cl0 = T_cat0 = ambient; fuel basis: {_basis_note(table)}",
                 fontsize=9)
    fig.tight_layout()
    return fig
