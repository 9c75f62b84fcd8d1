"""The resources tool and the SLURM profile against the rule files (static: no pipeline run).

``python -m iptm.pipeline.resources RES --profile`` recovers each benchmark file's rule from its
path; a rule whose benchmark path no pattern names stops the tool (it did for optimum_refine), one
that a wrong pattern catches is requested another rule's resources. The profile's per-rule
requests must name rules that exist; a rule with a benchmark that the profile does not name (no
paper-run measurement: the sweep-only rules) must bring its own runtime and memory.
"""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from iptm.pipeline.resources import requests_table, rule_of

ROOT = Path(__file__).resolve().parents[2]
RULE_FILES = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
RULE = re.compile(r"^rule (\w+):", re.M)
OWN = re.compile(r"^    resources:\n(?:\s+\w+=.+\n)*", re.M)
BENCH = re.compile(r'^    benchmark:\n\s+f"\{RES\}/benchmarks/([^"]+)\.tsv"', re.M)


def rule_blocks() -> dict[str, str]:
    out: dict[str, str] = {}
    for f in RULE_FILES:
        text = f.read_text()
        starts = [(m.start(), m.group(1)) for m in RULE.finditer(text)] + [(len(text), "")]
        for (a, name), (b, _) in zip(starts, starts[1:]):
            out[name] = text[a:b]
    return out


def rules_and_benchmarks() -> dict[str, str | None]:
    return {name: (m.group(1) if (m := BENCH.search(block)) else None) for name, block in rule_blocks().items()}


def sample(template: str) -> str:
    """A benchmark path with its wildcards filled ({{trip}} -> bin7, {{b}} -> 7, ...)."""
    values = {"trip": "bin7", "b": "7", "run_id": "bin7-eco-mpc-exact-hr5", "drive": "eco",
              "mode": "glosa", "scen": "I"}
    return re.sub(r"\{\{(\w+)\}\}", lambda m: values.get(m.group(1), "x"), template)


def test_every_benchmark_path_maps_to_its_rule():
    found = {r: b for r, b in rules_and_benchmarks().items() if b}
    assert len(found) > 25
    # runs/{run_id} is written by three rules (run, optimum_run, spread_run): the run id tells them apart
    shared = {"run": "bin7-eco-mpc-exact-hr5", "optimum_run": "bin7-eco-dp", "spread_run": "bin7-eco-fatropwarm"}
    for rule, template in found.items():
        rel = sample(template)
        if template == "runs/{{run_id}}":
            rel = f"runs/{shared[rule]}"
        assert rule_of(rel) == rule, (rule, template, rel)


def test_slurm_profile_requests_name_rules_with_benchmarks():
    prof = yaml.safe_load((ROOT / "workflow" / "profiles" / "slurm" / "config.yaml").read_text())
    rules = rules_and_benchmarks()
    requested = set(prof["set-resources"])
    assert requested <= set(rules), f"profile requests for no rule: {sorted(requested - set(rules))}"
    blocks = rule_blocks()
    for rule in sorted({r for r, b in rules.items() if b} - requested):
        own = OWN.search(blocks[rule])
        assert own and "runtime=" in own.group(0) and "mem_mb=" in own.group(0), (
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
