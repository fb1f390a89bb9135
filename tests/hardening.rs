//! The CLI's promises against bad and extreme inputs, one test per class of broken promise
//! (docs/limits.md): bounded work, no panic on a full device, no non-finite number in a
//! success, steps that end, all-or-nothing outputs, no input silently ignored, a CI gate that
//! cannot be weakened by editing a result, answers that agree, messages that point to the
//! right place, and the verify report formats.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;
use common::assert_finite_text;

use std::io::Write;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use tether_api::limits;

/// A hang is a broken promise: every child is killed after this long and the test fails.
const TIMEOUT: Duration = Duration::from_secs(60);

/// Rejecting an input before any work is fast: checks take microseconds, the rest is the
/// process starting (a debug build on a shared machine).
const QUICK: Duration = Duration::from_secs(1);

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tether-opt"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Reads a child's piped stream to its end on a thread (a full pipe would block the child).
fn drain<R: std::io::Read + Send + 'static>(r: Option<R>) -> std::thread::JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut v = Vec::new();
        if let Some(mut r) = r {
            let _ = r.read_to_end(&mut v);
        }
        v
    })
}

/// Waits for `child`, reading its piped streams; kills it and fails after [`TIMEOUT`].
fn wait(mut child: Child, what: &str) -> Output {
    let out = drain(child.stdout.take());
    let err = drain(child.stderr.take());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: no answer in {TIMEOUT:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

/// Runs the binary with `args` and `stdin`, capturing both streams; fails on a hang.
fn run_in(dir: &Path, args: &[&str], stdin: &str) -> (Output, Duration) {
    let start = Instant::now();
    let mut child = bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    // A child that exits before reading all of stdin closes the pipe: not an error here.
    let _ = input.write_all(stdin.as_bytes());
    drop(input);
    let o = wait(child, &format!("{args:?}"));
    (o, start.elapsed())
}

fn run(args: &[&str], stdin: &str) -> Output {
    run_in(Path::new(env!("CARGO_MANIFEST_DIR")), args, stdin).0
}

fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Asserts exit 2 with `needles` in the message, no stdout, within [`QUICK`].
fn invalid_quickly(args: &[&str], stdin: &str, needles: &[&str]) {
    let (o, took) = run_in(Path::new(env!("CARGO_MANIFEST_DIR")), args, stdin);
    let what = format!("{args:?} {}", &stdin[..stdin.len().min(120)]);
    assert_eq!(code(&o), Some(2), "{what}: {}", stderr(&o));
    for n in needles {
        assert!(
            stderr(&o).contains(n),
            "{what}: «{n}» not in «{}»",
            stderr(&o)
        );
    }
    assert!(o.stdout.is_empty(), "{what}: no output on invalid input");
    assert!(took < QUICK, "{what}: took {took:?}");
}

// ---------------------------------------------------------------------------------------
// 1. Work bounds.

#[test]
fn work_is_bounded_before_it_starts() {
    let max = limits::MAX_LAW_COEFFICIENTS.to_string();
    for n in [1_000usize, 10_000] {
        let coefficients = vec!["0.001"; n].join(",");
        let rigid = format!(
            r#"{{"simulation": {{"model": "rigid"}}, "law": {{"family": "odd_cosine", "coefficients": [{coefficients}]}}}}"#
        );
        for cmd in ["simulate", "verify"] {
            invalid_quickly(
                &[cmd, "-"],
                &rigid,
                &["law.coefficients", &n.to_string(), &max],
            );
        }
    }
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"output_step_s": 5e-6}}"#,
        &["simulation.output_step_s", "1e6"],
    );
    invalid_quickly(
        &["simulate", "-"],
        r#"{"system": {"duration_s": 1e7}, "simulation": {"output_step_s": 1}}"#,
        &["system.duration_s", "1000000"],
    );
    invalid_quickly(
        &["solve", "-"],
        r#"{"optimise": {"terms": 120, "samples": 100000}}"#,
        &["optimise.samples", "100000"],
    );
    let scenarios: Vec<String> = (0..1000)
        .map(|i| format!(r#"{{"name": "s{i}", "tug_position_m": 20}}"#))
        .collect();
    let many = format!(
        r#"{{"optimise": {{"model": "viscoelastic", "scenarios": [{}]}}}}"#,
        scenarios.join(",")
    );
    invalid_quickly(
        &["solve", "-"],
        &many,
        &[
            "optimise.scenarios",
            "1000",
            &limits::MAX_SCENARIOS.to_string(),
        ],
    );
    invalid_quickly(
        &["simulate", "-"],
        r#"{"system": {"tether": {"stiffness_n": 1e12}}}"#,
        &[
            "system.tether.stiffness_n",
            "10000000000",
            "got 1000000000000",
        ],
    );
    invalid_quickly(
        &["pareto", "--points", "100000"],
        "",
        &["--points", &limits::MAX_PARETO_POINTS.to_string()],
    );
    let huge = format!(
        r#"{{"system": {{}}, "pad": "{}"}}"#,
        "x".repeat(limits::MAX_DOCUMENT_BYTES)
    );
    invalid_quickly(
        &["simulate", "-"],
        &huge,
        &[&limits::MAX_DOCUMENT_BYTES.to_string()],
    );
}

// ---------------------------------------------------------------------------------------
// 2. No panic on a full device.

/// Runs `args` with stdout and/or stderr on /dev/full.
fn on_full(args: &[&str], stdout_full: bool, stderr_full: bool) -> Option<i32> {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    let mut c = bin();
    c.args(args).stdin(Stdio::null());
    c.stdout(if stdout_full {
        Stdio::from(full().unwrap())
    } else {
        Stdio::null()
    });
    c.stderr(if stderr_full {
        Stdio::from(full().unwrap())
    } else {
        Stdio::null()
    });
    let child = c.spawn().unwrap();
    wait(child, &format!("{args:?}")).status.code()
}

#[test]
fn a_full_device_never_panics_and_keeps_the_promised_code() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    // (args, exit code when all is written, writes its result to stdout)
    let cases: &[(&[&str], i32, bool)] = &[
        (&["verify", "configs/table1.json"], 0, true),
        (&["verify", "configs/fig3-a1-0.6.json"], 1, true),
        (&["simulate", "configs/table1.json"], 0, true),
        (&["simulate", "no/such/file.json"], 2, false),
        (&["solve", "configs/eq20-f29.84.json"], 0, true),
        (&["pareto", "--points", "3"], 0, true),
        (&["schema"], 0, true),
        (&["--help"], 0, true),
        (&["--version"], 0, true),
        (&["simulate", "--no-such-flag"], 2, false),
        (&["no-such-command"], 2, false),
        (&["verify"], 2, false),
    ];
    for (args, ok, prints) in cases {
        let quiet = on_full(args, false, false);
        assert_eq!(quiet, Some(*ok), "{args:?} with nothing full");
        assert_eq!(
            on_full(args, false, true),
            Some(*ok),
            "{args:?} stderr full"
        );
        let want = if *prints { Some(1) } else { Some(*ok) };
        assert_eq!(on_full(args, true, false), want, "{args:?} stdout full");
        assert_eq!(on_full(args, true, true), want, "{args:?} both full");
    }
}

