//! The README's promises as a bounded property test: configs from `configs/`, mutated (keys
//! deleted, duplicated or added, types changed, extreme numbers, huge arrays, truncated text,
//! trailing garbage), run through every command by the built binary in a temporary directory.
//! Whatever the input: no panic, abort or signal, an exit code in {0, 1, 2, 3}, exit 2 naming
//! a path of the input (or the document itself), no non-finite number in a success, no file
//! left after a failure, no hang; exit 2 names a path the config schema accepts. The same
//! promises hold for mutated dispersion sections, mutated scenario overrides and merges of a
//! mutated shard. `PROPTEST_CASES` sets the cases per command (default 40).
#![allow(clippy::unwrap_used, missing_docs)]

mod common;
use common::{assert_finite_text, outside_strings};

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use serde_json::{json, Value};

/// A child that has not answered by then hangs: a broken promise.
const TIMEOUT: Duration = Duration::from_secs(20);

/// The commands, each with the output flags whose files are checked.
const COMMANDS: [&[&str]; 4] = [
    &["simulate", "-", "--csv", "t.csv"],
    &["solve", "-", "--out", "r.json"],
    &["verify", "-"],
    &["pareto", "--points", "3", "-", "--out", "r.json"],
];

/// The seed documents: every config of the repository except the feedforward designs and the
/// robust feedforward design (1,375 drawn scenarios an iteration), whose `solve` alone takes
/// longer than a case may in a debug build; crates/optim/tests/robust.rs tests that design.
fn seeds() -> Vec<(String, Value)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut v: Vec<(String, Value)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            !name.starts_with("design-") && !name.starts_with("robust-feedforward")
        })
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                serde_json::from_str(&text).unwrap(),
            )
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(v.len() >= 10, "the seed corpus is configs/");
    v
}

/// One step of a path into a JSON value.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    At(usize),
}

fn paths(v: &Value, here: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                here.push(Seg::Key(k.clone()));
                paths(x, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            // Long arrays: their first few elements stand for the rest.
            for (i, x) in a.iter().enumerate().take(4) {
                here.push(Seg::At(i));
                paths(x, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn at_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match s {
            Seg::Key(k) => cur.get_mut(k.as_str())?,
            Seg::At(i) => cur.get_mut(*i)?,
        };
    }
    Some(cur)
}

/// Whether the input has `path` (written as the CLI writes paths: `a.b[0].c`), or a key on the
/// way to it: a value checked against a default (the section absent) is named by the path it
/// would have.
fn names_the_input(input: &Value, path: &str) -> bool {
    let mut cur = input;
    for (depth, part) in path.split('.').enumerate() {
        let (key, rest) = part.split_once('[').unwrap_or((part, ""));
        let Some(next) = cur.get(key) else {
            return depth > 0;
        };
        cur = next;
        for idx in rest.split('[') {
            let Ok(i) = idx.trim_end_matches(']').parse::<usize>() else {
                continue;
            };
            let Some(next) = cur.get(i) else {
                return true;
            };
            cur = next;
        }
    }
    true
}

/// The config's JSON Schema, as `tether-opt schema` prints it.
fn schema() -> &'static Value {
    static SCHEMA: std::sync::OnceLock<Value> = std::sync::OnceLock::new();
    SCHEMA.get_or_init(|| {
        let out = Command::new(env!("CARGO_BIN_EXE_tether-opt"))
            .arg("schema")
            .output()
            .unwrap();
        assert!(out.status.success());
        serde_json::from_slice(&out.stdout).unwrap()
    })
}

/// The subschemas `node` stands for: itself, what it refers to, and its alternatives.
fn alternatives<'a>(root: &'a Value, node: &'a Value, out: &mut Vec<&'a Value>) {
    if out.len() > 256 {
        return;
    }
    out.push(node);
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        let name = r.trim_start_matches("#/$defs/");
        if let Some(d) = root["$defs"].get(name) {
            alternatives(root, d, out);
        }
    }
    for key in ["anyOf", "oneOf", "allOf"] {
        for n in node
            .get(key)
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            alternatives(root, n, out);
        }
    }
}

