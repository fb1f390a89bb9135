//! Invalid input: every offending field of a document at once, in plain words, each at a
//! path the config schema accepts.
#![allow(clippy::unwrap_used)]

use serde_json::{json, Value};
use tether_api::{solve, ApiError, Config, Silent};

/// The error of reading `v` as a config and, when it reads, of solving it.
fn error_of(v: Value) -> ApiError {
    match Config::from_value(v.clone()) {
        Err(e) => e,
        Ok(c) => solve("t", &c, &Silent).map(|_| ()).unwrap_err(),
    }
}

fn paths(e: &ApiError) -> Vec<String> {
    e.issues().iter().map(|i| i.path.to_string()).collect()
}

/// Whether `path` leads through the schema: each key a property (through references and
/// alternatives), each index an item.
fn schema_has(path: &str) -> bool {
    let root = tether_api::schema();
    fn expand<'a>(root: &'a Value, n: &'a Value, out: &mut Vec<&'a Value>) {
        out.push(n);
        if let Some(r) = n.get("$ref").and_then(Value::as_str) {
            expand(root, &root["$defs"][r.trim_start_matches("#/$defs/")], out);
        }
        for k in ["anyOf", "oneOf", "allOf"] {
            for x in n.get(k).and_then(Value::as_array).into_iter().flatten() {
                expand(root, x, out);
            }
        }
    }
    let mut here = vec![&root];
    for step in path.replace('[', ".[").split('.') {
        let mut all = Vec::new();
        for n in &here {
            expand(&root, n, &mut all);
        }
        here = all
            .into_iter()
            .filter_map(|n| {
                if step.starts_with('[') {
                    n.get("items")
                        .or_else(|| n.get("prefixItems").and_then(|p| p.get(0)))
                } else {
                    n.get("properties").and_then(|p| p.get(step))
                }
            })
            .collect();
        if here.is_empty() {
            return false;
        }
    }
    true
}

#[test]
fn three_bad_fields_are_three_issues() {
    let e = error_of(json!({
        "system": {"tug_mass_kg": "heavy"},
        "simulation": {"integrator": "euler"},
        "optimise": {"terms": "many"}
    }));
    assert!(e.is_invalid());
    let mut p = paths(&e);
    p.sort();
    assert_eq!(
        p,
        [
            "optimise.terms",
            "simulation.integrator",
            "system.tug_mass_kg"
        ],
        "{e}"
    );
    // The display lists each on its own line, the first as before.
    assert_eq!(e.to_string().lines().count(), 3, "{e}");
    assert_eq!(e.path().unwrap().to_string(), "optimise.terms");
}

#[test]
fn one_bad_field_is_one_issue() {
    let e = error_of(json!({"system": {"tug_mass_kg": "heavy"}}));
    assert_eq!(paths(&e), ["system.tug_mass_kg"]);
    let e = error_of(json!({"optimise": {"bogus": 1}}));
    assert_eq!(paths(&e), ["optimise.bogus"], "{e}");
}

/// A section written as a list is read by position by the typed reading (`system[5]`, not a
/// place of the schema): the schema's account names the section instead.
#[test]
fn a_section_given_as_a_list_is_named_as_the_section() {
    let e = error_of(json!({"system": [0.001, 0.001, 0.001, 0.001, 0.001, 0.001]}));
    assert_eq!(paths(&e), ["system"], "{e}");
    assert!(e.to_string().contains("expected an object"), "{e}");
}

#[test]
fn messages_say_types_in_words() {
    for (v, words) in [
        (
            json!({"system": {"tug_mass_kg": "heavy"}}),
            "expected a number",
        ),
        (
            json!({"optimise": {"terms": -1}}),
            "expected a whole number ≥ 0",
        ),
        (
            json!({"optimise": {"samples": 2.5}}),
            "expected a whole number ≥ 0",
        ),
    ] {
        let e = error_of(v.clone());
        let text = e.to_string();
        assert!(text.contains(words), "{v}: {text}");
        for rust in ["f64", "usize", "u64", "u32"] {
            assert!(!text.contains(rust), "{v}: {text}");
        }
    }
}

/// An elastic config whose docking radius is below every run's length floor names the
/// radius, and an RK4 step too long for a scenario's stiff tether names the section's own
/// `step_s`: both paths the schema accepts.
#[test]
fn error_paths_are_schema_paths() {
    let law = json!({"family": "odd_cosine", "coefficients": [1.0, 0.0]});
    for (v, path) in [
        (
            json!({"optimise": {"model": "viscoelastic", "objective": "min_thrust",
                   "law": law, "docking_radius_m": 1e-9}}),
            "optimise.docking_radius_m",
        ),
        (
            json!({"optimise": {"model": "viscoelastic", "objective": "min_thrust",
                   "law": law, "integrator": "rk4", "step_s": 0.3,
                   "scenarios": [{"name": "stiff", "tug_position_m": 20,
                                  "stiffness_n": 1e6}]}}),
            "optimise.step_s",
        ),
    ] {
        let e = error_of(v.clone());
        assert!(e.is_invalid(), "{v}: {e}");
        assert_eq!(e.path().unwrap().to_string(), path, "{v}: {e}");
        assert!(schema_has(path), "{path}");
    }
    assert!(!schema_has("optimise.length_floor_m"));
    assert!(!schema_has("optimise.simulation.step_s"));
    assert!(schema_has("optimise.scenarios[0].stiffness_n"));
}
