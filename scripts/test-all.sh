#!/usr/bin/env bash
# Every test of the project in one command: the Rust workspace (unit, integration, doc tests),
# the Python package's pytest suite, the HTTP service's end-to-end checks, replicas on a
# throwaway PostgreSQL, and the cluster recipes on a throwaway Slurm.
# Needs only cargo, python3 and pip, and root for Slurm (the scripts install what else they
# need from the distribution's packages and pip).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# The distribution's packages the later scripts need, fetched while the Rust tests build and
# run (apt is mostly waiting on the network and the disk, not on the cores). Each script still
# checks and installs what it needs, and reports a failed install itself.
prefetch=""
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    missing=""
    command -v chromium >/dev/null || missing="$missing chromium chromium-driver"
    command -v initdb >/dev/null || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 \
        || missing="$missing postgresql"
    command -v slurmctld >/dev/null || missing="$missing slurm-wlm munge"
    if [ -n "$missing" ]; then
        mkdir -p target
        echo "== fetching in the background:$missing (log: target/apt-prefetch.log)"
        ( apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing ) \
            >target/apt-prefetch.log 2>&1 &
        prefetch=$!
    fi
fi

echo "== cargo test --workspace"
cargo test --workspace --locked

if [ -n "$prefetch" ]; then
    wait "$prefetch" || echo "== the background install failed; the scripts below retry it"
fi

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
