//! Long work as jobs: submitted to the store as `queued`, claimed (with a lease) and run on the
//! worker pool with a [`Tracker`] for progress and cancellation, finished as `succeeded`,
//! `failed` or `cancelled`. A job is queued on the pool of the replica that took it, and a
//! keeper thread claims queued work for idle workers (a store shared by replicas: any replica
//! runs any job), renews the leases of running jobs with their progress, and queues again the
//! jobs whose lease expired (their replica died). At start the jobs a dead process left are
//! run again; on shutdown running jobs get a grace period, then are cancelled and queued
//! again. What one job keeps is bounded ([`JobLimits`]) and finished jobs are removed by the
//! retention. A job whose kind splits runs as shards on any replica's workers ([`shards`]).

mod shards;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use axum::http::StatusCode;
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;
use tether_api::{ApiError, Observer as _, Tracker};

use crate::error::StoreError;
use crate::kinds::{self, Input, Kind, RunError};
use crate::metrics::Replica;
use crate::options::{JobLimits, Log};
use crate::pool::{Pool, Refused};
use crate::problem::Problem;
use crate::sqlite::now_s;
use crate::store::{JobStore, Row, State, Transition};

/// Progress of a job: `done` of `total` units (shards of a split job, rounds of a search).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
pub struct Progress {
    /// Units finished.
    pub done: u64,
    /// Units in all (the best estimate known; 0 before the job reports).
    pub total: u64,
}

/// A job as the API shows it (its result is at `GET /v1/jobs/{id}/result`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct JobView {
    /// Its id (`/v1/jobs/{id}`).
    pub id: i64,
    /// Its kind.
    pub kind: String,
    /// Its state.
    pub state: State,
    /// Its progress (live while running).
    pub progress: Progress,
    /// When it was submitted (seconds since 1970).
    pub created_s: f64,
    /// When it last changed state (seconds since 1970).
    pub updated_s: f64,
    /// Once it succeeded: the size of its result (exactly the CLI's JSON) in bytes, served at
    /// `GET /v1/jobs/{id}/result`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result_bytes: Option<u64>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<Problem>,
}

/// How long a claim holds a job without a heartbeat: a replica that dies loses its jobs to
/// the others this long after its last heartbeat (docs/service.md, "Deployment").
pub const LEASE: Duration = Duration::from_secs(5);

/// How often the keeper renews leases (with progress) and looks for expired ones.
const HEARTBEAT: Duration = Duration::from_secs(1);

/// How often the keeper looks for queued work when a worker is idle.
const POLL: Duration = Duration::from_millis(200);

/// How long a runner keeps trying to record its job's end while the store fails (its lease
/// is renewed meanwhile; past it the job runs again elsewhere once its lease expires).
const END_RETRY: Duration = Duration::from_secs(60);

/// A job this replica has queued or runs: its tracker and, once claimed, its attempt.
struct Live {
    tracker: Arc<Tracker>,
    attempt: Option<u32>,
}

/// The jobs: store, pool and the trackers of unfinished jobs.
pub struct Jobs {
    store: Arc<dyn JobStore>,
    pool: Pool,
    live: Mutex<HashMap<i64, Live>>,
    /// The shards of split jobs this replica runs.
    shards: Mutex<shards::LiveShards>,
    stopping: AtomicBool,
    limits: JobLimits,
    log: Log,
    /// This replica's name in the store's claims.
    owner: String,
    replica: Arc<Replica>,
}

/// 503 for a store that failed.
pub fn store_problem(e: &StoreError) -> Problem {
    let mut p = Problem::new(
        StatusCode::SERVICE_UNAVAILABLE,
        "store-unavailable",
        "Job store unavailable",
        format!("the job store failed: {e}"),
    );
    p.retry_after = Some(5);
    p
}

fn too_large(limit: usize) -> Problem {
    Problem::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "result-too-large",
        "Result too large",
        format!(
            "the result is larger than the {limit} bytes a job may keep (--result-limit); \
             ask for fewer samples or points"
        ),
    )
}

