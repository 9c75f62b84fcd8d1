"""The DP's own grid error, as the pipeline shows it (rules optimum_refine, optimum_convergence).

For each trip the DP of the default grid (the trip's ``-dp`` run) is compared with the DP at a
refined grid (``dp.check_refine``: every spacing of conf/dp divided by it), both policies
simulated on the plant. Per level: the grid, the value function at t = 0 (V_0, the grid's estimate
of fuel + penalties) and the policy's value (the same objective of the trajectory the policy
drives) side by side with their gap, the optimum fuel (raw and SOC-corrected), CPU and peak memory.
The default's grid error on raw fuel is its change under the refinement, in percent; the gap
table (iptm.run.gap) reads it as the margin within which a run may lie below the DP.
"""
from __future__ import annotations

import json
import resource
import time
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd

from iptm.optimum.config import DPConfig
from iptm.sim import PlantSetup

CONVERGENCE_COLUMNS = ["trip", "drive", "level", "refine", "grid", "controls_max", "value0_g", "policy_value_g",
                       "value_gap_g", "fuel_g", "fuel_corr_g", "soc_end", "dfuel_pct", "dfuel_corr_pct",
                       "cpu_s", "peak_rss_mb"]
STAT_KEYS = ("dp_grid_soc", "dp_grid_t_cl", "dp_grid_t_cat", "dp_controls_max", "dp_value0_g",
             "dp_policy_value_g", "dp_solve_cpu_s", "dp_peak_rss_mb", "dp_refine")


def refined_run(setup: PlantSetup, dp: DPConfig, v_mps, refine: float) -> dict[str, Any]:
    """The DP of one trip at ``dp.refine`` x ``refine``, its policy on the plant: the summary keys
    the convergence table needs (the same as a ``-dp`` run's summary)."""
    from iptm.optimum.dp import DPPolicy, DPProblem
    from iptm.sim.plant import simulate

    # the refined grid's settings, validated as the config's (a refine out of range is an error)
    dp = DPConfig.model_validate({**dp.model_dump(), "refine": dp.refine * refine})
    c0 = time.process_time()
    pb = DPProblem(setup.vehicle, setup.conditions, setup.constraints, setup.plant, dp, np.asarray(v_mps, float))
    sol = pb.solve()
    res = simulate(setup.vehicle, np.asarray(v_mps, float), setup.conditions, setup.constraints, DPPolicy(pb, sol),
                   setup.plant)
    out = {k: sol.stats[k] for k in STAT_KEYS}
    out.update(fuel_g=res.summary["fuel_g"], fuel_corr_g=res.summary["fuel_corr_g"], soc_end=res.summary["soc_end"],
               violations=res.summary["violations"], total_cpu_s=time.process_time() - c0,
               dp_peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
    return out


def _row(trip: str, drive: str, level: str, s: Mapping[str, Any]) -> dict[str, Any]:
    return {"trip": trip, "drive": drive, "level": level, "refine": s["dp_refine"],
            "grid": f"{s['dp_grid_soc']}x{s['dp_grid_t_cl']}x{s['dp_grid_t_cat']}",
            "controls_max": s["dp_controls_max"], "value0_g": s["dp_value0_g"],
            "policy_value_g": s["dp_policy_value_g"], "value_gap_g": s["dp_value0_g"] - s["dp_policy_value_g"],
            "fuel_g": s["fuel_g"], "fuel_corr_g": s["fuel_corr_g"], "soc_end": s["soc_end"],
            "cpu_s": s["dp_solve_cpu_s"], "peak_rss_mb": s["dp_peak_rss_mb"]}


def convergence_table(pairs: Iterable[tuple[str | Path, str | Path]]) -> pd.DataFrame:
    """Rows of (default, refined) per trip from the ``-dp`` run's summary.json and the refined
    run's json (file names ``<trip>-<drive>-dp``/``.json``): the refined row carries the change
    of the optimum fuel against the default, ``dfuel_pct`` (the default's grid error)."""
    rows = []
    for default_file, refined_file in pairs:
        d = json.loads(Path(default_file).read_text())
        r = json.loads(Path(refined_file).read_text())
        trip, drive = d["trip"], d["drive"]
        a, b = _row(trip, drive, "default", d), _row(trip, drive, "refined", r)
        a.update(dfuel_pct=0.0, dfuel_corr_pct=0.0)
        b.update(dfuel_pct=100.0 * (b["fuel_g"] / a["fuel_g"] - 1.0),
                 dfuel_corr_pct=100.0 * (b["fuel_corr_g"] / a["fuel_corr_g"] - 1.0))
        rows += [a, b]
    return pd.DataFrame(rows, columns=CONVERGENCE_COLUMNS)


def grid_errors(table: pd.DataFrame) -> dict[tuple[str, str], float]:
    """(trip, drive) -> the default DP's grid error on raw fuel, |change under refinement| in %."""
    ref = table[table.level == "refined"]
    return {(r.trip, r.drive): abs(float(r.dfuel_pct)) for r in ref.itertuples()}
