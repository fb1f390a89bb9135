//! Benchmarks: the certified peak-tension solve for Table 1 (cosine, 22 terms, F free; target
//! median < 10 ms), the same at F = 100 N with 20 terms and T_min = 0 (the 79.03 N figure), and
//! a 100-point Pareto front with 1 and 2 rayon threads (target < 0.5 s with 2 threads and
//! ≥ 1.7× faster than with 1). Measured figures: docs/optimisation.md, "Speed".
//!
//! `cargo bench -p tether-optim --bench solve`

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use std::hint::black_box;
use std::time::Duration;
use tether_optim::{pareto, solve, Problem, Silent};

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
    let mut fixed = Problem::table1();
    fixed.settings.terms = 20;
    fixed.settings.min_tension_n = 0.0;
    fixed.settings.thrust_n = tether_optim::ThrustSpec::Fixed(100.0);
    g.bench_function("table1_cosine20_f100", |b| {
        b.iter(|| solve(black_box(&fixed)))
    });
    g.finish();
}

fn bench_pareto(c: &mut Criterion) {
    let p = problem();
    let mut g = c.benchmark_group("pareto100");
    // Flat sampling: each iteration takes a few hundred ms.
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .measurement_time(Duration::from_secs(10));
    for threads in [1usize, 2] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
            continue;
        };
        g.bench_function(format!("threads{threads}"), |b| {
            b.iter(|| pool.install(|| pareto(black_box(&p), 100, &Silent)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_solve, bench_pareto);
criterion_main!(benches);
