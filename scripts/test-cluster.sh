#!/usr/bin/env bash
# Replicas of `tether-opt serve` sharing one PostgreSQL store (docs/service.md, "Deployment"):
# a throwaway database (scripts/pg-throwaway.sh: initdb into a temporary directory, pg_ctl on
# a loopback port, removed at the end; ssl=on with a certificate made for the run), then
#   1. the store suite on PostgreSQL (crates/serve/tests/store_pg.rs) and the TLS modes
#      (crates/serve/tests/store_pg_tls.rs);
#   2. three replicas, 300 mixed jobs posted round-robin: all succeed, each claimed once, every
#      GET the same on every replica; the replicas connect plain (sslmode=disable), with TLS
#      (the default prefer) and with TLS verified (verify-full against the run's CA), and the
#      server's pg_stat_ssl says which connections are encrypted;
#   3. a dispersion job split into shards that the three replicas run, one replica killed with
#      kill -9 once some but not all shards are done: its shard's lease expires, a survivor runs
#      it again, and the merged result equals the CLI's single-process run byte for byte
#      (TETHER_CLUSTER_SAMPLES samples, docs/service.md "Shards");
#   4. PostgreSQL stopped during a run: 503 with Retry-After and readyz 503 meanwhile; started
#      again: every accepted job succeeds.
# Prints "test-cluster: N passed, N failed"; exits non-zero when anything failed.
set -uo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
work="$root/target/cluster-test"
rm -rf "$work"
mkdir -p "$work"
# shellcheck source=scripts/pg-throwaway.sh
source scripts/pg-throwaway.sh
passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
summary() { echo "test-cluster: $passed passed, $failed failed"; }
check() { python3 scripts/cluster_check.py "$@"; }

pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
    pg_throwaway_remove
}
trap cleanup EXIT

PG_TLS=1 pg_throwaway_start || { fail "start PostgreSQL"; summary; exit 1; }
echo "PostgreSQL at $PG_URL ($PG_DIR)"

# --- 1. the store suite ---
if TETHER_OPT_TEST_PG="$PG_URL" cargo test -q -p tether-serve --features postgres-tests \
    --test store_pg >"$work/store_pg.log" 2>&1; then
    pass "store suite on PostgreSQL"
else
    tail -30 "$work/store_pg.log"; fail "store suite on PostgreSQL"
fi
if TETHER_OPT_TEST_PG="$PG_URL" TETHER_OPT_TEST_PG_CA="$PG_CA" \
    TETHER_OPT_TEST_PG_OTHER_CA="$PG_OTHER_CA" cargo test -q -p tether-serve \
    --features postgres-tests --test store_pg_tls >"$work/store_pg_tls.log" 2>&1; then
    pass "TLS to PostgreSQL: require, verify-ca, verify-full, plain"
else
    tail -30 "$work/store_pg_tls.log"; fail "TLS to PostgreSQL"
fi
psql -q "$PG_URL" -c "TRUNCATE jobs, results RESTART IDENTITY CASCADE" >/dev/null

cargo build -q --bin tether-opt || { fail "cargo build"; summary; exit 1; }
bin="$root/target/debug/tether-opt"

# Starts replica $1 on a free loopback port, connecting with the URL's options $2; sets
# url[$1] and pid[$1].
declare -A url pid
start_replica() {
    local n="$1" store="$PG_URL?$2&application_name=tether-replica-$1"
    [ "$1" = 3 ] && store="postgres://tether@localhost:$PG_PORT/tether?$2&application_name=tether-replica-3"
    "$bin" serve --addr 127.0.0.1:0 --store "$store" --workers 1 --keep-jobs all \
        2>>"$work/replica-$n.log" &
    pid[$n]=$!
    pids+=("$!")
    for _ in $(seq 1 100); do
        url[$n]="$(grep -o 'listening on http://[0-9.:]*' "$work/replica-$n.log" | tail -1 | cut -d' ' -f3)"
        [ -n "${url[$n]}" ] && return 0
        sleep 0.1
    done
    echo "replica $n did not start:"; cat "$work/replica-$n.log"
    return 1
}
# Plain, TLS (the default prefer, the server offering it), TLS verified against the run's CA
# (the certificate names localhost, so replica 3 connects to localhost).
tls_of=([1]="sslmode=disable" [2]="sslmode=prefer" [3]="sslmode=verify-full&sslrootcert=$PG_CA")
for n in 1 2 3; do
    start_replica "$n" "${tls_of[$n]}" || { fail "start replica $n"; summary; exit 1; }
done

# --- 2. round-robin ---
if check round-robin "${url[1]}" "${url[2]}" "${url[3]}"; then
    pass "300 jobs round-robin over 3 replicas"
else
    fail "300 jobs round-robin over 3 replicas"
