//! The service's shared state — settings, worker pool, jobs, metrics, token — and the one way
//! a request runs CPU work: on the pool, within the time limit, cancelled past it.

use std::sync::Arc;
use std::time::Duration;

use tether_api::ApiError;
use tether_optim::{Observer, Tracker};

use super::jobs::Jobs;
use super::metrics::Metrics;
use super::pool::{Pool, Refused};
use super::problem::Problem;
use super::store::Store;

/// Limits of the service.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Time limit of a synchronous request.
    pub time_limit: Duration,
    /// Largest request body (bytes).
    pub body_limit: usize,
    /// Grace period of running jobs on shutdown.
    pub grace: Duration,
}

/// Everything a handler needs.
pub struct App {
    /// The worker pool (shared by synchronous requests and jobs).
    pub pool: Pool,
    /// The jobs.
    pub jobs: Arc<Jobs>,
    /// Request counters and histograms.
    pub metrics: Metrics,
    /// The bearer token `/v1` routes require, if any.
    pub token: Option<Vec<u8>>,
    /// Limits.
    pub settings: Settings,
}

impl App {
    /// Starts the pool and the jobs on `store`, running again what a dead process left.
    pub fn start(
        store: Store,
        workers: usize,
        queue: usize,
        token: Option<Vec<u8>>,
        settings: Settings,
    ) -> anyhow::Result<Arc<Self>> {
        let pool = Pool::new(workers, queue)?;
        let jobs = Jobs::new(Arc::new(store), pool.clone());
        let n = jobs.recover()?;
        if n > 0 {
            crate::exit::say(format_args!("{n} unfinished job(s) queued again"));
        }
        Ok(Arc::new(Self {
            pool,
            jobs,
            metrics: Metrics::default(),
            token,
            settings,
        }))
    }

    /// Runs `f` on a worker and waits for it within the time limit: 503 when the queue is
    /// full, 504 (and the observer cancelled) past the limit, the library's error as a
    /// problem otherwise.
    pub async fn compute<T, F>(&self, f: F) -> Result<T, Problem>
    where
        T: Send + 'static,
        F: FnOnce(&dyn Observer) -> Result<T, ApiError> + Send + 'static,
    {
        let tracker = Arc::new(Tracker::new());
        let (tx, rx) = tokio::sync::oneshot::channel();
        let t = Arc::clone(&tracker);
        let task = Box::new(move || {
            if t.cancelled() {
                return;
            }
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&*t)));
            let _ = tx.send(r);
        });
        self.pool.try_submit(task).map_err(|why| match why {
            Refused::Full => Problem::busy(),
            Refused::Closed => Problem::stopping(),
        })?;
        match tokio::time::timeout(self.settings.time_limit, rx).await {
            Err(_) => {
                tracker.cancel();
                Err(Problem::timeout(self.settings.time_limit))
            }
            Ok(Err(_)) => Err(Problem::stopping()),
            Ok(Ok(Err(_))) => Err(Problem::internal("the computation panicked (a bug)")),
            Ok(Ok(Ok(r))) => r.map_err(|e| Problem::from_api(&e)),
        }
    }
}