/// Whether a path (`a.b[0].c`, as the CLI writes it) names a place the schema accepts: each
/// key a property (or an additional property where any key is allowed), each index an item.
fn schema_has(path: &str) -> bool {
    let root = schema();
    let mut here: Vec<&Value> = vec![root];
    for part in path.split('.') {
        let (key, rest) = part.split_once('[').unwrap_or((part, ""));
        let mut steps = vec![Seg::Key(key.to_string())];
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            steps.push(Seg::At(idx.trim_end_matches(']').parse().unwrap_or(0)));
        }
        for step in steps {
            let mut all = Vec::new();
            for n in &here {
                alternatives(root, n, &mut all);
            }
            here = all
                .into_iter()
                .filter_map(|n| match &step {
                    Seg::Key(k) => n
                        .get("properties")
                        .and_then(|p| p.get(k))
                        .or_else(|| n.get("additionalProperties").filter(|a| a.is_object())),
                    Seg::At(i) => n
                        .get("prefixItems")
                        .and_then(|p| p.get(*i))
                        .or_else(|| n.get("items").filter(|a| a.is_object())),
                })
                .collect();
            if here.is_empty() {
                return false;
            }
        }
    }
    true
}

/// Whether an error's path is one the schema accepts, or an unknown key given in an object
/// the schema has (the key itself is the fault).
fn schema_names(path: &str) -> bool {
    schema_has(path)
        || path
            .rsplit_once('.')
            .is_some_and(|(parent, last)| !last.contains('[') && schema_has(parent))
        || (!path.contains(['.', '[']) && schema().get("properties").is_some())
}

const EXTREMES: [f64; 9] = [0.0, -1.0, 1e308, -1e308, 1e-300, 5e-324, 1e15, 2.5, -0.0];

/// A mutation: which kind, where (an index into the document's paths, modulo their number),
/// and a choice within the kind (likewise).
#[derive(Debug, Clone)]
struct Mutation {
    kind: u8,
    place: usize,
    choice: usize,
}

/// `list[i mod len]`.
fn pick<T>(list: &[T], i: usize) -> &T {
    &list[i % list.len()]
}

