//! The job store: one SQLite file (WAL, synchronous writes) holding every job, its request and,
//! once finished, its result or error, so that a restart loses nothing: finished results stay,
//! and jobs that were queued or running when the process died are run again.

use std::path::Path;
use std::sync::{Mutex, PoisonError};
use std::time::{SystemTime, UNIX_EPOCH};

use rusqlite::{params, Connection, OptionalExtension};

/// A job's state.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Waiting for a worker.
    Queued,
    /// On a worker now.
    Running,
    /// Finished with a result.
    Succeeded,
    /// Finished without one (`error` says why).
    Failed,
    /// Cancelled by `DELETE /v1/jobs/{id}`.
    Cancelled,
}

impl State {
    /// Every state, in the order of a job's life.
    pub const ALL: [State; 5] = [
        State::Queued,
        State::Running,
        State::Succeeded,
        State::Failed,
        State::Cancelled,
    ];

    /// Its name in the store and the API.
    pub fn as_str(self) -> &'static str {
        match self {
            State::Queued => "queued",
            State::Running => "running",
            State::Succeeded => "succeeded",
            State::Failed => "failed",
            State::Cancelled => "cancelled",
        }
    }

    fn parse(s: &str) -> rusqlite::Result<Self> {
        State::ALL
            .into_iter()
            .find(|x| x.as_str() == s)
            .ok_or_else(|| {
                rusqlite::Error::InvalidColumnType(0, s.into(), rusqlite::types::Type::Text)
            })
    }

    /// Whether the job is over.
    pub fn is_final(self) -> bool {
        matches!(self, State::Succeeded | State::Failed | State::Cancelled)
    }
}

/// One job as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Its id.
    pub id: i64,
    /// Its kind (`pareto`, `solve`, ...).
    pub kind: String,
    /// The config it runs (JSON text, as validated).
    pub config: String,
    /// Pareto points, for the kinds that take them.
    pub points: Option<usize>,
    /// Its state.
    pub state: State,
    /// Progress recorded when it last changed state: (done, total).
    pub progress: (u64, u64),
    /// The result (JSON text, exactly what the CLI prints) when it succeeded.
    pub result: Option<String>,
    /// The problem (JSON text) when it failed.
    pub error: Option<String>,
    /// When it was submitted (seconds since 1970).
    pub created_s: f64,
    /// When it last changed state (seconds since 1970).
    pub updated_s: f64,
}

fn now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The store: a connection behind a mutex (calls are short: one statement each).
pub struct Store {
    conn: Mutex<Connection>,
}

const COLUMNS: &str =
    "id, kind, config, points, state, done, total, result, error, created_s, updated_s";

fn row(r: &rusqlite::Row<'_>) -> rusqlite::Result<Row> {
    let points: Option<i64> = r.get(3)?;
    let state: String = r.get(4)?;
    let done: i64 = r.get(5)?;
    let total: i64 = r.get(6)?;
    Ok(Row {
        id: r.get(0)?,
        kind: r.get(1)?,
        config: r.get(2)?,
        points: points.and_then(|p| usize::try_from(p).ok()),
        state: State::parse(&state)?,
        progress: (
            u64::try_from(done).unwrap_or(0),
            u64::try_from(total).unwrap_or(0),
        ),
        result: r.get(7)?,
        error: r.get(8)?,
        created_s: r.get(9)?,
        updated_s: r.get(10)?,
    })
}

