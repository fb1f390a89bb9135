//! The viscoelastic path of a mission design, end to end: the thrust threshold of the paper's
//! law (8) over its capture cases (29) a–d under both tension forms, then a winch-limited
//! feedforward design for the same cases, each re-checked by an independent evaluation.
//!
//! `cargo run --release -p tether-optim --example design_mission`

use tether_optim::{
    design, evaluate, first_violation, min_thrust, ElasticObjective, ElasticProblem,
    ElasticSettings, Forms, Observer, Status,
};
use tether_sim::{LawSpec, SystemParams};

/// Prints the design's progress messages on one line.
struct Log;

impl Observer for Log {
    fn message(&self, text: &str) {
        eprintln!("  … {text}");
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let system = SystemParams::table1();

    // 1. The least thrust at which law (8) captures in every case and form (to 0.5 N).
    let threshold = ElasticProblem {
        system,
        settings: ElasticSettings {
            objective: ElasticObjective::MinThrust,
            law: Some(LawSpec::paper_law8()),
            tension: Forms::both(),
            ..ElasticSettings::default()
        },
    };
    let th = min_thrust(&threshold, &LawSpec::paper_law8(), &Log)?;
    println!("law (8), cases (29) a–d, paper and no_compression forms:");
    match (th.status, th.thrust_n, th.failing_below_n) {
        (Status::Optimal, Some(f), Some(below)) => {
            println!("  threshold thrust   {f:.2} N (fails at {below:.2} N)");
            let worst = th
                .scenarios
                .iter()
                .map(|o| o.peak_tension_n)
                .fold(0.0, f64::max);
            println!("  peak tension there {worst:.1} N");
            if let Some((o, v)) = first_violation(&th.scenarios_below) {
                println!(
                    "  just below: scenario {} under {} — {}",
                    o.scenario,
                    o.tension.name(),
                    v.message
                );
            }
        }
        _ => println!("  no threshold: {}", th.message.unwrap_or_default()),
    }

    // 2. A feedforward design with a 1 m/s winch and a soft docking (≤ 0.1 m/s).
    let mission = ElasticProblem {
        system,
        settings: ElasticSettings {
            tension: Forms::both(),
            max_reel_speed_mps: Some(1.0),
            max_docking_speed_mps: Some(0.1),
            ..ElasticSettings::default()
        },
    };
    let d = design(&mission, &Log)?;
    println!("winch-limited design (|L̇| ≤ 1 m/s, docking ≤ 0.1 m/s):");
    println!("  status             {:?}", d.status);
    if let (Some(law), Some(f)) = (&d.law, d.thrust_n) {
        println!("  thrust             {f:.2} N");
        if let Some(peak) = d.peak_tension_n {
            println!(
                "  peak tension       {peak:.1} N ({})",
                d.peak_scenario.clone().unwrap_or_default()
            );
        }
        // An independent re-check at the design's thrust.
        let check = ElasticProblem {
            system: system.with_thrust(f),
            settings: mission.settings.clone(),
        };
        let out = evaluate(&check, law, &tether_optim::Silent)?;
        let fastest = out
            .iter()
            .filter_map(|o| o.docking_speed_mps)
            .fold(0.0, f64::max);
        let winch = out.iter().map(|o| o.reel.max_speed_mps).fold(0.0, f64::max);
        println!(
            "  re-evaluated       {} of {} runs pass; docking ≤ {fastest:.3} m/s, |L̇| ≤ {winch:.3} m/s",
            out.iter().filter(|o| o.ok).count(),
            out.len()
        );
    } else {
        println!("  no design: {}", d.message.unwrap_or_default());
    }
    Ok(())
}
