//! The feedback trade study (docs/feedback.md, "Trade study"): P(collision) with its 95 %
//! Clopper–Pearson interval against the winch's speed limit (acceleration limit half of it),
//! for a tension feedback law whose gains are designed at each limit, beside law (8), the
//! certified rigid optimum and the robust feedforward design, all on the same dispersion
//! samples (Table 1 at F = 100 N, x1(0) uniform in [20, 26] m, debris mass ±20 %, EA
//! lognormal (median 6000 N, σ 0.2), C ±20 %; tension noise σ_T = 2 N at 10 Hz, one sample of
//! delay, τ = 0.2 s). Writes a Markdown table to stdout, with `--json FILE` the same table as
//! JSON (one [`Table`]; tether-plot draws the figure from it: `cargo run -p tether-plot
//! --example trade_figure -- FILE SVG`). `--schedule 5,20,35` designs k_T at
//! t = 0 and at those knot times (piecewise linear) instead of constant gains; `--kt-max` is
//! the top of the k_T box; `--max-docking-speed 0.1` requires every design capture to dock at
//! most that fast (the rows' name says so); `--ff-winch 1` limits the robust feedforward
//! design's winch to 1 m/s and 0.5 m/s²; `--envelope 1,2,4` adds, at those speeds, the release
//! envelope: the collisions left when an ideal winch pays out at its limits from capture
//! ([`envelope_law`]); `--tension no_compression` runs every dispersion and design with a
//! tether that cannot push (default `paper`). For every designed law that still collides,
//! the capture with the least stored elastic energy that defeats it is replayed and its
//! energy balance printed (the `evidence` of the JSON).
//!
//! `cargo run --profile wheel-test -p tether-optim --example feedback_trade -- --samples 2000
//!  --design-scenarios 40 --speeds 0.5,1,2,4 --json feedback-trade.json`

use serde::Serialize;
use std::time::Instant;
use tether_optim::dispersion::{
    replay, run_dispersion, DispersionSettings, Mode, Outcome, Shard, ShardResult,
};
use tether_optim::distribution::{Distribution, Lognormal};
use tether_optim::robust::{robust_design, Uncertainty};
use tether_optim::stats::{clopper_pearson, Interval};
use tether_optim::{
    feedback_design, solve, ElasticProblem, ElasticSettings, Forms, Observer, OptimiseSettings,
    Problem, Silent, ThrustSpec,
};
use tether_sim::{simulate, GainKnot, InitialState, LawSpec, Param, SystemParams, TensionForm};

/// Prints progress messages.
struct Log;

impl Observer for Log {
    fn message(&self, text: &str) {
        eprintln!("  … {text}");
    }
}

/// The command line: sample counts, speeds, seeds, the figure.
struct Args {
    samples: u64,
    design_scenarios: u64,
    speeds: Vec<f64>,
    generations: usize,
    robust_eps: f64,
    open_loop: bool,
    law8_only: bool,
    untuned: bool,
    rtol: f64,
    kt_max: f64,
    schedule: Vec<f64>,
    robust_reference: Vec<f64>,
    design_rtol: Option<f64>,
    /// The feedback designs' docking-speed limit (m/s), `None`: none.
    max_docking_speed: Option<f64>,
    /// The robust feedforward design's winch speed limit (m/s; acceleration half of it),
    /// `None`: none.
    ff_winch: Option<f64>,
    /// Winch speeds (m/s) at which to run the release envelope ([`envelope_law`]).
    envelope: Vec<f64>,
    /// The tension form of every run: the samples judged and the designs' scenarios.
    tension: TensionForm,
    /// Winch speeds (m/s) at which to run it with the winch paying out at capture.
    envelope_preload: Vec<f64>,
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
        law8_only: false,
        untuned: true,
        rtol: DispersionSettings::default().integrator.rtol,
        kt_max: 0.01,
        schedule: Vec::new(),
        robust_reference: Vec::new(),
        design_rtol: None,
        max_docking_speed: None,
        ff_winch: None,
        envelope: Vec::new(),
        tension: TensionForm::Paper,
        envelope_preload: Vec::new(),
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
            "--speeds" => a.speeds = list(&v).map_err(|e| bad(&e))?,
            "--schedule" => a.schedule = list(&v).map_err(|e| bad(&e))?,
            "--robust-reference" => a.robust_reference = list(&v).map_err(|e| bad(&e))?,
            "--envelope" => a.envelope = list(&v).map_err(|e| bad(&e))?,
            "--tension" => {
                a.tension = serde_json::from_value(serde_json::Value::String(v.clone()))
                    .map_err(|e| bad(&e))?
            }
            "--envelope-preload" => a.envelope_preload = list(&v).map_err(|e| bad(&e))?,
            "--kt-max" => a.kt_max = v.parse().map_err(|e| bad(&e))?,
            "--design-rtol" => a.design_rtol = Some(v.parse().map_err(|e| bad(&e))?),
            "--max-docking-speed" => a.max_docking_speed = optional(&v).map_err(|e| bad(&e))?,
            "--ff-winch" => a.ff_winch = optional(&v).map_err(|e| bad(&e))?,
            "--json" => a.json = Some(v),
            "--open-loop" => {
                a.open_loop = v == "yes" || v == "law8";
                a.law8_only = v == "law8";
            }
            "--rtol" => a.rtol = v.parse().map_err(|e| bad(&e))?,
            "--untuned" => a.untuned = v == "yes",
            _ => return Err(format!("unknown option {k}")),
        }
    }
    Ok(a)
}

