//! The job store as an interface: what the service keeps of a job (its request, state,
//! progress, error and result) and the calls it makes on it. Two implementations:
//! [`crate::SqliteStore`] (one process, one file) and [`crate::PgStore`] (PostgreSQL, shared
//! by any number of replicas).
//!
//! A job is run under a claim: [`JobStore::claim`] moves it from `queued` to `running` with a
//! new attempt number and a lease that its runner renews ([`JobStore::heartbeat`]); a lease
//! not renewed in time expires ([`JobStore::expire_leases`]) and the job is queued again for
//! any replica. Its end is recorded only by the attempt that holds it ([`Transition::attempt`]),
//! so a result is committed once however often the job ran.
//!
//! A result is kept as a sequence of chunks of at most [`CHUNK_BYTES`] and read back one
//! chunk at a time, so answering `GET /v1/jobs/{id}/result` never holds a whole result in
//! memory.
//!
//! A job split into shards (docs/service.md, "Shards") is a row of `jobs` (its request,
//! state, progress, result) and one row per shard in `shards`, reached by [`ShardStore`],
//! which every store is. The job itself is never claimed whole; its shards are, each with the
//! lease, heartbeat and attempt of a job ([`ShardStore::claim_shard`]), and its progress
//! counts its committed shards. A shard's result is committed once, by the attempt that holds
//! it ([`ShardStore::commit_shard`]). Once every shard is committed one runner claims the
//! merge ([`ShardStore::claim_merge`]: a new attempt on the job, with a lease) and records the
//! job's end with [`JobStore::transition`] under that attempt, so the merged result too is
//! committed once. Cancelling or failing the job ends every shard not done
//! ([`ShardStore::end_sharded`]).

use std::time::Duration;

use crate::error::StoreResult;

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
    /// Cancelled by `POST /v1/jobs/{id}/cancel`.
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

    /// The state named `s`.
    pub fn parse(s: &str) -> Option<Self> {
        State::ALL.into_iter().find(|x| x.as_str() == s)
    }

    /// Whether the job is over.
    pub fn is_final(self) -> bool {
        matches!(self, State::Succeeded | State::Failed | State::Cancelled)
    }
}

/// One job as stored, without its result (see [`JobStore::result_chunk`]).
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
    /// Progress recorded at its last transition (live progress is kept in memory).
    pub progress: (u64, u64),
    /// The size of its result in bytes, once it succeeded.
    pub result_bytes: Option<u64>,
    /// Its problem (JSON text), once failed.
    pub error: Option<String>,
    /// When it was submitted (seconds since 1970).
    pub created_s: f64,
    /// When it last changed state (seconds since 1970).
    pub updated_s: f64,
    /// How many times it was claimed (1 on its first run; more after a lease expired).
    pub attempt: u32,
}

/// How one job ends: its state, progress, and its result or its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<'a> {
    /// The state it must be in (the move fails when it is not: someone moved it first).
    pub from: State,
    /// The state it moves to.
    pub to: State,
    /// Its progress.
    pub progress: (u64, u64),
    /// Its result (JSON text), when it succeeded.
    pub result: Option<&'a str>,
    /// Its problem (JSON text), when it failed.
    pub error: Option<&'a str>,
    /// The attempt that must hold it (`None`: any): a runner whose lease expired and whose
    /// job was claimed again records nothing.
    pub attempt: Option<u32>,
}

/// The most bytes of a result one chunk holds.
pub const CHUNK_BYTES: usize = 256 * 1024;

/// Which finished jobs the store keeps: the newest `count`, and those finished less than
/// `age` ago (`--keep-jobs`). Unfinished jobs are always kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Retention {
    /// The most finished jobs kept (the newest).
    pub count: Option<u64>,
    /// How long a finished job is kept after it finished.
    pub age: Option<Duration>,
}

impl Retention {
    /// The default: the newest 1000 finished jobs, none older than 30 days.
    pub const DEFAULT: Retention = Retention {
        count: Some(1000),
        age: Some(Duration::from_secs(30 * 86_400)),
    };

