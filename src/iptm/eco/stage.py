"""Stage entry points called by the thin workflow scripts (read inputs, run, write outputs)."""
from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from iptm.config.schema import Groups
from iptm.eco.config import EcoConfig
from iptm.eco.experiments import run_egos, run_mode
from iptm.io import atomic_write_json, atomic_write_parquet, read_parquet
from iptm.traffic.config import TrafficConfig
from iptm.vehicle.params import VehicleParams

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EcoSetup(Groups):
    """The eco stage's typed config, built once by its script (``EcoSetup.from_config(sm.params)``):
    the corridor's traffic and the eco-driving settings; the vehicle for the following report."""
    traffic: TrafficConfig
    eco: EcoConfig
    vehicle: VehicleParams | None = None


def compare_run(setup: EcoSetup, mode: str, network_dir: Path | str,
                signals_json: Path | str, out_traj: Path | str, out_summary: Path | str,
                out_queue_est: Path | str, out_queue_xml: Path | str,
                sumo_log: Path | str | None = None,
                out_observations: Path | str | None = None,
                out_leader: Path | str | None = None) -> dict[str, Any]:
    """One run of the GLOSA comparison (mode normal / glosa / eco) with the queue estimator
    logging alongside SUMO's --queue-output and the eco-tagged vehicles observed."""
    tcfg, ecfg = setup.traffic, setup.eco
    signals = json.loads(Path(signals_json).read_text())
    Path(out_queue_xml).parent.mkdir(parents=True, exist_ok=True)
    tmp_xml = Path(str(out_queue_xml) + ".part.xml")
    res = run_mode(tcfg, network_dir, signals, ecfg, mode, queue_output=tmp_xml, sumo_log=sumo_log)
    tmp_xml.replace(out_queue_xml)
    atomic_write_parquet(res.trajectories, out_traj)
    atomic_write_parquet(res.queue_est, out_queue_est)
    if out_observations is not None:
        atomic_write_parquet(res.observations, out_observations)
    if out_leader is not None:
        if res.leader_checks is None:
            raise ValueError(f"mode {mode!r} drives nobody eco: no leader forecasts to write")
        atomic_write_parquet(res.leader_checks, out_leader)
    atomic_write_json(res.summary, out_summary)
    return res.summary


def egos(setup: EcoSetup, network_dir: Path | str, signals_json: Path | str,
         ego_jsons: Sequence[Path | str], out_trips: Sequence[Path | str],
         out_plans: Sequence[Path | str], out_summaries: Sequence[Path | str],
         out_carrier: Path | str, sumo_log: Path | str | None = None) -> dict[str, Any]:
    """Every ego's counterfactual (its eco trip, its plans in trip time, the run summary with its
    following statistics) from one run that forks each one just before its ego departs
    (:func:`iptm.eco.experiments.run_egos`); ``out_carrier``: that run's summary (its cost)."""
    tcfg, ecfg = setup.traffic, setup.eco
    signals = json.loads(Path(signals_json).read_text())
    es = [json.loads(Path(j).read_text()) for j in ego_jsons]
    if not len(es) == len(out_trips) == len(out_plans) == len(out_summaries):
        raise ValueError(f"{len(es)} egos but {len(out_trips)} / {len(out_plans)} / {len(out_summaries)} "
                         "trip / plans / summary outputs")
    by_id = {str(e["veh_id"]): k for k, e in enumerate(es)}
    if len(by_id) != len(es):
        raise ValueError(f"an ego vehicle appears twice in {[e['veh_id'] for e in es]}")

    def write(veh_id: str, result: tuple) -> None:
        k = by_id[veh_id]
        trip, plans, summary = result
        atomic_write_parquet(trip, out_trips[k])
        atomic_write_parquet(plans, out_plans[k])
        atomic_write_json({**summary, "ego": es[k], "h_max": ecfg.planner.h_max}, out_summaries[k])

    carrier = run_egos(tcfg, network_dir, signals, ecfg,
                       [(str(e["veh_id"]), float(e["depart_s"])) for e in es], write, sumo_log=sumo_log)
    atomic_write_json(carrier, out_carrier)
    return carrier


