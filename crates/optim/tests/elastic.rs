//! Viscoelastic capture scenarios: the thrust threshold really is one (simulated just below it
//! some scenario fails, at it none does), results identical on 1 and 2 threads, invalid
//! scenario input named by its field, and a design passes its own evaluation.
#![allow(clippy::unwrap_used, missing_docs)]

use approx::assert_relative_eq;
use tether_optim::{design, min_thrust, ElasticProblem, Observer, OptimError, Silent, Status};
use tether_optim::{evaluate, ElasticObjective, ElasticSettings, Forms, Requirement, Scenario};
use tether_sim::{LawSpec, SystemParams, TensionForm};

fn ep(system: &SystemParams, settings: &ElasticSettings) -> ElasticProblem {
    ElasticProblem {
        system: *system,
        settings: settings.clone(),
    }
}

fn threshold_settings() -> ElasticSettings {
    ElasticSettings {
        objective: ElasticObjective::MinThrust,
        law: Some(LawSpec::paper_law8()),
        tension: Forms::both(),
        ..ElasticSettings::default()
    }
}

/// Coarser integration for tests that only compare runs with each other (thread counts):
/// Dormand–Prince at rtol 1e-7 takes about 40 % of the steps of 1e-9, and determinism does
/// not depend on the tolerance.
fn coarse(mut s: ElasticSettings) -> ElasticSettings {
    s.rtol = 1e-7;
    s.atol = 1e-10;
    s
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn threshold_of_law8_is_a_threshold() {
    let p = SystemParams::table1();
    let s = threshold_settings();
    let th = min_thrust(&ep(&p, &s), &LawSpec::paper_law8(), &Silent).unwrap();
    assert_eq!(th.status, Status::Optimal, "{:?}", th.message);
    let f = th.thrust_n.unwrap();
    let below = th.failing_below_n.unwrap();
    assert!(
        f > below && f - below <= s.thrust_tolerance_n,
        "{below} .. {f}"
    );
    assert_eq!(th.scenarios.len(), 8);
    assert!(th.scenarios.iter().all(|o| o.ok && o.collisions == 0));
    // Just below: a collision before docking (case d, whose 30 % stretch rebounds the bodies).
    let failing: Vec<_> = th.scenarios_below.iter().filter(|o| !o.ok).collect();
    assert!(!failing.is_empty());
    assert!(failing
        .iter()
        .all(|o| o.violations[0].requirement == Requirement::NoCollision && o.scenario == "d"));
    // Independently re-simulated with `evaluate` at both thrusts: the same verdicts.
    let at = evaluate(&ep(&p.with_thrust(f), &s), &LawSpec::paper_law8(), &Silent).unwrap();
    assert!(at.iter().all(|o| o.ok));
    assert_eq!(at, th.scenarios);
    let under = evaluate(
        &ep(&p.with_thrust(below), &s),
        &LawSpec::paper_law8(),
        &Silent,
    )
    .unwrap();
    assert!(under.iter().any(|o| !o.ok && o.collisions > 0));
    // The paper (Fig. 5): 150 N suffices for case d under its form. The paper-form threshold
    // alone must then be at most 150 N, and below the two-form one (no_compression cannot
    // push, so its bodies enter free flight faster: docs/paper-reproduction.md).
    let paper_only = ElasticSettings {
        tension: Forms::One(TensionForm::Paper),
        ..s.clone()
    };
    let tp = min_thrust(&ep(&p, &paper_only), &LawSpec::paper_law8(), &Silent).unwrap();
    let fp = tp.thrust_n.unwrap();
    assert!(fp <= 150.0 && fp < f, "paper form {fp} N, both forms {f} N");
    // Threshold bookkeeping: every listed thrust was simulated once, in rounds.
    assert_eq!(th.simulations, th.tested.len() * 8);
    assert!(th.tested.iter().any(|t| t.thrust_n == f && t.ok));
}

#[test]
fn fixed_thrust_and_infeasible_range() {
    let p = SystemParams::table1();
    let mut s = threshold_settings();
    s.scenarios = Some(vec![Scenario::at_rest("d", 26.0)]);
    s.tension = Forms::One(TensionForm::NoCompression);
    s.thrust_n = tether_optim::ThrustSpec::Range(tether_optim::ThrustRange {
        min: 50.0,
        max: 120.0,
    });
    let th = min_thrust(&ep(&p, &s), &LawSpec::paper_law8(), &Silent).unwrap();
    assert_eq!(th.status, Status::Infeasible);
    let m = th.message.unwrap();
    assert!(
        m.contains("no thrust in [50, 120] N") && m.contains("scenario d under no_compression"),
        "{m}"
    );
    assert!(th.thrust_n.is_none());
    assert_relative_eq!(th.failing_below_n.unwrap(), 120.0, max_relative = 1e-15);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let p = SystemParams::table1();
    let s = coarse(threshold_settings());
    let one = in_pool(1, || {
        min_thrust(&ep(&p, &s), &LawSpec::paper_law8(), &Silent).unwrap()
    });
    let two = in_pool(2, || {
        min_thrust(&ep(&p, &s), &LawSpec::paper_law8(), &Silent).unwrap()
    });
    // Determinism, not accuracy: the same runs in the same order give bit-identical results.
    assert_eq!(one, two);
    let d = quick_design();
    let one = in_pool(1, || design(&ep(&p, &d), &Silent).unwrap());
    let two = in_pool(2, || design(&ep(&p, &d), &Silent).unwrap());
    assert_eq!(one, two);
}

#[test]
fn invalid_scenarios_name_the_field() {
    let p = SystemParams::table1();
    let field = |s: &ElasticSettings| match min_thrust(&ep(&p, s), &LawSpec::paper_law8(), &Silent)
        .unwrap_err()
    {
        OptimError::InvalidSetting { field, .. } => field.to_string(),
        OptimError::Sim(e) => e.to_string(),
        other => panic!("unexpected {other:?}"),
    };
    let mut s = threshold_settings();
    let mut sc = Scenario::paper_cases(20.0);
    sc[2].tug_position_m = -1.0;
    s.scenarios = Some(sc.clone());
    assert_eq!(field(&s), "settings.scenarios[2].tug_position_m");
    sc[2].tug_position_m = 23.0;
    sc[1].tug_mass_kg = Some(0.0);
    s.scenarios = Some(sc.clone());
    assert_eq!(field(&s), "settings.scenarios[1].tug_mass_kg");
    sc[1].tug_mass_kg = None;
    sc[0].debris_velocity_mps = f64::NAN;
    s.scenarios = Some(sc);
    assert_eq!(field(&s), "settings.scenarios[0].debris_velocity_mps");
    // A bad key in JSON is a parse error naming it; a law that cannot be built names the law.
    let e = serde_json::from_str::<ElasticSettings>(
        r#"{"scenarios": [{"name": "a", "tug_position_m": 20, "tug_speed": 1}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("tug_speed"), "{e}");
    let mut s = threshold_settings();
    let bad = LawSpec::OddCosine {
        coefficients: vec![0.5],
    };
    s.law = Some(bad.clone());
    let e = min_thrust(&ep(&p, &s), &bad, &Silent)
        .unwrap_err()
        .to_string();
    // The law is the call's own argument: `law.…` (the caller knows where it wrote it).
    assert!(e.starts_with("law.coefficients"), "{e}");
    // The settings' starting law of a design is `settings.law.…`.
    let mut s = quick_design();
    s.law = Some(bad);
    let e = design(&ep(&p, &s), &Silent).unwrap_err().to_string();
    assert!(e.starts_with("settings.law.coefficients"), "{e}");
}

/// A small design problem: two scenarios (the slack and the most stretched capture), both
/// forms, a 1 m/s winch, law (8) seeds only, one search start of a few iterations, at rtol
/// 1e-7 (the design's
/// guarantee is relative to the settings it was simulated with, which the test re-uses).
fn quick_design() -> ElasticSettings {
    let mut s = coarse(ElasticSettings {
        tension: Forms::both(),
        max_reel_speed_mps: Some(1.0),
        max_docking_speed_mps: Some(0.1),
        scenarios: Some(vec![
            Scenario::at_rest("b", 17.0),
            Scenario::at_rest("d", 26.0),
        ]),
        ..ElasticSettings::default()
    });
    s.design.starts = 1;
    s.design.max_iterations = 2;
    s.design.rigid_seeds = false;
    s
}

#[test]
fn a_design_passes_its_own_evaluation() {
    let p = SystemParams::table1();
    let s = quick_design();
    let d = design(&ep(&p, &s), &Silent).unwrap();
    assert!(
        matches!(d.status, Status::Optimal | Status::NotConverged),
        "{:?}",
        d.message
    );
    let law = d.law.clone().unwrap();
    let f = d.thrust_n.unwrap();
    // The law is what `simulate` accepts (JSON round trip), with the winch limit built in.
    let json = serde_json::to_string(&law).unwrap();
    let back: LawSpec = serde_json::from_str(&json).unwrap();
    assert_eq!(back, law);
    assert_eq!(
        law.feedforward_options().unwrap().max_reel_speed_mps,
        Some(1.0)
    );
    let out = evaluate(&ep(&p.with_thrust(f), &s), &law, &Silent).unwrap();
    assert!(out.iter().all(|o| o.ok), "{out:#?}");
    assert_eq!(out, d.scenarios);
    // The winch limit holds on the commanded length, and the reported peak is the largest.
    for o in &out {
        assert!(o.reel.max_speed_mps <= 1.0 * (1.0 + 1e-9));
        assert!(o.docking_speed_mps.unwrap() <= 0.1);
    }
    let peak = out.iter().map(|o| o.peak_tension_n).fold(0.0, f64::max);
    assert_relative_eq!(d.peak_tension_n.unwrap(), peak, max_relative = 1e-15);
}

/// Counts progress reports and cancels after `after` of them.
struct CancelAfter {
    after: u64,
    seen: std::sync::atomic::AtomicU64,
}

impl Observer for CancelAfter {
    fn progress(&self, done: u64, total: u64) {
        assert!(done <= total);
        self.seen
            .fetch_max(done, std::sync::atomic::Ordering::SeqCst);
    }
    fn cancelled(&self) -> bool {
        self.seen.load(std::sync::atomic::Ordering::SeqCst) >= self.after
    }
}

#[test]
fn evaluate_ticks_per_scenario_and_cancels() {
    let p = ep(&SystemParams::table1(), &coarse(ElasticSettings::default()));
    let all = CancelAfter {
        after: u64::MAX,
        seen: 0.into(),
    };
    let out = evaluate(&p, &LawSpec::paper_law8(), &all).unwrap();
    assert_eq!(out.len(), 4);
    assert_eq!(all.seen.load(std::sync::atomic::Ordering::SeqCst), 4);
    assert_eq!(out, p.evaluate(&LawSpec::paper_law8()).unwrap());
    let stop = CancelAfter {
        after: 0,
        seen: 0.into(),
    };
    assert_eq!(
        evaluate(&p, &LawSpec::paper_law8(), &stop),
        Err(OptimError::Cancelled)
    );
}

#[test]
fn scenario_overrides_are_range_checked_through_the_registry() {
    for (key, v) in [
        ("stiffness_n", 1e12),
        ("damping_ns", 1e12),
        ("tug_mass_kg", 1e-6),
        ("tug_velocity_mps", 1e5),
    ] {
        let mut s = ElasticSettings::default();
        let mut sc = Scenario::paper_cases(20.0);
        assert!(sc[1].set(tether_sim::Param::from_name(key).unwrap(), v));
        s.scenarios = Some(sc);
        let e = s.validate(&SystemParams::table1()).unwrap_err();
        assert_eq!(
            e.field().unwrap().to_string(),
            format!("scenarios[1].{key}"),
            "{e}"
        );
        assert!(e.to_string().contains("must be in ["), "{e}");
    }
    let mut s = ElasticSettings::default();
    s.design.starts = 1_000_000_000;
    let e = s.validate(&SystemParams::table1()).unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "design.starts");
}

/// A scenario's law plans with the problem's system: an elastic feedforward law's stretch is
/// planned at the nominal EA, and the scenario's stiffer tether is what the run meets. The
/// outcome equals a direct run of the law built on the nominal system, not one built on the
/// scenario's.
#[test]
fn a_scenario_law_plans_with_the_nominal_system() {
    use tether_sim::{simulate, FeedforwardOptions, InitialState, LengthLaw};
    let p = SystemParams::table1();
    let mut sc = Scenario::at_rest("stiff", 23.0);
    sc.stiffness_n = Some(9000.0);
    let s = ElasticSettings {
        scenarios: Some(vec![sc.clone()]),
        tension: Forms::One(TensionForm::Paper),
        ..ElasticSettings::default()
    };
    let law = LawSpec::elastic_feedforward(LawSpec::paper_law8(), FeedforwardOptions::default());
    let out = evaluate(&ep(&p, &s), &law, &Silent).unwrap();
    let init = InitialState {
        tug_position_m: 23.0,
        ..InitialState::at_rest(20.0)
    };
    let actual = sc.system(&p).with_tension(TensionForm::Paper);
    let run = |planned: &SystemParams| {
        let built = LengthLaw::build(&law, planned, &init).unwrap();
        simulate(&actual, &built, &init, &s.sim_settings()).unwrap()
    };
    let nominal = run(&p);
    assert_eq!(out[0].peak_tension_n, nominal.summary.peak_tension_n);
    let knowing = run(&actual);
    assert_ne!(
        knowing.summary.peak_tension_n,
        nominal.summary.peak_tension_n
    );
}
