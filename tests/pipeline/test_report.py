"""The HTML report of the shared run (`snakemake all --report`; RUN in pipeline_helpers): every
figure and every table of the run is in it, with a caption and a category; the claims page lists
every claim with its verdict; the front page links the categories."""
from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from pipeline_helpers import smk

pytestmark = pytest.mark.slow


def _script_var(html: str, name: str):
    """The JSON Snakemake's report template assigns to ``var <name>`` in a script element (its id
    is the name, or the name with a hyphen: ``workflow-desc`` holds ``workflow_desc``)."""
    m = re.search(rf'<script id="[\w-]+">\s*var {name} = (.*?);\s*</script>', html, re.S)
    assert m, f"no {name} in the report"
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def report(checkout, res, tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "report.html"
    smk(checkout, "all", "--report", str(path))
    return path.read_text()


def test_every_figure_and_table_of_the_run_is_in_the_report(report, res):
    results = _script_var(report, "results")
    by_name = {r["name"]: r for r in results.values()}
    figures = sorted(p.name for p in (res / "figures").glob("*.png"))
    tables = sorted(p.stem for p in (res / "tables").glob("*.csv"))
    assert len(figures) >= 18 and "optimum_gap.png" in figures
    missing = [f for f in figures if f not in by_name] + [t for t in tables if f"{t}.html" not in by_name]
    assert not missing, f"not in the report: {missing}"
    for name in [*figures, *(f"{t}.html" for t in tables), "provenance.html"]:
        r = by_name[name]
        assert len(re.sub("<[^>]+>", "", r["caption"]).split()) >= 12, name   # a caption, not a stub
        assert r["mime_type"] == ("image/png" if name.endswith(".png") else "text/html"), name
    contents = pd.read_csv(res / "report" / "contents.csv")
    assert set(contents.file.map(lambda f: f.split("/")[-1])) == set(by_name)
    categories = _script_var(report, "categories")
    assert {"1 Claims and verdicts", "4 Paper results: fuel and engine use", "Provenance"} <= set(categories)
    assert "Contents" in _script_var(report, "workflow_desc")


def test_claims_page_shows_every_claim_with_its_verdict(res):
    claims = pd.read_csv(res / "tables" / "claims.csv")
    page = (res / "report" / "tables" / "claims.html").read_text()
    for c in claims.itertuples():
        assert f"<td class=\"text\">{c.claim}</td>" in page
    assert "check_verdict" in page and ("known miss" in page or "FAIL" in page or "pass" in page)
    prov = (res / "report" / "provenance.html").read_text()
    assert "git commit" in prov and "casadi" in prov and "<dd>24</dd>" in prov   # 16 runs + 4 DP + 4 ECMS