    /// Reads `--keep-jobs`: `N` (a count), `AGE` (`90s`, `30m`, `12h`, `7d`), both joined by
    /// a comma (`1000,7d`), or `all` (keep every job).
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut r = Retention::default();
        if s.trim() == "all" {
            return Ok(r);
        }
        for part in s.split(',').map(str::trim) {
            let unit = part
                .char_indices()
                .last()
                .filter(|(_, c)| c.is_ascii_alphabetic());
            match unit {
                None => {
                    let n: u64 = part.parse().map_err(|_| {
                        format!(
                            "`{part}`: expected a count of jobs, an age (30m, 12h, 7d) or `all`"
                        )
                    })?;
                    if r.count.replace(n).is_some() {
                        return Err("two counts given".into());
                    }
                }
                Some((i, u)) => {
                    let per = match u {
                        's' => 1,
                        'm' => 60,
                        'h' => 3600,
                        'd' => 86_400,
                        _ => return Err(format!("`{part}`: the unit of an age is s, m, h or d")),
                    };
                    let n: u64 = part[..i]
                        .parse()
                        .ok()
                        .filter(|n| *n > 0)
                        .ok_or_else(|| format!("`{part}`: expected a whole, positive age"))?;
                    let secs = n
                        .checked_mul(per)
                        .filter(|s| *s <= 100 * 365 * 86_400)
                        .ok_or_else(|| format!("`{part}`: at most 100 years"))?;
                    if r.age.replace(Duration::from_secs(secs)).is_some() {
                        return Err("two ages given".into());
                    }
                }
            }
        }
        Ok(r)
    }
}

/// Where jobs are kept. Every call is short and synchronous (the service calls it off the
/// async threads); a result is written whole when its job ends and read back chunk by chunk.
/// A store keeps the shards of split jobs too ([`ShardStore`]).
pub trait JobStore: ShardStore + Send + Sync {
    /// Whether the store answers (for `/readyz`).
    fn healthy(&self) -> bool;
    /// Records a new queued job; its id.
    fn insert(&self, kind: &str, config: &str, points: Option<usize>) -> StoreResult<i64>;
    /// Removes a job and its result; whether there was one.
    fn remove(&self, id: i64) -> StoreResult<bool>;
    /// Removes a finished job and its result; `Ok(None)` when there is no job `id`,
    /// `Ok(Some(state))` with the state it was in (removed only when final).
    fn remove_finished(&self, id: i64) -> StoreResult<Option<State>>;
    /// One job.
    fn get(&self, id: i64) -> StoreResult<Option<Row>>;
    /// Jobs, newest first: at most `limit`, those with an id below `before` when given.
    fn list(&self, before: Option<i64>, limit: usize) -> StoreResult<Vec<Row>>;
    /// The ids of the jobs in a state, oldest first.
    fn ids_in(&self, state: State) -> StoreResult<Vec<i64>>;
    /// The number of jobs in each state.
    fn counts(&self) -> StoreResult<Vec<(State, u64)>>;
    /// Moves a job as `t` says; whether it was in `t.from`.
    fn transition(&self, id: i64, t: Transition<'_>) -> StoreResult<bool>;
    /// Claims a queued job for `owner` (job `id`, or the oldest queued one when `None`):
    /// moves it to `running` with the next attempt number and a lease of `lease`; the job as
    /// claimed, `None` when there is none to claim (another runner took it first).
    fn claim(&self, id: Option<i64>, owner: &str, lease: Duration) -> StoreResult<Option<Row>>;
    /// Renews the lease of attempt `attempt` on running job `id` for `lease` and records its
    /// progress; `false` when the attempt no longer holds it (it was cancelled, or its lease
    /// expired and it was queued again).
    fn heartbeat(
        &self,
        id: i64,
        attempt: u32,
        progress: (u64, u64),
        lease: Duration,
    ) -> StoreResult<bool>;
    /// Queues again the running jobs whose lease ended before `now_s`; how many.
    fn expire_leases(&self, now_s: f64) -> StoreResult<usize>;
    /// Chunk `index` of job `id`'s result (`None` past its end or when it has none).
    fn result_chunk(&self, id: i64, index: u64) -> StoreResult<Option<Vec<u8>>>;
    /// At start, puts back in the queue the running jobs no live process holds: every running
    /// job in a store only this process uses (SQLite: the previous process died), those whose
    /// lease expired in a shared one (PostgreSQL: other replicas hold theirs).
    fn requeue_running(&self) -> StoreResult<usize>;
    /// Removes the finished jobs `keep` does not keep, as of `now_s` (seconds since 1970);
    /// how many.
    fn prune(&self, keep: Retention, now_s: f64) -> StoreResult<usize>;
}

/// One shard as claimed: which job and which part of it, the attempt that holds it, and the
/// job's request it runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardRow {
    /// The job it belongs to.
    pub job: i64,
    /// Its index K, in `0..count`.
    pub index: u32,
    /// The job's number of shards N.
    pub count: u32,
    /// How many times it was claimed (1 on its first run).
    pub attempt: u32,
    /// The job's kind.
    pub kind: String,
    /// The job's config (JSON text, as validated).
    pub config: String,
    /// The job's `points` (a Pareto front's), if it has them.
    pub points: Option<usize>,
}