/// Comma-separated numbers; `none` or nothing: none.
fn list(v: &str) -> Result<Vec<f64>, std::num::ParseFloatError> {
    v.split(',')
        .filter(|s| !s.is_empty() && *s != "none")
        .map(str::parse)
        .collect()
}

/// A number, or `none`.
fn optional(v: &str) -> Result<Option<f64>, std::num::ParseFloatError> {
    match v {
        "none" => Ok(None),
        _ => v.parse().map(Some),
    }
}

/// The study's nominal capture: Table 1 at F = 100 N, at rest with the tether just taut.
fn nominal() -> (SystemParams, InitialState) {
    let sys = SystemParams::table1().with_thrust(100.0);
    let init = InitialState::at_rest(sys.initial_length_m);
    (sys, init)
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
/// Its reference is law (8) unless `reference` names another open-loop law.
fn feedback_law(
    v: f64,
    k_t: f64,
    k_l: f64,
    schedule: &[GainKnot],
    reference: Option<&LawSpec>,
) -> Result<LawSpec, serde_json::Error> {
    let reference = serde_json::to_string(reference.unwrap_or(&LawSpec::paper_law8()))?;
    let doc = format!(
        r#"{{"family": "tension_feedback",
            "reference": {reference},
            "gains": {{"k_t": {k_t}, "k_l": {k_l}, "schedule": {sched}}},
            "winch": {{"max_speed_mps": {v}, "max_accel_mps2": {a}, "time_constant_s": 0.2}},
            "sensors": {{"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2.0}},
            "seed": 1, "command": "lag_compensated"}}"#,
        a = v / 2.0,
        sched = serde_json::to_string(schedule)?
    );
    serde_json::from_str(&doc)
}

/// The study: its samples, its rows and the evidence of the collisions left (the JSON of
/// `--json`). `system`, `initial_state` and `dispersion` are the config sections of the
/// samples judged, so that a row's law can be dispersed again by the CLI
/// (`scripts/trade_check.py`).
#[derive(Serialize)]
struct Table {
    samples: u64,
    seed: u64,
    system: SystemParams,
    initial_state: InitialState,
    dispersion: DispersionSettings,
    design_scenarios: u64,
    schedule_s: Vec<f64>,
    rows: Vec<Row>,
    evidence: Vec<Evidence>,
}

/// The name of the rows of a feedback law about the robust feedforward design.
const ROBUST_REFERENCE: &str = "feedback about robust feedforward, designed";

/// One row of the table, under the names tether-plot's `TradeRow` reads.
#[derive(Serialize)]
struct Row {
    #[serde(rename = "law")]
    what: String,
    #[serde(rename = "winch_speed_mps")]
    speed: Option<f64>,
    /// The study's acceleration limit: half the speed limit.
    winch_accel_mps2: Option<f64>,
    collisions: u64,
    #[serde(rename = "p_collision")]
    p: f64,
    #[serde(skip)]
    ci: Interval,
    /// `ci` as [lower, upper].
    ci95: [f64; 2],
    note: String,
    /// The designed law (feedback rows).
    #[serde(skip_serializing_if = "Option::is_none")]
    designed_law: Option<LawSpec>,
}

/// The colliding capture of a designed law with the least stored elastic energy at capture,
/// replayed: its draws and where the energy went up to the collision.
#[derive(Serialize)]
struct Evidence {
    speed: f64,
    index: u64,
    tug_position_m: f64,
    debris_mass_kg: f64,
    stiffness_n: f64,
    damping_ns: f64,
    /// U0 = ½ (EA/L0)(x1(0) − L0)².
    elastic_energy_j: f64,
    /// T0 = EA (x1(0)/L0 − 1).
    initial_tension_n: f64,
    /// The first slack instant (s): the stretch released.
    slack_time_s: Option<f64>,
    /// Length paid out by then (m).
    payout_by_slack_m: Option<f64>,
    /// Most the winch could pay out by then at its limits from its rate at t = 0, after one
    /// sample of delay (m); T0 times it bounds the energy it could take out before the slack.
    payout_bound_m: Option<f64>,
    /// The relative speed at the first slack (m/s).
    slack_closing_speed_mps: Option<f64>,
    /// The largest closing speed the thrust alone stops within the separation there (m/s).
    stoppable_speed_mps: Option<f64>,
    collision_time_s: Option<f64>,
    damping_j: f64,
    winch_absorbed_j: f64,
    kinetic_change_j: f64,
    thrust_work_j: f64,
}

fn p_collision(
    what: &str,
    speed: Option<f64>,
    law: &LawSpec,
    d: &DispersionSettings,
    note: String,
) -> Result<Row, Box<dyn std::error::Error>> {
    Ok(dispersed(what, speed, law, d, note)?.0)
}

/// The row of `law` on the samples, and the run.
fn dispersed(
    what: &str,
    speed: Option<f64>,
    law: &LawSpec,
    d: &DispersionSettings,
    note: String,
) -> Result<(Row, ShardResult), Box<dyn std::error::Error>> {
    let (sys, init) = nominal();
    let t = Instant::now();
    let run = run_dispersion(&sys, law, &init, d, Shard::WHOLE, &Silent)?;
    let m = tether_optim::summarize(&run).mode(Mode::Collision);
    eprintln!(
        "  {what} {speed:?}: {} collisions in {} samples ({:.1} s)",
        m.count,
        d.samples,
        t.elapsed().as_secs_f64()
    );
    let row = Row {
        what: what.into(),
        speed,
        collisions: m.count,
        p: m.probability,
        ci: m.ci95,
        ci95: [m.ci95.lower, m.ci95.upper],
        winch_accel_mps2: speed.map(|v| v / 2.0),
        note,
        designed_law: speed.map(|_| law.clone()),
    };
    Ok((row, run))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    let mut d = DispersionSettings {
        samples: a.samples,
        seed: 7,
        parameters: parameters(),
        ..DispersionSettings::default()
    };
    d.integrator.rtol = a.rtol;
    d.tension = a.tension;
    // The design's scenarios: another seed, so independent of the samples judged.
    let u = Uncertainty {
        parameters: parameters(),
        violation_probability: a.robust_eps,
        confidence: 0.01,
        check_samples: 1,
        seed: 8,
        ..Uncertainty::default()
    };
    let (system, initial_state) = nominal();
    let mut table = Table {
        samples: a.samples,
        seed: d.seed,
        system,
        initial_state,
        dispersion: d.clone(),
        design_scenarios: a.design_scenarios,
        schedule_s: a.schedule.clone(),
        rows: Vec::new(),
        evidence: Vec::new(),
    };
    let mut robust = None;
    if a.open_loop {
        robust = open_loop_rows(&mut table.rows, &a, &d, &u)?;
    }
    for &v in &a.speeds {
        feedback_rows(&mut table, &a, &d, &u, v, None)?;
    }
    // The feedback law about the robust feedforward design instead of law (8): a reference
    // that pays out under the capture's tension (`--robust-reference 1,2`: at those speeds).
    if !a.robust_reference.is_empty() {
        let ff = match robust {
            Some(ff) => ff,
            None => robust_feedforward(&a, &u)?.0,
        };
        for &v in &a.robust_reference {
            feedback_rows(&mut table, &a, &d, &u, v, Some(&ff))?;
        }
    }
    for &v in &a.envelope {
        table.rows.push(envelope_row(&d, v, false)?);
    }
    for &v in &a.envelope_preload {
        table.rows.push(envelope_row(&d, v, true)?);
    }
    print_table(&table.rows, a.samples);
    print_evidence(&table.evidence);
    if let Some(path) = &a.json {
        std::fs::write(path, serde_json::to_string_pretty(&table)?)?;
        eprintln!("wrote {path}");
    }
    Ok(())
}

/// The robust feedforward design of the study (docs/robust.md) and its note.
fn robust_feedforward(
    a: &Args,
    u: &Uncertainty,
) -> Result<(LawSpec, String), Box<dyn std::error::Error>> {
    let (sys, init) = nominal();
    let t = Instant::now();
    let ff = robust_design(
        &ElasticProblem {
            system: sys,
            settings: ElasticSettings {
                thrust_n: ThrustSpec::Fixed(100.0),
                max_reel_speed_mps: a.ff_winch,
                max_reel_accel_mps2: a.ff_winch.map(|v| v / 2.0),
                tension: Forms::One(a.tension),
                ..ElasticSettings::default()
            },
        },
        &init,
        u,
        &Log,
    )?;
    let winch = a
        .ff_winch
        .map(|v| format!(", winch {v} m/s, {} m/s²", v / 2.0))
        .unwrap_or_default();
    let note = format!(
        "N = {} (ε = {}){winch}, {:.0} s",
        ff.guarantee.scenarios,
        a.robust_eps,
        t.elapsed().as_secs_f64()
    );
    let law = ff.law.ok_or("the robust feedforward design found no law")?;
    Ok((law, note))
}

/// Law (8), the certified rigid optimum at F = 100 N and the robust feedforward design (its
/// law returned).
fn open_loop_rows(
    rows: &mut Vec<Row>,
    a: &Args,
    d: &DispersionSettings,
    u: &Uncertainty,
) -> Result<Option<LawSpec>, Box<dyn std::error::Error>> {
    let (sys, _) = nominal();
    rows.push(p_collision(
        "law (8)",
        None,
        &LawSpec::paper_law8(),
        d,
        String::new(),
    )?);
    if a.law8_only {
        return Ok(None);
    }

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

    let (law, note) = robust_feedforward(a, u)?;
    rows.push(p_collision("robust feedforward", None, &law, d, note)?);
    Ok(Some(law))
}

/// The designed (and, with `--untuned yes`, the untuned) feedback law at winch speed `v`.
fn feedback_rows(
    table: &mut Table,
    a: &Args,
    d: &DispersionSettings,
    u: &Uncertainty,
    v: f64,
    reference: Option<&LawSpec>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (sys, init) = nominal();
    let mut s = ElasticSettings {
        law: Some(feedback_law(v, 0.002, 0.2, &[], reference)?),
        thrust_n: ThrustSpec::Fixed(100.0),
        scenarios: Some(u.scenarios(&init, 0..a.design_scenarios)),
        tension: Forms::One(a.tension),
        ..ElasticSettings::default()
    };
    s.max_docking_speed_mps = a.max_docking_speed;
    s.feedback.k_t = [0.0, a.kt_max];
    s.feedback.schedule_s = a.schedule.clone();
    s.feedback.search.max_generations = a.generations;
    s.feedback.search.restarts = 0;
    if let Some(rtol) = a.design_rtol {
        s.rtol = rtol;
    }
    let t = Instant::now();
    let fd = feedback_design(
        &ElasticProblem {
            system: sys,
            settings: s,
        },
        &Log,
    )?;
    let sched: String = fd
        .schedule
        .iter()
        .map(|k| format!(", {:.5} at {} s", k.k_t, k.time_s))
        .collect();
    let note = format!(
        "k_T = {:.5}{sched}, k_L = {:.3}, {:?}, {} of {} design runs fail, {} evaluations, {:.0} s",
        fd.k_t,
        fd.k_l,
        fd.status,
        fd.failing_runs,
        fd.runs_per_candidate,
        fd.search.evaluations,
        t.elapsed().as_secs_f64()
    );
    let law = feedback_law(v, fd.k_t, fd.k_l, &fd.schedule, reference)?;
    let mut what = if reference.is_some() {
        ROBUST_REFERENCE
    } else {
        "feedback, designed"
    }
    .to_string();
    if let Some(lim) = a.max_docking_speed {
        what.push_str(&format!(" to dock at ≤ {lim} m/s"));
    }
    let (row, run) = dispersed(&what, Some(v), &law, d, note)?;
    table.rows.push(row);
    if let Some(e) = evidence(&run, d, v)? {
        table.evidence.push(e);
    }
    if a.untuned && reference.is_none() {
        let untuned = feedback_law(v, 0.002, 0.2, &[], reference)?;
        table.rows.push(p_collision(
            "feedback, untuned",
            Some(v),
            &untuned,
            d,
            "k_T = 0.002, k_L = 0.2".into(),
        )?);
    }
    Ok(())
}

/// The name of the release envelope's rows.
const ENVELOPE: &str = "release envelope (ideal winch)";
/// The name of its rows with the winch paying out at capture.
const ENVELOPE_PRELOAD: &str = "release envelope (ideal winch paying out at capture)";
/// The envelope's k_T (m/s per N): any tension above the reference's by more than v/k_T
/// (0.1 N at 1 m/s) commands the full payout speed.
const ENVELOPE_KT: f64 = 10.0;
/// The envelope winch's time constant (s), a tenth of the study's: with the acceleration limit
/// v/2 it pays out at that limit from the first command until it nears v.
const ENVELOPE_TAU: f64 = 0.02;

/// The release envelope at winch speed `v` (acceleration v/2): a tension feedback law about
/// law (8) whose saturating k_T commands the full payout while the tether pulls harder than
/// the reference, on an ideal version of the study's winch and sensors (a tenth of its lag, no
/// delay, no noise). From a stretched capture it pays out at the winch's limits from t = 0,
/// L̇ = min(a t, v), as fast as a winch idle at capture can, until the tension falls to the
/// reference's; the study's feedback laws pay out later (one sample of delay, τ = 0.2 s).
/// With `preload` the reference is the elastic feedforward law of law (8), which pays out many
/// times v at a stretched capture, so the winch starts at v (the closed loop starts at the
/// reference's rate within the speed limit): a winch already paying out at capture.
fn envelope_law(v: f64, preload: bool) -> Result<LawSpec, serde_json::Error> {
    let law8 = LawSpec::paper_law8();
    let reference = if preload {
        serde_json::to_string(&LawSpec::elastic_feedforward(
            tether_sim::SeriesSpec::paper_law8(),
            Default::default(),
        ))?
    } else {
        serde_json::to_string(&law8)?
    };
    let doc = format!(
        r#"{{"family": "tension_feedback",
            "reference": {reference},
            "gains": {{"k_t": {ENVELOPE_KT}, "k_l": 0}},
            "winch": {{"max_speed_mps": {v}, "max_accel_mps2": {a}, "time_constant_s": {ENVELOPE_TAU}}},
            "sensors": {{"sample_rate_hz": 10, "delay_samples": 0, "tension_noise_n": 0}},
            "seed": 1}}"#,
        a = v / 2.0,
    );
    serde_json::from_str(&doc)
}

