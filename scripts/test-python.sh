#!/usr/bin/env bash
# Builds the Python package tether_opt (crates/py) into a virtual environment under
# target/py-venv (reused when present) and runs its pytest suite (crates/py/tests).
# Needs only cargo, python3 (>= 3.9) and pip. Exits non-zero on any failure; the last line
# is pytest's summary. See docs/python.md.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="${TETHER_OPT_VENV:-$ROOT/target/py-venv}"
PYTHON="${PYTHON:-python3}"

if [ ! -x "$VENV/bin/python" ]; then
    echo "== creating $VENV"
    "$PYTHON" -m venv "$VENV"
fi
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"

echo "== test dependencies"
python -m pip install --quiet --disable-pip-version-check \
    "maturin>=1.9.4,<2" "pytest>=8,<10" "numpy>=1.24,<3" "dask[distributed]>=2024.1" \
    "mypy>=1.10,<2"

PROFILE="${TETHER_OPT_WHEEL_PROFILE:-dev}"
echo "== building and installing crates/py (abi3 wheel, cargo profile $PROFILE)"
# No build isolation: maturin is already in the venv, and the build reuses target/. The dev
# profile shares its dependencies with `cargo test` and optimises the computing crates
# (Cargo.toml), so after the Rust tests the wheel costs a fraction of an optimised build;
# TETHER_OPT_WHEEL_PROFILE=release tests the wheel exactly as `pip install ./crates/py`
# builds it.
MATURIN_PEP517_ARGS="--profile $PROFILE" python -m pip install --quiet --disable-pip-version-check --no-build-isolation \
    --force-reinstall --no-deps ./crates/py

# The CLI whose JSON the package must reproduce.
if [ -z "${TETHER_OPT_BIN:-}" ]; then
    cargo build --quiet --bin tether-opt
    export TETHER_OPT_BIN="$ROOT/target/debug/tether-opt"
fi

echo "== pytest crates/py/tests"
cd "$ROOT/crates/py/tests"
# Run from the tests folder with the installed package (not the source tree) on the path.
python -m pytest -q -p no:cacheprovider .
