//! The store's calls for a job split into shards (docs/service.md, "Shards"): part of the one
//! store interface ([`crate::JobStore`] requires it), kept apart so the job calls and the shard
//! calls each read as one piece.
//!
//! A sharded job is a row of `jobs` (its request, state, progress, result) and one row per
//! shard in `shards`. The job itself is never claimed as a whole; its shards are, each with
//! the lease, heartbeat and attempt of a job ([`ShardStore::claim_shard`]). The job's
//! progress counts its committed shards. A shard's result is committed once, by the attempt
//! that holds it ([`ShardStore::commit_shard`]). Once every shard is committed one runner
//! claims the merge ([`ShardStore::claim_merge`]: a new attempt on the job, with a lease) and
//! records the job's end with [`crate::JobStore::transition`] under that attempt, so the
//! merge's result too is committed once. Cancelling or failing the job ends every shard that
//! is not done ([`ShardStore::end_sharded`]).

use std::time::Duration;

use crate::error::StoreResult;
use crate::store::State;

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
    /// The committed results of `job`'s shards, by index (every shard's, once all are
    /// committed).
    fn shard_results(&self, job: i64) -> StoreResult<Vec<String>>;
    /// Ends a sharded job that is not finished: the job moves to `to` (`cancelled`, or
    /// `failed` with `error`) and every shard not committed to `cancelled`, in one
    /// transaction. `false` when `job` is not sharded or already finished.
    fn end_sharded(&self, job: i64, to: State, error: Option<&str>) -> StoreResult<bool>;
    /// Drops the shard results of `job` once its merged result is kept (the shard rows stay
    /// until the job is removed); how many.
    fn drop_shard_results(&self, job: i64) -> StoreResult<usize>;
}
