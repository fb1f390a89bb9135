//! The untuned tension feedback law of docs/feedback.md on Table 1 at F = 100 N (law (8)
//! reference, k_T 0.002 m/s per N, k_L 0.2 1/s, winch 1 m/s and 0.5 m/s², τ 0.2 s, 10 Hz,
//! one sample of delay, σ_T 2 N): runs at x1(0) = 20, 23 and 26 m beside the open-loop law
//! (8), the energy balance, and the frozen-time stability report.
//!
//! `cargo run -p tether-sim --example feedback_report`
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use tether_sim::*;

fn main() -> Result<(), SimError> {
    let p = SystemParams::table1();
    let options = FeedbackOptions {
        gains: FeedbackGains {
            k_t: 0.002,
            k_l: 0.2,
            schedule: Vec::new(),
        },
        winch: WinchDrive {
            max_speed_mps: 1.0,
            max_accel_mps2: 0.5,
            time_constant_s: 0.2,
        },
        sensors: Sensors {
            sample_rate_hz: 10.0,
            delay_samples: 1,
            tension_bias: 0.0,
            tension_noise_n: 2.0,
            range_noise_m: None,
        },
        seed: 1,
    };
    let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), options);
    let set = SimSettings::default();
    println!("x1(0) m | law        | end       | t_end s | collisions | peak T N | dock speed m/s");
    for x1 in [20.0, 23.0, 26.0] {
        let init = InitialState::stretched(p.initial_length_m, x1 / p.initial_length_m);
        for (name, s) in [
            ("law (8)", LawSpec::paper_law8()),
            ("feedback", spec.clone()),
        ] {
            let law = LengthLaw::build(&s, &p, &init)?;
            let r = simulate(&p, &law, &init, &set)?;
            let m = &r.summary;
            println!(
                "{x1:7} | {name:10} | {:9} | {:7.2} | {:10} | {:8.1} | {}",
                format!("{:?}", m.end_reason),
                m.end_time_s,
                m.collisions,
                m.peak_tension_n,
                m.docking
                    .map_or("-".to_string(), |d| format!("{:.4}", d.relative_speed_mps))
            );
            if let Some(c) = &r.control {
                let e = c.energy;
                println!(
                    "        energy J: thrust {:.1} = ΔKE {:.1} + ΔU {:.1} + damping {:.1} + \
                     winch {:.1} + clamp {:.1}, residual {:.2e}; max |w| {:.3} m/s",
                    e.thrust_work_j,
                    e.kinetic_change_j,
                    e.elastic_change_j,
                    e.damping_j,
                    e.winch_absorbed_j,
                    e.clamp_j,
                    e.residual_j,
                    c.max_payout_rate_mps
                );
            }
        }
    }
    let init = InitialState::at_rest(p.initial_length_m);
    let law = LengthLaw::build(&spec, &p, &init)?;
    let report = stability_report(law.as_feedback().unwrap(), &p, &StabilityOptions::default())?;
    println!("\nstability ({}):", report.method);
    println!("t s   | L_ref m | |z|max  | least ζ | max Re λ 1/s | extra delay s");
    for q in report.points.iter().step_by(4) {
        println!(
            "{:5.1} | {:7.3} | {:.4} | {:7.3} | {:12.3} | {:.3}",
            q.time_s,
            q.length_m,
            q.spectral_radius,
            q.least_damping_ratio,
            q.largest_real_part_per_s,
            q.extra_delay_margin_s
        );
    }
    let first_unstable = report.points.iter().find(|q| q.spectral_radius >= 1.0);
    println!(
        "stable at every frozen time: {}; first unstable frozen time: {}",
        report.stable,
        first_unstable.map_or("none".into(), |q| format!(
            "{:.1} s (L_ref {:.2} m)",
            q.time_s, q.length_m
        ))
    );
    Ok(())
}
