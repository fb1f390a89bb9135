//! TLS to PostgreSQL, against the throwaway cluster of scripts/test-cluster.sh started with
//! `ssl=on` and a certificate signed by a CA it made (`TETHER_OPT_TEST_PG` names the database
//! at 127.0.0.1, `TETHER_OPT_TEST_PG_CA` the CA, `TETHER_OPT_TEST_PG_OTHER_CA` a CA that did
//! not sign it; the certificate names `localhost` only). Whether a connection is encrypted is
//! asked of the server (`pg_stat_ssl`), not taken from the client.
#![allow(clippy::unwrap_used, missing_docs)]

use tether_serve::{JobStore, PgStore, State, StoreError};

fn var(name: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| panic!("{name} is set by scripts/test-cluster.sh"))
}

/// The URL of the test database with its host replaced by `host` and `query` appended.
fn url(host: &str, query: &str) -> String {
    let base = var("TETHER_OPT_TEST_PG").replace("127.0.0.1", host);
    format!("{base}?{query}")
}

/// Fails unless the server sees this store's connection as encrypted (`ssl`) or plain.
fn assert_encrypted(store: &PgStore, ssl: bool) {
    let test = if ssl { "NOT" } else { "" };
    store
        .execute(&format!(
            "DO $$ BEGIN IF {test} (SELECT ssl FROM pg_stat_ssl WHERE pid = pg_backend_pid()) \
             THEN RAISE EXCEPTION 'ssl is not {ssl}'; END IF; END $$"
        ))
        .unwrap();
}

/// A store that connected: a job goes in and reads back.
fn round_trip(store: &PgStore) {
    let id = store.insert("solve", "{\"tls\":1}", None).unwrap();
    let row = store.get(id).unwrap().unwrap();
    assert_eq!(
        (row.state, row.config.as_str()),
        (State::Queued, "{\"tls\":1}")
    );
    assert!(store.remove(id).unwrap());
}

#[test]
fn tls_connections_by_sslmode() {
    let ca = var("TETHER_OPT_TEST_PG_CA");
    let other = var("TETHER_OPT_TEST_PG_OTHER_CA");

    // Encrypted, the certificate unchecked: require, and the default prefer on a server that
    // offers TLS.
    for query in ["sslmode=require", "sslmode=prefer", "application_name=tls"] {
        let s = PgStore::connect(&url("127.0.0.1", query), 2).unwrap();
        assert_encrypted(&s, true);
        round_trip(&s);
    }
    // Plain connections still work.
    let s = PgStore::connect(&url("127.0.0.1", "sslmode=disable"), 2).unwrap();
    assert_encrypted(&s, false);
    round_trip(&s);

    // verify-full: the CA signed it and it names the host.
    let s = PgStore::connect(
        &url(
            "localhost",
            &format!("sslmode=verify-full&sslrootcert={ca}"),
        ),
        2,
    )
    .unwrap();
    assert_encrypted(&s, true);
    round_trip(&s);
    // verify-ca (and require with a root): the chain only, so 127.0.0.1 is accepted...
    for mode in ["verify-ca", "require"] {
        let s = PgStore::connect(
            &url("127.0.0.1", &format!("sslmode={mode}&sslrootcert={ca}")),
            2,
        )
        .unwrap();
        assert_encrypted(&s, true);
    }
    // ...which verify-full refuses (the certificate does not name it), as it refuses a
    // certificate from another CA, whichever host; the message says why.
    for (host, root) in [("127.0.0.1", &ca), ("localhost", &other)] {
        let e = PgStore::connect(
            &url(host, &format!("sslmode=verify-full&sslrootcert={root}")),
            2,
        )
        .err();
        eprintln!("verify-full at {host} with {root}: {e:?}");
        assert!(
            matches!(&e, Some(StoreError::Pool(p)) if p.to_string().contains("certificate")),
            "{host} {root}: {e:?}"
        );
    }
    let e = PgStore::connect(
        &url(
            "localhost",
            &format!("sslmode=verify-ca&sslrootcert={other}"),
        ),
        2,
    )
    .err();
    assert!(
        matches!(&e, Some(StoreError::Pool(p)) if p.to_string().contains("UnknownIssuer")),
        "{e:?}"
    );
}
