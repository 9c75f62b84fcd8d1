"""How the eco vehicles drive: whether SUMO let them drive their plans, and what the plans cost
them against the same vehicles driving normally.

From the hook's observation log (:data:`iptm.eco.sumo_hook.OBS_COLUMNS`: per observed vehicle
and step its speed, leader, the signal ahead and, when controlled, the command for the next step
and the plan's speeds 5 / 10 / 20 s on):

* off the plan: a step where SUMO drove more than ``tol`` away from the command it could reach,
  in either direction: ``|v_next - clip(v_cmd, v_now - b dt, v_now + a dt)| > tol`` (``a``, ``b``
  the vehicle type's acceleration and deceleration). Below: the car-following model's safe speed
  (or its free-road acceleration) overrode the plan; above: it could not brake as planned;
* plan error at h s ahead: the plan's speed at t + h, as issued at t, minus the speed driven at
  t + h (RMS, mean and max over every t with t + h in the trip): a plan that is needlessly slow
  shows here, and in the travel time;
* stops (hysteresis, :func:`iptm.eco.metrics.count_stops`), time below ``slow_speed_mps`` while
  not queued (not standing or creeping behind a slow leader within its IDM desired gap plus
  ``queued_gap_m``, nor at a red stop line), and cut-ins: a new leader closer than the previous
  one was (or closer than ``cutin_gap_m`` where there was none), without the vehicle having
  changed lane itself;
* smoothness of a 1 Hz speed trace: sign changes of the acceleration (steps with |a| below
  ``a_eps`` carry no sign) and RMS jerk (second difference of speed).

:func:`following_table` sets each eco vehicle's run beside its own normal-driving run (same
seed and departure: the comparison run without planning): travel time, stops, traction energy,
slow time and cut-ins in both, and a fleet row over all of them.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from iptm.sim.metrics import count_stops, traction_energy_j

HORIZONS = (5, 10, 20)


def _nan_stats() -> dict:
    out = {"n_steps": 0, "off_plan_share": np.nan, "held_below_share": np.nan, "held_above_share": np.nan}
    for h in HORIZONS:
        out.update({f"plan_rmse_{h}s_mps": np.nan, f"plan_bias_{h}s_mps": np.nan,
                    f"plan_maxerr_{h}s_mps": np.nan})
    return out


def _plan_errors(obs: pd.DataFrame) -> dict[int, np.ndarray]:
    """Plan speed h s ahead minus the speed driven then, per vehicle, pooled."""
    errs: dict[int, list[np.ndarray]] = {h: [] for h in HORIZONS}
    for _, g in obs.groupby("veh_id", sort=False):
        c = g[g["controlled"].to_numpy(bool)]
        drv = pd.Series(g["v_mps"].to_numpy(float), index=np.round(g["t_s"].to_numpy(float), 6))
        drv = drv[~drv.index.duplicated()]
        for h in HORIZONS:
            fut = drv.reindex(np.round(c["t_s"].to_numpy(float) + h, 6)).to_numpy()
            e = c[f"plan_v{h}_mps"].to_numpy(float) - fut
            errs[h].append(e[np.isfinite(e)])
    return {h: (np.concatenate(v) if v else np.zeros(0)) for h, v in errs.items()}


def off_plan_flags(obs: pd.DataFrame, accel_mps2: float, decel_mps2: float, tol_mps: float,
                   dt_s: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(held below, held above) per controlled step that has a next step, over the rows of
    ``obs`` sorted by vehicle and time."""
    below, above = [], []
    for _, g in obs.sort_values(["veh_id", "t_s"]).groupby("veh_id", sort=False):
        t = g["t_s"].to_numpy(float)
        v = g["v_mps"].to_numpy(float)
        ctl = g["controlled"].to_numpy(bool)
        cmd = g["v_cmd_mps"].to_numpy(float)
        ok = ctl[:-1] & (np.abs(np.diff(t) - dt_s) < 1e-6) & np.isfinite(cmd[:-1])
        lo = np.maximum(v[:-1] - decel_mps2 * dt_s, 0.0)
        hi = v[:-1] + accel_mps2 * dt_s
        reach = np.clip(cmd[:-1], lo, hi)
        d = v[1:] - reach
        below.append((d < -tol_mps)[ok])
        above.append((d > tol_mps)[ok])
    return (np.concatenate(below) if below else np.zeros(0, bool),
            np.concatenate(above) if above else np.zeros(0, bool))


