#!/usr/bin/env bash
# Install (tools/install.sh); static checks (tools/lint.sh: ruff, mypy, snakemake --lint); then
# the paper's pipeline with its tolerance check (snakemake -j2 check: every figure and table, paper
# bands with known misses, regression against tests/reference/); then the test suite (unit,
# property, end-to-end and reliability tests). The end-to-end and reliability tests work on a copy
# of the paper pipeline's run just made (IPTM_TEST_RUN=paper; without it, as in a bare `pytest`,
# they run the small config once themselves), on one of two pytest-xdist workers while the other
# takes the rest (one folder per worker at a time: tests/conftest.py).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
# the same numpy kernels on every CPU kind (-c, not -m: iptm imports the module first, and runpy warns)
eval "$(.venv/bin/python -c "from iptm.cpu_kernels import shell_exports; print(shell_exports())")"
bash tools/lint.sh
.venv/bin/snakemake -j2 all check
IPTM_TEST_RUN=paper IPTM_TEST_CHECKOUT="$PWD" exec .venv/bin/python -m pytest -n 2 --dist loadgroup "$@"
