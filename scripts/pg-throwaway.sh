# Sourced by the cluster tests: a throwaway PostgreSQL cluster on a loopback port, created in a
# temporary directory and removed by pg_throwaway_remove. Installs the distribution's
# PostgreSQL when it is missing. PostgreSQL refuses to run as root: as root the cluster runs
# as the `postgres` user the package creates.
#   pg_throwaway_start   -> sets PG_DIR, PG_PORT, PG_URL (postgres://tether@127.0.0.1:PORT/tether)
#     with PG_TLS=1 set, the cluster runs with ssl=on and a certificate made here by the openssl
#     CLI: a throwaway CA ($PG_CA) and a server certificate it signs, for the name `localhost`
#     only (not 127.0.0.1, so sslmode=verify-full tells the two apart), and an unrelated CA
#     ($PG_OTHER_CA) that did not sign it.
#   pg_throwaway_stop / pg_throwaway_restart / pg_throwaway_remove

pg_bin() {
    local d
    d=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1)
    if [ -z "$d" ]; then
        echo "PostgreSQL missing: installing the distribution's package" >&2
        apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -o DPkg::Lock::Timeout=600 -y -qq postgresql >&2
        d=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -n 1)
    fi
    echo "$d"
}

pg_as_owner() {
    if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

pg_throwaway_start() {
    PG_BIN=$(pg_bin)
    PG_DIR=$(mktemp -d /tmp/tether-pg.XXXXXX)
    chmod 755 "$PG_DIR"
    [ "$(id -u)" = 0 ] && chown postgres "$PG_DIR"
    PG_PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
    pg_as_owner "$PG_BIN/initdb" -D "$PG_DIR/data" -U tether -A trust --no-sync -E UTF8 >"$PG_DIR/initdb.log"
    PG_TLS_OPTS=""
    if [ "${PG_TLS:-0}" = 1 ]; then pg_throwaway_certificates || return 1; fi
    pg_throwaway_begin
    pg_as_owner "$PG_BIN/createdb" -h 127.0.0.1 -p "$PG_PORT" -U tether tether
    PG_URL="postgres://tether@127.0.0.1:$PG_PORT/tether"
    export PG_DIR PG_PORT PG_URL PG_BIN
}

pg_throwaway_certificates() {
    local t="$PG_DIR/tls" ec=(-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes)
    mkdir -p "$t"
    openssl req -x509 "${ec[@]}" -keyout "$t/ca.key" -out "$t/ca.crt" -days 2 \
        -subj /CN=tether-test-ca 2>/dev/null \
        && openssl req -x509 "${ec[@]}" -keyout "$t/other.key" -out "$t/other-ca.crt" -days 2 \
            -subj /CN=tether-other-ca 2>/dev/null \
        && openssl req "${ec[@]}" -keyout "$t/server.key" -out "$t/server.csr" \
            -subj /CN=localhost 2>/dev/null \
        && printf '%s\n' 'basicConstraints=CA:FALSE' 'subjectAltName=DNS:localhost' \
            'keyUsage=digitalSignature' 'extendedKeyUsage=serverAuth' >"$t/server.ext" \
        && openssl x509 -req -in "$t/server.csr" -CA "$t/ca.crt" -CAkey "$t/ca.key" \
            -CAcreateserial -days 2 -extfile "$t/server.ext" -out "$t/server.crt" 2>/dev/null \
        || { echo "openssl could not make the test certificates" >&2; return 1; }
    chmod 600 "$t/server.key"
    [ "$(id -u)" = 0 ] && chown -R postgres "$t"
    chmod 755 "$t"; chmod 644 "$t/ca.crt" "$t/other-ca.crt"
    PG_CA="$t/ca.crt"
    PG_OTHER_CA="$t/other-ca.crt"
    PG_TLS_OPTS="-c ssl=on -c ssl_cert_file=$t/server.crt -c ssl_key_file=$t/server.key"
    export PG_CA PG_OTHER_CA PG_TLS_OPTS
}

pg_throwaway_begin() {
    pg_as_owner "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -l "$PG_DIR/server.log" -w -s \
        -o "-c listen_addresses=127.0.0.1 -p $PG_PORT -k $PG_DIR -c fsync=off -c max_connections=200 $PG_TLS_OPTS" start
}

pg_throwaway_stop() {
    pg_as_owner "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -m fast -w -s stop
}

pg_throwaway_remove() {
    if [ -n "${PG_DIR:-}" ] && [ -d "$PG_DIR" ]; then
        pg_as_owner "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -m immediate -w -s stop >/dev/null 2>&1 || true
        rm -rf "$PG_DIR"
    fi
}
