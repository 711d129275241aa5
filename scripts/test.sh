#!/usr/bin/env bash
# Sets up ./.venv (scripts/setup.sh) and runs the test suite; extra arguments go to pytest
# (e.g. -m "not slow" for the fast subset).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m pytest "$@"