/// The calls on the shards of jobs. Every call is short and synchronous, like the job calls.
pub trait ShardStore {
    /// Records a new queued job split into `shards` queued shards (at least 1), in one
    /// transaction; its id.
    fn insert_sharded(
        &self,
        kind: &str,
        config: &str,
        points: Option<usize>,
        shards: u32,
    ) -> StoreResult<i64>;
    /// Claims a queued shard for `owner` (of job `job`, or of the oldest job with one when
    /// `None`; the lowest index first): moves it to `running` with the next attempt number
    /// and a lease of `lease`, and its job to `running` if it was queued. `None` when there is
    /// none to claim.
    fn claim_shard(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<ShardRow>>;
    /// Renews the lease of attempt `attempt` on running shard `index` of `job`; `false` when
    /// the attempt no longer holds it (the job was cancelled or failed, or the lease expired).
    fn heartbeat_shard(
        &self,
        job: i64,
        index: u32,
        attempt: u32,
        lease: Duration,
    ) -> StoreResult<bool>;
    /// Records the result of attempt `attempt` of shard `index` of `job` and counts it in the
    /// job's progress; `false` (and nothing changes) when the attempt no longer holds it.
    fn commit_shard(&self, job: i64, index: u32, attempt: u32, result: &str) -> StoreResult<bool>;
    /// Puts back in the queue shard `index` of `job` while attempt `attempt` holds it (a
    /// shutdown interrupted it, or no worker could take it); whether it did.
    fn requeue_shard(&self, job: i64, index: u32, attempt: u32) -> StoreResult<bool>;
    /// Queues again the running shards whose lease ended before `now_s`; how many.
    fn expire_shard_leases(&self, now_s: f64) -> StoreResult<usize>;
    /// At start, puts back in the queue the running shards no live process holds (as
    /// [`crate::JobStore::requeue_running`] does for jobs); how many.
    fn requeue_running_shards(&self) -> StoreResult<usize>;
    /// Claims the merge of a job whose shards are all committed (job `job`, or the oldest such
    /// job when `None`) for `owner`: the job moves to `running` with the next attempt number
    /// and a lease of `lease`, unless another runner holds an unexpired merge lease on it.
    /// The job's id and the attempt, or `None`.
    fn claim_merge(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<(i64, u32)>>;
    /// The committed document of shard `index` of `job` (`None` when there is no such shard
    /// or it has none: not committed yet, or dropped after the merge). Read one at a time, so
    /// a merge never holds every shard's text at once.
    fn shard_result(&self, job: i64, index: u32) -> StoreResult<Option<String>>;
    /// Ends a sharded job that is not finished: the job moves to `to` (`cancelled`, or
    /// `failed` with `error`) and every shard not committed to `cancelled`, in one
    /// transaction. `false` when `job` is not sharded or already finished.
    fn end_sharded(&self, job: i64, to: State, error: Option<&str>) -> StoreResult<bool>;
    /// Drops the shard results of `job` once its merged result is kept (the shard rows stay
    /// until the job is removed); how many.
    fn drop_shard_results(&self, job: i64) -> StoreResult<usize>;
}
