//! Jobs split into shards (docs/service.md, "Shards"): a job whose kind splits
//! ([`crate::kinds::Split`]) is stored with its shards, which any replica's idle workers claim
//! one at a time under a lease renewed by the keeper, as whole jobs are. A shard's document is
//! committed once, by the attempt that holds it; the runner that commits the last one claims
//! the merge (the keeper claims a merge left behind by a runner that died) and records the
//! job's result under that claim. A shard that fails fails its job and ends its other shards;
//! a cancel ends every shard at once in the store, and their runners stop at their next
//! heartbeat.

use std::collections::HashMap;
use std::sync::atomic::Ordering;
use std::sync::{Arc, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use tether_api::{ApiError, Observer as _, Tracker};

use super::{too_large, Ended, Jobs, Live, END_RETRY, LEASE};
use crate::error::StoreError;
use crate::kinds::{self, Input, RunError, Split};
use crate::metrics::Replica;
use crate::problem::Problem;
use crate::sqlite::now_s;
use crate::store::{ShardRow, State};

/// A shard this replica runs: its tracker (for a cancel) and the attempt that holds it.
pub(super) struct LiveShard {
    tracker: Arc<Tracker>,
    attempt: u32,
}

/// The shards this replica runs, by (job, index).
pub(super) type LiveShards = HashMap<(i64, u32), LiveShard>;

/// How a shard's run ended.
enum ShardEnd {
    /// Its document, to commit.
    Done(String),
    /// Stopped by a cancel (of the job, a lost lease, or the shutdown).
    Cancelled,
    /// The job fails with this problem.
    Failed(Problem),
}

/// The kind's split of a job of `kind` (a stored kind that does not split has none).
fn split_of(kind: &str) -> Option<&'static Split> {
    kinds::find(kind).and_then(|k| k.split)
}

fn input_of(row: &ShardRow) -> Result<Input, ApiError> {
    let config = serde_json::from_str(&row.config)
        .map_err(|e| ApiError::failed(format!("stored config unreadable: {e}")))?;
    Ok(Input {
        config,
        points: row.points,
    })
}

impl Jobs {
    pub(super) fn live_shards(&self) -> MutexGuard<'_, LiveShards> {
        self.shards.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Whether a worker of this replica is idle (nothing waits in its queue for one).
    fn idle(&self) -> bool {
        !self.stopping.load(Ordering::SeqCst)
            && self.pool.busy() + self.pool.depth() < self.pool.workers()
    }

    /// Stores a job of `kind` split into `count` shards and hands one of them to this
    /// replica's pool (the keepers of every replica claim the others); its id.
    pub(super) fn submit_sharded(
        self: &Arc<Self>,
        kind: &str,
        config: &str,
        points: Option<usize>,
        count: u32,
    ) -> Result<i64, StoreError> {
        let id = self.store.insert_sharded(kind, config, points, count)?;
        let this = Arc::clone(self);
        // A full queue leaves the shards to the keepers.
        let _ = self.pool.try_submit(Box::new(move || {
            if let Ok(Some(row)) = this.claim_shard(Some(id)) {
                this.execute_shards(&row);
            }
        }));
        Ok(id)
    }

    /// Runs claimed shard `row`, then, while nothing else waits for this worker, the next
    /// queued shard of any job (without waiting for the keeper's next look).
    fn execute_shards(&self, row: &ShardRow) {
        self.execute_shard(row);
        while !self.stopping.load(Ordering::SeqCst) && self.pool.depth() == 0 {
            match self.claim_shard(None) {
                Ok(Some(next)) => self.execute_shard(&next),
                Ok(None) => return,
                Err(e) => {
                    (self.log)(format_args!("claiming queued shards: {e}"));
                    return;
                }
            }
        }
    }

    /// Claims a queued shard (of job `job`, or of the oldest job with one) for this replica,
    /// counting the claim and recording it in the live shards.
    fn claim_shard(&self, job: Option<i64>) -> Result<Option<ShardRow>, StoreError> {
        let Some(row) = self
            .replica
            .time(|| self.store.claim_shard(job, &self.owner, LEASE))?
        else {
            return Ok(None);
        };
        Replica::add(&self.replica.claims, 1);
        if row.attempt > 1 {
            Replica::add(&self.replica.reruns, 1);
        }
        self.live_shards().insert(
            (row.job, row.index),
            LiveShard {
                tracker: Arc::new(Tracker::new()),
                attempt: row.attempt,
            },
        );
        Ok(Some(row))
    }

