//! The SQLite job store: one file (WAL, synchronous writes) holding every job, its request and,
//! once finished, its error or its result in chunks, so that a restart loses nothing: finished
//! results stay, and jobs that were queued or running when the process died are run again.

use std::path::Path;
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use rusqlite::{params, Connection, OptionalExtension};

use crate::error::{StoreError, StoreResult};
use crate::store::{JobStore, Retention, Row, State, Transition, CHUNK_BYTES};

/// Seconds since 1970.
pub fn now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The store: a connection behind a mutex (calls are short: a statement or one transaction).
pub struct SqliteStore {
    conn: Mutex<Connection>,
}

const COLUMNS: &str = "id, kind, config, points, state, done, total, result_bytes, error, \
     created_s, updated_s, attempt";

fn row(r: &rusqlite::Row<'_>) -> rusqlite::Result<(Row, String)> {
    let points: Option<i64> = r.get(3)?;
    let state: String = r.get(4)?;
    let done: i64 = r.get(5)?;
    let total: i64 = r.get(6)?;
    let bytes: Option<i64> = r.get(7)?;
    Ok((
        Row {
            id: r.get(0)?,
            kind: r.get(1)?,
            config: r.get(2)?,
            points: points.and_then(|p| usize::try_from(p).ok()),
            state: State::Queued,
            progress: (
                u64::try_from(done).unwrap_or(0),
                u64::try_from(total).unwrap_or(0),
            ),
            result_bytes: bytes.and_then(|b| u64::try_from(b).ok()),
            error: r.get(8)?,
            created_s: r.get(9)?,
            updated_s: r.get(10)?,
            attempt: u32::try_from(r.get::<_, i64>(11)?).unwrap_or(u32::MAX),
        },
        state,
    ))
}

fn with_state((mut row, state): (Row, String)) -> StoreResult<Row> {
    row.state = State::parse(&state)
        .ok_or_else(|| StoreError::Corrupt(format!("job {}: unknown state `{state}`", row.id)))?;
    Ok(row)
}

fn to_i64(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

const SCHEMA: &str = "CREATE TABLE IF NOT EXISTS jobs (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        kind TEXT NOT NULL,
        config TEXT NOT NULL,
        points INTEGER,
        state TEXT NOT NULL,
        done INTEGER NOT NULL DEFAULT 0,
        total INTEGER NOT NULL DEFAULT 0,
        result_bytes INTEGER,
        error TEXT,
        created_s REAL NOT NULL,
        updated_s REAL NOT NULL,
        attempt INTEGER NOT NULL DEFAULT 0,
        owner TEXT,
        lease_until REAL
    );
    CREATE INDEX IF NOT EXISTS jobs_state ON jobs (state);
    CREATE TABLE IF NOT EXISTS results (
        job INTEGER NOT NULL,
        seq INTEGER NOT NULL,
        data BLOB NOT NULL,
        PRIMARY KEY (job, seq)
    ) WITHOUT ROWID;
    CREATE TABLE IF NOT EXISTS shards (
        job INTEGER NOT NULL,
        idx INTEGER NOT NULL,
        count INTEGER NOT NULL,
        state TEXT NOT NULL,
        attempt INTEGER NOT NULL DEFAULT 0,
        owner TEXT,
        lease_until REAL,
        result TEXT,
        PRIMARY KEY (job, idx)
    );
    CREATE INDEX IF NOT EXISTS shards_state ON shards (state, job, idx);";

impl SqliteStore {
    /// Opens (or creates) the store at `path`.
    pub fn open(path: &Path) -> StoreResult<Self> {
        Self::init(Connection::open(path)?)
    }

    /// A store in memory (tests).
    pub fn memory() -> StoreResult<Self> {
        Self::init(Connection::open_in_memory()?)
    }

    /// Runs raw SQL on the store (tests: breaking it on purpose).
    #[cfg(test)]
    pub fn execute(&self, sql: &str) -> rusqlite::Result<()> {
        self.conn().execute_batch(sql)
    }

    fn init(conn: Connection) -> StoreResult<Self> {
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        // Pages freed by removed jobs are given back to the file system after a prune (this
        // takes effect on a new file only).
        conn.pragma_update(None, "auto_vacuum", "INCREMENTAL")?;
        conn.pragma_update(None, "journal_mode", "WAL")?;
        conn.pragma_update(None, "synchronous", "FULL")?;
        // The write-ahead log is cut back to this size after a checkpoint (a large result
        // passes through it).
        conn.pragma_update(None, "journal_size_limit", 8 << 20)?;
        conn.execute_batch(SCHEMA)?;
        Self::migrate(&conn)?;
        Ok(Self {
            conn: Mutex::new(conn),
        })
    }

