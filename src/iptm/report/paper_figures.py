"""The paper's result figures from summary.csv and the runs' trajectories.

- fuel summary bars, Scenario I (A, B, C) and II (I, II, III, IV), per bin;
- engine-on time ratio per case, per bin;
- H_r 5 vs 20 s for Cases III and IV;
- power/thermal trajectories per bin and scenario, the scenario's cases overlaid (see states.py).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from iptm.run.sweep import SCENARIOS, SweepSetup, case_run
from iptm.report.tables import BASIS_COLUMN, CORR, RAW, fuel_basis
from iptm.report.style import plt

def _tick(b) -> str:
    """Axis label of an ego trip: a bin number (its single ego) or a trip label (bin7_q50)."""
    return f"bin #{b}" if isinstance(b, (int, np.integer)) else str(b)


def _value(summary: pd.DataFrame, sweep: SweepSetup, case: str, b: int, h_r: int, col: str) -> float:
    rid = case_run(sweep, case, b, h_r).run_id
    row = summary[summary.run_id == rid]
    return float(row[col].iloc[0]) if len(row) else float("nan")


def group_basis(summary: pd.DataFrame, sweep: SweepSetup, cases: Sequence[str], b, h_r: int, soc_tol: float) -> str:
    """The fuel basis of a group of cases of one ego, as the claims compare them: raw when every
    run of the group ends within ``soc_tol`` of its SOC_init, else SOC-corrected (a group with a
    missing run: SOC-corrected, the conservative basis)."""
    rids = [case_run(sweep, c, b, h_r).run_id for c in cases]
    idx = summary.set_index("run_id")
    if not all(r in idx.index for r in rids):
        return CORR
    return fuel_basis(idx, rids, soc_tol)


def _basis_label(bases: Sequence[str]) -> str:
    if all(x == RAW for x in bases):
        return "trip fuel [g], raw"
    if all(x == CORR for x in bases):
        return "trip fuel [g], SOC-corrected"
    return "trip fuel [g], raw (* SOC-corrected)"


def fuel_bars(summary: pd.DataFrame, sweep: SweepSetup, bins: Sequence[int], h_r: int = 5, soc_tol: float = 0.01):
    """Fuel per case on the basis the claims use (per bin and scenario: raw when every run ends
    within ``soc_tol`` of SOC_init, else SOC-corrected; marked * in a mixed panel), the saving vs
    the scenario's reference case on each bar. Bars start at zero."""
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8))
    for ax, (scen, cases) in zip(axes, SCENARIOS.items()):
        width = 0.8 / len(cases)
        bases = [group_basis(summary, sweep, cases, b, h_r, soc_tol) for b in bins]
        for j, case in enumerate(cases):
            vals = [_value(summary, sweep, case, b, h_r, BASIS_COLUMN[x]) for b, x in zip(bins, bases)]
            x = np.arange(len(bins)) + (j - (len(cases) - 1) / 2) * width
            bars = ax.bar(x, vals, width, label=f"Case {case}")
            for b_i, (bar, v) in enumerate(zip(bars, vals)):
                ref = _value(summary, sweep, cases[0], bins[b_i], h_r, BASIS_COLUMN[bases[b_i]])
                if j > 0 and np.isfinite(v) and np.isfinite(ref):
                    ax.annotate(f"{100 * (v / ref - 1):+.1f}%",
                                (bar.get_x() + bar.get_width() / 2, v), ha="center", va="bottom", fontsize=6)
        mixed = len(set(bases)) > 1
        ax.set_xticks(np.arange(len(bins)),
                      [_tick(b) + ("*" if mixed and x == CORR else "") for b, x in zip(bins, bases)])
        ax.set_ylabel(_basis_label(bases))
        ax.set_title(f"Scenario {scen}" + (" (normal driving)" if scen == "I" else " (eco-driving)"))
        ax.set_ylim(0, None)
        ax.margins(y=0.12)
        ax.legend(fontsize=7, ncol=len(cases), loc="lower center")
    fig.suptitle(f"Trip fuel per case, H_r = {h_r} s (labels: change vs the first case)")
    fig.tight_layout()
    return fig


def engine_on_bars(summary: pd.DataFrame, sweep: SweepSetup, bins: Sequence[int], h_r: int = 5):
    cases = ["A", "B", "C", "II", "III", "IV"]
    fig, axes = plt.subplots(1, len(bins), figsize=(3.6 * len(bins), 3.2), squeeze=False)
    for ax, b in zip(axes[0], bins):
        vals = [_value(summary, sweep, c, b, h_r, "engine_on_ratio") for c in cases]
        ax.bar(range(len(cases)), vals, color=["C0", "C1", "C2", "C3", "C4", "C5"])
        ax.set_xticks(range(len(cases)), [f"Case {c}" for c in cases], rotation=30, fontsize=7)
        ax.set_ylabel("engine-on time / trip time [-]")
        ax.set_ylim(0, 1)
        ax.set_title(_tick(b))
    fig.suptitle(f"Engine-on time ratio, H_r = {h_r} s")
    fig.tight_layout()
    return fig


def horizon_bars(summary: pd.DataFrame, sweep: SweepSetup, bins: Sequence[int], horizons: Sequence[int] = (5, 20),
                 soc_tol: float = 0.01):
    """Cases III and IV per horizon, on the claims' basis per bin and horizon (as fuel_bars), from
    zero; above each pair the gap |IV - III| that claim R8 compares between the horizons."""
    fig, axes = plt.subplots(1, len(bins), figsize=(3.6 * len(bins), 3.4), squeeze=False)
    for ax, b in zip(axes[0], bins):
        bases = [group_basis(summary, sweep, ["III", "IV"], b, h, soc_tol) for h in horizons]
        vals = {case: [_value(summary, sweep, case, b, h, BASIS_COLUMN[x]) for h, x in zip(horizons, bases)]
                for case in ("III", "IV")}
        for j, case in enumerate(["III", "IV"]):
            ax.bar(np.arange(len(horizons)) + (j - 0.5) * 0.38, vals[case], 0.38, label=f"Case {case}")
        for i, (iii, iv) in enumerate(zip(vals["III"], vals["IV"])):
            if np.isfinite(iii) and np.isfinite(iv):
                ax.annotate(f"|IV-III| {abs(iv - iii):.2f} g", (i, max(iii, iv)), ha="center", va="bottom",
                            fontsize=7, xytext=(0, 3), textcoords="offset points")
        mixed = len(set(bases)) > 1
        ax.set_xticks(range(len(horizons)),
                      [f"H_r = {h} s" + ("*" if mixed and x == CORR else "") for h, x in zip(horizons, bases)])
        ax.set_ylabel(_basis_label(bases))
        ax.set_ylim(0, None)
        ax.margins(y=0.15)
        ax.set_title(_tick(b))
        ax.legend(fontsize=7, loc="lower center", ncol=2)
    fig.suptitle("Short-range horizon: exact (III) vs estimated (IV) long-range preview")
    fig.tight_layout()
    return fig