/// The release envelope's row at winch speed `v`: its collisions that happen in the first
/// slack interval, each replayed. Such a capture has released its stretch at the winch's
/// limits and is closing faster than the thrust can stop before they meet; a law that pays out
/// less by then leaves more of the stretch's energy in the closing (docs/feedback.md, "Trade
/// study": evidence, not a proof). Collisions after the tether pulled again are not counted.
fn envelope_row(
    d: &DispersionSettings,
    v: f64,
    preload: bool,
) -> Result<Row, Box<dyn std::error::Error>> {
    let law = envelope_law(v, preload)?;
    let what = if preload { ENVELOPE_PRELOAD } else { ENVELOPE };
    let (mut row, run) = dispersed(what, Some(v), &law, d, String::new())?;
    let mut released = 0u64;
    for rec in run
        .samples
        .iter()
        .filter(|r| r.outcome == Outcome::Collision)
    {
        let sample = replay(&run.system, &run.law, &run.initial, d, rec.index)?;
        let built = sample.build_law()?;
        let r = simulate(
            &sample.system,
            &built,
            &sample.initial,
            &d.sample_settings(sample.system.duration_s),
        )?;
        let s = &r.summary;
        // The replay must be the sample: the same collision, bit for bit.
        if s.first_collision_s.map(f64::to_bits) != rec.collision_time_s.map(f64::to_bits) {
            return Err(format!(
                "{what} at {v} m/s: the replay of sample {} collides at {:?} s, the run at {:?} s",
                rec.index, s.first_collision_s, rec.collision_time_s
            )
            .into());
        }
        let tc = rec.collision_time_s.unwrap_or(f64::NAN);
        released +=
            u64::from(first_slack(&s.slack_intervals).is_some_and(|[t0, t1]| t0 <= tc && tc <= t1));
    }
    let ci = clopper_pearson(released, d.samples, 0.95)?;
    row.note = format!(
        "k_T = {ENVELOPE_KT}, τ = {ENVELOPE_TAU} s, no delay, no noise; {released} of its {} \
         collisions in the first slack (counted)",
        row.collisions
    );
    row.collisions = released;
    row.p = released as f64 / d.samples.max(1) as f64;
    row.ci95 = [ci.lower, ci.upper];
    row.ci = ci;
    row.designed_law = None;
    Ok(row)
}

