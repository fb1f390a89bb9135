//! The feedback design: on the paper's cases at F = 100 N (law (8) collides in case d) the
//! designed gains pass every case, the answer re-simulates to what it reports, it is no worse
//! than its start, and it is the same on 1 and 2 threads; drawn scenarios get the
//! a-posteriori check and no a-priori guarantee.

#![allow(clippy::unwrap_used)]

use tether_optim::robust::{robust_feedback_design, Uncertainty};
use tether_optim::{
    evaluate, feedback_decision_variables, feedback_design, ElasticProblem, ElasticSettings,
    Requirement, Silent, Status, ThrustSpec,
};
use tether_sim::{GainKnot, InitialState, LawSpec, SystemParams};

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

/// The least settled tension over the runs of `law` under `p`'s requirements, and whether a
/// run broke the tension floor.
fn settled_floor(p: &ElasticProblem, law: &LawSpec) -> (f64, bool) {
    let outs = evaluate(p, law, &Silent).unwrap();
    let least = outs
        .iter()
        .map(|o| o.settled_min_tension_n.unwrap())
        .fold(f64::INFINITY, f64::min);
    let broken = outs.iter().any(|o| {
        o.violations
            .iter()
            .any(|v| v.requirement == Requirement::MinTension)
    });
    (least, broken)
}

/// A tension floor after the settling time changes the design: from the same start (gains
/// that pass every case with the tension above 48 N after 35 s), the unconstrained design
/// raises k_T until case a's tension near docking falls below the floor; with the floor the
/// design keeps every case at or above it, re-simulated independently.
#[test]
fn a_tension_floor_after_the_settling_time_changes_the_design() {
    let floor = 40.0;
    let mut free = problem(8);
    free.settings.law = Some(feedback_law(0.001, 0.1));
    free.settings.settle_time_s = Some(35.0);
    free.settings.max_slack_time_s = Some(1000.0);
    let mut held = free.clone();
    held.settings.min_tension_n = Some(floor);
    // The start holds the floor in every case.
    let (start_least, start_broken) = settled_floor(&held, &feedback_law(0.001, 0.1));
    assert!(start_least >= floor && !start_broken, "{start_least}");

    let d_free = feedback_design(&free, &Silent).unwrap();
    assert_ne!(d_free.status, Status::Infeasible, "{d_free:?}");
    let (least, broken) = settled_floor(&held, d_free.law.as_ref().unwrap());
    assert!(least < floor && broken, "the floor is active: {least} N");

    let d_held = feedback_design(&held, &Silent).unwrap();
    assert_ne!(d_held.status, Status::Infeasible, "{d_held:?}");
    assert_ne!((d_held.k_t, d_held.k_l), (d_free.k_t, d_free.k_l));
    let (least, broken) = settled_floor(&held, d_held.law.as_ref().unwrap());
    assert!(least >= floor && !broken, "{least} N");
    // The floor costs peak tension: the held design is no better than the free one.
    assert!(
        d_held.objective_value >= d_free.objective_value,
        "{d_held:?} {d_free:?}"
    );
}

/// A floor no gain can hold (law (8) at 100 N never pulls 1000 N after 35 s) is an
/// infeasible answer, not an error, its closest candidate failing on the floor.
#[test]
fn an_unreachable_tension_floor_is_infeasible() {
    let mut p = problem(2);
    p.settings.settle_time_s = Some(35.0);
    p.settings.max_slack_time_s = Some(1000.0);
    p.settings.min_tension_n = Some(1000.0);
    let d = feedback_design(&p, &Silent).unwrap();
    assert_eq!(d.status, Status::Infeasible, "{d:?}");
    assert!(d.law.is_none() && d.thrust_n.is_none());
    assert!(d.violation > 0.0);
    // Every run that reaches the settling time breaks the floor there (one that ends before
    // it fails on docking instead).
    let outs = evaluate(&p, &feedback_law(d.k_t, d.k_l), &Silent).unwrap();
    let mut judged = 0;
    for o in outs.iter().filter(|o| o.end_time_s >= 35.0) {
        let v = o
            .violations
            .iter()
            .find(|v| v.requirement == Requirement::MinTension)
            .unwrap();
        assert_eq!(Some(v.value), o.settled_min_tension_n);
        assert_eq!(v.limit, 1000.0);
        assert!(v.value < 1000.0 && v.time_s >= 35.0, "{v:?}");
        judged += 1;
    }
    assert!(judged >= 3, "{outs:?}");
}

/// `law` with its gains replaced by k_T = `k_t` (a schedule when given) and k_L = `k_l`.
fn with_gains(law: &LawSpec, k_t: f64, k_l: f64, schedule: Vec<GainKnot>) -> LawSpec {
    let mut law = law.clone();
    if let LawSpec::TensionFeedback { options, .. } = &mut law {
        options.gains.k_t = k_t;
        options.gains.k_l = k_l;
        options.gains.schedule = schedule;
    }
    law
}

#[test]
fn scheduled_design_carries_its_knots_and_resimulates() {
    let mut p = problem(3);
    p.settings.feedback.schedule_s = vec![20.0, 40.0];
    assert_eq!(feedback_decision_variables(&p.settings), 4);
    let d = feedback_design(&p, &Silent).unwrap();
    // One k_T per knot, at the knot's time, inside the box; k_L the designed constant.
    let times: Vec<f64> = d.schedule.iter().map(|k| k.time_s).collect();
    assert_eq!(times, [20.0, 40.0]);
    for k in &d.schedule {
        assert!((0.0..=0.01).contains(&k.k_t), "{d:?}");
        assert_eq!(k.k_l, d.k_l);
    }
    // The candidate, rebuilt from the reported gains, re-simulates to the reported peak.
    let law = with_gains(&feedback_law(0.0, 0.0), d.k_t, d.k_l, d.schedule.clone());
    if let Some(designed) = &d.law {
        assert_eq!(designed, &law);
    }
    let again = evaluate(&p, &law, &Silent).unwrap();
    let peak = again
        .iter()
        .map(|o| o.peak_tension_n)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(peak, d.peak_tension_n);
    assert_eq!(d.failing_runs, again.iter().filter(|o| !o.ok).count());
    // Knots all at the start's gains are the constant law: the same runs.
    let flat = vec![
        GainKnot {
            time_s: 20.0,
            k_t: 0.004,
            k_l: 0.3,
        },
        GainKnot {
            time_s: 40.0,
            k_t: 0.004,
            k_l: 0.3,
        },
    ];
    let base = feedback_law(0.0, 0.0);
    assert_eq!(
        evaluate(&p, &with_gains(&base, 0.004, 0.3, flat), &Silent).unwrap(),
        evaluate(&p, &with_gains(&base, 0.004, 0.3, Vec::new()), &Silent).unwrap()
    );
}

#[test]
fn a_start_of_the_wrong_length_names_the_scheduled_variables() {
    let mut p = problem(1);
    p.settings.feedback.schedule_s = vec![20.0];
    p.settings.feedback.search.start = Some(vec![0.001, 0.1]);
    let e = feedback_design(&p, &Silent).unwrap_err().to_string();
    assert!(
        e.contains("feedback.search.start")
            && e.contains("must have 3 values (k_t, k_l, k_t at each knot)"),
        "{e}"
    );
}
