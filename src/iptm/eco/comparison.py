"""The eco comparison (rule eco_table): no planning / GLOSA / ours for the eco-tagged fleet and the
egos, with each trip's rule-based fuel from a closed-loop run, and the queue estimator's error.

Apart from iptm.eco.stage because it drives runs (iptm.run): the traffic simulation's rules import
the stage, and with it a controller change would rerun SUMO's simulation."""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from iptm.eco.experiments import MODES
from iptm.eco.metrics import queue_errors, read_queue_output, trip_metrics
from iptm.eco.stage import EcoSetup
from iptm.io import atomic_write_json, read_parquet

log = logging.getLogger(__name__)


def _fuel(cfg: Mapping[str, Any], trip_label: str, drive: str, trace: pd.DataFrame) -> dict[str, float]:
    """Fuel of one trip with the rule-based baseline (Case I / II of the paper), raw and SOC-corrected."""
    from iptm.run.setup import run_setup
    from iptm.run.execute import execute_run
    from iptm.run.spec import RunSpec

    tr = pd.DataFrame({"t_s": trace["t_s"].to_numpy(float) - float(trace["t_s"].iloc[0]),
                       "pos_m": trace["pos_m"].to_numpy(float), "v_mps": trace["v_mps"].to_numpy(float)})
    spec = RunSpec(trip=trip_label, drive=drive, controller="rule")  # type: ignore[arg-type]
    r = execute_run(run_setup(spec, cfg), tr)
    return {"fuel_g": float(r.summary["fuel_g"]), "fuel_corr_g": float(r.summary["fuel_corr_g"])}


COMPARISON_METRICS = ("travel_time_s", "stops_per_trip", "traction_kj", "fuel_corr_g", "cutins_per_trip",
                      "slow_not_queued_s")


