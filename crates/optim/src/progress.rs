//! Progress and cancellation of long computations: an [`Observer`] the caller passes in.
//!
//! Front ends use it alike: the CLI draws a progress bar, the Python package calls a user's
//! `progress(done, total)` and checks for Ctrl-C, the service records a job's progress and its
//! cancel flag. Long loops (Pareto points, threshold rounds, design iterations, dispersion
//! samples) report after each unit and stop with [`crate::OptimError::Cancelled`] once
//! [`Observer::cancelled`] returns true.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Watches a long computation. Every method has a do-nothing default; the computation calls
/// them from worker threads, hence `Sync`.
pub trait Observer: Sync {
    /// `done` of `total` units are finished. `total` is the best estimate known when called
    /// (a threshold search knows its rounds in advance; a design its iteration budget).
    fn progress(&self, _done: u64, _total: u64) {}
    /// A line saying what is happening, for a log or a status line.
    fn message(&self, _text: &str) {}
    /// Whether the caller asked the computation to stop. Checked between units of work.
    fn cancelled(&self) -> bool {
        false
    }
}

/// An observer that ignores everything and never cancels.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// A thread-safe observer that records the latest progress and carries a cancel flag; the
/// service and the Python bindings share one between the caller and the worker.
#[derive(Debug, Default)]
pub struct Tracker {
    done: AtomicU64,
    total: AtomicU64,
    cancel: AtomicBool,
}

impl Tracker {
    /// A tracker at 0 of 0, not cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the computation to stop at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    /// The latest (done, total).
    pub fn get(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::SeqCst),
            self.total.load(Ordering::SeqCst),
        )
    }
}

impl Observer for Tracker {
    fn progress(&self, done: u64, total: u64) {
        self.done.store(done, Ordering::SeqCst);
        self.total.store(total, Ordering::SeqCst);
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

/// Counts finished units from many threads and forwards each count to an observer.
pub(crate) struct Counter<'a> {
    observer: &'a dyn Observer,
    done: AtomicU64,
    total: u64,
}

impl<'a> Counter<'a> {
    /// Starts at 0 of `total` (and reports it).
    pub(crate) fn new(observer: &'a dyn Observer, total: u64) -> Self {
        observer.progress(0, total);
        Self {
            observer,
            done: AtomicU64::new(0),
            total,
        }
    }

    /// One more unit done.
    pub(crate) fn tick(&self) {
        let d = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        self.observer.progress(d, self.total.max(d));
    }

    /// Err(Cancelled) if the observer asks to stop.
    pub(crate) fn check(&self) -> crate::Result<()> {
        if self.observer.cancelled() {
            Err(crate::OptimError::Cancelled)
        } else {
            Ok(())
        }
    }
}