fn to_i64(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

impl Store {
    /// Opens (or creates) the store at `path`.
    pub fn open(path: &Path) -> rusqlite::Result<Self> {
        Self::init(Connection::open(path)?)
    }

    /// A store in memory (tests).
    #[cfg(test)]
    pub fn memory() -> rusqlite::Result<Self> {
        Self::init(Connection::open_in_memory()?)
    }

    /// Runs raw SQL on the store (tests: breaking it on purpose).
    #[cfg(test)]
    pub fn execute(&self, sql: &str) -> rusqlite::Result<()> {
        self.conn().execute_batch(sql)
    }

    fn init(conn: Connection) -> rusqlite::Result<Self> {
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        conn.pragma_update(None, "journal_mode", "WAL")?;
        conn.pragma_update(None, "synchronous", "FULL")?;
        conn.execute_batch(
            "CREATE TABLE IF NOT EXISTS jobs (
                id INTEGER PRIMARY KEY AUTOINCREMENT,
                kind TEXT NOT NULL,
                config TEXT NOT NULL,
                points INTEGER,
                state TEXT NOT NULL,
                done INTEGER NOT NULL DEFAULT 0,
                total INTEGER NOT NULL DEFAULT 0,
                result TEXT,
                error TEXT,
                created_s REAL NOT NULL,
                updated_s REAL NOT NULL
            );
            CREATE INDEX IF NOT EXISTS jobs_state ON jobs (state);",
        )?;
        Ok(Self {
            conn: Mutex::new(conn),
        })
    }

    fn conn(&self) -> std::sync::MutexGuard<'_, Connection> {
        self.conn.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Whether the store answers (for `/readyz`).
    pub fn healthy(&self) -> bool {
        self.conn()
            .query_row("SELECT count(*) FROM jobs", [], |r| r.get::<_, i64>(0))
            .is_ok()
    }

    /// Records a new queued job; its id.
    pub fn insert(&self, kind: &str, config: &str, points: Option<usize>) -> rusqlite::Result<i64> {
        let c = self.conn();
        let t = now();
        c.execute(
            "INSERT INTO jobs (kind, config, points, state, created_s, updated_s)
             VALUES (?1, ?2, ?3, 'queued', ?4, ?4)",
            params![
                kind,
                config,
                points.map(|p| i64::try_from(p).unwrap_or(i64::MAX)),
                t
            ],
        )?;
        Ok(c.last_insert_rowid())
    }

    /// Removes a job (one that could not be queued).
    pub fn remove(&self, id: i64) -> rusqlite::Result<()> {
        self.conn()
            .execute("DELETE FROM jobs WHERE id = ?1", params![id])
            .map(|_| ())
    }

    /// One job.
    pub fn get(&self, id: i64) -> rusqlite::Result<Option<Row>> {
        self.conn()
            .query_row(
                &format!("SELECT {COLUMNS} FROM jobs WHERE id = ?1"),
                params![id],
                row,
            )
            .optional()
    }

    /// Every job, newest first, at most `limit`.
    pub fn list(&self, limit: usize) -> rusqlite::Result<Vec<Row>> {
        let c = self.conn();
        let mut st = c.prepare(&format!(
            "SELECT {COLUMNS} FROM jobs ORDER BY id DESC LIMIT ?1"
        ))?;
        let rows = st.query_map(params![i64::try_from(limit).unwrap_or(i64::MAX)], row)?;
        rows.collect()
    }

    /// The ids of the jobs in a state, oldest first.
    pub fn ids_in(&self, state: State) -> rusqlite::Result<Vec<i64>> {
        let c = self.conn();
        let mut st = c.prepare("SELECT id FROM jobs WHERE state = ?1 ORDER BY id")?;
        let ids = st.query_map(params![state.as_str()], |r| r.get(0))?;
        ids.collect()
    }

    /// The number of jobs in each state.
    pub fn counts(&self) -> rusqlite::Result<Vec<(State, u64)>> {
        let c = self.conn();
        let mut out = Vec::new();
        for s in State::ALL {
            let n: i64 = c.query_row(
                "SELECT count(*) FROM jobs WHERE state = ?1",
                params![s.as_str()],
                |r| r.get(0),
            )?;
            out.push((s, u64::try_from(n).unwrap_or(0)));
        }
        Ok(out)
    }

    /// Moves a job from state `from` to `to` (with progress, result and error); whether it
    /// was in `from` (false: someone else moved it first, e.g. a cancel).
    pub fn transition(
        &self,
        id: i64,
        from: State,
        to: State,
        progress: (u64, u64),
        result: Option<&str>,
        error: Option<&str>,
    ) -> rusqlite::Result<bool> {
        let n = self.conn().execute(
            "UPDATE jobs SET state = ?3, done = ?4, total = ?5, result = ?6, error = ?7,
                 updated_s = ?8
             WHERE id = ?1 AND state = ?2",
            params![
                id,
                from.as_str(),
                to.as_str(),
                to_i64(progress.0),
                to_i64(progress.1),
                result,
                error,
                now()
            ],
        )?;
        Ok(n == 1)
    }

    /// Puts every running job back in the queue (at start: the previous process died).
    pub fn requeue_running(&self) -> rusqlite::Result<usize> {
        self.conn().execute(
            "UPDATE jobs SET state = 'queued', updated_s = ?1 WHERE state = 'running'",
            params![now()],
        )
    }
}