/// The document's text after `mutations` (applied in order; text mutations at the end).
fn mutate(seed: &Value, mutations: &[Mutation]) -> String {
    let mut v = seed.clone();
    let mut dup: Option<String> = None;
    let mut truncate: Option<usize> = None;
    let mut garbage: Option<usize> = None;
    for m in mutations {
        let mut all = Vec::new();
        paths(&v, &mut Vec::new(), &mut all);
        // The document itself is not replaced (its top level is checked by the truncations).
        all.remove(0);
        if all.is_empty() {
            continue;
        }
        let numbers: Vec<Vec<Seg>> = all
            .iter()
            .filter(|p| {
                let mut v = v.clone();
                at_mut(&mut v, p).is_some_and(|x| x.is_number())
            })
            .cloned()
            .collect();
        let path = pick(&all, m.place).clone();
        // Most mutations are an extreme number where a number was: the input still parses,
        // and the run meets the value.
        let kind = if m.kind >= 8 { 3 } else { m.kind };
        match kind {
            // Delete a key (or an element).
            0 => {
                if let Some((last, parent)) = path.split_last() {
                    if let Some(p) = at_mut(&mut v, parent) {
                        match (p, last) {
                            (Value::Object(o), Seg::Key(k)) => {
                                o.remove(k);
                            }
                            (Value::Array(a), Seg::At(i)) if *i < a.len() => {
                                a.remove(*i);
                            }
                            _ => {}
                        }
                    }
                }
            }
            // Give a key twice (in the text: a JSON value cannot hold it).
            1 => {
                if let (Some(Seg::Key(k)), Some(parent)) = (path.last(), path.split_last()) {
                    if let Some(Value::Object(o)) = at_mut(&mut v, parent.1) {
                        if let Some(x) = o.remove(k) {
                            let marker = format!("__dup_{}__", k);
                            o.insert(marker.clone(), x);
                            dup = Some(format!("\"{marker}\":|{k}"));
                        }
                    }
                }
            }
            // Change a type.
            2 => {
                let choices = [
                    json!("x"),
                    json!(true),
                    json!(null),
                    json!([]),
                    json!({}),
                    json!("NaN"),
                    json!("inf"),
                    json!([1, "x"]),
                ];
                if let Some(x) = at_mut(&mut v, &path) {
                    *x = pick(&choices, m.choice).clone();
                }
            }
            // An extreme number.
            3 => {
                let path = if numbers.is_empty() {
                    path
                } else {
                    pick(&numbers, m.place).clone()
                };
                if let Some(x) = at_mut(&mut v, &path) {
                    *x = json!(*pick(&EXTREMES, m.choice));
                }
            }
            // A huge (bounded) array: in place of any value, or as a law's coefficients.
            4 => {
                let n = *pick(&[10usize, 121, 1000, 20_000], m.choice);
                let big = Value::Array(vec![json!(0.001); n]);
                let target = if (m.choice / 4) % 2 == 0 {
                    at_mut(&mut v, &[Seg::Key("law".into())])
                        .and_then(|l| l.get_mut("coefficients"))
                } else {
                    at_mut(&mut v, &path)
                };
                if let Some(x) = target {
                    *x = big;
                }
            }
            // An unknown key.
            5 => {
                if let Some(Value::Object(o)) = at_mut(&mut v, &path) {
                    o.insert("unexpected_key".into(), json!(1));
                }
            }
            6 => truncate = Some(m.choice),
            _ => garbage = Some(m.choice),
        }
    }
    let mut text = serde_json::to_string_pretty(&v).unwrap();
    if let Some(d) = dup {
        let (marker, key) = d.split_once('|').unwrap();
        text = text.replacen(marker, &format!("\"{key}\": 0, \"{key}\":"), 1);
    }
    if let Some(i) = truncate {
        let mut cut = i % text.len().max(1);
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
    }
    if let Some(i) = garbage {
        let tails: [&str; 6] = ["garbage!!", " {}", "\n{\"system\": {}}", ",", "]", "\u{0}"];
        let tail: &&str = pick(&tails, i);
        text.push_str(tail);
    }
    text
}

/// Everything a run left: its exit status, its streams and the files in its directory.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    files: Vec<(String, String)>,
}

fn run(args: &[&str], stdin: &str) -> Run {
    run_with(args, stdin, &[])
}

/// [`run`] in a directory that holds `files` (name, contents) first; those are not reported
/// among the files the run left.
fn run_with(args: &[&str], stdin: &str, given: &[(String, String)]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in given {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_tether-opt"))
        .current_dir(dir.path())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let text = stdin.to_string();
    let feeder = std::thread::spawn(move || {
        let _ = input.write_all(text.as_bytes());
    });
    let drain = |r: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut s = Vec::new();
            if let Some(mut r) = r {
                let _ = r.read_to_end(&mut s);
            }
            String::from_utf8_lossy(&s).into_owned()
        })
    };
    let out = drain(
        child
            .stdout
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let err = drain(
        child
            .stderr
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?}: no answer in {TIMEOUT:?} (a hang) for input:\n{stdin}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let _ = feeder.join();
    // Read every file the run left before the directory goes.
    let files = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            !given
                .iter()
                .any(|(n, _)| name.to_string_lossy() == n.as_str())
        })
        .map(|e| {
            let e = e.unwrap();
            let text = std::fs::read_to_string(e.path()).unwrap_or_default();
            (e.file_name().to_string_lossy().into_owned(), text)
        })
        .collect();
    Run {
        code: status.code(),
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        files,
    }
}

