"""Realism report of the simulated corridor (issue 11): is it the PM-peak arterial it should be?

Nothing here feeds back into the simulation or is tuned toward the paper's results.

* Per signal and lane group (every approach: westbound = ego direction, eastbound, side legs;
  through+right lanes and the left bay): the 4-5 PM flow and the design flow, the green, the
  capacity ``s g / C N`` (permitted lefts: HCM filtering saturation flow), v/c at both flows, and
  the HCM control delay (uniform + incremental, pretimed) with its level of service; from SUMO's
  ``--queue-output`` of the base run the mean and 95th-percentile queue of the lane group (max over
  its lanes per sample, the bay's queue plus the queue on the edge upstream of the bay).
* For the ego direction's through vehicles, measured in SUMO per signal: control delay (time in
  the signal's segment, midpoint to midpoint between signals, minus its length at the speed limit),
  level of service from it, stops per vehicle, standstill time.
* Per arrival bin at signal 1 (paper Remark 3): per signal the stops per vehicle and mean
  standstill, and the bin's mean travel time.
* Gridlock watch: the insertion backlog (vehicles due but not yet inserted) and teleports.
"""
from __future__ import annotations

import logging
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from iptm.traffic.config import TrafficConfig
from iptm.traffic.timing import (hcm_delay_s, level_of_service, movement_flows, permitted_left_sat_vph,
                                 signal_plan)

log = logging.getLogger(__name__)

APPROACH_NAMES = {"ego": "westbound (ego)", "opp": "eastbound", "L": "side left of ego",
                  "R": "side right of ego"}


def _approach_edges(k: int, app: str) -> tuple[str, str]:
    """(upstream edge, bay edge) of approach ``app`` at intersection ``k`` (1-based)."""
    if app == "ego":
        return f"ego_{k - 1}", f"ego_{k - 1}_bay"
    if app == "opp":
        return f"opp_{k}", f"opp_{k}_bay"
    return f"J{k}_{app}_in", f"J{k}_{app}_in_bay"


def lane_groups(cfg: TrafficConfig, net_file: Path | str | None = None) -> pd.DataFrame:
    """Analytic lane-group table: flows, greens, capacity, v/c, HCM delay and LOS. Through and
    right lanes are rated lane by lane as the network is built (:func:`iptm.traffic.movements.lane_use`,
    :func:`iptm.traffic.timing.lane_flow_ratio`): the group's v/c is its critical lane's."""
    from iptm.traffic.movements import lane_use
    from iptm.traffic.timing import lane_flow_ratio

    tm = cfg.timing
    plan = signal_plan(cfg)
    fl_peak = movement_flows(cfg)
    fl_des = movement_flows(cfg, plan.design_factor)
    c = cfg.cycle_s
    s = tm.sat_flow_vphpl
    rows = []
    for k, (inter, p) in enumerate(zip(cfg.intersections, plan.intersections)):
        legs = {"L": inter.side_left, "R": inter.side_right}
        lead_leg = p.side_mode[-1] if p.side_mode in ("lead_L", "lead_R") else None
        for app in ("ego", "opp", "L", "R"):
            if app in legs and legs[app] is None:
                continue
            use = lane_use(cfg, k, app)
            if app == "ego":
                g_thr = p.ego_green()[1]
            elif app == "opp":
                g_thr = p.opp_green()[1]
            elif p.side_mode == "split":
                g_thr = p.side_greens_s[list(p.side_legs).index(app)]
            elif lead_leg is not None:
                g_thr = sum(p.side_greens_s) if app == lead_leg else p.side_greens_s[1]
            else:
                g_thr = p.side_greens_s[0]
            other = {"ego": "opp", "opp": "ego", "L": "R", "R": "L"}[app]
            for grp in ("through+right", "left"):
                vp = fl_peak[k][app]
                vd = fl_des[k][app]
                if grp == "left":
                    q_peak, q_des = vp["left"], vd["left"]
                    if q_peak <= 0:
                        continue
                    n_l = max(1, sum("l" in u for u in use))
                    v_opp = fl_peak[k][other]["through"] + fl_peak[k][other]["right"]
                    s_perm = permitted_left_sat_vph(v_opp, tm.left_critical_headway_s, tm.left_followup_headway_s)
                    s_prot = s * tm.protected_left_factor
                    if app in ("ego", "opp") and ((app == "ego" and p.lead in ("ego_lead", "dual_lead"))
                                                  or (app == "opp" and p.lead in ("opposite_lead", "dual_lead"))):
                        cap = n_l * (s_prot * p.lead_s + s_perm * p.main_green_s) / c
                        g = p.lead_s + p.main_green_s
                        ctrl = "protected lead + permitted"
                    elif app in ("L", "R") and p.side_mode == "split":
                        cap = n_l * s_prot * g_thr / c
                        g = g_thr
                        ctrl = "protected (split)"
                    elif app == lead_leg:
                        cap = n_l * (s_prot * p.side_greens_s[0] + s_perm * p.side_greens_s[1]) / c
                        g = g_thr
                        ctrl = "protected lead + permitted"
                    else:
                        g = p.main_green_s if app in ("ego", "opp") else g_thr
                        cap = n_l * s_perm * g / c
                        ctrl = "permitted"
                    n_lanes = n_l
                else:
                    q_peak = vp["through"] + vp["right"]
                    q_des = vd["through"] + vd["right"]
                    if q_peak <= 0:
                        continue
                    y = lane_flow_ratio(use, vp, s, tm.right_turn_equivalent)
                    cap = q_peak * g_thr / (c * y) if y > 0 else np.inf
                    g = g_thr
                    ctrl = "through (lane by lane)"
                    n_lanes = sum(bool(set(u) & {"s", "r"}) for u in use)
                x_peak, x_des = q_peak / cap, q_des / cap
                d = hcm_delay_s(c, g, x_peak, cap)
                rows.append({"signal": inter.name, "index": k + 1, "approach": APPROACH_NAMES[app],
                             "app": app, "group": grp, "control": ctrl, "lanes": n_lanes,
                             "lane_use": " ".join(use),
                             "flow_4_5pm_vph": round(q_peak, 1), "flow_design_vph": round(q_des, 1),
                             "green_s": g, "capacity_vph": round(cap, 1),
                             "vc_4_5pm": round(x_peak, 3), "vc_design": round(x_des, 3),
                             "hcm_delay_s": round(d, 1), "hcm_los": level_of_service(d, x_peak)})
    return pd.DataFrame(rows)


