//! The bounded worker pool: a fixed set of threads fed by a queue of limited length. A task
//! offered to a full queue is refused at once (the caller answers 503), so the service's
//! memory and latency stay bounded under overload.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Instant;

/// A unit of CPU work.
pub type Task = Box<dyn FnOnce() + Send + 'static>;

/// The queue was full (or the pool stopped): the task was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// Every worker is busy and `capacity` tasks wait.
    Full,
    /// The pool is shutting down.
    Closed,
}

struct Queue {
    tasks: VecDeque<Task>,
    closed: bool,
}

struct Shared {
    queue: Mutex<Queue>,
    ready: Condvar,
    capacity: usize,
    busy: AtomicUsize,
}

/// A fixed pool of worker threads with a bounded queue.
#[derive(Clone)]
pub struct Pool {
    shared: Arc<Shared>,
    workers: usize,
    handles: Arc<Mutex<Vec<JoinHandle<()>>>>,
}

impl Pool {
    /// Starts `workers` threads that take tasks from a queue holding at most `capacity`.
    pub fn new(workers: usize, capacity: usize) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue {
                tasks: VecDeque::new(),
                closed: false,
            }),
            ready: Condvar::new(),
            capacity,
            busy: AtomicUsize::new(0),
        });
        let mut handles = Vec::new();
        for i in 0..workers {
            let s = Arc::clone(&shared);
            handles.push(
                std::thread::Builder::new()
                    .name(format!("tether-worker-{i}"))
                    .spawn(move || work(&s))?,
            );
        }
        Ok(Self {
            shared,
            workers,
            handles: Arc::new(Mutex::new(handles)),
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Queue> {
        self.shared
            .queue
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Queues a task unless the queue is full or closed.
    pub fn try_submit(&self, task: Task) -> Result<(), Refused> {
        let mut q = self.lock();
        if q.closed {
            return Err(Refused::Closed);
        }
        if q.tasks.len() >= self.shared.capacity {
            return Err(Refused::Full);
        }
        q.tasks.push_back(task);
        drop(q);
        self.shared.ready.notify_one();
        Ok(())
    }

    /// Queues a task whatever the queue's length (jobs recovered at start, which the store
    /// already holds), unless the pool is closed.
    pub fn submit(&self, task: Task) -> Result<(), Refused> {
        let mut q = self.lock();
        if q.closed {
            return Err(Refused::Closed);
        }
        q.tasks.push_back(task);
        drop(q);
        self.shared.ready.notify_one();
        Ok(())
    }

    /// Tasks waiting for a worker.
    pub fn depth(&self) -> usize {
        self.lock().tasks.len()
    }

    /// The queue's capacity.
    pub fn capacity(&self) -> usize {
        self.shared.capacity
    }

    /// Workers running a task now.
    pub fn busy(&self) -> usize {
        self.shared.busy.load(Ordering::SeqCst)
    }

    /// The number of worker threads.
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Whether a new task would be refused.
    pub fn is_full(&self) -> bool {
        let q = self.lock();
        q.closed || q.tasks.len() >= self.shared.capacity
    }

    /// Stops taking tasks and drops the waiting ones (their callers see their reply channel
    /// close); running tasks go on.
    pub fn close(&self) {
        let mut q = self.lock();
        q.closed = true;
        q.tasks.clear();
        drop(q);
        self.shared.ready.notify_all();
    }

    /// Waits until every worker has exited or `deadline` passes; whether they all did.
    pub fn join_until(&self, deadline: Instant) -> bool {
        loop {
            let mut hs = self.handles.lock().unwrap_or_else(PoisonError::into_inner);
            hs.retain(|h| !h.is_finished());
            if hs.is_empty() {
                return true;
            }
            drop(hs);
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
}

fn work(s: &Shared) {
    loop {
        let task = {
            let mut q = s.queue.lock().unwrap_or_else(PoisonError::into_inner);
            loop {
                if q.closed {
                    return;
                }
                if let Some(t) = q.tasks.pop_front() {
                    break t;
                }
                q = s.ready.wait(q).unwrap_or_else(PoisonError::into_inner);
            }
        };
        s.busy.fetch_add(1, Ordering::SeqCst);
        // A panicking task (a bug, never user input) must not take its worker down.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(task));
        s.busy.fetch_sub(1, Ordering::SeqCst);
    }
}