    /// Claims queued shards while a worker is idle and runs them there, then merges left
    /// behind (every shard committed, no runner merging: it died) the same way.
    pub(super) fn fill_with_shards(self: &Arc<Self>) {
        while self.idle() {
            let row = match self.claim_shard(None) {
                Ok(Some(row)) => row,
                Ok(None) => break,
                Err(e) => {
                    (self.log)(format_args!("claiming queued shards: {e}"));
                    return;
                }
            };
            let this = Arc::clone(self);
            let (job, index, attempt) = (row.job, row.index, row.attempt);
            if self
                .pool
                .try_submit(Box::new(move || this.execute_shards(&row)))
                .is_err()
            {
                // Back to the queue for whoever has room.
                let _ = self
                    .replica
                    .time(|| self.store.requeue_shard(job, index, attempt));
                self.live_shards().remove(&(job, index));
                return;
            }
        }
        if !self.idle() {
            return;
        }
        match self
            .replica
            .time(|| self.store.claim_merge(None, &self.owner, LEASE))
        {
            Ok(Some((job, attempt))) => {
                self.register_merge(job, attempt);
                let this = Arc::clone(self);
                let task = Box::new(move || this.merge(job, attempt));
                if self.pool.try_submit(task).is_err() {
                    // Its lease expires and a keeper claims it again.
                    self.live().remove(&job);
                }
            }
            Ok(None) => {}
            Err(e) => (self.log)(format_args!("claiming merges: {e}")),
        }
    }

    /// Runs claimed shard `row` on this (worker) thread and records its end: the document
    /// committed (then the merge, when it was the last), the job failed, or nothing (it was
    /// cancelled; back in the queue when the shutdown stopped it).
    fn execute_shard(&self, row: &ShardRow) {
        let key = (row.job, row.index);
        let Some(tracker) = self.live_shards().get(&key).map(|l| Arc::clone(&l.tracker)) else {
            return;
        };
        let end = self.run_shard(row, &tracker);
        match end {
            ShardEnd::Done(text) => {
                if self.commit_shard(row, &text) {
                    self.merge_if_last(row.job);
                }
            }
            ShardEnd::Cancelled if self.stopping.load(Ordering::SeqCst) => {
                let _ = self
                    .replica
                    .time(|| self.store.requeue_shard(row.job, row.index, row.attempt));
            }
            // The job was cancelled or failed, or this attempt lost its lease: another
            // attempt (or none) does the work.
            ShardEnd::Cancelled => {}
            ShardEnd::Failed(p) => {
                let text = serde_json::to_string(&p).unwrap_or_default();
                let ended = self
                    .replica
                    .time(|| self.store.end_sharded(row.job, State::Failed, Some(&text)));
                if let Err(e) = ended {
                    (self.log)(format_args!(
                        "job {}: could not record its failure: {e}",
                        row.job
                    ));
                }
                self.cancel_local_shards(row.job);
            }
        }
        self.live_shards().remove(&key);
    }

