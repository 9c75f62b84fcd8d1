"""Savings over many ego trips with confidence intervals (SPEC 10.2) and per condition (10.3).

From summary.csv (one row per run) and the config's sweep:

- :func:`trip_savings`: one row per (saving, ego trip, condition tag, H_r) with the saving in %,
  ``1 - fuel(case) / fuel(ref)``, on the ego's own trip (both runs on the same trip), on the pair's
  fuel basis as the claims compare (raw fuel when both runs end within the SOC tolerance of
  conf/tolerances.yaml ``scoring``, else SOC-corrected; column ``basis``);
- :func:`savings_stats`: per saving and H_r, per bin and over all trips ("all"): n, mean, sample
  std and the two-sided confidence interval of the mean (:func:`mean_ci`), beside the paper's
  two-vehicle values (conf/stats);
- :func:`conditions_table`: per saving, H_r, condition (ambient, warm/cold start) and bin, the
  mean saving over the bin's egos.

What the interval means: the egos of a bin are picked at fixed quantiles of the bin's traction
energy (conf/sweep/bins_all.yaml), a stratified sample of the bin's trips, not a random one. The
t-interval treats the ego savings as independent draws from the bin's trip population; it is the
uncertainty of "the typical trip of this bin", under that approximation. "all" pools every ego
of every bin (equal egos per bin, so its mean is the mean of the bin means).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd
from scipy import stats as sps

from iptm.config.schema import ConfigError
from iptm.pipeline.stats_config import Saving, StatsConfig
from iptm.run.config import tagged_conditions
from iptm.run.sweep import SweepSetup, case_run, condition_tags, horizons, sweep_trips
from iptm.report.tables import BASIS_COLUMN, fuel_basis

TRIP_COLUMNS = ["saving", "case", "ref", "h_r", "tag", "bin", "trip", "saving_pct", "basis"]
STATS_COLUMNS = ["saving", "h_r", "scope", "n", "mean_pct", "std_pct", "ci_lo_pct", "ci_hi_pct",
                 "level", "method", "paper_pct", "basis"]
COND_COLUMNS = ["saving", "h_r", "tag", "t_amb_c", "start", "heating", "bin", "n", "saving_pct", "basis"]


def mean_ci(x: Sequence[float], level: float = 0.95, method: str = "t", n_resamples: int = 10000,
            seed: int = 0) -> tuple[float, float, float, float]:
    """(mean, sample std, lower, upper) of the two-sided ``level`` confidence interval of the mean.

    ``t``: mean +- t_{(1+level)/2, n-1} s / sqrt(n), s the sample standard deviation (ddof 1).
    ``bootstrap``: the (1-level)/2 and (1+level)/2 percentiles of the means of ``n_resamples``
    resamples with replacement (numpy default_rng(seed): fixed seed, same interval).
    With n = 1 the interval is undefined (nan, nan)."""
    a = np.asarray(x, float)
    a = a[np.isfinite(a)]
    n = a.size
    if n == 0:
        return (float("nan"),) * 4  # type: ignore[return-value]
    mean = float(a.mean())
    if n == 1:
        return mean, float("nan"), float("nan"), float("nan")
    sd = float(a.std(ddof=1))
    if method == "t":
        half = float(sps.t.ppf(0.5 + level / 2, n - 1)) * sd / np.sqrt(n)
        return mean, sd, mean - half, mean + half
    if method == "bootstrap":
        rng = np.random.default_rng(seed)
        means = a[rng.integers(0, n, size=(n_resamples, n))].mean(axis=1)
        lo, hi = np.percentile(means, [50 * (1 - level), 50 * (1 + level)])
        return mean, sd, float(lo), float(hi)
    raise ValueError(f"stats.method={method!r}; allowed: t, bootstrap")


@dataclass(frozen=True, kw_only=True)
class StatsSetup(SweepSetup):
    """The statistics' typed config: the sweep's (:class:`iptm.run.sweep.SweepSetup`) and the stats
    group, built once by the script (``StatsSetup.from_config(params.cfg)``)."""
    stats: StatsConfig


def _pair_horizons(st: StatsSetup, s: Saving) -> list[int]:
    """H_r values of a saving: the sweep's horizons when either case has a preview, else [0]."""
    cases = st.case.cases
    if cases[s.case].preview == "none" and cases[s.ref].preview == "none":
        return [0]
    return horizons(st)


