"""Reliability of the pipeline on the shared run (the small config's, or the paper's: RUN in
pipeline_helpers): exact invalidation (dry runs), a moved checkout, kill -9 and resume, a
corrupted intermediate parquet, injected MPC solver failures, provenance of each run. The
expected job sets are written out by hand from what each rule reads (its script's imports, its
inputs, its config slices), not computed by the workflow; both configs plan the same jobs."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

import pandas as pd
import pytest
from pipeline_helpers import OVERRIDES, REFERENCE, RESULTS, SNAKEMAKE, planned_jobs, smk

from iptm import cpu_kernels
from iptm.report.tables import TIMING_COLUMNS

pytestmark = pytest.mark.slow
TARGETS = ("all",)  # not `check`: the small config misses the R2 paper band (tolerances.yaml)


@contextmanager
def changed(path: Path, text: str | None = None, mtime: float | None = None):
    """Change a file's content or mtime; restore both afterwards."""
    old_text, st = path.read_bytes(), path.stat()
    try:
        if text is not None:
            path.write_text(text)
        if mtime is not None:
            os.utime(path, (mtime, mtime))
        yield path
    finally:
        path.write_bytes(old_text)
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def dry(checkout: Path, overrides=OVERRIDES) -> dict[str, int]:
    out = smk(checkout, *TARGETS, "-n", overrides=overrides)
    return planned_jobs(out.stdout)


def test_moved_checkout_reruns_nothing(checkout):
    """The session fixture ran the pipeline in one folder and moved the checkout to another."""
    out = smk(checkout, *TARGETS, "-n")
    assert planned_jobs(out.stdout) == {} and "Nothing to be done" in out.stdout + out.stderr


def test_reference_change_reruns_the_check_and_its_report_pages(checkout):
    ref = checkout / REFERENCE
    df = pd.read_csv(ref)
    df["fuel_corr_g"] *= 1.5
    verdicts = checkout / RESULTS / "tables" / "verdicts.csv"

    def regression_fails() -> set[str]:
        v = pd.read_csv(verdicts)
        return set(v[(v.check == "regression") & (v.verdict == "FAIL")].item)

    assert regression_fails() == set()
    with changed(ref, text=df.to_csv(index=False)):
        assert dry(checkout) == {"tolerance_check": 1, "report_pages": 1, "all": 1}
        smk(checkout, "tolerance_check")  # the verdicts now fail every run's regression
        assert regression_fails() == {f"{r}:fuel_corr_g" for r in df.run_id}
    ref.touch()  # the reference restored as `git checkout` would (new mtime): the verdicts are stale
    assert dry(checkout) == {"tolerance_check": 1, "report_pages": 1, "all": 1}
    smk(checkout, "tolerance_check", "report_pages")
    assert regression_fails() == set() and dry(checkout) == {}


def test_vehicle_change_reruns_what_uses_the_vehicle(checkout):
    """vehicle.mass_kg: the compiled MPC solvers (the vehicle is in their NLP), the runs and
    everything after them (DP and ECMS runs, gap table, the refined DPs of the convergence check
    and their table), the cycle demo and plant calibration, the catalyst stand-in drives
    (simulated with the vehicle), and the ego stage with what follows it: the egos are picked and
    placed by traction energy, which depends on the vehicle, so their eco counterfactuals rerun.
    Not SUMO's 4 h run, the bins or the eco comparison runs (they do not use the vehicle group)."""
    jobs = dry(checkout, overrides=(*OVERRIDES, "vehicle.mass_kg=1700"))
    assert jobs == {
        "cycle_baseline": 1, "cycle_figure": 1, "plant_calibration": 1,
        "catalyst_standin_drive": 6, "catalyst_identify": 1, "catalyst_validate": 1, "catalyst_figure": 1,
        "traffic_egos": 1, "eco_egos": 1, "traffic_figures": 1, "eco_figures": 1, "eco_following": 1,
        "eco_table": 1, "mpc_compile": 1, "run_normal": 2, "run_eco": 2, "optimum_run": 8, "optimum_gap": 1,
        "optimum_refine": 4, "optimum_convergence": 1, "summary_table": 1,
        "claims_table": 1, "tolerance_check": 1, "paper_figures": 1, "trajectory_figure": 4,
        "preview_figure": 1, "figure_index": 1, "report_pages": 1, "readme_results": 1, "all": 1,
    }