def leader_error_table(checks: pd.DataFrame) -> pd.DataFrame:
    """Error of the leader forecasts (displacement and speed h s ahead, forecast minus what the
    leader did) of the IDM platoon predictor and of the legacy one, over every checked leader
    still on the route h s later; also split by whether the leader was standing (queued)."""
    from iptm.eco.sumo_hook import LEADER_HORIZONS

    rows = []
    for scope, sub in (("all", checks), ("queued", checks[checks["leader_queued"]]),
                       ("moving", checks[~checks["leader_queued"]])):
        for model in ("idm", "legacy"):
            for h in LEADER_HORIZONS:
                act_x, act_v = sub[f"actual_dx_m_{h}s"].to_numpy(float), sub[f"actual_v_mps_{h}s"].to_numpy(float)
                ok = np.isfinite(act_x)
                ex = sub[f"{model}_dx_m_{h}s"].to_numpy(float)[ok] - act_x[ok]
                ev = sub[f"{model}_v_mps_{h}s"].to_numpy(float)[ok] - act_v[ok]
                rows.append({"scope": scope, "model": model, "horizon_s": h, "n": int(ok.sum()),
                             "dx_bias_m": float(np.mean(ex)) if ex.size else np.nan,
                             "dx_median_m": float(np.median(ex)) if ex.size else np.nan,
                             "dx_rmse_m": float(np.sqrt(np.mean(ex ** 2))) if ex.size else np.nan,
                             "dx_mae_m": float(np.mean(np.abs(ex))) if ex.size else np.nan,
                             "v_bias_mps": float(np.mean(ev)) if ev.size else np.nan,
                             "v_rmse_mps": float(np.sqrt(np.mean(ev ** 2))) if ev.size else np.nan})
    return pd.DataFrame(rows)


