"""The traffic stage end to end, as the workflow scripts call it (each step reads and writes the
files of docs/interfaces.md):

1. :func:`build` -> ``RES/traffic/network/`` (plain XML, ``corridor.net.xml``, demand) and
   ``RES/traffic/signals.json``;
2. :func:`simulate` -> ``RES/traffic/trajectories.parquet`` and ``RES/traffic/sim_summary.json``;
3. :func:`binning` -> ``RES/bins/arrivals.parquet``, ``RES/bins/profiles.parquet``,
   ``RES/bins/stops_intersection1.csv`` (paper Remark 3);
4. :func:`egos` -> ``RES/ego/<trip>/ego.json``, ``trip_normal.parquet``, ``forecast.parquet``
   (``<trip>``: ``bin{b}``, or ``bin{b}_q{100 q}`` with ``ego.energy_quantiles``) and the ego table
   ``RES/tables/egos.csv`` (each ego's traction energy and stops, and their percentiles in its bin).

The functions take the typed config models (``iptm.config.validate_group``, called by the workflow
scripts).
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd

from iptm.forecast.binning import (bin_profiles, complete_trajectories, forecast_for,
                                   predict_arrivals, stop_stats, trips)
from iptm.forecast.config import ForecastConfig
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.traffic.config import EgoConfig, TrafficConfig
from iptm.traffic.demand import build_demand
from iptm.traffic.ego import (candidates, choose_ego, choose_energy_egos, ego_trip, ego_trips,
                              midrank_percentile)
from iptm.traffic.network import build_network
from iptm.sim.metrics import count_stops, traction_energy_j
from iptm.traffic.simulate import StepHook, run_simulation
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)


def build(cfg: TrafficConfig, network_dir: Path | str, signals_json: Path | str) -> dict[str, Any]:
    built = build_network(cfg, network_dir)
    demand = build_demand(cfg, network_dir)
    signals = dict(built.signals)
    signals["n_through_demand"] = demand["n_through"]
    atomic_write_json(signals, signals_json)
    return signals


def simulate(cfg: TrafficConfig, network_dir: Path | str, signals_json: Path | str,
             trajectories: Path | str, summary_json: Path | str, hooks: Sequence[StepHook] = (),
             switch_to_eco: Sequence[str] = (), sumo_log: Path | str | None = None) -> dict[str, Any]:
    signals = json.loads(Path(signals_json).read_text())
    out = run_simulation(cfg, network_dir, signals, hooks=hooks, switch_to_eco=switch_to_eco,
                         sumo_log=sumo_log)
    atomic_write_parquet(out.trajectories, trajectories)
    atomic_write_json(out.summary, summary_json)
    return out.summary


def _load(trajectories: Path | str, summary_json: Path | str) -> tuple[pd.DataFrame, dict]:
    traj = pd.read_parquet(trajectories)
    summary = json.loads(Path(summary_json).read_text())
    return complete_trajectories(traj, summary["incomplete_ids"]), summary


def binning(fcfg: ForecastConfig, trajectories: Path | str, summary_json: Path | str,
            signals_json: Path | str, arrivals_out: Path | str, profiles_out: Path | str,
            stops_out: Path | str | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    traj, summary = _load(trajectories, summary_json)
    signals = json.loads(Path(signals_json).read_text())
    arrivals = predict_arrivals(traj, signals, fcfg)
    tm = trips(traj, fcfg.profile_dt_s)
    profiles = bin_profiles(tm, arrivals, fcfg, eco_ids=summary["eco_ids"])
    atomic_write_parquet(arrivals, arrivals_out)
    atomic_write_parquet(profiles, profiles_out)
    if stops_out is not None:
        st = stop_stats(tm, arrivals, float(signals["intersections"][0]["pos_m"]),
                        fcfg.stop_approach_m, fcfg.stop_speed_mps)
        atomic_write_text(st.to_csv(index=False, float_format="%.3f"), stops_out)
        log.info("stops at intersection 1 per bin (Remark 3):\n%s", st.round(2).to_string(index=False))
    counts = arrivals["bin"].value_counts().sort_index().to_dict()
    log.info("binned %d complete trips; members per bin: %s", len(arrivals), counts)
    return arrivals, profiles


EGO_TABLE_COLUMNS = ["bin", "trip", "veh_id", "depart_s", "rule", "energy_quantile", "traction_kj",
                     "stops", "traction_pct", "stops_pct", "n_members", "n_candidates"]


def _energy_stops(trip_map: Mapping[str, pd.DataFrame], ids: Sequence[str], vehicle: VehicleParams,
                  stop_speed_mps: float, stop_release_mps: float) -> pd.DataFrame:
    """traction_kj and stops of each trip (the eco comparison's definitions, iptm.sim.metrics)."""
    rows = []
    for v in ids:
        sp = trip_map[v]["v_mps"].to_numpy(float)
        rows.append({"veh_id": v, "traction_kj": traction_energy_j(vehicle, sp, 1.0) / 1e3,
                     "stops": count_stops(sp, stop_speed_mps, stop_release_mps)})
    return pd.DataFrame(rows).set_index("veh_id")


def egos(ecfg: EgoConfig, fcfg: ForecastConfig, tcfg: TrafficConfig, trajectories: Path | str,
         summary_json: Path | str, arrivals_path: Path | str, ego_root: Path | str, vp: VehicleParams,
         table_out: Path | str | None = None, *, stop_speed_mps: float, stop_release_mps: float
         ) -> dict[str, str]:
    """Choose the egos of each configured bin (one by ``ego.rule``, or one per
    ``ego.energy_quantiles``) and write their three files under ``ego_root/<trip>/``, and the ego
    table (``table_out``). Returns {trip label: veh_id}.

    The percentiles place each ego among its bin's normal-driving members (the eco-tagged ones
    drive their plans in the base run and are left out): mid-rank, so 50 = typical. Stops count
    as in the eco comparison (``eco.metrics``: ``stop_speed_mps``, ``stop_release_mps``)."""
    bad = [b for b in ecfg.bins if not 1 <= b <= fcfg.n_bins]
    if bad:
        raise ValueError(f"ego.bins {bad} outside 1..{fcfg.n_bins} (forecast.n_bins)")
    traj, summary = _load(trajectories, summary_json)
    arrivals = pd.read_parquet(arrivals_path)
    tm_prof = trips(traj, fcfg.profile_dt_s)
    tm_1hz = tm_prof if fcfg.profile_dt_s == 1.0 else trips(traj, 1.0)
    eco_ids = set(summary["eco_ids"])
    dep_of = arrivals.set_index("veh_id")["depart_s"]
    chosen: dict[str, str] = {}
    rows = []
    by_bin: dict[int, list] = {}
    for t in ego_trips(ecfg):
        by_bin.setdefault(t.bin, []).append(t)
    for b, ts in by_bin.items():
        members, cands = candidates(arrivals, b, ecfg, eco_ids, tcfg.demand_duration_s)
        normal = [v for v in members if v not in eco_ids]
        es = _energy_stops(tm_1hz, normal, vp, stop_speed_mps, stop_release_mps)
        if ts[0].quantile is None:
            vid, rule = choose_ego(tm_1hz, arrivals, b, ecfg, eco_ids, tcfg.demand_duration_s)
            picks = [(ts[0], vid, rule)]
        else:
            vids = choose_energy_egos(es.loc[cands, "traction_kj"], [t.quantile for t in ts], b)
            picks = [(t, v, f"quantile {t.quantile:g} of the candidates' traction energy")
                     for t, v in zip(ts, vids)]
        for t, vid, rule in picks:
            d = Path(ego_root) / t.label
            dep = float(dep_of[vid])
            row = {"bin": b, "trip": t.label, "veh_id": vid, "depart_s": dep, "rule": rule,
                   "energy_quantile": t.quantile, "traction_kj": float(es.loc[vid, "traction_kj"]),
                   "stops": int(es.loc[vid, "stops"]),
                   "traction_pct": midrank_percentile(es["traction_kj"].to_numpy(), es.loc[vid, "traction_kj"]),
                   "stops_pct": midrank_percentile(es["stops"].to_numpy(), es.loc[vid, "stops"]),
                   "n_members": len(normal), "n_candidates": len(cands)}
            rows.append(row)
            atomic_write_json({"veh_id": vid, "bin": b, "trip": t.label, "depart_s": dep, "rule": rule,
                               "seed": tcfg.seed, **{k: row[k] for k in EGO_TABLE_COLUMNS[5:]}},
                              d / "ego.json")
            atomic_write_parquet(ego_trip(tm_1hz, vid), d / "trip_normal.parquet")
            atomic_write_parquet(forecast_for(tm_prof, arrivals, fcfg, b, vid, summary["eco_ids"]),
                                 d / "forecast.parquet")
            chosen[t.label] = vid
            log.info("%s: ego %s (departs %.0f s, %s; traction %.0f kJ = P%.0f, %d stops = P%.0f of "
                     "%d members)", t.label, vid, dep, rule, row["traction_kj"], row["traction_pct"],
                     row["stops"], row["stops_pct"], len(normal))
    if table_out is not None:
        table = pd.DataFrame(rows, columns=EGO_TABLE_COLUMNS).round(
            {"depart_s": 1, "traction_kj": 2, "traction_pct": 2, "stops_pct": 2})
        atomic_write_text(table.to_csv(index=False), table_out)
    return chosen


def realism(tcfg: TrafficConfig, trajectories: Path | str, summary_json: Path | str, signals_json: Path | str,
            arrivals_path: Path | str, network_dir: Path | str, queue_xml: Path | str,
            out_lane_groups: Path | str, out_ego_signals: Path | str, out_bins: Path | str,
            out_remark3: Path | str, out_json: Path | str, out_png: Path | str,
            out_pdf: Path | str, *, stop_speed_mps: float, stop_release_mps: float) -> dict[str, Any]:
    """The realism report (iptm.traffic.realism): tables, Remark 3 check, figure. Stops count as
    in the eco comparison (``eco.metrics``)."""
    from iptm.traffic.realism import realism_figure, realism_tables, remark3_table

    traj, summary = _load(trajectories, summary_json)
    signals = json.loads(Path(signals_json).read_text())
    arrivals = pd.read_parquet(arrivals_path)
    tm = trips(traj, 1.0)
    tabs = realism_tables(tcfg, signals, tm, arrivals, Path(network_dir) / "corridor.net.xml", queue_xml,
                          summary, stop_speed_mps, stop_release_mps)
    r3 = remark3_table(signals, tabs["bins"], tm, arrivals)
    for df, out in ((tabs["lane_groups"], out_lane_groups), (tabs["ego_signals"], out_ego_signals),
                    (tabs["bins"], out_bins), (r3, out_remark3)):
        atomic_write_text(df.to_csv(index=False, float_format="%.4g"), out)
    info = {"bandwidth_ego_s": signals.get("bandwidth_ego_s"),
            "bandwidth_opposite_s": signals.get("bandwidth_opposite_s"),
            "n_through_demand": summary["n_through_demand"], "n_through_arrived": summary["n_through_arrived"],
            "n_teleported_all": summary.get("n_teleported_all"), "pending_max": summary.get("pending_max"),
            "n_pending_insertion_end": summary.get("n_pending_insertion_end"),
            "n_vehicles_demand": summary.get("n_vehicles_demand"),
            "pending_at_demand_end": summary.get("pending_at_demand_end"),
            "pending_at_demand_end_by_origin": summary.get("pending_at_demand_end_by_origin"),
            "uninserted_share_at_demand_end": (summary["pending_at_demand_end"] / summary["n_vehicles_demand"]
                                               if summary.get("n_vehicles_demand") and
                                               summary.get("pending_at_demand_end") is not None else None),
            "n_collisions": summary["n_collisions"], "sim_wall_s": summary.get("wall_s")}
    atomic_write_json(info, out_json)
    share = info["uninserted_share_at_demand_end"]
    note = (f"{info['pending_at_demand_end']} of {info['n_vehicles_demand']} demanded vehicles not inserted when "
            f"the demand ends ({100 * share:.2f} %)" if share is not None else "")
    realism_figure(tabs, out_png, out_pdf, note)
    log.info("realism: lane groups\n%s", tabs["lane_groups"].to_string(index=False))
    log.info("realism: ego direction per signal\n%s", tabs["ego_signals"].round(2).to_string(index=False))
    log.info("Remark 3 check at signal 1\n%s", r3.to_string(index=False))
    return info