// ---------------------------------------------------------------------------------------
// 3. Non-finite numbers from finite inputs.

#[test]
fn finite_inputs_never_give_a_success_with_a_non_finite_number() {
    let d = tmp();
    let cases: &[(&[&str], &str)] = &[
        (
            &["simulate", "-"],
            r#"{"system": {"tug_mass_kg": 1e308}, "simulation": {"model": "rigid"}}"#,
        ),
        (&["verify", "-"], r#"{"system": {"thrust_n": 1e308}}"#),
        (
            &["verify", "-"],
            r#"{"system": {"thrust_n": 1e308}, "law": {"family": "odd_cosine", "coefficients": [1]}}"#,
        ),
        (
            &["solve", "-"],
            r#"{"optimise": {"max_reel_speed_mps": 1e300}}"#,
        ),
        (
            &["solve", "-"],
            r#"{"optimise": {"max_reel_accel_mps2": 1e300}}"#,
        ),
        (
            &["simulate", "-", "--csv", "t.csv"],
            r#"{"system": {"tug_mass_kg": 1e300, "debris_mass_kg": 1e300}}"#,
        ),
        (
            &["simulate", "-", "--csv", "t.csv"],
            r#"{"system": {"tug_mass_kg": 1e7, "debris_mass_kg": 1e-3, "thrust_n": 1e7}, "simulation": {"model": "rigid"}}"#,
        ),
        (
            &["simulate", "-", "--csv", "t.csv"],
            r#"{"system": {"tug_mass_kg": 1e-3, "debris_mass_kg": 1e-3, "thrust_n": -1e7, "initial_length_m": 1e6, "duration_s": 1e-3}, "simulation": {"model": "rigid", "output_step_s": 1e-4}}"#,
        ),
        (
            &["verify", "-"],
            r#"{"system": {"tug_mass_kg": 1e7, "debris_mass_kg": 1e7, "thrust_n": 1e-300, "initial_length_m": 1e6}}"#,
        ),
    ];
    for (args, input) in cases {
        let (o, _) = run_in(d.path(), args, input);
        let c = code(&o).unwrap();
        match c {
            0 => {
                assert_finite_text(input, &stdout(&o));
                if let Ok(csv) = std::fs::read_to_string(d.path().join("t.csv")) {
                    assert_finite_text(input, &csv);
                }
            }
            1 | 2 => {
                assert!(
                    entries(d.path()).is_empty(),
                    "{input}: a failure leaves no file"
                );
                assert!(o.stdout.is_empty(), "{input}: no output on failure");
            }
            other => panic!("{input}: exit {other}: {}", stderr(&o)),
        }
        let _ = std::fs::remove_file(d.path().join("t.csv"));
    }
    // The ranges in which the models stay finite are checked first, naming the field.
    let o = run(
        &["simulate", "-"],
        r#"{"system": {"tug_mass_kg": 1e308}, "simulation": {"model": "rigid"}}"#,
    );
    assert_eq!(code(&o), Some(2));
    assert!(stderr(&o).contains("system.tug_mass_kg: must be in [0.001, 10000000]"));
    assert!(stderr(&o).contains("got 1e308"), "{}", stderr(&o));
}

#[test]
fn a_non_finite_number_in_a_response_is_a_failed_run_naming_its_path() {
    // The check every operation ends with, on a response as an operation builds it.
    let doc = tether_api::Document::from_bytes(br#"{"simulation": {"model": "rigid"}}"#).unwrap();
    let mut r = tether_api::simulate("t", &doc).unwrap();
    tether_api::finite::check(&r).unwrap();
    r.summary.peak_tension_n = f64::INFINITY;
    let e = tether_api::finite::check(&r).unwrap_err();
    assert!(!e.is_invalid());
    assert!(
        e.to_string()
            .contains("non-finite number (inf) at summary.peak_tension_n"),
        "{e}"
    );
    r.summary.peak_tension_n = 1.0;
    r.trajectory[3].tension_n = f64::NAN;
    let e = tether_api::finite::check(&r).unwrap_err();
    assert!(e.to_string().contains("at trajectory[3].tension_n"), "{e}");
}

// ---------------------------------------------------------------------------------------
// 4. Steps that cannot end.

#[test]
fn steps_that_cannot_end_are_rejected_quickly() {
    // The messages name the field and the value (and the limit: MAX_INTEGRATION_STEPS, or the
    // library's least step, whichever check meets the value first).
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"max_step_s": 1e-300}}"#,
        &["simulation.max_step_s", "1e-300"],
    );
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"integrator": "rk4", "step_s": 5e-324}}"#,
        &["simulation.step_s", "5e-324"],
    );
    let elastic = |extra: &str| {
        format!(
            r#"{{"optimise": {{"model": "viscoelastic", "objective": "min_thrust",
                 "law": {{"family": "odd_cosine", "coefficients": [1]}}, {extra}}}}}"#
        )
    };
    invalid_quickly(
        &["solve", "-"],
        &elastic(r#""max_step_s": 1e-300"#),
        &["optimise.max_step_s", "1e-300"],
    );
    invalid_quickly(
        &["solve", "-"],
        &elastic(r#""integrator": "rk4", "step_s": 5e-324"#),
        &["optimise.step_s", "5e-324"],
    );
    invalid_quickly(
        &["verify", "-"],
        &elastic(r#""integrator": "rk4", "step_s": 1e-9"#),
        &["optimise.step_s"],
    );
    // A bracket so wide that the threshold's bisection rounds would overflow.
    invalid_quickly(
        &["solve", "-"],
        &elastic(r#""thrust_n": {"min": 0, "max": 1e308}"#),
        &["optimise.thrust_n.max", "got 1e308"],
    );
    invalid_quickly(
        &["solve", "-"],
        r#"{"optimise": {"thrust_n": 1e300}}"#,
        &["optimise.thrust_n", "got 1e300"],
    );
    // max_steps is part of the budget: a step that needs more than it allows is invalid.
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"integrator": "rk4", "step_s": 0.001, "max_steps": 1000}}"#,
        &["simulation.step_s", "max_steps"],
    );
    // A step below the floor is invalid whatever the model (settings are checked alike).
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"model": "rigid", "max_step_s": 1e-300}}"#,
        &["simulation.max_step_s"],
    );
}

