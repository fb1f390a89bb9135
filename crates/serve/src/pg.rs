//! The PostgreSQL job store: the same jobs and chunked results as the SQLite store, in a
//! database that any number of replicas share. A replica claims a queued job with
//! `FOR UPDATE SKIP LOCKED` (two replicas never claim the same attempt, and neither waits for
//! the other), holds it under a lease it renews, and records its end only while its attempt
//! holds it. The schema is created or brought up to date at start (under an advisory lock, so
//! replicas starting together do not race); connections come from a pool.
//!
//! TLS: rustls, with libpq's `sslmode` (`disable`, `prefer`, `require`, `verify-ca`,
//! `verify-full`) and `sslrootcert` read from the URL ([`crate::pg_tls`]).

use std::str::FromStr;
use std::time::Duration;

use postgres::types::{ToSql, Type};
use postgres::Client;
use r2d2_postgres::PostgresConnectionManager;
use tokio_postgres_rustls::MakeRustlsConnect;

use crate::error::{StoreError, StoreResult};
use crate::sqlite::now_s;
use crate::store::{JobStore, Retention, Row, State, Transition, CHUNK_BYTES};

/// How long a call waits for a pooled connection before it fails (the service answers 503).
const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// The migrations, in order; each runs once, in one transaction (its number is kept in
/// `tether_schema`).
const MIGRATIONS: &[&str] = &[
    "CREATE TABLE jobs (
        id BIGSERIAL PRIMARY KEY,
        kind TEXT NOT NULL,
        config TEXT NOT NULL,
        points BIGINT,
        state TEXT NOT NULL,
        done BIGINT NOT NULL DEFAULT 0,
        total BIGINT NOT NULL DEFAULT 0,
        result_bytes BIGINT,
        error TEXT,
        created_s DOUBLE PRECISION NOT NULL,
        updated_s DOUBLE PRECISION NOT NULL,
        attempt INTEGER NOT NULL DEFAULT 0,
        owner TEXT,
        lease_until DOUBLE PRECISION
    );
    CREATE INDEX jobs_state ON jobs (state, id);
    CREATE TABLE results (
        job BIGINT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
        seq BIGINT NOT NULL,
        data BYTEA NOT NULL,
        PRIMARY KEY (job, seq)
    );",
    // The shards of split jobs (crate::pg_shards), removed with their job.
    "CREATE TABLE shards (
        job BIGINT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
        idx INTEGER NOT NULL,
        count INTEGER NOT NULL,
        state TEXT NOT NULL,
        attempt INTEGER NOT NULL DEFAULT 0,
        owner TEXT,
        lease_until DOUBLE PRECISION,
        result TEXT,
        PRIMARY KEY (job, idx)
    );
    CREATE INDEX shards_state ON shards (state, job, idx);",
    // Shard documents and result chunks compressed with lz4 instead of pglz: pglz took about
    // 20 ms of the 23 ms a 2000-sample shard's commit (1.15 MB) cost (docs/performance.md,
    // "The job store's cost per job"). A server without lz4 (before PostgreSQL 14, or built
    // without it) keeps them uncompressed instead, which costs disk, not time.
    "DO $$
     BEGIN
         EXECUTE 'ALTER TABLE shards ALTER COLUMN result SET COMPRESSION lz4';
         EXECUTE 'ALTER TABLE results ALTER COLUMN data SET COMPRESSION lz4';
     EXCEPTION WHEN OTHERS THEN
         ALTER TABLE shards ALTER COLUMN result SET STORAGE EXTERNAL;
         ALTER TABLE results ALTER COLUMN data SET STORAGE EXTERNAL;
     END $$;",
];

const COLUMNS: &str = "id, kind, config, points, state, done, total, result_bytes, error, \
     created_s, updated_s, attempt";

const FINAL: &str = "state IN ('succeeded', 'failed', 'cancelled')";

type Pool = r2d2::Pool<Manager>;

/// The pool's connections: those of `r2d2_postgres`, with every cause of a failure to
/// connect in its message (the pool keeps only a message: "error performing TLS handshake"
/// alone would not say that the certificate was refused, or why).
pub(crate) struct Manager(PostgresConnectionManager<MakeRustlsConnect>);

/// A connection that failed, told with its causes.
#[derive(Debug)]
pub(crate) struct ConnectError(postgres::Error);

impl std::fmt::Display for ConnectError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)?;
        let mut cause = std::error::Error::source(&self.0);
        while let Some(c) = cause {
            write!(f, ": {c}")?;
            cause = c.source();
        }
        Ok(())
    }
}

impl std::error::Error for ConnectError {}

impl r2d2::ManageConnection for Manager {
    type Connection = Client;
    type Error = ConnectError;

    fn connect(&self) -> Result<Client, ConnectError> {
        self.0.connect().map_err(ConnectError)
    }

