//! What a front end gives the service: where to listen and keep jobs, its limits, the figure
//! of a solve and where operator lines go. Every default is written here once
//! ([`Limits::DEFAULT`]); the CLI's flags take theirs from it.

use std::net::SocketAddr;
use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::time::Duration;

use crate::store::Retention;

/// Draws the figure of a solve as an SVG document (`POST /v1/solve?plot=svg`, the page), or
/// says why it cannot.
pub type SolveFigure =
    fn(&tether_api::Config, &tether_api::SolveResponse) -> Result<String, String>;

/// Where the service's lines for its operator go (the CLI prefixes them `tether-opt: `).
pub type Log = fn(std::fmt::Arguments<'_>);

/// The service's bounds on requests, connections and jobs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// How long a synchronous request may compute (then 504 and the work is cancelled).
    pub time_limit: Duration,
    /// The largest request body, bytes (then 413).
    pub body_limit: usize,
    /// How long running jobs and requests get on SIGTERM/SIGINT.
    pub grace: Duration,
    /// How long a client may take to send a request's head (request line and headers),
    /// from the connection's start (then 408 and the connection is closed).
    pub header_timeout: Duration,
    /// How long a client may take to send a request's body once its head is read (then 408).
    pub body_timeout: Duration,
    /// The most connections served at once; one more is answered 503 and closed.
    pub max_connections: usize,
    /// The longest request line (method, path and query), bytes (then 414).
    pub max_uri_bytes: usize,
    /// The largest request head, bytes (then 431).
    pub max_head_bytes: usize,
    /// What the store keeps of jobs.
    pub jobs: JobLimits,
}

impl Limits {
    /// The defaults (docs/service.md, docs/limits.md).
    pub const DEFAULT: Limits = Limits {
        time_limit: Duration::from_secs(30),
        body_limit: 1 << 20,
        grace: Duration::from_secs(10),
        header_timeout: Duration::from_secs(10),
        body_timeout: Duration::from_secs(30),
        max_connections: 256,
        max_uri_bytes: 8 * 1024,
        max_head_bytes: 64 * 1024,
        jobs: JobLimits {
            result_bytes: 32 << 20,
            keep: Retention::DEFAULT,
        },
    };
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What the store keeps of jobs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JobLimits {
    /// The largest result one job may keep, bytes (`--result-limit`).
    pub result_bytes: usize,
    /// Which finished jobs are kept (`--keep-jobs`).
    pub keep: Retention,
}

/// Where the service keeps its jobs (`--store`, `TETHER_OPT_STORE`).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum StoreAt {
    /// A SQLite file, for one process.
    Sqlite(PathBuf),
    /// A PostgreSQL database (`postgres://…` or `postgresql://…`), shared by replicas.
    Postgres(String),
}

impl StoreAt {
    /// Reads `--store`: a `postgres://` or `postgresql://` URL names a database, anything
    /// else a SQLite file.
    pub fn parse(s: &str) -> Self {
        if s.starts_with("postgres://") || s.starts_with("postgresql://") {
            StoreAt::Postgres(s.to_string())
        } else {
            StoreAt::Sqlite(PathBuf::from(s))
        }
    }

    /// How messages name it: the file, or the URL without its password.
    pub fn display(&self) -> String {
        match self {
            StoreAt::Sqlite(p) => p.display().to_string(),
            StoreAt::Postgres(url) => crate::pg::redact(url),
        }
    }
}

/// Everything [`crate::serve`] needs.
#[derive(Debug, Clone)]
pub struct Options {
    /// The address to listen on.
    pub addr: SocketAddr,
    /// Worker threads for CPU work.
    pub workers: NonZeroUsize,
    /// Tasks that may wait for a worker (past it: 503).
    pub queue: NonZeroUsize,
    /// Where jobs are kept.
    pub store: StoreAt,
    /// The bearer token every `/v1` route requires, if any.
    pub token: Option<Vec<u8>>,
    /// The bounds.
    pub limits: Limits,
    /// Draws a solve's figure.
    pub solve_figure: SolveFigure,
    /// Lines for the operator.
    pub log: Log,
}
