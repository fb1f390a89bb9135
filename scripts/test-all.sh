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
        ( apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -o DPkg::Lock::Timeout=600 -y -qq $missing ) \
            >target/apt-prefetch.log 2>&1 &
        prefetch=$!
    fi
fi

echo "== cargo test --workspace"
cargo test --workspace --locked

if [ -n "$prefetch" ]; then
    wait "$prefetch" || echo "== the background install failed; the scripts below retry it"
fi

# The service, replica and cluster checks spend most of their time waiting (servers starting,
# leases expiring, PostgreSQL restarting, Slurm scheduling), so they run in the background,
# side by side, while the Python package builds and runs its tests; each has its own ports and
# temporary directories. What they build is built first (their own cargo calls then find it
# done). Their logs are printed whole, one after the other, after Python's.
cargo build -q --locked --bin tether-opt
cargo test -q --locked -p tether-serve --features postgres-tests --test store_pg --no-run
logs=target/test-logs
mkdir -p "$logs"
names=(service cluster slurm)
titles=("HTTP service" "replicas on PostgreSQL" "cluster recipes (Slurm, Kubernetes manifests)")
pids=()
for name in "${names[@]}"; do
    bash "scripts/test-$name.sh" >"$logs/$name.log" 2>&1 &
    pids+=("$!")
done

failed=0
echo "== Python package"
bash scripts/test-python.sh || { echo "== Python package: FAILED"; failed=1; }

for i in "${!names[@]}"; do
    rc=0
    wait "${pids[$i]}" || rc=$?
    echo "== ${titles[$i]} (log: $logs/${names[$i]}.log)"
    cat "$logs/${names[$i]}.log"
    if [ "$rc" != 0 ]; then
        echo "== ${titles[$i]}: FAILED (exit $rc)"
        failed=1
    fi
done
exit "$failed"
