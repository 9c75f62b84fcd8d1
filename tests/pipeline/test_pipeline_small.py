"""End to end: the whole pipeline (the small traffic config, 25 min of demand, with the same rules
and code paths as the paper's run; or the paper's run itself: RUN in pipeline_helpers), then
caching, invalidation and the tolerance check."""
import json
import re
import shutil

import pandas as pd
import pytest

from iptm.report.tables import CLAIM_COLUMNS, SUMMARY_COLUMNS
from iptm.sim.plant import TRAJECTORY_COLUMNS

from pipeline_helpers import OVERRIDES, REFERENCE, planned_jobs, smk

pytestmark = pytest.mark.slow
# the run itself: the session fixtures `checkout` and `res` (tests/pipeline/conftest.py)


def test_all_outputs_exist_with_documented_schemas(res):
    summary = pd.read_csv(res / "tables" / "summary.csv")
    assert list(summary.columns) == SUMMARY_COLUMNS
    assert len(summary) == 16 and set(summary.bin) == {7, 8}
    claims = pd.read_csv(res / "tables" / "claims.csv")
    assert list(claims.columns) == CLAIM_COLUMNS
    assert {"R1", "R3", "R5", "R7", "R9", "R11", "R13"} <= set(claims.claim)
    assert set(claims.verdict) <= {"pass", "miss", "info", "not run"}
    for rid in summary.run_id:
        traj = pd.read_parquet(res / "runs" / rid / "trajectory.parquet")
        assert list(traj.columns[: len(TRAJECTORY_COLUMNS)]) == TRAJECTORY_COLUMNS
        s = json.loads((res / "runs" / rid / "summary.json").read_text())
        assert s["fuel_g"] == pytest.approx(traj.fuel_gps.sum(), rel=1e-9)
        if "mpc" in rid:
            assert {"solve_ms", "solver_status"} <= set(traj.columns)
    for b in (7, 8):
        for f, cols in (("trip_normal", ["t_s", "pos_m", "v_mps"]), ("trip_eco", ["t_s", "pos_m", "v_mps"]),
                        ("forecast", ["t_rel_s", "v_mean_mps", "v_std_mps", "n"]),
                        ("eco_plans", ["t_s", "k", "v_mps"])):
            assert set(cols) <= set(pd.read_parquet(res / "ego" / f"bin{b}" / f"{f}.parquet").columns)
    figs = (res / "figures" / "README.md").read_text()
    for name in ("binned_speed_profiles.png", "corridor_map.png", "fuel_summary.png",
                 "trajectories_bin7_scenarioII.pdf", "catalyst_identification_validation.png"):
        assert (res / "figures" / name).stat().st_size > 1000 and name in figs


def test_second_run_does_nothing(checkout):
    out = smk(checkout, "all", "-n")
    assert "Nothing to be done" in out.stdout + out.stderr


def test_mpc_config_change_reruns_the_mpc_batches_not_the_traffic(checkout):
    out = smk(checkout, "all", "-n", overrides=(*OVERRIDES, "mpc.penalties.soc_g=123.0"))
    text = out.stdout
    jobs = planned_jobs(text)
    assert "traffic_simulate" not in jobs and "eco_egos" not in jobs and jobs.get("mpc_compile") == 1
    # the batches of MPC runs: every ego trip's, in both drives (rules run_<drive>: a trip's runs are
    # one job, so its rule-based run is made again with them, to the same result)
    assert (jobs.get("run_normal"), jobs.get("run_eco")) == (2, 2)
    rerun = set(re.findall(r"wildcards: run_id=([\w.-]+)", text))
    # the DP optimum solves the MPC's soft-constrained problem and the A-ECMS keeps the MPC's soft
    # state limits (conf/dp and conf/ecms take the MPC's penalties)
    assert rerun and all(r.endswith(("-dp", "-ecms")) for r in rerun)
    # and nothing that does not read conf/mpc: the rule-based cycle demo, the plant calibration
    assert "cycle_baseline" not in jobs and "plant_calibration" not in jobs


def test_regression_against_committed_reference_and_doctored_summary_fails(checkout, res, tmp_path):
    """The run reproduces our committed reference (REFERENCE: tests/reference/summary_<traffic>_paper.csv)
    within conf/tolerances.yaml; a doctored summary fails the `check` target."""
    verdicts = pd.read_csv(res / "tables" / "verdicts.csv")
    reg = verdicts[verdicts.check == "regression"]
    assert len(reg) > 0, f"no regression reference ({REFERENCE}) in the verdicts"
    assert (reg.verdict == "pass").all(), reg[reg.verdict != "pass"].to_string()
    doctored = tmp_path / "results"
    shutil.copytree(res, doctored)
    summary = pd.read_csv(doctored / "tables" / "summary.csv")
    summary.loc[summary.run_id == "bin8-normal-mpc-exact-hr5", ["fuel_g", "fuel_corr_g"]] *= 1.5
    summary.to_csv(doctored / "tables" / "summary.csv", index=False)
    out = smk(checkout, "check", res=str(doctored), check=False)
    assert out.returncode != 0 and "tolerance check failed" in out.stdout + out.stderr
    verdicts = pd.read_csv(doctored / "tables" / "verdicts.csv")
    failed = set(verdicts[verdicts.verdict == "FAIL"].item)
    assert "bin8-normal-mpc-exact-hr5:fuel_corr_g" in failed
