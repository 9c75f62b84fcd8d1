"""The HTML report's pieces without a pipeline run: the contents table and its captions, the table
pages, the claims page's join with the check verdicts, the provenance page, and the figures that
must read honestly (bars from zero, on the fuel basis the claims use)."""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd
import pytest
import yaml

from iptm.config import load_config
from iptm.pipeline.stats import StatsSetup, savings_stats, trip_savings
from iptm.report.tables import SUMMARY_COLUMNS, claims_table, summary_row
from iptm.pipeline.workflow import CAPTIONS_DIR
from iptm.report.contents import ENTRIES, ContentsError, caption_file, entry, labels
from iptm.report.figure_index import figure_readme
from iptm.report.html_pages import claims_frame, fmt, provenance_page, table_page
from iptm.report.paper_figures import fuel_bars, horizon_bars
from iptm.run.sweep import SweepSetup

REPO = Path(__file__).resolve().parents[2]
TOL = yaml.safe_load((REPO / "conf" / "tolerances.yaml").read_text())


def test_every_entry_has_a_caption_that_names_what_it_matches():
    captions = REPO / CAPTIONS_DIR
    for e in ENTRIES:
        text = caption_file(e, captions).read_text()
        assert len(text.split()) >= 12, e.caption
        if e.kind == "figure":   # a figure says which paper figure it matches, or that it has none
            assert re.search(r"[Mm]atches [^.]*paper|Beyond the paper|No paper counterpart", text), e.caption
    used = {f"{e.caption}.rst" for e in ENTRIES}
    assert {p.name for p in captions.glob("*.rst")} == used   # no orphan caption


def test_a_figure_without_an_entry_is_an_error_naming_it(tmp_path):
    with pytest.raises(ContentsError, match="'new_figure.png' has no entry"):
        entry("new_figure.png")
    with pytest.raises(ContentsError, match="'new_figure.png' has no entry"):
        figure_readme(["results/figures/fuel_summary.png", "results/figures/new_figure.png"])
    e = entry("fuel_summary.png")
    with pytest.raises(ContentsError, match="does not exist"):
        caption_file(e, tmp_path)


def test_figure_index_lists_the_optimum_figures():
    """The two optimum figures read "not in the index" before they had entries."""
    text = figure_readme(["r/figures/optimum_gap.png", "r/figures/optimum_mpc_vs_dp.pdf",
                          "r/figures/trajectories_bin7_scenarioII.png"])
    assert "not in the index" not in text
    assert "| `optimum_gap.png` | Beyond the paper: every run's fuel above the DP optimum" in text
    assert "Scenario II cases overlaid" in text
    assert labels("trajectories_bin10_scenarioI.png") == {"title": "Scenario I trajectories", "bin": "10"}


def test_cells_and_table_page():
    assert [fmt(x) for x in (85.23456, 0.601234, 5.0, 123456.7, float("nan"), "pass", 1e-5)] == \
        ["85.23", "0.6012", "5", "123,457", "", "pass", "1e-05"]
    df = pd.DataFrame({"item": ["a<b", "c"], "value": [1.23456, 2.0], "verdict": ["pass", "FAIL"]})
    page = table_page(df, "T", source="tables/t.csv")
    assert "a&lt;b" in page and '<td class="num">1.235</td>' in page
    assert '<td class="v-pass">pass</td>' in page and '<td class="v-fail">FAIL</td>' in page
    assert "tables/t.csv (2 rows)" in page


def test_claims_page_joins_check_verdicts_and_known_miss_analyses():
    claims = pd.DataFrame({"claim": ["R1", "R2", "R7"], "verdict": ["miss", "miss", "pass"]})
    verdicts = pd.DataFrame({"check": ["paper band"] * 3 + ["regression"],
                             "item": ["R1", "R2", "R7", "R1"],
                             "verdict": ["known miss", "FAIL", "pass", "pass"]})
    out = claims_frame(claims, verdicts, {"R1": "because of X", "R2": "stale text", "R7": "unused"})
    assert list(out.check_verdict) == ["known miss", "FAIL", "pass"]
    # only a known miss carries its analysis; a FAIL's is not shown as if it explained it
    assert list(out.known_miss_analysis) == ["because of X", "", ""]


