"""Figure of the plant calibration (iptm.sim.calibration): ours against public data."""
from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from iptm.report.style import plt
from iptm.sim.calibration import M_PER_MILE, fastsim_bsfc_g_per_kwh, ool_bsfc_g_per_kwh
from iptm.sim.calibration_config import CalibrationConfig
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams


def _ftp_time_series(run: dict[str, Any], soak_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time, T_cl and cumulative fuel over bags 1-2, the soak and bags 3-4."""
    r12, sk, r34 = run["trace12"], run["soak"], run["trace34"]
    t12 = r12.t_s.to_numpy()
    t_end = t12[-1]
    t = np.concatenate([t12, t_end + sk.t_s.to_numpy()[1:], r34.t_s.to_numpy()[1:]])
    tcl = np.concatenate([r12.t_cl_c.to_numpy(), sk.t_cl_c.to_numpy()[1:], r34.t_cl_c.to_numpy()[1:]])
    f12 = np.concatenate([[0.0], np.cumsum(r12.fuel_gps.to_numpy()[:-1])])
    f34 = f12[-1] + np.concatenate([[0.0], np.cumsum(r34.fuel_gps.to_numpy()[:-1])])
    fuel = np.concatenate([f12, np.full(len(sk) - 1, f12[-1]), f34[1:]])
    return t, tcl, fuel


def _relative(r) -> tuple[float, float, float, float]:
    """Ours and the public range relative to the public value, and the tolerance as a relative
    half-width (a bag ratio's absolute tolerance over its public value; a bound: none)."""
    rel = r.ours / r.public - 1.0
    lo, hi = r.public_low / r.public - 1.0, r.public_high / r.public - 1.0
    if r.tolerance.endswith("%"):
        tol = float(r.tolerance.strip("+-% ")) / 100.0
    elif r.tolerance.startswith("+-"):
        tol = float(r.tolerance[2:]) / r.public
    else:
        tol = float("nan")
    return rel, lo, hi, tol


def plot_calibration(table: pd.DataFrame, runs: dict[str, Any], p: VehicleParams,
                     c: CalibrationConfig):
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    pub = c.public

    # (a) 4-bag FTP-75 at 75 F and 20 F: coolant and cumulative fuel
    a = ax[0, 0]
    a2 = a.twinx()
    for key, col, lab in (("ftp75", "tab:orange", "75 F, no heating"), ("ftp20", "tab:blue", "20 F, heating")):
        t, tcl, fuel = _ftp_time_series(runs[key], c.ftp.soak_s)
        a.plot(t, tcl, color=col, label=f"T_cl {lab}")
        a2.plot(t, fuel, color=col, ls="--", lw=1, label=f"fuel {lab}")
    a.set(title="(a) FTP-75, 4 bags (1-2, 10-min soak, 3-4), baseline", xlabel="time (s)",
          ylabel="coolant T_cl (C)")
    a2.set_ylabel("cumulative fuel (g), dashed")
    a2.spines["right"].set_visible(True)
    a.legend(loc="lower right", fontsize=7)

    # (b) warm-up of the 20 F cold start against the owners' logs
    b = ax[0, 1]
    wu = runs["warmup"]
    tr = wu["trace"]
    b.plot(tr.pos_m / M_PER_MILE, tr.t_cl_c, color="tab:blue", label="plant + baseline")
    for pk, r in wu["reference"].items():
        rt = r["trace"]
        b.plot(rt.pos_m / M_PER_MILE, rt.t_cl_c, lw=1, ls=":", label=f"engine held at {pk:g} kW")
    b.plot([pub.warmup_miles], [pub.warmup_t_cl_c], marker="^", ms=9, color="k", ls="none",
           label=f"target: >= {pub.warmup_t_cl_c:g} C at {pub.warmup_miles:g} mi (owners' logs)")
    if wu["exit_miles"] is not None:
        b.axvline(wu["exit_miles"], color="0.5", lw=0.8, ls="--", label="warm-up mode ends")
    b.set(title=f"(b) 20 F ({c.ftp.t_cold_c:g} C) cold-start UDDS, heating on", xlabel="distance (mi)",
          ylabel="coolant T_cl (C)", xlim=(0, 4))
    b.legend(fontsize=7, loc="lower right")

    # (c) every target: ours relative to public, with the public range and the tolerance
    cc = ax[0, 2]
    tg = table[table.target != ""].reset_index(drop=True)
    colors = {"fit": "tab:blue", "held_out": "tab:red", "check": "tab:green"}
    for i, r in enumerate(tg.itertuples()):
        rel, lo, hi, tol = _relative(r)
        if np.isfinite(tol):
            cc.fill_between([i - 0.3, i + 0.3], -tol, tol, color="0.85", lw=0)
        cc.plot([i, i], [lo, hi], color="k", lw=3, alpha=0.5)
        cc.plot(i, rel, "o", color=colors[r.role], ms=7)
        cc.annotate(f"{r.ours:.3g}\nvs {r.public:.3g}", (i, rel), fontsize=6, textcoords="offset points",
                    xytext=(6, -4))
    cc.axhline(0, color="k", lw=0.6)
    cc.set_xticks(range(len(tg)), [t.replace("_", "\n", 1) for t in tg.target], fontsize=6)
    for role, col in colors.items():
        cc.plot([], [], "o", color=col, label=role)
    cc.plot([], [], color="k", lw=3, alpha=0.5, label="EPA tests' range")
    cc.fill_between([], [], [], color="0.85", label="tolerance")
    cc.set(title="(c) targets: ours / public - 1 (warm-up: bound)", ylabel="relative deviation")
    cc.legend(fontsize=6, loc="lower left")

    # (d) the cold-engine multiplier alpha(T_cl) and its factors
    d = ax[1, 0]
    tt = np.linspace(-20, 100, 481)
    al = p.engine.alpha
    t_e = np.minimum(tt, al.t_warm_c)
    enrich = 1.0 + al.enrichment_per_k * (al.t_warm_c - t_e)
    total = np.asarray(m.alpha(p, tt))
    d.plot(tt, total, color="tab:red", label="alpha (fuel multiplier)")
    d.plot(tt, total / enrich, color="tab:orange", ls="--", label="cold-oil friction factor")
    d.plot(tt, enrich, color="tab:purple", ls=":", label="warm-up enrichment factor")
    for t0 in (-7.0, 24.0):
        d.annotate(f"{float(m.alpha(p, t0)):.3f}", (t0, float(m.alpha(p, t0))), fontsize=7,
                   textcoords="offset points", xytext=(4, 4))
    d.set(title="(d) cold-engine fuel multiplier alpha(T_cl)", xlabel="T_cl (C)", ylabel="factor")
    d.legend(fontsize=7)

    # (e) the production-like warm-up: the 20 F cold start's first 600 s
    e = ax[1, 1]
    w = tr[tr.t_s <= 600]
    e.plot(w.t_s, w.p_eng_w / 1e3, color="tab:blue", lw=1, label="engine power (kW)")
    e.plot(w.t_s, w.fuel_gps * 10, color="tab:red", lw=1, label="fuel rate x 10 (g/s)")
    heat = w["mode"] == "cat_heating"
    if heat.any():
        e.axvspan(w.t_s[heat].min(), w.t_s[heat].max() + 1, color="tab:orange", alpha=0.2,
                  label="catalyst heating")
    e2 = e.twinx()
    e2.plot(w.t_s, w.soc, color="k", lw=1, label="SOC")
    e2.set_ylabel("SOC")
    e2.spines["right"].set_visible(True)
    e.set(title="(e) 20 F cold start: catalyst heating, then the warm-up load", xlabel="time (s)",
          ylabel="kW, g/s x 10")
    h1, l1 = e.get_legend_handles_labels()
    h2, l2 = e2.get_legend_handles_labels()
    e.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")

    # (f) BSFC along the OOL
    f = ax[1, 2]
    pk = np.linspace(2, p.engine.p_max_w / 1e3, 200)
    f.plot(pk, ool_bsfc_g_per_kwh(p, pk), color="tab:blue", label="ours (OOL table, Willans to idle)")
    f.plot(pk, fastsim_bsfc_g_per_kwh(c, p.engine.lhv_j_per_kg, pk), color="0.5", ls="--",
           label="FASTSim 2016 Prius Two curve")
    f.axhline(3.6e9 / (pub.peak_bte * p.engine.lhv_j_per_kg), color="k", lw=0.8, ls=":",
              label=f"Toyota peak BTE {pub.peak_bte:.1%}")
    f.set(title="(f) BSFC on the operating line (no measured map obtained)", xlabel="engine power (kW)",
          ylabel="BSFC (g/kWh)", ylim=(195, 330))
    f.legend(fontsize=7)
    fig.suptitle("Plant calibration against public data: 2016 Toyota Prius plant + rule-based baseline "
                 "(EPA test car list MY2016)")
    fig.tight_layout()
    return fig
