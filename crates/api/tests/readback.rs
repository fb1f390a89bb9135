//! Every kind of `solve` result reads back as an input: rigid, threshold, design, robust mass
//! box and robust scenario results each simulate and verify; a mass-box result is verified at
//! the four corners of its box.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use serde_json::{json, Value};
use tether_api::{simulate, solve, verify, Config, Document, Silent, Status, VerifyReport};

/// Solves `cfg`, checks the result is optimal and returns it as JSON.
fn solved(cfg: Value) -> Value {
    let c = Config::from_value(cfg.clone()).unwrap();
    let r = solve("t", &c, &Silent).unwrap();
    assert_eq!(r.status(), Status::Optimal, "{cfg}: {:?}", r.message());
    serde_json::to_value(&r).unwrap()
}

/// Reads `result` back, simulates it at its own system and law, and verifies it.
fn reads_back(result: &Value) -> VerifyReport {
    let d = Document::from_value(result.clone()).unwrap();
    assert!(matches!(d, Document::Result(_)));
    let run = simulate("r", &d).unwrap();
    assert_eq!(
        serde_json::to_value(&run.input.law).unwrap(),
        result["law"],
        "the law simulated is the result's"
    );
    assert_eq!(
        run.input.system.thrust_n,
        result["thrust_n"].as_f64().unwrap()
    );
    verify("r", &d, &Silent).unwrap()
}

fn viscoelastic_light() -> Value {
    json!({"model": "viscoelastic", "thrust_tolerance_n": 0.5,
           "scenarios": [{"name": "rest", "tug_position_m": 20}]})
}

#[test]
fn rigid_threshold_and_design_results_read_back() {
    let rigid = solved(json!({"optimise": {"terms": 6}}));
    assert!(reads_back(&rigid).ok());

    let mut t = viscoelastic_light();
    t["objective"] = json!("min_thrust");
    t["law"] = json!({"family": "odd_cosine", "coefficients": [1.0, 0.0]});
    let threshold = solved(json!({"optimise": t}));
    assert!(
        reads_back(&threshold).ok(),
        "the threshold passes its scenarios"
    );

    let mut d = viscoelastic_light();
    d["thrust_n"] = json!(80);
    d["design"] = json!({"starts": 1, "rigid_seeds": false});
    let design = solved(json!({"optimise": d}));
    assert!(reads_back(&design).ok(), "the design passes its scenarios");
}

/// The mass box of docs/robust.md read back: `verify` checks the four corners, each passes,
/// and each corner's exact minimum tension is the one the solve certified at that corner.
#[test]
fn a_mass_box_result_reads_back_and_is_verified_at_its_corners() {
    let r = solved(json!({"optimise": {"uncertainty": {
        "tug_mass_kg": [680.4, 831.6], "debris_mass_kg": [1376, 2064]}}}));
    let report = reads_back(&r);
    assert!(report.ok(), "{:?}", report.failure());
    let VerifyReport::Rigid(v) = &report else {
        panic!("a mass-box result is checked against the rigid tether")
    };
    assert_eq!(v.corners.len(), 4);
    let certified = r["corners"].as_array().unwrap();
    assert_eq!(certified.len(), 4);
    for (k, c) in v.corners.iter().zip(certified) {
        assert_eq!(k.tug_mass_kg, c["tug_mass_kg"].as_f64().unwrap());
        assert_eq!(k.debris_mass_kg, c["debris_mass_kg"].as_f64().unwrap());
        assert!(k.ok && k.first_violation.is_none());
        let tension = k
            .checks
            .iter()
            .find(|c| c.requirement.starts_with("tension T(t) >"))
            .unwrap();
        // Both are exact roots of dT/dx of the same polynomial.
        assert_relative_eq!(
            tension.value,
            c["min_tension_n"].as_f64().unwrap(),
            max_relative = 1e-9
        );
    }
    // Each corner is reported in words.
    assert_eq!(
        report.cases().len(),
        v.corners.iter().map(|k| k.checks.len()).sum::<usize>()
    );
    assert!(
        report.cases()[0].0.contains("m1 = 680.4 kg"),
        "{:?}",
        report.cases()
    );

    // A requirement the box cannot meet fails at a named corner: the least of the four
    // minimum tensions is the one that fails first as T_min rises above it.
    let least = v.corners.iter().map(|k| {
        k.checks
            .iter()
            .find(|c| c.requirement.starts_with("tension"))
            .unwrap()
            .value
    });
    let least = least.fold(f64::INFINITY, f64::min);
    let mut edited = r.clone();
    edited["optimise"]["min_tension_n"] = json!(least + 0.5);
    let fails = verify("r", &Document::from_value(edited).unwrap(), &Silent).unwrap();
    assert!(!fails.ok());
    assert!(
        fails.failure().unwrap().contains("at corner m1 ="),
        "{:?}",
        fails.failure()
    );

    // The box itself is read as strictly as the rest of the result.
    let mut bad = r.clone();
    bad["mass_box"]["tug_mass_kg"] = json!([900, 700]);
    let e = Document::from_value(bad)
        .and_then(|d| verify("r", &d, &Silent).map(|_| ()))
        .unwrap_err();
    assert_eq!(
        e.path().unwrap().to_string(),
        "mass_box.tug_mass_kg[0]",
        "{e}"
    );
}

