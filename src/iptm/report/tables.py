"""Result tables: one row per run (summary.csv) and the paper's claims with verdicts (claims.csv).

Savings are relative to the paper's reference case of each claim: saving(X vs Y) = 1 - fuel(X) /
fuel(Y), in percent. Like the paper, a pair is compared on raw fuel when both runs end within
+-``scoring.raw_fuel_soc_end_rel`` (conf/tolerances.yaml, 1 %) of their SOC_init; otherwise on
SOC-corrected fuel (``fuel_corr_g``). Each claim shows the other basis beside, and claims.csv says
in ``basis`` which one it used.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np
import pandas as pd

from iptm.run.sweep import SweepSetup, case_run, horizons, sweep_trips, trip_bin
from iptm.run.spec import parse_run_id

SUMMARY_COLUMNS = ["run_id", "bin", "drive", "controller", "preview", "h_r", "fuel_g", "fuel_corr_g",
                   "engine_on_ratio", "soc_init", "soc_end", "t_cl_min_c", "t_cl_max_c", "t_cat_min_c",
                   "soc_max", "t_soc_max_s", "t_cl_end_c", "t_cat_end_c", "t_cat_mean_c", "ev_share_second_half",
                   "violations", "solve_ms_median", "solve_ms_p95", "solve_ms_max", "fallbacks", "wall_s",
                   "soc_end_window_rel", "load1_mean"]
# columns that measure the machine, not the result: excluded from determinism and regression checks
TIMING_COLUMNS = ["solve_ms_median", "solve_ms_p95", "solve_ms_max", "wall_s", "load1_mean"]
CLAIM_COLUMNS = ["claim", "description", "paper", "ours", "band", "verdict", "basis"]
RAW, CORR = "raw", "corrected"


def format_violations(violations: Iterable[Mapping[str, Any]]) -> str:
    """``name=magnitude/duration_s`` joined by ';' (empty when none), rounded for stable output."""
    return ";".join(f"{v['constraint']}={v['magnitude']:.4g}/{v['duration_s']:.0f}s" for v in violations)


def summary_row(run_id: str, summary: Mapping[str, Any]) -> dict[str, Any]:
    spec = parse_run_id(run_id)
    row = {"run_id": run_id, "bin": trip_bin(spec), "drive": spec.drive, "controller": spec.controller,
           "preview": spec.preview or "none", "h_r": spec.h_r or 0}
    for col in SUMMARY_COLUMNS[6:]:
        if col == "violations":
            row[col] = format_violations(summary.get("violations", []))
        elif col == "fallbacks":
            row[col] = int(summary.get("fallbacks", 0))
        else:
            val = summary.get(col, float("nan"))
            row[col] = float("nan") if val is None else float(val)
    return row


def summary_table(summary_files: Iterable[str | Path]) -> pd.DataFrame:
    """summary.csv from the runs' summary.json files (run id = the run directory's name)."""
    rows = []
    for f in summary_files:
        f = Path(f)
        rows.append(summary_row(f.parent.name, json.loads(f.read_text())))
    df = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    return df.sort_values(["bin", "drive", "controller", "preview", "h_r", "run_id"]).reset_index(drop=True)


# --- claims -----------------------------------------------------------------------------------

def sustains(soc_init: float, soc_end: float, soc_tol: float) -> bool:
    """A run ends within +-``soc_tol`` (relative) of its SOC_init: its raw fuel is comparable."""
    return abs(float(soc_end) / float(soc_init) - 1.0) <= soc_tol + 1e-12


def fuel_basis(summary: pd.DataFrame, run_ids: Iterable[str], soc_tol: float) -> str:
    """The fuel basis of comparisons among ``run_ids`` (rows of summary.csv indexed by run id):
    raw when every run ends within the SOC tolerance, else SOC-corrected (as the claims do)."""
    rows = summary.loc[list(run_ids)]
    return RAW if all(sustains(a, b, soc_tol) for a, b in zip(rows.soc_init, rows.soc_end)) else CORR


BASIS_COLUMN = {RAW: "fuel_g", CORR: "fuel_corr_g"}


def raw_fuel_soc_tol(tolerances: str | Path | Mapping[str, Any]) -> float:
    """conf/tolerances.yaml ``scoring.raw_fuel_soc_end_rel`` (a path or the loaded mapping)."""
    if isinstance(tolerances, Mapping):
        tol: Mapping[str, Any] = tolerances
    else:
        import yaml

        tol = yaml.safe_load(Path(tolerances).read_text())
    return float((tol.get("scoring") or {}).get("raw_fuel_soc_end_rel", 0.01))

class Runs:
    """Look-up of summary rows by case name, bin and H_r, at the base conditions (untagged runs).

    Fuel comparisons are on the pair's basis: raw fuel if both runs end within +-``soc_tol`` of
    SOC_init, else SOC-corrected. Every pair compared is recorded in ``pairs`` (claims_table resets
    it per claim). A bin with several egos (statistics sweep) gives the mean over its egos: of the
    value (:meth:`get`) or of each ego's saving, each on its own pair's basis (:meth:`saving`).
    ``h_r`` None is the sweep's shortest horizon (paper: 5 s), so that the claims are evaluated at
    the horizons the sweep ran."""

    def __init__(self, summary: pd.DataFrame, sweep: SweepSetup, soc_tol: float = 0.01):
        self.df = summary.set_index("run_id")
        self.sweep = sweep
        self.soc_tol = soc_tol
        self.pairs: list[tuple[str, str, str, int, int, list[str]]] = []
        self.trips: dict[int, list[str]] = {}
        for t in sweep_trips(sweep):
            self.trips.setdefault(t.bin, []).append(t.label)
        self.h_r = horizons(sweep)[0]

    def _trips(self, bin_: int) -> list[str]:
        return self.trips.get(bin_, [f"bin{bin_}"])

    def _h(self, h_r: int | None) -> int:
        return self.h_r if h_r is None else h_r

    def trip_rid(self, case: str, trip: str, h_r: int | None = None) -> str:
        rid = case_run(self.sweep, case, trip, self._h(h_r)).run_id
        if rid not in self.df.index:
            raise KeyError(rid)
        return rid

    def rids(self, case: str, bin_: int, h_r: int | None = None) -> list[str]:
        """The run ids of ``case`` for every ego of the bin."""
        return [self.trip_rid(case, t, h_r) for t in self._trips(bin_)]

    def rid(self, case: str, bin_: int, h_r: int | None = None) -> str:
        """The run id of ``case`` for the bin's first ego (the only one in the paper sweep)."""
        return self.rids(case, bin_, h_r)[0]

    def _value(self, case: str, trip: str, h_r: int | None, col: str) -> float:
        return float(self.df.loc[self.trip_rid(case, trip, h_r), col])

    def get(self, case: str, bin_: int, h_r: int | None = None, col: str = "fuel_corr_g") -> float:
        return float(np.mean([self._value(case, t, h_r, col) for t in self._trips(bin_)]))

    def _sustains(self, case: str, trip: str, h_r: int | None) -> bool:
        row = self.df.loc[self.trip_rid(case, trip, h_r)]
        return sustains(row.soc_init, row.soc_end, self.soc_tol)

    def _trip_pair(self, case: str, ref: str, trip: str, bin_: int, h_r: int | None):
        outside = [c for c in (case, ref) if not self._sustains(c, trip, h_r)]
        raw = (self._value(case, trip, h_r, "fuel_g"), self._value(ref, trip, h_r, "fuel_g"))
        corr = (self._value(case, trip, h_r, "fuel_corr_g"), self._value(ref, trip, h_r, "fuel_corr_g"))
        basis = CORR if outside else RAW
        self.pairs.append((basis, case, ref, bin_, self._h(h_r), outside))
        used, other = (corr, raw) if outside else (raw, corr)
        return used, other, basis

    def pair(self, case: str, ref: str, bin_: int, h_r: int | None = None) -> tuple[float, float, float, float, str]:
        """(fuel case, fuel ref) on the pair's basis, the same on the other basis, and the basis;
        means over the bin's egos (SOC-corrected for every ego if any of its runs ends outside)."""
        per = [self._trip_pair(case, ref, t, bin_, h_r) for t in self._trips(bin_)]
        if any(b == CORR for _, _, b in per) and not all(b == CORR for _, _, b in per):
            per = [((u, o) if b == CORR else (o, u)) + (CORR,) for u, o, b in per]
        used = np.mean([u for u, _, _ in per], axis=0)
        other = np.mean([o for _, o, _ in per], axis=0)
        return float(used[0]), float(used[1]), float(other[0]), float(other[1]), per[0][2]

    def _savings(self, case: str, ref: str, bin_: int, h_r: int | None) -> tuple[float, float, str]:
        """Mean over the bin's egos of each ego's saving on its pair's basis, the same on the other
        basis, and the basis of the first ego's pair."""
        per = [self._trip_pair(case, ref, t, bin_, h_r) for t in self._trips(bin_)]
        s = float(np.mean([100.0 * (1.0 - u[0] / u[1]) for u, _, _ in per]))
        so = float(np.mean([100.0 * (1.0 - o[0] / o[1]) for _, o, _ in per]))
        return s, so, per[0][2]

    def saving(self, case: str, ref: str, bin_: int, h_r: int | None = None) -> float:
        return self._savings(case, ref, bin_, h_r)[0]

    def saving_text(self, case: str, ref: str, bin_: int, h_r: int | None = None) -> tuple[float, str]:
        """The saving on the pair's basis and '<s> % (<other basis> <s'> %)'."""
        s, so, basis = self._savings(case, ref, bin_, h_r)
        return s, f"{_fmt(s)} % ({RAW if basis == CORR else CORR} {_fmt(so)} %)"

    def window_text(self) -> str:
        """Which runs of the pairs compared since the last reset met the common terminal window
        (``soc_end_window_rel`` of their summary, constraints.soc_end_rel_tol)."""
        rids = sorted({self.trip_rid(c, t, h) for _, case, ref, b, h, _ in self.pairs for c in (case, ref)
                       for t in self._trips(b)})
        if not rids or "soc_end_window_rel" not in self.df:
            return ""
        rows = self.df.loc[rids]
        rel = rows.soc_end / rows.soc_init - 1.0
        win = rows.soc_end_window_rel.astype(float)
        if win.isna().all():
            return ""
        out = [f"{rid} {100 * r:+.2f} %" for rid, r, w in zip(rids, rel, win) if not abs(r) <= w + 1e-12]
        head = f"common terminal window +-{100 * float(win.max()):g} %: {len(rids) - len(out)}/{len(rids)} runs met it"
        return head + (f" (outside: {', '.join(out)})" if out else "")

    def basis_text(self) -> str:
        """What claims.csv's ``basis`` says for the pairs compared since the last reset: the fuel
        basis, and which runs met the common terminal window."""
        if not self.pairs:
            return ""
        win = self.window_text()
        win = f"; {win}" if win else ""
        corr = [p for p in self.pairs if p[0] == CORR]
        if not corr:
            return f"raw fuel (every pair within +-{100 * self.soc_tol:g} % SOC{win})"
        detail = sorted({f"bin {b} {c} vs {r}{'' if h == 5 else f' H_r={h}'}: {'/'.join(o)} outside"
                         for _, c, r, b, h, o in corr})
        head = "SOC-corrected fuel" if len(corr) == len(self.pairs) else "raw fuel, SOC-corrected where a run ends outside"
        return f"{head} (+-{100 * self.soc_tol:g} % SOC; " + "; ".join(detail) + f"{win})"


