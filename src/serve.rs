//! `tether-opt serve`: the flags, read into `tether_serve::Options` (the service itself is the
//! tether-serve crate). The figure of a solve is the one `tether-opt solve --plot` draws.

use std::net::SocketAddr;
use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::time::Duration;

use tether_serve::{Limits, Options, Retention, ServeError, StoreAt};

use crate::exit::{say, Exit};

const D: Limits = Limits::DEFAULT;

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
    /// Where jobs and their results are kept: a SQLite file (one process), or a PostgreSQL
    /// database `postgres://user:password@host:port/db` shared by replicas (alternative: the
    /// `TETHER_OPT_STORE` environment variable; default `jobs.sqlite`).
    #[arg(long)]
    pub store: Option<String>,
    /// A file holding the bearer token every `/v1` route then requires (alternative: the
    /// `TETHER_OPT_TOKEN` environment variable).
    #[arg(long)]
    pub token_file: Option<PathBuf>,
    /// Time limit of a synchronous request, in seconds (past it: 504, the work is cancelled).
    #[arg(long, default_value_t = D.time_limit.as_secs_f64())]
    pub time_limit: f64,
    /// Largest request body, in bytes (past it: 413).
    #[arg(long, default_value_t = D.body_limit)]
    pub body_limit: usize,
    /// Seconds running jobs may take to finish on SIGTERM/SIGINT before they are cancelled and
    /// queued again for the next start.
    #[arg(long, default_value_t = D.grace.as_secs_f64())]
    pub grace: f64,
    /// Seconds a client may take to send a request's head (past it: 408).
    #[arg(long, default_value_t = D.header_timeout.as_secs_f64())]
    pub header_timeout: f64,
    /// Seconds a client may take to send a request's body (past it: 408).
    #[arg(long, default_value_t = D.body_timeout.as_secs_f64())]
    pub body_timeout: f64,
    /// Connections served at once; one more is answered 503.
    #[arg(long, default_value_t = D.max_connections)]
    pub max_connections: usize,
    /// Largest result one job may keep, in bytes (past it: 422 at submission when the config
    /// shows it, else the job fails).
    #[arg(long, default_value_t = D.jobs.result_bytes)]
    pub result_limit: usize,
    /// Which finished jobs are kept: a count (`1000`), an age (`30m`, `12h`, `7d`), both
    /// (`1000,7d`), or `all`.
    #[arg(long, default_value = "1000,30d")]
    pub keep_jobs: String,
}

fn seconds(flag: &str, v: f64) -> Result<Duration, Exit> {
    Duration::try_from_secs_f64(v)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| Exit::input(format!("{flag} {v}: must be a positive number of seconds")))
}

fn at_least_one(flag: &str, v: usize) -> Result<NonZeroUsize, Exit> {
    NonZeroUsize::new(v).ok_or_else(|| Exit::input(format!("{flag} 0: must be at least 1")))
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

/// The store from `--store`, else `TETHER_OPT_STORE`, else `jobs.sqlite`.
fn store(args: &Args) -> Result<StoreAt, Exit> {
    let given = match &args.store {
        Some(s) => Some(("--store", s.clone())),
        None => std::env::var("TETHER_OPT_STORE")
            .ok()
            .map(|s| ("TETHER_OPT_STORE", s)),
    };
    match given {
        Some((from, s)) if s.trim().is_empty() => Err(Exit::input(format!("{from} is empty"))),
        Some((_, s)) => Ok(StoreAt::parse(s.trim())),
        None => Ok(StoreAt::Sqlite(PathBuf::from("jobs.sqlite"))),
    }
}

/// The figure `tether-opt solve --plot` draws, as SVG.
fn solve_figure(cfg: &tether_api::Config, r: &tether_api::SolveResponse) -> Result<String, String> {
    tether_plot::solve_svg(cfg, r).map_err(|e| format!("plot: {e}"))
}

fn options(args: &Args) -> Result<Options, Exit> {
    let keep = Retention::parse(&args.keep_jobs)
        .map_err(|m| Exit::input(format!("--keep-jobs {}: {m}", args.keep_jobs)))?;
    let limits = Limits {
        time_limit: seconds("--time-limit", args.time_limit)?,
        body_limit: args.body_limit,
        grace: seconds("--grace", args.grace)?,
        header_timeout: seconds("--header-timeout", args.header_timeout)?,
        body_timeout: seconds("--body-timeout", args.body_timeout)?,
        max_connections: at_least_one("--max-connections", args.max_connections)?.get(),
        jobs: tether_serve::JobLimits {
            result_bytes: at_least_one("--result-limit", args.result_limit)?.get(),
            keep,
        },
        ..D
    };
    let queue = at_least_one("--queue", args.queue)?;
    let workers = match args.workers {
        Some(n) => at_least_one("--workers", n)?,
        None => std::thread::available_parallelism().unwrap_or(NonZeroUsize::MIN.saturating_add(1)),
    };
    Ok(Options {
        addr: args.addr,
        workers,
        queue,
        store: store(args)?,
        token: token(args)?,
        limits,
        solve_figure,
        log: |line| say(line),
    })
}

/// Runs the server until SIGTERM or SIGINT; the exit code.
pub fn run(args: &Args) -> anyhow::Result<u8> {
    let o = options(args)?;
    tether_serve::serve(o).map_err(|e| {
        let message = match &e {
            ServeError::Store { store, source } => format!("--store {store}: {source}"),
            ServeError::Bind { addr, source } => format!("--addr {addr}: {source}"),
            other => other.to_string(),
        };
        if e.is_invalid_input() {
            Exit::input(message)
        } else {
            Exit::failed(message)
        }
    })?;
    Ok(0)
}