def test_module_change_reruns_the_rules_that_import_it(checkout):
    """iptm/report/states.py is imported by the cycle and trajectory figure scripts and, through
    iptm.report.trajectory_figures, by the preview figure script; the figure index follows."""
    mod = checkout / "src" / "iptm" / "report" / "states.py"
    # an edit (Snakemake >= 9.18 compares input checksums: a bare touch is not a change)
    with changed(mod, text=mod.read_text() + "\n# an edit\n"):
        assert dry(checkout) == {"cycle_figure": 1, "trajectory_figure": 4, "preview_figure": 1,
                                 "figure_index": 1, "report_pages": 1, "all": 1}
    assert dry(checkout) == {}


def _equal_frames(a: pd.DataFrame, b: pd.DataFrame, skip=()) -> None:
    """Equal but for columns (and the R12 solve-time claim rows) that measure the machine."""
    key = next((k for k in ("claim", "item") if k in a.columns), None)
    if key:
        a, b = (df[df[key] != "R12"].reset_index(drop=True) for df in (a, b))
    cols = [c for c in a.columns if c not in skip]
    assert list(a.columns) == list(b.columns)
    pd.testing.assert_frame_equal(a[cols], b[cols], check_exact=True)


KILL_RUNS = ["bin8-normal-mpc-estimated-hr5", "bin8-normal-mpc-exact-hr5", "bin8-normal-rule"]  # one job's,
# in the order it makes them (rule run_normal: every normal run of bin8)


def test_kill9_then_unlock_and_rerun_incomplete_equals_uninterrupted(checkout, res):
    kres = checkout / "results_kill"
    shutil.copytree(res, kres)
    for rid in KILL_RUNS:
        shutil.rmtree(kres / "runs" / rid)
    (kres / "logs" / "run_normal" / "bin8.log").unlink(missing_ok=True)
    for t in ("summary.csv", "claims.csv", "verdicts.csv"):
        (kres / "tables" / t).unlink()
    stale = kres / "ego" / "bin8" / ".trip_normal.parquet.x1y2z3.tmp"  # left by an earlier kill
    stale.write_bytes(b"PAR1 half")
    # the tables compared below, not `all`: the figures and report pages after them would rerun
    # for nothing this test checks (they read the same tables and runs)
    target = "results_kill/tables/verdicts.csv"
    cmd = [str(SNAKEMAKE), "-j1", target, "--config", "results_dir=results_kill",
           "overrides=[" + ",".join(f'"{o}"' for o in OVERRIDES) + "]"]
    log = (checkout / "kill_run.log").open("w")
    # an empty NLP cache: the MPC runs use the interpreted NLP (the same closed loop, bitwise), so an
    # MPC job lasts long enough to be killed inside it even where compiled NLPs are cached
    env = {**os.environ, "IPTM_NLP_CACHE": str(checkout / "empty_nlp_cache")}
    proc = subprocess.Popen(cmd, cwd=checkout, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                            env=env)
    killed_in = None
    deadline = time.time() + 600
    while time.time() < deadline and proc.poll() is None:
        done = [r for r in KILL_RUNS if (kres / "runs" / r / "summary.json").is_file()]
        if done and len(done) < len(KILL_RUNS):   # inside the job, between its runs
            running = KILL_RUNS[len(done)]
            time.sleep(1.0)  # inside that run (an interpreted MPC run takes > 5 s)
            if not (kres / "runs" / running / "summary.json").is_file():
                os.killpg(proc.pid, signal.SIGKILL)
                killed_in = running
                break
        time.sleep(0.2)
    proc.wait()
    log.close()
    print(f"kill -9 of the workflow while run {killed_in} of job run_normal bin8 was running")
    assert killed_in is not None, f"no job to kill in time; log:\n{(checkout / 'kill_run.log').read_text()[-3000:]}"
    assert not (kres / "runs" / killed_in / "trajectory.parquet").exists()  # atomic: nothing half-written
    assert not stale.exists(), "onstart removes the stale .tmp files before any job"
    locks = list((checkout / ".snakemake" / "locks").glob("*"))
    assert locks, "a kill -9 leaves Snakemake's lock behind"
    # the README's procedure: release the lock, then redo the half-finished jobs
    stale.write_bytes(b"PAR1 half")
    smk(checkout, "--unlock", res="results_kill")
    smk(checkout, target, "--rerun-incomplete", res="results_kill")
    assert not stale.exists() and not list(kres.rglob(".*.tmp"))
    for t, skip in (("summary.csv", TIMING_COLUMNS), ("claims.csv", ()), ("verdicts.csv", ())):
        _equal_frames(pd.read_csv(kres / "tables" / t), pd.read_csv(res / "tables" / t), skip)
    for rid in KILL_RUNS:
        a = pd.read_parquet(kres / "runs" / rid / "trajectory.parquet")
        b = pd.read_parquet(res / "runs" / rid / "trajectory.parquet")
        _equal_frames(a, b, skip=("solve_ms", "solve_cpu_ms"))


