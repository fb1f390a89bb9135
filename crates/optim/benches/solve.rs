//! Benchmarks: the certified peak-tension solve for Table 1 (cosine, 22 terms, F free) and a
//! 100-point Pareto front with 1 and 2 rayon threads.
//!
//! `cargo bench -p tether-optim`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use tether_optim::{pareto, solve, Problem};

fn problem() -> Problem {
    let mut p = Problem::table1();
    p.settings.terms = 22;
    p
}

fn bench_solve(c: &mut Criterion) {
    let p = problem();
    let mut g = c.benchmark_group("solve");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    g.bench_function("table1_cosine22_free_thrust", |b| {
        b.iter(|| solve(black_box(&p)))
    });
    g.finish();
}

fn bench_pareto(c: &mut Criterion) {
    let p = problem();
    let mut g = c.benchmark_group("pareto100");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for threads in [1usize, 2] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
            continue;
        };
        g.bench_function(format!("threads{threads}"), |b| {
            b.iter(|| pool.install(|| pareto(black_box(&p), 100, &|| {})))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_solve, bench_pareto);
criterion_main!(benches);