/// The promises for one run of `args` on `input`.
fn check(args: &[&str], input: &str) {
    let r = run(args, input);
    let what = format!("{args:?} on\n{input}\n→ stderr: {}", r.stderr);
    let code = r
        .code
        .unwrap_or_else(|| panic!("{what}: ended by a signal (a crash)"));
    assert!(
        (0..=3).contains(&code),
        "{what}: exit {code} (101 is a panic, 134 an abort)"
    );
    assert!(!r.stderr.contains("panicked"), "{what}: a panic message");
    let contents = r.files.as_slice();
    for (name, _) in contents {
        assert!(
            !name.starts_with(".tether-opt-"),
            "{what}: a staged file was left: {name}"
        );
    }
    match code {
        0 | 3 => {
            assert_finite_text(&what, &r.stdout);
            for (name, text) in contents {
                assert_finite_text(&format!("{what} ({name})"), text);
            }
        }
        2 => {
            assert!(
                contents.is_empty(),
                "{what}: files left after invalid input"
            );
            assert!(r.stdout.is_empty(), "{what}: output on invalid input");
            let line = r.stderr.lines().next().unwrap_or("");
            let rest = line
                .strip_prefix("tether-opt: stdin: ")
                .unwrap_or_else(|| panic!("{what}: the message names its input"));
            // `path: message`, or a message about the document itself.
            if let Some((path, message)) = rest.split_once(": ") {
                let is_path = !path.is_empty()
                    && path
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_.[]".contains(c));
                if is_path {
                    let input: Option<Value> =
                        serde_json::from_str(input.trim_start_matches('\u{feff}')).ok();
                    let named = message.contains("missing")
                        || input.as_ref().is_none_or(|v| names_the_input(v, path));
                    assert!(
                        named,
                        "{what}: names «{path}», which the input does not hold"
                    );
                    // A document that does not parse is named where its text broke, which
                    // may be inside a value of the wrong shape (an array where the schema has
                    // an object); a document that parses is named at a path the schema has.
                    assert!(
                        input.is_none() || schema_names(path),
                        "{what}: names «{path}», a path the config schema does not accept"
                    );
                }
            }
        }
        _ => {
            // A run that could not complete or a failed check: verify's report and a solve
            // that did not converge are whole documents; nothing partial is left.
            for (name, text) in contents {
                assert!(
                    serde_json::from_str::<Value>(text).is_ok(),
                    "{what}: {name} is not a whole document"
                );
            }
        }
    }
}

/// The seeds whose `section` holds something to mutate, each reduced to what the command
/// reads, with only `section` mutated (a mutation elsewhere is the other properties').
fn section_seeds(section: &str, key: &str) -> Vec<Value> {
    let v: Vec<Value> = seeds()
        .into_iter()
        .map(|(_, v)| v)
        .filter(|v| v[section].get(key).is_some())
        .collect();
    assert!(!v.is_empty(), "configs/ holds a {section}.{key}");
    v
}

/// The configs whose dispersion is a sampling plan (Monte Carlo, Sobol, Latin hypercube): a
/// plan runs `--samples` samples and shards. A rare-event config runs its levels or stages
/// whatever `--samples` says (thousands of runs, too long for a debug build's hang timeout);
/// the CLI's rare-event runs are checked in `tests/dispersion.rs` with small settings.
fn plan_seeds() -> Vec<Value> {
    section_seeds("dispersion", "parameters")
        .into_iter()
        .filter(|v| {
            !matches!(
                v["dispersion"].get("method").and_then(Value::as_str),
                Some("subset" | "importance")
            )
        })
        .collect()
}

/// `seed` with `mutations` applied inside `seed[section]` only.
fn mutate_section(seed: &Value, section: &str, m: &[Mutation]) -> String {
    let mut whole = seed.clone();
    let text = mutate(&seed[section], m);
    match serde_json::from_str::<Value>(&text) {
        Ok(inner) => {
            whole[section] = inner;
            serde_json::to_string_pretty(&whole).unwrap()
        }
        // A text mutation (truncated, trailing garbage) of the section: the whole document is
        // cut at the same place.
        Err(_) => {
            let mut outer = serde_json::to_string_pretty(&{
                let mut w = whole.clone();
                w[section] = json!("@@");
                w
            })
            .unwrap();
            outer = outer.replacen("\"@@\"", &text, 1);
            outer
        }
    }
}

