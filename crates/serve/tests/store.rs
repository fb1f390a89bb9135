//! The store suite (`store_suite`) on the SQLite store, each check on a fresh file.
#![allow(clippy::unwrap_used, missing_docs)]

mod store_suite;

use std::sync::Arc;
use std::time::Duration;

use tether_serve::{JobStore, PgStore, SqliteStore, State};

#[test]
fn sqlite_passes_the_store_suite() {
    for (name, check) in store_suite::CHECKS.iter().chain(store_suite::SHARD_CHECKS) {
        let dir = tempfile::tempdir().unwrap();
        let store = SqliteStore::open(&dir.path().join("jobs.sqlite")).unwrap();
        eprintln!("check {name}");
        check(&store);
    }
}

#[test]
fn sqlite_claims_once_from_several_threads() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jobs.sqlite");
    let store: Arc<dyn JobStore> = Arc::new(SqliteStore::open(&path).unwrap());
    let stores: Vec<Arc<dyn JobStore>> = (0..4).map(|_| Arc::clone(&store)).collect();
    store_suite::concurrent_claims(&stores, 200);
}

#[test]
fn sqlite_commits_and_merges_shards_once_from_several_threads() {
    let dir = tempfile::tempdir().unwrap();
    let store: Arc<dyn JobStore> =
        Arc::new(SqliteStore::open(&dir.path().join("j.sqlite")).unwrap());
    let stores: Vec<Arc<dyn JobStore>> = (0..4).map(|_| Arc::clone(&store)).collect();
    store_suite::concurrent_shards(&stores, 30, 5);
}

/// One process owns a SQLite file: at start every running job is queued again, lease or not.
#[test]
fn sqlite_requeues_every_running_job_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(&dir.path().join("jobs.sqlite")).unwrap();
    let a = store.insert("solve", "{}", None).unwrap();
    store
        .claim(None, "r1", Duration::from_secs(600))
        .unwrap()
        .unwrap();
    assert_eq!(store.requeue_running().unwrap(), 1);
    assert_eq!(store.get(a).unwrap().unwrap().state, State::Queued);
}

/// A database that does not answer is an error within the pool's time limit, not a hang.
#[test]
fn unreachable_postgres_fails_fast() {
    let start = std::time::Instant::now();
    let e = PgStore::connect("postgres://nobody@127.0.0.1:1/none", 1).err();
    assert!(e.is_some());
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
}

/// A URL that does not read is invalid input (the CLI's exit 2), told apart from a database
/// that does not answer.
#[test]
fn a_malformed_postgres_url_is_invalid_input() {
    let e = PgStore::connect("postgres://u@127.0.0.1:1/db?sslmode=bogus", 1).err();
    assert!(matches!(e, Some(tether_serve::StoreError::Url(_))), "{e:?}");
    // TLS options that do not go together, and a root file that does not load, are refused
    // before connecting, as invalid input.
    for url in [
        "postgres://u@127.0.0.1:1/db?sslmode=verify-full",
        "postgres://u@127.0.0.1:1/db?sslmode=prefer&sslrootcert=/ca.pem",
        "postgres://u@127.0.0.1:1/db?sslmode=verify-full&sslrootcert=/nonexistent/ca.pem",
    ] {
        let e = PgStore::connect(url, 1).err().unwrap();
        assert!(
            matches!(e, tether_serve::StoreError::Tls(_)),
            "{url}: {e:?}"
        );
        let e = tether_serve::ServeError::Store {
            store: url.into(),
            source: e,
        };
        assert!(e.is_invalid_input(), "{url}");
    }
    let e = PgStore::connect("postgres://u@127.0.0.1:1/db", 1).err();
    assert!(
        matches!(e, Some(tether_serve::StoreError::Pool(_))),
        "{e:?}"
    );
}
