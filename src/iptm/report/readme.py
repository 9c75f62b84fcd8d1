"""The README's result sections, generated: no result in the README is copied by hand.

The rule ``readme_results`` writes ``RES/README_results.md`` from the run's tables: one block per
result the README shows (the reproduction status from claims.csv with each claim's check verdict,
the gap to the DP optimum from optimum_gap.csv, the plant calibration from plant_calibration.csv,
and the statistics and conditions sweeps' overall savings when those tables exist). Each block
sits between markers::

    <!-- BEGIN GENERATED <name> ... -->
    ...
    <!-- END GENERATED <name> -->

and the README holds the same markers around its copy. Two commands (``README.md`` and
``results/README_results.md`` by default)::

    python -m iptm.report.readme write [--readme README.md] [--generated results/README_results.md]
    python -m iptm.report.readme check [...]     # exit 1 naming every block that differs

``write`` replaces each README block with the generated one. ``check`` (and the pipeline's
tolerance check on the default config, verdict rows ``readme``) compares them: the text must be
equal and every number equal within ``readme_numbers`` of conf/tolerances.yaml (the last digit of
a rounded number may move between a compiled and an interpreted NLP's solution). A README block
that this run does not generate is a failure too. Machine-dependent values (the solve-time claim)
are not written into the README.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any, Mapping

import pandas as pd

from iptm.report.check import check_claims

BEGIN = "<!-- BEGIN GENERATED {name}: `python -m iptm.report.readme write` copies it from {src}; do not edit -->"
END = "<!-- END GENERATED {name} -->"
_BLOCK = re.compile(r"<!-- BEGIN GENERATED (?P<name>\w+)[^\n]*-->\n(?P<body>.*?)\n<!-- END GENERATED (?P=name) -->",
                    re.S)
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


class ReadmeError(ValueError):
    pass


def num(x: Any) -> str:
    """A number for the README: 3 significant digits, no exponent."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if v != v:
        return ""
    if abs(v) >= 100:
        return f"{v:.0f}" if abs(v) >= 1000 else f"{v:.1f}"
    return f"{v:.3g}" if abs(v) >= 0.001 or v == 0 else f"{v:.1e}"


def _cell(x: Any) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