/// The first slack interval, joined with the ones that follow it within [`TAUT_GAP_S`] (a mode
/// flipped back and forth in place records a taut moment of no length).
fn first_slack(intervals: &[[f64; 2]]) -> Option<[f64; 2]> {
    let (first, rest) = intervals.split_first()?;
    let mut joined = *first;
    for &[t0, t1] in rest {
        if t0 - joined[1] > TAUT_GAP_S {
            break;
        }
        joined[1] = t1;
    }
    Some(joined)
}

/// A taut moment shorter than this (s) does not end a slack interval for the envelope.
const TAUT_GAP_S: f64 = 1e-9;

/// The colliding sample of `run` with the least stored elastic energy, replayed with its own
/// noise stream (as the dispersion runs it); `None` when nothing collides.
fn evidence(
    run: &ShardResult,
    d: &DispersionSettings,
    v: f64,
) -> Result<Option<Evidence>, Box<dyn std::error::Error>> {
    let l0 = run.system.initial_length_m;
    // The draws are in the order of `parameters()`: x1(0), m2, EA, C.
    let energy = |x: &[f64]| 0.5 * x[2] / l0 * (x[0] - l0).powi(2);
    let Some(rec) = run
        .samples
        .iter()
        .filter(|r| r.outcome == Outcome::Collision)
        .min_by(|a, b| energy(&a.values).total_cmp(&energy(&b.values)))
    else {
        return Ok(None);
    };
    // The sample exactly as the dispersion ran it: its system, capture state and law (with
    // the sample's noise seed, built on the nominal system it plans with).
    let sample = replay(&run.system, &run.law, &run.initial, d, rec.index)?;
    let (sys, init) = (sample.system, sample.initial);
    let law = sample.build_law()?;
    let r = simulate(&sys, &law, &init, &d.sample_settings(sys.duration_s))?;
    let ctl = r.control.as_ref();
    let first_slack = r
        .events
        .iter()
        .find(|e| e.kind == tether_sim::EventKind::Slack);
    let slack = first_slack.map(|e| e.time_s);
    let payout = first_slack.map(|e| e.length_m - l0);
    let closing = first_slack.map(|e| e.relative_speed_mps);
    // Slack, only the thrust decelerates the closing: r̈ = F/m1, so from separation r at
    // speed s the bodies meet unless s < √(2 r F/m1).
    let stoppable =
        first_slack.map(|e| (2.0 * e.separation_m * sys.thrust_n / sys.tug_mass_kg).sqrt());
    // The winch's rate at t = 0: 0 for law (8), up to v for a reference that starts by
    // paying out (the closed loop starts at the reference's rate within the speed limit).
    let w0 = ctl
        .and_then(|c| c.samples.first())
        .map_or(0.0, |s| s.payout_rate_mps);
    let bound = slack.map(|ts| payout_bound(ts, w0, v, v / 2.0, 0.1));
    let e = ctl.map(|c| c.energy);
    Ok(Some(Evidence {
        speed: v,
        index: rec.index,
        tug_position_m: rec.values[0],
        debris_mass_kg: rec.values[1],
        stiffness_n: rec.values[2],
        damping_ns: rec.values[3],
        elastic_energy_j: energy(&rec.values),
        initial_tension_n: rec.values[2] * (rec.values[0] / l0 - 1.0),
        slack_time_s: slack,
        payout_by_slack_m: payout,
        payout_bound_m: bound,
        slack_closing_speed_mps: closing,
        stoppable_speed_mps: stoppable,
        collision_time_s: rec.collision_time_s,
        damping_j: e.map_or(f64::NAN, |e| e.damping_j),
        winch_absorbed_j: e.map_or(f64::NAN, |e| e.winch_absorbed_j),
        kinetic_change_j: e.map_or(f64::NAN, |e| e.kinetic_change_j),
        thrust_work_j: e.map_or(f64::NAN, |e| e.thrust_work_j),
    }))
}