/// The shards of a small run of each dispersion seed (computed once): two shard files, the
/// input of `dispersion merge`.
fn shards() -> &'static Vec<[String; 2]> {
    static SHARDS: std::sync::OnceLock<Vec<[String; 2]>> = std::sync::OnceLock::new();
    SHARDS.get_or_init(|| {
        plan_seeds()
            .iter()
            .map(|cfg| {
                let text = serde_json::to_string(cfg).unwrap();
                let shard = |k: &str| {
                    let r = run(
                        &[
                            "dispersion",
                            "-",
                            "--samples",
                            "6",
                            "--shard",
                            k,
                            "--out",
                            "s.json",
                        ],
                        &text,
                    );
                    assert_eq!(r.code, Some(0), "{}", r.stderr);
                    r.files.into_iter().find(|(n, _)| n == "s.json").unwrap().1
                };
                [shard("0/2"), shard("1/2")]
            })
            .collect()
    })
}

/// The promises for `dispersion merge` of two shard files, `a` mutated: an exit in
/// {0, 1, 2, 3}, no panic, exit 2 naming a shard file, a success finite, nothing left behind.
fn check_merge(a: &str, b: &str) {
    let given = [
        ("a.json".to_string(), a.to_string()),
        ("b.json".to_string(), b.to_string()),
    ];
    let r = run_with(
        &["dispersion", "merge", "a.json", "b.json", "--out", "m.json"],
        "",
        &given,
    );
    let what = format!("merge of\n{a}\n→ stderr: {}", r.stderr);
    let code = r
        .code
        .unwrap_or_else(|| panic!("{what}: ended by a signal (a crash)"));
    assert!((0..=3).contains(&code), "{what}: exit {code}");
    assert!(!r.stderr.contains("panicked"), "{what}: a panic message");
    for (name, text) in &r.files {
        assert!(
            !name.starts_with(".tether-opt-"),
            "{what}: a staged file was left: {name}"
        );
        if code == 0 {
            assert_finite_text(&format!("{what} ({name})"), text);
        }
    }
    match code {
        0 => assert_finite_text(&what, &r.stdout),
        2 => {
            assert!(r.files.is_empty(), "{what}: files left after invalid input");
            let line = r.stderr.lines().next().unwrap_or("");
            // The shard by its file, or by its place in the list given (`shards[1]`).
            assert!(
                line.contains("a.json") || line.contains("b.json") || line.contains("shards["),
                "{what}: the message names the shard"
            );
        }
        _ => {}
    }
}

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    ProptestConfig {
        cases,
        failure_persistence: None,
        max_shrink_iters: 64,
        ..ProptestConfig::default()
    }
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(
        (0u8..16, any::<usize>(), any::<usize>()).prop_map(|(kind, place, choice)| Mutation {
            kind,
            place,
            choice,
        }),
        1..=2,
    )
}