def slow_not_queued(obs: pd.DataFrame, car_following: Any, slow_mps: float, queued_gap_m: float,
                    dt_s: float = 1.0) -> float:
    """Seconds below ``slow_mps`` while neither behind a slow leader within its IDM desired gap
    plus ``queued_gap_m`` nor within ``min_gap + queued_gap_m`` of a red or yellow stop line."""
    v = obs["v_mps"].to_numpy(float)
    gap = obs["leader_gap_m"].to_numpy(float)
    vl = obs["leader_v_mps"].to_numpy(float)
    want = car_following.min_gap_m + car_following.tau_s * v + queued_gap_m
    behind = np.isfinite(gap) & (gap <= want) & (vl < slow_mps)
    st = obs["signal_state"].astype(str).to_numpy()
    at_line = (obs["stop_dist_m"].to_numpy(float) <= car_following.min_gap_m + queued_gap_m) & np.isin(st, ["r", "y"])
    return float(np.sum((v < slow_mps) & ~behind & ~at_line) * dt_s)


def count_cutins(obs: pd.DataFrame, new_gap_m: float, memory_s: float = 10.0) -> int:
    """Cut-ins of one vehicle: a new leader closer than the previous leader was (or, without a
    previous leader, closer than ``new_gap_m``), the vehicle itself on the same edge and lane; a
    vehicle that was the leader within ``memory_s`` does not count again."""
    g = obs.sort_values("t_s")
    lid = g["leader_id"].fillna("").astype(str).to_numpy()
    gap = g["leader_gap_m"].to_numpy(float)
    edge = g["edge"].astype(str).to_numpy()
    lane = g["lane"].to_numpy()
    t = g["t_s"].to_numpy(float)
    seen: dict[str, float] = {}
    n = 0
    for k in range(1, len(g)):
        if lid[k - 1]:
            seen[lid[k - 1]] = t[k - 1]
        if not lid[k] or lid[k] == lid[k - 1]:
            continue
        same_lane = edge[k] == edge[k - 1] and lane[k] == lane[k - 1]
        closer = gap[k] < gap[k - 1] - 1.0 if lid[k - 1] else gap[k] < new_gap_m
        recent = t[k] - seen.get(lid[k], -np.inf) <= memory_s
        if same_lane and closer and not recent:
            n += 1
    return n


def vehicle_stats(obs: pd.DataFrame, car_following: Any, metrics: Any) -> dict:
    """Off-plan shares and plan errors of one vehicle's (or a group's) observation log."""
    c = obs[obs["controlled"].to_numpy(bool)] if len(obs) else obs
    if c.empty:
        return _nan_stats()
    below, above = off_plan_flags(obs, car_following.accel_mps2, car_following.decel_mps2,
                                  metrics.follow_tol_mps)
    out = {"n_steps": int(below.size), "off_plan_share": float(np.mean(below | above)) if below.size else np.nan,
           "held_below_share": float(np.mean(below)) if below.size else np.nan,
           "held_above_share": float(np.mean(above)) if above.size else np.nan,
           "leader_share": float(np.mean(c["leader_id"].fillna("").astype(str) != "")),
           "stop_plan_share": float(np.mean(c["plan_stops"].to_numpy(bool)))}
    errs = _plan_errors(obs)
    for h in HORIZONS:
        e = errs[h]
        out[f"plan_rmse_{h}s_mps"] = float(np.sqrt(np.mean(e ** 2))) if e.size else np.nan
        out[f"plan_bias_{h}s_mps"] = float(np.mean(e)) if e.size else np.nan
        out[f"plan_maxerr_{h}s_mps"] = float(np.max(np.abs(e))) if e.size else np.nan
    return out


