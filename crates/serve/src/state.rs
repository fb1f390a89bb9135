//! The service's shared state — limits, worker pool, jobs, metrics, token, the solve figure —
//! and the one way a request runs CPU work: on the pool, within the time limit, cancelled past
//! it.

use std::sync::Arc;

use tether_api::{ApiError, Observer, Tracker};

use crate::error::ServeError;
use crate::jobs::Jobs;
use crate::metrics::Metrics;
use crate::options::{Limits, Options, SolveFigure};
use crate::pool::{Pool, Refused};
use crate::problem::Problem;
use crate::store::JobStore;

/// Everything a handler needs.
pub struct App {
    /// The worker pool (shared by synchronous requests and jobs).
    pub pool: Pool,
    /// The jobs.
    pub jobs: Arc<Jobs>,
    /// Request counters and histograms.
    pub metrics: Arc<Metrics>,
    /// The bearer token `/v1` routes require, if any.
    pub token: Option<Vec<u8>>,
    /// Limits.
    pub limits: Limits,
    /// Draws the figure of a solve (`?plot=svg`, the page).
    pub figure: SolveFigure,
}

impl App {
    /// Starts the pool and the jobs on `store`, running again what a dead process left.
    pub fn start(store: Arc<dyn JobStore>, o: &Options) -> Result<Arc<Self>, ServeError> {
        let pool = Pool::new(o.workers.get(), o.queue.get()).map_err(|source| ServeError::Io {
            what: "starting the workers",
            source,
        })?;
        let jobs = Jobs::new(store, pool.clone(), o.limits.jobs, o.log);
        let r = jobs.recover().map_err(ServeError::Recover)?;
        if r.jobs > 0 || r.shards > 0 {
            (o.log)(format_args!(
                "{} unfinished job(s) queued again, and {} shard(s) of split jobs that were running",
                r.jobs, r.shards
            ));
        }
        Ok(Arc::new(Self {
            pool,
            jobs,
            metrics: Arc::new(Metrics::default()),
            token: o.token.clone(),
            limits: o.limits,
            figure: o.solve_figure,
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
        match tokio::time::timeout(self.limits.time_limit, rx).await {
            Err(_) => {
                tracker.cancel();
                Err(Problem::timeout(self.limits.time_limit))
            }
            Ok(Err(_)) => Err(Problem::stopping()),
            Ok(Ok(Err(_))) => Err(Problem::internal("the computation panicked (a bug)")),
            Ok(Ok(Ok(r))) => r.map_err(|e| Problem::from_api(&e)),
        }
    }
}
