//! Long calls from Python: the computation runs on a worker thread with the GIL released while
//! the calling thread waits for it, waking at [`POLL`] (20 Hz) to attach to Python, run
//! pending signal handlers (`Python::check_signals`: Ctrl-C raises `KeyboardInterrupt` there)
//! and call the caller's `progress(done, total)` with the latest count.
//!
//! The polling is done by the calling thread, not from inside [`Observer::cancelled`]: the
//! library calls its observer from rayon's worker threads, and Python runs signal handlers on
//! the main thread only, so a check made there would never see Ctrl-C. Any exception raised
//! while polling (the `KeyboardInterrupt`, or one raised by the callback) sets the cancel
//! flag; the computation stops at its next check with `ApiError::Cancelled`, its partial
//! result is dropped and the exception is raised, so the module is left as it was.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;
use tether_api::ApiError;
use tether_optim::Observer;

use crate::error::to_py;

/// How often the waiting caller attaches to Python: 20 Hz.
pub const POLL: Duration = Duration::from_millis(50);

/// The observer shared by the computation (which counts and checks) and the waiting caller
/// (which reads the count and may cancel).
#[derive(Debug, Default)]
pub struct Watch {
    done: AtomicU64,
    total: AtomicU64,
    cancel: AtomicBool,
}

impl Watch {
    /// Asks the computation to stop at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    /// The latest (done, total). `done` never goes back, though worker threads may report
    /// their counts out of order.
    pub fn get(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::SeqCst),
            self.total.load(Ordering::SeqCst),
        )
    }
}

impl Observer for Watch {
    fn progress(&self, done: u64, total: u64) {
        self.done.fetch_max(done, Ordering::SeqCst);
        self.total.store(total, Ordering::SeqCst);
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

/// One wake-up of the waiting caller: signals first, then the callback if the count moved.
fn poll(
    py: Python<'_>,
    watch: &Watch,
    callback: Option<&Py<PyAny>>,
    reported: &mut Option<(u64, u64)>,
) -> PyResult<()> {
    py.check_signals()?;
    if let Some(cb) = callback {
        let now = watch.get();
        if now.1 > 0 && *reported != Some(now) {
            *reported = Some(now);
            cb.call1(py, now)?;
        }
    }
    Ok(())
}

/// Runs `work` with the GIL released on a worker thread, the caller polling as the module
/// docs say; returns its result, or the exception raised while it ran.
pub fn watched<T, W>(py: Python<'_>, progress: Option<&Bound<'_, PyAny>>, work: W) -> PyResult<T>
where
    T: Send,
    W: FnOnce(&dyn Observer) -> Result<T, ApiError> + Send,
{
    let callback: Option<Py<PyAny>> = progress.map(|p| p.clone().unbind());
    let watch = Watch::default();
    let (result, pending) = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel::<()>();
            let w = &watch;
            let worker = std::thread::Builder::new()
                .name("tether-opt".into())
                .spawn_scoped(s, move || {
                    let r = work(w);
                    let _ = tx.send(());
                    r
                });
            let worker = match worker {
                Ok(h) => h,
                Err(e) => {
                    return (
                        Err(ApiError::failed(format!("could not start a thread: {e}"))),
                        None,
                    )
                }
            };
            let mut pending: Option<PyErr> = None;
            let mut reported = None;
            loop {
                // Finished (a message) or gone (a panic dropped the sender): poll once more
                // so the last count is reported, then collect.
                let finished = !matches!(rx.recv_timeout(POLL), Err(RecvTimeoutError::Timeout));
                if pending.is_none() {
                    if let Err(e) =
                        Python::attach(|py| poll(py, w, callback.as_ref(), &mut reported))
                    {
                        w.cancel();
                        pending = Some(e);
                    }
                }
                if finished {
                    break;
                }
            }
            let r = worker
                .join()
                .unwrap_or_else(|_| Err(ApiError::failed("the computation panicked")));
            (r, pending)
        })
    });
    if let Some(e) = pending {
        return Err(e);
    }
    result.map_err(|e| to_py(py, &e))
}
