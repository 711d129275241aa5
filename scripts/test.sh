#!/usr/bin/env bash
# Sets up ./.venv (scripts/setup.sh), checks lint and format with ruff and runs the test suite;
# extra arguments go to pytest (e.g. -m "not slow" for the fast subset).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/ruff check --quiet .            # lint (pyproject.toml's [tool.ruff]): a finding
.venv/bin/ruff format --check --quiet .   # and the format, fail the run
exec .venv/bin/python -m pytest "$@"
