//! Prometheus metrics in the text exposition format: requests by route and status, a latency
//! histogram by route, the queue's depth and capacity, busy workers, jobs by state, and this
//! replica's work on the store (claims, reruns, lease expiries, store latency).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use axum::extract::{MatchedPath, Request};
use axum::middleware::Next;
use axum::response::Response;

use crate::store::State;

/// Upper bounds of the latency histogram's buckets (seconds).
const BUCKETS: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 10.0, 30.0,
];

#[derive(Debug, Default, Clone)]
struct Histogram {
    counts: [u64; BUCKETS.len()],
    count: u64,
    sum: f64,
}

#[derive(Debug, Default)]
struct Inner {
    requests: BTreeMap<(String, String, u16), u64>,
    latency: BTreeMap<(String, String), Histogram>,
}

/// The counters.
#[derive(Debug, Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
    connections: AtomicUsize,
}

/// The gauges of one exposition, read from the pool and the store by the caller.
#[derive(Debug, Clone, Default)]
pub struct Gauges {
    /// Tasks waiting for a worker.
    pub queue_depth: usize,
    /// Tasks that may wait.
    pub queue_capacity: usize,
    /// Workers running a task.
    pub busy: usize,
    /// Worker threads.
    pub workers: usize,
    /// Connections open now.
    pub connections: usize,
    /// Jobs by state (absent when the store does not answer).
    pub jobs: Option<Vec<(State, u64)>>,
    /// This replica's counters of its work on the store.
    pub replica: Arc<Replica>,
}

/// What one replica did with the store since it started (counters only grow).
#[derive(Debug, Default)]
pub struct Replica {
    /// Jobs and shards it claimed.
    pub claims: AtomicU64,
    /// Of those, claims of a job or shard that had run before (its earlier lease expired).
    pub reruns: AtomicU64,
    /// Leases (of any replica) it found expired and queued again.
    pub lease_expiries: AtomicU64,
    /// Jobs it was running when it found it no longer held them (cancelled elsewhere, or
    /// its lease had expired).
    pub leases_lost: AtomicU64,
    /// Store calls made by its job runner (claims, heartbeats, ends, expiries).
    pub store_calls: AtomicU64,
    /// Their total duration, nanoseconds.
    pub store_nanos: AtomicU64,
}

impl Replica {
    /// Adds `n` to `counter`.
    pub fn add(counter: &AtomicU64, n: u64) {
        counter.fetch_add(n, Ordering::Relaxed);
    }

