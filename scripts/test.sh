#!/usr/bin/env bash
# Sets up ./.venv (scripts/setup.sh), checks lint and format with ruff and runs the test suite;
# extra arguments go to pytest (e.g. -m "not slow" for the fast subset, -n 0 for one process).
# PYTHON and VENV as in scripts/setup.sh:
#   PYTHON=python3.12 VENV=.venv312 bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export VENV=${VENV:-.venv}
bash scripts/setup.sh
# The project's own files only: a user's my_law.py beside their config is theirs to lint.
OWN=(mm_drake scripts tests)
"$VENV/bin/ruff" check --quiet "${OWN[@]}"            # lint (pyproject.toml's [tool.ruff]): a
"$VENV/bin/ruff" format --check --quiet "${OWN[@]}"   # finding, and the format, fail the run
# In TEST_WORKERS processes (pytest-xdist, default 2: the cores of the machine this was sized
# on); arguments given after it win, e.g. -n 0 for one process.
exec "$VENV/bin/python" -m pytest -n "${TEST_WORKERS:-2}" "$@"
