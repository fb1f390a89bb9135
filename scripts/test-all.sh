#!/usr/bin/env bash
# Every test of the project in one command: the Rust workspace (unit, integration, doc tests),
# the Python package's pytest suite, and the HTTP service's end-to-end checks when present.
# Needs only cargo, python3 and pip (the scripts install what else they need).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

echo "== cargo test --workspace"
cargo test --workspace --locked

echo "== Python package"
bash scripts/test-python.sh

if [ -f scripts/test-service.sh ]; then
    echo "== HTTP service"
    bash scripts/test-service.sh
fi
