#!/usr/bin/env bash
# Tests of `tether-opt serve` from the outside: schemathesis against the OpenAPI document
# (bounded examples) and the page in headless Chromium (selenium). Installs what it needs:
# Debian's chromium and chromium-driver when missing, pip packages into a venv under target/.
# Prints "N passed, N failed" and exits non-zero when anything failed.
set -uo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
work="$root/target/service-test"
venv="$root/target/service-venv/py"
examples="${TETHER_SCHEMATHESIS_EXAMPLES:-10}"
# The coverage phase (boundary values of every field) takes about 6 minutes here: opt in.
phases="${TETHER_SCHEMATHESIS_PHASES:-examples,fuzzing,stateful}"
mkdir -p "$work"
passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
summary() { echo "test-service: $passed passed, $failed failed"; }

if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    echo "installing chromium and chromium-driver from Debian"
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -qq && apt-get install -o DPkg::Lock::Timeout=600 -y -qq chromium chromium-driver; } >"$work/apt.log" 2>&1 \
        || { echo "apt-get failed (see $work/apt.log)"; fail "install chromium"; summary; exit 1; }
fi
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv" || { fail "create venv"; summary; exit 1; }
fi
"$venv/bin/pip" install -q schemathesis selenium pytest pillow >"$work/pip.log" 2>&1 \
    || { echo "pip failed (see $work/pip.log)"; fail "install pip packages"; summary; exit 1; }

cargo build -q --bin tether-opt || { fail "cargo build"; summary; exit 1; }
bin="$root/target/debug/tether-opt"

server_pid=""
stop_server() {
    if [ -n "$server_pid" ]; then
        kill "$server_pid" 2>/dev/null
        wait "$server_pid" 2>/dev/null
        server_pid=""
    fi
}
trap stop_server EXIT

# Starts a server on a free loopback port with a fresh store; sets $url.
start_server() {
    local name="$1"
    shift
    rm -f "$work/$name.sqlite"*
    "$bin" serve --addr 127.0.0.1:0 --store "$work/$name.sqlite" "$@" 2>"$work/$name.log" &
    server_pid=$!
    url=""
    for _ in $(seq 1 100); do
        url="$(grep -o 'listening on http://[0-9.:]*' "$work/$name.log" | head -1 | cut -d' ' -f3)"
        [ -n "$url" ] && return 0
        sleep 0.1
    done
    echo "the server did not start:"; cat "$work/$name.log"
    return 1
}

# --- the page in a real browser ---
if start_server browser; then
    if TETHER_URL="$url" TETHER_SHOTS="$work" "$venv/bin/python" -m pytest -q \
        -p no:cacheprovider tests/browser/test_page.py; then
        pass "browser (screenshots in $work)"
    else
        fail "browser (screenshots in $work)"
    fi
else
    fail "browser: server start"
fi
stop_server

# --- schemathesis against the OpenAPI document ---
# 503 (queue full, shutting down) and 504 (time limit) are answers by design: the document
# lists them; every other 5xx is a failure.
cat >"$work/schemathesis.toml" <<'TOML'
[[operations]]
include-path-regex = "^/v1/"
checks.not_a_server_error.expected-statuses = ["2xx", "3xx", "4xx", "503", "504"]

[[operations]]
include-path = "/readyz"
checks.not_a_server_error.expected-statuses = ["2xx", "4xx", "503"]
TOML
if start_server schemathesis --time-limit 10 --queue 8; then
    if "$venv/bin/schemathesis" --config-file "$work/schemathesis.toml" run "$url/openapi.json" \
        --max-examples "$examples" --seed 1 --no-color \
        --checks not_a_server_error,status_code_conformance,content_type_conformance,response_schema_conformance,response_headers_conformance \
        --phases "$phases" --request-timeout 60 \
        >"$work/schemathesis.out" 2>&1; then
        pass "schemathesis ($examples examples per operation, phases $phases)"
    else
        tail -60 "$work/schemathesis.out"
        fail "schemathesis (see $work/schemathesis.out)"
    fi
    grep -E "^=+ .* in [0-9.]+s =+$" "$work/schemathesis.out" || true
    # The server must have answered no unexpected 500.
    if grep -q 'status="500"' <(curl -s "$url/metrics"); then
        fail "a 500 was answered (see $work/schemathesis.log)"
    else
        pass "no 500 in the server's metrics"
    fi
else
    fail "schemathesis: server start"
fi
stop_server

summary
[ "$failed" -eq 0 ]
