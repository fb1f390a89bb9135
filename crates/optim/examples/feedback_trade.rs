//! The feedback trade study (docs/feedback.md, "Trade study"): P(collision) with its 95 %
//! Clopper–Pearson interval against the winch's speed limit (acceleration limit half of it),
//! for a tension feedback law whose gains are designed at each limit, beside law (8), the
//! certified rigid optimum and the robust feedforward design, all on the same dispersion
//! samples (Table 1 at F = 100 N, x1(0) uniform in [20, 26] m, debris mass ±20 %, EA
//! lognormal (median 6000 N, σ 0.2), C ±20 %; tension noise σ_T = 2 N at 10 Hz, one sample of
//! delay, τ = 0.2 s). Writes a Markdown table to stdout and, with `--json FILE`, the table as
//! JSON, from which tether-plot draws the figure (`tether_plot::trade_svg`):
//!
//! `cargo run --release -p tether-optim --example feedback_trade -- --samples 2000
//!  --design-scenarios 40 --speeds 0.5,1,2,4 --json feedback-trade.json`, then
//! `cargo run -p tether-plot --example trade_figure -- feedback-trade.json
//!  docs/figures/feedback-trade.svg`

use std::time::Instant;
use tether_optim::dispersion::{run_dispersion, DispersionSettings, Mode, Shard};
use tether_optim::distribution::{Distribution, Lognormal};
use tether_optim::robust::{robust_design, Uncertainty};
use tether_optim::stats::Interval;
use tether_optim::{
    feedback_design, solve, ElasticProblem, ElasticSettings, Observer, OptimiseSettings, Problem,
    Silent, ThrustSpec,
};
use tether_sim::{InitialState, LawSpec, Param, SystemParams};

/// Prints progress messages.
struct Log;

impl Observer for Log {
    fn message(&self, text: &str) {
        eprintln!("  … {text}");
    }
}

/// The command line: sample counts, speeds, seeds, the table's JSON.
struct Args {
    samples: u64,
    design_scenarios: u64,
    speeds: Vec<f64>,
    generations: usize,
    robust_eps: f64,
    open_loop: bool,
    untuned: bool,
    json: Option<String>,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        samples: 2000,
        design_scenarios: 40,
        speeds: vec![0.5, 1.0, 2.0, 4.0],
        generations: 25,
        robust_eps: 0.1,
        open_loop: true,
        untuned: true,
        json: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let v = it.next().ok_or(format!("{k} needs a value"))?;
        let bad = |e: &dyn std::fmt::Display| format!("{k} {v}: {e}");
        match k.as_str() {
            "--samples" => a.samples = v.parse().map_err(|e| bad(&e))?,
            "--design-scenarios" => a.design_scenarios = v.parse().map_err(|e| bad(&e))?,
            "--generations" => a.generations = v.parse().map_err(|e| bad(&e))?,
            "--robust-eps" => a.robust_eps = v.parse().map_err(|e| bad(&e))?,
            "--speeds" => {
                a.speeds = v
                    .split(',')
                    .map(|s| s.parse::<f64>().map_err(|e| bad(&e)))
                    .collect::<Result<_, _>>()?
            }
            "--json" => a.json = Some(v),
            "--open-loop" => a.open_loop = v == "yes",
            "--untuned" => a.untuned = v == "yes",
            _ => return Err(format!("unknown option {k}")),
        }
    }
    Ok(a)
}

/// The dispersed parameters of the study.
fn parameters() -> tether_optim::dispersion::Parameters {
    let mut p = tether_optim::dispersion::Parameters::default();
    p.push(Param::TugPosition, Distribution::Uniform([20.0, 26.0]));
    p.push(Param::DebrisMass, Distribution::Uniform([1400.0, 2100.0]));
    p.push(
        Param::Stiffness,
        Distribution::Lognormal(Lognormal {
            median: 6000.0,
            sigma: 0.2,
        }),
    );
    p.push(Param::Damping, Distribution::Uniform([3200.0, 4800.0]));
    p
}

/// The study's feedback law at winch speed `v` (acceleration v/2): the lag-compensated command
/// (docs/feedback.md, "The model"), with which the table in docs/feedback.md was measured.
fn feedback_law(v: f64, k_t: f64, k_l: f64) -> Result<LawSpec, serde_json::Error> {
    let doc = format!(
        r#"{{"family": "tension_feedback",
            "reference": {{"family": "odd_cosine", "coefficients": [1.0]}},
            "gains": {{"k_t": {k_t}, "k_l": {k_l}}},
            "winch": {{"max_speed_mps": {v}, "max_accel_mps2": {a}, "time_constant_s": 0.2}},
            "sensors": {{"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2.0}},
            "seed": 1, "command": "lag_compensated"}}"#,
        a = v / 2.0
    );
    serde_json::from_str(&doc)
}

/// One row of the table.
struct Row {
    what: String,
    speed: Option<f64>,
    collisions: u64,
    p: f64,
    ci: Interval,
    note: String,
}

