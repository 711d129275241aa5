#!/usr/bin/env bash
# Creates or reuses ./.venv and installs mm_drake with its test extra; installs Debian's graphviz
# and chromium-headless-shell where they are missing and apt-get can; compiles the kernels into
# numba's cache (python -m mm_drake.studies.precompile). Idempotent: a second run with an unchanged
# pyproject.toml installs nothing, and with unchanged kernel modules compiles nothing. PYTHON
# (default python3.11) and VENV (default .venv) set up another lane, e.g. Python 3.12 with
# drake 1.58 (docs/PYTHON_API.md):
#   PYTHON=python3.12 VENV=.venv312 bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3.11}
VENV=${VENV:-.venv}
command -v "$PYTHON" >/dev/null || PYTHON=python3
if ! "$PYTHON" -c "import sys" >/dev/null 2>&1; then  # e.g. a pyenv shim of a version not selected
    echo "setup: PYTHON=$PYTHON does not run here; give the interpreter's path" \
         "(e.g. PYTHON=\$(pyenv root)/versions/3.12.1/bin/python) or select it (PYENV_VERSION=3.12.1)" >&2
    exit 2
fi
if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
stamp=$VENV/.mm_drake-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! "$VENV/bin/python" -c "import mm_drake" 2>/dev/null; then
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet -e ".[test]"
    echo "$want" > "$stamp"
fi
# Debian packages: graphviz's dot renders the diagrams to SVG; chromium-headless-shell renders
# the Meshcat recordings in the browser tests (tests/test_meshcat.py).
missing=()
command -v dot >/dev/null || missing+=(graphviz)
command -v chromium-headless-shell >/dev/null || missing+=(chromium-headless-shell)
if [ ${#missing[@]} -gt 0 ]; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
            "${missing[@]}") >/dev/null 2>&1 \
            || echo "setup: could not install ${missing[*]} with apt-get; without dot the SVG" \
                    "diagrams are skipped, without a browser the browser tests" >&2
    else
        echo "setup: ${missing[*]} missing (apt-get as root installs it); without dot the SVG" \
             "diagrams are skipped, without a browser the browser tests" >&2
    fi
fi
# numba's on-disk cache of the kernels the shipped teams' runs use, so that the first run loads
# them instead of compiling them (~75 s of CPU once; returns at once while the cache is fresh)
"$VENV/bin/python" -m mm_drake.studies.precompile
