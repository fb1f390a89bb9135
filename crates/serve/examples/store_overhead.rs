//! The job store's own cost per job (or shard): claim it, renew its lease once, commit a
//! result of `BYTES`, as a replica's runner does, timed over many jobs.
//!
//! ```sh
//! cargo run -p tether-serve --example store_overhead -- postgres://user@127.0.0.1:5432/db
//! cargo run -p tether-serve --example store_overhead -- /tmp/jobs.sqlite
//! ```
//! (scripts/pg-throwaway.sh starts a throwaway database; docs/performance.md quotes the figures.)
#![allow(clippy::unwrap_used, missing_docs)]

use std::time::{Duration, Instant};

use tether_serve::{JobStore, PgStore, SqliteStore, State, Transition};

const JOBS: u32 = 500;
const BYTES: usize = 20_000;

fn main() {
    let at = std::env::args()
        .nth(1)
        .expect("usage: store_overhead postgres://… | FILE.sqlite");
    let store: Box<dyn JobStore> = if at.starts_with("postgres") {
        let s = PgStore::connect(&at, 2).unwrap();
        s.execute("TRUNCATE jobs, results RESTART IDENTITY CASCADE")
            .unwrap();
        Box::new(s)
    } else {
        let _ = std::fs::remove_file(&at);
        Box::new(SqliteStore::open(std::path::Path::new(&at)).unwrap())
    };
    let result = "x".repeat(BYTES);
    for _ in 0..JOBS {
        store.insert("dispersion", "{}", None).unwrap();
    }
    let lease = Duration::from_secs(30);
    let start = Instant::now();
    let mut n = 0;
    let mut spent = [Duration::ZERO; 3];
    loop {
        let t = Instant::now();
        let Some(row) = store.claim(None, "bench", lease).unwrap() else {
            break;
        };
        spent[0] += t.elapsed();
        let t = Instant::now();
        assert!(store.heartbeat(row.id, row.attempt, (1, 2), lease).unwrap());
        spent[1] += t.elapsed();
        let t = Instant::now();
        let end = Transition {
            from: State::Running,
            to: State::Succeeded,
            progress: (2, 2),
            result: Some(&result),
            error: None,
            attempt: Some(row.attempt),
        };
        assert!(store.transition(row.id, end).unwrap());
        spent[2] += t.elapsed();
        n += 1;
    }
    let per = start.elapsed().as_secs_f64() / f64::from(n) * 1e3;
    assert_eq!(n, JOBS);
    let ms = |d: Duration| d.as_secs_f64() / f64::from(n) * 1e3;
    println!(
        "{n} jobs: claim + heartbeat + commit of {BYTES} bytes: {per:.3} ms per job \
         (claim {:.3}, heartbeat {:.3}, commit {:.3})",
        ms(spent[0]),
        ms(spent[1]),
        ms(spent[2])
    );
}
