#!/usr/bin/env bash
# The cost of the shared queue for a split dispersion job (docs/performance.md, "A split
# dispersion on two replicas"): two replicas of `tether-opt serve` (one worker each) on one
# throwaway PostgreSQL run a dispersion job of TETHER_BENCH_SAMPLES samples as shards, against
# the same shards run by hand: two processes side by side, one the even shards and one the odd
# (`tether-opt dispersion CONFIG --shard K/N --out FILE`, a fresh process per shard, as a job
# array runs them), then `tether-opt dispersion merge`. Both results must equal each other byte
# for byte. The two ways alternate for TETHER_BENCH_ROUNDS rounds; prints one line per run and
# the ratio of the medians. Not part of the test suite (a benchmark: the optimised binary,
# minutes of CPU); needs PostgreSQL's server binaries (scripts/pg-throwaway.sh).
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
bin="${TETHER_BENCH_BIN:-$root/target/release/tether-opt}"
samples="${TETHER_BENCH_SAMPLES:-200000}"
rounds="${TETHER_BENCH_ROUNDS:-3}"
work="$root/target/bench-replicas"
rm -rf "$work"
mkdir -p "$work"
[ -x "$bin" ] || { echo "no binary at $bin (cargo build --release)" >&2; exit 2; }
command -v bc >/dev/null || { echo "bench-replicas: needs bc (apt-get install bc)" >&2; exit 2; }
# shellcheck source=scripts/pg-throwaway.sh
source scripts/pg-throwaway.sh
check() { python3 scripts/cluster_check.py "$@"; }
now() { date +%s.%N; }

pids=()
cleanup() {
    for p in ${pids[@]+"${pids[@]}"}; do kill "$p" 2>/dev/null || true; done
    for p in ${pids[@]+"${pids[@]}"}; do wait "$p" 2>/dev/null || true; done
    pg_throwaway_remove
}
trap cleanup EXIT
pg_throwaway_start

declare -A url
for n in 1 2; do
    "$bin" serve --addr 127.0.0.1:0 --store "$PG_URL?sslmode=disable" --workers 1 \
        --keep-jobs all 2>>"$work/replica-$n.log" &
    pids+=("$!")
    for _ in $(seq 1 100); do
        url[$n]="$(grep -o 'listening on http://[0-9.:]*' "$work/replica-$n.log" | tail -1 | cut -d' ' -f3 || true)"
        [ -n "${url[$n]}" ] && break
        sleep 0.1
    done
    [ -n "${url[$n]}" ] || { cat "$work/replica-$n.log"; exit 1; }
done

python3 - "$samples" >"$work/dispersion.json" <<'PY'
import json, sys
cfg = json.load(open("configs/dispersion-demo.json"))
cfg["dispersion"]["samples"] = int(sys.argv[1])
print(json.dumps(cfg))
PY

# Runs shards K, K+2, K+4, ... of N by hand.
by_hand() {
    local k="$1" n="$2"
    while [ "$k" -lt "$n" ]; do
        "$bin" dispersion "$work/dispersion.json" --shard "$k/$n" --out "$work/hand/shard-$k.json"
        k=$((k + 2))
    done
}

service=()
hand=()
for r in $(seq 1 "$rounds"); do
    t0=$(now)
    id=$(check submit "${url[1]}" "$work/dispersion.json")
    check wait-result "${url[2]}" "$id" "$work/service-$r.json" 3600
    t1=$(now)
    shards=$(python3 -c "import json,sys,urllib.request as u; print(json.load(u.urlopen(sys.argv[1]))['progress']['total'])" "${url[1]}/v1/jobs/$id")
    service+=("$(echo "$t1 - $t0" | bc)")

    rm -rf "$work/hand"; mkdir -p "$work/hand"
    t0=$(now)
    by_hand 0 "$shards" & a=$!
    by_hand 1 "$shards" & b=$!
    pids+=("$a" "$b")
    wait "$a"
    wait "$b"
    "$bin" dispersion merge "$work"/hand/shard-*.json >"$work/hand-$r.json"
    t1=$(now)
    hand+=("$(echo "$t1 - $t0" | bc)")
    cmp "$work/service-$r.json" "$work/hand-$r.json" \
        || { echo "round $r: the job's result differs from the merge by hand" >&2; exit 1; }
    echo "round $r: $samples samples in $shards shards: two replicas ${service[-1]} s, by hand ${hand[-1]} s"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
ms=$(median "${service[@]}")
mh=$(median "${hand[@]}")
echo "median: two replicas $ms s, by hand $mh s, ratio $(echo "scale=3; $ms / $mh" | bc)"
