#!/usr/bin/env bash
# Install (tools/install.sh); then the paper's pipeline with its tolerance check (snakemake -j2
# check: every figure and table, paper bands with known misses, regression against
# tests/reference/); then the test suite (unit, property and a small end-to-end pipeline).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
.venv/bin/snakemake -j2 all check
exec .venv/bin/python -m pytest "$@"