    fn is_valid(&self, c: &mut Client) -> Result<(), ConnectError> {
        self.0.is_valid(c).map_err(ConnectError)
    }

    fn has_broken(&self, c: &mut Client) -> bool {
        self.0.has_broken(c)
    }
}

/// The store: a pool of connections to one database.
pub struct PgStore {
    /// Always present; taken only by `drop`.
    pool: Option<Pool>,
}

impl Drop for PgStore {
    /// The pool's clients close their connections with a blocking call, which panics on a
    /// thread that drives the async runtime (where the server lets go of its store at
    /// shutdown): the pool is dropped on a thread of its own.
    fn drop(&mut self) {
        if let Some(pool) = self.pool.take() {
            let _ = std::thread::spawn(move || drop(pool)).join();
        }
    }
}

fn to_i64(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

fn row(r: &postgres::Row) -> StoreResult<Row> {
    let id: i64 = r.try_get(0)?;
    let state: String = r.try_get(4)?;
    let points: Option<i64> = r.try_get(3)?;
    let done: i64 = r.try_get(5)?;
    let total: i64 = r.try_get(6)?;
    let bytes: Option<i64> = r.try_get(7)?;
    let attempt: i32 = r.try_get(11)?;
    Ok(Row {
        id,
        kind: r.try_get(1)?,
        config: r.try_get(2)?,
        points: points.and_then(|p| usize::try_from(p).ok()),
        state: State::parse(&state)
            .ok_or_else(|| StoreError::Corrupt(format!("job {id}: unknown state `{state}`")))?,
        progress: (
            u64::try_from(done).unwrap_or(0),
            u64::try_from(total).unwrap_or(0),
        ),
        result_bytes: bytes.and_then(|b| u64::try_from(b).ok()),
        error: r.try_get(8)?,
        created_s: r.try_get(9)?,
        updated_s: r.try_get(10)?,
        attempt: u32::try_from(attempt).unwrap_or(0),
    })
}

/// `url` with its password, if any, replaced by `***` (for messages and logs).
pub fn redact(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else {
        return url.to_string();
    };
    let end = rest.find(['/', '?']).unwrap_or(rest.len());
    let (authority, tail) = rest.split_at(end);
    match authority.rsplit_once('@') {
        Some((user, host)) if user.contains(':') => {
            let name = user.split_once(':').map_or(user, |(n, _)| n);
            format!("{scheme}://{name}:***@{host}{tail}")
        }
        _ => url.to_string(),
    }
}

impl PgStore {
    /// Connects to the database at `url` (`postgres://user:password@host:port/db`, or with
    /// `?host=/run/postgresql` for a Unix socket; `sslmode` and `sslrootcert` as libpq reads
    /// them, docs/service.md) with at most `connections` connections, and
    /// brings its schema up to date.
    pub fn connect(url: &str, connections: u32) -> StoreResult<Self> {
        let (url, verify) = crate::pg_tls::split(url)?;
        let config = postgres::Config::from_str(&url).map_err(StoreError::Url)?;
        let tls = crate::pg_tls::connector(&verify)?;
        let manager = Manager(PostgresConnectionManager::new(config, tls));
        let pool = r2d2::Pool::builder()
            .max_size(connections.max(1))
            .min_idle(Some(1))
            // A broken connection is found by the failed call (and then dropped): no test
            // query before every call.
            .test_on_check_out(false)
            .connection_timeout(CONNECT_TIMEOUT)
            .build(manager)?;
        let store = Self { pool: Some(pool) };
        store.migrate()?;
        Ok(store)
    }

    pub(crate) fn client(&self) -> StoreResult<r2d2::PooledConnection<Manager>> {
        match &self.pool {
            Some(pool) => Ok(pool.get()?),
            None => Err(StoreError::Closed),
        }
    }

    /// Applies the migrations this database has not had yet.
    fn migrate(&self) -> StoreResult<()> {
        let mut c = self.client()?;
        let mut tx = c.transaction()?;
        // One replica migrates at a time; the others then find nothing left to do.
        tx.execute("SELECT pg_advisory_xact_lock(7265746865)", &[])?;
        tx.batch_execute("CREATE TABLE IF NOT EXISTS tether_schema (version INTEGER NOT NULL)")?;
        let done: i64 = tx
            .query_one("SELECT count(*) FROM tether_schema", &[])?
            .try_get(0)?;
        for (i, sql) in MIGRATIONS
            .iter()
            .enumerate()
            .skip(usize::try_from(done).unwrap_or(0))
        {
            tx.batch_execute(sql)?;
            let version = i32::try_from(i + 1).unwrap_or(i32::MAX);
            tx.execute(
                "INSERT INTO tether_schema (version) VALUES ($1)",
                &[&version],
            )?;
        }
        tx.commit()?;
        Ok(())
    }

    /// Runs raw SQL on the store (tests: emptying it between suites).
    pub fn execute(&self, sql: &str) -> StoreResult<()> {
        Ok(self.client()?.batch_execute(sql)?)
    }
}

fn ids(c: &mut Client, sql: &str, params: &[&(dyn ToSql + Sync)]) -> StoreResult<Vec<i64>> {
    c.query(sql, params)?
        .iter()
        .map(|r| Ok(r.try_get(0)?))
        .collect()
}

impl JobStore for PgStore {
    fn healthy(&self) -> bool {
        self.client()
            .and_then(|mut c| Ok(c.simple_query("SELECT 1")?))
            .is_ok()
    }

    fn insert(&self, kind: &str, config: &str, points: Option<usize>) -> StoreResult<i64> {
        let t = now_s();
        let points = points.map(|p| to_i64(p as u64));
        Ok(self
            .client()?
            .query_one(
                "INSERT INTO jobs (kind, config, points, state, created_s, updated_s)
                 VALUES ($1, $2, $3, 'queued', $4, $4) RETURNING id",
                &[&kind, &config, &points, &t],
            )?
            .try_get(0)?)
    }

    fn remove(&self, id: i64) -> StoreResult<bool> {
        Ok(self
            .client()?
            .execute("DELETE FROM jobs WHERE id = $1", &[&id])?
            == 1)
    }

    fn remove_finished(&self, id: i64) -> StoreResult<Option<State>> {
        let mut c = self.client()?;
        let mut tx = c.transaction()?;
        let Some(r) = tx.query_opt("SELECT state FROM jobs WHERE id = $1 FOR UPDATE", &[&id])?
        else {
            return Ok(None);
        };
        let state: String = r.try_get(0)?;
        let state = State::parse(&state)
            .ok_or_else(|| StoreError::Corrupt(format!("job {id}: unknown state `{state}`")))?;
        if state.is_final() {
            tx.execute("DELETE FROM jobs WHERE id = $1", &[&id])?;
        }
        tx.commit()?;
        Ok(Some(state))
    }

    fn get(&self, id: i64) -> StoreResult<Option<Row>> {
        self.client()?
            .query_opt(&format!("SELECT {COLUMNS} FROM jobs WHERE id = $1"), &[&id])?
            .as_ref()
            .map(row)
            .transpose()
    }

    fn list(&self, before: Option<i64>, limit: usize) -> StoreResult<Vec<Row>> {
        let before = before.unwrap_or(i64::MAX);
        let limit = to_i64(limit as u64);
        self.client()?
            .query(
                &format!("SELECT {COLUMNS} FROM jobs WHERE id < $1 ORDER BY id DESC LIMIT $2"),
                &[&before, &limit],
            )?
            .iter()
            .map(row)
            .collect()
    }

    fn ids_in(&self, state: State) -> StoreResult<Vec<i64>> {
        ids(
            &mut *self.client()?,
            "SELECT id FROM jobs WHERE state = $1 ORDER BY id",
            &[&state.as_str()],
        )
    }

    fn counts(&self) -> StoreResult<Vec<(State, u64)>> {
        let rows = self
            .client()?
            .query("SELECT state, count(*) FROM jobs GROUP BY state", &[])?;
        let mut out: Vec<(State, u64)> = State::ALL.iter().map(|s| (*s, 0)).collect();
        for r in rows {
            let name: String = r.try_get(0)?;
            let n: i64 = r.try_get(1)?;
            let state = State::parse(&name)
                .ok_or_else(|| StoreError::Corrupt(format!("unknown state `{name}`")))?;
            if let Some(slot) = out.iter_mut().find(|(s, _)| *s == state) {
                slot.1 = u64::try_from(n).unwrap_or(0);
            }
        }
        Ok(out)
    }

    fn transition(&self, id: i64, t: Transition<'_>) -> StoreResult<bool> {
        // One statement (atomic by itself), sent with its types in one round trip: the move,
        // the old result's removal and the new result's chunks.
        let attempt = t.attempt.map(|a| i32::try_from(a).unwrap_or(i32::MAX));
        let chunks: Vec<&[u8]> = t
            .result
            .map(|r| r.as_bytes().chunks(CHUNK_BYTES).collect())
            .unwrap_or_default();
        let bytes = t.result.map(|r| to_i64(r.len() as u64));
        let row = self.client()?.query_typed_one(
            "WITH moved AS (
                 UPDATE jobs SET state = $3, done = $4, total = $5, error = $6,
                     result_bytes = $9, updated_s = $7,
                     owner = CASE WHEN $3 = 'running' THEN owner END,
                     lease_until = CASE WHEN $3 = 'running' THEN lease_until END
                 WHERE id = $1 AND state = $2 AND ($8::INTEGER IS NULL OR attempt = $8)
                 RETURNING id),
             gone AS (DELETE FROM results WHERE job IN (SELECT id FROM moved)),
             put AS (INSERT INTO results (job, seq, data)
                 SELECT m.id, c.seq - 1, c.data FROM moved m,
                     unnest($10::BYTEA[]) WITH ORDINALITY AS c(data, seq))
             SELECT count(*) FROM moved",
            &[
                (&id, Type::INT8),
                (&t.from.as_str(), Type::TEXT),
                (&t.to.as_str(), Type::TEXT),
                (&to_i64(t.progress.0), Type::INT8),
                (&to_i64(t.progress.1), Type::INT8),
                (&t.error, Type::TEXT),
                (&now_s(), Type::FLOAT8),
                (&attempt, Type::INT4),
                (&bytes, Type::INT8),
                (&chunks, Type::BYTEA_ARRAY),
            ],
        )?;
        let n: i64 = row.try_get(0)?;
        Ok(n == 1)
    }

    fn claim(&self, id: Option<i64>, owner: &str, lease: Duration) -> StoreResult<Option<Row>> {
        let t = now_s();
        let until = t + lease.as_secs_f64();
        self.client()?
            .query_typed_opt(
                &format!(
                    "UPDATE jobs SET state = 'running', attempt = attempt + 1, owner = $1,
                         lease_until = $2, done = 0, total = 0, updated_s = $3
                     WHERE id = (SELECT id FROM jobs WHERE state = 'queued'
                                 AND ($4::BIGINT IS NULL OR id = $4)
                                 AND NOT EXISTS (SELECT 1 FROM shards WHERE job = jobs.id)
                                 ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED)
                     RETURNING {COLUMNS}"
                ),
                &[
                    (&owner, Type::TEXT),
                    (&until, Type::FLOAT8),
                    (&t, Type::FLOAT8),
                    (&id, Type::INT8),
                ],
            )?
            .as_ref()
            .map(row)
            .transpose()
    }

    fn heartbeat(
        &self,
        id: i64,
        attempt: u32,
        progress: (u64, u64),
        lease: Duration,
    ) -> StoreResult<bool> {
        let attempt = i32::try_from(attempt).unwrap_or(i32::MAX);
        let rows = self.client()?.query_typed(
            "UPDATE jobs SET lease_until = $3, done = $4, total = $5
             WHERE id = $1 AND attempt = $2 AND state = 'running' RETURNING id",
            &[
                (&id, Type::INT8),
                (&attempt, Type::INT4),
                (&(now_s() + lease.as_secs_f64()), Type::FLOAT8),
                (&to_i64(progress.0), Type::INT8),
                (&to_i64(progress.1), Type::INT8),
            ],
        )?;
        Ok(rows.len() == 1)
    }

    fn expire_leases(&self, now: f64) -> StoreResult<usize> {
        let n = self.client()?.execute(
            "UPDATE jobs SET state = 'queued', owner = NULL, lease_until = NULL, updated_s = $1
             WHERE state = 'running' AND lease_until < $1",
            &[&now],
        )?;
        Ok(usize::try_from(n).unwrap_or(usize::MAX))
    }

    fn result_chunk(&self, id: i64, index: u64) -> StoreResult<Option<Vec<u8>>> {
        self.client()?
            .query_opt(
                "SELECT data FROM results WHERE job = $1 AND seq = $2",
                &[&id, &to_i64(index)],
            )?
            .map(|r| Ok(r.try_get(0)?))
            .transpose()
    }

    fn requeue_running(&self) -> StoreResult<usize> {
        // Other replicas may be running jobs now: only the leases that ended are taken back.
        self.expire_leases(now_s())
    }

    fn prune(&self, keep: Retention, now: f64) -> StoreResult<usize> {
        let mut c = self.client()?;
        let mut doomed: Vec<i64> = Vec::new();
        if let Some(age) = keep.age {
            let before = now - age.as_secs_f64();
            doomed.extend(ids(
                &mut c,
                &format!("SELECT id FROM jobs WHERE {FINAL} AND updated_s < $1"),
                &[&before],
            )?);
        }
        if let Some(count) = keep.count {
            doomed.extend(ids(
                &mut c,
                &format!("SELECT id FROM jobs WHERE {FINAL} ORDER BY id DESC OFFSET $1"),
                &[&to_i64(count)],
            )?);
        }
        doomed.sort_unstable();
        doomed.dedup();
        if doomed.is_empty() {
            return Ok(0);
        }
        let n = c.execute(
            &format!("DELETE FROM jobs WHERE id = ANY($1) AND {FINAL}"),
            &[&doomed],
        )?;
        Ok(usize::try_from(n).unwrap_or(usize::MAX))
    }
}
