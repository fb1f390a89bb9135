#!/usr/bin/env bash
# The cluster recipes of docs/dispersion.md, run as written:
#   1. Slurm: a throwaway single-node Slurm on localhost (scripts/slurm-throwaway.sh), the
#      documented job array of 16 shards and the dependent merge, its summary byte-equal to
#      the single-process `tether-opt dispersion`;
#   2. Kubernetes: the documented Indexed Job (docs/dispersion.md) and Deployment
#      (docs/service.md) validated offline against the API's schemas (pip: kubernetes-validate,
#      strict). Not run: there is no Kubernetes here.
# Needs root (slurmd). Prints "test-slurm: N passed, N failed".
set -uo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
work="$root/target/slurm-test"
rm -rf "$work"
mkdir -p "$work"
# shellcheck source=scripts/slurm-throwaway.sh
source scripts/slurm-throwaway.sh
passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
summary() { echo "test-slurm: $passed passed, $failed failed"; }
block() { python3 scripts/docs_blocks.py "$@"; }
trap slurm_throwaway_remove EXIT
if [ "$(id -u)" != 0 ]; then fail "Slurm needs root here (slurmd runs jobs as their user)"; summary; exit 1; fi

cargo build -q --bin tether-opt || { fail "cargo build"; summary; exit 1; }
export PATH="$root/target/debug:$PATH"

# --- 1. Slurm ---
samples="${TETHER_SLURM_SAMPLES:-1600}"
python3 - "$samples" >"$work/config.json" <<'PY'
import json, sys
cfg = json.load(open("configs/dispersion-demo.json"))
cfg["dispersion"]["samples"] = int(sys.argv[1])
print(json.dumps(cfg))
PY
block docs/dispersion.md '**Slurm job array**' bash >"$work/shards.sbatch"
block docs/dispersion.md '**Slurm job array**' sh >"$work/submit.sh"
tether-opt dispersion "$work/config.json" >"$work/single.json" 2>"$work/single.log"
if slurm_throwaway_start; then
    (cd "$work" && bash -e submit.sh) >"$work/submit.log" 2>&1
    submitted=$?
    # Bounded wait for the array and the merge to leave the queue.
    for _ in $(seq 1 600); do
        [ -z "$(squeue -h 2>/dev/null)" ] && break
        sleep 0.5
    done
    shards=$(ls "$work"/shard-*.json 2>/dev/null | wc -l)
    if [ "$submitted" = 0 ] && [ "$shards" = 16 ] && [ -z "$(squeue -h)" ] \
        && cmp -s "$work/single.json" "$work/summary.json"; then
        pass "Slurm: 16-task array and dependent merge equal to the single process ($samples samples)"
    else
        echo "submitted=$submitted shards=$shards queue: $(squeue -h)"
        cat "$work/submit.log"; tail -5 "$work"/slurm-*.out 2>/dev/null | tail -40
        fail "Slurm recipe (see $work)"
    fi
else
    fail "start a single-node Slurm"
fi

# --- 2. Kubernetes manifests, validated offline ---
venv="$root/target/slurm-venv"
if [ ! -x "$venv/bin/kubernetes-validate" ]; then
    python3 -m venv "$venv" && "$venv/bin/pip" install -q kubernetes-validate >"$work/pip.log" 2>&1
fi
block docs/dispersion.md '**Kubernetes Indexed Job**' yaml >"$work/job.yaml"
block docs/service.md 'A Kubernetes Deployment sketch' yaml >"$work/deployment.yaml"
if "$venv/bin/kubernetes-validate" --strict "$work/job.yaml" "$work/deployment.yaml"; then
    pass "Kubernetes: the documented Job and Deployment valid against the API schemas (not run)"
else
    fail "Kubernetes manifests"
fi

summary
[ "$failed" = 0 ]
