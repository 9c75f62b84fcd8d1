"""Self-contained HTML pages of the result tables, for the Snakemake HTML report.

The report shows a PNG or an HTML file in its viewer and offers anything else (a CSV) only as a
download, so each table of ``all`` is also written as an HTML page: the CSV's rows and columns as
they are (numbers to 4 significant digits, text unchanged), verdicts coloured. Two pages combine
files: the claims page (claims.csv with the tolerance check's verdict of each claim and, for a
known miss, its analysis from conf/tolerances.yaml) and the provenance page (the commit and
package versions recorded by the runs, the config the pipeline was run with).
"""
from __future__ import annotations

import html
import math
import numbers
from collections import Counter
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

_STYLE = """
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif; font-size: 13px;
       margin: 12px 16px; color: #1f2328; }
h1 { font-size: 17px; margin: 0 0 4px 0; }
p.intro { margin: 0 0 10px 0; max-width: 70em; color: #444; }
p.source { margin: 0 0 10px 0; color: #666; font-size: 12px; }
table { border-collapse: collapse; }
th, td { border: 1px solid #d0d7de; padding: 3px 6px; vertical-align: top; text-align: left; }
th { background: #f0f3f6; position: sticky; top: 0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.text { max-width: 42em; }
tr:nth-child(even) td { background: #fafbfc; }
td.v-pass { background: #dafbe1 !important; }
td.v-miss, td.v-fail { background: #ffebe9 !important; font-weight: 600; }
td.v-known { background: #fff8c5 !important; }
td.v-info { background: #eef1f4 !important; }
details summary { cursor: pointer; color: #0969da; }
dl { display: grid; grid-template-columns: max-content auto; gap: 2px 14px; margin: 0 0 12px 0; }
dt { font-weight: 600; } dd { margin: 0; }
"""

VERDICT_COLUMNS = ("verdict", "check_verdict")