def test_corrupted_parquet_named_and_rebuilt_by_the_documented_command(checkout, res):
    cres = checkout / "results_corrupt"
    shutil.copytree(res, cres)
    bad = cres / "runs" / "bin7-normal-rule" / "trajectory.parquet"
    data = bad.read_bytes()
    bad.write_bytes(data[: len(data) // 2])  # truncated, as by a full disk or a bad copy
    # the figure that reads the run (not `all`: what follows it would rerun for nothing checked here)
    target = "results_corrupt/figures/trajectories_bin7_scenarioI.png"
    out = smk(checkout, target, res="results_corrupt", check=False, jobs="-j1")
    text = out.stdout + out.stderr + "".join(p.read_text() for p in (cres / "logs").glob("trajectory_figure_*.log"))
    assert out.returncode != 0
    assert f"cannot read parquet '{bad.relative_to(checkout)}'" in text or f"cannot read parquet '{bad}'" in text
    # README: delete the file and run again
    bad.unlink()
    smk(checkout, target, res="results_corrupt")
    _equal_frames(pd.read_parquet(bad), pd.read_parquet(res / "runs" / "bin7-normal-rule" / "trajectory.parquet"))


def test_injected_solver_failures_are_counted_as_fallbacks(res, tmp_path):
    """An iteration limit of 1 (3 for cold solves) makes most solves fail: the run still completes,
    every failed step is a fallback, and the count matches the trajectory's fallback column."""
    from iptm.config import load_config
    from iptm.io import read_parquet
    from iptm.run.setup import run_setup
    from iptm.run.execute import execute_run
    from iptm.run.spec import parse_run_id

    cfg = load_config([*OVERRIDES, "mpc.solver_options.fatrop.max_iter=1", "mpc.solver_options.ipopt.max_iter=1"])
    spec = parse_run_id("bin7-normal-mpc-exact-hr5")
    trace = read_parquet(res / "ego" / "bin7" / "trip_normal.parquet")
    out = execute_run(run_setup(spec, cfg), trace, out_dir=tmp_path)
    traj = out.trajectory
    assert len(traj) == len(trace) and traj.t_s.iloc[-1] == trace.t_s.iloc[-1]  # the whole trip was driven
    fb_rows = int((traj["mpc_fallback"].notna() & (traj["mpc_fallback"] != "none")).sum())
    assert out.summary["fallbacks"] == fb_rows > len(traj) // 4
    assert sum(out.summary["fallback_kinds"].values()) == out.summary["fallbacks"]
    ok = json.loads((res / "runs" / spec.run_id / "summary.json").read_text())
    assert ok["fallbacks"] == 0  # the uninjected run of the same trip


def test_each_run_records_package_versions_and_git_commit(res):
    from importlib import metadata

    prov = json.loads((res / "runs" / "bin7-normal-rule" / "provenance.json").read_text())
    assert prov["packages"]["casadi"] == metadata.version("casadi")
    assert prov["packages"]["eclipse-sumo"] == metadata.version("eclipse-sumo")
    assert prov["python"].count(".") == 2
    # the Snakefile's kernel pin reached the job (iptm.cpu_kernels): numpy ran no
    # AVX-512 target, OpenBLAS the Haswell core, whatever the CPU
    assert prov["kernels"]["pinned_env"] == cpu_kernels.PINNED_ENV
    if cpu_kernels.X86_64:
        assert not set(prov["kernels"]["numpy_dispatch_in_use"]) & set(
            cpu_kernels.PINNED_ENV["NPY_DISABLE_CPU_FEATURES"].split())
        assert prov["kernels"]["openblas_core"] == "Haswell"
    kept = os.environ.get("IPTM_TEST_CHECKOUT")
    if kept and (Path(kept) / ".git").exists():   # the run was made in that clone: a commit of its history
        commit = prov["git"]["commit"]
        assert len(commit) == 40 and subprocess.run(
            ["git", "merge-base", "--is-ancestor", commit, "HEAD"], cwd=kept).returncode == 0
    else:   # the fixture's own run, in a copy without .git: the commit is unknown, with the reason
        assert prov["git"]["commit"] is None and "git" in prov["git"]["reason"]


def test_results_are_readable_by_the_group(res):
    mask = os.umask(0)
    os.umask(mask)
    for f in [res / "tables" / "summary.csv", res / "runs" / "bin7-normal-rule" / "trajectory.parquet"]:
        assert f.stat().st_mode & 0o777 == 0o666 & ~mask, f
    assert RESULTS in str(res)
