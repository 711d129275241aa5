#!/usr/bin/env bash
# Creates or reuses ./.venv and installs mm_drake with its test extra; installs Debian's graphviz
# where `dot` is missing and apt-get can. Idempotent: a second run with an unchanged
# pyproject.toml installs nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3.11}
command -v "$PYTHON" >/dev/null || PYTHON=python3
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
stamp=.venv/.mm_drake-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! .venv/bin/python -c "import mm_drake" 2>/dev/null; then
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e ".[test]"
    echo "$want" > "$stamp"
fi
if ! command -v dot >/dev/null; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        (apt-get update -qq && apt-get install -y -qq graphviz) >/dev/null 2>&1 \
            || echo "setup: could not install graphviz; SVG diagrams will be skipped" >&2
    else
        echo "setup: graphviz's dot is missing; SVG diagrams will be skipped" >&2
    fi
fi
