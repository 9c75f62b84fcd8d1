"""Every rule script runs outside Snakemake through its mock_snakemake entry (iptm.pipeline.script).

The static test reads each script's entry (the rule it names and its example wildcards) and builds
that job on the default config's parsed Snakefile; the end-to-end test runs the cycle baseline and
its figure as plain ``python`` processes in a copy of the checkout and compares them with the same
job run by Snakemake.
"""
from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from pipeline_helpers import REPO, copy_checkout, smk

from iptm.pipeline.script import MockError, mock_snakemake, open_workflow, rule_job

SCRIPTS = sorted((REPO / "workflow" / "scripts").glob("*.py"))
PYTHON = sys.executable


def _entry(path: Path) -> tuple[str, dict[str, str]]:
    """(rule, example wildcards) of a script's `if "snakemake" not in globals():` entry."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.If) and ast.unparse(node.test) == "'snakemake' not in globals()":
            (assign,) = node.body
            assert isinstance(assign, ast.Assign) and ast.unparse(assign.targets[0]) == "snakemake"
            call = assign.value
            assert isinstance(call, ast.Call) and ast.unparse(call.func) == "mock_snakemake"
            return call.args[0].value, {k.arg: k.value.value for k in call.keywords}
    raise AssertionError(f"{path.name}: no `if \"snakemake\" not in globals():` entry")


@pytest.fixture(scope="module")
def default_workflow(tmp_path_factory):
    res = tmp_path_factory.mktemp("results_default")
    with open_workflow(REPO, {"results_dir": str(res)}) as wf:
        yield wf


def test_every_script_has_a_standalone_entry_for_a_job_of_the_default_run(default_workflow):
    from snakemake.dag import DAG  # after snakemake.api (open_workflow): snakemake.dag alone is a circular import
    from snakemake.jobs import Job

    wf = default_workflow
    assert len(SCRIPTS) == 34
    # every file a default `snakemake all` job reads: the inputs of `all` and of the rules without
    # wildcards (they gather the wildcard jobs' outputs)
    consumed = set()
    for r in wf.rules:
        if not r.wildcard_names:
            consumed.update(str(f) for f in Job(r, DAG(wf, rules=[r]), {}).input)
    for path in SCRIPTS:
        text = path.read_text()
        assert "sys.path" not in text, f"{path.name} still edits sys.path"
        rule, wc = _entry(path)
        assert Path(wf.get_rule(rule).script).name == path.name, f"{path.name} names rule {rule}, not its own"
        sm = rule_job(wf, rule, wc, check_inputs=False)
        assert sm.rule == rule and dict(sm.wildcards.items()) == wc
        if wc:  # an example wildcard names a job the default run makes
            assert any(str(f) in consumed for f in sm.output), \
                f"{path.name}: the example {rule} {wc} is no job of the default `all` (outputs {list(sm.output)})"


def test_bad_rule_or_wildcards_stop_with_one_message(default_workflow):
    wf = default_workflow
    with pytest.raises(MockError, match=r"rule 'run_cas': not a rule with a script; allowed: .*run,"):
        rule_job(wf, "run_cas", {"run_id": "bin7-normal-rule"})
    with pytest.raises(MockError, match=r"wildcards \['run_id'\]: not allowed; allowed: exactly \['trip'\]"):
        rule_job(wf, "run_normal", {"run_id": "bin7-normal-rule"})
    with pytest.raises(MockError, match=r"not allowed by its wildcard_constraints .*'trip': 'bin"):
        rule_job(wf, "run_normal", {"trip": "sporty7"})
    with pytest.raises(MockError, match=r"input .*/runs/cycle-udds-rule/trajectory.parquet does not exist"):
        rule_job(wf, "cycle_figure", {})


def test_another_rule_takes_its_own_wildcards_not_the_scripts_example(tmp_path):
    """run_case.py's example is rule run_normal's trip=bin7; with --rule optimum_run the job is
    named by run_id alone (the example's trip is no wildcard of that rule). The job is found, and
    stops on its missing input, not on the wildcards."""
    argv = ["--rule", "optimum_run", "--config", f"results_dir={tmp_path}", "--", "run_id=bin7-normal-dp"]
    with pytest.raises(SystemExit, match=r"input .*/ego/bin7/trip_normal.parquet does not exist"):
        mock_snakemake("run_normal", argv=argv, root=REPO, trip="bin7")


def _script(checkout: Path, name: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([PYTHON, str(checkout / "workflow" / "scripts" / name), *args],
                          cwd=cwd, capture_output=True, text=True)


@pytest.mark.slow
def test_script_run_standalone_equals_the_snakemake_job(tmp_path):
    co = copy_checkout(tmp_path / "iptm")
    elsewhere = tmp_path / "elsewhere"  # the mock finds the checkout from the script's own path
    elsewhere.mkdir()
    smk(co, str(co / "res_smk/runs/cycle-udds-rule/summary.json"), res=str(co / "res_smk"), overrides=(),
        jobs="-j1")

    out = _script(co, "cycle_baseline.py", "--config", f"results_dir={co / 'res_mock'}", cwd=elsewhere)
    assert out.returncode == 0, out.stderr[-3000:]
    run_smk, run_mock = co / "res_smk/runs/cycle-udds-rule", co / "res_mock/runs/cycle-udds-rule"
    # the same job: the same params (config.yaml is the rule's config slice) and the same results
    assert (run_mock / "config.yaml").read_text() == (run_smk / "config.yaml").read_text()
    assert json.loads((run_mock / "summary.json").read_text()) == json.loads((run_smk / "summary.json").read_text())
    pd.testing.assert_frame_equal(pd.read_parquet(run_mock / "trajectory.parquet"),
                                  pd.read_parquet(run_smk / "trajectory.parquet"))
    assert "cycle udds: fuel" in (co / "res_mock/logs/cycle_baseline.log").read_text()  # the rule's log:

    out = _script(co, "cycle_figure.py", "--config", f"results_dir={co / 'res_mock'}", cwd=elsewhere)
    assert out.returncode == 0, out.stderr[-3000:]
    for ext in ("png", "pdf"):
        assert (co / f"res_mock/figures/cycle_udds_baseline_trajectory.{ext}").stat().st_size > 10_000

    # an override reaches the mock's config as it reaches Snakemake's: another cycle, other paths
    out = _script(co, "cycle_figure.py", "--config", f"results_dir={co / 'res_mock'}", 'overrides=["cycle.name=hwfet"]',
                  cwd=elsewhere)
    assert out.returncode != 0
    assert out.stderr.strip().splitlines()[-1] == (
        f"error: rule cycle_figure: input {co}/res_mock/runs/cycle-hwfet-rule/trajectory.parquet does not "
        f"exist (1 missing); make it first: .venv/bin/snakemake -j2 {co}/res_mock/runs/cycle-hwfet-rule/"
        "trajectory.parquet (with the same --config)")
