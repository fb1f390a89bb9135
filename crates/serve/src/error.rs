//! The service's errors: what can stop it from starting or serving (bad options, a store that
//! does not open, an address it cannot bind) and what a job store call can fail with.

use std::net::SocketAddr;

use thiserror::Error;

/// Why the service could not start or stopped with an error.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ServeError {
    /// An option is out of its range (the front end names its flag).
    #[error("{option}: {message}")]
    Option {
        /// The option (the CLI names it as its flag, `--keep-jobs`).
        option: &'static str,
        /// What is wrong with its value.
        message: String,
    },
    /// The job store did not open.
    #[error("store {store}: {source}")]
    Store {
        /// The store as given: a file, or a database's URL without its password.
        store: String,
        /// Why.
        source: StoreError,
    },
    /// The address could not be bound.
    #[error("address {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// The async runtime or a worker thread did not start, or the server failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// Jobs left by a previous process could not be queued again.
    #[error("recovering unfinished jobs: {0}")]
    Recover(StoreError),
}

impl ServeError {
    /// Whether the error is invalid input (an option) rather than a failure to run.
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            Self::Option { .. }
                | Self::Store {
                    source: StoreError::Url(_) | StoreError::Tls(_),
                    ..
                }
        )
    }
}

/// A job store call that failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum StoreError {
    /// The SQLite store.
    #[error(transparent)]
    Sqlite(#[from] rusqlite::Error),
    /// The PostgreSQL store's URL does not read (invalid input, not a failure to connect).
    #[error("PostgreSQL: {0}")]
    Url(#[source] postgres::Error),
    /// The PostgreSQL store's TLS options do not read or its root certificates do not load
    /// (invalid input, not a failure to connect).
    #[error("PostgreSQL TLS: {0}")]
    Tls(String),
    /// The PostgreSQL store: a statement failed or the connection broke.
    #[error("PostgreSQL: {0}")]
    Postgres(#[from] postgres::Error),
    /// The PostgreSQL store: no connection within the pool's time limit (the database is
    /// unreachable or every connection is busy).
    #[error("PostgreSQL: no connection: {0}")]
    Pool(#[from] r2d2::Error),
    /// A row the store holds does not read back (a state name it does not know).
    #[error("corrupt row: {0}")]
    Corrupt(String),
    /// The store was called while it was being closed.
    #[error("the store is closed")]
    Closed,
}

/// A store call's result.
pub type StoreResult<T> = std::result::Result<T, StoreError>;
