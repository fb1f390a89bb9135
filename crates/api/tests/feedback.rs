//! A `tension_feedback` law through tether-api: the shipped config simulates with its control
//! record, and bad fields of the law are named at their config paths.
#![allow(clippy::unwrap_used, missing_docs)]

use serde_json::{json, Value};
use tether_api::{simulate, Document};

fn config() -> Value {
    let text = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/feedback-law8-f100.json"
    ))
    .unwrap();
    serde_json::from_slice(&text).unwrap()
}

fn run(v: &Value) -> Result<tether_api::SimulateResponse, tether_api::ApiError> {
    let doc = Document::from_bytes(serde_json::to_string(v).unwrap().as_bytes())?;
    simulate("feedback", &doc)
}

#[test]
fn the_shipped_config_simulates_with_its_control_record() {
    let r = run(&config()).unwrap();
    let c = r.control.as_ref().unwrap();
    // 10 Hz up to docking: one controller sample per 0.1 s.
    let t_end = r.summary.end_time_s;
    assert_eq!(c.samples.len(), (t_end * 10.0).ceil() as usize);
    assert!(r.summary.docking.is_some());
    assert!(c.energy.residual_j.abs() < 1e-6 * c.energy.thrust_work_j.abs());
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["input"]["law"]["family"], "tension_feedback");
    assert!(json["control"]["samples"][0]["measured_tension_n"].is_number());
    // An open-loop law's response has no control key.
    let mut open = config();
    open["law"] = json!({"family": "odd_cosine", "coefficients": [1.0]});
    let json = serde_json::to_value(run(&open).unwrap()).unwrap();
    assert!(json.get("control").is_none());
}

#[test]
fn bad_fields_are_named_at_their_config_paths() {
    let cases: [(&str, Value, &str); 4] = [
        ("/law/gains/k_t", json!(-1.0), "law.gains.k_t"),
        (
            "/law/winch/time_constant_s",
            json!(0.0),
            "law.winch.time_constant_s",
        ),
        (
            "/law/sensors/sample_rate_hz",
            json!(1e9),
            "law.sensors.sample_rate_hz",
        ),
        (
            "/law/reference/coefficients",
            json!([0.5]),
            "law.reference.coefficients",
        ),
    ];
    for (pointer, value, path) in cases {
        let mut v = config();
        *v.pointer_mut(pointer).unwrap() = value;
        let e = run(&v).unwrap_err();
        let named = e.path().map(|p| p.to_string()).unwrap_or_default();
        assert!(named.starts_with(path), "{pointer}: named `{named}`: {e}");
    }
    let mut v = config();
    v["law"]["gains"]["k_d"] = json!(1.0);
    let e = run(&v).unwrap_err();
    assert!(e.to_string().contains("k_d"), "{e}");
}

/// `law_plan`: the law plans with its fields, the run has `system`'s. A feedback law whose
/// plan holds the system's own values runs as without one; one planned for a lighter debris
/// runs another T_ref. It is echoed in the response, named at its paths when bad, and refused
/// by the commands that plan laws themselves.
#[test]
fn law_plan_is_what_the_law_plans_with() {
    let plain = run(&config()).unwrap();
    let mut same = config();
    same["law_plan"] = json!({"debris_mass_kg": 1720.0, "thrust_n": 100.0});
    let r = run(&same).unwrap();
    assert_eq!(r.summary, plain.summary);
    let echoed = serde_json::to_value(&r).unwrap();
    assert_eq!(echoed["input"]["law_plan"], same["law_plan"]);
    let mut lighter = config();
    lighter["law_plan"] = json!({"debris_mass_kg": 1400.0});
    let other = run(&lighter).unwrap();
    assert_ne!(other.summary.final_state, plain.summary.final_state);
    assert_eq!(other.input.system.debris_mass_kg, 1720.0);
    for (plan, path) in [
        (
            json!({"initial_length_m": 20.0}),
            "law_plan.initial_length_m",
        ),
        (json!({"tug_mass_kg": 0.0}), "law_plan.tug_mass_kg"),
        (json!({"stiffness_n": "stiff"}), "law_plan.stiffness_n"),
    ] {
        let mut bad = config();
        bad["law_plan"] = plan;
        let e = run(&bad).unwrap_err();
        let paths: Vec<String> = e.issues().iter().map(|i| i.path.to_string()).collect();
        assert!(paths.contains(&path.to_string()), "{paths:?}: {e}");
    }
    let cfg = tether_api::Config::from_bytes(serde_json::to_string(&lighter).unwrap().as_bytes())
        .unwrap();
    let e = tether_api::solve("plan", &cfg, &tether_api::Silent).unwrap_err();
    assert_eq!(e.issues()[0].path.to_string(), "law_plan");
}