def _fmt(x: float) -> str:
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def _within(x: float, lo: float, hi: float) -> bool:
    return lo <= x <= hi


ClaimFn = Callable[[Runs, list[int], Mapping[str, Any]], tuple[str, str, bool | None]]


def _saving_in_band(case: str, ref: str) -> ClaimFn:
    """Claim: the saving of ``case`` vs ``ref`` lies in [min, max] % in every bin."""
    def claim(r, bins, b):
        s = {k: r.saving_text(case, ref, k) for k in bins}
        return (", ".join(f"bin {k}: {t}" for k, (_, t) in s.items()),
                f"{b['min']} % <= saving <= {b['max']} % in every bin",
                all(_within(v, b["min"], b["max"]) for v, _ in s.values()))
    return claim


def _mean_saving_in_band(case: str, ref: str, label: str) -> ClaimFn:
    """Claim: the saving of ``case`` vs ``ref``, averaged over the bins, lies in [min, max] %."""
    def claim(r, bins, b):
        s = [r.saving_text(case, ref, k) for k in bins]
        mean = float(np.mean([v for v, _ in s]))
        return (f"mean {_fmt(mean)} % (" + ", ".join(f"bin {k}: {t}" for k, (_, t) in zip(bins, s)) + ")",
                f"{b['min']} % <= {label} <= {b['max']} %", _within(mean, b["min"], b["max"]))
    return claim