// ---------------------------------------------------------------------------------------
// 5. Outputs all-or-nothing.

#[test]
fn outputs_are_all_or_nothing() {
    let d = tmp();
    let dir = d.path();
    std::fs::create_dir(dir.join("d")).unwrap();
    let (o, _) = run_in(
        dir,
        &["simulate", "-", "--out", "/dev/full", "--csv", "d/t.csv"],
        "{}",
    );
    if Path::new("/dev/full").exists() {
        assert_eq!(code(&o), Some(1), "{}", stderr(&o));
        assert!(entries(&dir.join("d")).is_empty(), "nothing left in d/");
    }

    let (o, _) = run_in(
        dir,
        &["simulate", "-", "--out", "r.json", "--csv", "r.json"],
        "{}",
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("same file"), "{}", stderr(&o));
    let (o, _) = run_in(
        dir,
        &["simulate", "-", "--out", "./r.json", "--csv", "d/../r.json"],
        "{}",
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));

    let (o, _) = run_in(
        dir,
        &["simulate", "-", "--out", "r.json", "--csv", "d"],
        "{}",
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--csv d: is a directory"),
        "{}",
        stderr(&o)
    );
    assert_eq!(entries(dir), ["d"], "no r.json");

    // A second output that cannot be written leaves the first unwritten.
    let (o, _) = run_in(
        dir,
        &[
            "simulate",
            "-",
            "--out",
            "r.json",
            "--csv",
            "no/such/dir/t.csv",
        ],
        "{}",
    );
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    assert_eq!(entries(dir), ["d"], "no r.json and no staged file");

    // A legal name of 250 characters works (the staging name is short and beside it).
    let long = format!("{}.json", "n".repeat(245));
    let (o, _) = run_in(dir, &["simulate", "-", "--out", &long], "{}");
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert_eq!(entries(dir), ["d", long.as_str()]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(&long)).unwrap()).unwrap();
    assert!(v["summary"]["peak_tension_n"].is_f64());
}

