//! `tether-opt dispersion` end to end: shards run as separate processes and merged equal one
//! run byte for byte; a replayed sample simulates; invalid distributions exit 2 naming the path.
#![allow(clippy::unwrap_used)]

use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tether-opt"))
}

fn config(samples: u64) -> String {
    format!(
        r#"{{"law": {{"family": "odd_cosine", "coefficients": [1.0]}},
        "dispersion": {{"samples": {samples}, "seed": 7,
          "parameters": {{"debris_mass_kg": {{"uniform": [1500, 2000]}},
                         "tug_position_m": {{"uniform": [20, 26]}},
                         "thrust_n": {{"normal": {{"mean": 100, "std": 2}}}},
                         "stiffness_n": {{"lognormal": {{"median": 6000, "sigma": 0.2}}}}}},
          "requirements": {{"max_docking_speed_mps": 0.1, "max_peak_tension_n": 2000}}}}}}"#
    )
}

fn ok(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn four_shards_in_separate_processes_merge_to_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("d.json");
    std::fs::write(&cfg, config(203)).unwrap();
    let whole = dir.path().join("whole.json");
    let o = bin()
        .args([
            "dispersion",
            cfg.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    ok(&o);
    let children: Vec<_> = (0..4)
        .map(|k| {
            let out = dir.path().join(format!("shard-{k}.json"));
            let child = bin()
                .args([
                    "dispersion",
                    cfg.to_str().unwrap(),
                    "--shard",
                    &format!("{k}/4"),
                    "--out",
                    out.to_str().unwrap(),
                ])
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap();
            (child, out)
        })
        .collect();
    let mut shards = Vec::new();
    for (mut child, out) in children {
        assert!(child.wait().unwrap().success());
        shards.push(out.to_str().unwrap().to_string());
    }
    // Merge in a shuffled order: the result does not depend on it.
    shards.reverse();
    let merged = dir.path().join("merged.json");
    let mut args = vec!["dispersion", "merge", "--out", merged.to_str().unwrap()];
    args.extend(shards.iter().map(String::as_str));
    ok(&bin().args(&args).output().unwrap());
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&merged).unwrap(),
        "merged shards differ from the single run"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&whole).unwrap()).unwrap();
    assert_eq!(summary["samples"], 203);
    // A shard missing is refused.
    let o = bin()
        .args(["dispersion", "merge", &shards[0], &shards[1], &shards[2]])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_replayed_sample_is_a_simulate_config_with_the_same_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("d.json");
    std::fs::write(&cfg, config(50)).unwrap();
    let lines = dir.path().join("s.jsonl");
    let o = bin()
        .args([
            "dispersion",
            cfg.to_str().unwrap(),
            "--samples-out",
            lines.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    ok(&o);
    let text = std::fs::read_to_string(&lines).unwrap();
    let recs: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(recs.len(), 50);
    for index in [0usize, 17, 49] {
        let o = bin()
            .args([
                "dispersion",
                cfg.to_str().unwrap(),
                "--replay",
                &index.to_string(),
            ])
            .output()
            .unwrap();
        ok(&o);
        let replay = dir.path().join("replay.json");
        std::fs::write(&replay, &o.stdout).unwrap();
        let o = bin()
            .args(["simulate", replay.to_str().unwrap()])
            .output()
            .unwrap();
        ok(&o);
        let run: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let rec = &recs[index];
        let collided = run["summary"]["collided"].as_bool().unwrap();
        assert_eq!(collided, rec["outcome"] == "collision", "sample {index}");
        let peak = run["summary"]["peak_tension_n"].as_f64().unwrap();
        approx::assert_relative_eq!(
            peak,
            rec["peak_tension_n"].as_f64().unwrap(),
            max_relative = 1e-9
        );
    }
    let o = bin()
        .args(["dispersion", cfg.to_str().unwrap(), "--replay", "50"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--replay"));
}

/// A feedback law's dispersion drawing the law's own fields (winch speed, sensor bias and
/// noise) with the capture state and the debris mass: each replayed sample carries its drawn
/// law fields, its own noise seed and the nominal mass its law plans with (`law_plan`), and
/// simulates to its record's docking exactly.
#[test]
fn a_replayed_feedback_sample_carries_its_law_fields_and_noise() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("f.json");
    std::fs::write(
        &cfg,
        r#"{"system": {"thrust_n": 100},
        "law": {"family": "tension_feedback",
          "reference": {"family": "odd_cosine", "coefficients": [1.0]},
          "gains": {"k_t": 0.002, "k_l": 0.2},
          "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
          "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2},
          "seed": 1},
        "dispersion": {"samples": 12, "seed": 5,
          "parameters": {"tug_position_m": {"uniform": [20, 26]},
                         "debris_mass_kg": {"uniform": [1400, 2100]},
                         "winch_max_speed_mps": {"uniform": [0.5, 2]},
                         "tension_bias": {"normal": {"mean": 0, "std": 0.02, "min": -0.1, "max": 0.1}},
                         "tension_noise_n": {"uniform": [0, 4]}},
          "requirements": {"max_docking_speed_mps": 0.1}}}"#,
    )
    .unwrap();
    let lines = dir.path().join("s.jsonl");
    let o = bin()
        .args(["dispersion", cfg.to_str().unwrap(), "--samples-out"])
        .arg(&lines)
        .output()
        .unwrap();
    ok(&o);
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        summary["parameters"],
        serde_json::json!([
            "tug_position_m",
            "debris_mass_kg",
            "winch_max_speed_mps",
            "tension_bias",
            "tension_noise_n"
        ])
    );
    let recs: Vec<serde_json::Value> = std::fs::read_to_string(&lines)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let mut seeds = Vec::new();
    for index in [0usize, 5, 11] {
        let o = bin()
            .args([
                "dispersion",
                cfg.to_str().unwrap(),
                "--replay",
                &index.to_string(),
            ])
            .output()
            .unwrap();
        ok(&o);
        let replay: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let rec = &recs[index];
        let law = &replay["law"];
        let drawn = &rec["values"];
        assert_eq!(law["winch"]["max_speed_mps"], drawn["winch_max_speed_mps"]);
        assert_eq!(law["sensors"]["tension_bias"], drawn["tension_bias"]);
        assert_eq!(law["sensors"]["tension_noise_n"], drawn["tension_noise_n"]);
        seeds.push(law["seed"].as_u64().unwrap());
        // The run has the drawn debris mass; the law plans with the nominal one (its T_ref).
        assert_eq!(replay["system"]["debris_mass_kg"], drawn["debris_mass_kg"]);
        assert_eq!(
            replay["law_plan"],
            serde_json::json!({"debris_mass_kg": 1720.0})
        );
        let path = dir.path().join("replay.json");
        std::fs::write(&path, &o.stdout).unwrap();
        let o = bin().arg("simulate").arg(&path).output().unwrap();
        ok(&o);
        let run: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let docking = &run["summary"]["docking"];
        for (key, at) in [
            ("time_s", "docking_time_s"),
            ("relative_speed_mps", "docking_speed_mps"),
        ] {
            approx::assert_relative_eq!(
                docking[key].as_f64().unwrap(),
                rec[at].as_f64().unwrap(),
                max_relative = 1e-12
            );
        }
    }
    // Every sample has its own noise, none the law's own seed.
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), 3);
    assert!(!seeds.contains(&1));
}