def smoothness(v_mps: np.ndarray, dt_s: float = 1.0, a_eps: float = 0.05) -> dict:
    """Acceleration sign changes and RMS jerk of a speed trace."""
    v = np.asarray(v_mps, float)
    if v.size < 3:
        return {"accel_sign_changes": 0, "rms_jerk_mps3": float("nan")}
    a = np.diff(v) / dt_s
    sg = np.sign(np.where(np.abs(a) < a_eps, 0.0, a))
    sg = sg[sg != 0]
    changes = int(np.sum(sg[1:] != sg[:-1])) if sg.size > 1 else 0
    j = np.diff(a) / dt_s
    return {"accel_sign_changes": changes, "rms_jerk_mps3": float(np.sqrt(np.mean(j ** 2)))}


def _trip(traj: pd.DataFrame, vid: str) -> pd.DataFrame:
    return traj.loc[traj["veh_id"] == vid].sort_values("t_s")


def following_table(obs_eco: pd.DataFrame, obs_normal: pd.DataFrame, traj_eco: pd.DataFrame,
                    traj_normal: pd.DataFrame, vehicle: Any, car_following: Any, metrics: Any,
                    route_length_m: float, complete_tol_m: float = 30.0) -> pd.DataFrame:
    """One row per eco vehicle (its eco run beside its normal run) and a ``FLEET`` row: plan
    following, travel time, stops, traction energy, slow time while not queued, cut-ins, and
    smoothness. Vehicles whose trip is incomplete in either run are left out of the fleet row."""
    rows = []
    for vid, g in obs_eco.groupby("veh_id", sort=True):
        vid = str(vid)
        row: dict[str, Any] = {"veh_id": vid, **vehicle_stats(g, car_following, metrics)}
        gn = obs_normal[obs_normal["veh_id"] == vid]
        ok = True
        for name, tr, ob in (("eco", _trip(traj_eco, vid), g), ("normal", _trip(traj_normal, vid), gn)):
            v = tr["v_mps"].to_numpy(float)
            t = tr["t_s"].to_numpy(float)
            x = tr["pos_m"].to_numpy(float)
            ok &= bool(x.size and x[-1] >= route_length_m - complete_tol_m)
            row[f"travel_time_{name}_s"] = float(t[-1] - t[0]) if t.size else np.nan
            row[f"stops_{name}"] = count_stops(v, metrics.stop_speed_mps, metrics.stop_release_mps)
            row[f"traction_{name}_kj"] = traction_energy_j(vehicle, v, 1.0) / 1e3
            row[f"slow_not_queued_{name}_s"] = slow_not_queued(ob, car_following, metrics.slow_speed_mps,
                                                               metrics.queued_gap_m)
            row[f"slow_{name}_s"] = float(np.sum(v < metrics.slow_speed_mps))
            row[f"cutins_{name}"] = count_cutins(ob, metrics.cutin_gap_m)
            sm = smoothness(v)
            row[f"accel_sign_changes_{name}"] = sm["accel_sign_changes"]
            row[f"rms_jerk_{name}_mps3"] = sm["rms_jerk_mps3"]
        row["complete"] = ok
        row["travel_time_change_pct"] = 100.0 * (row["travel_time_eco_s"] / row["travel_time_normal_s"] - 1.0)
        row["traction_saving_pct"] = 100.0 * (1.0 - row["traction_eco_kj"] / row["traction_normal_kj"])
        rows.append(row)
    tab = pd.DataFrame(rows)
    if tab.empty:
        return tab
    full = tab[tab["complete"]]
    ids = set(full["veh_id"])
    fleet: dict[str, Any] = {"veh_id": "FLEET", **vehicle_stats(obs_eco[obs_eco["veh_id"].isin(ids)],
                                                              car_following, metrics)}
    for col in tab.columns:
        if col in fleet or col in ("veh_id", "complete"):
            continue
        fleet[col] = float(full[col].mean()) if len(full) else np.nan
    if len(full):
        fleet["travel_time_change_pct"] = 100.0 * (full["travel_time_eco_s"].mean()
                                                   / full["travel_time_normal_s"].mean() - 1.0)
        fleet["traction_saving_pct"] = 100.0 * (1.0 - full["traction_eco_kj"].sum()
                                                / full["traction_normal_kj"].sum())
    fleet["complete"] = len(full)
    return pd.concat([tab, pd.DataFrame([fleet])], ignore_index=True)