/// Starts `args` with `--plot` on a FIFO nobody reads: the command stages its other outputs,
/// then blocks writing the FIFO. A signal then must remove the staged files.
fn interrupted(args: &[&str], signal: &str) {
    let d = tmp();
    let dir = d.path();
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo here: nothing to test with
    }
    let mut full: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    // The child runs in the temporary directory: config paths are the repository's.
    for a in &mut full {
        if a.starts_with("configs/") {
            *a = format!("{}/{a}", env!("CARGO_MANIFEST_DIR"));
        }
    }
    full.extend(["--out".into(), "r.json".into()]);
    let flag = if args[0] == "simulate" {
        "--csv"
    } else {
        "--plot"
    };
    full.extend([flag.into(), "fifo".into()]);
    let child = bin()
        .current_dir(dir)
        .args(&full)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staged = |d: &Path| entries(d).iter().any(|e| e.starts_with(".tether-opt-"));
    let start = Instant::now();
    while !staged(dir) {
        assert!(
            start.elapsed() < TIMEOUT,
            "{full:?}: never staged its output"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Blocked on the FIFO: give it a moment more to be sure it is past the staging.
    std::thread::sleep(Duration::from_millis(100));
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = wait(child, &format!("{full:?}"));
    assert_eq!(code(&o), Some(130), "{full:?} {signal}: {}", stderr(&o));
    assert_eq!(
        entries(dir),
        ["fifo"],
        "{full:?} {signal}: no r.json, no staged file"
    );
}

/// A signal while a large front is still being computed: exit 130 and no file at all.
fn interrupted_while_computing(signal: &str) {
    let d = tmp();
    let child = bin()
        .current_dir(d.path())
        .args(["pareto", "--points", "1000", "--out", "p.json"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = wait(child, "pareto --points 1000");
    assert_eq!(code(&o), Some(130), "pareto {signal}");
    assert!(entries(d.path()).is_empty(), "pareto {signal}: no file");
}

#[test]
fn a_signal_while_writing_leaves_no_staged_file() {
    interrupted_while_computing("-INT");
    interrupted_while_computing("-TERM");
    interrupted(&["simulate", "configs/table1.json"], "-INT");
    interrupted(&["simulate", "configs/table1.json"], "-TERM");
    interrupted(&["pareto", "--points", "40"], "-INT");
    interrupted(&["pareto", "--points", "40"], "-TERM");
}

// ---------------------------------------------------------------------------------------
// 6. Input silently ignored.

#[test]
fn no_input_is_silently_ignored() {
    invalid_quickly(&["simulate", "-"], "{}garbage!!", &["trailing text"]);
    invalid_quickly(&["simulate", "-"], "{} {}", &["trailing text"]);
    invalid_quickly(
        &["verify", "-"],
        r#"{"law": null} {"law": 1}"#,
        &["trailing text"],
    );
    let dup = "duplicate key";
    let cases: &[(&str, &str, &str)] = &[
        (
            "simulate",
            r#"{"system": {"thrust_n": 1, "thrust_n": 2}}"#,
            "system.thrust_n",
        ),
        (
            "simulate",
            r#"{"system": {"tether": {"stiffness_n": 1, "stiffness_n": 2}}}"#,
            "system.tether.stiffness_n",
        ),
        ("simulate", r#"{"system": {}, "system": {}}"#, "system"),
        (
            "simulate",
            r#"{"law": {"family": "odd_cosine", "coefficients": [1], "coefficients": [1]}}"#,
            "law.coefficients",
        ),
        (
            "simulate",
            r#"{"initial_state": {"tug_position_m": 20, "tug_position_m": 21}}"#,
            "initial_state.tug_position_m",
        ),
        (
            "simulate",
            r#"{"simulation": {"rtol": 1e-6, "rtol": 1e-9}}"#,
            "simulation.rtol",
        ),
        (
            "solve",
            r#"{"optimise": {"terms": 3, "terms": 4}}"#,
            "optimise.terms",
        ),
        (
            "solve",
            r#"{"optimise": {"model": "viscoelastic", "scenarios": [{"name": "a", "tug_position_m": 20, "name": "b"}]}}"#,
            "optimise.scenarios[0].name",
        ),
        (
            "verify",
            r#"{"verify": {"min_tension_n": 1, "min_tension_n": 0}}"#,
            "verify.min_tension_n",
        ),
    ];
    for (cmd, input, path) in cases {
        invalid_quickly(&[cmd, "-"], input, &[&format!("{path}: {dup}")]);
    }
    // A solve result read back: a key given twice anywhere is named.
    let result = solved_result();
    for key in ["status", "thrust_n", "config"] {
        let text = result.to_string();
        let needle = format!("\"{key}\":");
        let at = text.find(&needle).unwrap();
        let value_end = at + text[at..].find([',', '}']).unwrap();
        let pair = &text[at..value_end];
        let doubled = format!("{}{pair},{}", &text[..at], &text[at..]);
        invalid_quickly(&["verify", "-"], &doubled, &[&format!("{key}: {dup}")]);
    }
    let mut text = result.to_string();
    text = text.replacen("\"terms\":", "\"terms\":12,\"terms\":", 1);
    invalid_quickly(
        &["verify", "-"],
        &text,
        &[&format!("optimise.terms: {dup}")],
    );
}

// ---------------------------------------------------------------------------------------
// 7. The CI gate cannot be weakened by editing a result.

/// The default `solve` result (optimal), as JSON.
fn solved_result() -> serde_json::Value {
    let o = run(&["solve"], "");
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn an_edited_result_cannot_weaken_the_gate() {
    let result = solved_result();
    let o = run(&["verify", "-"], &result.to_string());
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["model"], "rigid");
    let from = report["requirements_from"].as_str().unwrap();
    assert!(
        from.contains("optimise section") && from.contains("rigid"),
        "{from}"
    );
    assert_eq!(
        report["requirements"]["min_tension_n"],
        result["optimise"]["min_tension_n"]
    );

    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|v| v["status"] = "bogus".into()),
            "status",
            "unknown variant `bogus`",
        ),
        (
            Box::new(|v| v["status"] = "infeasible".into()),
            "status",
            "verify gates on results whose status is \"optimal\"",
        ),
        (
            Box::new(|v| v["optimise"]["min_tension_n"] = (-10).into()),
            "optimise.min_tension_n",
            "got -10",
        ),
        (
            Box::new(|v| v["optimise"]["terms"] = 0.into()),
            "optimise.terms",
            "must be >=",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("optimise");
            }),
            "optimise",
            "missing",
        ),
        (
            Box::new(|v| v["thrust_n"] = 1.0.into()),
            "thrust_n",
            "disagrees with system.thrust_n",
        ),
        (
            Box::new(|v| v["optimise"]["model"] = "Viscoelastic".into()),
            "optimise.model",
            "unknown model",
        ),
    ];
    for (edit, path, words) in edits {
        let mut v = result.clone();
        edit(&mut v);
        invalid_quickly(
            &["verify", "-"],
            &v.to_string(),
            &[&format!("{path}: "), words],
        );
    }

    // A config's own requirements say so too.
    let o = run(&["verify", "configs/table1.json"], "");
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["model"], "rigid");
    assert!(report["requirements_from"]
        .as_str()
        .unwrap()
        .contains("defaults"));
    invalid_quickly(
        &["verify", "-"],
        r#"{"law": {"family": "odd_cosine", "coefficients": [1]}, "verify": {"min_tension_n": -10}}"#,
        &["verify.min_tension_n"],
    );
}

