"""The resources tool and the SLURM profile against the rules Snakemake parses (no pipeline run).

``python -m iptm.pipeline.resources RES --profile`` recovers each benchmark file's rule from its
path; a rule whose benchmark path no pattern names stops the tool (it did for optimum_refine), one
that a wrong pattern catches is requested another rule's resources. The profile's per-rule
requests must name rules that exist; a rule with a benchmark that the profile does not name (no
paper-run measurement: the sweep-only rules) must bring its own runtime and memory.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from iptm.pipeline.resources import requests_table, rule_of
from iptm.pipeline.script import open_workflow

ROOT = Path(__file__).resolve().parents[2]
WILDCARD = re.compile(r"\{(\w+)(?:,[^{}]*)?\}")   # {name} or {name,constraint}


@pytest.fixture(scope="module")
def rules(tmp_path_factory):
    """rule name -> (benchmark path relative to RES/benchmarks without .tsv, or None; its own
    resources), from the workflow Snakemake parses (the run rules are made by a function, one
    per drive: no text search finds them)."""
    res = tmp_path_factory.mktemp("results_resources")
    with open_workflow(ROOT, {"results_dir": str(res)}) as wf:
        out = {}
        for r in wf.rules:
            bench = str(r.benchmark) if r.benchmark else None
            rel = bench[len(f"{res}/benchmarks/"):-len(".tsv")] if bench else None
            out[r.name] = (rel, {k for k in r.resources if not k.startswith("_") and k != "tmpdir"})
        return out


def sample(template: str) -> str:
    """A benchmark path with its wildcards filled ({trip} -> bin7, {b} -> 7, ...)."""
    values = {"trip": "bin7", "b": "7", "run_id": "bin7-eco-mpc-exact-hr5", "drive": "eco",
              "mode": "glosa", "scen": "I"}
    return WILDCARD.sub(lambda m: values.get(m.group(1), "x"), template)


def test_every_benchmark_path_maps_to_its_rule(rules):
    found = {r: b for r, (b, _) in rules.items() if b}
    assert len(found) > 25
    assert {"run_normal", "run_eco"} <= set(found)
    # runs/{run_id} is written by two rules (optimum_run, spread_run): the run id tells them apart
    shared = {"optimum_run": "bin7-eco-dp", "spread_run": "bin7-eco-fatropwarm"}
    for rule, template in found.items():
        rel = sample(template)
        if template.startswith("runs/{run_id"):
            rel = f"runs/{shared[rule]}"
        assert rule_of(rel) == rule, (rule, template, rel)


def test_slurm_profile_requests_name_rules_with_benchmarks(rules):
    prof = yaml.safe_load((ROOT / "workflow" / "profiles" / "slurm" / "config.yaml").read_text())
    requested = set(prof["set-resources"])
    assert requested <= set(rules), f"profile requests for no rule: {sorted(requested - set(rules))}"
    for rule in sorted({r for r, (b, _) in rules.items() if b} - requested):
        assert {"runtime", "mem_mb"} <= rules[rule][1], (
            f"rule {rule}: a benchmark, no request in the SLURM profile and no runtime/mem_mb of its own")
    for group_rule in prof.get("groups", {}):
        assert group_rule in rules


def test_readme_requests_table_is_the_profiles():
    prof = yaml.safe_load((ROOT / "workflow" / "profiles" / "slurm" / "config.yaml").read_text())
    text = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- BEGIN slurm_requests[^\n]*-->\n(.*?)\n<!-- END slurm_requests -->", text, re.S)
    assert m, "README: no slurm_requests block"
    assert m.group(1) == requests_table(prof["set-resources"]), (
        "README's SLURM requests differ from workflow/profiles/slurm/config.yaml; the table is\n"
        + requests_table(prof["set-resources"]))
