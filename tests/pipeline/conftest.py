"""One pipeline run shared by the end-to-end and reliability tests (pipeline_helpers.RUN).

The run happens in a copy of the checkout (its own .snakemake, so the tests' --unlock and
interrupted runs never touch the developer's), with a results folder relative to it; the copy is
then moved to another folder, as a user moving a checkout would, and every test works there.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from pipeline_helpers import CHECKOUT_PARTS, RESULTS, RUN, copy_checkout, smk


@pytest.fixture(scope="session")
def checkout(tmp_path_factory) -> Path:
    """A checkout with a complete run in RESULTS, moved after the run to another folder.

    IPTM_TEST_CHECKOUT=<a checkout with such a run> skips the run: what the workflow reads, the
    run's folder and Snakemake's metadata are copied (mtimes kept) to a new place, which is a move
    as well. IPTM_TEST_RUN=paper needs it (the paper config's run is the test command's own)."""
    kept = os.environ.get("IPTM_TEST_CHECKOUT")
    if kept:
        src = Path(kept)
        if not (src / RESULTS / "tables" / "summary.csv").is_file():
            raise FileNotFoundError(f"IPTM_TEST_CHECKOUT={kept}: no complete run in {src / RESULTS} "
                                    f"(IPTM_TEST_RUN={RUN})")
        moved = tmp_path_factory.mktemp("checkout_b") / "iptm"
        return copy_checkout(moved, src, (*CHECKOUT_PARTS, RESULTS, ".snakemake"))
    if RUN == "paper":
        raise RuntimeError("IPTM_TEST_RUN=paper tests the paper config's run of IPTM_TEST_CHECKOUT "
                           "(tools/test.sh sets both); it is not set")
    first = copy_checkout(tmp_path_factory.mktemp("checkout_a") / "iptm")
    smk(first, "all")  # not `check`: R2's paper band fails on the small config (tolerances.yaml)
    moved = tmp_path_factory.mktemp("checkout_b") / "iptm"
    shutil.move(str(first), str(moved))
    return moved


@pytest.fixture(scope="session")
def res(checkout) -> Path:
    return checkout / RESULTS
