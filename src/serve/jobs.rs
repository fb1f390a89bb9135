//! Long work as jobs: submitted to the store as `queued`, run on the worker pool with a
//! [`Tracker`] for progress and cancellation, finished as `succeeded`, `failed` or
//! `cancelled`. At start the jobs a dead process left queued or running are run again; on
//! shutdown running jobs get a grace period, then are cancelled and queued again.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use axum::http::StatusCode;
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;
use tether_api::ApiError;
use tether_optim::{Observer, Tracker};

use super::kinds::{self, Input, Kind};
use super::pool::{Pool, Refused};
use super::problem::Problem;
use super::store::{Row, State, Store};
use crate::exit::say;

/// Progress of a job: `done` of `total` units (points of a front, rounds of a search).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
pub struct Progress {
    /// Units finished.
    pub done: u64,
    /// Units in all (the best estimate known; 0 before the job reports).
    pub total: u64,
}

/// A job as the API shows it.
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
    /// The result, exactly the CLI's JSON, once it succeeded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result: Option<Value>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<Problem>,
}

/// The jobs: store, pool and the trackers of unfinished jobs.
pub struct Jobs {
    store: Arc<Store>,
    pool: Pool,
    live: Mutex<HashMap<i64, Arc<Tracker>>>,
    stopping: AtomicBool,
}

fn store_problem(e: &rusqlite::Error) -> Problem {
    let mut p = Problem::new(
        StatusCode::SERVICE_UNAVAILABLE,
        "store-unavailable",
        "Job store unavailable",
        format!("the job store failed: {e}"),
    );
    p.retry_after = Some(5);
    p
}

impl Jobs {
    /// Jobs on `store`, run on `pool`.
    pub fn new(store: Arc<Store>, pool: Pool) -> Arc<Self> {
        Arc::new(Self {
            store,
            pool,
            live: Mutex::new(HashMap::new()),
            stopping: AtomicBool::new(false),
        })
    }

    fn live(&self) -> std::sync::MutexGuard<'_, HashMap<i64, Arc<Tracker>>> {
        self.live.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Queues again what a dead process left queued or running; how many.
    pub fn recover(self: &Arc<Self>) -> rusqlite::Result<usize> {
        self.store.requeue_running()?;
        let ids = self.store.ids_in(State::Queued)?;
        for &id in &ids {
            let _ = self.enqueue(id, true);
        }
        Ok(ids.len())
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

    /// Validates and queues a job; its id. 422 for invalid input, 503 when the queue is full.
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
        if self.pool.is_full() {
            return Err(Problem::busy());
        }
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
        if let Err(e) = self
            .store
            .transition(id, State::Running, to, progress, result, error)
        {
            say(format_args!("job {id}: could not record its end: {e}"));
        }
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
                say(format_args!("job {id}: could not read it: {e}"));
                self.live().remove(&id);
                return;
            }
        };
        match self
            .store
            .transition(id, State::Queued, State::Running, (0, 0), None, None)
        {
            Ok(true) => {}
            _ => {
                self.live().remove(&id);
                return;
            }
        }
        let outcome = match kinds::find(&row.kind) {
            None => Err(ApiError::failed(format!("unknown kind `{}`", row.kind))),
            Some(kind) => match serde_json::from_str::<Value>(&row.config) {
                Err(e) => Err(ApiError::failed(format!("stored config unreadable: {e}"))),
                Ok(config) => {
                    let input = Input {
                        config,
                        points: row.points,
                    };
                    let name = format!("job-{id}");
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        (kind.run)(&name, &input, &*tracker)
                    }))
                    .unwrap_or_else(|_| Err(ApiError::failed("the run panicked (a bug)")))
                }
            },
        };
        let progress = tracker.get();
        match outcome {
            Ok(json) => self.finish(id, State::Succeeded, progress, Some(&json), None),
            Err(ApiError::Cancelled) if self.stopping.load(Ordering::SeqCst) => {
                // Interrupted by shutdown, not by a user: the next start runs it again.
                self.finish(id, State::Queued, (0, 0), None, None);
            }
            Err(ApiError::Cancelled) => self.finish(id, State::Cancelled, progress, None, None),
            Err(e) => {
                let p = Problem::from_api(&e);
                let text = serde_json::to_string(&p).unwrap_or_default();
                self.finish(id, State::Failed, progress, None, Some(&text));
            }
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
            result: row.result.and_then(|r| serde_json::from_str(&r).ok()),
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

    /// The newest `limit` jobs.
    pub fn list(&self, limit: usize) -> Result<Vec<JobView>, Problem> {
        let rows = self.store.list(limit).map_err(|e| store_problem(&e))?;
        Ok(rows.into_iter().map(|r| self.view(r)).collect())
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
                self.store
                    .transition(
                        id,
                        State::Queued,
                        State::Cancelled,
                        row.progress,
                        None,
                        None,
                    )
                    .map_err(|e| store_problem(&e))?;
            }
        }
        self.get(id)
    }

    /// The number of jobs in each state (for `/metrics`).
    pub fn counts(&self) -> rusqlite::Result<Vec<(State, u64)>> {
        self.store.counts()
    }

    /// The store (tests).
    #[cfg(test)]
    pub fn store(&self) -> &Store {
        &self.store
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
        say(format_args!(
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
