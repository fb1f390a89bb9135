//! `tether-serve`: the tether-opt operations as an HTTP service (see docs/service.md) —
//! synchronous `simulate`/`solve`/`verify`, long jobs kept in a [`JobStore`] (a SQLite file for one process, or
//! PostgreSQL shared by replicas),
//! health, metrics, an OpenAPI document and a page for the browser.
//!
//! CPU work runs on a fixed pool of worker threads fed by a bounded queue, never on the async
//! runtime's threads; the runtime only reads requests and writes answers. A front end gives
//! [`Options`] to [`serve`]; it depends on `tether-api` alone, and the figure of a solve is
//! drawn by a function the front end passes ([`SolveFigure`]).
//!
//! Module layers (lowest first; a module uses only its own layer or lower ones):
//! `error`, `json`, `problem`, `store`, `pool`, `pg_tls` → `sqlite`, `pg`, `options`, `kinds`, `metrics` →
//! `sqlite_shards`, `pg_shards` →
//! `jobs` → `state` → `body`, `auth`, `stream`, `page`, `route` → `handlers`, `openapi` →
//! `routes` → `conn` → this root (`tests/layering.rs` checks it).

mod auth;
mod body;
mod conn;
mod error;
mod handlers;
mod jobs;
mod json;
mod kinds;
mod metrics;
mod openapi;
mod options;
mod page;
mod pg;
mod pg_shards;
mod pg_tls;
mod pool;
mod problem;
mod route;
#[cfg(test)]
mod route_tests;
mod routes;
mod sqlite;
mod sqlite_shards;
mod state;
mod store;
mod stream;

use std::sync::Arc;

// The service's interface: its options and limits, the store it keeps jobs in, its errors.
/// Why the service could not start; a store call's error.
pub use error::{ServeError, StoreError, StoreResult};
/// What a front end passes: address, workers, store, token, limits (with what the store keeps
/// of jobs), figure, log.
pub use options::{JobLimits, Limits, Log, Options, SolveFigure, StoreAt};
/// The PostgreSQL job store (shared by replicas).
pub use pg::PgStore;
/// The SQLite job store (one process).
pub use sqlite::SqliteStore;
/// The job store's interface, and what it stores.
pub use store::{JobStore, Retention, Row, State, Transition, CHUNK_BYTES};
/// The store's calls on the shards of a job split across workers and replicas (every
/// [`JobStore`] is one), and a shard as claimed.
pub use store::{ShardRow, ShardStore};

/// Runs the server until SIGTERM or SIGINT, then shuts down gracefully: no new connections,
/// in-flight requests and running jobs get the grace period, then running jobs are cancelled
/// and queued again for the next start.
pub fn serve(o: Options) -> Result<(), ServeError> {
    let store: Arc<dyn JobStore> = match &o.store {
        StoreAt::Sqlite(path) => SqliteStore::open(path).map(|s| Arc::new(s) as _),
        // A connection for each worker, and some for the requests that read jobs.
        StoreAt::Postgres(url) => {
            let n = u32::try_from(o.workers.get() + 4).unwrap_or(u32::MAX);
            PgStore::connect(url, n).map(|s| Arc::new(s) as _)
        }
    }
    .map_err(|source| ServeError::Store {
        store: o.store.display(),
        source,
    })?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|source| ServeError::Io {
            what: "starting the async runtime",
            source,
        })?;
    runtime.block_on(run(store, o))
}

async fn run(store: Arc<dyn JobStore>, o: Options) -> Result<(), ServeError> {
    // Bound first: a server that cannot listen must not start the store's jobs.
    let listener = tokio::net::TcpListener::bind(o.addr)
        .await
        .map_err(|source| ServeError::Bind {
            addr: o.addr,
            source,
        })?;
    // Recovery calls the store, whose PostgreSQL client blocks: off the async threads.
    let app = tokio::task::block_in_place(|| state::App::start(store, &o))?;
    let bound = listener.local_addr().map_err(|source| ServeError::Io {
        what: "reading the bound address",
        source,
    })?;
    (o.log)(format_args!(
        "listening on http://{bound} ({} workers, queue {})",
        o.workers, o.queue
    ));
    let router = routes::router(Arc::clone(&app));
    let (tx, rx) = tokio::sync::watch::channel(false);
    let metrics = Arc::clone(&app.metrics);
    let server = tokio::spawn(conn::accept(
        listener,
        router,
        o.limits,
        Arc::clone(&metrics),
        rx,
    ));
    shutdown_signal().await;
    (o.log)(format_args!("shutting down: no new requests"));
    let deadline = tokio::time::Instant::now() + o.limits.grace;
    let _ = tx.send(true);
    app.jobs.begin_shutdown();
    let _ = server.await;
    // In-flight requests and running jobs get the grace period, together.
    while metrics.connections() > 0 && tokio::time::Instant::now() < deadline {
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
    let app2 = Arc::clone(&app);
    let deadline = deadline.into_std();
    tokio::task::spawn_blocking(move || app2.jobs.finish_shutdown(deadline))
        .await
        .map_err(|e| ServeError::Io {
            what: "waiting for the workers",
            source: std::io::Error::other(e.to_string()),
        })?;
    (o.log)(format_args!("stopped"));
    Ok(())
}

/// Resolves on SIGINT or (on Unix) SIGTERM.
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = term => {},
    }
}
