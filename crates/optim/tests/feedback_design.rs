//! The feedback design: on the paper's cases at F = 100 N (law (8) collides in case d) the
//! designed gains pass every case, the answer re-simulates to what it reports, it is no worse
//! than its start, and it is the same on 1 and 2 threads; drawn scenarios get the
//! a-posteriori check and no a-priori guarantee.

#![allow(clippy::unwrap_used)]

use tether_optim::robust::{robust_feedback_design, Uncertainty};
use tether_optim::{
    evaluate, feedback_design, ElasticProblem, ElasticSettings, Silent, Status, ThrustSpec,
};
use tether_sim::{InitialState, LawSpec, SystemParams};

fn feedback_law(k_t: f64, k_l: f64) -> LawSpec {
    serde_json::from_value(serde_json::json!({
        "family": "tension_feedback",
        "reference": {"family": "odd_cosine", "coefficients": [1.0]},
        "gains": {"k_t": k_t, "k_l": k_l},
        "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
        "sensors": {"sample_rate_hz": 10, "delay_samples": 1},
        "seed": 1
    }))
    .unwrap()
}

fn problem(generations: usize) -> ElasticProblem {
    let mut s = ElasticSettings {
        law: Some(feedback_law(0.0, 0.0)),
        thrust_n: ThrustSpec::Fixed(100.0),
        ..ElasticSettings::default()
    };
    s.feedback.search.max_generations = generations;
    s.feedback.search.restarts = 0;
    ElasticProblem {
        system: SystemParams::table1(),
        settings: s,
    }
}

#[test]
fn designed_gains_pass_the_paper_cases_and_resimulate() {
    let p = problem(12);
    // The start (no feedback: the winch follows law (8)) collides in case d.
    let start = evaluate(&p, &feedback_law(0.0, 0.0), &Silent).unwrap();
    assert!(
        start.iter().any(|o| o.scenario == "d" && !o.ok),
        "{start:?}"
    );
    let d = feedback_design(&p, &Silent).unwrap();
    assert_ne!(d.status, Status::Infeasible, "{d:?}");
    let law = d.law.clone().unwrap();
    assert_eq!(d.thrust_n, Some(100.0));
    assert!(d.k_t > 0.0, "{d:?}");
    // Re-simulated independently, the design passes every case with the peak it reports.
    let again = evaluate(&p, &law, &Silent).unwrap();
    assert!(again.iter().all(|o| o.ok), "{again:?}");
    let peak = again
        .iter()
        .map(|o| o.peak_tension_n)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(peak, d.peak_tension_n);
    assert_eq!(d.failing_runs, 0);
    assert_eq!(d.violation, 0.0);
    assert!(d.first_failure.is_none());
    let mean = again.iter().map(|o| o.peak_tension_n).sum::<f64>() / again.len() as f64;
    approx::assert_relative_eq!(d.objective_value, peak + 0.1 * mean, max_relative = 1e-12);
    assert_eq!(d.simulations, (d.search.evaluations + 2) * 4);
}

#[test]
fn same_design_on_one_and_two_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| feedback_design(&problem(4), &Silent).unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn drawn_scenarios_get_the_check_and_no_a_priori_guarantee() {
    let mut p = problem(3);
    p.settings.feedback.scenarios = 6;
    let u: Uncertainty = serde_json::from_value(serde_json::json!({
        "parameters": {"tug_position_m": {"uniform": [20, 26]}},
        "check_samples": 20,
        "seed": 3
    }))
    .unwrap();
    let init = InitialState::at_rest(20.0);
    let r = robust_feedback_design(&p, &init, &u, &Silent).unwrap();
    assert!(!r.guarantee.applies);
    assert_eq!(r.guarantee.scenarios, 6);
    assert_eq!(r.design.runs_per_candidate, 6);
    let c = r.check.as_ref().unwrap();
    assert_eq!((c.samples, c.first_index), (20, 6));
    let bound = tether_optim::stats::clopper_pearson_upper(c.violations, 20, 0.95).unwrap();
    assert_eq!(c.upper_bound, bound);
    // Zero violations in 20 bound P at 1 − 0.05^(1/20).
    if c.violations == 0 {
        approx::assert_relative_eq!(bound, 1.0 - 0.05_f64.powf(1.0 / 20.0), max_relative = 1e-9);
    }
}
