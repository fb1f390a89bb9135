//! The JSON Schema of a config against the parser: every shipped config validates, and bad
//! configs the parser rejects are rejected by the schema too.
#![allow(clippy::unwrap_used)]

use serde_json::Value;

fn validator() -> jsonschema::Validator {
    jsonschema::validator_for(&tether_api::schema()).unwrap()
}

fn configs() -> Vec<(String, Value)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let v: Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
            out.push((p.display().to_string(), v));
        }
    }
    assert!(out.len() >= 20, "found {} configs", out.len());
    out
}

#[test]
fn every_shipped_config_parses_and_validates_against_the_schema() {
    let v = validator();
    for (name, cfg) in configs() {
        tether_api::Config::from_value(cfg.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let errors: Vec<String> = v.iter_errors(&cfg).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
    }
}

#[test]
fn the_schema_rejects_what_the_parser_rejects() {
    let v = validator();
    let bad = [
        r#"{"sistem": {}}"#,
        r#"{"system": {"mass": 1}}"#,
        r#"{"system": {"tug_mass_kg": "heavy"}}"#,
        r#"{"system": {"tether": {"tension": "rope"}}}"#,
        r#"{"law": {"family": "spline", "coefficients": [1]}}"#,
        r#"{"law": {"family": "cosine"}}"#,
        r#"{"law": {"family": "odd_cosine", "coefficients": ["x"]}}"#,
        r#"{"initial_state": {"debris_position_m": 0}}"#,
        r#"{"initial_state": {"tug_position_m": 20, "spin": 1}}"#,
        r#"{"simulation": {"integrator": "euler"}}"#,
        r#"{"simulation": {"stop_at": "never"}}"#,
        r#"{"optimise": {"objective": "speed"}}"#,
        r#"{"optimise": {"terms": "many"}}"#,
        r#"{"optimise": {"bogus": 1}}"#,
        r#"{"optimise": {"thrust_n": {"min": 0, "max": 5, "step": 1}}}"#,
        r#"{"optimise": {"model": "viscoelastic", "tension": "elastic"}}"#,
        r#"{"optimise": {"model": "viscoelastic", "scenarios": [{"name": "a"}]}}"#,
        r#"{"verify": {"bogus": 1}}"#,
        r#"{"verify": {"min_tension_n": "x"}}"#,
        r#"{"optimise": {"model": "viscoelastic", "settle_time_s": 30, "min_tension_n": "x"}}"#,
        r#"{"dispersion": {"sensitivity": {"method": "morris", "samples": 100}}}"#,
        r#"{"dispersion": {"sensitivity": {"method": "sobol"}}}"#,
        r#"{"dispersion": {"sensitivity": {"method": "sobol", "samples": 100, "n": 1}}}"#,
        r#"{"dispersion": {"parameters": {"winch_speed": {"uniform": [1, 2]}}}}"#,
        r#"{"law_plan": {"initial_length_m": 20}}"#,
        r#"{"law_plan": {"stiffness_n": "x"}}"#,
    ];
    for text in bad {
        let value: Value = serde_json::from_str(text).unwrap();
        assert!(
            tether_api::Config::from_value(value.clone()).is_err(),
            "the parser accepts {text}"
        );
        assert!(!v.is_valid(&value), "the schema accepts {text}");
    }
}

#[test]
fn a_partial_config_is_valid() {
    let v = validator();
    for text in [
        "{}",
        r#"{"system": {"thrust_n": 50}}"#,
        r#"{"optimise": {"terms": 8}}"#,
        r#"{"optimise": {"model": "viscoelastic", "settle_time_s": 30, "min_tension_n": 5}}"#,
        r#"{"dispersion": {"sensitivity": {"method": "sobol", "samples": 100}}}"#,
        r#"{"dispersion": {"parameters": {"tension_bias": {"uniform": [0, 0.1]}}}}"#,
        r#"{"law_plan": {"stiffness_n": 6000, "thrust_n": 100}}"#,
    ] {
        let value: Value = serde_json::from_str(text).unwrap();
        assert!(v.is_valid(&value), "{text}");
        tether_api::Config::from_value(value).unwrap();
    }
}