def _r2(r, bins, b):
    sb = {k: r.saving("B", "A", k) for k in bins}
    sc = {k: r.saving("C", "A", k) for k in bins}
    ok = []
    if b["close_bin"] in bins:
        ok.append(abs(sc[b["close_bin"]] - sb[b["close_bin"]]) <= b["close_points"])
    if b["worse_bin"] in bins:
        ok.append(sc[b["worse_bin"]] < sb[b["worse_bin"]])
    return (", ".join(f"bin {k}: C {_fmt(sc[k])} % vs B {_fmt(sb[k])} %" for k in bins),
            f"bin {b['close_bin']}: |C - B| <= {b['close_points']} points; bin {b['worse_bin']}: C saves less than B",
            all(ok) if ok else None)


def _r5(r, bins, b):
    pen = {k: -r.saving("IV", "III", k) for k in bins}
    ok = all(v > 0 for v in pen.values())
    if b["larger_bin"] in bins and b["smaller_bin"] in bins:
        ok = ok and pen[b["larger_bin"]] > pen[b["smaller_bin"]]
    return (", ".join(f"bin {k}: {v:+.2f} %" for k, v in pen.items()),
            f"IV uses more fuel than III in every bin; penalty larger in bin {b['larger_bin']}", ok)


def _r6(r, bins, b):
    k = b["bin"]
    if k not in bins:
        return "bin not run", "informative (no band)", None
    return f"bin {k}: {r.saving_text('IV', 'II', k)[1]}", "informative (no band)", None


