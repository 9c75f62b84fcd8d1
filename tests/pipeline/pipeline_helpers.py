"""Helpers of the pipeline tests: a copy of the checkout, snakemake calls, dry-run parsing.

The shared run (conftest.py): one pipeline run for the end-to-end and reliability tests (RUN below).

The run happens in a copy of the checkout (its own .snakemake, so the tests' --unlock and
interrupted runs never touch the developer's), with a results folder relative to it; the copy is
then moved to another folder, as a user moving a checkout would, and every test works there.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from iptm.config import load_config

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
# The run these tests work on (IPTM_TEST_RUN):
#   small (default): the README's small config with the DP at twice conf/dp's spacings (dp.refine
#     0.5), run once by the session fixture (about 8 minutes). These tests check the pipeline's
#     mechanics; the DP's grid error is the paper config's to show (its
#     tables/optimum_convergence.csv). At the paper grid the small config's 4 DPs and their 4
#     refined checks took 1125 of the about 1600 job-seconds of its 14-minute run.
#   paper: the paper config's own run in results/ of the checkout IPTM_TEST_CHECKOUT, copied. The
#     test command (tools/test.sh) has just made it with `snakemake all check`; running the small
#     config as well would add its 8 minutes for the same rules and code paths.
RUNS = {"small": ("results_small", ("traffic=small", "dp.refine=0.5")),
        "paper": ("results", ())}
RUN = os.environ.get("IPTM_TEST_RUN", "small")
if RUN not in RUNS:
    raise ValueError(f"IPTM_TEST_RUN={RUN!r}: allowed are {sorted(RUNS)}")
RESULTS, OVERRIDES = RUNS[RUN]   # results folder (relative to the checkout), Hydra overrides
_cfg = load_config(list(OVERRIDES))   # the run's regression reference, named as report.smk names it
REFERENCE = f"tests/reference/summary_{_cfg['traffic']['name']}_{_cfg['sweep']['name']}.csv"
# what a checkout holds that the workflow reads (README.md: the paper config checks its generated blocks)
CHECKOUT_PARTS = ("Snakefile", "conf", "workflow", "src", "tests/reference", "profiles", "README.md")


def copy_checkout(dest: Path, src_root: Path = REPO, parts=CHECKOUT_PARTS) -> Path:
    """Copy what a checkout holds (``parts`` of ``src_root``; mtimes kept) to ``dest``."""
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".snakemake")
    for part in parts:
        src, dst = src_root / part, dest / part
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst, symlinks=True, ignore=ignore)  # copy2: mtimes kept
        else:
            shutil.copy2(src, dst)
    return dest


def smk(cwd: Path, *args: str, res: str = RESULTS, overrides=OVERRIDES, check: bool = True,
        jobs: str = "-j2") -> subprocess.CompletedProcess:
    ov = "overrides=[" + ",".join(f'"{o}"' for o in overrides) + "]"
    # targets and flags first: --config takes every following argument as a key=value pair
    cmd = [str(SNAKEMAKE), jobs, *args, "--config", f"results_dir={res}", ov]
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if check and out.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{out.stdout[-3000:]}\n{out.stderr[-6000:]}")
    return out


def planned_jobs(text: str) -> dict[str, int]:
    """The 'Job stats' table of a dry run: rule -> number of jobs (empty: nothing to be done)."""
    lines = text.splitlines()
    try:
        i = next(k for k, line in enumerate(lines) if line.strip().startswith("job") and "count" in line)
    except StopIteration:
        return {}
    out = {}
    for line in lines[i + 2:]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit() or parts[0] == "total":
            break
        out[parts[0]] = int(parts[1])
    return out


