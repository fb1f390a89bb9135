//! Criterion benchmarks of the elastic feedforward law, case (29d): building it plain and
//! winch-limited (1 m/s: the limiter's 20 000-cell pass), one evaluation of each, and a
//! Dormand–Prince run (rtol 1e-9) under each.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tether_sim::{
    simulate, FeedforwardOptions, InitialState, LawSpec, LengthLaw, SimSettings, StopAt,
    SystemParams, TensionForm,
};

fn feedforward(c: &mut Criterion) {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let set = SimSettings {
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    };
    let mut g = c.benchmark_group("feedforward_d");
    for (name, speed) in [("plain", None), ("limited_1mps", Some(1.0))] {
        let spec = LawSpec::elastic_feedforward(
            LawSpec::paper_law8(),
            FeedforwardOptions {
                max_reel_speed_mps: speed,
                ..FeedforwardOptions::default()
            },
        );
        g.bench_function(format!("build_{name}"), |b| {
            b.iter(|| LengthLaw::build(black_box(&spec), &p, &init).expect("valid"))
        });
        let law = LengthLaw::build(&spec, &p, &init).expect("valid");
        g.bench_function(format!("eval_{name}"), |b| {
            b.iter(|| black_box(&law).eval(black_box(17.3)))
        });
        g.bench_function(format!("simulate_{name}"), |b| {
            b.iter(|| {
                let r = simulate(
                    &p.with_tension(TensionForm::NoCompression),
                    &law,
                    &init,
                    &set,
                )
                .expect("runs");
                black_box(r.summary.steps)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, feedforward);
criterion_main!(benches);