    /// Runs shard `row` with `tracker` (a panic is a failed run, as for a whole job).
    fn run_shard(&self, row: &ShardRow, tracker: &Tracker) -> ShardEnd {
        let Some(split) = split_of(&row.kind) else {
            let e = ApiError::failed(format!("kind `{}` does not split", row.kind));
            return ShardEnd::Failed(Problem::from_api(&e));
        };
        let limit = self.limits.result_bytes;
        let outcome = input_of(row).map_err(RunError::from).and_then(|input| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let shard = tether_api::Shard {
                    index: u64::from(row.index),
                    count: u64::from(row.count),
                };
                (split.run)(&format!("job-{}", row.job), &input, shard, tracker, limit)
            }))
            .unwrap_or_else(|_| Err(ApiError::failed("the run panicked (a bug)").into()))
        });
        match outcome {
            Ok(text) => ShardEnd::Done(text),
            Err(RunError::Api(ApiError::Cancelled)) => ShardEnd::Cancelled,
            Err(RunError::Api(e)) => ShardEnd::Failed(Problem::from_api(&e)),
            Err(RunError::TooLarge(limit)) => ShardEnd::Failed(too_large(limit)),
        }
    }

    /// Commits shard `row`'s document, trying again while the store fails (for
    /// [`END_RETRY`]); whether this attempt committed it.
    fn commit_shard(&self, row: &ShardRow, text: &str) -> bool {
        let give_up = Instant::now() + END_RETRY;
        loop {
            let committed = self.replica.time(|| {
                self.store
                    .commit_shard(row.job, row.index, row.attempt, text)
            });
            match committed {
                Ok(done) => return done,
                Err(e) if Instant::now() >= give_up => {
                    (self.log)(format_args!(
                        "job {} shard {}: could not commit it: {e}",
                        row.job, row.index
                    ));
                    return false;
                }
                Err(_) => std::thread::sleep(Duration::from_millis(500)),
            }
        }
    }

    /// After a shard's commit: when every shard of `job` is committed and no one merges it
    /// yet, claims its merge and runs it here.
    fn merge_if_last(&self, job: i64) {
        match self
            .replica
            .time(|| self.store.claim_merge(Some(job), &self.owner, LEASE))
        {
            Ok(Some((job, attempt))) => {
                self.register_merge(job, attempt);
                self.merge(job, attempt);
            }
            Ok(None) => {}
            // The keepers find the merge left behind.
            Err(e) => (self.log)(format_args!("job {job}: claiming its merge: {e}")),
        }
    }

    /// Records a claimed merge among the running jobs, so the keeper renews its lease (its
    /// progress: every shard done).
    fn register_merge(&self, job: i64, attempt: u32) {
        let tracker = Arc::new(Tracker::new());
        if let Ok(Some(row)) = self.store.get(job) {
            tracker.progress(row.progress.1, row.progress.1);
        }
        self.live().insert(
            job,
            Live {
                tracker,
                attempt: Some(attempt),
            },
        );
    }

    /// Merges job `job`'s shard documents under merge attempt `attempt` and records its end
    /// (its result, or the problem); then its shard documents are dropped.
    fn merge(&self, job: i64, attempt: u32) {
        let progress = self.live().get(&job).map_or((0, 0), |l| l.tracker.get());
        let outcome = self.merged(job);
        let recorded = match &outcome {
            Ok(text) => self.finish(
                job,
                attempt,
                State::Succeeded,
                Ended {
                    progress,
                    result: Some(text),
                    error: None,
                },
            ),
            Err(p) => {
                let text = serde_json::to_string(p).unwrap_or_default();
                self.finish(
                    job,
                    attempt,
                    State::Failed,
                    Ended {
                        progress,
                        result: None,
                        error: Some(&text),
                    },
                )
            }
        };
        self.live().remove(&job);
        if recorded {
            if let Err(e) = self.store.drop_shard_results(job) {
                (self.log)(format_args!("job {job}: dropping its shard documents: {e}"));
            }
        }
    }

    /// The merged result of `job`'s shards, or why not.
    fn merged(&self, job: i64) -> Result<String, Problem> {
        let row = self
            .store
            .get(job)
            .map_err(|e| super::store_problem(&e))?
            .ok_or_else(|| Problem::from_api(&ApiError::failed(format!("job {job} is gone"))))?;
        let split = split_of(&row.kind).ok_or_else(|| {
            Problem::from_api(&ApiError::failed(format!(
                "kind `{}` does not split",
                row.kind
            )))
        })?;
        let count = u32::try_from(row.progress.1).unwrap_or(u32::MAX);
        let mut shard = |k: u32| match self.store.shard_result(job, k) {
            Ok(Some(text)) => Ok(text),
            Ok(None) => {
                Err(ApiError::failed(format!("job {job}: shard {k} has no document")).into())
            }
            Err(e) => Err(ApiError::failed(format!("the job store failed: {e}")).into()),
        };
        let limit = self.limits.result_bytes;
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            (split.merge)(count, &mut shard, limit)
        }))
        .unwrap_or_else(|_| Err(ApiError::failed("the merge panicked (a bug)").into()))
        .map_err(|e| match e {
            RunError::Api(e) => Problem::from_api(&e),
            RunError::TooLarge(limit) => too_large(limit),
        })
    }

    /// Cancels the trackers of `job`'s shards running here (their runners stop at their next
    /// check).
    pub(super) fn cancel_local_shards(&self, job: i64) {
        for ((j, _), l) in self.live_shards().iter() {
            if *j == job {
                l.tracker.cancel();
            }
        }
    }

    /// Renews the leases of the shards this replica runs; a shard whose attempt no longer
    /// holds it (its job cancelled or failed on any replica, or its lease expired) is
    /// cancelled here. Then queues again the shards whose lease expired.
    pub(super) fn beat_shards(&self) {
        let running: Vec<(i64, u32, u32, Arc<Tracker>)> = self
            .live_shards()
            .iter()
            .map(|((job, index), l)| (*job, *index, l.attempt, Arc::clone(&l.tracker)))
            .collect();
        for (job, index, attempt, tracker) in running {
            match self
                .replica
                .time(|| self.store.heartbeat_shard(job, index, attempt, LEASE))
            {
                Ok(true) => {}
                Ok(false) => {
                    if !tracker.cancelled() {
                        Replica::add(&self.replica.leases_lost, 1);
                        tracker.cancel();
                    }
                }
                Err(e) => (self.log)(format_args!(
                    "job {job} shard {index}: could not renew its lease: {e}"
                )),
            }
        }
        match self
            .replica
            .time(|| self.store.expire_shard_leases(now_s()))
        {
            Ok(n) => Replica::add(&self.replica.lease_expiries, n as u64),
            Err(e) => (self.log)(format_args!("looking for expired shard leases: {e}")),
        }
    }

    /// The trackers of every shard running here (the shutdown cancels them).
    pub(super) fn shard_trackers(&self) -> Vec<Arc<Tracker>> {
        self.live_shards()
            .values()
            .map(|l| Arc::clone(&l.tracker))
            .collect()
    }
}