fn p_collision(
    what: &str,
    speed: Option<f64>,
    law: &LawSpec,
    d: &DispersionSettings,
    note: String,
) -> Result<Row, Box<dyn std::error::Error>> {
    let sys = SystemParams::table1().with_thrust(100.0);
    let init = InitialState::at_rest(sys.initial_length_m);
    let t = Instant::now();
    let run = run_dispersion(&sys, law, &init, d, Shard::WHOLE, &Silent)?;
    let m = tether_optim::summarize(&run).mode(Mode::Collision);
    eprintln!(
        "  {what} {speed:?}: {} collisions in {} samples ({:.1} s)",
        m.count,
        d.samples,
        t.elapsed().as_secs_f64()
    );
    Ok(Row {
        what: what.into(),
        speed,
        collisions: m.count,
        p: m.probability,
        ci: m.ci95,
        note,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    let d = DispersionSettings {
        samples: a.samples,
        seed: 7,
        parameters: parameters(),
        ..DispersionSettings::default()
    };
    // The design's scenarios: another seed, so independent of the samples judged.
    let u = Uncertainty {
        parameters: parameters(),
        violation_probability: a.robust_eps,
        confidence: 0.01,
        check_samples: 1,
        seed: 8,
        ..Uncertainty::default()
    };
    let mut rows = Vec::new();
    if a.open_loop {
        open_loop_rows(&mut rows, &a, &d, &u)?;
    }
    for &v in &a.speeds {
        feedback_rows(&mut rows, &a, &d, &u, v)?;
    }
    print_table(&rows, a.samples);
    if let Some(path) = &a.json {
        std::fs::write(path, table_json(&rows, a.samples)?)?;
        eprintln!("wrote {path}");
    }
    Ok(())
}

/// Law (8), the certified rigid optimum at F = 100 N and the robust feedforward design.
fn open_loop_rows(
    rows: &mut Vec<Row>,
    a: &Args,
    d: &DispersionSettings,
    u: &Uncertainty,
) -> Result<(), Box<dyn std::error::Error>> {
    let sys = SystemParams::table1().with_thrust(100.0);
    let init = InitialState::at_rest(sys.initial_length_m);
    rows.push(p_collision(
        "law (8)",
        None,
        &LawSpec::paper_law8(),
        d,
        String::new(),
    )?);

    let rigid = solve(&Problem {
        system: sys,
        settings: OptimiseSettings {
            thrust_n: ThrustSpec::Fixed(100.0),
            ..OptimiseSettings::default()
        },
    })?;
    if let Some(law) = &rigid.law {
        let note = format!(
            "peak {:.1} N (rigid)",
            rigid.peak_tension_n.unwrap_or(f64::NAN)
        );
        rows.push(p_collision("rigid optimum", None, law, d, note)?);
    }

    let t = Instant::now();
    let ff = robust_design(
        &ElasticProblem {
            system: sys,
            settings: ElasticSettings {
                thrust_n: ThrustSpec::Fixed(100.0),
                ..ElasticSettings::default()
            },
        },
        &init,
        u,
        &Log,
    )?;
    if let Some(law) = &ff.law {
        let note = format!(
            "N = {} (ε = {}), {:.0} s",
            ff.guarantee.scenarios,
            a.robust_eps,
            t.elapsed().as_secs_f64()
        );
        rows.push(p_collision("robust feedforward", None, law, d, note)?);
    }
    Ok(())
}

/// The designed (and, with `--untuned yes`, the untuned) feedback law at winch speed `v`.
fn feedback_rows(
    rows: &mut Vec<Row>,
    a: &Args,
    d: &DispersionSettings,
    u: &Uncertainty,
    v: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let sys = SystemParams::table1().with_thrust(100.0);
    let init = InitialState::at_rest(sys.initial_length_m);
    {
        let mut s = ElasticSettings {
            law: Some(feedback_law(v, 0.002, 0.2)?),
            thrust_n: ThrustSpec::Fixed(100.0),
            scenarios: Some(u.scenarios(&init, 0..a.design_scenarios)),
            ..ElasticSettings::default()
        };
        s.feedback.search.max_generations = a.generations;
        s.feedback.search.restarts = 0;
        let t = Instant::now();
        let fd = feedback_design(
            &ElasticProblem {
                system: sys,
                settings: s,
            },
            &Log,
        )?;
        let note = format!(
            "k_T = {:.5}, k_L = {:.3}, {:?}, {} of {} design runs fail, {:.0} s",
            fd.k_t,
            fd.k_l,
            fd.status,
            fd.failing_runs,
            fd.runs_per_candidate,
            t.elapsed().as_secs_f64()
        );
        let law = feedback_law(v, fd.k_t, fd.k_l)?;
        rows.push(p_collision("feedback, designed", Some(v), &law, d, note)?);
        if a.untuned {
            let untuned = feedback_law(v, 0.002, 0.2)?;
            rows.push(p_collision(
                "feedback, untuned",
                Some(v),
                &untuned,
                d,
                "k_T = 0.002, k_L = 0.2".into(),
            )?);
        }
    }
    Ok(())
}

fn print_table(rows: &[Row], samples: u64) {
    println!("| law | winch v (m/s), a (m/s²) | collisions | P(collision) | 95 % CI | note |");
    println!("|---|---|---|---|---|---|");
    for r in rows {
        let w = r
            .speed
            .map_or("—".to_string(), |v| format!("{v}, {}", v / 2.0));
        println!(
            "| {} | {w} | {} / {} | {:.4} | [{:.4}, {:.4}] | {} |",
            r.what, r.collisions, samples, r.p, r.ci.lower, r.ci.upper, r.note
        );
    }
}

/// The table as JSON in the shape `tether_plot::TradeTable` reads (tether-plot, above this
/// crate, draws the figure from it).
fn table_json(rows: &[Row], samples: u64) -> serde_json::Result<String> {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "law": r.what,
                "winch_speed_mps": r.speed,
                "winch_accel_mps2": r.speed.map(|v| v / 2.0),
                "collisions": r.collisions,
                "p_collision": r.p,
                "ci95": [r.ci.lower, r.ci.upper],
                "note": r.note,
            })
        })
        .collect();
    serde_json::to_string_pretty(&serde_json::json!({"samples": samples, "rows": rows}))
}
