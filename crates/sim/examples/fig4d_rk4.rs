//! One Fig. 4d run with RK4 at 1 ms (Table 1, F = 100 N, x1(0) = 1.3 L0, to docking), repeated
//! N times (first argument, default 1): the run `docs/performance.md` counts instructions of.
//!
//! `cargo run --release -p tether-sim --example fig4d_rk4 -- 200` prints the mean time per run;
//! `valgrind --tool=callgrind target/release/examples/fig4d_rk4` counts instructions. A second
//! argument `bare` runs the benchmarks' reference bare loop instead, over the same span;
//! `dopri` runs Dormand–Prince at the default tolerances instead of RK4.
#![allow(clippy::print_stdout)]

#[path = "../benches/bare_rk4.rs"]
mod bare_rk4;

use tether_sim::{
    simulate, InitialState, Integrator, LawSpec, LengthLaw, SimError, SimSettings, StopAt,
    SystemParams, TensionForm,
};

fn main() -> Result<(), SimError> {
    let p = SystemParams::table1();
    let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s)?;
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let set = SimSettings {
        integrator: Integrator::Rk4,
        stop_at: StopAt::Docking,
        output_step_s: 0.1,
        ..SimSettings::default()
    };
    let n: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
        .max(1);
    let mode = std::env::args().nth(2).unwrap_or_default();
    let bare = mode == "bare";
    let set = if mode == "dopri" {
        SimSettings {
            integrator: Integrator::Dopri5,
            ..set
        }
    } else {
        set
    };
    let end = if bare {
        simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set)?
            .summary
            .end_time_s
    } else {
        0.0
    };
    let mut steps = 0;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        steps = if bare {
            let n = (end / set.step_s).floor() as u64;
            std::hint::black_box(bare_rk4::bare_rk4(&p, init.tug_position_m, set.step_s, n));
            n
        } else {
            simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set)?
                .summary
                .steps
        };
    }
    let per_run = t0.elapsed().as_secs_f64() / f64::from(n);
    println!(
        "{steps} steps a run, {:.3} ms a run, {:.2} M steps/s",
        per_run * 1e3,
        steps as f64 / per_run / 1e6
    );
    Ok(())
}
