#!/usr/bin/env bash
# Install (tools/install.sh), then build every figure and table of the paper: snakemake -j2 all.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
exec .venv/bin/snakemake -j2 all "$@"
