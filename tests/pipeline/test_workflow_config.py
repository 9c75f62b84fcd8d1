"""Code dependencies computed from imports, Snakemake-level config validation, every bad input of
issue 13 rejected with a message naming key, value and what is allowed."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
import yaml
from pipeline_helpers import REPO, SNAKEMAKE, planned_jobs

from iptm.config import ConfigError, load_config
from iptm.io import atomic_write_text, clean_stale_tmp
from iptm.pipeline import workflow as wf


def _write(root: Path, rel: str, text: str = "") -> None:
    p = root / rel
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)


def test_code_deps_follow_imports_transitively(tmp_path, monkeypatch):
    """A made-up package whose import graph is known by construction."""
    _write(tmp_path, "src/iptm/__init__.py")
    _write(tmp_path, "src/iptm/a/__init__.py", "from iptm.a.b import f\n")
    _write(tmp_path, "src/iptm/a/b.py", "from . import c\n")
    _write(tmp_path, "src/iptm/a/c.py", "def g():\n    import iptm.lazy\n")
    _write(tmp_path, "src/iptm/lazy.py", "from importlib import resources\nR = resources.files('iptm.data.cycles')\n")
    _write(tmp_path, "src/iptm/data/__init__.py")
    _write(tmp_path, "src/iptm/data/cycles/x.csv", "t,v\n")
    _write(tmp_path, "src/iptm/unused.py", "import iptm.a\n")
    _write(tmp_path, "workflow/scripts/_common.py", "import iptm.io\n")
    _write(tmp_path, "src/iptm/io.py")
    _write(tmp_path, "workflow/scripts/job.py", "from _common import x\nfrom iptm.a import b\n")
    monkeypatch.chdir(tmp_path)
    got = wf.code_deps("../scripts/job.py", tmp_path)
    assert got == sorted([
        "src/iptm/__init__.py", "src/iptm/a/__init__.py", "src/iptm/a/b.py", "src/iptm/a/c.py",
        "src/iptm/lazy.py", "src/iptm/data/__init__.py", "src/iptm/data/cycles/x.csv", "src/iptm/io.py",
        "workflow/scripts/_common.py", "workflow/scripts/job.py"])


def test_real_scripts_declare_what_they_import(monkeypatch):
    monkeypatch.chdir(REPO)
    deps = wf.code_deps("../scripts/traffic_bins.py", REPO)
    assert "src/iptm/traffic/stage.py" in deps  # the hand-written list had drifted (issue 13)
    assert all(not os.path.isabs(d) for d in deps)
    # the schema registry does not drag every stage into every rule
    assert not any(d.startswith("src/iptm/report/") for d in deps)
    run_deps = wf.code_deps("../scripts/run_case.py", REPO)
    assert {"src/iptm/control/mpc.py", "src/iptm/forecast/preview.py", "src/iptm/sim/plant.py"} <= set(run_deps)
    assert "src/iptm/data/cycles/udds.csv" in wf.code_deps("../scripts/cycle_baseline.py", REPO)


BAD = [
    # (Snakemake config, words the message must contain)
    ({"results_dri": "x"}, ["results_dri", "did you mean 'results_dir'", "allowed keys"]),
    ({"overrides": ["ego.bins=[3]"]}, ["sweep.bins = [7, 8]", "ego.bins = [3]"]),
    ({"overrides": ["report.preview_bin=3"]}, ["report.preview_bin = 3", "one of ego.bins = [7, 8]"]),
    ({"overrides": ["conditions.soc0=0.3"]}, ["conditions.soc0 = 0.3", "0.4 <= soc0 <= 0.8"]),
    ({"overrides": ["sweep.runs=[{cases:[A],h_r:[10000]}]"]}, ["sweep.runs[0].h_r = [10000]", "1 <= h_r <= 120"]),
    ({"overrides": ["forecast.n_bins=12"]}, ["forecast.n_bins = 12", "traffic.cycle_s = 100.0"]),
    ({"overrides": ["sweep.bins=[11]"]}, ["sweep.bins = [11]", "allowed: 1..10"]),
    ({"overrides": ["mpc.h_r=10"]}, ["mpc.h_r = 10", "ignored by sweep 'paper'", "H_r = [5, 20]"]),
    ({"overrides": 5}, ["overrides = 5", "a list of Hydra overrides"]),
    ({"vehicle": {"mass_kgg": 1700}}, ["mass_kgg"]),
    ({"vehicle": {"mass_kg": -1}}, ["vehicle.mass_kg = -1"]),
    ({"results_dir": ""}, ["results_dir", "allowed"]),
]


@pytest.mark.parametrize("config,words", BAD, ids=[str(c)[:60] for c, _ in BAD])
def test_bad_input_rejected_with_key_value_allowed(config, words):
    with pytest.raises(ConfigError) as err:
        wf.snakemake_config(config, REPO)
    msg = str(err.value)
    for w in words:
        assert w in msg, msg


def test_string_overrides_and_configfile_groups_are_applied():
    cfg, res, ov = wf.snakemake_config({"overrides": "sweep=bins_all,conditions.t_amb_c=0"}, REPO)
    assert ov == ["sweep=bins_all", "conditions.t_amb_c=0"] and cfg["sweep"]["name"] == "bins_all"
    assert cfg["conditions"]["t_amb_c"] == 0
    cfg, _, _ = wf.snakemake_config({"vehicle": {"mass_kg": 1700}, "conditions": "cold_start"}, REPO)
    ref = load_config(["vehicle.mass_kg=1700", "conditions=cold_start"])
    assert cfg == ref and cfg["vehicle"]["mass_kg"] == 1700


@pytest.mark.slow
def test_snakemake_cli_validates_its_config(tmp_path):
    """Through the real CLI: a typo, a --configfile value and a string overrides."""
    typo = [str(SNAKEMAKE), "-n", "--config", "results_dri=x"]
    r = subprocess.run(typo, cwd=REPO, capture_output=True, text=True)
    assert r.returncode != 0 and "results_dri" in r.stdout + r.stderr and "did you mean 'results_dir'" in r.stdout + r.stderr
    cf = tmp_path / "bad.yaml"
    cf.write_text(yaml.safe_dump({"results_dir": str(tmp_path / "r"), "conditions": {"soc0": 0.3}}))
    r = subprocess.run([typo[0], "-n", "--configfile", str(cf)], cwd=REPO, capture_output=True, text=True)
    assert r.returncode != 0 and "conditions.soc0 = 0.3" in r.stdout + r.stderr
    r = subprocess.run([typo[0], "-n", "all", "--config", f"results_dir={tmp_path / 'r'}", "overrides=sweep=bins_all"],
                       cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    # 10 bins x 5 egos, each ego's runs in one job per drive: normal (A; B, C at H_r 5 and 20) and
    # eco (II; III, IV at H_r 5 and 20), 5 runs each; the DP and A-ECMS of each bin's representative
    jobs = planned_jobs(r.stdout)
    assert (jobs["run_normal"], jobs["run_eco"], jobs["optimum_run"]) == (50, 50, 40)


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_atomic_writes_take_the_umask_mode(tmp_path, umask):
    old = os.umask(umask)
    try:
        p = atomic_write_text("x\n", tmp_path / "a" / "f.txt")
        plain = tmp_path / "plain.txt"
        plain.write_text("x\n")  # what open() gives a new file under this umask
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777 == 0o666 & ~umask


def test_stale_tmp_files_are_cleaned(tmp_path):
    keep = [tmp_path / "runs" / "r" / "trajectory.parquet", tmp_path / "notes.tmp", tmp_path / ".hidden.tmp"]
    stale = [tmp_path / "runs" / "r" / ".trajectory.parquet.abc123.tmp", tmp_path / ".summary.csv.k9.tmp"]
    for f in keep + stale:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("x")
    removed = clean_stale_tmp(tmp_path)
    assert sorted(removed) == sorted(stale)
    assert all(f.exists() for f in keep) and not any(f.exists() for f in stale)
    assert clean_stale_tmp(tmp_path / "missing") == []


def test_relative_workflow_dir(monkeypatch):
    """The Snakefile passes workflow.basedir; a relative folder works as well (Hydra wants an
    absolute config dir)."""
    monkeypatch.chdir(REPO)
    cfg, res, _ = wf.snakemake_config({"results_dir": "r"}, ".")
    assert res == "r" and cfg["traffic"]["name"] == "plymouth"


def test_run_batches_are_every_run_of_one_trip_per_drive_and_condition():
    """Rules run_<drive>: one job per ego trip (and condition tag) makes its runs; the DP and
    A-ECMS stay rule optimum_run's; a sweep whose trips do not have the same runs is refused."""
    from types import SimpleNamespace

    from iptm.run.spec import RunSpec

    def runs(trips, tags=(None,)):
        return [RunSpec(t, d, c, p, h, tag) for t in trips for tag in tags for d, c, p, h in (
            ("normal", "rule", None, None), ("normal", "mpc", "exact", 5), ("normal", "dp", None, None),
            ("eco", "rule", None, None), ("eco", "mpc", "estimated", 20), ("eco", "ecms", None, None))]

    b = wf.run_batches(runs(["bin7", "bin8_q30"]))
    assert set(b) == {"run_normal", "run_eco"}
    assert b["run_normal"].kinds == (("mpc", "exact", 5), ("rule", None, None)) and not b["run_normal"].tagged
    assert b["run_normal"].run_id_pattern(("mpc", "exact", 5)) == "{trip}-normal-mpc-exact-hr5"
    assert b["run_eco"].run_ids(SimpleNamespace(trip="bin8_q30")) == ["bin8_q30-eco-mpc-estimated-hr20",
                                                                      "bin8_q30-eco-rule"]
    # a conditions sweep: its untagged condition (the conditions group itself) and its tagged ones
    c = wf.run_batches(runs(["bin7"], tags=(None, "cold_m7", "warm_p25")))
    assert set(c) == {"run_normal", "run_eco", "run_normal_conditions", "run_eco_conditions"}
    tagged = c["run_normal_conditions"]
    assert tagged.name == "{trip}-{tag}"
    assert tagged.run_ids(SimpleNamespace(trip="bin7", tag="cold_m7")) == ["bin7-normal-mpc-exact-hr5-cold_m7",
                                                                           "bin7-normal-rule-cold_m7"]
    with pytest.raises(ValueError, match=r"runs of bin8 \(eco\): \['bin8-eco-rule'\]; every ego trip.*those of bin7: "
                                          r"\['bin7-eco-mpc-estimated-hr20', 'bin7-eco-rule'\]"):
        wf.run_batches([r for r in runs(["bin7", "bin8"]) if not (r.trip == "bin8" and r.controller == "mpc"
                                                                  and r.drive == "eco")])