fi
ssl_seen=$(psql -At "$PG_URL" -c "SELECT a.application_name || ':' || bool_and(s.ssl) || ':' \
    || bool_or(s.ssl) FROM pg_stat_activity a JOIN pg_stat_ssl s USING (pid) \
    WHERE a.application_name LIKE 'tether-replica-%' GROUP BY a.application_name ORDER BY 1" | tr '\n' ' ')
if [ "$ssl_seen" = "tether-replica-1:false:false tether-replica-2:true:true tether-replica-3:true:true " ]; then
    pass "replica connections: plain, TLS, TLS verified, as the server sees them"
else
    fail "replica connections as the server sees them: $ssl_seen"
fi

# --- 3. a sharded dispersion, kill -9 mid-job ---
samples="${TETHER_CLUSTER_SAMPLES:-200000}"
python3 - "$samples" >"$work/dispersion.json" <<'PY'
import json, sys
cfg = json.load(open("configs/dispersion-demo.json"))
cfg["dispersion"]["samples"] = int(sys.argv[1])
print(json.dumps(cfg))
PY
"$bin" dispersion "$work/dispersion.json" >"$work/single.json" 2>"$work/single.log" &
single=$!
claims_before=()
for n in 1 2 3; do claims_before[$n]=$(check metric "${url[$n]}" tether_claims_total); done
# Every replica runs shards (one worker each); one that holds one when some shards are done is
# killed; the survivors rerun its shard and merge. The victim is stopped (SIGSTOP) until the
# store shows it holding a shard of the job (its owner is "pid PID at ..."), so the kill never
# falls between two of its shards.
kill_holding() {
    local vp="$1" job="$2" held
    for _ in $(seq 1 100); do
        kill -STOP "$vp" || return 1
        held=$(psql -At "$PG_URL" -c "SELECT count(*) FROM shards WHERE job = $job \
            AND state = 'running' AND owner LIKE 'pid $vp at %'")
        if [ "${held:-0}" -ge 1 ]; then
            kill -9 "$vp"
            return
        fi
        kill -CONT "$vp"
        sleep 0.1
    done
    echo "replica pid $vp never held a shard of job $job"
    return 1
}
t0=$(date +%s)
id=$(check submit "${url[1]}" "$work/dispersion.json") \
    && check wait-shards "${url[2]}" "$id" 3 \
    && busy=$(check busy-replicas "${url[1]}" "${url[2]}" "${url[3]}") \
    && victim=$(echo "$busy" | tr ' ' '\n' | tail -1) && [ -n "$victim" ] \
    && kill_holding "${pid[$victim]}" "$id" \
    && echo "replica $victim killed with kill -9 while holding a shard of job $id (busy: $busy)" \
    && survivors=() && for n in 1 2 3; do [ "$n" = "$victim" ] || survivors+=("${url[$n]}"); done \
    && check wait-result "${survivors[0]}" "$id" "$work/rerun.json" 1800
ran=$?
t1=$(date +%s)
wait "$single"
t2=$(date +%s)
echo "sharded job: $((t1 - t0)) s to its result; the single-process run beside it: $((t2 - t0)) s"
# The survivors both claimed shards of it (the victim's claims died with it).
claimed_both=1
for n in 1 2 3; do
    [ "$n" = "${victim:-}" ] && continue
    [ "$(check metric "${url[$n]}" tether_claims_total)" != "${claims_before[$n]}" ] || claimed_both=0
done
if [ "$ran" = 0 ] && cmp -s "$work/single.json" "$work/rerun.json" && [ "$claimed_both" = 1 ] \
    && [ "$(check metric "${survivors[@]}" tether_reruns_total)" != "0.0" ] \
    && [ "$(check metric "${survivors[@]}" tether_lease_expiries_total)" != "0.0" ]; then
    pass "sharded dispersion on 3 replicas, kill -9 mid-job: shard rerun elsewhere, result equal to the single process ($samples samples)"
else
    echo "ran $ran, equal $(cmp -s "$work/single.json" "$work/rerun.json" && echo yes || echo no)," \
        "claimed on both survivors $claimed_both, reruns $(check metric "${survivors[@]}" tether_reruns_total)," \
        "lease expiries $(check metric "${survivors[@]}" tether_lease_expiries_total)"
    fail "sharded dispersion, kill -9 mid-job (see $work)"
fi

# --- 4. PostgreSQL stopped and started mid-run ---
if check outage-submit "${survivors[0]}" 20 "$work/outage-ids.json" \
    && pg_throwaway_stop \
    && check expect-503 "${survivors[1]}" \
    && sleep 2 \
    && pg_throwaway_begin \
    && check wait-all "${survivors[0]}" "$work/outage-ids.json"; then
    pass "PostgreSQL stopped and started during a run"
else
    fail "PostgreSQL stopped and started during a run (see $work)"
fi

summary
[ "$failed" = 0 ]
