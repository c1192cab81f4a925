#!/usr/bin/env bash
# Builds the esg Python package (crates/esg-py, via maturin) into a virtual environment and runs the
# Python test suite, tests/python: the API, its error paths, and cross-checks against Pinocchio and
# pycapacity on robots of the example-robot-data package.
#
#   bash scripts/test-python.sh
#
# Environment: ESG_VENV (default .venv) is created if missing and reused otherwise; PYTHON (default
# python3) creates it. CARGO_TARGET_DIR is honoured as usual (default: the workspace target/).
# The exit status is pytest's.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
venv="${ESG_VENV:-.venv}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    echo "test-python: creating virtual environment $venv"
    "$python" -m venv "$venv"
fi
py="$venv/bin/python"

echo "test-python: installing the test requirements and maturin"
"$py" -m pip install --quiet --disable-pip-version-check -r requirements-test.txt "maturin>=1.5,<2"

echo "test-python: building and installing esg (pip install .)"
# maturin is in the venv, so the build needs no isolated environment (and no download) of its own.
"$py" -m pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall .

echo "test-python: running pytest"
exec "$py" -m pytest tests/python -q