def _group_lanes(net: Any, edge_id: str) -> dict[str, list[str]]:
    """Lanes of an approach edge by lane group: 'left' if every connection is a left turn."""
    out: dict[str, list[str]] = {"through+right": [], "left": []}
    try:
        edge = net.getEdge(edge_id)
    except KeyError:
        return out
    for lane in edge.getLanes():
        dirs = {c.getDirection() for c in lane.getOutgoing()}
        grp = "left" if dirs and dirs <= {"l", "L", "t"} else "through+right"
        out[grp].append(lane.getID())
    return out


def measured_queues(cfg: TrafficConfig, net_file: Path | str, queue_xml: Path | str,
                    t_from_s: float = 0.0) -> pd.DataFrame:
    """Mean and 95th-percentile queue (m) per lane group from SUMO's --queue-output."""
    import sumolib

    net = sumolib.net.readNet(str(net_file))
    groups: dict[tuple[int, str, str], tuple[list[str], list[str]]] = {}
    for k in range(1, len(cfg.intersections) + 1):
        for app in ("ego", "opp", "L", "R"):
            up, bay = _approach_edges(k, app)
            gb = _group_lanes(net, bay)
            if not any(gb.values()):
                continue
            upl = [ln.getID() for ln in net.getEdge(up).getLanes()] if net.hasEdge(up) else []
            for grp, lanes in gb.items():
                if lanes:
                    groups[(k, app, grp)] = (lanes, upl if grp == "through+right" else [])
    want = {ln for a, b in groups.values() for ln in a + b}
    times: list[float] = []
    cur: dict[str, float] = {}
    samples: dict[tuple, list[float]] = {g: [] for g in groups}
    for _, el in ET.iterparse(str(queue_xml), events=("end",)):
        if el.tag == "lane":
            lid = el.get("id")
            if lid in want:
                cur[lid] = max(cur.get(lid, 0.0), float(el.get("queueing_length")))
        elif el.tag == "data":
            t = float(el.get("timestep"))
            if t >= t_from_s:
                times.append(t)
                for g, (bay_l, up_l) in groups.items():
                    qb = max((cur.get(x, 0.0) for x in bay_l), default=0.0)
                    qu = max((cur.get(x, 0.0) for x in up_l), default=0.0)
                    samples[g].append(qb + qu)
            cur = {}
            el.clear()
    rows = []
    for (k, app, grp), q in samples.items():
        a = np.asarray(q) if q else np.zeros(1)
        rows.append({"index": k, "app": app, "group": grp, "queue_mean_m": round(float(a.mean()), 1),
                     "queue_p95_m": round(float(np.percentile(a, 95)), 1),
                     "queue_max_m": round(float(a.max()), 1)})
    return pd.DataFrame(rows)