impl Jobs {
    /// Jobs on `store`, run on `pool`, kept within `limits`; lines for the operator to `log`.
    /// The keeper thread runs until the jobs are dropped or shut down.
    pub fn new(store: Arc<dyn JobStore>, pool: Pool, limits: JobLimits, log: Log) -> Arc<Self> {
        let owner = format!("pid {} at {:.6}", std::process::id(), now_s());
        let jobs = Arc::new(Self {
            store,
            pool,
            live: Mutex::new(HashMap::new()),
            shards: Mutex::new(HashMap::new()),
            stopping: AtomicBool::new(false),
            limits,
            log,
            owner,
            replica: Arc::new(Replica::default()),
        });
        let weak = Arc::downgrade(&jobs);
        let spawned = std::thread::Builder::new()
            .name("tether-keeper".into())
            .spawn(move || keep(&weak));
        if let Err(e) = spawned {
            (jobs.log)(format_args!("could not start the job keeper: {e}"));
        }
        jobs
    }

    fn live(&self) -> std::sync::MutexGuard<'_, HashMap<i64, Live>> {
        self.live.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// This replica's counters of its work on the store (for `/metrics`).
    pub fn replica(&self) -> Arc<Replica> {
        Arc::clone(&self.replica)
    }

    /// Queues again what a dead process left queued or running; how much.
    pub fn recover(self: &Arc<Self>) -> Result<Recovered, StoreError> {
        self.prune();
        self.store.requeue_running()?;
        let shards = self.store.requeue_running_shards()?;
        let ids = self.store.ids_in(State::Queued)?;
        for &id in &ids {
            let _ = self.enqueue(id, true);
        }
        Ok(Recovered {
            jobs: ids.len(),
            shards,
        })
    }

    /// Removes the finished jobs the retention does not keep.
    fn prune(&self) {
        if let Err(e) = self.store.prune(self.limits.keep, now_s()) {
            (self.log)(format_args!("removing old jobs: {e}"));
        }
    }

    fn enqueue(self: &Arc<Self>, id: i64, force: bool) -> Result<(), Refused> {
        let tracker = Arc::new(Tracker::new());
        self.live().insert(
            id,
            Live {
                tracker,
                attempt: None,
            },
        );
        let this = Arc::clone(self);
        let task = Box::new(move || this.run(id));
        let r = if force {
            self.pool.submit(task)
        } else {
            self.pool.try_submit(task)
        };
        if r.is_err() {
            self.live().remove(&id);
        }
        r
    }

    /// Validates and queues a job; its id. 422 for invalid input or a result that surely
    /// passes the limit, 503 when the queue is full.
    pub fn submit(self: &Arc<Self>, kind: &'static Kind, input: &Input) -> Result<i64, Problem> {
        if self.stopping.load(Ordering::SeqCst) {
            return Err(Problem::stopping());
        }
        (kind.check)(input).map_err(|e| {
            // Paths are those of the job document: `config.system.tug_mass_kg`.
            let e = if e.path().is_some_and(|p| *p == "points") {
                e
            } else {
                e.within("config")
            };
            Problem::from_api(&e)
        })?;
        let limit = self.limits.result_bytes;
        if let Some((bytes, field)) = (kind.least_bytes)(input) {
            if bytes > limit as u64 {
                let e = ApiError::invalid(
                    field,
                    format!(
                        "the result would take at least {bytes} bytes, more than the {limit} \
                         a job may keep (--result-limit); ask for fewer samples"
                    ),
                )
                .within("config");
                return Err(Problem::from_api(&e));
            }
        }
        if self.pool.is_full() {
            return Err(Problem::busy());
        }
        self.prune();
        let config = input.config.to_string();
        if let Some(count) = kind.split.and_then(|split| (split.shards)(input)) {
            return self
                .submit_sharded(kind.name, &config, input.points, count)
                .map_err(|e| store_problem(&e));
        }
        let id = self
            .store
            .insert(kind.name, &config, input.points)
            .map_err(|e| store_problem(&e))?;
        match self.enqueue(id, false) {
            Ok(()) => Ok(id),
            Err(why) => {
                let _ = self.store.remove(id);
                Err(match why {
                    Refused::Full => Problem::busy(),
                    Refused::Closed => Problem::stopping(),
                })
            }
        }
    }