#[test]
fn invalid_distributions_exit_2_naming_the_path() {
    let base = config(10);
    for (from, to, path) in [
        (
            r#""std": 2"#,
            r#""std": -1"#,
            "dispersion.parameters.thrust_n.normal.std",
        ),
        (
            r#""uniform": [1500, 2000]"#,
            r#""uniform": [2000, 1500]"#,
            "dispersion.parameters.debris_mass_kg",
        ),
        (
            r#""median": 6000"#,
            r#""median": 0"#,
            "dispersion.parameters.stiffness_n.lognormal.median",
        ),
        (
            r#""debris_mass_kg": {"uniform""#,
            r#""debris_mass": {"uniform""#,
            "dispersion.parameters.debris_mass",
        ),
        (
            r#""seed": 7"#,
            r#""seed": 7, "bogus": 1"#,
            "dispersion.bogus",
        ),
    ] {
        let text = base.replace(from, to);
        assert_ne!(text, base, "{from}");
        let mut child = bin()
            .args(["dispersion", "-"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::io::Write::write_all(child.stdin.as_mut().unwrap(), text.as_bytes()).unwrap();
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(path), "{to}: {err}");
    }
}

/// Runs `tether-opt ARGS` with `stdin` as its input.
fn run_with(args: &[&str], stdin: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(child.stdin.as_mut().unwrap(), stdin.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn draws_outside_the_ranges_exit_2_before_any_sample() {
    let base = config(10);
    for (from, to, path) in [
        (
            r#""uniform": [1500, 2000]"#,
            r#""uniform": [1e-9, 1e-8]"#,
            "dispersion.parameters.debris_mass_kg",
        ),
        (
            r#""normal": {"mean": 100, "std": 2}"#,
            r#""values": [1e8]"#,
            "dispersion.parameters.thrust_n",
        ),
        (
            r#""max_peak_tension_n": 2000"#,
            r#""max_peak_tension_n": 2000, "docking_radius_m": 20"#,
            "dispersion.requirements.docking_radius_m",
        ),
        (
            r#""seed": 7"#,
            r#""seed": 7, "integrator": {"method": "rk4", "step_s": 1e-300}"#,
            "dispersion.integrator.step_s",
        ),
    ] {
        let text = base.replace(from, to);
        assert_ne!(text, base, "{from}");
        let o = run_with(&["dispersion", "-"], &text);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(path), "{to}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn shard_0_of_1_writes_a_shard_that_merges_and_edited_shards_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("d.json");
    std::fs::write(&cfg, config(6)).unwrap();
    let shard = dir.path().join("shard.json");
    let o = bin()
        .args(["dispersion", cfg.to_str().unwrap(), "--shard", "0/1"])
        .args(["--out", shard.to_str().unwrap()])
        .output()
        .unwrap();
    ok(&o);
    let text = std::fs::read_to_string(&shard).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["shard"]["count"], 1, "a shard file, not a summary");
    let merged = bin()
        .args(["dispersion", "merge", shard.to_str().unwrap()])
        .output()
        .unwrap();
    ok(&merged);
    let whole = bin()
        .args(["dispersion", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    ok(&whole);
    assert_eq!(merged.stdout, whole.stdout);
    // An edited drawn value is found (the draws are recomputed) and named with the file.
    let mut edited = v.clone();
    let x = edited["samples"][0]["values"][0].as_f64().unwrap();
    edited["samples"][0]["values"][0] = serde_json::json!(x * (1.0 + 1e-12));
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&edited).unwrap()).unwrap();
    let o = bin()
        .args(["dispersion", "merge", bad.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "shard 0 ({}): samples[0].values[0]",
            bad.display()
        )),
        "{err}"
    );
}

/// A rare-event config: x1(0) normal (mean 22 m, σ 0.5 m), the peak-tension limit at the
/// initial-stretch tension of x1(0) = 23.5 m (EA·(x/L0 − 1) = 1050 N), three σ out.
fn rare_config(method: &str) -> String {
    format!(
        r#"{{"law": {{"family": "odd_cosine", "coefficients": [1.0]}},
        "dispersion": {{"seed": 5, "method": "{method}",
          "importance": {{"stage_samples": 200, "samples": 600}},
          "rare_modes": ["peak_tension"],
          "parameters": {{"tug_position_m": {{"normal": {{"mean": 22, "std": 0.5, "min": 19, "max": 26}}}}}},
          "requirements": {{"max_docking_speed_mps": null, "max_peak_tension_n": 1050}}}}}}"#
    )
}

