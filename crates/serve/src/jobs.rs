//! Long work as jobs: submitted to the store as `queued`, run on the worker pool with a
//! [`Tracker`] for progress and cancellation, finished as `succeeded`, `failed` or
//! `cancelled`. At start the jobs a dead process left queued or running are run again; on
//! shutdown running jobs get a grace period, then are cancelled and queued again. What one job
//! keeps is bounded ([`JobLimits`]) and finished jobs are removed by the retention.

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
use crate::options::{JobLimits, Log};
use crate::pool::{Pool, Refused};
use crate::problem::Problem;
use crate::sqlite::now_s;
use crate::store::{JobStore, Row, State, Transition};

/// Progress of a job: `done` of `total` units (points of a front, rounds of a search).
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

/// The jobs: store, pool and the trackers of unfinished jobs.
pub struct Jobs {
    store: Arc<dyn JobStore>,
    pool: Pool,
    live: Mutex<HashMap<i64, Arc<Tracker>>>,
    stopping: AtomicBool,
    limits: JobLimits,
    log: Log,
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
    pub fn new(store: Arc<dyn JobStore>, pool: Pool, limits: JobLimits, log: Log) -> Arc<Self> {
        Arc::new(Self {
            store,
            pool,
            live: Mutex::new(HashMap::new()),
            stopping: AtomicBool::new(false),
            limits,
            log,
        })
    }

    fn live(&self) -> std::sync::MutexGuard<'_, HashMap<i64, Arc<Tracker>>> {
        self.live.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Queues again what a dead process left queued or running; how many.
    pub fn recover(self: &Arc<Self>) -> Result<usize, StoreError> {
        self.prune();
        self.store.requeue_running()?;
        let ids = self.store.ids_in(State::Queued)?;
        for &id in &ids {
            let _ = self.enqueue(id, true);
        }
        Ok(ids.len())
    }

    /// Removes the finished jobs the retention does not keep.
    fn prune(&self) {
        if let Err(e) = self.store.prune(self.limits.keep, now_s()) {
            (self.log)(format_args!("removing old jobs: {e}"));
        }
    }

    fn enqueue(self: &Arc<Self>, id: i64, force: bool) -> Result<(), Refused> {
        self.live().insert(id, Arc::new(Tracker::new()));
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

    fn finish(
        &self,
        id: i64,
        to: State,
        progress: (u64, u64),
        result: Option<&str>,
        error: Option<&str>,
    ) {
        let t = Transition {
            from: State::Running,
            to,
            progress,
            result,
            error,
        };
        if let Err(e) = self.store.transition(id, t) {
            (self.log)(format_args!("job {id}: could not record its end: {e}"));
        }
        if to.is_final() {
            self.prune();
        }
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

    /// Runs job `id` on this (worker) thread.
    fn run(&self, id: i64) {
        let tracker = self.live().get(&id).cloned().unwrap_or_default();
        let row = match self.store.get(id) {
            Ok(Some(r)) if r.state == State::Queued && !tracker.cancelled() => r,
            Ok(_) => {
                self.live().remove(&id);
                return;
            }
            Err(e) => {
                (self.log)(format_args!("job {id}: could not read it: {e}"));
                self.live().remove(&id);
                return;
            }
        };
        let start = Transition {
            from: State::Queued,
            to: State::Running,
            progress: (0, 0),
            result: None,
            error: None,
        };
        if !matches!(self.store.transition(id, start), Ok(true)) {
            self.live().remove(&id);
            return;
        }
        let outcome = self.outcome(&row, &tracker);
        let progress = tracker.get();
        let failed = |p: Problem| {
            let text = serde_json::to_string(&p).unwrap_or_default();
            self.finish(id, State::Failed, progress, None, Some(&text));
        };
        match outcome {
            Ok(json) => self.finish(id, State::Succeeded, progress, Some(&json), None),
            Err(RunError::Api(ApiError::Cancelled)) if self.stopping.load(Ordering::SeqCst) => {
                // Interrupted by shutdown, not by a user: the next start runs it again.
                self.finish(id, State::Queued, (0, 0), None, None);
            }
            Err(RunError::Api(ApiError::Cancelled)) => {
                self.finish(id, State::Cancelled, progress, None, None);
            }
            Err(RunError::Api(e)) => failed(Problem::from_api(&e)),
            Err(RunError::TooLarge(limit)) => failed(too_large(limit)),
        }
        self.live().remove(&id);
    }

    /// A job as the API shows it, with live progress while it runs.
    pub fn view(&self, row: Row) -> JobView {
        let (done, total) = match self.live().get(&row.id) {
            Some(t) if !row.state.is_final() => t.get(),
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

    /// Cancels job `id`: a queued job at once, a running one at its next check of the
    /// tracker (within a second). A finished job is left as it is.
    pub fn cancel(&self, id: i64) -> Result<JobView, Problem> {
        let row = match self.store.get(id) {
            Ok(Some(r)) => r,
            Ok(None) => return Err(Problem::not_found(format!("no job {id}"))),
            Err(e) => return Err(store_problem(&e)),
        };
        if !row.state.is_final() {
            if let Some(t) = self.live().get(&id) {
                t.cancel();
            }
            if row.state == State::Queued {
                let t = Transition {
                    from: State::Queued,
                    to: State::Cancelled,
                    progress: row.progress,
                    result: None,
                    error: None,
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
        let live: Vec<Arc<Tracker>> = self.live().values().cloned().collect();
        (self.log)(format_args!(
            "grace period over: cancelling {} unfinished job(s); they run again on the next start",
            live.len()
        ));
        for t in live {
            t.cancel();
        }
        self.pool
            .join_until(Instant::now() + Duration::from_secs(2));
    }
}