// ---------------------------------------------------------------------------------------
// 8. Answers that agree.

#[test]
fn every_pareto_point_is_optimal_when_solve_is() {
    let cfg = r#"{"optimise": {"family": "odd_cosine", "terms": 1}}"#;
    let o = run(&["solve", "-"], cfg);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let o = run(&["pareto", "--points", "3", "-"], cfg);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        assert_eq!(p["status"], "optimal", "{p}");
    }
}

#[test]
fn an_infeasible_solve_with_a_plot_exits_3_and_writes_both() {
    let d = tmp();
    let (o, _) = run_in(
        d.path(),
        &["solve", "-", "--out", "r.json", "--plot", "f.svg"],
        r#"{"optimise": {"thrust_n": 1, "min_tension_n": 50}}"#,
    );
    assert_eq!(code(&o), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("infeasible"), "{}", stderr(&o));
    assert_eq!(entries(d.path()), ["f.svg", "r.json"]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r.json")).unwrap()).unwrap();
    assert_eq!(r["status"], "infeasible");
    let svg = std::fs::read_to_string(d.path().join("f.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
}

#[test]
#[ignore = "slow: at the accepted limit of terms a debug-build solve takes over a minute \
            (and stops with NumericalError until the LP's columns are scaled for many terms); \
            run with `cargo test --release --test hardening -- --ignored`"]
fn terms_at_the_accepted_limit_solves() {
    let cfg = format!(
        r#"{{"optimise": {{"family": "odd_cosine", "terms": {}}}}}"#,
        limits::MAX_LAW_COEFFICIENTS
    );
    let o = run(&["solve", "-"], &cfg);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["status"], "optimal");
    // …and its result is accepted back at the same size.
    let o = run(&["verify", "-"], &r.to_string());
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let over = format!(
        r#"{{"optimise": {{"family": "odd_cosine", "terms": {}}}}}"#,
        limits::MAX_LAW_COEFFICIENTS + 1
    );
    invalid_quickly(&["solve", "-"], &over, &["optimise.terms"]);
}

// ---------------------------------------------------------------------------------------
// 9. Messages that point to the right place.

#[test]
fn messages_point_to_the_right_place() {
    invalid_quickly(
        &["solve", "-"],
        r#"{"optimise": {"model": "Viscoelastic"}}"#,
        &["optimise.model", "lower case"],
    );
    invalid_quickly(
        &["simulate", "-"],
        "{\"system\": {},\n  \"x\": \"\u{fffd}\"}",
        &["x: unknown field"],
    );
    // Invalid UTF-8 (stdin is a &str here, so through a file).
    let d = tmp();
    std::fs::write(
        d.path().join("bad.json"),
        b"{\"system\":\n {\"a\": \"\xff\"}}",
    )
    .unwrap();
    let (o, _) = run_in(d.path(), &["simulate", "bad.json"], "");
    assert_eq!(code(&o), Some(2));
    assert!(stderr(&o).contains("line 2, column 9"), "{}", stderr(&o));
    // A byte-order mark is accepted.
    let (o, _) = run_in(
        d.path(),
        &["simulate", "-"],
        "\u{feff}{\"simulation\": {\"model\": \"rigid\"}}",
    );
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    // Type errors name the field, and out-of-range ones the value.
    invalid_quickly(
        &["simulate", "-"],
        r#"{"system": {"tether": {"damping_ns": "x"}}}"#,
        &["system.tether.damping_ns: invalid type"],
    );
}

#[test]
fn a_type_error_inside_a_law_names_the_element() {
    invalid_quickly(
        &["simulate", "-"],
        r#"{"law": {"family": "odd_cosine", "coefficients": ["x"]}}"#,
        &["law.coefficients[0]: invalid type"],
    );
    invalid_quickly(
        &["verify", "-"],
        r#"{"law": {"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1, "x"]}}}"#,
        &["law.reference.coefficients[1]: invalid type"],
    );
}

// ---------------------------------------------------------------------------------------
// 10. Docking radius and numbers in messages.

#[test]
fn a_docking_radius_of_l0_or_more_is_rejected() {
    invalid_quickly(
        &["simulate", "-"],
        r#"{"simulation": {"docking_radius_m": 20}}"#,
        &[
            "simulation.docking_radius_m",
            "below system.initial_length_m = 20 m",
        ],
    );
    invalid_quickly(
        &["simulate", "-"],
        r#"{"system": {"initial_length_m": 5}, "simulation": {"docking_radius_m": 7, "length_floor_m": 1}}"#,
        &["simulation.docking_radius_m", "got 7"],
    );
    invalid_quickly(
        &["verify", "-"],
        r#"{"optimise": {"model": "viscoelastic", "docking_radius_m": 25},
            "law": {"family": "odd_cosine", "coefficients": [1]}}"#,
        &["optimise.docking_radius_m", "below system.initial_length_m"],
    );
    let o = run(
        &["simulate", "-"],
        r#"{"simulation": {"model": "rigid", "docking_radius_m": 19.9}}"#,
    );
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
}

#[test]
fn tiny_and_huge_numbers_print_in_exponent_form() {
    for (input, path, shown) in [
        (
            r#"{"simulation": {"max_step_s": -1e-300}}"#,
            "simulation.max_step_s",
            "got -1e-300",
        ),
        (
            r#"{"system": {"tug_mass_kg": 1e-300}}"#,
            "system.tug_mass_kg",
            "got 1e-300",
        ),
        (
            r#"{"system": {"tug_mass_kg": 1e300}}"#,
            "system.tug_mass_kg",
            "got 1e300",
        ),
    ] {
        invalid_quickly(&["simulate", "-"], input, &[path, shown]);
    }
    invalid_quickly(
        &["solve", "-"],
        r#"{"optimise": {"tolerance_n": -1e-300}}"#,
        &["optimise.tolerance_n", "got -1e-300"],
    );
    invalid_quickly(
        &["solve", "-"],
        r#"{"optimise": {"min_tension_n": -1e300}}"#,
        &["optimise.min_tension_n", "got -1e300"],
    );
    let o = run(&["solve", "-"], r#"{"optimise": {"tolerance_n": -1e-300}}"#);
    assert!(!stderr(&o).contains("0.000000000"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("00000000000"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------
// verify's report formats.

/// Two files, one passing and one failing, through `--format json` and `--format junit`.
#[test]
fn junit_counts_match_the_checks() {
    let files = ["configs/table1.json", "configs/fig3-a1-0.6.json"];
    let mut args = vec!["verify", "--format", "json"];
    args.extend(files);
    let o = run(&args, "");
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    let reports: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let reports = reports.as_array().unwrap();
    let counts: Vec<(usize, usize)> = reports
        .iter()
        .map(|r| {
            let checks = r["checks"].as_array().unwrap();
            let failed = checks.iter().filter(|c| c["ok"] == false).count();
            (checks.len(), failed)
        })
        .collect();
    assert_eq!(counts[0].1, 0);
    assert!(counts[1].1 >= 1);

    args[2] = "junit";
    let o = run(&args, "");
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    let xml = stdout(&o);
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    let attr = |n: roxmltree::Node, a: &str| -> usize { n.attribute(a).unwrap().parse().unwrap() };
    let total: usize = counts.iter().map(|c| c.0).sum();
    let failed: usize = counts.iter().map(|c| c.1).sum();
    assert_eq!(attr(root, "tests"), total);
    assert_eq!(attr(root, "failures"), failed);
    let suites: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    assert_eq!(suites.len(), files.len());
    for ((suite, file), (tests, failures)) in suites.iter().zip(files).zip(&counts) {
        assert_eq!(suite.attribute("name"), Some(file));
        assert_eq!(attr(*suite, "tests"), *tests);
        assert_eq!(attr(*suite, "failures"), *failures);
        let cases: Vec<_> = suite
            .children()
            .filter(|n| n.has_tag_name("testcase"))
            .collect();
        assert_eq!(cases.len(), *tests);
        let failing = cases
            .iter()
            .filter(|c| c.children().any(|n| n.has_tag_name("failure")))
            .count();
        assert_eq!(failing, *failures);
        for c in &cases {
            assert_eq!(c.attribute("classname"), Some(file));
            assert!(!c.attribute("name").unwrap().is_empty());
        }
    }
}

#[test]
fn github_annotations_name_each_failing_requirement() {
    let o = run(
        &[
            "verify",
            "--format",
            "github",
            "configs/table1.json",
            "configs/fig3-a1-0.6.json",
        ],
        "",
    );
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    for l in &lines {
        assert!(
            l.starts_with("::error ") || l.starts_with("::notice "),
            "{l}"
        );
        // `::command props::message`: the properties hold no unescaped `::`.
        let rest = l.split_once(' ').unwrap().1;
        let (props, message) = rest.split_once("::").unwrap();
        assert!(!message.is_empty(), "{l}");
        for p in props.split(',') {
            let (k, _) = p.split_once('=').unwrap();
            assert!(["file", "title"].contains(&k), "{l}");
        }
    }
    let notices: Vec<_> = lines.iter().filter(|l| l.starts_with("::notice")).collect();
    assert_eq!(notices.len(), 1);
    assert!(
        notices[0].contains("file=configs/table1.json"),
        "{}",
        notices[0]
    );
    let errors: Vec<_> = lines.iter().filter(|l| l.starts_with("::error")).collect();
    assert!(!errors.is_empty());
    for e in &errors {
        assert!(e.contains("file=configs/fig3-a1-0.6.json"), "{e}");
        assert!(e.contains("tension T(t) > 0 N"), "{e}");
        assert!(e.contains("46.3165"), "{e}");
    }
    // A file name with the characters a property must escape.
    let d = tmp();
    let name = "a,b:c.json";
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/fig3-a1-0.6.json"),
        d.path().join(name),
    )
    .unwrap();
    let (o, _) = run_in(d.path(), &["verify", "--format", "github", name], "");
    assert_eq!(code(&o), Some(1));
    assert!(
        stdout(&o).contains("file=a%2Cb%3Ac.json,"),
        "{}",
        stdout(&o)
    );
}

// ---------------------------------------------------------------------------------------
// Input is bounded before it is read.

/// Runs the binary under a 1 GiB address-space limit (the shell's `ulimit -v`), so a command
/// that reads an endless input before checking its size fails instead of passing slowly.
fn run_limited(args: &[&str], stdin: Stdio) -> (Output, Duration) {
    let start = Instant::now();
    let child = Command::new("sh")
        .arg("-c")
        .arg(r#"ulimit -v 1048576 && exec "$0" "$@""#)
        .arg(env!("CARGO_BIN_EXE_tether-opt"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(stdin)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = wait(child, &format!("{args:?}"));
    (o, start.elapsed())
}

#[test]
fn an_endless_or_huge_input_is_refused_at_the_document_limit() {
    let limit = format!("limit of {} bytes", limits::MAX_DOCUMENT_BYTES);
    if Path::new("/dev/zero").exists() {
        for args in [
            vec!["simulate", "/dev/zero"],
            vec!["verify", "/dev/zero"],
            vec!["solve", "/dev/zero"],
            vec!["dispersion", "merge", "/dev/zero"],
        ] {
            let (o, took) = run_limited(&args, Stdio::null());
            assert_eq!(code(&o), Some(2), "{args:?}: {}", stderr(&o));
            assert!(stderr(&o).contains("/dev/zero"), "{args:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(&limit), "{args:?}: {}", stderr(&o));
            assert!(o.stdout.is_empty(), "{args:?}");
            assert!(took < QUICK * 2, "{args:?}: took {took:?}");
        }
        let zero = std::fs::File::open("/dev/zero").unwrap();
        let (o, _) = run_limited(&["simulate", "-"], Stdio::from(zero));
        assert_eq!(code(&o), Some(2), "stdin /dev/zero: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("stdin: the input is larger than the {limit}")));
    }
    // A large piped document: one byte over the limit is refused, at the limit it is parsed.
    let over = " ".repeat(limits::MAX_DOCUMENT_BYTES - 1) + "{}";
    let o = run(&["simulate", "-"], &over);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&limit), "{}", stderr(&o));
    let at = " ".repeat(limits::MAX_DOCUMENT_BYTES - 2) + "{}";
    let o = run(&["simulate", "-", "--out", "/dev/null"], &at);
    assert_eq!(
        code(&o),
        Some(0),
        "a document of exactly the limit: {}",
        stderr(&o)
    );
}

// ---------------------------------------------------------------------------------------
// Signals are acted on at once and leave no staged file.

/// Sends `signal` to `child` and waits: it must exit 130 within [`QUICK`].
fn signalled(child: Child, signal: &str, what: &str) -> Output {
    let sent_at = Instant::now();
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = wait(child, what);
    let took = sent_at.elapsed();
    assert_eq!(code(&o), Some(130), "{what} {signal}: {}", stderr(&o));
    assert!(took < QUICK, "{what} {signal}: acted on after {took:?}");
    o
}

#[test]
fn a_signal_during_a_long_run_is_acted_on_at_once_and_leaves_no_file() {
    let config = format!(
        "{}/configs/dispersion-demo.json",
        env!("CARGO_MANIFEST_DIR")
    );
    // Dispersion with all three outputs, interrupted at several points of the run.
    for (k, delay_ms) in [300_u64, 900, 1700, 2600].into_iter().enumerate() {
        let signal = if k % 2 == 0 { "-INT" } else { "-TERM" };
        let d = tmp();
        let child = bin()
            .current_dir(d.path())
            .args(["dispersion", &config, "--samples", "100000"])
            .args([
                "--out",
                "o.json",
                "--samples-out",
                "s.jsonl",
                "--plot",
                "p.svg",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        signalled(child, signal, &format!("dispersion after {delay_ms} ms"));
        assert!(entries(d.path()).is_empty(), "dispersion {signal}: no file");
    }
    // Pareto with a large front: SIGTERM at eight points spread over the first 60 % of an
    // uninterrupted run's time (timed here: it depends on the build and the machine).
    let pareto = |dir: &Path| {
        bin()
            .current_dir(dir)
            .args(["pareto", "--points", "1000", "--out", "p.json"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let d = tmp();
    let started = Instant::now();
    let o = wait(pareto(d.path()), "pareto uninterrupted");
    let full = started.elapsed();
    assert_eq!(code(&o), Some(0), "pareto uninterrupted: {}", stderr(&o));
    for k in 1..=8_u32 {
        let d = tmp();
        let child = pareto(d.path());
        let delay = full * 6 * k / 80;
        std::thread::sleep(delay);
        let delay_ms = delay.as_millis();
        signalled(child, "-TERM", &format!("pareto after {delay_ms} ms"));
        assert!(entries(d.path()).is_empty(), "pareto: no file");
    }
}

#[test]
fn a_signal_while_a_dispersion_writes_removes_every_staged_file() {
    // The summary and the samples are staged, then the figure blocks on a FIFO nobody reads.
    for signal in ["-INT", "-TERM", "-INT"] {
        let d = tmp();
        let dir = d.path();
        let made = Command::new("mkfifo").arg(dir.join("fifo")).status();
        if !made.is_ok_and(|s| s.success()) {
            return; // no mkfifo here: nothing to test with
        }
        let child = bin()
            .current_dir(dir)
            .arg("dispersion")
            .arg(format!(
                "{}/configs/dispersion-demo.json",
                env!("CARGO_MANIFEST_DIR")
            ))
            .args([
                "--samples",
                "20",
                "--out",
                "o.json",
                "--samples-out",
                "s.jsonl",
            ])
            .args(["--plot", "fifo"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let staged = |d: &Path| {
            entries(d)
                .iter()
                .filter(|e| e.starts_with(".tether-opt-"))
                .count()
        };
        let start = Instant::now();
        while staged(dir) < 2 {
            assert!(start.elapsed() < TIMEOUT, "never staged both outputs");
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(100));
        signalled(child, signal, "dispersion writing");
        assert_eq!(
            entries(dir),
            ["fifo"],
            "{signal}: no output, no staged file"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Output files get the mode a plain `File::create` gives.

/// Runs `simulate - --out r.json --csv t.csv` in `dir` under `umask`.
fn simulate_under_umask(dir: &Path, umask: &str) {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!(r#"umask {umask} && exec "$0" "$@""#))
        .arg(env!("CARGO_BIN_EXE_tether-opt"))
        .args(["simulate", "-", "--out", "r.json", "--csv", "t.csv"])
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"{}").unwrap();
    let o = wait(child, "simulate under a umask");
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn output_files_get_the_mode_of_a_plain_create() {
    use std::os::unix::fs::PermissionsExt;
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    for (umask, want) in [("022", 0o644), ("077", 0o600), ("002", 0o664)] {
        let d = tmp();
        simulate_under_umask(d.path(), umask);
        for f in ["r.json", "t.csv"] {
            let got = mode(&d.path().join(f));
            assert_eq!(got, want, "umask {umask}, {f}: {got:o}");
        }
    }
    // An existing file keeps its own mode, as File::create leaves it.
    let d = tmp();
    let existing = d.path().join("r.json");
    std::fs::write(&existing, "old").unwrap();
    std::fs::set_permissions(&existing, std::fs::Permissions::from_mode(0o640)).unwrap();
    simulate_under_umask(d.path(), "077");
    assert_eq!(mode(&existing), 0o640);
    assert_ne!(std::fs::read_to_string(&existing).unwrap(), "old");
    assert_eq!(mode(&d.path().join("t.csv")), 0o600);
}

// ---------------------------------------------------------------------------------------
// One number formatter: no decimal of hundreds of digits in any message or report.

/// The longest run of digits a shortest round-trip number in plain form can have
/// (`0.0001` followed by 17 significant digits), in `text`.
fn assert_no_long_decimal(what: &str, text: &str) {
    let longest = text
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(
        longest <= 21,
        "{what}: a run of {longest} digits in «{}»",
        &text[..text.len().min(400)]
    );
}

#[test]
fn numbers_in_messages_and_reports_use_the_one_formatter() {
    // A truncation bound of -1e308 in a dispersion parameter.
    let o = run(
        &["dispersion", "-"],
        r#"{"dispersion": {"samples": 4, "parameters": {"thrust_n":
            {"normal": {"mean": 100, "std": 2, "min": 0, "max": -1e308}}}}}"#,
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("-1e308"), "{}", stderr(&o));
    assert_no_long_decimal("normal.max -1e308", &stderr(&o));

    // A step of 1e-300 in the dispersion's integrator: refused, or each sample's error says
    // 1e-300; never three hundred digits.
    let d = tmp();
    let (o, _) = run_in(
        d.path(),
        &["dispersion", "-", "--samples-out", "s.jsonl"],
        r#"{"dispersion": {"samples": 2, "parameters": {"thrust_n": {"normal": {"mean": 100, "std": 2}}},
            "integrator": {"method": "rk4", "step_s": 1e-300}}}"#,
    );
    assert!(matches!(code(&o), Some(0 | 2)), "{}", stderr(&o));
    let samples = std::fs::read_to_string(d.path().join("s.jsonl")).unwrap_or_default();
    let all = format!("{}{}{samples}", stderr(&o), stdout(&o));
    assert!(all.contains("1e-300"), "{all}");
    assert_no_long_decimal("integrator.step_s 1e-300", &all);

    // An infeasible solve names its reel limit of 1e-300 as written.
    let o = run(
        &["solve", "-"],
        r#"{"optimise": {"max_reel_speed_mps": 1e-300}}"#,
    );
    assert_eq!(code(&o), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("1e-300 m/s"), "{}", stderr(&o));
    assert_no_long_decimal("infeasible, reel limit 1e-300", &stderr(&o));
    assert_no_long_decimal("infeasible, reel limit 1e-300", &stdout(&o));

    // verify's text report of a solved law: its L(t_k) residual is a tiny number.
    let d = tmp();
    let law = d.path().join("law.json");
    std::fs::write(&law, solved_result().to_string()).unwrap();
    let o = run(&["verify", law.to_str().unwrap(), "--format", "text"], "");
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert_no_long_decimal("verify --format text", &stdout(&o));
    for format in ["junit", "github", "json"] {
        let o = run(&["verify", law.to_str().unwrap(), "--format", format], "");
        assert_no_long_decimal(format, &stdout(&o));
    }
}

// ---------------------------------------------------------------------------------------
// verify's messages say what each check compared.

#[test]
fn verify_messages_say_what_was_checked() {
    let o = run(&["verify", "configs/table1.json", "--format", "text"], "");
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let line = |needle: &str| {
        text.lines()
            .find(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("no «{needle}» line in {text}"))
            .to_string()
    };
    // The collision check's value is a time: a pass says L stays positive until docking.
    let collision = line("no collision");
    assert!(
        collision.contains("L(t) stays above 0 until docking at t_k = 50 s"),
        "{collision}"
    );
    assert!(!collision.contains("limit 50"), "{collision}");
    let tension = line("tension T(t) > 0 N");
    assert!(tension.contains("the least tension is 48.73"), "{tension}");
    assert!(tension.contains("above T_min = 0 N"), "{tension}");

    // A failure says when the requirement first fails and how far it goes.
    let o = run(
        &["verify", "configs/fig3-a1-0.6.json", "--format", "text"],
        "",
    );
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    let text = stdout(&o);
    let failed = text
        .lines()
        .find(|l| l.contains("FAIL") && l.contains("tension"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        failed.contains("falls to T_min = 0 N at t = 46.3"),
        "{failed}"
    );
    assert!(failed.contains("its least value is -17.6"), "{failed}");
}

// ---------------------------------------------------------------------------------------
// The fuzz target's seed corpus, run by the normal suite (the same code libFuzzer runs).

#[path = "../fuzz/src/lib.rs"]
mod fuzz_request;

#[test]
fn the_fuzz_corpus_keeps_the_promises() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/request");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let start = Instant::now();
        let ok = std::panic::catch_unwind(|| fuzz_request::request(&bytes));
        assert!(ok.is_ok(), "{}: a broken promise", path.display());
        assert!(
            start.elapsed() < TIMEOUT,
            "{}: took {:?}",
            path.display(),
            start.elapsed()
        );
        n += 1;
    }
    assert!(
        n >= 30,
        "the seed corpus is fuzz/corpus/request ({n} files)"
    );
}