    /// A store written before results were kept in chunks has `jobs.result` (the whole text)
    /// and no `jobs.result_bytes`: move each result into its chunks.
    fn migrate(conn: &Connection) -> StoreResult<()> {
        let mut st = conn.prepare("SELECT name FROM pragma_table_info('jobs')")?;
        let cols: Vec<String> = st
            .query_map([], |r| r.get(0))?
            .collect::<rusqlite::Result<_>>()?;
        drop(st);
        // Columns added since the first stores, each with the definition it has in SCHEMA.
        for (col, def) in [
            ("result_bytes", "result_bytes INTEGER"),
            ("attempt", "attempt INTEGER NOT NULL DEFAULT 0"),
            ("owner", "owner TEXT"),
            ("lease_until", "lease_until REAL"),
        ] {
            if !cols.iter().any(|c| c == col) {
                conn.execute_batch(&format!("ALTER TABLE jobs ADD COLUMN {def}"))?;
            }
        }
        if cols.iter().any(|c| c == "result") {
            let ids: Vec<i64> = {
                let mut st = conn.prepare("SELECT id FROM jobs WHERE result IS NOT NULL")?;
                let ids = st.query_map([], |r| r.get(0))?;
                ids.collect::<rusqlite::Result<_>>()?
            };
            for id in ids {
                let text: String =
                    conn.query_row("SELECT result FROM jobs WHERE id = ?1", [id], |r| r.get(0))?;
                let tx = conn.unchecked_transaction()?;
                write_chunks(&tx, id, &text)?;
                tx.execute("UPDATE jobs SET result = NULL WHERE id = ?1", [id])?;
                tx.commit()?;
            }
        }
        Ok(())
    }

    pub(crate) fn conn(&self) -> std::sync::MutexGuard<'_, Connection> {
        self.conn.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Replaces job `id`'s result by `text` in chunks, and records its size.
fn write_chunks(c: &Connection, id: i64, text: &str) -> rusqlite::Result<()> {
    c.execute("DELETE FROM results WHERE job = ?1", [id])?;
    let mut st = c.prepare_cached("INSERT INTO results (job, seq, data) VALUES (?1, ?2, ?3)")?;
    for (seq, chunk) in text.as_bytes().chunks(CHUNK_BYTES).enumerate() {
        st.execute(params![id, to_i64(seq as u64), chunk])?;
    }
    c.execute(
        "UPDATE jobs SET result_bytes = ?2 WHERE id = ?1",
        params![id, to_i64(text.len() as u64)],
    )?;
    Ok(())
}

fn delete_job(c: &Connection, id: i64) -> rusqlite::Result<usize> {
    c.execute("DELETE FROM results WHERE job = ?1", [id])?;
    c.execute("DELETE FROM shards WHERE job = ?1", [id])?;
    c.execute("DELETE FROM jobs WHERE id = ?1", [id])
}

impl JobStore for SqliteStore {
    fn healthy(&self) -> bool {
        self.conn()
            .query_row("SELECT count(*) FROM jobs", [], |r| r.get::<_, i64>(0))
            .is_ok()
    }

    fn insert(&self, kind: &str, config: &str, points: Option<usize>) -> StoreResult<i64> {
        let c = self.conn();
        let t = now_s();
        c.execute(
            "INSERT INTO jobs (kind, config, points, state, created_s, updated_s)
             VALUES (?1, ?2, ?3, 'queued', ?4, ?4)",
            params![kind, config, points.map(|p| to_i64(p as u64)), t],
        )?;
        Ok(c.last_insert_rowid())
    }

    fn remove(&self, id: i64) -> StoreResult<bool> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let n = delete_job(&tx, id)?;
        tx.commit()?;
        Ok(n == 1)
    }