def comparison_tables(setup: EcoSetup, plant_cfg: Mapping[str, Any],
                      runs: Mapping[str, Mapping[str, str]], egos: Sequence[Mapping[str, str]],
                      route_length_m: float, out_csv: Path | str, out_queue_csv: Path | str,
                      out_json: Path | str) -> pd.DataFrame:
    """The eco-tagged vehicles under no planning / SUMO's GLOSA device / our planner, and each
    ego (normal vs eco): travel time, stops, traction energy, fuel with the rule-based baseline
    (Cases I / II), cut-ins and slow time while not queued, with the savings against no planning;
    the fleet rows take the vehicles whose trips are complete in every mode. Queue-estimator error
    per run. ``setup``: the traffic, eco and vehicle groups; ``plant_cfg`` holds the groups a
    rule-based run needs (vehicle, conditions, constraints, plant, baseline), which
    :func:`iptm.run.setup.run_setup` makes each run's typed config of; ``runs[mode]`` has keys
    trajectories, summary, queue_est, queue_xml, observations; each ``egos`` item has ego_json,
    trip_normal, trip_eco, summary."""
    from iptm.eco.following import count_cutins, slow_not_queued
    from iptm.io import atomic_write_text

    tcfg, ecfg, vp = setup.traffic, setup.eco, setup.vehicle
    if vp is None:
        raise ValueError("comparison_tables: the eco setup has no vehicle group")
    cf, m = tcfg.car_following, ecfg.metrics
    per_mode: dict[str, pd.DataFrame] = {}
    qrows, summ = [], {}
    for mode in MODES:
        r = runs[mode]
        summ[mode] = json.loads(Path(r["summary"]).read_text())
        traj = read_parquet(r["trajectories"])
        obs = read_parquet(r["observations"])
        ids = sorted(summ[mode]["eco_ids"])
        tm = trip_metrics(traj, vp, route_length_m, m.stop_speed_mps, m.stop_release_mps, ids).set_index("veh_id")
        tm["cutins"] = [count_cutins(obs[obs["veh_id"] == v], m.cutin_gap_m) for v in tm.index]
        tm["slow_not_queued_s"] = [slow_not_queued(obs[obs["veh_id"] == v], cf, m.slow_speed_mps, m.queued_gap_m)
                                   for v in tm.index]
        per_mode[mode] = tm
        est = read_parquet(r["queue_est"])
        truth = read_queue_output(r["queue_xml"], est["lane_id"].unique())
        qrows.append({"mode": mode, **queue_errors(est, truth)})
    common = sorted(set.intersection(*(set(t.index[t["complete"]]) for t in per_mode.values())))
    drive = {"normal": "normal", "glosa": "eco", "eco": "eco"}
    rows = []
    for mode in MODES:
        tm = per_mode[mode].loc[common]
        traj = read_parquet(runs[mode]["trajectories"])
        fuel = pd.DataFrame([_fuel(plant_cfg, v, drive[mode], traj[traj["veh_id"] == v].sort_values("t_s"))
                             for v in common], index=common)
        rows.append({"population": "eco_tagged", "bin": "", "mode": mode, "n_trips": len(common),
                     "travel_time_s": tm["travel_time_s"].mean(), "stops_per_trip": tm["stops"].mean(),
                     "traction_kj": tm["traction_kj"].mean(),
                     "traction_kwh_per_100km": tm["traction_kwh_per_100km"].mean(),
                     "fuel_g": fuel["fuel_g"].mean(), "fuel_corr_g": fuel["fuel_corr_g"].mean(),
                     "cutins_per_trip": tm["cutins"].mean(), "slow_not_queued_s": tm["slow_not_queued_s"].mean(),
                     "sim_wall_s": summ[mode].get("wall_s", np.nan),
                     "plan_wall_s": summ[mode].get("eco_plan_wall_s", np.nan)})
    for eg in egos:
        e = json.loads(Path(eg["ego_json"]).read_text())
        es = json.loads(Path(eg["summary"]).read_text()).get("ego_following", {})
        for mode, key in (("normal", "trip_normal"), ("eco", "trip_eco")):
            tr = read_parquet(eg[key], ["t_s", "pos_m", "v_mps"]).assign(veh_id=e["veh_id"])
            t = trip_metrics(tr, vp, route_length_m, m.stop_speed_mps, m.stop_release_mps).iloc[0]
            f = _fuel(plant_cfg, str(e.get("trip", f"bin{e['bin']}")), mode, tr)
            rows.append({"population": "ego", "bin": int(e["bin"]), "mode": mode, "n_trips": 1,
                         "travel_time_s": t["travel_time_s"], "stops_per_trip": float(t["stops"]),
                         "traction_kj": t["traction_kj"], "traction_kwh_per_100km": t["traction_kwh_per_100km"],
                         "fuel_g": f["fuel_g"], "fuel_corr_g": f["fuel_corr_g"],
                         "cutins_per_trip": float(es.get("cutins", np.nan)) if mode == "eco" else np.nan,
                         "slow_not_queued_s": float(es.get("slow_not_queued_s", np.nan)) if mode == "eco" else np.nan,
                         "sim_wall_s": np.nan, "plan_wall_s": np.nan})
    df = pd.DataFrame(rows)
    for _, g in df.groupby(["population", "bin"], sort=False):
        base = g[g["mode"] == "normal"].iloc[0]
        for col, name in (("traction_kj", "traction_saving_pct"), ("fuel_corr_g", "fuel_saving_pct")):
            df.loc[g.index, name] = 100.0 * (1.0 - g[col] / base[col])
        df.loc[g.index, "travel_time_change_pct"] = 100.0 * (g["travel_time_s"] / base["travel_time_s"] - 1.0)
    q = pd.DataFrame(qrows)
    atomic_write_text(df.to_csv(index=False, float_format="%.4g"), out_csv)
    atomic_write_text(q.to_csv(index=False, float_format="%.4g"), out_queue_csv)
    atomic_write_json({"trips": df.to_dict(orient="records"), "queue": q.to_dict(orient="records"),
                       "common_ids": common}, out_json)
    log.info("eco comparison:\n%s", df.round(2).to_string(index=False))
    return df