def fmt(x: Any) -> str:
    """A cell: floats to 4 significant digits (thousands without exponent), text as is."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    if isinstance(x, numbers.Integral):
        return str(int(x))
    if isinstance(x, numbers.Real):
        x = float(x)
        if x != 0 and abs(x) >= 1e4:
            return f"{x:,.0f}"
        if float(x).is_integer() and abs(x) < 1e4:
            return f"{int(x)}"
        return f"{x:.4g}"
    return str(x)


def verdict_class(v: str) -> str:
    v = str(v).lower()
    if v.startswith("known"):
        return "v-known"
    if v.startswith("pass"):
        return "v-pass"
    if v.startswith("fail"):
        return "v-fail"
    if v.startswith("miss"):
        return "v-miss"
    return "v-info"


def _cell(col: str, x: Any) -> str:
    text = html.escape(fmt(x))
    if col in VERDICT_COLUMNS:
        return f'<td class="{verdict_class(fmt(x))}">{text}</td>'
    is_num = isinstance(x, numbers.Real) and not isinstance(x, bool) and fmt(x) != ""
    return f'<td class="{"num" if is_num else "text"}">{text}</td>'


def table_rows_html(df: pd.DataFrame) -> str:
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in df.columns)
    body = "\n".join("<tr>" + "".join(_cell(str(c), x) for c, x in zip(df.columns, row)) + "</tr>"
                     for row in df.itertuples(index=False, name=None))
    return f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody>\n</table>"


def page(title: str, body: str, intro: str = "", source: str = "") -> str:
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>",
             f"<h1>{html.escape(title)}</h1>"]
    if intro:
        parts.append(f'<p class="intro">{html.escape(intro)}</p>')
    if source:
        parts.append(f'<p class="source">{html.escape(source)}</p>')
    parts += [body, "</body></html>", ""]
    return "\n".join(parts)


def table_page(df: pd.DataFrame, title: str, intro: str = "", source: str = "") -> str:
    """One table as a page: ``source`` names the CSV it was rendered from."""
    n = f"{len(df)} row{'s' if len(df) != 1 else ''}"
    return page(title, table_rows_html(df), intro, f"{source} ({n})" if source else n)


def claims_frame(claims: pd.DataFrame, verdicts: pd.DataFrame,
                 known_misses: Mapping[str, str]) -> pd.DataFrame:
    """claims.csv with the tolerance check's verdict of each claim (pass, known miss, FAIL, ...)
    and the analysis of a known miss."""
    band = verdicts[verdicts["check"] == "paper band"].set_index("item")["verdict"]
    out = claims.copy()
    out["check_verdict"] = [band.get(c, "") for c in out["claim"]]
    out["known_miss_analysis"] = [known_misses.get(c, "") if v == "known miss" else ""
                                  for c, v in zip(out["claim"], out["check_verdict"])]
    return out


def verdict_counts(verdicts: Iterable[str]) -> str:
    c = Counter(str(v) for v in verdicts if str(v))
    return ", ".join(f"{n} {v}" for v, n in sorted(c.items(), key=lambda kv: (-kv[1], kv[0])))


def claims_page(claims: pd.DataFrame, verdicts: pd.DataFrame, known_misses: Mapping[str, str],
                source: str = "") -> str:
    df = claims_frame(claims, verdicts, known_misses)
    intro = ("Each claim of the paper with our value, the band it is checked against and two verdicts: "
             "verdict (claims.csv: pass, miss, info, not run) and check_verdict (the tolerance check: a miss "
             "listed in conf/tolerances.yaml known_misses with its analysis is a known miss, any other miss "
             "fails the check). Check verdicts of this run: " + verdict_counts(df["check_verdict"]) + ".")
    return table_page(df, "Claims of the paper and their verdicts", intro, source)


def _distinct(values: Iterable[Any]) -> list[tuple[str, int]]:
    return sorted(Counter(str(v) for v in values).items(), key=lambda kv: (-kv[1], kv[0]))


def _kernels(k: Mapping[str, Any] | None) -> str:
    if not k:
        return "not recorded"
    return f"{' '.join(k.get('numpy_dispatch_in_use') or ['baseline only'])}; {k.get('openblas_core')}"


def provenance_page(records: Sequence[Mapping[str, Any]], settings: Mapping[str, Any],
                    built_by: Mapping[str, Any]) -> str:
    """What made the results: the git commits and package versions the runs recorded
    (``runs/<id>/provenance.json``; several values are listed with their counts: results made by
    different code), the pipeline's settings, and the provenance of the job that wrote the pages."""
    def dl(items: Iterable[tuple[str, str]]) -> str:
        return "<dl>" + "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in items) + "</dl>"

    n = len(records)

    def commit(r: Mapping[str, Any]) -> str:
        g = r.get("git") or {}
        if not g.get("commit"):
            return f"unknown ({g.get('reason', 'not recorded')})"
        return g["commit"] + (" (uncommitted changes)" if g.get("dirty") else "")

    def many(vals: list[tuple[str, int]]) -> str:
        return "; ".join(v if len(vals) == 1 else f"{v} ({k} runs)" for v, k in vals)

    runs = [("runs recorded", str(n)), ("git commit", many(_distinct(commit(r) for r in records))),
            ("python", many(_distinct(r.get("python") for r in records))),
            ("platform", many(_distinct(r.get("platform") for r in records))),
            ("CPU", many(_distinct(r.get("cpu", "not recorded") for r in records))),
            ("numpy kernels (dispatch targets in use; OpenBLAS core)",
             many(_distinct(_kernels(r.get("kernels")) for r in records)))]
    pkgs = sorted({p for r in records for p in (r.get("packages") or {})})
    rows = [{"package": p, "version": many(_distinct((r.get("packages") or {}).get(p) for r in records))}
            for p in pkgs]
    body = ["<h2>Runs (closed-loop, DP and A-ECMS)</h2>", dl(runs),
            table_rows_html(pd.DataFrame(rows, columns=["package", "version"])),
            "<h2>Pipeline settings</h2>", dl((k, str(v)) for k, v in settings.items()),
            "<h2>These report pages</h2>",
            dl([("git commit", commit(built_by)), ("python", str(built_by.get("python")))])]
    return page("Provenance", "\n".join(body),
                "The code and libraries that made these results, as each run recorded them, and the "
                "config the pipeline was run with (every run folder also holds its own config.yaml).")