    fn remove_finished(&self, id: i64) -> StoreResult<Option<State>> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let state: Option<String> = tx
            .query_row("SELECT state FROM jobs WHERE id = ?1", [id], |r| r.get(0))
            .optional()?;
        let Some(state) = state else {
            return Ok(None);
        };
        let state = State::parse(&state)
            .ok_or_else(|| StoreError::Corrupt(format!("job {id}: unknown state `{state}`")))?;
        if state.is_final() {
            delete_job(&tx, id)?;
        }
        tx.commit()?;
        if state.is_final() {
            c.execute_batch("PRAGMA incremental_vacuum")?;
        }
        Ok(Some(state))
    }

    fn get(&self, id: i64) -> StoreResult<Option<Row>> {
        self.conn()
            .query_row(
                &format!("SELECT {COLUMNS} FROM jobs WHERE id = ?1"),
                params![id],
                row,
            )
            .optional()?
            .map(with_state)
            .transpose()
    }

    fn list(&self, before: Option<i64>, limit: usize) -> StoreResult<Vec<Row>> {
        let c = self.conn();
        let mut st = c.prepare(&format!(
            "SELECT {COLUMNS} FROM jobs WHERE id < ?1 ORDER BY id DESC LIMIT ?2"
        ))?;
        let rows = st.query_map(
            params![before.unwrap_or(i64::MAX), to_i64(limit as u64)],
            row,
        )?;
        rows.map(|r| with_state(r?)).collect()
    }

    fn ids_in(&self, state: State) -> StoreResult<Vec<i64>> {
        let c = self.conn();
        let mut st = c.prepare("SELECT id FROM jobs WHERE state = ?1 ORDER BY id")?;
        let ids = st.query_map(params![state.as_str()], |r| r.get(0))?;
        Ok(ids.collect::<rusqlite::Result<_>>()?)
    }

    fn counts(&self) -> StoreResult<Vec<(State, u64)>> {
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

    fn transition(&self, id: i64, t: Transition<'_>) -> StoreResult<bool> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let n = tx.execute(
            "UPDATE jobs SET state = ?3, done = ?4, total = ?5, error = ?6, result_bytes = NULL,
                 updated_s = ?7,
                 owner = CASE WHEN ?3 = 'running' THEN owner END,
                 lease_until = CASE WHEN ?3 = 'running' THEN lease_until END
             WHERE id = ?1 AND state = ?2 AND (?8 IS NULL OR attempt = ?8)",
            params![
                id,
                t.from.as_str(),
                t.to.as_str(),
                to_i64(t.progress.0),
                to_i64(t.progress.1),
                t.error,
                now_s(),
                t.attempt
            ],
        )?;
        if n == 1 {
            match t.result {
                Some(text) => write_chunks(&tx, id, text)?,
                None => {
                    tx.execute("DELETE FROM results WHERE job = ?1", [id])?;
                }
            }
        }
        tx.commit()?;
        Ok(n == 1)
    }

    fn result_chunk(&self, id: i64, index: u64) -> StoreResult<Option<Vec<u8>>> {
        Ok(self
            .conn()
            .query_row(
                "SELECT data FROM results WHERE job = ?1 AND seq = ?2",
                params![id, to_i64(index)],
                |r| r.get(0),
            )
            .optional()?)
    }

    fn claim(&self, id: Option<i64>, owner: &str, lease: Duration) -> StoreResult<Option<Row>> {
        let t = now_s();
        self.conn()
            .query_row(
                &format!(
                    "UPDATE jobs SET state = 'running', attempt = attempt + 1, owner = ?1,
                         lease_until = ?2, done = 0, total = 0, updated_s = ?3
                     WHERE id = (SELECT id FROM jobs WHERE state = 'queued'
                                 AND (?4 IS NULL OR id = ?4)
                                 AND NOT EXISTS (SELECT 1 FROM shards WHERE job = jobs.id)
                                 ORDER BY id LIMIT 1)
                     RETURNING {COLUMNS}"
                ),
                params![owner, t + lease.as_secs_f64(), t, id],
                row,
            )
            .optional()?
            .map(with_state)
            .transpose()
    }

    fn heartbeat(
        &self,
        id: i64,
        attempt: u32,
        progress: (u64, u64),
        lease: Duration,
    ) -> StoreResult<bool> {
        let n = self.conn().execute(
            "UPDATE jobs SET lease_until = ?3, done = ?4, total = ?5
             WHERE id = ?1 AND attempt = ?2 AND state = 'running'",
            params![
                id,
                attempt,
                now_s() + lease.as_secs_f64(),
                to_i64(progress.0),
                to_i64(progress.1)
            ],
        )?;
        Ok(n == 1)
    }

    fn expire_leases(&self, now: f64) -> StoreResult<usize> {
        Ok(self.conn().execute(
            "UPDATE jobs SET state = 'queued', owner = NULL, lease_until = NULL, updated_s = ?1
             WHERE state = 'running' AND lease_until < ?1",
            params![now],
        )?)
    }

    fn requeue_running(&self) -> StoreResult<usize> {
        Ok(self.conn().execute(
            "UPDATE jobs SET state = 'queued', owner = NULL, lease_until = NULL, updated_s = ?1
             WHERE state = 'running'",
            params![now_s()],
        )?)
    }

    fn prune(&self, keep: Retention, now: f64) -> StoreResult<usize> {
        const FINAL: &str = "state IN ('succeeded', 'failed', 'cancelled')";
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let mut doomed: Vec<i64> = Vec::new();
        if let Some(age) = keep.age {
            let mut st = tx.prepare(&format!(
                "SELECT id FROM jobs WHERE {FINAL} AND updated_s < ?1"
            ))?;
            let ids = st.query_map([now - age.as_secs_f64()], |r| r.get(0))?;
            doomed.extend(ids.collect::<rusqlite::Result<Vec<i64>>>()?);
        }
        if let Some(count) = keep.count {
            let mut st = tx.prepare(&format!(
                "SELECT id FROM jobs WHERE {FINAL} ORDER BY id DESC LIMIT -1 OFFSET ?1"
            ))?;
            let ids = st.query_map([to_i64(count)], |r| r.get(0))?;
            doomed.extend(ids.collect::<rusqlite::Result<Vec<i64>>>()?);
        }
        doomed.sort_unstable();
        doomed.dedup();
        for &id in &doomed {
            delete_job(&tx, id)?;
        }
        tx.commit()?;
        if !doomed.is_empty() {
            c.execute_batch("PRAGMA incremental_vacuum")?;
        }
        Ok(doomed.len())
    }
}
