#!/usr/bin/env bash
# The main job: sets up ./.venv (scripts/setup.sh), then runs the plant alone and writes its diagram.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python scripts/plant_diagram.py "$@"
