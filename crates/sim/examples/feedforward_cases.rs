//! The elastic feedforward law (reference: law (8)) on the paper's cases (29) a–d, Table 1,
//! F = 100 N, under both tension forms, unlimited, winch-limited and shaped: the tables of
//! docs/elastic.md.
//!
//! Run: `cargo run --release -p tether-sim --example feedforward_cases` (all tables), or with
//! one argument `needs`, `unlimited`, `speed`, `speed_accel` or `shaping` for one table.
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use tether_sim::*;

const CASES: [(&str, f64); 4] = [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)];
const FORMS: [TensionForm; 2] = [TensionForm::Paper, TensionForm::NoCompression];

fn settings() -> SimSettings {
    SimSettings {
        rtol: 1e-10,
        atol: 1e-12,
        stop_at: StopAt::Docking,
        output_step_s: 0.01,
        docking_radius_m: 0.05,
        ..SimSettings::default()
    }
}

fn spec(o: FeedforwardOptions) -> LawSpec {
    LawSpec::elastic_feedforward(LawSpec::paper_law8(), o)
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("∞".to_string(), |x| format!("{x}"))
}

/// What the plain (unlimited) law asks of the winch.
fn needs(p: &SystemParams) -> Result<()> {
    println!("### Winch needs of the plain law\n");
    println!("| case | x1(0)/L0 | ε0 | T_ref(0)/EA | L̇(0) (m/s) | peak pay-out (m/s) at t | peak reel-in (m/s) at t | max \\|L̈\\| (m/s²) at t |");
    println!("|---|---|---|---|---|---|---|---|");
    for (name, f) in CASES {
        let init = InitialState::stretched(p.initial_length_m, f);
        let law = LengthLaw::build(&spec(FeedforwardOptions::default()), p, &init)?;
        let ff = law.as_feedforward().unwrap();
        let ex = ff.rate_extrema();
        println!(
            "| {name} | {f} | {:.3} | {:.5} | {:+.4} | {:.4} at {:.3} | {:.4} at {:.3} | {:.4} at {:.3} |",
            ff.initial_strain(),
            ff.reference_tension(0.0) / p.tether.stiffness_n,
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
    Ok(())
}

/// The plain law's runs, with the tracking of the reference.
fn unlimited(p: &SystemParams) -> Result<()> {
    println!("### Plain law: docking and tracking\n");
    println!("| case | form | docking time (s) | docking speed (m/s) | collisions | peak tension (N) at t | min tension (N) | slack intervals | max \\|T−T_ref\\|/max T_ref | max \\|d−l_ref\\| (m) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, f) in CASES {
        let init = InitialState::stretched(p.initial_length_m, f);
        let law = LengthLaw::build(&spec(FeedforwardOptions::default()), p, &init)?;
        let ff = law.as_feedforward().unwrap();
        for form in FORMS {
            let r = simulate(&p.with_tension(form), &law, &init, &settings())?;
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
    println!();
    Ok(())
}

/// One row per (case, option set, form): the run and what the winch did.
fn limited_table(p: &SystemParams, title: &str, sets: &[FeedforwardOptions]) -> Result<()> {
    println!("### {title}\n");
    println!("| case | v (m/s) | a (m/s²) | τ (s) | form | docking time (s) | docking speed (m/s) | collisions | peak tension (N) at t | min tension (N) | slack intervals | peak pay-out / reel-in (m/s) | max \\|L̈\\| (m/s²) | limiter active (s) | max \\|L−L*\\| (m) | L(t_k) (m) | law ends (s) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, f) in CASES {
        for o in sets {
            let init = InitialState::stretched(p.initial_length_m, f);
            let law = LengthLaw::build(&spec(*o), p, &init)?;
            let ff = law.as_feedforward().unwrap();
            let ex = ff.rate_extrema();
            let w = ff.winch_report();
            for form in FORMS {
                let r = simulate(&p.with_tension(form), &law, &init, &settings())?;
                let s = &r.summary;
                let dock = s.docking.map_or("—".to_string(), |d| {
                    format!("{:.3} | {:.4}", d.time_s, d.relative_speed_mps)
                });
                println!(
                    "| {name} | {} | {} | {} | {} | {dock} | {} | {:.1} at {:.2} | {:.1} | {} | {:.3} / {:.3} | {:.3} | {} | {} | {} | {:.2} |",
                    fmt_opt(o.max_reel_speed_mps),
                    fmt_opt(o.max_reel_accel_mps2),
                    o.shaping_time_s.map_or("—".to_string(), |x| format!("{x}")),
                    form.name(),
                    s.collisions,
                    s.peak_tension_n,
                    s.peak_tension_time_s,
                    s.min_tension_n,
                    s.slack_intervals.len(),
                    ex.max_payout_mps,
                    ex.max_reel_in_mps,
                    ex.max_accel_mps2,
                    w.map_or("—".to_string(), |w| format!("{:.2}", w.active_time_s)),
                    w.map_or("—".to_string(), |w| format!("{:.3}", w.max_deviation_m)),
                    w.map_or("0".to_string(), |w| format!("{:.3}", w.length_at_target_end_m)),
                    ff.duration(),
                );
            }
        }
    }
    println!();
    Ok(())
}

fn main() -> Result<()> {
    let p = SystemParams::table1();
    let which = std::env::args().nth(1);
    let want = |t: &str| which.as_deref().is_none_or(|w| w == t);
    println!(
        "law: {}\n",
        serde_json::to_string(&spec(FeedforwardOptions::default())).unwrap()
    );
    if want("needs") {
        needs(&p)?;
    }
    if want("unlimited") {
        unlimited(&p)?;
    }
    let speeds = [None, Some(5.0), Some(2.0), Some(1.0), Some(0.5)];
    if want("speed") {
        let sets: Vec<FeedforwardOptions> = speeds
            .iter()
            .map(|&v| FeedforwardOptions {
                max_reel_speed_mps: v,
                ..FeedforwardOptions::default()
            })
            .collect();
        limited_table(&p, "Reel-speed limit only", &sets)?;
    }
    if want("speed_accel") {
        let sets: Vec<FeedforwardOptions> = speeds
            .iter()
            .map(|&v| FeedforwardOptions {
                max_reel_speed_mps: v,
                max_reel_accel_mps2: Some(1.0),
                ..FeedforwardOptions::default()
            })
            .collect();
        limited_table(&p, "Reel-speed limit and |L̈| <= 1 m/s²", &sets)?;
    }
    if want("shaping") {
        let sets: Vec<FeedforwardOptions> = [
            None,
            Some(1.0),
            Some(2.0),
            Some(5.0),
            Some(10.0),
            Some(20.0),
        ]
        .iter()
        .map(|&tau| FeedforwardOptions {
            shaping_time_s: tau,
            ..FeedforwardOptions::default()
        })
        .collect();
        limited_table(&p, "Shaping without limits", &sets)?;
    }
    Ok(())
}