def _r7(r, bins, b):
    ratios = []
    for mpc, rule in (("B", "A"), ("C", "A"), ("III", "II"), ("IV", "II")):
        for k in bins:
            ratios.append(r.get(mpc, k, col="engine_on_ratio") / r.get(rule, k, col="engine_on_ratio"))
    return (f"MPC/rule engine-on ratio: max {_fmt(max(ratios))}, min {_fmt(min(ratios))}",
            f"<= {b['max_ratio']} in every case pair", max(ratios) <= b["max_ratio"])


def _r8(r, bins, b):
    lo, hi = b["h_r"]
    gaps = {}
    for k in bins:
        g = []
        for h in (lo, hi):
            x, y, _, _, _ = r.pair("IV", "III", k, h)
            g.append(abs(x - y))
        gaps[k] = g
    return (", ".join(f"bin {k}: |IV-III| {_fmt(g[0])} g (H_r={lo}) -> {_fmt(g[1])} g (H_r={hi})"
                      for k, g in gaps.items()),
            f"|IV - III| smaller at H_r = {hi} than at H_r = {lo} in every bin",
            all(g[1] < g[0] for g in gaps.values()))


def _r10(r, bins, b):
    """MPC trajectories vs the rule-based ones (paper: SOC up to ~0.8 within ~50 s, T_cl ~60 C
    early, EV mode over the second half, the rule-based runs end hotter). Informative: reports
    the MPC's SOC peak and its time, its T_cl peak, the EV share of the trips' second halves and
    which controller ends hotter in each MPC/rule pair."""
    pairs = [(mpc, rule, k) for mpc, rule in (("B", "A"), ("C", "A"), ("III", "II"), ("IV", "II")) for k in bins]
    df = r.df
    mpc_ids = [r.rid(m_, k) for m_, _, k in pairs]
    rule_ids = sorted({r.rid(rl, k) for _, rl, k in pairs})
    m_ = df.loc[mpc_ids]
    rl = df.loc[rule_ids]
    hot_cl = sum(r.get(ru, k, col="t_cl_end_c") > r.get(mp, k, col="t_cl_end_c") for mp, ru, k in pairs)
    hot_cat = sum(r.get(ru, k, col="t_cat_end_c") > r.get(mp, k, col="t_cat_end_c") for mp, ru, k in pairs)
    more_ev = sum(r.get(mp, k, col="ev_share_second_half") > r.get(ru, k, col="ev_share_second_half")
                  for mp, ru, k in pairs)
    n = len(pairs)
    ours = (f"MPC SOC peak {m_.soc_max.min():.3f}-{m_.soc_max.max():.3f} at {m_.t_soc_max_s.min():.0f}-"
            f"{m_.t_soc_max_s.max():.0f} s; MPC T_cl peak {m_.t_cl_max_c.min():.1f}-{m_.t_cl_max_c.max():.1f} C "
            f"(rule {rl.t_cl_max_c.min():.1f}-{rl.t_cl_max_c.max():.1f} C); EV share of the second half: MPC "
            f"{m_.ev_share_second_half.min():.2f}-{m_.ev_share_second_half.max():.2f}, rule "
            f"{rl.ev_share_second_half.min():.2f}-{rl.ev_share_second_half.max():.2f} (MPC more in {more_ev}/{n} "
            f"pairs); rule ends hotter in T_cl in {hot_cl}/{n} pairs, in T_cat in {hot_cat}/{n}")
    return ours, "informative (no band in SPEC section 11)", None