/// A robust threshold over drawn scenarios (ε = 0.3, β = 0.1, d = 1: 7 scenarios) reads
/// back: it simulates, and `verify` checks its law at its thrust in the scenarios of its
/// `optimise` section (the drawn ones are not part of a result).
#[test]
fn robust_scenario_results_read_back() {
    let mut t = viscoelastic_light();
    t["objective"] = json!("min_thrust");
    t["law"] = json!({"family": "odd_cosine", "coefficients": [1.0, 0.0]});
    t.as_object_mut().unwrap().remove("scenarios");
    t["uncertainty"] = json!({
        "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]}},
        "violation_probability": 0.3, "confidence": 0.1, "check_samples": 5});
    let r = solved(json!({"optimise": t}));
    assert!(r.get("guarantee").is_some(), "a robust threshold: {r}");
    let VerifyReport::Scenarios(v) = reads_back(&r) else {
        panic!("a viscoelastic result is checked over scenarios")
    };
    assert_eq!(v.thrust_n, r["thrust_n"].as_f64().unwrap());
    assert_eq!(serde_json::to_value(&v.law).unwrap(), r["law"]);
    assert!(!v.scenarios.is_empty());
}

/// A feedback design's result (the gains of a `tension_feedback` law) reads back: `simulate`
/// runs its law at its thrust and `verify` passes it over its scenarios.
#[test]
fn a_feedback_design_result_reads_back() {
    let mut d = viscoelastic_light();
    d["scenarios"] = json!([{"name": "rest", "tug_position_m": 20},
                            {"name": "stretched", "tug_position_m": 26}]);
    d["thrust_n"] = json!(100);
    d["law"] = json!({
        "family": "tension_feedback",
        "reference": {"family": "odd_cosine", "coefficients": [1.0]},
        "gains": {"k_t": 0.0, "k_l": 0.0},
        "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
        "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2.0},
        "seed": 4
    });
    d["feedback"] = json!({"search": {"max_generations": 60, "restarts": 0, "tolerance": 0.05}});
    let c = Config::from_value(json!({"optimise": d})).unwrap();
    let r = solve("t", &c, &Silent).unwrap();
    assert!(
        matches!(r, tether_api::SolveResponse::FeedbackDesign(_)),
        "{r:?}"
    );
    assert_eq!(r.status(), Status::Optimal, "{:?}", r.message());
    let result = serde_json::to_value(&r).unwrap();
    assert_eq!(result["law"]["family"], "tension_feedback");
    assert_eq!(result["law"]["gains"]["k_t"], result["k_t"]);
    let report = reads_back(&result);
    assert!(report.ok(), "{report:?}");
}

/// A robust feedback design states its a-posteriori check; `verify` re-runs the check's
/// samples (the same draws and noise seeds) and finds the stated count and bound; a result
/// whose bound was lowered by hand, or whose count was edited, fails verification.
#[test]
fn a_robust_feedback_result_is_verified_against_its_check() {
    let mut d = viscoelastic_light();
    d.as_object_mut().unwrap().remove("scenarios");
    d["thrust_n"] = json!(100);
    d["law"] = json!({
        "family": "tension_feedback",
        "reference": {"family": "odd_cosine", "coefficients": [1.0]},
        "gains": {"k_t": 0.001, "k_l": 0.1},
        "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
        "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2.0},
        "seed": 4
    });
    d["feedback"] = json!({"scenarios": 3, "k_t": [0.001, 0.0012], "k_l": [0.05, 0.15],
                           "search": {"max_generations": 2, "restarts": 0, "tolerance": 1e6}});
    d["uncertainty"] = json!({"parameters": {"tug_position_m": {"uniform": [19, 21]}},
                              "check_samples": 6, "seed": 2});
    let result = solved(json!({"optimise": d}));
    let stated = result["check"].clone();
    assert_eq!(stated["samples"], 6, "{result}");
    assert_eq!(stated["first_index"], 3);
    let check_of = |r: &Value| {
        let VerifyReport::Scenarios(v) =
            verify("r", &Document::from_value(r.clone()).unwrap(), &Silent).unwrap()
        else {
            panic!("a viscoelastic result is checked over scenarios")
        };
        v
    };
    let v = check_of(&result);
    let c = v.check.clone().unwrap();
    assert!(c.ok, "{c:?}");
    assert_eq!(c.violations, stated["violations"].as_u64().unwrap());
    assert_eq!(c.upper_bound, stated["upper_bound"].as_f64().unwrap());
    let bound = tether_optim::stats::clopper_pearson_upper(c.violations, 6, c.confidence).unwrap();
    assert_eq!(c.upper_bound, bound);
    assert_eq!(v.ok, v.scenarios.iter().all(|o| o.ok));

    // A lowered bound no longer holds: verify fails, naming the check.
    let mut tampered = result.clone();
    tampered["check"]["upper_bound"] = json!(bound / 2.0);
    let v = check_of(&tampered);
    let c = v.check.clone().unwrap();
    assert!(!c.ok && !v.ok, "{c:?}");
    assert!(c.message.ends_with("is below it"), "{}", c.message);
    let report = VerifyReport::Scenarios(v);
    if report
        .cases()
        .iter()
        .all(|(name, ok, _)| *ok || name == "a-posteriori check")
    {
        let f = report.failure().unwrap();
        assert!(f.starts_with("a-posteriori check: "), "{f}");
    }

    // An edited count fails too.
    let mut tampered = result.clone();
    tampered["check"]["violations"] = json!(c.violations + 1);
    let c = check_of(&tampered).check.unwrap();
    assert!(!c.ok, "{c:?}");
    assert!(c.message.contains("the result states"), "{}", c.message);

    // The uncertainty the samples were drawn from is required to re-run them.
    let mut bare = result.clone();
    bare.as_object_mut().unwrap().remove("uncertainty");
    let e = verify("r", &Document::from_value(bare).unwrap(), &Silent).unwrap_err();
    assert!(e.to_string().starts_with("uncertainty: missing"), "{e}");
}
