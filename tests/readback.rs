//! A `solve` result file reads back through the CLI: a robust mass-box result (the box of
//! docs/robust.md) verifies at the four corners of its box and simulates.
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Command;

use serde_json::Value;

fn tether_opt(dir: &std::path::Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tether-opt"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn a_mass_box_result_verifies_at_its_corners_and_simulates() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("box.json"),
        r#"{"optimise": {"uncertainty": {"tug_mass_kg": [680.4, 831.6], "debris_mass_kg": [1376, 2064]}}}"#,
    )
    .unwrap();
    let (code, _, err) = tether_opt(dir.path(), &["solve", "box.json", "--out", "law.json"]);
    assert_eq!(code, 0, "{err}");
    let law: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("law.json")).unwrap())
            .unwrap();

    let (code, out, err) = tether_opt(dir.path(), &["verify", "law.json"]);
    assert_eq!(code, 0, "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["ok"], Value::Bool(true));
    assert_eq!(report["mass_box"], law["mass_box"]);
    let corners = report["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 4);
    for (k, c) in corners.iter().zip(law["corners"].as_array().unwrap()) {
        assert_eq!(k["tug_mass_kg"], c["tug_mass_kg"]);
        assert_eq!(k["debris_mass_kg"], c["debris_mass_kg"]);
        assert_eq!(k["ok"], Value::Bool(true));
    }

    let (code, out, err) = tether_opt(dir.path(), &["simulate", "law.json"]);
    assert_eq!(code, 0, "{err}");
    let run: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(run["input"]["law"], law["law"]);
    assert_eq!(run["input"]["system"], law["system"]);
}
