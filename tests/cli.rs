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

/// A scratch directory, removed when the test ends.
fn tmpdir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("tether-opt-cli-{name}-"))
        .tempdir()
        .unwrap()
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
    let scratch = tmpdir("fig4d");
    let d = scratch.path();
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
        ("", "stdin: empty document: expected a JSON object"),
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
    let scratch = tmpdir("nowrite");
    let d = scratch.path();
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
    let left: Vec<_> = std::fs::read_dir(d)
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

fn f64_at(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// `solve` with no config: Table 1, cosine, peak tension, F free; the result is optimal,
/// certified, near the physical bound, and feeds back into `verify` (exit 0) and `simulate`.
#[test]
fn solve_default_is_certified_and_its_result_verifies_and_simulates() {
    let scratch = tmpdir("solve");
    let d = scratch.path();
    let (out, svg) = (d.join("sol.json"), d.join("sol.svg"));
    let o = run(
        &[
            "solve",
            "--out",
            out.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["law"]["family"], "cosine");
    assert_eq!(v["certificate"]["certified"], true);
    // The certified minimum tension meets T_min = 1 N (default) and the peak is within 2 %
    // of the physical lower bound with 12 terms (tether-optim's tests pin the figures).
    assert!(f64_at(&v, "min_tension_n") >= 1.0 - 1e-6);
    let gap = f64_at(&v, "gap_to_bound_percent");
    assert!(gap > 0.0 && gap < 2.0, "gap {gap}");
    let bound = f64_at(&v, "lower_bound_peak_tension_n");
    // T_min = 1 N raises the bound above its T_min = 0 value, 33.61 N at F = 24.19 N.
    assert!(
        bound > 33.61 && bound < f64_at(&v, "peak_tension_n"),
        "{bound}"
    );
    approx::assert_relative_eq!(
        f64_at(&v["system"], "thrust_n"),
        f64_at(&v, "thrust_n"),
        max_relative = 1e-15
    );
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("T_min"));

    let o = run(&["verify", out.to_str().unwrap()], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o)["ok"], true);

    // The result's system and law are a valid simulate config once the solve-only keys go.
    let mut cfg = serde_json::Map::new();
    cfg.insert("system".into(), v["system"].clone());
    cfg.insert("law".into(), v["law"].clone());
    cfg.insert("simulation".into(), serde_json::json!({"model": "rigid"}));
    let o = run(
        &["simulate", "-"],
        &serde_json::Value::Object(cfg).to_string(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = &json(&o)["summary"];
    approx::assert_relative_eq!(
        f64_at(s, "peak_tension_n"),
        f64_at(&v, "peak_tension_n"),
        max_relative = 1e-6
    );
}

/// `verify` is a CI gate: Fig. 3's a1 = 0.6 loses tension before t_k (exit 1, the time
/// named); law (8) passes; a requirement it cannot meet fails; bad input exits 2.
#[test]
fn verify_exit_codes() {
    let o = run(&["verify", "configs/fig3-a1-0.6.json"], "");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("FAILED: tension") && e.contains("falls to T_min = 0 N at t = 4"),
        "{e}"
    );
    let v = json(&o);
    assert_eq!(v["ok"], false);
    let first = v["first_violation"]["first_failure_s"].as_f64().unwrap();
    assert!(first > 40.0 && first < 50.0, "{first}");

    let o = run(&["verify", "configs/table1.json"], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let o = run(
        &["verify", "-"],
        r#"{"law": {"family": "odd_cosine", "coefficients": [1.0]},
            "verify": {"min_tension_n": 50}}"#,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));

    let o = run(
        &["verify", "-"],
        r#"{"law": {"family": "odd_cosine", "coefficients": [1.0]},
            "verify": {"max_reel_speed_mps": 0.5}}"#,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("reel speed"), "{}", stderr(&o));

    for (input, msg) in [
        (r#"{"verify": {"bogus": 1}}"#, "verify.bogus: unknown field"),
        (r#"{"verify": {"min_tension_n": 0}}"#, "law: missing"),
        (
            r#"{"law": {"family": "odd_cosine", "coefficients": [1.0]},
                "verify": {"max_reel_speed_mps": -1}}"#,
            "verify.max_reel_speed_mps: must be finite and > 0",
        ),
        (r#"{"verify": "#, "stdin"),
        (
            r#"{"status": "infeasible", "law": null, "system": {}}"#,
            "status: is \"infeasible\": verify gates on results whose status is \"optimal\"",
        ),
    ] {
        let o = run(&["verify", "-"], input);
        assert_eq!(o.status.code(), Some(2), "{input}: {}", stderr(&o));
        assert!(stderr(&o).contains(msg), "{input}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{input}");
    }
}

/// An infeasible optimisation is an answer (exit 3, the least thrust named), not a crash;
/// invalid settings exit 2 naming the `optimise.` field.
#[test]
fn solve_infeasible_and_invalid() {
    let o = run(&["solve", "-"], r#"{"optimise": {"thrust_n": 5}}"#);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["status"], "infeasible");
    assert!(v["law"].is_null());
    assert!(stderr(&o).contains("below the"), "{}", stderr(&o));

    let o = run(
        &["solve", "-"],
        r#"{"optimise": {"thrust_n": 100, "min_tension_n": 200}}"#,
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));

    for (input, msg) in [
        (
            r#"{"optimise": {"terms": 0}}"#,
            "optimise.terms: must be >= 2",
        ),
        (
            r#"{"optimise": {"terms": "x"}}"#,
            "optimise.terms: invalid type",
        ),
        (
            r#"{"optimise": {"objective": "speed"}}"#,
            "optimise.objective: unknown variant",
        ),
        (
            r#"{"optimise": {"thrust_n": {"min": 10, "max": 5}}}"#,
            "optimise.thrust_n.min: must be <=",
        ),
        (
            r#"{"optimise": {"thrust_n": {"min": 0, "max": 5, "foo": 1}}}"#,
            "optimise.thrust_n.foo: unknown field",
        ),
        (
            r#"{"optimise": {"min_tension_n": -1}}"#,
            "optimise.min_tension_n: must be finite and >= 0",
        ),
        (
            r#"{"system": {"duration_s": 0}}"#,
            "system.duration_s: must be > 0",
        ),
    ] {
        let o = run(&["solve", "-"], input);
        assert_eq!(o.status.code(), Some(2), "{input}: {}", stderr(&o));
        assert!(stderr(&o).contains(msg), "{input}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{input}");
    }
}

/// A feedback design's tension floor after the settling time: a floor no law can hold (law
/// (8) at F = 100 N never pulls 1000 N after 30 s) is an infeasible answer, exit 3, its
/// closest candidate's failure naming the requirement; the floor without a settling time is
/// invalid input naming `optimise.min_tension_n`.
#[test]
fn solve_feedback_tension_floor_infeasible_and_invalid() {
    let config = |extra: &str| {
        format!(
            r#"{{"system": {{"thrust_n": 100}},
            "optimise": {{"model": "viscoelastic", "thrust_n": 100, {extra}
              "scenarios": [{{"name": "a", "tug_position_m": 20}}],
              "feedback": {{"search": {{"max_generations": 2, "restarts": 0}}}},
              "law": {{"family": "tension_feedback",
                "reference": {{"family": "odd_cosine", "coefficients": [1.0]}},
                "gains": {{"k_t": 0.001, "k_l": 0.1}},
                "winch": {{"max_speed_mps": 1, "max_accel_mps2": 0.5, "time_constant_s": 0.2}},
                "sensors": {{"sample_rate_hz": 10, "delay_samples": 1}}}}}}}}"#
        )
    };
    let o = run(
        &["solve", "-"],
        &config(r#""settle_time_s": 30, "min_tension_n": 1000,"#),
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["status"], "infeasible", "{v}");
    assert!(v["law"].is_null(), "{v}");
    let failure = v["first_failure"].as_str().unwrap();
    assert!(failure.ends_with("(min_tension)"), "{failure}");
    assert!(failure.contains("below the least 1000 N"), "{failure}");

    let o = run(&["solve", "-"], &config(r#""min_tension_n": 10,"#));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("optimise.min_tension_n: needs settle_time_s"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
}

/// `pareto`: peak tension falls as the thrust (work) rises, every point stays above its
/// physical bound, and the plot is written.
#[test]
fn pareto_front_is_monotone_with_a_plot() {
    let scratch = tmpdir("pareto");
    let d = scratch.path();
    let svg = d.join("front.svg");
    let o = run(
        &["pareto", "--points", "6", "--plot", svg.to_str().unwrap()],
        "",
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 6);
    for w in pts.windows(2) {
        assert!(f64_at(&w[1], "thrust_n") > f64_at(&w[0], "thrust_n"));
        // Peak non-increasing in thrust, to the exchange tolerance (1e-6 N).
        assert!(f64_at(&w[1], "peak_tension_n") <= f64_at(&w[0], "peak_tension_n") + 1e-6);
    }
    for p in pts {
        assert!(f64_at(p, "peak_tension_n") >= f64_at(p, "lower_bound_peak_tension_n"));
    }
    assert!(std::fs::read_to_string(&svg).unwrap().contains("Pareto"));
    let o = run(&["pareto", "--points", "1"], "");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

const MIN_THRUST: &str = r#"{"optimise": {"model": "viscoelastic", "objective": "min_thrust",
    "law": {"family": "odd_cosine", "coefficients": [1.0]},
    "tension": ["paper", "no_compression"], "thrust_n": {"min": 0, "max": 500},
    "docking_radius_m": 0.05}}"#;

/// `solve` with `objective: min_thrust` gives the least thrust at which law (8) docks every one
/// of the paper's cases under both tension forms; `verify` then passes at that thrust and fails
/// (exit 1, naming scenario d and the collision) at the paper's 150 N.
#[test]
fn min_thrust_threshold_verifies_and_150_n_fails_without_compression() {
    let scratch = tmpdir("min-thrust");
    let d = scratch.path();
    let (out, svg) = (d.join("t.json"), d.join("t.svg"));
    let o = run(
        &[
            "solve",
            "-",
            "--out",
            out.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        MIN_THRUST,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "optimal");
    let (f, below) = (f64_at(&v, "thrust_n"), f64_at(&v, "failing_below_n"));
    // Bisection to 0.5 N: the threshold is bracketed that tightly, above the paper's 150 N.
    assert!(f - below <= 0.5 + 1e-12 && f > below, "{below} .. {f}");
    assert!(f > 150.0 && f < 170.0, "{f}");
    let runs = v["scenarios"].as_array().unwrap();
    assert_eq!(runs.len(), 8, "4 cases x 2 forms");
    assert!(runs.iter().all(|r| r["ok"] == true));
    // An optimal threshold's message says first that it passes, then what fails just below.
    let m = v["message"].as_str().unwrap();
    let pass = format!(
        "every scenario × form passes at {} N, the least thrust found",
        tether_api::number(f)
    );
    assert!(m.starts_with(&pass), "{m}");
    assert!(
        m.contains(&format!(
            "just below, at {} N, scenario",
            tether_api::number(below)
        )),
        "{m}"
    );
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("scenario d"));

    let o = run(&["verify", out.to_str().unwrap()], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let mut cfg: serde_json::Value = serde_json::from_str(MIN_THRUST).unwrap();
    cfg["system"] = serde_json::json!({"thrust_n": 150});
    let o = run(&["verify", "-"], &cfg.to_string());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("scenario d under no_compression") && e.contains("collides"),
        "{e}"
    );
    assert_eq!(json(&o)["first_violation"]["requirement"], "no_collision");
}

/// Invalid scenario input exits 2 naming the field, before anything runs.
#[test]
fn invalid_scenarios_exit_2_naming_the_field() {
    for (patch, msg) in [
        (
            r#"{"scenarios": [{"name": "x", "tug_position_m": -1}]}"#,
            "optimise.scenarios[0].tug_position_m",
        ),
        (
            r#"{"scenarios": [{"name": "x", "tug_position_m": 20, "spin": 1}]}"#,
            "optimise.scenarios[0].spin: unknown field",
        ),
        (
            r#"{"tension": "rope"}"#,
            "optimise.tension: unknown variant `rope`",
        ),
        (r#"{"docking_radius_m": -0.1}"#, "optimise.docking_radius_m"),
    ] {
        let mut cfg: serde_json::Value = serde_json::from_str(MIN_THRUST).unwrap();
        let p: serde_json::Value = serde_json::from_str(patch).unwrap();
        for (k, v) in p.as_object().unwrap() {
            cfg["optimise"][k] = v.clone();
        }
        for cmd in ["solve", "verify"] {
            let o = run(&[cmd, "-"], &cfg.to_string());
            assert_eq!(o.status.code(), Some(2), "{cmd} {patch}: {}", stderr(&o));
            assert!(stderr(&o).contains(msg), "{cmd} {patch}: {}", stderr(&o));
            assert!(o.stdout.is_empty());
        }
    }
}

/// Output and input guards: a second output that cannot be written leaves the first unwritten;
/// an output step that would exhaust memory, an absurd `--points`, and a hand-edited result
/// whose two thrusts disagree are invalid input (exit 2) rather than a crash or a wrong check.
#[test]
fn output_and_input_guards() {
    let scratch = tmpdir("guards");
    let d = scratch.path();
    let out = d.join("s.json");
    let o = run(
        &[
            "solve",
            "--out",
            out.to_str().unwrap(),
            "--plot",
            "/nonexistent-dir/x.svg",
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.exists(), "no --out file when --plot fails");
    assert!(
        std::fs::read_dir(d).unwrap().next().is_none(),
        "no temp files left"
    );

    let o = run(
        &["simulate", "-"],
        r#"{"simulation": {"model": "viscoelastic", "output_step_s": 1e-9}}"#,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("simulation.output_step_s"));

    let o = run(&["pareto", "--points", "99999999999"], "");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--points"));

    let o = run(&["solve", "--out", out.to_str().unwrap()], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    v["thrust_n"] = serde_json::json!(1.0);
    let o = run(&["verify", "-"], &v.to_string());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("thrust_n: 1 disagrees with system.thrust_n"));
}

#[test]
fn a_solve_result_is_a_simulate_input_and_schema_prints_the_json_schema() {
    let scratch = tmpdir("result-as-input");
    let dir = scratch.path();
    let law = dir.join("law.json");
    let o = run(&["solve", "--out", law.to_str().unwrap()], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&["simulate", law.to_str().unwrap()], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    let cmp = &v["rigid_certificate"];
    assert!(
        f64_at(cmp, "elastic_peak_tension_n") > f64_at(cmp, "certified_peak_tension_n"),
        "{cmp}"
    );
    let o = run(&["schema"], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = json(&o);
    assert!(s["$schema"].as_str().unwrap().contains("json-schema.org"));
    assert!(s["properties"]["optimise"].is_object());
}

#[test]
fn verify_several_files_and_the_report_formats() {
    let scratch = tmpdir("verify-formats");
    let dir = scratch.path();
    let good = dir.join("good.json");
    let bad = dir.join("bad.json");
    std::fs::write(
        &good,
        r#"{"law": {"family": "odd_cosine", "coefficients": [1.0]}}"#,
    )
    .unwrap();
    std::fs::write(
        &bad,
        r#"{"law": {"family": "odd_cosine", "coefficients": [0.6, 0.4]}}"#,
    )
    .unwrap();
    let files = [good.to_str().unwrap(), bad.to_str().unwrap()];
    let o = run(&["verify", files[0], files[1], "--format", "github"], "");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        out.contains("::notice file=") && out.contains("::error file="),
        "{out}"
    );
    let o = run(&["verify", files[0], "--format", "text"], "");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains(": ok"));
    let o = run(&["verify", files[0], files[1]], "");
    assert_eq!(json(&o).as_array().unwrap().len(), 2);
}
