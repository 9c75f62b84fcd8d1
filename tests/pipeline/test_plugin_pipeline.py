"""The docs example controller (docs/examples/soc_hold.py, a package outside src/iptm) runs in every
case of the shared run's sweep through `--configfile docs/examples/soc_hold.yaml` and appears in the
gap-to-DP table and figure, without a change to the project. On a copy of the shared run's results:
only its runs and the gap table are made (the traffic, egos and DPs are reused)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess

import pandas as pd
import pytest
from pipeline_helpers import OVERRIDES, REPO, SNAKEMAKE

pytestmark = pytest.mark.slow
EXAMPLES = REPO / "docs" / "examples"


def test_docs_example_controller_runs_in_every_case_and_joins_the_gap_table(checkout, res):
    pres = checkout / "results_plugin"
    shutil.copytree(res, pres)
    # the copy has no Snakemake metadata: its gap table would count as up to date (as after a
    # move); removed, it is made again from the DP runs and every run, the example's among them
    (pres / "tables" / "optimum_gap.csv").unlink()
    target = "results_plugin/tables/optimum_gap.csv"
    cmd = [str(SNAKEMAKE), "-j2", target, "--configfile", str(EXAMPLES / "soc_hold.yaml"), "--config",
           "results_dir=results_plugin", "overrides=[" + ",".join(f'"{o}"' for o in OVERRIDES) + "]"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(EXAMPLES), os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run(cmd, cwd=checkout, capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-6000:]
    trips = pd.read_csv(res / "tables" / "optimum_gap.csv")[["trip", "drive"]].drop_duplicates()
    # the example's runs on each trip of the gap table, and the table itself; nothing else
    new = {p.name for p in (pres / "runs").iterdir()} - {p.name for p in (res / "runs").iterdir()}
    assert new == {f"{t}-{d}-soc_hold" for t, d in zip(trips.trip, trips.drive)}, out.stderr[-3000:]
    for f in ("tables/summary.csv", "tables/optimum_convergence.csv", "runs/bin7-normal-dp/summary.json"):
        assert (pres / f).stat().st_mtime == (res / f).stat().st_mtime, f"{f} was remade"
    gap = pd.read_csv(pres / "tables" / "optimum_gap.csv")
    mine = gap[gap.controller == "soc_hold"]
    assert sorted(zip(mine.trip, mine.drive)) == sorted(zip(trips.trip, trips.drive))
    assert (mine.case == "soc_hold").all() and (mine.fuel_g > 0).all()
    # no causal controller beats the DP optimum beyond the DP's own grid error
    assert not mine.below_dp.any(), mine[["run_id", "gap_corr_pct", "dp_grid_error_pct"]]
    for rid in mine.run_id:
        s = json.loads((pres / "runs" / rid / "summary.json").read_text())
        assert 0 < s["soc_hold_engine_on_share"] < 1            # the controller's own stats()
        assert abs(s["soc_end"] / s["soc_init"] - 1) < 0.02     # it holds SOC_0: charge balance
    old = gap[gap.controller != "soc_hold"].reset_index(drop=True)
    before = pd.read_csv(res / "tables" / "optimum_gap.csv")
    pd.testing.assert_frame_equal(old, before[old.columns], check_exact=False, rtol=1e-12)  # the others unchanged
    assert (pres / "figures" / "optimum_gap.png").stat().st_mtime > (res / "figures" / "optimum_gap.png").stat().st_mtime
