//! The elastic feedforward law (reference: law (8)) on the paper's cases (29) a–d, Table 1,
//! F = 100 N, under both tension forms: the numbers of docs/elastic.md.
//!
//! Run: `cargo run --release -p tether-sim --example feedforward_cases`
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use tether_sim::*;

fn main() -> Result<()> {
    let p = SystemParams::table1();
    let spec = LawSpec::ElasticFeedforward {
        reference: Box::new(LawSpec::paper_law8()),
    };
    let set = SimSettings {
        rtol: 1e-10,
        atol: 1e-12,
        stop_at: StopAt::Docking,
        output_step_s: 0.01,
        ..SimSettings::default()
    };
    println!("law: {}", serde_json::to_string(&spec).unwrap());
    println!(
        "| case | x1(0)/L0 | ε0 | T_ref(0)/EA | L̇(0) (m/s) | peak pay-out (m/s) at t | peak reel-in (m/s) at t | max |L̈| (m/s²) at t |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let cases = [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)];
    for (name, f) in cases {
        let init = InitialState::stretched(p.initial_length_m, f);
        let law = LengthLaw::build(&spec, &p, &init)?;
        let ff = law.as_feedforward().unwrap();
        let ex = ff.rate_extrema();
        println!(
            "| {name} | {f} | {:.3} | {:.5} | {:+.4} | {:.4} at {:.3} | {:.4} at {:.3} | {:.4} at {:.3} |",
            ff.initial_strain(),
            ff.reference_tension(0.0) / p.stiffness_n,
            ff.eval(0.0).ldot,
            ex.max_payout_mps,
            ex.max_payout_time_s,
            ex.max_reel_in_mps,
            ex.max_reel_in_time_s,
            ex.max_accel_mps2,
            ex.max_accel_time_s,
        );
    }
    println!();
    println!("| case | form | docking time (s) | docking speed (m/s) | collisions | peak tension (N) at t | min tension (N) | slack intervals | max |T−T_ref|/max T_ref | max |d−l_ref| (m) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, f) in cases {
        let init = InitialState::stretched(p.initial_length_m, f);
        let law = LengthLaw::build(&spec, &p, &init)?;
        let ff = law.as_feedforward().unwrap();
        for form in [TensionForm::Paper, TensionForm::NoCompression] {
            let r = simulate(&p, form, &law, &init, &set)?;
            let s = &r.summary;
            let dock = s.docking.unwrap();
            let tmax = (0..=1000)
                .map(|i| ff.reference_tension(p.duration_s * i as f64 / 1000.0))
                .fold(0.0, f64::max);
            let (mut dt, mut dl) = (0.0_f64, 0.0_f64);
            for smp in r.trajectory.iter().filter(|x| x.time_s < dock.time_s) {
                dt = dt.max((smp.tension_n - ff.reference_tension(smp.time_s)).abs());
                dl = dl.max(
                    (smp.tug_position_m
                        - smp.debris_position_m
                        - ff.reference().eval(smp.time_s).l)
                        .abs(),
                );
            }
            let slack: Vec<String> = s
                .slack_intervals
                .iter()
                .map(|[a, b]| format!("[{a:.3}, {b:.3}]"))
                .collect();
            println!(
                "| {name} | {} | {:.4} | {:.4} | {} | {:.2} at {:.3} | {:.2} | {} | {:.2e} | {:.2e} |",
                form.name(),
                dock.time_s,
                dock.relative_speed_mps,
                s.collisions,
                s.peak_tension_n,
                s.peak_tension_time_s,
                s.min_tension_n,
                if slack.is_empty() { "none".to_string() } else { slack.join(" ") },
                dt / tmax,
                dl,
            );
        }
    }
    Ok(())
}