def trip_savings(summary: pd.DataFrame, st: StatsSetup, soc_tol: float = 0.01) -> pd.DataFrame:
    """One row per saving, ego trip, condition and H_r whose two runs are in ``summary``, on the
    pair's fuel basis (``soc_tol``: conf/tolerances.yaml scoring.raw_fuel_soc_end_rel)."""
    scfg, cases = st.stats, st.case.cases
    runs = summary.set_index("run_id")
    bins = set(st.sweep.bins)
    trips = [t for t in sweep_trips(st) if t.bin in bins]
    rows = []
    for s in scfg.savings:
        for name in (s.case, s.ref):
            if name not in cases:
                raise ValueError(f"stats.savings {s.name!r}: case {name!r} is not in the case catalogue; "
                                 f"allowed: {', '.join(cases)}")
        for h in _pair_horizons(st, s):
            for tag in condition_tags(st):
                for t in trips:
                    a = case_run(st, s.case, t.label, max(h, 1), tag).run_id
                    r = case_run(st, s.ref, t.label, max(h, 1), tag).run_id
                    if a in runs.index and r in runs.index:
                        basis = fuel_basis(runs, (a, r), soc_tol)
                        fa, fr = (float(runs.loc[x, BASIS_COLUMN[basis]]) for x in (a, r))
                        rows.append({"saving": s.name, "case": s.case, "ref": s.ref, "h_r": h,
                                     "tag": tag or "", "bin": t.bin, "trip": t.label,
                                     "saving_pct": 100.0 * (1.0 - fa / fr), "basis": basis})
    return pd.DataFrame(rows, columns=TRIP_COLUMNS)


def basis_text(bases: pd.Series) -> str:
    """The fuel basis of a group of ego savings: raw, corrected, or raw with k of n corrected."""
    k, n = int((bases == "corrected").sum()), len(bases)
    return "raw" if k == 0 else "corrected" if k == n else f"raw, {k} of {n} corrected"


def savings_stats(trip_df: pd.DataFrame, scfg: StatsConfig) -> pd.DataFrame:
    """Mean and CI per saving, H_r and bin, and over all trips (scope ``all``), at the base
    conditions (untagged runs)."""
    paper = {s.name: ({p.bin: p.pct for p in s.paper}, s.paper_mean_pct) for s in scfg.savings}
    base = trip_df[trip_df["tag"].fillna("") == ""]
    rows = []
    for (name, h), g in base.groupby(["saving", "h_r"], sort=False):
        per_bin, pmean = paper[name]
        scopes = [(str(b), gb) for b, gb in g.groupby("bin")] + [("all", g)]
        for scope, gs in scopes:
            m, sd, lo, hi = mean_ci(gs["saving_pct"], scfg.level, scfg.method,
                                    scfg.bootstrap.n_resamples, scfg.bootstrap.seed)
            p = pmean if scope == "all" else per_bin.get(int(scope))
            rows.append({"saving": name, "h_r": int(h), "scope": scope, "n": int(gs["saving_pct"].notna().sum()),
                         "mean_pct": m, "std_pct": sd, "ci_lo_pct": lo, "ci_hi_pct": hi,
                         "level": scfg.level, "method": scfg.method,
                         "paper_pct": float("nan") if p is None else float(p),
                         "basis": basis_text(gs["basis"])})
    return pd.DataFrame(rows, columns=STATS_COLUMNS)


def conditions_table(trip_df: pd.DataFrame, s: SweepSetup) -> pd.DataFrame:
    """Mean saving per saving, H_r, condition and bin (the conditions sweep's figure)."""
    sweep, cond = s.sweep, s.conditions
    if cond is None:
        raise ConfigError("conditions_table: the sweep's config slice has no conditions group")
    meta: dict[str, tuple[float, str, bool]] = {}
    base = tagged_conditions(cond, sweep, None)
    base_start = "warm"
    for v in sweep.conditions:
        c = tagged_conditions(cond, sweep, v.tag)
        key = "" if c == base else v.tag
        meta.setdefault(key, (c["t_amb_c"], v.start, bool(c["heating"])))
        if key == "":
            base_start = v.start
    meta.setdefault("", (base["t_amb_c"], base_start, bool(base["heating"])))
    rows = []
    for (name, h, tag, b), g in trip_df.groupby(["saving", "h_r", "tag", "bin"], sort=False):
        t_amb, start, heating = meta.get(tag, (float("nan"), "", False))
        rows.append({"saving": name, "h_r": int(h), "tag": tag or "base", "t_amb_c": t_amb, "start": start,
                     "heating": heating, "bin": int(b), "n": len(g), "saving_pct": float(g["saving_pct"].mean()),
                     "basis": basis_text(g["basis"])})
    out = pd.DataFrame(rows, columns=COND_COLUMNS)
    return out.sort_values(["saving", "h_r", "start", "t_amb_c", "bin"], kind="stable").reset_index(drop=True)
