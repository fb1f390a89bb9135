//! Criterion benchmarks of the viscoelastic model: Fig. 4d (F = 100 N, x1(0) = 1.3 L0, continue
//! through collisions) over the whole manoeuvre with RK4 at 1e-3 s and Dormand–Prince at 1e-9,
//! and beside them a reference bare loop: a hand-inlined RK4 of the same equations with no
//! events, extremes or work, so the simulator's overhead is measured against it
//! (docs/performance.md, "Simulation").

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

mod bare_rk4;
use bare_rk4::bare_rk4;
use tether_sim::{
    simulate, InitialState, Integrator, LawSpec, LengthLaw, SimSettings, StopAt, SystemParams,
    TensionForm,
};

fn fig4d(c: &mut Criterion) {
    let p = SystemParams::table1();
    let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s)
        .expect("law (8) is valid");
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let mut g = c.benchmark_group("fig4d");
    for (name, integrator) in [
        ("rk4_1e-3", Integrator::Rk4),
        ("dopri5_1e-9", Integrator::Dopri5),
    ] {
        let set = SimSettings {
            integrator,
            stop_at: StopAt::Docking,
            output_step_s: 0.1,
            ..SimSettings::default()
        };
        let steps = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set)
            .expect("runs")
            .summary
            .steps;
        g.throughput(Throughput::Elements(steps));
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = simulate(
                    black_box(&p.with_tension(TensionForm::Paper)),
                    &law,
                    &init,
                    &set,
                )
                .expect("runs");
                black_box(r.summary.steps)
            })
        });
    }
    // The bare loop over the same span (to the docking time of the RK4 run), 1 ms steps.
    let set = SimSettings {
        integrator: Integrator::Rk4,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    };
    let end = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set)
        .expect("runs")
        .summary
        .end_time_s;
    let h = 1e-3;
    let n = (end / h).floor() as u64;
    g.throughput(Throughput::Elements(n));
    g.bench_function("bare_rk4_1e-3", |b| {
        b.iter(|| black_box(bare_rk4(black_box(&p), init.tug_position_m, h, n)))
    });
    g.finish();
}

criterion_group!(benches, fig4d);
criterion_main!(benches);