#[test]
fn a_rare_event_method_runs_whole_and_names_the_most_likely_failure() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("rare.json");
    std::fs::write(&cfg, rare_config("importance")).unwrap();
    let o = bin().arg("dispersion").arg(&cfg).output().unwrap();
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &v["modes"][0];
    assert_eq!(m["stats"]["mode"], "peak_tension");
    // P(x1(0) > 23.5 m) = Φ(−3) = 1.35e-3 (the truncation at 26 m changes it by < 1e-9).
    let p = m["stats"]["probability"].as_f64().unwrap();
    let cov = m["stats"]["cov"].as_f64().unwrap();
    let exact = 1.349_898e-3;
    assert!(
        (p - exact).abs() < 4.0 * cov * p,
        "importance {p} (cov {cov}) vs {exact}"
    );
    assert!(m["stats"]["runs"].as_u64().unwrap() >= 600);
    let x = m["most_probable_failure"]["values"][0].as_f64().unwrap();
    assert!(
        (x - 23.5).abs() < 0.05,
        "most likely failure at x1(0) = {x}"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("peak_tension: P ≈"), "{err}");
    assert!(err.contains("tug_position_m = 23.5"), "{err}");
    // Subset simulation does not shard, and neither method has samples to draw.
    let subset = dir.path().join("subset.json");
    std::fs::write(
        &subset,
        rare_config("subset").replace(
            r#""importance": {"stage_samples": 200, "samples": 600},"#,
            "",
        ),
    )
    .unwrap();
    for (cfg, extra) in [
        (&subset, &["--shard", "0/2"][..]),
        (&cfg, &["--plot", "x.svg"][..]),
    ] {
        let o = bin()
            .arg("dispersion")
            .arg(cfg)
            .args(extra)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("rare-event"), "{err}");
    }
    assert!(!dir.path().join("x.svg").exists());
}

