"""The README's generated result blocks: written from the run's tables, copied into the README,
and checked against it (text equal, numbers within the tolerance)."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from iptm.report import readme as rd

REPO = Path(__file__).resolve().parents[2]
TOL = yaml.safe_load((REPO / "conf" / "tolerances.yaml").read_text())


def _claims() -> pd.DataFrame:
    return pd.DataFrame({"claim": ["R1", "R7", "R12"], "description": ["B vs A", "engine-on | ratio", "solve time"],
                         "paper": ["2.3 %", "about 0.5", "10 ms"],
                         "ours": ["bin 7: 8.89 %", "max 0.61", "median 9.21 ms"],
                         "band": ["1..6", "<= 0.8", "<= 10"], "verdict": ["miss", "pass", "pass"],
                         "basis": ["raw fuel (every pair within +-1 % SOC)"] * 3})


def _generated() -> str:
    # as iptm.sim.calibration writes it and read_csv reads it back: a target row, a cross-check row
    cal = pd.DataFrame({"quantity": ["FTP-75 composite", "OOL BSFC at 10 kW"], "target": ["ftp_75f_mpg", math.nan],
                        "role": ["fit", "info"], "unit": ["mpg", "g/kWh"], "ours": [83.2006, 230.0],
                        "public": [72.2069, 240.0], "public_low": [71.9, math.nan], "public_high": [72.5, math.nan],
                        "residual": [0.15225, -0.04], "tolerance": ["+-5 %", math.nan], "within": ["False", math.nan],
                        "source": ["EPA test car list", "FASTSim"], "note": ["", ""]})
    gap = pd.DataFrame({"controller": ["dp", "mpc", "mpc", "rule"], "preview": ["none", "exact", "exact", "none"],
                        "gap_pct": [0.0, 0.8, 1.04, 10.8], "gap_corr_pct": [0.0, -0.6, 0.35, 9.9]})
    return rd.render({"reproduction_status": rd.reproduction_status(_claims(), TOL),
                      "optimum_gap": rd.optimum_gap(gap), "plant_calibration": rd.plant_calibration(cal)})


README = """# title

## Reproduction status

<!-- BEGIN GENERATED reproduction_status: old marker text -->
| claim | ours |
|---|---|
| R1 | 9 % (hand-copied, stale) |
<!-- END GENERATED reproduction_status -->

text between, kept

<!-- BEGIN GENERATED plant_calibration: x -->
stale
<!-- END GENERATED plant_calibration -->
tail
"""


def test_blocks_from_the_tables():
    g = rd.blocks(_generated())
    status = g["reproduction_status"]
    # the check verdict: R1 is a known miss in conf/tolerances.yaml; R12's value is the machine's
    assert "| R1 | B vs A | 2.3 % | bin 7: 8.89 % | known miss |" in status
    assert "median 9.21" not in status and "| R12 | solve time | 10 ms | machine-dependent" in status
    # nor its verdict: R12 passes here (its table says pass) and would miss on a busier machine
    assert "| R12 | solve time | 10 ms | machine-dependent: `tables/claims.csv` | benchmark, not failed: " in status
    assert rd.reproduction_status(_claims().assign(verdict=["miss", "pass", "miss"]), TOL) == \
        rd.reproduction_status(_claims(), TOL)
    assert "engine-on \\| ratio" in status                                   # a | in a cell is escaped
    assert "| MPC, exact preview | 2 | 0.8 .. 1.04 | -0.6 .. 0.35 |" in g["optimum_gap"]
    assert "| rule-based baseline | 1 | 10.8 .. 10.8 |" in g["optimum_gap"] and "| dp" not in g["optimum_gap"]
    cal = g["plant_calibration"]
    assert "| FTP-75 composite | fit | 83.2 | 72.2 (71.9-72.5) | +15.2 % | +-5 % | no |" in cal
    assert "BSFC" not in cal                                             # cross-checks are not targets


def test_write_replaces_only_the_blocks_and_check_compares():
    gen = _generated()
    new = rd.write(README, gen)
    assert "hand-copied" not in new and "stale" not in new
    assert new.startswith("# title\n\n## Reproduction status\n\n<!-- BEGIN GENERATED reproduction_status: old")
    assert "text between, kept" in new and new.endswith("tail\n")
    assert rd.blocks(new)["plant_calibration"] == rd.blocks(gen)["plant_calibration"]
    assert rd.compare(new, gen, 0.002, 0.02) == []
    assert rd.write(new, gen) == new                                          # idempotent
    # the stale README fails, naming the block
    problems = rd.compare(README, gen, 0.002, 0.02)
    assert [p.split(":")[0] for p in problems] == ["reproduction_status", "plant_calibration"]


@pytest.mark.parametrize("old, new, ok", [("83.2", "83.21", True),     # a last digit: within 0.02 + 0.2 %
                                          ("83.2", "83.6", False),     # beyond
                                          ("known miss", "FAIL", False)])
def test_check_tolerates_only_the_last_digit(old, new, ok):
    gen = _generated()
    readme = rd.write(README, gen)
    moved = readme.replace(f"| {old} |", f"| {new} |", 1)
    assert moved != readme
    rows = rd.readme_checks(moved, gen, TOL).set_index("item")
    assert (rows.loc["reproduction_status" if "miss" in old else "plant_calibration", "verdict"] == "pass") == ok


def test_a_block_this_run_does_not_generate_fails():
    gen = rd.render({"optimum_gap": "x"})
    with pytest.raises(rd.ReadmeError, match="not in the generated file"):
        rd.write(README, gen)
    rows = rd.readme_checks(README, gen, TOL)
    assert set(rows.verdict) == {"FAIL"} and "not generated by this run" in rows.ours.iloc[0]
    assert rd.readme_checks("# no blocks\n", gen, TOL).verdict.tolist() == ["FAIL"]


def test_the_repository_readme_holds_the_generated_blocks():
    """The README shows its results only through generated blocks (the check compares them)."""
    names = set(rd.blocks((REPO / "README.md").read_text()))
    assert {"reproduction_status", "optimum_gap", "plant_calibration"} <= names


def test_convergence_block_pairs_default_and_refined():
    """One row per trip: the default grid's fuel beside the refined one's, the refined grid's change
    (by hand: (84.3066 - 84.3816) / 84.3816 = -0.0889 %) and V_0 - policy of the default."""
    conv = pd.DataFrame({"trip": ["bin7", "bin7"], "drive": ["eco", "eco"], "level": ["default", "refined"],
                         "grid": ["201x16x23", "303x23x34"], "fuel_g": [84.3816, 84.3066],
                         "value_gap_g": [0.2586, 0.1704], "dfuel_pct": [0.0, -0.0889], "cpu_s": [65.9, 221.7]})
    block = rd.optimum_convergence(conv)
    assert "| bin7 eco | 201x16x23 / 303x23x34 | 84.38 / 84.31 | -0.089 % | 0.259 |" in block
    assert "65.9" not in block                                  # the machine's CPU stays in the table
