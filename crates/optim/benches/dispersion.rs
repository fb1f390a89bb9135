//! Benchmark of the Monte Carlo dispersion engine: Table 1 with law (8), the example
//! dispersion of `docs/dispersion.md` (debris mass, x1(0), thrust, EA), viscoelastic, paper form,
//! Dormand–Prince at rtol 1e-9; samples per second on 1 and 2 rayon threads (target on this
//! 2-core machine: >= 7,000 samples/s). Also the parts of one sample (law build, simulation)
//! and the summary of 10,000 records, to show what dominates. Then a feedback-law sample
//! against an open-loop one on the same draws (`dispersion_feedback`): the tension feedback of
//! `configs/feedback-law8-f100.json` (law (8) as the reference, 10 Hz, one sample of delay,
//! σ_T = 2 N) and law (8) itself, 1 thread (target: the feedback sample at most 2× the
//! open-loop one).
//!
//! `cargo bench -p tether-optim --bench dispersion`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use tether_optim::dispersion::{run_dispersion, summarize, DispersionSettings, Shard};
use tether_optim::Silent;
use tether_sim::{
    simulate, InitialState, LawSpec, LengthLaw, SimSettings, SystemParams, TensionForm,
};

const EXAMPLE: &str = r#"{"samples": 2000, "seed": 1, "model": "viscoelastic", "tension": "paper",
  "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]},
                 "tug_position_m": {"uniform": [20, 26]},
                 "thrust_n": {"normal": {"mean": 100, "std": 2}},
                 "stiffness_n": {"lognormal": {"median": 6000, "sigma": 0.2}}},
  "requirements": {"docking_radius_m": 0.05, "max_docking_speed_mps": 0.1,
                   "max_peak_tension_n": 2000}}"#;

fn bench_dispersion(c: &mut Criterion) {
    let Ok(s) = serde_json::from_str::<DispersionSettings>(EXAMPLE) else {
        return;
    };
    let p = SystemParams::table1();
    let init = InitialState::at_rest(20.0);
    let law = LawSpec::paper_law8();
    let mut g = c.benchmark_group("dispersion_table1_law8");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .throughput(Throughput::Elements(s.samples));
    for threads in [1usize, 2] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
            continue;
        };
        g.bench_function(format!("threads{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    run_dispersion(black_box(&p), &law, &init, &s, Shard::WHOLE, &Silent)
                })
            })
        });
    }
    g.finish();

    // The parts of one sample (a nominal one at x1(0) = 23 m).
    let mut g = c.benchmark_group("dispersion_parts");
    let x0 = InitialState::at_rest(23.0);
    g.bench_function("law_build", |b| {
        b.iter(|| LengthLaw::build(black_box(&law), &p, &x0))
    });
    if let Ok(l) = LengthLaw::build(&law, &p, &x0) {
        let set = SimSettings {
            output_step_s: l.duration(),
            ..SimSettings::default()
        };
        g.bench_function("simulate", |b| {
            b.iter(|| {
                simulate(
                    black_box(&p.with_tension(TensionForm::Paper)),
                    &l,
                    &x0,
                    &set,
                )
            })
        });
    }
    let mut s10k = s.clone();
    s10k.samples = 10_000;
    if let Ok(run) = run_dispersion(&p, &law, &init, &s10k, Shard::WHOLE, &Silent) {
        g.bench_function("summarize_10000", |b| b.iter(|| summarize(black_box(&run))));
    }
    g.finish();
    bench_feedback(c, &s, &p, &init, &law);
}

/// The tension feedback law of `configs/feedback-law8-f100.json`.
const FEEDBACK: &str = r#"{"family": "tension_feedback",
  "reference": {"family": "odd_cosine", "coefficients": [1.0]},
  "gains": {"k_t": 0.002, "k_l": 0.2},
  "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
  "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2},
  "seed": 1}"#;

/// A feedback-law dispersion sample against an open-loop one, the same 500 draws, 1 thread.
fn bench_feedback(
    c: &mut Criterion,
    s: &DispersionSettings,
    p: &SystemParams,
    init: &InitialState,
    open: &LawSpec,
) {
    let Ok(feedback) = serde_json::from_str::<LawSpec>(FEEDBACK) else {
        return;
    };
    let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(1).build() else {
        return;
    };
    let mut s = s.clone();
    s.samples = 500;
    let mut g = c.benchmark_group("dispersion_feedback");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .throughput(Throughput::Elements(s.samples));
    for (name, law) in [("open_loop_law8", open), ("feedback_law8", &feedback)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                pool.install(|| run_dispersion(black_box(p), law, init, &s, Shard::WHOLE, &Silent))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_dispersion);
criterion_main!(benches);
