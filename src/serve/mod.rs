//! `tether-opt serve`: the optimiser as an HTTP service (see docs/service.md) — synchronous
//! `simulate`/`solve`/`verify`, long jobs kept in SQLite, health, metrics, an OpenAPI document
//! and a page for the browser.
//!
//! CPU work runs on a fixed pool of worker threads fed by a bounded queue ([`pool`]), never on
//! the async runtime's threads; the runtime only reads requests and writes answers.

mod auth;
mod body;
mod handlers;
mod jobs;
mod kinds;
mod metrics;
mod openapi;
mod page;
mod pool;
mod problem;
mod routes;
mod state;
mod store;
#[cfg(test)]
mod tests;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;

use crate::exit::{say, Exit};

/// The options of `tether-opt serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Address to listen on (loopback by default; port 0 picks a free port, printed on stderr).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Worker threads for CPU work (default: the number of cores).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Tasks that may wait for a worker; past it requests get 503 with `Retry-After`.
    #[arg(long, default_value_t = 64)]
    pub queue: usize,
    /// The SQLite file that keeps jobs and their results.
    #[arg(long, default_value = "jobs.sqlite")]
    pub store: PathBuf,
    /// A file holding the bearer token every `/v1` route then requires (alternative: the
    /// `TETHER_OPT_TOKEN` environment variable).
    #[arg(long)]
    pub token_file: Option<PathBuf>,
    /// Time limit of a synchronous request, in seconds (past it: 504, the work is cancelled).
    #[arg(long, default_value_t = 30.0)]
    pub time_limit: f64,
    /// Largest request body, in bytes (past it: 413).
    #[arg(long, default_value_t = 1 << 20)]
    pub body_limit: usize,
    /// Seconds running jobs may take to finish on SIGTERM/SIGINT before they are cancelled and
    /// queued again for the next start.
    #[arg(long, default_value_t = 10.0)]
    pub grace: f64,
}

fn seconds(flag: &str, v: f64) -> Result<Duration, Exit> {
    Duration::try_from_secs_f64(v)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| Exit::input(format!("{flag} {v}: must be a positive number of seconds")))
}

/// The token from `--token-file` or `TETHER_OPT_TOKEN` (surrounding whitespace trimmed).
fn token(args: &Args) -> Result<Option<Vec<u8>>, Exit> {
    let raw = match &args.token_file {
        Some(p) => Some(
            std::fs::read_to_string(p)
                .map_err(|e| Exit::input(format!("--token-file {}: {e}", p.display())))?,
        ),
        None => std::env::var("TETHER_OPT_TOKEN").ok(),
    };
    match raw.map(|t| t.trim().to_string()) {
        Some(t) if t.is_empty() => Err(Exit::input(
            "the token (--token-file or TETHER_OPT_TOKEN) is empty",
        )),
        Some(t) => Ok(Some(t.into_bytes())),
        None => Ok(None),
    }
}

/// Runs the server until SIGTERM or SIGINT, then shuts down gracefully; returns the exit code.
pub fn run(args: &Args) -> anyhow::Result<u8> {
    let settings = state::Settings {
        time_limit: seconds("--time-limit", args.time_limit)?,
        body_limit: args.body_limit,
        grace: seconds("--grace", args.grace)?,
    };
    if args.queue == 0 {
        return Err(Exit::input("--queue 0: must be at least 1").into());
    }
    let workers = match args.workers {
        Some(0) => return Err(Exit::input("--workers 0: must be at least 1").into()),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(2, |n| n.get()),
    };
    let token = token(args)?;
    let store = store::Store::open(&args.store)
        .map_err(|e| Exit::failed(format!("--store {}: {e}", args.store.display())))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async move {
        // Bound first: a server that cannot listen must not start the store's jobs.
        let listener = tokio::net::TcpListener::bind(args.addr)
            .await
            .map_err(|e| Exit::failed(format!("--addr {}: {e}", args.addr)))?;
        let app = state::App::start(store, workers, args.queue, token, settings)?;
        let bound = listener.local_addr()?;
        say(format_args!(
            "listening on http://{bound} ({workers} workers, queue {})",
            args.queue
        ));
        let router = routes::router(Arc::clone(&app));
        let (tx, mut rx) = tokio::sync::watch::channel(false);
        let server = axum::serve(listener, router).with_graceful_shutdown(async move {
            let _ = rx.wait_for(|stop| *stop).await;
        });
        let server = tokio::spawn(async move { server.await });
        shutdown_signal().await;
        say(format_args!("shutting down: no new requests"));
        let deadline = tokio::time::Instant::now() + settings.grace;
        let _ = tx.send(true);
        app.jobs.begin_shutdown();
        // In-flight requests and running jobs get the grace period, together.
        let _ = tokio::time::timeout_at(deadline, server).await;
        let app2 = Arc::clone(&app);
        let deadline = deadline.into_std();
        tokio::task::spawn_blocking(move || app2.jobs.finish_shutdown(deadline))
            .await
            .context("waiting for the workers")?;
        say(format_args!("stopped"));
        Ok::<u8, anyhow::Error>(0)
    })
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
