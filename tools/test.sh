#!/usr/bin/env bash
# Install (tools/install.sh), then run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
exec .venv/bin/python -m pytest "$@"
