//! Benchmarks of the viscoelastic scenario tools (docs/elastic.md): the thrust threshold of law (8) for
//! the paper's cases (29) a–d under both tension forms to 0.5 N, on 1 and 2 rayon threads
//! (target: under 1 s with 2), and one full winch-limited design of cases a–d, both forms,
//! 1 m/s winch, docking speed ≤ 0.1 m/s, on 2 threads (target: under 60 s).
//!
//! `cargo bench -p tether-optim --bench elastic`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use tether_optim::{design, min_thrust, ElasticProblem, Silent};
use tether_optim::{ElasticObjective, ElasticSettings, Forms};
use tether_sim::{LawSpec, SystemParams};

fn bench_threshold(c: &mut Criterion) {
    let p = ElasticProblem {
        system: SystemParams::table1(),
        settings: ElasticSettings {
            objective: ElasticObjective::MinThrust,
            law: Some(LawSpec::paper_law8()),
            tension: Forms::both(),
            ..ElasticSettings::default()
        },
    };
    let mut g = c.benchmark_group("threshold_law8_abcd_both_forms");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for threads in [1usize, 2] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
            continue;
        };
        g.bench_function(format!("threads{threads}"), |b| {
            b.iter(|| pool.install(|| min_thrust(black_box(&p), &LawSpec::paper_law8(), &Silent)))
        });
    }
    g.finish();
}

fn bench_design(c: &mut Criterion) {
    let p = ElasticProblem {
        system: SystemParams::table1(),
        settings: ElasticSettings {
            tension: Forms::both(),
            max_reel_speed_mps: Some(1.0),
            max_docking_speed_mps: Some(0.1),
            ..ElasticSettings::default()
        },
    };
    let mut g = c.benchmark_group("design_abcd_both_forms_winch1");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    if let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(2).build() {
        g.bench_function("threads2", |b| {
            b.iter(|| pool.install(|| design(black_box(&p), &Silent)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_threshold, bench_design);
criterion_main!(benches);
