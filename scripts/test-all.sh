#!/usr/bin/env bash
# Every test of the project in one command: the Rust workspace (unit, integration, doc tests),
# the Python package's pytest suite, the HTTP service's end-to-end checks, replicas on a
# throwaway PostgreSQL, and the cluster recipes on a throwaway Slurm.
# Needs only cargo, python3 and pip, and root for Slurm (the scripts install what else they
# need from the distribution's packages and pip).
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

echo "== replicas on PostgreSQL"
bash scripts/test-cluster.sh

echo "== cluster recipes (Slurm, Kubernetes manifests)"
bash scripts/test-slurm.sh