def _segments(signals: dict) -> list[tuple[float, float]]:
    pos = [float(s["pos_m"]) for s in signals["intersections"]]
    end = float(signals["route_length_m"])
    mids = [0.0] + [(a + b) / 2 for a, b in zip(pos, pos[1:])] + [end]
    return list(zip(mids[:-1], mids[1:]))


def _stops_in(v: np.ndarray, stop_v: float, release_v: float, moving0: bool) -> tuple[int, bool]:
    n, moving = 0, moving0
    for x in v:
        if moving and x < stop_v:
            n += 1
            moving = False
        elif not moving and x > release_v:
            moving = True
    return n, moving


def per_vehicle_signal_stats(trip_map: dict[str, pd.DataFrame], signals: dict, v_free_mps: float,
                             stop_v: float, release_v: float) -> pd.DataFrame:
    """Per through vehicle and signal: delay in the signal's segment, stops, standstill time."""
    segs = _segments(signals)
    rows = []
    for vid, tr in trip_map.items():
        x = tr["pos_m"].to_numpy()
        v = tr["v_mps"].to_numpy()
        t = tr["t_rel_s"].to_numpy()
        dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
        moving = False
        for k, (a, b) in enumerate(segs):
            m = (x >= a) & (x < b)
            if not m.any():
                continue
            ta = float(np.interp(a, x, t)) if x[0] <= a else float(t[0])
            tb = float(np.interp(b, x, t)) if x[-1] >= b else float(t[m][-1])
            n_st, moving = _stops_in(v[m], stop_v, release_v, moving)
            rows.append((vid, k + 1, tb - ta - (min(b, x[-1]) - max(a, x[0])) / v_free_mps, n_st,
                         float(np.sum(v[m] < stop_v) * dt)))
    return pd.DataFrame(rows, columns=["veh_id", "index", "delay_s", "stops", "standstill_s"])


def realism_tables(cfg: TrafficConfig, signals: dict, trip_map: dict[str, pd.DataFrame],
                   arrivals: pd.DataFrame, net_file: Path | str, queue_xml: Path | str,
                   summary: dict, stop_v: float, release_v: float) -> dict[str, pd.DataFrame]:
    lg = lane_groups(cfg)
    q = measured_queues(cfg, net_file, queue_xml)
    lg = lg.merge(q, on=["index", "app", "group"], how="left")
    pv = per_vehicle_signal_stats(trip_map, signals, cfg.speed_limit_mps, stop_v, release_v)
    ego_meas = pv.groupby("index").agg(delay_s=("delay_s", "mean"), stops_per_veh=("stops", "mean"),
                                       standstill_s=("standstill_s", "mean"),
                                       share_stopping=("stops", lambda s: float(np.mean(s > 0)))).reset_index()
    ego_meas["los_measured"] = [level_of_service(d) for d in ego_meas["delay_s"]]
    names = {i + 1: s["name"] for i, s in enumerate(signals["intersections"])}
    ego_meas.insert(1, "signal", ego_meas["index"].map(names))
    lg = lg.merge(ego_meas[["index", "delay_s", "los_measured"]].assign(app="ego", group="through+right")
                  .rename(columns={"delay_s": "sim_delay_s", "los_measured": "sim_los"}),
                  on=["index", "app", "group"], how="left")
    b = pv.merge(arrivals[["veh_id", "bin"]], on="veh_id")
    per_bin = b.groupby(["bin", "index"]).agg(n=("veh_id", "nunique"), stops_per_veh=("stops", "mean"),
                                              standstill_s=("standstill_s", "mean"),
                                              delay_s=("delay_s", "mean")).reset_index()
    tt = pd.DataFrame([(vid, float(tr["t_rel_s"].iloc[-1])) for vid, tr in trip_map.items()],
                      columns=["veh_id", "travel_time_s"]).merge(arrivals[["veh_id", "bin"]], on="veh_id")
    per_bin = per_bin.merge(tt.groupby("bin")["travel_time_s"].mean().rename("travel_time_s_mean")
                            .reset_index(), on="bin")
    per_bin["signal"] = per_bin["index"].map(names)
    grid = pd.DataFrame({"t_s": [r[0] for r in summary.get("backlog_series", [])],
                         "pending": [r[1] for r in summary.get("backlog_series", [])],
                         "running": [r[2] for r in summary.get("backlog_series", [])]})
    return {"lane_groups": lg, "ego_signals": ego_meas, "bins": per_bin, "backlog": grid}


