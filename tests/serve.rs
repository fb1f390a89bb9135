//! End-to-end tests of `tether-opt serve`: the real binary on a free loopback port — answers
//! equal to the CLI's, a bounded load of mixed good and bad requests, kill -9 and restart on the
//! same store, graceful shutdown, and the token.
//!
//! `TETHER_SERVE_LOAD=2000 cargo test --release --test serve load -- --nocapture` runs the
//! benchmark of docs/performance.md (`TETHER_SERVE_MIX=solve` for solves only,
//! `TETHER_SERVE_STORE=postgres://…` for a PostgreSQL store).
#![allow(clippy::unwrap_used, missing_docs)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tether-opt-serve-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A running server; killed (SIGKILL) when dropped.
struct Server {
    child: Child,
    base: String,
    log: Arc<Mutex<Vec<String>>>,
}

impl Server {
    fn start(store: &Path, extra: &[&str], env: &[(&str, &str)]) -> Server {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_tether-opt"));
        cmd.args(["serve", "--addr", "127.0.0.1:0", "--store"])
            .arg(store)
            .args(extra)
            .env_remove("TETHER_OPT_TOKEN")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        for (k, v) in env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().unwrap();
        let stderr = child.stderr.take().unwrap();
        let log = Arc::new(Mutex::new(Vec::new()));
        let (tx, rx) = mpsc::channel();
        let l = Arc::clone(&log);
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if let Some(rest) = line.split("listening on ").nth(1) {
                    let _ = tx.send(rest.split(' ').next().unwrap().to_string());
                }
                l.lock().unwrap().push(line);
            }
        });
        let base = rx
            .recv_timeout(Duration::from_secs(30))
            .unwrap_or_else(|_| panic!("no address printed: {:?}", log.lock().unwrap()));
        Server { child, base, log }
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    fn log(&self) -> Vec<String> {
        self.log.lock().unwrap().clone()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(120)))
        .build()
        .into()
}

/// (status, content type, body) of a request.
fn send(
    a: &ureq::Agent,
    method: &str,
    url: &str,
    body: Option<(&str, &str)>,
    token: Option<&str>,
) -> (u16, String, String) {
    let auth = token.map(|t| format!("Bearer {t}"));
    let r = match (method, body) {
        ("GET", _) => {
            let mut rq = a.get(url);
            if let Some(h) = &auth {
                rq = rq.header("authorization", h);
            }
            rq.call()
        }
        ("DELETE", _) => {
            let mut rq = a.delete(url);
            if let Some(h) = &auth {
                rq = rq.header("authorization", h);
            }
            rq.call()
        }
        (_, b) => {
            let (ct, text) = b.unwrap_or(("application/json", ""));
            let mut rq = a.post(url).header("content-type", ct);
            if let Some(h) = &auth {
                rq = rq.header("authorization", h);
            }
            rq.send(text)
        }
    };
    let mut r = r.unwrap();
    let status = r.status().as_u16();
    let ct = r
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let body = r
        .body_mut()
        .with_config()
        .limit(64 << 20)
        .read_to_string()
        .unwrap();
    (status, ct, body)
}

fn post(a: &ureq::Agent, url: &str, body: &str) -> (u16, String, String) {
    send(a, "POST", url, Some(("application/json", body)), None)
}

fn get(a: &ureq::Agent, url: &str) -> Value {
    let (s, _, b) = send(a, "GET", url, None, None);
    assert_eq!(s, 200, "{b}");
    serde_json::from_str(&b).unwrap()
}

