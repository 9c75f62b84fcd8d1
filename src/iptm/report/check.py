"""The tolerance check: paper bands (claims.csv verdicts) and regression against our reference.

Fails (returns problems) on
- any claim with verdict ``miss`` that is neither a benchmark claim nor a known miss listed in
  conf/tolerances.yaml with its analysis;
- any run of the reference whose value moved beyond the regression tolerance, or that is missing;
- any run of a controller listed under ``charge_sustaining`` that ends outside +-``soc_end_rel`` of
  its SOC_init (the paper's comparison needs charge-sustaining runs).
- a claims table in which no case-comparing claim was evaluated (every one ``not run`` or
  informative; the ``case_free_claims`` of tolerances.yaml, which read whatever runs exist, do not
  count): a check that evaluates nothing must not pass.
Writes a verdicts table with one row per check.
"""
from __future__ import annotations

from typing import Any, Mapping

import pandas as pd

VERDICT_COLUMNS = ["check", "item", "ours", "expected", "verdict"]


def check_claims(claims: pd.DataFrame, tol: Mapping[str, Any]) -> pd.DataFrame:
    known = tol.get("known_misses") or {}
    bench = set(tol.get("benchmark_claims") or [])
    rows = []
    for _, c in claims.iterrows():
        v = c.verdict
        if v == "miss" and c.claim in bench:
            v = "miss (benchmark, not failed)"
        elif v == "miss" and c.claim in known:
            v = "known miss"
        elif v == "miss":
            v = "FAIL"
        rows.append({"check": "paper band", "item": c.claim, "ours": c.ours, "expected": c.band, "verdict": v})
    free = set(tol.get("case_free_claims") or [])
    evaluated = int((claims.verdict.isin(["pass", "miss"]) & ~claims.claim.isin(free)).sum())
    rows.append({"check": "paper band", "item": "claims evaluated", "ours": str(evaluated),
                 "expected": ">= 1 case-comparing claim with a band evaluated on this sweep's runs",
                 "verdict": "pass" if evaluated else "FAIL"})
    return pd.DataFrame(rows, columns=VERDICT_COLUMNS)


def check_regression(summary: pd.DataFrame, reference: pd.DataFrame, tol: Mapping[str, Any]) -> pd.DataFrame:
    cols = tol["regression"]["columns"]
    ours = summary.set_index("run_id")
    rows = []
    for _, ref in reference.iterrows():
        rid = ref.run_id
        if rid not in ours.index:
            rows.append({"check": "regression", "item": rid, "ours": "missing", "expected": "present",
                         "verdict": "FAIL"})
            continue
        for col, t in cols.items():
            if col not in reference.columns:
                continue
            a, b = float(ours.loc[rid, col]), float(ref[col])
            limit = t["abs"] + t["rel"] * abs(b)
            ok = abs(a - b) <= limit
            rows.append({"check": "regression", "item": f"{rid}:{col}", "ours": f"{a:.6g}",
                         "expected": f"{b:.6g} +- {limit:.3g}", "verdict": "pass" if ok else "FAIL"})
    return pd.DataFrame(rows, columns=VERDICT_COLUMNS)


def check_charge_sustaining(summary: pd.DataFrame, tol: Mapping[str, Any]) -> pd.DataFrame:
    cs = tol.get("charge_sustaining") or {}
    rows = []
    if not cs:
        return pd.DataFrame(rows, columns=VERDICT_COLUMNS)
    band = float(cs["soc_end_rel"])
    for r in summary[summary.controller.isin(cs["controllers"])].itertuples():
        rel = float(r.soc_end) / float(r.soc_init) - 1.0
        ok = abs(rel) <= band + 1e-12
        rows.append({"check": "charge sustaining", "item": r.run_id,
                     "ours": f"SOC {r.soc_init:.4f} -> {r.soc_end:.4f} ({100 * rel:+.2f} %)",
                     "expected": f"within +-{100 * band:g} % of SOC_init", "verdict": "pass" if ok else "FAIL"})
    return pd.DataFrame(rows, columns=VERDICT_COLUMNS)


def run_checks(claims: pd.DataFrame, summary: pd.DataFrame, reference: pd.DataFrame | None,
               tol: Mapping[str, Any]) -> tuple[pd.DataFrame, list[str]]:
    parts = [check_claims(claims, tol), check_charge_sustaining(summary, tol)]
    if reference is not None:
        parts.append(check_regression(summary, reference, tol))
    table = pd.concat(parts, ignore_index=True)
    failures = [f"{r.check} {r.item}: ours {r.ours}, expected {r.expected}"
                for r in table.itertuples() if r.verdict == "FAIL"]
    return table, failures
