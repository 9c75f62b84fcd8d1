"""Eco-driving figures: normal vs eco trajectories of each ego against the signal phases."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import matplotlib
import numpy as np
import pandas as pd

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from iptm.eco.queue import SignalTiming  # noqa: E402
from iptm.io import atomic_savefig  # noqa: E402

RED, GREEN, YELLOW = "#d62728", "#2ca02c", "#f2c500"


def time_space_figure(signals: Mapping[str, Any], egos: Sequence[Mapping[str, Any]]):
    """One column per ego: (top) time-space diagram of the normal and eco trips with the ego
    direction's signal state drawn as red / green / yellow bars at each stop line; (bottom)
    speed vs time. ``egos`` items: bin, veh_id, depart_s, normal (DataFrame t_s, pos_m, v_mps),
    eco (same). Time axis: trip time, 0 at corridor entry."""
    sigs = [SignalTiming.from_record(r) for r in signals["intersections"]]
    n = len(egos)
    fig, axes = plt.subplots(2, n, figsize=(6.5 * n, 8.0), squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 1.0]}, sharex="col")
    for j, eg in enumerate(egos):
        ax, axv = axes[0, j], axes[1, j]
        dep = float(eg["depart_s"])
        t_end = max(float(eg["normal"]["t_s"].max()), float(eg["eco"]["t_s"].max())) + 10.0
        bar = 25.0
        for s in sigs:
            for state, color in (("r", RED), ("g", GREEN), ("y", YELLOW)):
                spans = _spans(s, dep, dep + t_end, state)
                ax.broken_barh([(a - dep, b - a) for a, b in spans], (s.pos_m - bar / 2, bar),
                               facecolors=color, alpha=0.8, linewidth=0)
            ax.text(t_end, s.pos_m, f" {s.name}", va="center", fontsize=8)
        for key, style, label in (("normal", dict(color="0.2", lw=1.4), "normal driving"),
                                  ("eco", dict(color="tab:blue", lw=1.6, ls="--"), "eco-driving (ours)")):
            tr = eg[key]
            ax.plot(tr["t_s"], tr["pos_m"], label=label, **style)
            axv.plot(tr["t_s"], tr["v_mps"] * 3.6, label=label, **style)
        ax.set_title(f"bin {eg['bin']}: ego {eg['veh_id']} (departs {dep:.0f} s)")
        ax.set_ylabel("position along the corridor [m]")
        ax.set_xlim(0, t_end)
        axv.set_xlabel("time since corridor entry [s]")
        axv.set_ylabel("speed [km/h]")
        axv.grid(alpha=0.3)
        ax.grid(alpha=0.3)
        if j == 0:
            from matplotlib.patches import Patch
            h, lab = ax.get_legend_handles_labels()
            h += [Patch(color=RED), Patch(color=GREEN), Patch(color=YELLOW)]
            lab += ["red", "green", "yellow"]
            ax.legend(h, lab, loc="upper left", fontsize=8)
    fig.suptitle("Normal vs eco-driving trips of the ego vehicles against the signal phases")
    fig.tight_layout()
    return fig


def _spans(s: SignalTiming, t0: float, t1: float, state: str) -> list[tuple[float, float]]:
    out = []
    for r0, g0 in s.reds(t0 - s.cycle_s, t1):
        spans = {"r": (r0, g0), "g": (g0, g0 + s.green_s),
                 "y": (g0 + s.green_s, g0 + s.green_s + s.yellow_s)}[state]
        a, b = max(spans[0], t0), min(spans[1], t1)
        if b > a:
            out.append((a, b))
    return out


def _save(fig, png: Path | str, pdf: Path | str, dpi: int) -> None:
    atomic_savefig(fig, png, dpi=dpi)
    atomic_savefig(fig, pdf)
    plt.close(fig)


def write_time_space(signals: Mapping[str, Any], egos: Sequence[Mapping[str, Any]],
                     png: Path | str, pdf: Path | str) -> None:
    _save(time_space_figure(signals, egos), png, pdf, dpi=150)


def _signal_bars(ax, sigs, t0: float, t1: float, shift: float, bar: float = 25.0, labels: bool = True) -> None:
    for s in sigs:
        for state, color in (("r", RED), ("g", GREEN), ("y", YELLOW)):
            spans = _spans(s, t0, t1, state)
            ax.broken_barh([(a - shift, b - a) for a, b in spans], (s.pos_m - bar / 2, bar),
                           facecolors=color, alpha=0.8, linewidth=0)
        if labels:
            ax.text(t1 - shift, s.pos_m, f" {s.name}", va="center", fontsize=7)


def fleet_time_space_figure(signals: Mapping[str, Any], vehicles: Sequence[Mapping[str, Any]]):
    """One panel per vehicle: its trajectory in the eco run (our plans) and in the normal run
    (same seed and departure) against the ego-direction signal phases; absolute simulation time.
    ``vehicles`` items: veh_id, eco and normal (DataFrames t_s, pos_m, v_mps), label."""
    sigs = [SignalTiming.from_record(r) for r in signals["intersections"]]
    n = len(vehicles)
    ncol = 3 if n > 3 else n
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.0 * ncol, 4.6 * nrow), squeeze=False)
    for j, veh in enumerate(vehicles):
        ax = axes[j // ncol, j % ncol]
        t0 = min(float(veh["normal"]["t_s"].min()), float(veh["eco"]["t_s"].min()))
        t1 = max(float(veh["normal"]["t_s"].max()), float(veh["eco"]["t_s"].max())) + 10.0
        _signal_bars(ax, sigs, t0, t1, t0)
        for key, style, label in (("normal", dict(color="0.2", lw=1.3), "normal driving"),
                                  ("eco", dict(color="tab:blue", lw=1.5, ls="--"), "eco-driving (ours)")):
            tr = veh[key]
            ax.plot(tr["t_s"] - t0, tr["pos_m"], label=label, **style)
        ax.set_title(f"{veh['veh_id']} (departs {t0:.0f} s): {veh['label']}", fontsize=9)
        ax.set_xlim(0, t1 - t0)
        ax.set_xlabel("time since departure [s]")
        ax.set_ylabel("position along the corridor [m]")
        ax.grid(alpha=0.3)
        if j == 0:
            ax.legend(loc="upper left", fontsize=8)
    for j in range(n, nrow * ncol):
        axes[j // ncol, j % ncol].axis("off")
    fig.suptitle("Eco-tagged vehicles of the base run: eco plans vs the same vehicle driving normally")
    fig.tight_layout()
    return fig


def write_fleet_time_space(signals: Mapping[str, Any], vehicles: Sequence[Mapping[str, Any]],
                           png: Path | str, pdf: Path | str) -> None:
    _save(fleet_time_space_figure(signals, vehicles), png, pdf, dpi=130)


COMPARISON_PANELS = (("traction_saving_pct", "traction energy saving vs no planning [%]"),
                     ("fuel_saving_pct", "fuel saving vs no planning, rule-based [%]"),
                     ("travel_time_change_pct", "travel time change vs no planning [%]"),
                     ("stops_per_trip", "stops per trip"),
                     ("cutins_per_trip", "cut-ins per trip"))
MODE_LABELS = {"normal": "no planning", "glosa": "SUMO GLOSA", "eco": "eco planner (ours)"}
MODE_COLORS = {"normal": "0.6", "glosa": "tab:orange", "eco": "tab:blue"}


def comparison_figure(df: pd.DataFrame):
    """Bars per population (the eco-tagged fleet, each ego) and mode for each metric of
    :data:`COMPARISON_PANELS` (the rows of ``eco_comparison.csv``)."""
    pops = [("eco_tagged", "")] + [("ego", b) for b in sorted(df.loc[df["population"] == "ego", "bin"].unique())]
    fig, axes = plt.subplots(1, len(COMPARISON_PANELS), figsize=(4.0 * len(COMPARISON_PANELS), 4.2))
    width = 0.26
    for ax, (col, title) in zip(axes, COMPARISON_PANELS):
        for i, mode in enumerate(("normal", "glosa", "eco")):
            xs, ys = [], []
            for p, (pop, b) in enumerate(pops):
                r = df[(df["population"] == pop) & (df["bin"].astype(str) == str(b)) & (df["mode"] == mode)]
                if len(r):
                    xs.append(p + (i - 1) * width)
                    ys.append(float(r[col].iloc[0]))
            ax.bar(xs, ys, width, color=MODE_COLORS[mode], label=MODE_LABELS[mode])
        ax.set_xticks(range(len(pops)))
        ax.set_xticklabels(["50 eco-tagged" if pop == "eco_tagged" else f"ego bin {b}" for pop, b in pops],
                           fontsize=8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.suptitle("Eco-driving: our planner vs SUMO's GLOSA device vs no planning (same traffic, same seed)")
    fig.tight_layout()
    return fig


def write_comparison(df: pd.DataFrame, png: Path | str, pdf: Path | str | None) -> None:
    fig = comparison_figure(df)
    atomic_savefig(fig, png, dpi=130)
    if pdf is not None:
        atomic_savefig(fig, pdf)
    plt.close(fig)