def test_provenance_page_lists_every_commit_with_its_count():
    rec = {"python": "3.11.2", "platform": "Linux", "packages": {"numpy": "2.0.0"},
           "git": {"commit": "a" * 40, "dirty": False}}
    other = {**rec, "git": {"commit": "b" * 40, "dirty": True}}
    page = provenance_page([rec, rec, other], {"results_dir": "results", "overrides": "(none)"}, rec)
    assert f"{'a' * 40} (2 runs)" in page and f"{'b' * 40} (uncommitted changes) (1 runs)" in page
    assert "<dd>3</dd>" in page and "numpy" in page and "2.0.0" in page


# --- figures on the claims' fuel basis --------------------------------------------------------

def _summary(rows: dict[str, tuple[float, float, float]]) -> pd.DataFrame:
    """run id -> (raw fuel, SOC-corrected fuel, SOC_end); SOC_init 0.6."""
    out = [summary_row(rid, {"fuel_g": raw, "fuel_corr_g": corr, "engine_on_ratio": 0.5, "soc_init": 0.6,
                             "soc_end": soc_end, "violations": []})
           for rid, (raw, corr, soc_end) in rows.items()]
    return pd.DataFrame(out, columns=SUMMARY_COLUMNS)


def _paper_runs(bin_: int, b_soc_end: float = 0.6) -> dict[str, tuple[float, float, float]]:
    """One bin's paper runs; raw and corrected fuel differ (by 2 g) so the basis shows."""
    r = {f"bin{bin_}-normal-rule": (100.0, 102.0, 0.6), f"bin{bin_}-normal-mpc-exact-hr5": (90.0, 95.0, b_soc_end),
         f"bin{bin_}-normal-mpc-estimated-hr5": (95.0, 97.0, 0.6), f"bin{bin_}-eco-rule": (80.0, 82.0, 0.6),
         f"bin{bin_}-eco-mpc-exact-hr5": (70.0, 72.0, 0.6), f"bin{bin_}-eco-mpc-estimated-hr5": (72.0, 74.0, 0.6),
         f"bin{bin_}-eco-mpc-exact-hr20": (71.0, 73.0, 0.6), f"bin{bin_}-eco-mpc-estimated-hr20": (71.5, 73.5, 0.6)}
    return r


def test_fuel_summary_bars_start_at_zero_on_the_claims_basis():
    """Bin 7: every run within +-1 % SOC -> raw fuel. Bin 8: B ends at 0.58 (-3.3 %) -> Scenario I
    of bin 8 on SOC-corrected fuel, marked *; Scenario II of bin 8 stays raw."""
    cfg = load_config()
    s = _summary(_paper_runs(7) | _paper_runs(8, b_soc_end=0.58))
    fig = fuel_bars(s, SweepSetup.from_config(cfg), [7, 8], 5, soc_tol=0.01)
    ax1, ax2 = fig.axes
    assert ax1.get_ylim()[0] == 0.0 and ax2.get_ylim()[0] == 0.0
    heights = [[round(b.get_height(), 6) for b in c] for c in ax1.containers]   # per case, per bin
    assert heights == [[100.0, 102.0], [90.0, 95.0], [95.0, 97.0]]            # A, B, C: bin 7 raw, bin 8 corrected
    assert [t.get_text() for t in ax1.get_xticklabels()] == ["bin #7", "bin #8*"]
    assert ax1.get_ylabel() == "trip fuel [g], raw (* SOC-corrected)" and ax2.get_ylabel() == "trip fuel [g], raw"
    assert [[round(b.get_height(), 6) for b in c] for c in ax2.containers][2] == [70.0, 70.0]   # III raw
    texts = sorted(t.get_text() for t in ax1.texts)
    # B vs A: bin 7 raw 90/100 - 1 = -10.0 %, bin 8 corrected 95/102 - 1 = -6.9 %
    assert "-10.0%" in texts and "-6.9%" in texts
    # the claim R1 compares the same basis: its bin-8 saving is the corrected one
    r1 = claims_table(s, SweepSetup.from_config(cfg), TOL).set_index("claim").loc["R1", "ours"]
    assert "bin 7: 10.00 % (corrected 6.86 %)" in r1 and "bin 8: 6.86 % (raw 10.00 %)" in r1
    plt.close("all")