def _table(header: list[str], rows: list[list[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def reproduction_status(claims: pd.DataFrame, tolerances: Mapping[str, Any]) -> str:
    """Every claim: what it says, the paper's value, ours and the check verdict (a miss listed
    with its analysis in conf/tolerances.yaml is a known miss); the benchmark claims' values
    and verdicts depend on the machine (and its load) and are not copied: a README that held
    them would differ from the next run's."""
    bench = set(tolerances.get("benchmark_claims") or [])
    verdict = check_claims(claims, tolerances).set_index("item")["verdict"]
    rows = []
    for c in claims.itertuples():
        if c.claim in bench:
            rows.append([c.claim, c.description, c.paper, "machine-dependent: `tables/claims.csv`",
                         "benchmark, not failed: `tables/claims.csv`"])
        else:
            rows.append([c.claim, c.description, c.paper, c.ours, verdict.get(c.claim, c.verdict)])
    bases = sorted({str(b) for b in claims["basis"].dropna() if str(b)})
    basis = "; ".join(bases) if len(bases) <= 2 else "see the basis column of claims.csv"
    return (f"`results/tables/claims.csv` (fuel basis: {basis}); the analysis of each known miss is in "
            "`conf/tolerances.yaml` (`known_misses`).\n\n"
            + _table(["claim", "what", "paper", "ours", "verdict"], rows))


_CONTROLLER = {"rule": "rule-based baseline", "ecms": "A-ECMS", "mpc": "MPC"}


def optimum_gap(gap: pd.DataFrame) -> str:
    """Per controller and preview: the range over the sweep's trips of the fuel above the DP
    optimum of the same trip, raw and SOC-corrected."""
    g = gap[gap["controller"] != "dp"]
    rows = []
    for (ctrl, prev), x in g.groupby(["controller", "preview"], sort=False):
        label = _CONTROLLER.get(ctrl, ctrl) + ("" if prev == "none" else f", {prev} preview")
        rows.append([label, len(x), f"{num(x.gap_pct.min())} .. {num(x.gap_pct.max())}",
                     f"{num(x.gap_corr_pct.min())} .. {num(x.gap_corr_pct.max())}"])
    return ("`results/tables/optimum_gap.csv`: fuel above the DP optimum of the same trip, in %, over "
            "the sweep's trips and horizons (the DP at its default grid carries its own grid error).\n\n"
            + _table(["controller", "runs", "raw", "SOC-corrected"], rows))


def optimum_convergence(conv: pd.DataFrame) -> str:
    """The DP's default grid against its refinement on every trip (CPU and memory stay in the
    table: they are the machine's)."""
    rows = []
    for (trip, drive), x in conv.groupby(["trip", "drive"], sort=False):
        d, r = x[x.level == "default"].iloc[0], x[x.level != "default"].iloc[-1]
        rows.append([f"{trip} {drive}", f"{d.grid} / {r.grid}", f"{d.fuel_g:.2f} / {r.fuel_g:.2f}",
                     f"{r.dfuel_pct:+.3f} %", f"{d.value_gap_g:.3f}"])
    return ("`results/tables/optimum_convergence.csv` (CPU and memory per DP there): the default grid "
            "against the refined one (`dp.check_refine`).\n\n"
            + _table(["trip", "grid default / refined", "fuel g", "refined vs default",
                      "V_0 - policy g (default)"], rows))


def plant_calibration(table: pd.DataFrame) -> str:
    """The calibration's targets: ours against the public value, residual and verdict (the table
    `iptm.control.calibrate` prints and fits on)."""
    from iptm.sim.calibration import markdown_table

    t = table.copy()                       # as read back from the CSV: empty cells are NaN, flags text
    t["target"] = t["target"].fillna("")
    t["tolerance"] = t["tolerance"].fillna("")
    t["within"] = t["within"].map(lambda w: str(w).strip().lower() in ("true", "1", "1.0"))
    return markdown_table(t)


def stats_savings(stats: pd.DataFrame) -> str:
    """Each saving's mean and confidence interval over all egos of all bins, per H_r."""
    a = stats[stats["scope"] == "all"]
    rows = [[r.saving, r.h_r or "-", r.n, num(r.mean_pct), f"{num(r.ci_lo_pct)} .. {num(r.ci_hi_pct)}",
             num(r.paper_pct) or "-", r.basis] for r in a.itertuples()]
    level = f"{100 * float(a['level'].iloc[0]):.0f} %" if len(a) else "95 %"
    return (f"`results/tables/stats_savings.csv` (per bin there): savings in % over every ego of every bin, "
            f"mean and {level} CI.\n\n" + _table(["saving", "H_r", "n", "mean", "CI", "paper", "basis"], rows))


def conditions_savings(cond: pd.DataFrame) -> str:
    """Each saving per condition, mean over the bins."""
    g = cond.groupby(["saving", "h_r", "start", "t_amb_c"], sort=False)["saving_pct"].mean().reset_index()
    rows = [[r.saving, r.h_r or "-", r.start, num(r.t_amb_c), num(r.saving_pct)] for r in g.itertuples()]
    return ("`results/tables/conditions_savings.csv` (per bin there): saving in %, mean over the bins.\n\n"
            + _table(["saving", "H_r", "start", "ambient C", "saving"], rows))


def render(blocks: Mapping[str, str], src: str = "results/README_results.md") -> str:
    """The generated file: every block between its markers."""
    parts = ["# Results for the README (generated by the rule readme_results; `python -m iptm.report.readme "
             "write` copies each block into README.md)", ""]
    for name, body in blocks.items():
        parts += [BEGIN.format(name=name, src=src), body.rstrip("\n"), END.format(name=name), ""]
    return "\n".join(parts)


def blocks(text: str) -> dict[str, str]:
    return {m.group("name"): m.group("body") for m in _BLOCK.finditer(text)}


def write(readme: str, generated: str) -> str:
    """The README with each of its generated blocks replaced by the generated file's."""
    gen = blocks(generated)
    missing = [n for n in blocks(readme) if n not in gen]
    if missing:
        raise ReadmeError(f"README blocks {missing} are not in the generated file (blocks there: {sorted(gen)}); "
                          "run the config that generates them, or remove the markers")
    def sub(m: re.Match) -> str:
        whole, at = m.group(0), m.start()
        return whole[: m.start("body") - at] + gen[m.group("name")] + whole[m.end("body") - at:]

    return _BLOCK.sub(sub, readme)


def _numbers_close(a: str, b: str, rel: float, abs_: float) -> bool:
    ta, tb = _NUMBER.split(a), _NUMBER.split(b)
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    if ta != tb or len(na) != len(nb):
        return False
    return all(abs(float(x) - float(y)) <= abs_ + rel * abs(float(y)) for x, y in zip(na, nb))


def compare(readme: str, generated: str, rel: float, abs_: float) -> list[str]:
    """Problems: a README block missing from the generated file, or differing from it (text, or a
    number beyond rel/abs). Empty: the README shows this run's results."""
    gen, ours = blocks(generated), blocks(readme)
    out = []
    for name, body in ours.items():
        if name not in gen:
            out.append(f"{name}: not generated by this run")
            continue
        bad = [(x, y) for x, y in zip(body.splitlines(), gen[name].splitlines())
               if not _numbers_close(x, y, rel, abs_)]
        if bad or len(body.splitlines()) != len(gen[name].splitlines()):
            first = bad[0] if bad else ("(line count)", "(line count)")
            out.append(f"{name}: README differs from the generated block; first: README {first[0]!r}, "
                       f"generated {first[1]!r}")
    return out


def readme_checks(readme: str, generated: str, tolerances: Mapping[str, Any]) -> pd.DataFrame:
    """Verdict rows (iptm.report.check's columns) of the README check: one per README block."""
    from iptm.report.check import VERDICT_COLUMNS

    tol = tolerances.get("readme_numbers") or {}
    rel, abs_ = float(tol.get("rel", 0.0)), float(tol.get("abs", 0.0))
    expected = f"README block equal to RES/README_results.md's (numbers within {rel:g} rel + {abs_:g})"
    names = list(blocks(readme))
    problems = {p.split(":")[0]: p for p in compare(readme, generated, rel, abs_)}
    rows = [{"check": "readme", "item": n, "ours": problems.get(n, "equal"), "expected": expected,
             "verdict": "FAIL" if n in problems else "pass"} for n in names]
    if not names:
        rows.append({"check": "readme", "item": "generated blocks", "ours": "README.md holds none",
                     "expected": "the README's results in generated blocks", "verdict": "FAIL"})
    return pd.DataFrame(rows, columns=VERDICT_COLUMNS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m iptm.report.readme", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["write", "check"])
    ap.add_argument("--readme", type=Path, default=Path("README.md"))
    ap.add_argument("--generated", type=Path, default=Path("results/README_results.md"))
    ap.add_argument("--tolerances", type=Path, default=Path("conf/tolerances.yaml"))
    a = ap.parse_args(argv)
    for p in (a.readme, a.generated):
        if not p.is_file():
            print(f"error: {str(p)!r} does not exist (run `snakemake -j2 all` for the generated file)",
                  file=sys.stderr)
            return 2
    readme, gen = a.readme.read_text(), a.generated.read_text()
    try:
        if a.command == "write":
            a.readme.write_text(write(readme, gen))
            print(f"{a.readme}: blocks {', '.join(blocks(readme)) or '(none)'} written from {a.generated}")
            return 0
    except ReadmeError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    import yaml

    tol = (yaml.safe_load(a.tolerances.read_text()) or {}).get("readme_numbers") or {}
    problems = compare(readme, gen, float(tol.get("rel", 0.0)), float(tol.get("abs", 0.0)))
    for p in problems:
        print(f"{a.readme}: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