def following_report(setup: EcoSetup, obs_eco: Path | str,
                     obs_normal: Path | str, leader_checks: Path | str, traj_eco: Path | str,
                     traj_normal: Path | str, route_length_m: float, egos: Sequence[Mapping[str, str]],
                     out_csv: Path | str, out_ego_csv: Path | str, out_leader_csv: Path | str) -> pd.DataFrame:
    """``eco_following.csv``: per eco vehicle of the base run and for the fleet, off-plan shares
    (both directions), plan errors 5 / 10 / 20 s ahead, and against its normal-run self travel
    time, stops, traction, slow time while not queued, cut-ins, smoothness
    (:func:`iptm.eco.following.following_table`); ``eco_following_egos.csv``: the same for each
    ego from its counterfactual run, plus the MPC's eco short-range ("exact") preview error (the
    recorded plan, eco_plans.parquet, k = 5 / 10 / 20, against the driven trip_eco);
    ``eco_leader_error.csv``: the leader predictor's error (:func:`leader_error_table`)."""
    from iptm.eco.following import HORIZONS, following_table, smoothness
    from iptm.io import atomic_write_text

    tcfg, ecfg, vp = setup.traffic, setup.eco, setup.vehicle
    if vp is None:
        raise ValueError("following_report: the eco setup has no vehicle group (EcoSetup.from_config "
                         "of a config with traffic, eco and vehicle)")
    tab = following_table(read_parquet(obs_eco), read_parquet(obs_normal), read_parquet(traj_eco),
                          read_parquet(traj_normal), vp, tcfg.car_following, ecfg.metrics, route_length_m)
    atomic_write_text(tab.to_csv(index=False, float_format="%.4g"), out_csv)
    lead = leader_error_table(read_parquet(leader_checks))
    atomic_write_text(lead.to_csv(index=False, float_format="%.4g"), out_leader_csv)
    rows = []
    for eg in egos:
        e = json.loads(Path(eg["ego_json"]).read_text())
        summ = json.loads(Path(eg["summary"]).read_text())
        plans = read_parquet(eg["plans"])
        trip = read_parquet(eg["trip_eco"])
        normal = read_parquet(eg["trip_normal"])
        drv = trip.set_index("t_s")["v_mps"]
        row = {"bin": int(e["bin"]), "veh_id": e["veh_id"], **summ.get("ego_following", {}),
               "travel_time_eco_s": float(trip["t_s"].iloc[-1]), "travel_time_normal_s": float(normal["t_s"].iloc[-1])}
        row["travel_time_change_pct"] = 100.0 * (row["travel_time_eco_s"] / row["travel_time_normal_s"] - 1.0)
        for k in HORIZONS:
            pk = plans[plans["k"] == k]
            truth = drv.reindex(pk["t_s"].to_numpy() + k).to_numpy()
            err = pk["v_mps"].to_numpy() - truth
            err = err[~np.isnan(err)]
            row[f"mpc_eco_preview_rmse_{k}s_mps"] = float(np.sqrt(np.mean(err ** 2))) if err.size else np.nan
            row[f"mpc_eco_preview_maxerr_{k}s_mps"] = float(np.max(np.abs(err))) if err.size else np.nan
        for name, tr in (("eco", trip), ("normal", normal)):
            sm = smoothness(tr["v_mps"].to_numpy())
            row[f"accel_sign_changes_{name}"] = sm["accel_sign_changes"]
            row[f"rms_jerk_{name}_mps3"] = sm["rms_jerk_mps3"]
        rows.append(row)
    ego_tab = pd.DataFrame(rows)
    atomic_write_text(ego_tab.to_csv(index=False, float_format="%.4g"), out_ego_csv)
    fl = tab[tab["veh_id"] == "FLEET"].iloc[0]
    log.info("eco following, fleet: traction saving %.1f %%, travel time %+.1f %%, off the plan %.2f %% of "
             "steps (below %.2f, above %.2f), plan RMSE 5 / 10 / 20 s %.2f / %.2f / %.2f m/s",
             fl["traction_saving_pct"], fl["travel_time_change_pct"], 100 * fl["off_plan_share"],
             100 * fl["held_below_share"], 100 * fl["held_above_share"], fl["plan_rmse_5s_mps"],
             fl["plan_rmse_10s_mps"], fl["plan_rmse_20s_mps"])
    log.info("leader predictor error:\n%s", lead.round(3).to_string(index=False))
    log.info("egos:\n%s", ego_tab.round(3).to_string(index=False))
    return tab


def fleet_figure_vehicles(following_csv: Path | str, traj_eco: Path | str, traj_normal: Path | str,
                          n: int) -> list[dict[str, Any]]:
    """``n`` eco-tagged vehicles for the fleet time-space figure: those at evenly spaced quantiles
    (lowest to highest) of the travel-time change against their normal selves, among the complete
    trips of eco_following.csv; their trajectories in both runs."""
    tab = pd.read_csv(following_csv)
    tab = tab[(tab["veh_id"] != "FLEET") & tab["complete"].astype(bool)].sort_values(
        ["travel_time_change_pct", "veh_id"]).reset_index(drop=True)
    if tab.empty:
        raise ValueError(f"{following_csv} lists no complete eco trip to draw")
    idx = sorted({int(round(q * (len(tab) - 1))) for q in np.linspace(0.0, 1.0, min(n, len(tab)))})
    te, tn = read_parquet(traj_eco), read_parquet(traj_normal)
    out = []
    for i in idx:
        r = tab.iloc[i]
        vid = str(r["veh_id"])
        out.append({"veh_id": vid,
                    "eco": te[te["veh_id"] == vid].sort_values("t_s")[["t_s", "pos_m", "v_mps"]],
                    "normal": tn[tn["veh_id"] == vid].sort_values("t_s")[["t_s", "pos_m", "v_mps"]],
                    "label": (f"time {r['travel_time_change_pct']:+.0f} %, traction "
                              f"{-r['traction_saving_pct']:+.0f} %, stops {r['stops_normal']:.0f} -> "
                              f"{r['stops_eco']:.0f}")})
    return out