/// The most a winch with speed limit `v` and acceleration limit `a`, paying out at `w0` at
/// t = 0, can pay out by `t`: it keeps `w0` for the first `delay` (the feedback's first
/// measurement arrives one sample late), then accelerates at `a` to `v`. During the delay the
/// command is the reference's alone, so this bounds the payout when that command does not
/// exceed `w0`: true for law (8), which starts at rest and reels in, and for a winch that
/// starts at `v`. The study's delay is one sample at 10 Hz.
fn payout_bound(t: f64, w0: f64, v: f64, a: f64, delay: f64) -> f64 {
    let w0 = w0.clamp(-v, v);
    let held = w0 * t.min(delay);
    let t = (t - delay).max(0.0);
    let ramp = (v - w0) / a;
    if t <= ramp {
        held + w0 * t + 0.5 * a * t * t
    } else {
        held + w0 * ramp + 0.5 * a * ramp * ramp + v * (t - ramp)
    }
}

fn print_evidence(ev: &[Evidence]) {
    if ev.is_empty() {
        return;
    }
    println!();
    println!("| v (m/s) | sample | x1(0) (m) | m2 (kg) | EA (N) | C (N·s) | U0 (J) | T0 (N) | slack at (s) | paid out by then (m) | bound (m) | T0·bound (J) | damping (J) | winch (J) | closing at slack (m/s) | thrust stops (m/s) | collision (s) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let o = |x: Option<f64>, p: usize| x.map_or("—".to_string(), |v| format!("{v:.p$}"));
    for e in ev {
        println!(
            "| {} | {} | {:.2} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {} | {} | {} | {} | {:.0} | {:.0} | {} | {} | {} |",
            e.speed,
            e.index,
            e.tug_position_m,
            e.debris_mass_kg,
            e.stiffness_n,
            e.damping_ns,
            e.elastic_energy_j,
            e.initial_tension_n,
            o(e.slack_time_s, 2),
            o(e.payout_by_slack_m, 2),
            o(e.payout_bound_m, 2),
            o(e.payout_bound_m.map(|b| b * e.initial_tension_n), 0),
            e.damping_j,
            e.winch_absorbed_j,
            o(e.slack_closing_speed_mps, 2),
            o(e.stoppable_speed_mps, 2),
            o(e.collision_time_s, 2),
        );
    }
}

/// A probability to four decimals, or with two significant digits below 0.001.
fn probability(p: f64) -> String {
    if p == 0.0 || p >= 1e-3 {
        format!("{p:.4}")
    } else {
        format!("{p:.1e}")
    }
}

fn print_table(rows: &[Row], samples: u64) {
    println!("| law | winch v (m/s), a (m/s²) | collisions | P(collision) | 95 % CI | note |");
    println!("|---|---|---|---|---|---|");
    for r in rows {
        let w = r
            .speed
            .map_or("—".to_string(), |v| format!("{v}, {}", v / 2.0));
        println!(
            "| {} | {w} | {} / {} | {} | [{}, {}] | {} |",
            r.what,
            r.collisions,
            samples,
            probability(r.p),
            probability(r.ci.lower),
            probability(r.ci.upper),
            r.note
        );
    }
}