def test_horizon_bars_from_zero_with_the_gap_R8_reads():
    cfg = load_config()
    s = _summary(_paper_runs(7) | _paper_runs(8))
    fig = horizon_bars(s, SweepSetup.from_config(cfg), [7, 8], (5, 20), soc_tol=0.01)
    ax = fig.axes[0]
    assert ax.get_ylim()[0] == 0.0
    gaps = sorted(t.get_text() for t in ax.texts)
    assert gaps == ["|IV-III| 0.50 g", "|IV-III| 2.00 g"]       # 72 - 70 at H_r 5, 71.5 - 71 at 20
    plt.close("all")


def test_stats_savings_on_each_pairs_basis():
    """Two egos of bin 7: q25 sustains (raw saving 1 - 90/100 = 10 %), q75's B ends outside
    (corrected 1 - 95/102 = 6.863 %): the mean is 8.431 %, the basis 'raw, 1 of 2 corrected'."""
    cfg = load_config(["sweep=bins_all", "sweep.bins=[7]", "sweep.ego_energy_quantiles=[0.25,0.75]"])
    rows = {}
    for trip, b_soc in (("bin7_q25", 0.6), ("bin7_q75", 0.58)):
        for h in (5, 20):
            rows |= {f"{trip}-normal-mpc-exact-hr{h}": (90.0, 95.0, b_soc), f"{trip}-normal-mpc-estimated-hr{h}": (95.0, 97.0, 0.6),
                     f"{trip}-eco-mpc-exact-hr{h}": (70.0, 72.0, 0.6), f"{trip}-eco-mpc-estimated-hr{h}": (72.0, 74.0, 0.6)}
        rows |= {f"{trip}-normal-rule": (100.0, 102.0, 0.6), f"{trip}-eco-rule": (80.0, 82.0, 0.6)}
    s = _summary(rows)
    trips = trip_savings(s, StatsSetup.from_config(cfg), soc_tol=0.01)
    ba = trips[(trips.saving == "B vs A") & (trips.h_r == 5)].set_index("trip")
    assert ba.loc["bin7_q25", "saving_pct"] == pytest.approx(10.0) and ba.loc["bin7_q25", "basis"] == "raw"
    assert ba.loc["bin7_q75", "saving_pct"] == pytest.approx(100 * (1 - 95 / 102))
    assert ba.loc["bin7_q75", "basis"] == "corrected"
    st = savings_stats(trips, StatsSetup.from_config(cfg).stats).set_index(["saving", "h_r", "scope"])
    r = st.loc[("B vs A", 5, "7")]
    assert r.mean_pct == pytest.approx((10.0 + 100 * (1 - 95 / 102)) / 2) and r.basis == "raw, 1 of 2 corrected"
    # the claims read the same mean (R1 over the bin's egos, each on its pair's basis)
    r1 = claims_table(s, SweepSetup.from_config(cfg), TOL).set_index("claim").loc["R1", "ours"]
    assert r1.startswith(f"bin 7: {r.mean_pct:.2f} %")


def _render_rst(text: str) -> str:
    """Render rst as Snakemake's report does (docutils' html writer), raising on any warning or
    error docutils would otherwise print into the page (an undefined |substitution|, a link to a
    target that does not exist)."""
    from docutils.core import publish_parts
    return publish_parts(text, writer="html", settings_overrides={"halt_level": 2, "report_level": 2})["html_body"]


def test_every_caption_and_the_front_page_render_without_rst_errors():
    import jinja2
    from docutils.utils import SystemMessage

    for p in sorted((REPO / CAPTIONS_DIR).glob("*.rst")):
        try:
            _render_rst(p.read_text())
        except SystemMessage as e:
            pytest.fail(f"{p.name}: {e}")
    # the front page is a Jinja template over the report's categories (names with colons among them)
    cats = {type("Category", (), {"name": c, "__lt__": lambda a, b: a.name < b.name})(): {}
            for c in sorted({e.category for e in ENTRIES})}

    class Snakemake:
        config = {"results_dir": "results", "overrides": ["traffic=small"]}

    env = jinja2.Environment(autoescape=False)
    src = env.from_string((REPO / "workflow" / "report" / "workflow.rst").read_text())
    html = _render_rst(src.render(snakemake=Snakemake, categories=cats, files=[]))
    for c in cats:
        assert f">{c.name}</a>" in html   # each category is a link on the front page
    assert any(":" in c.name for c in cats)
