//! The Rust side of the Python overhead figures: the request layer's calls that the Python
//! functions wrap, timed in Rust (docs/performance.md, "Python package"; the Python side is
//! `crates/py/bench/bench.py`).
//!
//! `cargo bench -p tether-opt-py --bench api`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use tether_api::{Config, Document, Silent};

/// The config of the 50,000-sample run: output every 0.9 ms up to docking at 48.41 s.
const FIFTY_K: &[u8] = br#"{"simulation": {"output_step_s": 0.0009}}"#;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("api");
    g.sample_size(30).measurement_time(Duration::from_secs(4));
    let cfg = Config::default();
    g.bench_function("solve_default", |b| {
        b.iter(|| tether_api::solve("default", black_box(&cfg), &Silent))
    });
    g.bench_function("solve_default_to_value", |b| {
        b.iter(|| {
            let r = tether_api::solve("default", black_box(&cfg), &Silent);
            r.map(|r| serde_json::to_value(&r))
        })
    });
    g.bench_function("simulate_50k", |b| {
        b.iter(|| {
            let doc = Document::from_bytes(black_box(FIFTY_K));
            doc.and_then(|d| tether_api::simulate("default", &d))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