def remark3_table(signals: dict, bins: pd.DataFrame, trip_map: dict[str, pd.DataFrame],
                  arrivals: pd.DataFrame) -> pd.DataFrame:
    """Paper Remark 3 at signal 1: bin 1 stops ~20 s around t = 20-40 s, bin 2 a few seconds,
    bin 3 slows only, bin 4 on not even slowing; ours per bin: share stopping, standstill, the
    lowest speed near signal 1 (median over members) and the westbound effective red."""
    paper = {1: "stops ~20 s (t = 20-40 s)", 2: "stops a few seconds", 3: "slows down, no stop",
             4: "no slow-down", 5: "no slow-down", 6: "no slow-down", 7: "no slow-down",
             8: "no slow-down", 9: "no slow-down", 10: "no slow-down"}
    s1 = signals["intersections"][0]
    x1 = float(s1["pos_m"])
    vmin = []
    for vid, tr in trip_map.items():
        m = (tr["pos_m"] > x1 - 200) & (tr["pos_m"] < x1 + 20)
        vmin.append((vid, float(tr.loc[m, "v_mps"].min()) if m.any() else np.nan))
    vm = pd.DataFrame(vmin, columns=["veh_id", "v_min_mps"]).merge(arrivals[["veh_id", "bin"]], on="veh_id")
    b1 = bins[bins["index"] == 1].set_index("bin")
    rows = []
    eff_red = float(s1["cycle_s"]) - float(s1["green_s"])
    for b in range(1, 11):
        if b not in b1.index:
            continue
        g = vm[vm["bin"] == b]
        rows.append({"bin": b, "paper_remark3": paper[b], "n": int(b1.loc[b, "n"]),
                     "stops_per_veh": round(float(b1.loc[b, "stops_per_veh"]), 3),
                     "standstill_s_mean": round(float(b1.loc[b, "standstill_s"]), 1),
                     "v_min_median_mps": round(float(g["v_min_mps"].median()), 2),
                     "westbound_effective_red_s": eff_red})
    return pd.DataFrame(rows)


def realism_figure(tables: dict[str, pd.DataFrame], png: Path | str, pdf: Path | str, note: str = "") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lg = tables["lane_groups"]
    fig, ax = plt.subplots(1, 3, figsize=(17, 5.2))
    lab = [f"{r.signal[:6]} {r.app} {'L' if r.group == 'left' else 'T'}" for r in lg.itertuples()]
    col = {"ego": "tab:blue", "opp": "tab:orange", "L": "tab:green", "R": "tab:olive"}
    ax[0].barh(range(len(lg)), lg["vc_4_5pm"], color=[col[a] for a in lg["app"]])
    ax[0].axvline(1.0, color="k", lw=0.8)
    ax[0].set_yticks(range(len(lg)))
    ax[0].set_yticklabels(lab, fontsize=6)
    ax[0].invert_yaxis()
    ax[0].set_xlabel("v/c at the 4-5 PM volumes (HCM capacity of the generated plan)")
    ax[0].set_title("v/c per lane group\n(blue westbound = ego, orange eastbound, green/olive side)", fontsize=9)
    b = tables["bins"].pivot(index="bin", columns="index", values="stops_per_veh")
    im = ax[1].imshow(b.to_numpy(), aspect="auto", cmap="viridis", vmin=0, vmax=1)
    ax[1].set_xticks(range(b.shape[1]))
    ax[1].set_xticklabels([f"S{c}" for c in b.columns])
    ax[1].set_yticks(range(b.shape[0]))
    ax[1].set_yticklabels([f"bin {i}" for i in b.index])
    for (i, j), val in np.ndenumerate(b.to_numpy()):
        ax[1].text(j, i, f"{val:.2f}", ha="center", va="center", fontsize=7, color="w" if val < 0.6 else "k")
    fig.colorbar(im, ax=ax[1], label="stops per vehicle")
    ax[1].set_title("westbound through vehicles:\nstops per vehicle at each signal, per bin", fontsize=9)
    bl = tables["backlog"]
    if len(bl):
        ax[2].plot(bl["t_s"] / 60, bl["pending"], label="insertion backlog (due, not inserted)")
        ax[2].plot(bl["t_s"] / 60, bl["running"], label="vehicles on the network")
        ax[2].legend(fontsize=8)
    ax[2].set_xlabel("simulation time (min)")
    ax[2].set_ylabel("vehicles")
    ax[2].set_title("gridlock watch" + (f"\n{note}" if note else ""), fontsize=9)
    fig.tight_layout()
    for p in (png, pdf):
        Path(p).parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(str(p) + ".tmp" + Path(p).suffix)
        fig.savefig(tmp, dpi=130)
        tmp.replace(p)
    plt.close(fig)
