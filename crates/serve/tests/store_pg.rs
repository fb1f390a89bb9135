//! The store suite (`store_suite`) on the PostgreSQL store, in the database named by
//! `TETHER_OPT_TEST_PG` (emptied before each check). Built with the `postgres-tests` feature;
//! scripts/test-cluster.sh starts a throwaway database and runs it.
#![allow(clippy::unwrap_used, missing_docs)]

mod store_suite;

use std::sync::Arc;
use std::time::Duration;

use tether_serve::{JobStore, PgStore, State};

fn url() -> String {
    std::env::var("TETHER_OPT_TEST_PG")
        .expect("TETHER_OPT_TEST_PG names the test database (scripts/test-cluster.sh sets it)")
}

fn fresh() -> PgStore {
    let store = PgStore::connect(&url(), 4).unwrap();
    store
        .execute("TRUNCATE jobs, results RESTART IDENTITY CASCADE")
        .unwrap();
    store
}

/// The checks share one database: they run one after another in this one test.
#[test]
fn postgres_passes_the_store_suite() {
    for (name, check) in store_suite::CHECKS.iter().chain(store_suite::SHARD_CHECKS) {
        eprintln!("check {name}");
        check(&fresh());
    }

    // Four replicas (each its own pool) claim at once: FOR UPDATE SKIP LOCKED gives each job
    // to one of them.
    drop(fresh());
    let stores: Vec<Arc<dyn JobStore>> = (0..4)
        .map(|_| Arc::new(PgStore::connect(&url(), 2).unwrap()) as Arc<dyn JobStore>)
        .collect();
    store_suite::concurrent_claims(&stores, 400);

    // The same four commit the shards of split jobs and claim their merges as they go: each
    // shard committed once, each job merged once.
    drop(fresh());
    store_suite::concurrent_shards(&stores, 60, 5);

    // Replicas share the database: at start only expired leases are taken back.
    let s = fresh();
    let held = s.insert("solve", "{}", None).unwrap();
    let dead = s.insert("solve", "{}", None).unwrap();
    s.claim(Some(held), "alive", Duration::from_secs(600))
        .unwrap()
        .unwrap();
    s.claim(Some(dead), "dead", Duration::ZERO)
        .unwrap()
        .unwrap();
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(s.requeue_running().unwrap(), 1);
    assert_eq!(s.get(held).unwrap().unwrap().state, State::Running);
    assert_eq!(s.get(dead).unwrap().unwrap().state, State::Queued);

    // Migrations ran once however many stores connected: each of the three (jobs and
    // results, shards, lz4 compression) is recorded once.
    drop(s);
    let s = fresh();
    s.execute(
        "DO $$ BEGIN IF (SELECT count(*) FROM tether_schema) <> 3 \
         OR (SELECT count(DISTINCT version) FROM tether_schema) <> 3 THEN \
         RAISE EXCEPTION 'migrated more than once'; END IF; END $$",
    )
    .unwrap();
    // Shard documents and result chunks are compressed with lz4 (PostgreSQL 14 and later),
    // or stored uncompressed (before 14), not with the default pglz.
    s.execute(
        "DO $$ DECLARE n BIGINT; BEGIN \
         IF current_setting('server_version_num')::INT >= 140000 THEN \
         EXECUTE 'SELECT count(*) FROM pg_attribute WHERE attcompression = ''l'' AND \
         ((attrelid = ''shards''::regclass AND attname = ''result'') \
         OR (attrelid = ''results''::regclass AND attname = ''data''))' INTO n; \
         ELSE SELECT count(*) INTO n FROM pg_attribute WHERE attstorage = 'e' AND \
         ((attrelid = 'shards'::regclass AND attname = 'result') \
         OR (attrelid = 'results'::regclass AND attname = 'data')); END IF; \
         IF n <> 2 THEN RAISE EXCEPTION 'shards.result and results.data are not lz4'; END IF; \
         END $$",
    )
    .unwrap();
}