#[test]
fn method_overrides_the_section_and_a_bad_name_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, rare) = (dir.path().join("mc.json"), dir.path().join("is.json"));
    std::fs::write(&plain, rare_config("monte_carlo")).unwrap();
    std::fs::write(&rare, rare_config("importance")).unwrap();
    let overridden = bin()
        .arg("dispersion")
        .arg(&plain)
        .args(["--method", "importance"])
        .output()
        .unwrap();
    ok(&overridden);
    let written = bin().arg("dispersion").arg(&rare).output().unwrap();
    ok(&written);
    assert_eq!(overridden.stdout, written.stdout);
    let o = bin()
        .arg("dispersion")
        .arg(&plain)
        .args(["--method", "mcmc"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--method: must be one of monte_carlo, sobol, lhs, subset, importance"),
        "{err}"
    );
}

#[test]
fn importance_shards_in_separate_processes_merge_to_the_whole_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("rare.json");
    std::fs::write(&cfg, rare_config("importance")).unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let whole = path("whole.json");
    let o = bin()
        .env("RAYON_NUM_THREADS", "1")
        .arg("dispersion")
        .arg(&cfg)
        .args(["--out", &whole])
        .output()
        .unwrap();
    ok(&o);
    let expected = std::fs::read(&whole).unwrap();
    for threads in ["1", "2"] {
        for k in 0..2 {
            let o = bin()
                .env("RAYON_NUM_THREADS", threads)
                .arg("dispersion")
                .arg(&cfg)
                .args([
                    "--shard",
                    &format!("{k}/2"),
                    "--out",
                    &path(&format!("shard-{k}.json")),
                ])
                .output()
                .unwrap();
            ok(&o);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                err.contains(&format!("shard {k}/2 done: 300 final")),
                "{err}"
            );
        }
        let merged = path("merged.json");
        let o = bin()
            .env("RAYON_NUM_THREADS", threads)
            .args([
                "dispersion",
                "merge",
                &path("shard-1.json"),
                &path("shard-0.json"),
            ])
            .args(["--out", &merged])
            .output()
            .unwrap();
        ok(&o);
        assert!(
            std::fs::read(&merged).unwrap() == expected,
            "merged importance shards differ from the whole run ({threads} threads)"
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("merge: peak_tension: P ≈"), "{err}");
    }
    // A shard with another proposal is refused, naming its file.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path("shard-1.json")).unwrap()).unwrap();
    let mean = &mut v["modes"][0]["adaptation"]["proposal"]["means"][0][0];
    *mean = serde_json::json!(mean.as_f64().unwrap() + 1e-6);
    let edited = path("edited.json");
    std::fs::write(&edited, v.to_string()).unwrap();
    let o = bin()
        .args(["dispersion", "merge", &path("shard-0.json"), &edited])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!(
            "shard 1 ({edited}): modes[0].adaptation: must equal that of shards[0]"
        )),
        "{err}"
    );
}