    /// Records the end of attempt `attempt` of job `id`, trying again while the store fails
    /// (for [`END_RETRY`]); nothing when the attempt no longer holds the job. Whether it was
    /// recorded.
    fn finish(&self, id: i64, attempt: u32, to: State, ended: Ended<'_>) -> bool {
        let t = Transition {
            from: State::Running,
            to,
            progress: ended.progress,
            result: ended.result,
            error: ended.error,
            attempt: Some(attempt),
        };
        let give_up = Instant::now() + END_RETRY;
        let recorded = loop {
            match self.replica.time(|| self.store.transition(id, t)) {
                Ok(true) => break true,
                Ok(false) => {
                    (self.log)(format_args!(
                        "job {id}: attempt {attempt} no longer holds it; its end is not recorded"
                    ));
                    break false;
                }
                Err(e) if Instant::now() >= give_up => {
                    (self.log)(format_args!("job {id}: could not record its end: {e}"));
                    break false;
                }
                Err(_) => std::thread::sleep(Duration::from_millis(500)),
            }
        };
        if to.is_final() {
            self.prune();
        }
        recorded
    }

    /// Runs the job of `row` with `tracker`: its JSON or why not.
    fn outcome(&self, row: &Row, tracker: &Tracker) -> Result<String, RunError> {
        let Some(kind) = kinds::find(&row.kind) else {
            return Err(ApiError::failed(format!("unknown kind `{}`", row.kind)).into());
        };
        let config = serde_json::from_str::<Value>(&row.config)
            .map_err(|e| ApiError::failed(format!("stored config unreadable: {e}")))?;
        let input = Input {
            config,
            points: row.points,
        };
        let name = format!("job-{}", row.id);
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            (kind.run)(&name, &input, tracker, self.limits.result_bytes)
        }))
        .unwrap_or_else(|_| Err(ApiError::failed("the run panicked (a bug)").into()))
    }

    /// Claims job `id`, queued on this replica's pool, and runs it on this (worker) thread;
    /// nothing when it is no longer queued (cancelled, or claimed by another worker first).
    fn run(&self, id: i64) {
        let tracker = match self.live().get(&id) {
            Some(l) => Arc::clone(&l.tracker),
            None => return,
        };
        if tracker.cancelled() {
            self.live().remove(&id);
            return;
        }
        match self.claim(Some(id)) {
            Ok(Some(row)) => {
                self.execute(&row, &tracker);
                self.live().remove(&id);
            }
            Ok(None) => self.forget_unclaimed(id),
            Err(e) => {
                (self.log)(format_args!("job {id}: could not claim it: {e}"));
                self.forget_unclaimed(id);
            }
        }
    }

    /// Drops job `id` from `live` unless this replica claimed it (the keeper may have, while
    /// its queued task waited).
    fn forget_unclaimed(&self, id: i64) {
        let mut live = self.live();
        if live.get(&id).is_some_and(|l| l.attempt.is_none()) {
            live.remove(&id);
        }
    }

    /// Claims job `id` (or the oldest queued one) for this replica, counting the claim and
    /// recording its attempt in `live` (with a new tracker when it was not queued here).
    fn claim(&self, id: Option<i64>) -> Result<Option<Row>, StoreError> {
        let Some(row) = self
            .replica
            .time(|| self.store.claim(id, &self.owner, LEASE))?
        else {
            return Ok(None);
        };
        Replica::add(&self.replica.claims, 1);
        if row.attempt > 1 {
            Replica::add(&self.replica.reruns, 1);
        }
        self.live()
            .entry(row.id)
            .or_insert_with(|| Live {
                tracker: Arc::new(Tracker::new()),
                attempt: None,
            })
            .attempt = Some(row.attempt);
        Ok(Some(row))
    }

    /// Runs claimed job `row` with `tracker` and records its end.
    fn execute(&self, row: &Row, tracker: &Tracker) {
        let (id, attempt) = (row.id, row.attempt);
        let outcome = self.outcome(row, tracker);
        let progress = tracker.get();
        let ended = |result, error| Ended {
            progress,
            result,
            error,
        };
        let failed = |p: Problem| {
            let text = serde_json::to_string(&p).unwrap_or_default();
            let e = Ended {
                progress,
                result: None,
                error: Some(&text),
            };
            self.finish(id, attempt, State::Failed, e)
        };
        match outcome {
            Ok(json) => {
                self.finish(id, attempt, State::Succeeded, ended(Some(&json), None));
            }
            Err(RunError::Api(ApiError::Cancelled)) if self.stopping.load(Ordering::SeqCst) => {
                // Interrupted by shutdown, not by a user: the next start runs it again.
                let requeued = Ended {
                    progress: (0, 0),
                    result: None,
                    error: None,
                };
                self.finish(id, attempt, State::Queued, requeued);
            }
            Err(RunError::Api(ApiError::Cancelled)) => {
                self.finish(id, attempt, State::Cancelled, ended(None, None));
            }
            Err(RunError::Api(e)) => {
                failed(Problem::from_api(&e));
            }
            Err(RunError::TooLarge(limit)) => {
                failed(too_large(limit));
            }
        }
    }

    /// Claims queued work while a worker is idle, and runs it there.
    fn fill_idle_workers(self: &Arc<Self>) {
        while !self.stopping.load(Ordering::SeqCst)
            && self.pool.busy() + self.pool.depth() < self.pool.workers()
        {
            let row = match self.claim(None) {
                Ok(Some(row)) => row,
                Ok(None) => return,
                Err(e) => {
                    (self.log)(format_args!("claiming queued work: {e}"));
                    return;
                }
            };
            let Some(tracker) = self.live().get(&row.id).map(|l| Arc::clone(&l.tracker)) else {
                return;
            };
            let this = Arc::clone(self);
            let id = row.id;
            let attempt = row.attempt;
            let task = Box::new(move || {
                this.execute(&row, &tracker);
                this.live().remove(&row.id);
            });
            if self.pool.try_submit(task).is_err() {
                // Back to the queue for whoever has room.
                let back = Transition {
                    from: State::Running,
                    to: State::Queued,
                    progress: (0, 0),
                    result: None,
                    error: None,
                    attempt: Some(attempt),
                };
                let _ = self.replica.time(|| self.store.transition(id, back));
                self.live().remove(&id);
                return;
            }
        }
    }

    /// Renews the leases of the jobs this replica runs, with their progress; a job whose
    /// attempt no longer holds it (cancelled on another replica, or its lease expired) is
    /// cancelled here. Then queues again the jobs whose lease expired.
    fn beat(&self) {
        let running: Vec<(i64, u32, Arc<Tracker>)> = self
            .live()
            .iter()
            .filter_map(|(id, l)| l.attempt.map(|a| (*id, a, Arc::clone(&l.tracker))))
            .collect();
        for (id, attempt, tracker) in running {
            match self
                .replica
                .time(|| self.store.heartbeat(id, attempt, tracker.get(), LEASE))
            {
                Ok(true) => {}
                Ok(false) => {
                    if !tracker.cancelled() {
                        Replica::add(&self.replica.leases_lost, 1);
                        tracker.cancel();
                    }
                }
                Err(e) => (self.log)(format_args!("job {id}: could not renew its lease: {e}")),
            }
        }
        match self.replica.time(|| self.store.expire_leases(now_s())) {
            Ok(n) => Replica::add(&self.replica.lease_expiries, n as u64),
            Err(e) => (self.log)(format_args!("looking for expired leases: {e}")),
        }
    }

    /// A job as the API shows it, with live progress while it runs.
    pub fn view(&self, row: Row) -> JobView {
        // Live progress for a job running here; the last heartbeat's for one running on
        // another replica.
        let (done, total) = match self.live().get(&row.id) {
            Some(l) if row.state == State::Running && l.attempt == Some(row.attempt) => {
                l.tracker.get()
            }
            _ => row.progress,
        };
        JobView {
            id: row.id,
            kind: row.kind,
            state: row.state,
            progress: Progress { done, total },
            created_s: row.created_s,
            updated_s: row.updated_s,
            result_bytes: row.result_bytes,
            error: row.error.and_then(|e| serde_json::from_str(&e).ok()),
        }
    }

    /// Job `id` (404 when there is none).
    pub fn get(&self, id: i64) -> Result<JobView, Problem> {
        match self.store.get(id) {
            Ok(Some(row)) => Ok(self.view(row)),
            Ok(None) => Err(Problem::not_found(format!("no job {id}"))),
            Err(e) => Err(store_problem(&e)),
        }
    }

    /// Jobs newest first: at most `limit`, with ids below `before` when given.
    pub fn list(&self, before: Option<i64>, limit: usize) -> Result<Vec<JobView>, Problem> {
        let rows = self
            .store
            .list(before, limit)
            .map_err(|e| store_problem(&e))?;
        Ok(rows.into_iter().map(|r| self.view(r)).collect())
    }

    /// Chunk `index` of job `id`'s result.
    pub fn result_chunk(&self, id: i64, index: u64) -> Result<Option<Vec<u8>>, StoreError> {
        self.store.result_chunk(id, index)
    }

    /// Cancels job `id`: a queued job at once, a running one here at its next check of the
    /// tracker (within a second), one running on another replica at once in the store (its
    /// runner stops at its next heartbeat). A split job's shards all end at once in the store
    /// (their runners stop at their next check or heartbeat). A finished job is left as it is.
    pub fn cancel(&self, id: i64) -> Result<JobView, Problem> {
        let row = match self.store.get(id) {
            Ok(Some(r)) => r,
            Ok(None) => return Err(Problem::not_found(format!("no job {id}"))),
            Err(e) => return Err(store_problem(&e)),
        };
        if !row.state.is_final()
            && self
                .store
                .end_sharded(id, State::Cancelled, None)
                .map_err(|e| store_problem(&e))?
        {
            self.cancel_local_shards(id);
            if let Some(l) = self.live().get(&id) {
                l.tracker.cancel();
            }
        } else if !row.state.is_final() {
            let here = match self.live().get(&id) {
                Some(l) => {
                    l.tracker.cancel();
                    l.attempt == Some(row.attempt)
                }
                None => false,
            };
            if row.state == State::Queued || !here {
                let t = Transition {
                    from: row.state,
                    to: State::Cancelled,
                    progress: row.progress,
                    result: None,
                    error: None,
                    attempt: None,
                };
                self.store
                    .transition(id, t)
                    .map_err(|e| store_problem(&e))?;
            }
        }
        self.get(id)
    }

    /// Removes finished job `id` and its result: 404 when there is none, 409 while it is
    /// queued or running (cancel it first).
    pub fn delete(&self, id: i64) -> Result<(), Problem> {
        match self.store.remove_finished(id) {
            Ok(None) => Err(Problem::not_found(format!("no job {id}"))),
            Ok(Some(s)) if s.is_final() => Ok(()),
            Ok(Some(s)) => Err(Problem::new(
                StatusCode::CONFLICT,
                "job-unfinished",
                "Job not finished",
                format!(
                    "job {id} is {}: cancel it first (POST /v1/jobs/{id}/cancel), then delete it",
                    s.as_str()
                ),
            )),
            Err(e) => Err(store_problem(&e)),
        }
    }

    /// The number of jobs in each state (for `/metrics`).
    pub fn counts(&self) -> Result<Vec<(State, u64)>, StoreError> {
        self.store.counts()
    }

    /// Whether the store answers.
    pub fn store_healthy(&self) -> bool {
        self.store.healthy()
    }

    /// Stops taking work: new jobs are refused, queued tasks dropped (queued jobs stay queued
    /// in the store for the next start).
    pub fn begin_shutdown(&self) {
        self.stopping.store(true, Ordering::SeqCst);
        self.pool.close();
    }

    /// Waits for running work until `deadline`, then cancels it (jobs go back to `queued`)
    /// and waits a little more for the workers to see the cancel.
    pub fn finish_shutdown(&self, deadline: Instant) {
        if self.pool.join_until(deadline) {
            return;
        }
        let mut live: Vec<Arc<Tracker>> = self
            .live()
            .values()
            .map(|l| Arc::clone(&l.tracker))
            .collect();
        let jobs = live.len();
        live.extend(self.shard_trackers());
        (self.log)(format_args!(
            "grace period over: cancelling {jobs} unfinished job(s) and {} shard(s); they run \
             again on the next start",
            live.len() - jobs
        ));
        for t in live {
            t.cancel();
        }
        self.pool
            .join_until(Instant::now() + Duration::from_secs(2));
    }
}

/// What [`Jobs::recover`] queued again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recovered {
    /// Unfinished jobs (whole or split) now queued.
    pub jobs: usize,
    /// Shards of split jobs that were running and are queued again.
    pub shards: usize,
}

/// How a run ended: its progress, and its result or its problem.
struct Ended<'a> {
    progress: (u64, u64),
    result: Option<&'a str>,
    error: Option<&'a str>,
}

/// The keeper: claims queued work (jobs, then shards and merges left behind) for idle workers
/// every [`POLL`] (until shutdown), renews leases and expires the dead every [`HEARTBEAT`]
/// (through the grace period too); ends when the jobs are dropped.
fn keep(jobs: &std::sync::Weak<Jobs>) {
    let mut last_beat = Instant::now();
    loop {
        std::thread::sleep(POLL);
        let Some(jobs) = jobs.upgrade() else {
            return;
        };
        if last_beat.elapsed() >= HEARTBEAT {
            last_beat = Instant::now();
            jobs.beat();
            jobs.beat_shards();
        }
        jobs.fill_idle_workers();
        jobs.fill_with_shards();
    }
}
