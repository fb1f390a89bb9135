//! Long calls from Python: the computation runs on a worker thread with the GIL released while
//! the calling thread waits for it, waking at [`POLL`] (20 Hz) to attach to Python, run
//! pending signal handlers (`Python::check_signals`: Ctrl-C raises `KeyboardInterrupt` there),
//! look at the call's [`Stop`] (its `cancel` handle's `is_set()` and its `timeout`) and call
//! the caller's `progress(done, total)` with the latest count.
//!
//! The polling is done by the calling thread, not from inside [`Observer::cancelled`]: the
//! library calls its observer from rayon's worker threads, and Python runs signal handlers on
//! the main thread only, so a check made there would never see Ctrl-C. Any exception raised
//! while polling (the `KeyboardInterrupt`, or one raised by the callback) sets the cancel
//! flag; the computation stops at its next check with `ApiError::Cancelled`, its partial
//! result is dropped and the exception is raised, so the module is left as it was. A set
//! `cancel` handle raises `tether_opt.Cancelled`, a passed timeout `tether_opt.TimedOut`, the
//! same way. Ctrl-C reaches only the main thread; a call on another thread is stopped from
//! any thread through its `cancel` handle (docs/python.md).

use std::time::Instant;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;
use tether_api::ApiError;
use tether_api::Observer;

use crate::error::{cancelled, to_py};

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

/// What else stops a watched call: a cancel handle (any object with `is_set()`, such as a
/// `threading.Event`, set from any thread) and a timeout.
#[derive(Debug, Default)]
pub struct Stop {
    /// The handle; the call stops once `is_set()` is true.
    pub cancel: Option<Py<PyAny>>,
    /// The timeout in seconds (finite and > 0: the Python half checks it).
    pub timeout_s: Option<f64>,
}

impl Stop {
    /// A stop from the arguments of a call.
    pub fn new(cancel: Option<&Bound<'_, PyAny>>, timeout_s: Option<f64>) -> Self {
        Self {
            cancel: cancel.map(|c| c.clone().unbind()),
            timeout_s,
        }
    }

    /// Whether a caller asked for anything to be watched beyond Ctrl-C.
    pub fn is_set(&self) -> bool {
        self.cancel.is_some() || self.timeout_s.is_some()
    }

    /// The instant the timeout passes, from `start`; `None` for no timeout or one too long
    /// to be an instant (it never passes).
    fn deadline(&self, start: Instant) -> Option<Instant> {
        let d = Duration::try_from_secs_f64(self.timeout_s?).ok()?;
        start.checked_add(d)
    }

    /// The exception of a set handle or a passed deadline, if either.
    fn check(&self, py: Python<'_>, deadline: Option<Instant>) -> PyResult<()> {
        if let Some(c) = &self.cancel {
            if c.call_method0(py, "is_set")?.is_truthy(py)? {
                return Err(cancelled(py, false, "cancelled: the cancel handle was set"));
            }
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            let s = self.timeout_s.unwrap_or_default();
            let message = format!("stopped after its timeout of {} s", tether_api::number(s));
            return Err(cancelled(py, true, &message));
        }
        Ok(())
    }
}

/// One wake-up of the waiting caller: signals first, then the stop, then the callback if the
/// count moved.
fn poll(
    py: Python<'_>,
    watch: &Watch,
    stop: (&Stop, Option<Instant>),
    callback: Option<&Py<PyAny>>,
    reported: &mut Option<(u64, u64)>,
) -> PyResult<()> {
    py.check_signals()?;
    stop.0.check(py, stop.1)?;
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
/// docs say; returns its result, or the exception raised while it ran. A handle already set
/// stops the call before it starts.
pub fn watched<T, W>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    stop: &Stop,
    work: W,
) -> PyResult<T>
where
    T: Send,
    W: FnOnce(&dyn Observer) -> Result<T, ApiError> + Send,
{
    let deadline = stop.deadline(Instant::now());
    stop.check(py, deadline)?;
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
                    if let Err(e) = Python::attach(|py| {
                        poll(py, w, (stop, deadline), callback.as_ref(), &mut reported)
                    }) {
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