/// The CLI's stdout for `args` (a file's name is its path, as the server's `?name=`).
fn cli(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_tether-opt"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.code().unwrap() <= 1,
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn wait_job(
    a: &ureq::Agent,
    s: &Server,
    id: i64,
    within: Duration,
    done: impl Fn(&Value) -> bool,
) -> Value {
    let start = Instant::now();
    loop {
        let v = get(a, &s.url(&format!("/v1/jobs/{id}")));
        if done(&v) {
            return v;
        }
        assert!(
            start.elapsed() < within,
            "job {id}: {v} after {within:?}; log {:?}",
            s.log()
        );
        std::thread::sleep(Duration::from_millis(25));
    }
}

const SMALL: &str = r#"{"optimise": {"terms": 8}}"#;

/// A request of the load mix, and what a correct answer is.
struct Case {
    route: &'static str,
    content_type: &'static str,
    body: String,
    /// The CLI's output for a 200, or the status a bad input gets.
    want: Result<String, u16>,
}

fn cases(dir: &Path) -> Vec<Case> {
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let small = write("small.json", SMALL);
    let default = write("default.json", "{}");
    let f80 = write("f80.json", r#"{"optimise": {"terms": 10, "thrust_n": 80}}"#);
    let solved = cli(&["solve", &small]);
    let solved_path = write("solved.json", &solved);
    let ff = write(
        "ff.json",
        include_str!("../configs/verify-feedforward-f100.json"),
    );
    let table1 = write("table1.json", include_str!("../configs/table1.json"));
    let mut v = Vec::new();
    for p in [&small, &default, &f80] {
        v.push(Case {
            route: "/v1/solve",
            content_type: "application/json",
            body: std::fs::read_to_string(p).unwrap(),
            want: Ok(cli(&["solve", p])),
        });
    }
    for (p, sub) in [
        (&table1, "simulate"),
        (&solved_path, "verify"),
        (&ff, "verify"),
    ] {
        v.push(Case {
            route: if sub == "simulate" {
                "/v1/simulate"
            } else {
                "/v1/verify"
            },
            content_type: "application/json",
            body: std::fs::read_to_string(p).unwrap(),
            want: Ok(cli(&[sub, p])),
        });
    }
    // Attach the name the CLI used, so the bodies compare byte for byte.
    let names = [&small, &default, &f80, &table1, &solved_path, &ff];
    for (c, n) in v.iter_mut().zip(names) {
        c.route = Box::leak(format!("{}?name={}", c.route, n).into_boxed_str());
    }
    for (route, ct, body, status) in [
        (
            "/v1/solve",
            "application/json",
            r#"{"system": {"tug_mass_kg": -1}}"#,
            422,
        ),
        ("/v1/verify", "application/json", r#"{"law": "#, 422),
        ("/v1/simulate", "text/plain", "{}", 415),
        ("/v1/solve", "application/json", r#"{"a": 1, "a": 2}"#, 422),
        ("/v1/nowhere", "application/json", "{}", 404),
    ] {
        v.push(Case {
            route,
            content_type: ct,
            body: body.into(),
            want: Err(status),
        });
    }
    v
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

#[test]
fn load_of_mixed_requests_answers_as_the_cli() {
    let dir = tmpdir("load");
    let total: usize = std::env::var("TETHER_SERVE_LOAD")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let solve_only = std::env::var("TETHER_SERVE_MIX").is_ok_and(|v| v == "solve");
    let clients = 32;
    // `TETHER_SERVE_STORE` runs it against another store (a PostgreSQL URL).
    let store = std::env::var_os("TETHER_SERVE_STORE")
        .map_or_else(|| dir.join("jobs.sqlite"), std::path::PathBuf::from);
    let s = Server::start(&store, &["--queue", "64"], &[]);
    let mut all = cases(&dir);
    if solve_only {
        all.retain(|c| c.route.starts_with("/v1/solve") && c.want.is_ok());
    }
    let all = Arc::new(all);
    let next = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let start = Instant::now();
    let mut handles = Vec::new();
    for _ in 0..clients {
        let (all, next, base) = (Arc::clone(&all), Arc::clone(&next), s.base.clone());
        handles.push(std::thread::spawn(move || {
            let a = agent();
            let mut out = Vec::new();
            loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                if i >= total {
                    return out;
                }
                let c = &all[i % all.len()];
                let t = Instant::now();
                let (status, ct, body) = send(
                    &a,
                    "POST",
                    &format!("{base}{}", c.route),
                    Some((c.content_type, &c.body)),
                    None,
                );
                out.push((i, status, ct, body, t.elapsed().as_secs_f64()));
            }
        }));
    }
    let mut results = Vec::new();
    for h in handles {
        results.extend(h.join().unwrap());
    }
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(results.len(), total);
    let mut busy = 0;
    let mut latencies = Vec::new();
    for (i, status, ct, body, dt) in &results {
        let c = &all[i % all.len()];
        latencies.push(*dt);
        if *status == 503 {
            busy += 1;
            continue;
        }
        assert!(*status < 500, "{} → {status}: {body}", c.route);
        match &c.want {
            Ok(want) => {
                assert_eq!(*status, 200, "{}: {body}", c.route);
                assert_eq!(body, want, "{} differs from the CLI", c.route);
            }
            Err(want) => {
                assert_eq!(status, want, "{}: {body}", c.route);
                assert_eq!(ct, "application/problem+json");
            }
        }
    }
    latencies.sort_by(f64::total_cmp);
    println!(
        "load: {total} requests ({}), {clients} clients: {:.0} requests/s, p50 {:.2} ms, p99 {:.2} ms, {busy} answered 503",
        if solve_only { "solves only" } else { "mixed" },
        total as f64 / wall,
        percentile(&latencies, 0.5) * 1e3,
        percentile(&latencies, 0.99) * 1e3,
    );
    // The metrics counted every request.
    let (_, _, m) = send(&agent(), "GET", &s.url("/metrics"), None, None);
    let counted: f64 = m
        .lines()
        .filter(|l| l.starts_with("tether_http_requests_total{method=\"POST\""))
        .map(|l| l.rsplit(' ').next().unwrap().parse::<f64>().unwrap())
        .sum();
    approx::assert_relative_eq!(counted, total as f64);
}

#[test]
fn kill_9_and_restart_keeps_results_and_reruns_the_running_job() {
    let dir = tmpdir("kill");
    let store = dir.join("jobs.sqlite");
    let a = agent();
    let s = Server::start(&store, &["--workers", "1"], &[]);
    let (st, _, b) = post(
        &a,
        &s.url("/v1/jobs"),
        r#"{"kind": "pareto", "config": {"optimise": {"terms": 8}}, "points": 3}"#,
    );
    assert_eq!(st, 202, "{b}");
    let first = serde_json::from_str::<Value>(&b).unwrap()["id"]
        .as_i64()
        .unwrap();
    let before = wait_job(&a, &s, first, Duration::from_secs(60), |v| {
        v["state"] == "succeeded"
    });
    // Split into shards of about a second each (50 points of 40 terms), several of them, so
    // it is killed while it runs, in a debug or a release build.
    let points: u64 = if cfg!(debug_assertions) { 200 } else { 1000 };
    let shards = points.div_ceil(50);
    let body = json!({"kind": "pareto", "config": {"optimise": {"terms": 40}}, "points": points})
        .to_string();
    let (st, _, b) = post(&a, &s.url("/v1/jobs"), &body);
    assert_eq!(st, 202, "{b}");
    let long = serde_json::from_str::<Value>(&b).unwrap()["id"]
        .as_i64()
        .unwrap();
    wait_job(&a, &s, long, Duration::from_secs(60), |v| {
        v["state"] == "running" && v["progress"]["done"].as_u64().unwrap() >= 1
    });
    drop(s); // SIGKILL while the job runs
    let s = Server::start(&store, &["--workers", "1"], &[]);
    assert!(
        s.log()
            .iter()
            .any(|l| l.contains("1 unfinished job(s) queued again"))
            || {
                std::thread::sleep(Duration::from_millis(200));
                s.log()
                    .iter()
                    .any(|l| l.contains("1 unfinished job(s) queued again"))
            },
        "{:?}",
        s.log()
    );
    assert_eq!(get(&a, &s.url(&format!("/v1/jobs/{first}"))), before);
    let done = wait_job(&a, &s, long, Duration::from_secs(300), |v| {
        v["state"] == "succeeded"
    });
    // Progress counts shards; the shard that was running ran again.
    assert_eq!(done["progress"], json!({"done": shards, "total": shards}));
    let result = get(&a, &s.url(&format!("/v1/jobs/{long}/result")));
    assert_eq!(result["points"].as_array().unwrap().len() as u64, points);
    let list = get(&a, &s.url("/v1/jobs"));
    assert_eq!(list.as_array().unwrap().len(), 2);
}

#[test]
fn sigterm_requeues_the_running_job_for_the_next_start() {
    let dir = tmpdir("term");
    let store = dir.join("jobs.sqlite");
    let a = agent();
    let mut s = Server::start(&store, &["--workers", "1", "--grace", "0.2"], &[]);
    let (st, _, b) = post(
        &a,
        &s.url("/v1/jobs"),
        r#"{"kind": "pareto", "config": {"optimise": {"terms": 40}}, "points": 1000}"#,
    );
    assert_eq!(st, 202, "{b}");
    // Twenty shards of 50 points of about a second each: one runs past the grace period.
    let id = serde_json::from_str::<Value>(&b).unwrap()["id"]
        .as_i64()
        .unwrap();
    let before = wait_job(&a, &s, id, Duration::from_secs(60), |v| {
        v["state"] == "running" && v["progress"]["done"].as_u64().unwrap() >= 1
    })["progress"]["done"]
        .as_u64()
        .unwrap();
    let pid = s.child.id().to_string();
    let t = Instant::now();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let code = s.child.wait().unwrap();
    assert!(code.success(), "{code:?} {:?}", s.log());
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    let log = s.log();
    assert!(
        log.iter()
            .any(|l| l.contains("cancelling 0 unfinished job(s) and 1 shard(s)")),
        "{log:?}"
    );
    drop(s);
    let s = Server::start(&store, &["--workers", "1"], &[]);
    // The next start runs the shards left, the cancelled one again: wait until one more is
    // done.
    let v = wait_job(&a, &s, id, Duration::from_secs(30), |v| {
        v["state"] == "running" && v["progress"]["done"].as_u64().unwrap_or(0) > before
    });
    assert_eq!(v["kind"], "pareto");
    // Cancelled by the user this time: it stops within a second and stays cancelled.
    let asked = Instant::now();
    let (st, _, _) = send(
        &a,
        "POST",
        &s.url(&format!("/v1/jobs/{id}/cancel")),
        None,
        None,
    );
    assert_eq!(st, 202);
    wait_job(&a, &s, id, Duration::from_secs(1), |v| {
        v["state"] == "cancelled"
    });
    assert!(asked.elapsed() < Duration::from_secs(1));
}

#[test]
fn a_token_from_a_file_or_the_environment() {
    let dir = tmpdir("token");
    let file = dir.join("token");
    std::fs::write(&file, "file-token\n").unwrap();
    let a = agent();
    for (args, env, token) in [
        (
            vec!["--token-file", file.to_str().unwrap()],
            vec![],
            "file-token",
        ),
        (vec![], vec![("TETHER_OPT_TOKEN", "env-token")], "env-token"),
    ] {
        let s = Server::start(&dir.join("jobs.sqlite"), &args, &env);
        let url = s.url("/v1/solve");
        let (st, _, b) = send(&a, "POST", &url, Some(("application/json", SMALL)), None);
        assert_eq!(st, 401, "{b}");
        let (st, _, _) = send(
            &a,
            "POST",
            &url,
            Some(("application/json", SMALL)),
            Some("nope"),
        );
        assert_eq!(st, 401);
        let (st, ct, b) = send(
            &a,
            "POST",
            &url,
            Some(("application/json", SMALL)),
            Some(token),
        );
        assert_eq!(st, 200, "{b}");
        assert_eq!(ct, "application/json");
        let (st, _, _) = send(&a, "GET", &s.url("/livez"), None, None);
        assert_eq!(st, 200);
    }
}

#[test]
fn a_body_over_the_limit_is_413() {
    let dir = tmpdir("limit");
    let s = Server::start(&dir.join("jobs.sqlite"), &["--body-limit", "1000"], &[]);
    let big = format!(r#"{{"x": "{}"}}"#, "a".repeat(5000));
    let (st, ct, _) = post(&agent(), &s.url("/v1/solve"), &big);
    assert_eq!(st, 413);
    assert_eq!(ct, "application/problem+json");
}

/// A raw connection to the server: what it answers to `sent` (then nothing more), read until
/// it closes or `within` passes; and how long that took.
fn raw(s: &Server, sent: &[u8], within: Duration) -> (String, Duration) {
    use std::io::{Read, Write};
    let addr = s.base.trim_start_matches("http://");
    let mut c = std::net::TcpStream::connect(addr).unwrap();
    c.set_read_timeout(Some(within)).unwrap();
    let t = Instant::now();
    c.write_all(sent).unwrap();
    let mut got = Vec::new();
    let _ = c.read_to_end(&mut got);
    (String::from_utf8_lossy(&got).into_owned(), t.elapsed())
}

/// The status and the problem of a raw HTTP answer.
fn problem_of(answer: &str) -> (u16, Value) {
    let status = answer
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no status in {answer:?}"));
    let (head, body) = answer.split_once("\r\n\r\n").unwrap();
    assert!(
        head.to_ascii_lowercase()
            .contains("content-type: application/problem+json"),
        "{head}"
    );
    let p: Value = serde_json::from_str(body).unwrap();
    assert_eq!(p["status"], json!(status));
    assert!(!p["detail"].as_str().unwrap().is_empty());
    (status, p)
}

#[test]
fn slow_heads_and_bodies_are_408_and_a_long_query_is_414_as_problems() {
    let dir = tmpdir("slow");
    let s = Server::start(
        &dir.join("jobs.sqlite"),
        &["--header-timeout", "1", "--body-timeout", "1"],
        &[],
    );
    // Unfinished headers: 408 once the header timeout passes, then the connection closes.
    let (a, took) = raw(
        &s,
        b"GET /livez HTTP/1.1\r\nHost: x\r\n",
        Duration::from_secs(10),
    );
    assert_eq!(problem_of(&a).0, 408, "{a}");
    assert!(
        took >= Duration::from_millis(900) && took < Duration::from_secs(5),
        "{took:?}"
    );
    // A body that stops short of its length: 408 once the body timeout passes.
    let head = "POST /v1/simulate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                Content-Length: 100\r\n\r\n{\"system\":";
    let (a, took) = raw(&s, head.as_bytes(), Duration::from_secs(10));
    let (status, p) = problem_of(&a);
    assert_eq!(status, 408, "{a}");
    assert!(p["detail"].as_str().unwrap().contains("body"), "{p}");
    assert!(took < Duration::from_secs(5), "{took:?}");
    // A query string of 100 kB: 414 with a problem, not an empty body.
    let q = format!(
        "GET /v1/jobs?x={} HTTP/1.1\r\nHost: x\r\n\r\n",
        "a".repeat(100_000)
    );
    let (a, _) = raw(&s, q.as_bytes(), Duration::from_secs(10));
    assert_eq!(problem_of(&a).0, 414, "{a}");
    // The server answers as before.
    let (st, _, _) = send(&agent(), "GET", &s.url("/livez"), None, None);
    assert_eq!(st, 200);
}

#[test]
fn connections_past_the_limit_are_503_and_held_ones_are_released() {
    use std::io::Write;
    let dir = tmpdir("conns");
    let s = Server::start(
        &dir.join("jobs.sqlite"),
        &["--max-connections", "8", "--header-timeout", "2"],
        &[],
    );
    let addr = s.base.trim_start_matches("http://").to_string();
    // 8 connections that never finish their heads hold the limit...
    let held: Vec<std::net::TcpStream> = (0..8)
        .map(|_| {
            let mut c = std::net::TcpStream::connect(&addr).unwrap();
            c.write_all(b"GET /livez HTTP/1.1\r\n").unwrap();
            c
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // ... so the next ones are refused at once with a problem.
    for _ in 0..20 {
        let (a, took) = raw(
            &s,
            b"GET /livez HTTP/1.1\r\nHost: x\r\n\r\n",
            Duration::from_secs(5),
        );
        assert_eq!(problem_of(&a).0, 503, "{a}");
        assert!(took < Duration::from_secs(1), "{took:?}");
    }
    // The held ones are answered 408 and closed within the header timeout; then the server
    // serves again.
    let t = Instant::now();
    for mut c in held {
        use std::io::Read;
        c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let mut got = String::new();
        let _ = c.read_to_string(&mut got);
        assert_eq!(problem_of(&got).0, 408, "{got}");
    }
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    // A held connection is counted until the server sees the client close it after its 408,
    // a moment after the client read it: a request in that moment is still refused, and
    // counted with the 20 above.
    let mut refused = 0;
    let t = Instant::now();
    loop {
        let (st, _, _) = send(&agent(), "GET", &s.url("/livez"), None, None);
        if st == 200 {
            break;
        }
        assert_eq!(st, 503);
        refused += 1;
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "still refused after {refused} tries"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let m = send(&agent(), "GET", &s.url("/metrics"), None, None).2;
    let line = format!(
        "tether_http_requests_total{{method=\"-\",route=\"connection\",status=\"503\"}} {}",
        20 + refused
    );
    assert!(m.contains(&line), "{line} not in {m}");
}

#[test]
fn a_simulation_job_too_large_to_keep_is_refused_and_the_figure_is_the_clis() {
    let dir = tmpdir("bounded");
    let s = Server::start(&dir.join("jobs.sqlite"), &[], &[]);
    let a = agent();
    let (st, ct, b) = post(
        &a,
        &s.url("/v1/jobs"),
        r#"{"kind":"simulate","config":{"simulation":{"output_step_s":5e-5}}}"#,
    );
    assert_eq!(st, 422, "{b}");
    assert_eq!(ct, "application/problem+json");
    let p: Value = serde_json::from_str(&b).unwrap();
    assert_eq!(p["errors"][0]["path"], "config.simulation.output_step_s");
    assert!(get(&a, &s.url("/v1/jobs")).as_array().unwrap().is_empty());
    // The figure the service draws is the one `tether-opt solve --plot` writes.
    let cfg = dir.join("small.json");
    std::fs::write(&cfg, r#"{"optimise": {"terms": 8}}"#).unwrap();
    let svg = dir.join("small.svg");
    cli(&[
        "solve",
        cfg.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let (st, ct, b) = post(
        &a,
        &s.url("/v1/solve?plot=svg"),
        r#"{"optimise": {"terms": 8}}"#,
    );
    assert_eq!(st, 200, "{b}");
    assert_eq!(ct, "image/svg+xml");
    assert_eq!(b, std::fs::read_to_string(&svg).unwrap());
}

#[test]
fn a_keep_alive_connection_is_closed_when_its_next_head_stalls() {
    let dir = tmpdir("keepalive");
    let s = Server::start(&dir.join("jobs.sqlite"), &["--header-timeout", "1"], &[]);
    // One whole request, then the start of another that never ends.
    let sent = b"GET /livez HTTP/1.1\r\nHost: x\r\n\r\nGET /livez HTTP/1.1\r\nHost: x\r\n";
    let (a, took) = raw(&s, sent, Duration::from_secs(10));
    assert!(a.starts_with("HTTP/1.1 200"), "{a}");
    assert_eq!(a.matches("HTTP/1.1 ").count(), 1, "{a}");
    assert!(took < Duration::from_secs(5), "held {took:?}");
    // A later request on a connection gets the request-line limit as a problem too.
    let long = format!(
        "GET /livez HTTP/1.1\r\nHost: x\r\n\r\nGET /v1/jobs?x={} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
        "a".repeat(20_000)
    );
    let (a, _) = raw(&s, long.as_bytes(), Duration::from_secs(10));
    let second = &a[a.rfind("HTTP/1.1 ").unwrap()..];
    assert_eq!(problem_of(second).0, 414, "{a}");
}

/// `--store` takes a PostgreSQL URL too, else `TETHER_OPT_STORE`: a URL that does not read is
/// invalid input (exit 2) named without its password, an unreachable database a failed start
/// (exit 1), an empty variable exit 2; the flag wins over the variable.
#[test]
fn the_store_from_the_flag_or_the_environment() {
    let run = |args: &[&str], store_env: Option<&str>| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_tether-opt"));
        cmd.args(["serve", "--addr", "127.0.0.1:0"]).args(args);
        match store_env {
            Some(v) => cmd.env("TETHER_OPT_STORE", v),
            None => cmd.env_remove("TETHER_OPT_STORE"),
        };
        let out = cmd.stdin(Stdio::null()).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let bad = "postgres://u:secret@127.0.0.1:1/db?sslmode=bogus";
    let (code, err) = run(&[], Some(bad));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("postgres://u:***@127.0.0.1:1/db") && !err.contains("secret"),
        "{err}"
    );
    let (code, err) = run(
        &["--store", "postgres://u:secret@127.0.0.1:1/db"],
        Some(bad),
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("no connection") && !err.contains("secret"),
        "{err}"
    );
    let (code, err) = run(&[], Some(" "));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("TETHER_OPT_STORE is empty"), "{err}");
}