/// A dispersion whose peak tension is driven by x1(0) alone: the thrust moves within a
/// millinewton, so its indices are near 0 and x1(0)'s first-order index near 1.
fn sensitivity_config(sensitivity: &str) -> String {
    format!(
        r#"{{"law": {{"family": "odd_cosine", "coefficients": [1.0]}},
        "dispersion": {{"samples": 10, "seed": 4,
          "parameters": {{"tug_position_m": {{"uniform": [20, 24]}},
                         "thrust_n": {{"uniform": [99.9995, 100.0005]}}}},
          "requirements": {{"max_docking_speed_mps": null, "max_peak_tension_n": 1000}},
          "sensitivity": {sensitivity}}}}}"#
    )
}

#[test]
fn sensitivity_gives_sobol_indices_deterministically_and_bad_input_exits_2() {
    let cfg = sensitivity_config(r#"{"method": "sobol", "samples": 40}"#);
    let one = bin_env_run("1", &cfg);
    ok(&one);
    let two = bin_env_run("2", &cfg);
    ok(&two);
    assert_eq!(
        one.stdout, two.stdout,
        "the indices depend on the thread count"
    );
    let v: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    let s = &v["sobol_indices"];
    assert_eq!(s["runs"], 40 * (2 + 2));
    assert_eq!(
        s["parameters"],
        serde_json::json!(["tug_position_m", "thrust_n"])
    );
    let keys: Vec<&str> = s["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["output"].as_str().unwrap())
        .collect();
    assert_eq!(
        keys,
        [
            "peak_tension_n",
            "collision_m",
            "docking_speed_mps",
            "failure"
        ]
    );
    // The exact indices: x1(0) explains the peak alone (S = ST = 1), the thrust nothing
    // (within 1e-6, its effect over a millinewton); each lies in its bootstrap interval.
    let peak = &s["outputs"][0]["indices"];
    let at = |kind: &str, k: usize| peak[kind][k]["value"].as_f64().unwrap();
    let interval = |kind: &str, k: usize| {
        let i = &peak[kind][k]["interval"];
        (i["lower"].as_f64().unwrap(), i["upper"].as_f64().unwrap())
    };
    for kind in ["first", "total"] {
        for (k, exact) in [(0, 1.0), (1, 0.0)] {
            let (lo, hi) = interval(kind, k);
            assert!(
                lo - 1e-6 <= exact && exact <= hi + 1e-6,
                "{kind}[{k}]: {peak}"
            );
        }
    }
    assert!(
        at("total", 0) > 0.9 && at("total", 1).abs() < 0.01,
        "{peak}"
    );
    // Every run docks at the docking radius (0.05 m): the collision margin does not vary,
    // and has no indices.
    let collision = &s["outputs"][1];
    assert!(collision["indices"].is_null(), "{collision}");
    for end in [0, 1] {
        assert!((collision["range"][end].as_f64().unwrap() - 0.05).abs() < 1e-9);
    }
    let err = String::from_utf8_lossy(&one.stderr);
    assert!(err.contains("Sobol indices (N = 40, 160 runs"), "{err}");
    assert!(err.contains("peak_tension_n"), "{err}");

    for (section, path) in [
        (
            r#"{"method": "sobol", "samples": 5}"#,
            "dispersion.sensitivity.samples",
        ),
        (
            r#"{"method": "morris", "samples": 40}"#,
            "dispersion.sensitivity.method",
        ),
        (
            r#"{"method": "sobol", "samples": 40, "bootstrap": 9}"#,
            "dispersion.sensitivity.bootstrap",
        ),
        (
            r#"{"method": "sobol", "samples": 4000000}"#,
            "dispersion.sensitivity.samples",
        ),
    ] {
        let o = run_with(&["dispersion", "-"], &sensitivity_config(section));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{section}: {err}");
        assert!(err.contains(path), "{section}: {err}");
    }
    let o = run_with(&["dispersion", "-", "--shard", "0/2"], &cfg);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dispersion.sensitivity"), "{err}");
}

/// Runs `tether-opt dispersion -` on `cfg` with `threads` rayon threads.
fn bin_env_run(threads: &str, cfg: &str) -> Output {
    let mut child = bin()
        .env("RAYON_NUM_THREADS", threads)
        .args(["dispersion", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(child.stdin.as_mut().unwrap(), cfg.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}