    /// Runs the store call `f`, counting it and its duration.
    pub fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let r = f();
        let nanos = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        Self::add(&self.store_calls, 1);
        Self::add(&self.store_nanos, nanos);
        r
    }

    fn render(&self, s: &mut String) {
        let get = |c: &AtomicU64| c.load(Ordering::Relaxed);
        let counters = [
            (
                "tether_claims_total",
                "Jobs and shards of split jobs this replica claimed.",
                &self.claims,
            ),
            (
                "tether_reruns_total",
                "Claims of a job or shard that had run before (its lease expired).",
                &self.reruns,
            ),
            (
                "tether_lease_expiries_total",
                "Expired leases this replica queued again.",
                &self.lease_expiries,
            ),
            (
                "tether_leases_lost_total",
                "Running jobs this replica found it no longer held.",
                &self.leases_lost,
            ),
        ];
        for (name, help, c) in counters {
            let _ = writeln!(
                s,
                "# HELP {name} {help}\n# TYPE {name} counter\n{name} {}",
                get(c)
            );
        }
        let _ = writeln!(
            s,
            "# HELP tether_store_seconds Store calls of the job runner.\n\
             # TYPE tether_store_seconds summary\n\
             tether_store_seconds_sum {}\ntether_store_seconds_count {}",
            get(&self.store_nanos) as f64 * 1e-9,
            get(&self.store_calls)
        );
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

impl Metrics {
    /// Counts a connection opened; its guard counts it closed when dropped.
    pub fn connection(self: &Arc<Self>) -> ConnectionGuard {
        self.connections.fetch_add(1, Ordering::SeqCst);
        ConnectionGuard(Arc::clone(self))
    }

    /// Connections open now.
    pub fn connections(&self) -> usize {
        self.connections.load(Ordering::SeqCst)
    }

    /// Records one answered request.
    pub fn observe(&self, method: &str, route: &str, status: u16, seconds: f64) {
        let mut m = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        *m.requests
            .entry((method.to_string(), route.to_string(), status))
            .or_default() += 1;
        let h = m
            .latency
            .entry((method.to_string(), route.to_string()))
            .or_default();
        for (c, b) in h.counts.iter_mut().zip(BUCKETS) {
            if seconds <= b {
                *c += 1;
            }
        }
        h.count += 1;
        h.sum += seconds;
    }

    /// The exposition text, with the gauges read by the caller.
    pub fn render(&self, g: &Gauges) -> String {
        let mut s = String::new();
        {
            let m = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
            s.push_str(
                "# HELP tether_http_requests_total HTTP requests answered, by route and status.\n",
            );
            s.push_str("# TYPE tether_http_requests_total counter\n");
            for ((method, route, status), n) in &m.requests {
                let _ = writeln!(
                    s,
                    "tether_http_requests_total{{method=\"{}\",route=\"{}\",status=\"{status}\"}} {n}",
                    escape(method),
                    escape(route)
                );
            }
            s.push_str("# HELP tether_http_request_duration_seconds Time to answer a request.\n");
            s.push_str("# TYPE tether_http_request_duration_seconds histogram\n");
            for ((method, route), h) in &m.latency {
                let labels = format!("method=\"{}\",route=\"{}\"", escape(method), escape(route));
                for (c, b) in h.counts.iter().zip(BUCKETS) {
                    let _ = writeln!(
                        s,
                        "tether_http_request_duration_seconds_bucket{{{labels},le=\"{b}\"}} {c}"
                    );
                }
                let _ = writeln!(
                    s,
                    "tether_http_request_duration_seconds_bucket{{{labels},le=\"+Inf\"}} {}",
                    h.count
                );
                let _ = writeln!(
                    s,
                    "tether_http_request_duration_seconds_sum{{{labels}}} {}",
                    h.sum
                );
                let _ = writeln!(
                    s,
                    "tether_http_request_duration_seconds_count{{{labels}}} {}",
                    h.count
                );
            }
        }
        let gauges = [
            (
                "tether_queue_depth",
                "Tasks waiting for a worker.",
                g.queue_depth,
            ),
            (
                "tether_queue_capacity",
                "Tasks that may wait for a worker.",
                g.queue_capacity,
            ),
            ("tether_workers_busy", "Workers running a task.", g.busy),
            ("tether_workers", "Worker threads.", g.workers),
            ("tether_connections", "Connections open now.", g.connections),
        ];
        for (name, help, v) in gauges {
            let _ = writeln!(s, "# HELP {name} {help}\n# TYPE {name} gauge\n{name} {v}");
        }
        if let Some(counts) = &g.jobs {
            s.push_str(
                "# HELP tether_jobs Jobs in the store, by state.\n# TYPE tether_jobs gauge\n",
            );
            for (state, n) in counts.iter() {
                let _ = writeln!(s, "tether_jobs{{state=\"{}\"}} {n}", state.as_str());
            }
        }
        g.replica.render(&mut s);
        s
    }
}

/// An open connection, counted in [`Metrics`] until dropped.
#[derive(Debug)]
pub struct ConnectionGuard(Arc<Metrics>);

impl Drop for ConnectionGuard {
    fn drop(&mut self) {
        self.0.connections.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The middleware that records every request under its route's pattern.
pub async fn track(
    axum::extract::State(metrics): axum::extract::State<Arc<Metrics>>,
    req: Request,
    next: Next,
) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_string(), |p| p.as_str().to_string());
    let method = req.method().to_string();
    let start = Instant::now();
    let r = next.run(req).await;
    metrics.observe(
        &method,
        &route,
        r.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    r
}
