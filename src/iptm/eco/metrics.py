"""Per-trip metrics of 1 Hz trajectories: travel time, stops, traction energy; and the queue
estimator's error against SUMO's ``--queue-output``."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd

from iptm.sim.metrics import count_stops, traction_energy_j
from iptm.vehicle.params import VehicleParams


def trip_metrics(traj: pd.DataFrame, vp: VehicleParams, route_length_m: float, stop_speed_mps: float,
                 release_mps: float, veh_ids: Iterable[str] | None = None,
                 complete_tol_m: float = 30.0) -> pd.DataFrame:
    """One row per vehicle of a trajectory table (veh_id, t_s, pos_m, v_mps): travel time,
    stops, traction energy (kJ and kWh/100 km), distance, and whether the trip is complete (it
    ends within ``complete_tol_m`` of the route end)."""
    df = traj if veh_ids is None else traj[traj["veh_id"].isin(set(veh_ids))]
    rows = []
    for vid, g in df.sort_values(["veh_id", "t_s"]).groupby("veh_id", sort=True):
        t = g["t_s"].to_numpy(float)
        v = g["v_mps"].to_numpy(float)
        x = g["pos_m"].to_numpy(float)
        dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
        e = traction_energy_j(vp, v, dt)
        dist = float(x[-1] - x[0]) if x.size else 0.0
        rows.append({"veh_id": str(vid), "travel_time_s": float(t[-1] - t[0]) if t.size else 0.0,
                     "stops": count_stops(v, stop_speed_mps, release_mps),
                     "traction_kj": e / 1e3, "distance_m": dist,
                     "traction_kwh_per_100km": (e / 3.6e6) / (dist / 1e5) if dist > 0 else np.nan,
                     "complete": bool(x.size and x[-1] >= route_length_m - complete_tol_m)})
    return pd.DataFrame(rows)


def read_queue_output(path: Path | str, lane_ids: Iterable[str]) -> pd.DataFrame:
    """Parse SUMO's ``--queue-output`` XML into (t_s, lane_id, q_true_m) for ``lane_ids``
    (``queueing_length``: stop line to the back of the farthest waiting vehicle). SUMO writes a
    lane only when its queue exceeds 1 m; a lane missing at a written timestep is a zero queue."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"queue output {path} is missing (run SUMO with --queue-output)")
    want = set(lane_ids)
    times: list[float] = []
    rows: list[tuple[float, str, float]] = []
    pending: list[tuple[str, float]] = []
    for _, el in ET.iterparse(path, events=("end",)):
        if el.tag == "lane":
            lid = el.get("id")
            if lid in want:
                pending.append((lid, float(el.get("queueing_length"))))
        elif el.tag == "data":
            t = float(el.get("timestep"))
            times.append(t)
            rows.extend((t, lid, q) for lid, q in pending)
            pending = []
            el.clear()
    acc = pd.DataFrame(rows, columns=["t_s", "lane_id", "q_true_m"])
    full = pd.MultiIndex.from_product([sorted(set(times)), sorted(want)], names=["t_s", "lane_id"])
    return (acc.groupby(["t_s", "lane_id"])["q_true_m"].max().reindex(full, fill_value=0.0)
            .reset_index())


def queue_errors(est: pd.DataFrame, truth: pd.DataFrame) -> dict[str, float]:
    """Error of the estimator's nowcast (est_now_m at t) and prediction (est_pred_m for t + h)
    against SUMO's queue length: MAE, bias, RMSE over all samples and over samples where either
    queue is non-zero."""
    tr = truth.set_index(["t_s", "lane_id"])["q_true_m"]
    now_true = tr.reindex(pd.MultiIndex.from_arrays([est["t_s"], est["lane_id"]])).to_numpy()
    fut_idx = pd.MultiIndex.from_arrays([est["t_s"] + est["horizon_s"], est["lane_id"]])
    fut_true = tr.reindex(fut_idx).to_numpy()
    out: dict[str, float] = {}
    for name, e, q in (("now", est["est_now_m"].to_numpy(), now_true),
                       ("pred", est["est_pred_m"].to_numpy(), fut_true)):
        ok = ~np.isnan(q)
        e, q = e[ok], q[ok]
        nz = (e > 0) | (q > 0)
        err = e - q
        out[f"queue_{name}_n"] = int(ok.sum())
        out[f"queue_{name}_mae_m"] = float(np.mean(np.abs(err))) if err.size else np.nan
        out[f"queue_{name}_bias_m"] = float(np.mean(err)) if err.size else np.nan
        out[f"queue_{name}_rmse_m"] = float(np.sqrt(np.mean(err**2))) if err.size else np.nan
        out[f"queue_{name}_nonzero_n"] = int(nz.sum())
        out[f"queue_{name}_nonzero_mae_m"] = float(np.mean(np.abs(err[nz]))) if nz.any() else np.nan
        out[f"queue_{name}_true_mean_nonzero_m"] = float(np.mean(q[nz])) if nz.any() else np.nan
    return out
