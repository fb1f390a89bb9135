//! End-to-end tests of the `tether-opt` binary: outputs, exit codes and error messages.
#![allow(clippy::unwrap_used, missing_docs)]

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tether-opt"))
}

/// Runs the binary with `args`, feeding `stdin`.
fn run(args: &[&str], stdin: &str) -> Output {
    let mut child = bin()
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap()
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tether-opt-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn simulate_with_no_config_runs_table1_case_a() {
    let o = run(&["simulate"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let s = &v["summary"];
    assert_eq!(s["collided"], false);
    assert!(s["first_collision_s"].is_null());
    assert_eq!(s["model"], "viscoelastic");
    let dock = &s["docking"];
    assert!(dock["time_s"].as_f64().unwrap() > 48.0);
    assert!(dock["relative_speed_mps"].as_f64().unwrap() < 0.1);
    assert!(s["peak_tension_n"].as_f64().unwrap() > s["min_tension_n"].as_f64().unwrap());
    assert_eq!(
        v["events"].as_array().unwrap().last().unwrap()["kind"],
        "docking"
    );
}

#[test]
fn fig4d_config_reports_both_collisions_and_writes_csv_and_svg() {
    let d = tmpdir("fig4d");
    let (out, csv, svg) = (d.join("r.json"), d.join("t.csv"), d.join("f.svg"));
    let o = run(
        &[
            "simulate",
            "configs/fig4d.json",
            "--out",
            out.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        "",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "with --out nothing goes to stdout");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let cols: Vec<f64> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "collision")
        .map(|e| e["time_s"].as_f64().unwrap())
        .collect();
    assert_eq!(cols.len(), 2, "{cols:?}");
    assert!(
        (cols[0] - 13.0).abs() < 1.0 && (cols[1] - 33.0).abs() < 1.0,
        "{cols:?}"
    );
    let csv = std::fs::read_to_string(&csv).unwrap();
    assert!(csv.starts_with("run,time_s,tug_position_m,debris_position_m"));
    assert!(csv.lines().count() > 400);
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("x1 (tug)"));
}

#[test]
fn stdin_config_and_several_configs() {
    let o = run(
        &["simulate", "-"],
        r#"{"system": {"thrust_n": 150}, "initial_state": {"tug_position_m": 26}}"#,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        json(&o)["summary"]["collided"],
        false,
        "Fig. 5: no collision at 150 N"
    );
    let o = run(
        &[
            "simulate",
            "configs/fig3-a1-1.0.json",
            "configs/fig3-a1-0.6.json",
        ],
        "",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let runs = v.as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs[0]["summary"]["min_tension_n"].as_f64().unwrap() > 0.0);
    assert!(runs[1]["summary"]["min_tension_n"].as_f64().unwrap() < 0.0);
}

/// Every invalid input exits 2 with a message naming the JSON path; nothing goes to stdout.
#[test]
fn invalid_inputs_exit_2_naming_the_field() {
    let cases: &[(&str, &str)] = &[
        (
            r#"{"system": {"tug_mass_kg": -3}}"#,
            "system.tug_mass_kg: must be > 0, got -3",
        ),
        (
            r#"{"system": {"debris_mass_kg": 0}}"#,
            "system.debris_mass_kg: must be > 0",
        ),
        (
            r#"{"system": {"duration_s": -1}}"#,
            "system.duration_s: must be > 0",
        ),
        (
            r#"{"system": {"initial_length_m": 0}}"#,
            "system.initial_length_m: must be > 0",
        ),
        (
            r#"{"system": {"tether": {"stiffness_n": -1}}}"#,
            "system.tether.stiffness_n: must be >= 0",
        ),
        (
            r#"{"system": {"tether": {"damping_ns": -1}}}"#,
            "system.tether.damping_ns: must be >= 0",
        ),
        (
            r#"{"system": {"tether": {"tension": "rope"}}}"#,
            "system.tether.tension: unknown variant",
        ),
        (
            r#"{"system": {"tug_mass_kg": "heavy"}}"#,
            "system.tug_mass_kg: invalid type",
        ),
        (r#"{"system": {"mass": 1}}"#, "system.mass: unknown field"),
        (r#"{"sistem": {}}"#, "sistem: unknown field"),
        (r#"{"system": {"thrust_n": 1e999}}"#, "system.thrust_n"),
        (
            r#"{"law": {"family": "odd_cosine", "coefficients": [0.5]}}"#,
            "law.coefficients: boundary condition",
        ),
        (
            r#"{"law": {"family": "cosine", "coefficients": [2, 0]}}"#,
            "law.coefficients: boundary condition L(t_k) = 0",
        ),
        (
            r#"{"law": {"family": "cosine"}}"#,
            "law: missing field `coefficients`",
        ),
        (
            r#"{"law": {"family": "spline", "coefficients": [1]}}"#,
            "law.family: unknown variant",
        ),
        (
            r#"{"law": {"family": "odd_cosine", "coefficients": []}}"#,
            "law.coefficients: needs at least 1",
        ),
        (
            r#"{"initial_state": {"tug_position_m": -5}}"#,
            "initial_state.tug_position_m: must exceed",
        ),
        (
            r#"{"initial_state": {"debris_position_m": 0}}"#,
            "initial_state: missing field `tug_position_m`",
        ),
        (
            r#"{"initial_state": {"tug_position_m": 20, "spin": 1}}"#,
            "initial_state.spin: unknown field",
        ),
        (
            r#"{"simulation": {"rtol": 0}}"#,
            "simulation.rtol: must be > 0",
        ),
        (
            r#"{"simulation": {"step_s": -0.1}}"#,
            "simulation.step_s: must be > 0",
        ),
        (
            r#"{"simulation": {"docking_radius_m": 0.0005}}"#,
            "simulation.length_floor_m: must be below docking_radius_m",
        ),
        (
            r#"{"simulation": {"integrator": "euler"}}"#,
            "simulation.integrator: unknown variant",
        ),
        (
            r#"{"simulation": {"model": "rigid"}, "initial_state": {"tug_position_m": 26}}"#,
            "initial_state.tug_position_m: must equal",
        ),
        (r#"{"system": "#, "stdin: system: EOF while parsing"),
        (
            r#"{"system": {"tether": {"stiffness_n": 1e9}}, "simulation": {"integrator": "rk4", "step_s": 0.5}}"#,
            "simulation.step_s: must be",
        ),
        ("[1, 2]", "stdin: expected a JSON object at the top level"),
        ("", "stdin: EOF while parsing"),
    ];
    for (input, expected) in cases {
        let o = run(&["simulate", "-"], input);
        assert_eq!(o.status.code(), Some(2), "{input}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(expected),
            "{input}: expected «{expected}» in «{}»",
            stderr(&o)
        );
        assert!(o.stdout.is_empty(), "{input}: no output on invalid input");
    }
    let o = run(&["simulate", "no/such/config.json"], "");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/config.json"));
}

#[test]
fn a_failed_write_leaves_no_partial_file_and_exits_1() {
    let d = tmpdir("nowrite");
    let good = d.join("r.json");
    let bad = d.join("missing-dir").join("f.svg");
    let o = run(
        &[
            "simulate",
            "--out",
            good.to_str().unwrap(),
            "--plot",
            bad.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("f.svg"));
    assert!(!bad.exists());
    // No temporary files are left behind either.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        left.iter().all(|n| !n.to_string_lossy().contains(".tmp-")),
        "{left:?}"
    );
}

#[test]
fn a_run_that_cannot_complete_exits_1() {
    // A step budget too small to finish: the run says where it stopped.
    let o = run(&["simulate", "-"], r#"{"simulation": {"max_steps": 10}}"#);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("integration stopped at t ="),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
}