def _r11(r, bins, b):
    mpc = r.df[r.df.controller == "mpc"]
    worst_t, worst_soc, soc_end = 0.0, 0.0, 0.0
    for _, row in mpc.iterrows():
        for item in filter(None, str(row.violations if isinstance(row.violations, str) else "").split(";")):
            name, rest = item.split("=")
            mag = float(rest.split("/")[0])
            if name.startswith("t_"):
                worst_t = max(worst_t, mag)
            elif name in ("soc_min", "soc_max"):
                worst_soc = max(worst_soc, mag)
        soc_end = max(soc_end, abs(row.soc_end / row.soc_init - 1.0))
    ok = worst_t <= b["margin_t_c"] and worst_soc <= b["margin_soc"] and soc_end <= b["soc_end_rel"] + 1e-12
    return (f"worst T excess {_fmt(worst_t)} C, worst SOC excess {worst_soc:.4f}, worst |SOC_end/SOC_init - 1| "
            f"{100 * soc_end:.2f} %",
            f"T <= {b['margin_t_c']} C, SOC <= {b['margin_soc']} beyond limits; SOC_end within +-{100 * b['soc_end_rel']:.0f} %",
            ok)


def _r12(r, bins, b):
    """Solve time per on-road step: the worst run's median and the largest step, with the
    machine's load average while the MPC runs ran (the pipeline runs jobs side by side)."""
    mpc = r.df[r.df.controller == "mpc"]
    med, mx = float(mpc.solve_ms_median.max()), float(mpc.solve_ms_max.max())
    worst = mpc.index[int(np.argmax(mpc.solve_ms_median.to_numpy()))] if len(mpc) else "none"
    load = mpc.load1_mean.dropna() if "load1_mean" in mpc else pd.Series(dtype=float)
    where = f"; load average {load.min():.1f}-{load.max():.1f} on {os.cpu_count()} CPUs" if len(load) else ""
    return (f"median (worst run, {worst}) {_fmt(med)} ms, max {_fmt(mx)} ms{where}",
            f"median <= {b['median_ms']} ms, max <= {b['max_ms']} ms (benchmark, machine-dependent)",
            med <= b["median_ms"] and mx <= b["max_ms"])


CLAIMS: dict[str, ClaimFn] = {
    "R1": _saving_in_band("B", "A"), "R2": _r2, "R3": _saving_in_band("II", "I"),
    "R4": _mean_saving_in_band("III", "II", "mean saving"), "R5": _r5, "R6": _r6, "R7": _r7, "R8": _r8,
    "R9": _mean_saving_in_band("IV", "I", "IV vs I"), "R10": _r10, "R11": _r11, "R12": _r12}


def claims_table(summary: pd.DataFrame, sweep: SweepSetup, tolerances: Mapping[str, Any],
                 catalyst_validation: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every claim the runs at hand can evaluate. A claim whose runs are missing from the sweep is
    listed with verdict ``not run``; known misses (tolerances.yaml) get verdict ``miss`` like any
    other miss, and the check (``check``) tells them apart."""
    bins = sorted(int(b) for b in summary["bin"].unique())
    runs = Runs(summary, sweep, raw_fuel_soc_tol(tolerances))
    rows = []
    for cid, spec in tolerances["claims"].items():
        fn = CLAIMS.get(cid)
        if fn is None and cid != "R13":
            raise ValueError(f"tolerances.yaml claim {cid!r} has no evaluator; known: {', '.join(CLAIMS)}, R13")
        runs.pairs = []
        if cid == "R13":
            ours, band, ok = _r13(catalyst_validation, spec)
        else:
            try:
                ours, band, ok = fn(runs, bins, spec.get("band", {}))
            except KeyError as missing:
                ours, band, ok = f"needs run {missing}", "", "not run"
        verdict = ok if isinstance(ok, str) else ("info" if ok is None else ("pass" if ok else "miss"))
        rows.append({"claim": cid, "description": spec["description"], "paper": spec["paper"],
                     "ours": ours, "band": band, "verdict": verdict, "basis": runs.basis_text()})
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def _r13(table: pd.DataFrame | None, spec: Mapping[str, Any]):
    """Catalyst model validation (Table 1): our mean absolute errors on the validation drives."""
    if table is None or table.empty:
        return "not run", "informative (no band)", "not run"
    val = table[table["role"] == "validate"]
    return ("stand-in data, MAE " + " / ".join(f"{x:.1f}" for x in val["mae_c"]) + " C, normalized "
            + " / ".join(f"{x:.1f}" for x in val["nmae_pct"]) + " %",
            "informative (no band): simulated stand-in drives, not the paper's test data", None)
