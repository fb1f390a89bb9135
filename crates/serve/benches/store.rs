//! The job store's own cost per job (or shard) on both backends: a claim and the commit of a
//! 20 kB result (`claim_commit`), a shard's claim and the commit of a 20 kB document or of a
//! dispersion shard's real document of 2000 samples (`shard_claim_commit`), and one lease renewal (`heartbeat`), as a
//! replica's runner makes them, one after another on one connection; and, as the floor under the same load,
//! one PostgreSQL round trip that does nothing (`round_trip/postgres_select_1`).
//!
//! ```sh
//! cargo bench -p tether-serve --bench store                      # SQLite only
//! source scripts/pg-throwaway.sh && pg_throwaway_start            # a throwaway PostgreSQL
//! TETHER_OPT_BENCH_PG="$PG_URL" cargo bench -p tether-serve --bench store
//! pg_throwaway_remove
//! ```
//! The PostgreSQL half runs only when `TETHER_OPT_BENCH_PG` names a database (its `jobs` and
//! `results` tables are emptied); docs/performance.md quotes the figures.
#![allow(clippy::unwrap_used, missing_docs)]

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use tether_serve::{JobStore, PgStore, Retention, SqliteStore, State, Transition};

/// The size of the result each job commits.
const BYTES: usize = 20_000;
const LEASE: Duration = Duration::from_secs(30);

/// Removes every finished job (between batches, so the tables stay small).
fn empty(store: &dyn JobStore) {
    let all = Retention {
        count: Some(0),
        age: None,
    };
    store.prune(all, f64::MAX).unwrap();
}

/// `iters` claims, each followed by its commit, timed; the jobs are queued beforehand.
fn claim_commit(store: &dyn JobStore, iters: u64, result: &str) -> Duration {
    empty(store);
    for _ in 0..iters {
        store.insert("dispersion", "{}", None).unwrap();
    }
    let start = Instant::now();
    for _ in 0..iters {
        let row = store.claim(None, "bench", LEASE).unwrap().unwrap();
        let end = Transition {
            from: State::Running,
            to: State::Succeeded,
            progress: (2, 2),
            result: Some(result),
            error: None,
            attempt: Some(row.attempt),
        };
        assert!(store.transition(row.id, end).unwrap());
    }
    start.elapsed()
}

/// `iters` shard claims, each followed by the commit of its document, timed; the shards (of
/// jobs of 100 shards) are queued beforehand.
fn shard_claim_commit(store: &dyn JobStore, iters: u64, doc: &str) -> Duration {
    empty(store);
    let jobs = iters.div_ceil(100);
    for _ in 0..jobs {
        store.insert_sharded("dispersion", "{}", None, 100).unwrap();
    }
    let start = Instant::now();
    for _ in 0..iters {
        let row = store.claim_shard(None, "bench", LEASE).unwrap().unwrap();
        assert!(store
            .commit_shard(row.job, row.index, row.attempt, doc)
            .unwrap());
    }
    let t = start.elapsed();
    // Jobs whose shards are all committed are merged by nobody here: end them so that
    // `empty` removes them with their shards.
    for id in store.ids_in(State::Running).unwrap() {
        store.end_sharded(id, State::Cancelled, None).unwrap();
    }
    for id in store.ids_in(State::Queued).unwrap() {
        store.end_sharded(id, State::Cancelled, None).unwrap();
    }
    t
}

/// The document a shard of a dispersion job commits: shard 0 of 100 of
/// `configs/dispersion-demo.json` at 200,000 samples (2000 samples), as the service's worker
/// writes it.
fn shard_document() -> String {
    let mut cfg: serde_json::Value =
        serde_json::from_str(include_str!("../../../configs/dispersion-demo.json")).unwrap();
    cfg["dispersion"]["samples"] = serde_json::json!(200_000);
    let cfg = tether_api::Config::from_bytes(cfg.to_string().as_bytes()).unwrap();
    let opts = tether_api::DispersionOptions {
        shard: Some(tether_api::Shard {
            index: 0,
            count: 100,
        }),
        ..tether_api::DispersionOptions::default()
    };
    let run = tether_api::dispersion_run(&cfg, &opts, &tether_api::Silent).unwrap();
    serde_json::to_string_pretty(&run).unwrap()
}

/// `iters` lease renewals of one running job, timed.
fn heartbeats(store: &dyn JobStore, iters: u64) -> Duration {
    empty(store);
    let id = store.insert("dispersion", "{}", None).unwrap();
    let row = store.claim(Some(id), "bench", LEASE).unwrap().unwrap();
    let start = Instant::now();
    for i in 0..iters {
        assert!(store.heartbeat(id, row.attempt, (i, iters), LEASE).unwrap());
    }
    let t = start.elapsed();
    assert!(store.remove(id).unwrap());
    t
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut stores: Vec<(&str, Arc<dyn JobStore>)> = vec![(
        "sqlite",
        Arc::new(SqliteStore::open(&dir.path().join("bench.sqlite")).unwrap()),
    )];
    let mut pg: Option<Arc<PgStore>> = None;
    match std::env::var("TETHER_OPT_BENCH_PG") {
        Ok(url) => {
            let store = Arc::new(PgStore::connect(&url, 2).unwrap());
            store
                .execute("TRUNCATE jobs, results RESTART IDENTITY CASCADE")
                .unwrap();
            stores.push(("postgres", Arc::clone(&store) as Arc<dyn JobStore>));
            pg = Some(store);
        }
        Err(_) => eprintln!(
            "store bench: TETHER_OPT_BENCH_PG is not set, so the PostgreSQL half is not run \
             (set it to a database URL, e.g. the one scripts/pg-throwaway.sh starts)"
        ),
    }
    let result = "x".repeat(BYTES);
    let mut g = c.benchmark_group("claim_commit");
    g.sample_size(20);
    for (name, store) in &stores {
        g.bench_function(*name, |b| {
            b.iter_custom(|iters| claim_commit(store.as_ref(), iters, &result));
        });
    }
    g.finish();
    // Per shard of a split dispersion job: the claim and the commit of its real document.
    let doc = shard_document();
    eprintln!("store bench: a shard's document is {} bytes", doc.len());
    let mut g = c.benchmark_group("shard_claim_commit");
    g.sample_size(20);
    for (name, store) in &stores {
        // The store's own statements (a small document), then with the real one.
        g.bench_function(format!("{name}/20kB"), |b| {
            b.iter_custom(|iters| shard_claim_commit(store.as_ref(), iters, &result));
        });
        g.bench_function(format!("{name}/document"), |b| {
            b.iter_custom(|iters| shard_claim_commit(store.as_ref(), iters, &doc));
        });
    }
    g.finish();
    let mut g = c.benchmark_group("heartbeat");
    g.sample_size(20);
    for (name, store) in &stores {
        g.bench_function(*name, |b| {
            b.iter_custom(|iters| heartbeats(store.as_ref(), iters));
        });
    }
    g.finish();
    // The floor under the same load: one round trip that does nothing (`SELECT 1`) on the
    // same pool, so a call's cost can be read as round trips.
    if let Some(pg) = &pg {
        let mut g = c.benchmark_group("round_trip");
        g.sample_size(20);
        g.bench_function("postgres_select_1", |b| {
            b.iter(|| pg.execute("SELECT 1").unwrap());
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
