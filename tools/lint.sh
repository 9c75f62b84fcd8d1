#!/usr/bin/env bash
# Static checks (CI runs them from tools/test.sh): ruff and mypy (config in pyproject.toml), and
# `snakemake --lint` with one lint filtered: "Specify a conda environment or container for each
# rule" (this workflow runs in the hash-pinned virtualenv of environment.lock, not in conda).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/ruff check .
.venv/bin/mypy
out=$(.venv/bin/snakemake --lint --config results_dir=results_lint 2>&1 || true)
other=$(printf '%s\n' "$out" | grep -E '^    \* ' | grep -v 'Specify a conda environment or container' || true)
if [ -n "$other" ]; then
  printf '%s\n' "$out"
  echo "snakemake --lint: lints other than the conda one:" >&2
  printf '%s\n' "$other" >&2
  exit 1
fi
# a here-string, not `printf | grep -q`: grep -q exits at its first match, printf then dies of
# SIGPIPE on a long output, and pipefail would report a clean lint as "did not run"
grep -q '^Lints for' <<<"$out" || { printf '%s\n' "$out"; echo "snakemake --lint did not run" >&2; exit 1; }
echo "lint: ruff, mypy and snakemake --lint clean (conda-env lint filtered)"