fn property(command: usize, seed: usize, m: &[Mutation]) {
    let seeds = seeds();
    let (_, doc) = pick(&seeds, seed);
    let input = mutate(doc, m);
    check(COMMANDS[command], &input);
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn simulate_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        property(0, seed, &m);
    }

    #[test]
    fn solve_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        property(1, seed, &m);
    }

    #[test]
    fn verify_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        property(2, seed, &m);
    }

    #[test]
    fn pareto_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        property(3, seed, &m);
    }

    /// Mutated dispersion sections (the distributions, their supports, the settings).
    #[test]
    fn dispersion_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        let seeds = plan_seeds();
        let input = mutate_section(pick(&seeds, seed), "dispersion", &m);
        check(&["dispersion", "-", "--samples", "4", "--out", "r.json"], &input);
    }

    /// Mutated scenario overrides: the min_thrust configs with explicit scenarios that
    /// override every system field they may, checked by `verify` (each scenario × form run).
    #[test]
    fn scenario_overrides_keep_their_promises(seed in any::<usize>(), m in mutations()) {
        let seeds: Vec<Value> = seeds()
            .into_iter()
            .map(|(_, v)| v)
            .filter(|v| v["optimise"]["objective"] == json!("min_thrust"))
            .collect();
        let mut doc = pick(&seeds, seed).clone();
        let scenarios = json!([
            {"name": "a", "tug_position_m": 20, "stiffness_n": 6000, "damping_ns": 4000,
             "tug_mass_kg": 756, "debris_mass_kg": 1720},
            {"name": "d", "tug_position_m": 26, "tug_velocity_mps": 0.1}
        ]);
        doc["optimise"]["scenarios"] = scenarios;
        let text = mutate(&doc["optimise"]["scenarios"], &m);
        let input = match serde_json::from_str::<Value>(&text) {
            Ok(v) => {
                doc["optimise"]["scenarios"] = v;
                serde_json::to_string_pretty(&doc).unwrap()
            }
            // A text mutation (a key given twice, a cut, trailing garbage): the same text in
            // the whole document.
            Err(_) => {
                doc["optimise"]["scenarios"] = json!("@@");
                serde_json::to_string_pretty(&doc)
                    .unwrap()
                    .replacen("\"@@\"", &text, 1)
            }
        };
        check(&["verify", "-"], &input);
    }

    /// Merges of a mutated shard with its intact partner.
    #[test]
    fn merge_keeps_its_promises(seed in any::<usize>(), m in mutations()) {
        let all = shards();
        let [a, b] = pick(all, seed);
        let a: Value = serde_json::from_str(a).unwrap();
        check_merge(&mutate(&a, &m), b);
    }
}

/// The mutations do what they say (a known answer for each kind on a small document).
#[test]
fn mutations_do_what_they_say() {
    let seed =
        json!({"system": {"thrust_n": 100}, "law": {"family": "odd_cosine", "coefficients": [1]}});
    let mut all = Vec::new();
    paths(&seed, &mut Vec::new(), &mut all);
    let thrust = all
        .iter()
        .position(|p| p == &[Seg::Key("system".into()), Seg::Key("thrust_n".into())])
        .unwrap()
        - 1; // `mutate` never picks the document itself, the first path
    let m = |kind: u8, choice: usize| Mutation {
        kind,
        place: thrust,
        choice,
    };
    let deleted: Value = serde_json::from_str(&mutate(&seed, &[m(0, 0)])).unwrap();
    assert!(deleted["system"].get("thrust_n").is_none());
    let doubled = mutate(&seed, &[m(1, 0)]);
    assert_eq!(doubled.matches("\"thrust_n\"").count(), 2, "{doubled}");
    // An extreme number picks among the numbers: system.thrust_n is the first.
    let first_number = Mutation {
        kind: 3,
        place: 0,
        choice: 2,
    };
    let extreme: Value = serde_json::from_str(&mutate(&seed, &[first_number])).unwrap();
    assert_eq!(extreme["system"]["thrust_n"], json!(1e308));
    let garbage = mutate(&seed, &[m(7, 0)]);
    assert!(garbage.ends_with("garbage!!"));
    assert!(names_the_input(&seed, "law.coefficients[0]"));
    assert!(names_the_input(&seed, "system.tug_mass_kg"));
    assert!(!names_the_input(&seed, "simulation.rtol"));
    // The schema's paths: through references, alternatives, arrays and maps.
    assert!(schema_has("system.tether.stiffness_n"));
    assert!(schema_has("optimise.step_s"));
    assert!(schema_has("optimise.scenarios[1].tug_position_m"));
    assert!(schema_has("law.reference.coefficients[1]"));
    assert!(schema_has("optimise.uncertainty.tug_mass_kg[0]"));
    assert!(!schema_has("optimise.length_floor_m"));
    assert!(!schema_has("optimise.simulation.step_s"));
    assert!(!schema_has("system.bogus"));
    assert!(
        schema_names("system.bogus"),
        "an unknown key of a known object"
    );
    assert!(!schema_names("system[5]"));
    assert!(!schema_names("optimise.simulation.step_s"));
    assert!(outside_strings(r#"{"message": "infeasible: \"inf\"", "x": 1}"#).contains(": 1"));
    assert!(!outside_strings(r#"{"message": "infeasible: \"inf\"", "x": 1}"#).contains("inf"));
}
