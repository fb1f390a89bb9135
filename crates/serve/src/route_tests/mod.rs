//! In-process tests of every route (`tower::ServiceExt::oneshot` on the router): answers equal
//! to the library's (hence the CLI's) JSON, every problem status, auth, jobs with progress and
//! cancellation, the queue limit, the time limit and metrics here; the OpenAPI document and
//! the page, results and the store, replicas and split jobs in the modules below.
#![allow(clippy::unwrap_used)]

use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::http::{header, Method, Request, StatusCode};
use axum::Router;
use serde_json::{json, Value};
use tower::ServiceExt as _;

use crate::kinds::cli_json;
use crate::options::{Limits, Options};
use crate::routes::{router, ROUTES};
use crate::sqlite::SqliteStore;
use crate::state::App;
use crate::store::{JobStore as _, State, Transition};

fn settings() -> Limits {
    Limits {
        grace: Duration::from_secs(1),
        ..Limits::DEFAULT
    }
}

/// A stand-in for the CLI's figure: known text from the solve it is given.
fn test_figure(cfg: &tether_api::Config, r: &tether_api::SolveResponse) -> Result<String, String> {
    Ok(format!(
        "<svg>{} {}</svg>",
        cfg.system.tug_mass_kg,
        serde_json::to_value(r).unwrap()["thrust_n"]
    ))
}

fn options(workers: usize, queue: usize, token: Option<&str>, s: Limits) -> Options {
    Options {
        addr: "127.0.0.1:0".parse().unwrap(),
        workers: workers.try_into().unwrap(),
        queue: queue.try_into().unwrap(),
        store: crate::options::StoreAt::Sqlite("unused".into()),
        token: token.map(|t| t.as_bytes().to_vec()),
        limits: s,
        solve_figure: test_figure,
        log: |_| {},
    }
}

fn app_on(store: Arc<SqliteStore>, o: &Options) -> Arc<App> {
    App::start(store, o).unwrap()
}

fn app_with(workers: usize, queue: usize, token: Option<&str>, s: Limits) -> Arc<App> {
    app_on(
        Arc::new(SqliteStore::memory().unwrap()),
        &options(workers, queue, token, s),
    )
}

fn app() -> Arc<App> {
    app_with(2, 16, None, settings())
}

struct Answer {
    status: StatusCode,
    content_type: String,
    headers: axum::http::HeaderMap,
    body: String,
}

impl Answer {
    fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap()
    }
}

async fn call(r: &Router, method: Method, uri: &str, body: Option<&str>) -> Answer {
    call_with(r, method, uri, body, &[]).await
}

async fn call_with(
    r: &Router,
    method: Method,
    uri: &str,
    body: Option<&str>,
    extra: &[(&str, &str)],
) -> Answer {
    let mut b = Request::builder().method(method).uri(uri);
    if body.is_some() {
        b = b.header(header::CONTENT_TYPE, "application/json");
    }
    for (k, v) in extra {
        b = b.header(*k, *v);
    }
    let req = b
        .body(body.map_or_else(Body::empty, |s| Body::from(s.to_string())))
        .unwrap();
    let resp = r.clone().oneshot(req).await.unwrap();
    let status = resp.status();
    let headers = resp.headers().clone();
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let bytes = axum::body::to_bytes(resp.into_body(), usize::MAX)
        .await
        .unwrap();
    Answer {
        status,
        content_type,
        headers,
        body: String::from_utf8(bytes.to_vec()).unwrap(),
    }
}

fn assert_problem(a: &Answer, status: StatusCode) -> Value {
    assert_eq!(a.status, status, "{}", a.body);
    assert_eq!(a.content_type, "application/problem+json");
    let p = a.json();
    assert_eq!(p["status"], json!(status.as_u16()));
    assert!(p["type"].as_str().unwrap().starts_with("/problems/"));
    assert!(!p["title"].as_str().unwrap().is_empty());
    assert!(!p["detail"].as_str().unwrap().is_empty());
    p
}

const SMALL: &str = r#"{"optimise": {"terms": 8}}"#;

#[tokio::test]
async fn solve_answers_the_libraries_json() {
    let r = router(app());
    let a = call(&r, Method::POST, "/v1/solve", Some(SMALL)).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.body);
    assert_eq!(a.content_type, "application/json");
    let cfg = tether_api::Config::from_bytes(SMALL.as_bytes()).unwrap();
    let want = cli_json(&tether_api::solve("request", &cfg, &tether_api::Silent).unwrap()).unwrap();
    assert_eq!(a.body, want);
    // The name is the caller's.
    let a = call(&r, Method::POST, "/v1/solve?name=mine", Some(SMALL)).await;
    assert_eq!(a.json()["config"], json!("mine"));
}

#[tokio::test]
async fn simulate_and_verify_answer_the_libraries_json() {
    let r = router(app());
    let doc = tether_api::Document::from_bytes(b"{}").unwrap();
    let a = call(&r, Method::POST, "/v1/simulate", Some("{}")).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.body);
    assert_eq!(
        a.body,
        cli_json(&tether_api::simulate("request", &doc).unwrap()).unwrap()
    );
    // A solve result verifies.
    let solved = call(&r, Method::POST, "/v1/solve", Some(SMALL)).await;
    let a = call(&r, Method::POST, "/v1/verify", Some(&solved.body)).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.body);
    assert_eq!(a.json()["ok"], json!(true));
    let doc = tether_api::Document::from_bytes(solved.body.as_bytes()).unwrap();
    let want = tether_api::verify("request", &doc, &tether_api::Silent).unwrap();
    assert_eq!(a.body, cli_json(&want).unwrap());
}

#[tokio::test]
async fn solve_draws_the_clis_figure_as_svg() {
    let r = router(app());
    let a = call(&r, Method::POST, "/v1/solve?plot=svg", Some(SMALL)).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.body);
    assert_eq!(a.content_type, "image/svg+xml");
    let cfg = tether_api::Config::from_bytes(SMALL.as_bytes()).unwrap();
    let res = tether_api::solve("request", &cfg, &tether_api::Silent).unwrap();
    let want = test_figure(&cfg, &res).unwrap();
    assert_eq!(a.body, want);
    assert_problem(
        &call(&r, Method::POST, "/v1/solve?plot=png", Some(SMALL)).await,
        StatusCode::BAD_REQUEST,
    );
}

#[tokio::test]
async fn invalid_configs_are_422_with_each_path() {
    let r = router(app());
    let a = call(
        &r,
        Method::POST,
        "/v1/solve",
        Some(r#"{"system": {"tug_mass_kg": -1}}"#),
    )
    .await;
    let p = assert_problem(&a, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(p["errors"][0]["path"], json!("system.tug_mass_kg"));
    // Strict parsing: duplicate keys, trailing text, not an object, unknown keys.
    for (body, path) in [
        (
            r#"{"system": {"thrust_n": 1, "thrust_n": 2}}"#,
            "system.thrust_n",
        ),
        (r#"{"system": {}} trailing"#, ""),
        ("[1]", ""),
        (r#"{"sytem": {}}"#, "sytem"),
        (r#"{"optimise": {"terms": "x"}}"#, "optimise.terms"),
    ] {
        for route in ["/v1/solve", "/v1/simulate", "/v1/verify"] {
            let a = call(&r, Method::POST, route, Some(body)).await;
            let p = assert_problem(&a, StatusCode::UNPROCESSABLE_ENTITY);
            assert_eq!(
                p["errors"][0]["path"],
                json!(path),
                "{route} {body}: {}",
                a.body
            );
        }
    }
    // Not UTF-8.
    let req = Request::post("/v1/solve")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(vec![b'{', 0xff, b'}']))
        .unwrap();
    let resp = r.clone().oneshot(req).await.unwrap();
    assert_eq!(resp.status(), StatusCode::UNPROCESSABLE_ENTITY);
}

#[tokio::test]
async fn wrong_type_large_body_unknown_route() {
    let mut s = settings();
    s.body_limit = 1000;
    let r = router(app_with(1, 4, None, s));
    let a = call_with(
        &r,
        Method::POST,
        "/v1/solve",
        None,
        &[("content-type", "text/plain")],
    )
    .await;
    assert_problem(&a, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    let a = call_with(&r, Method::POST, "/v1/solve", None, &[]).await;
    assert_problem(&a, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    let big = format!(r#"{{"system": {{}}, "x": "{}"}}"#, "a".repeat(2000));
    assert_problem(
        &call(&r, Method::POST, "/v1/solve", Some(&big)).await,
        StatusCode::PAYLOAD_TOO_LARGE,
    );
    // (A request built here declares no length: the limit cuts the body as it is read.)
    let a = call_with(
        &r,
        Method::POST,
        "/v1/simulate",
        Some("{}"),
        &[("content-length", "5000")],
    )
    .await;
    assert_problem(&a, StatusCode::PAYLOAD_TOO_LARGE);
    assert_problem(
        &call(&r, Method::GET, "/nowhere", None).await,
        StatusCode::NOT_FOUND,
    );
    let a = call(&r, Method::GET, "/v1/solve", None).await;
    assert_problem(&a, StatusCode::METHOD_NOT_ALLOWED);
    assert!(a.headers.contains_key(header::ALLOW));
    assert_problem(
        &call(&r, Method::GET, "/v1/jobs/x", None).await,
        StatusCode::NOT_FOUND,
    );
    assert_problem(
        &call(&r, Method::GET, "/v1/jobs/99", None).await,
        StatusCode::NOT_FOUND,
    );
}

#[tokio::test]
async fn a_token_guards_every_v1_route() {
    let r = router(app_with(1, 4, Some("s3cret"), settings()));
    for route in ROUTES.iter().filter(|r| r.v1) {
        let method = Method::from_bytes(route.method.to_uppercase().as_bytes()).unwrap();
        let uri = route.path.replace("{id}", "1");
        let a = call(&r, method.clone(), &uri, Some("{}")).await;
        let p = assert_problem(&a, StatusCode::UNAUTHORIZED);
        assert!(p["detail"].as_str().unwrap().contains("Bearer"));
        assert!(a.headers[header::WWW_AUTHENTICATE]
            .to_str()
            .unwrap()
            .starts_with("Bearer"));
        let a = call_with(
            &r,
            method,
            &uri,
            Some("{}"),
            &[("authorization", "Bearer wrong")],
        )
        .await;
        assert_problem(&a, StatusCode::UNAUTHORIZED);
    }
    let a = call_with(
        &r,
        Method::POST,
        "/v1/solve",
        Some(SMALL),
        &[("authorization", "Bearer s3cret")],
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.body);
    let a = call_with(
        &r,
        Method::POST,
        "/v1/solve",
        Some(SMALL),
        &[("authorization", "bearer s3cret")],
    )
    .await;
    assert_eq!(
        a.status,
        StatusCode::OK,
        "the scheme is case-insensitive: {}",
        a.body
    );
    // Health, metrics, the page and the document stay open.
    for path in ["/livez", "/readyz", "/metrics", "/openapi.json", "/"] {
        assert_eq!(
            call(&r, Method::GET, path, None).await.status,
            StatusCode::OK,
            "{path}"
        );
    }
    assert!(crate::auth::token_matches(b"abc", b"abc"));
    assert!(!crate::auth::token_matches(b"abc", b"abd"));
    assert!(!crate::auth::token_matches(b"abc", b"ab"));
}

async fn wait_for(r: &Router, id: i64, within: Duration, done: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let a = call(r, Method::GET, &format!("/v1/jobs/{id}"), None).await;
        assert_eq!(a.status, StatusCode::OK, "{}", a.body);
        let v = a.json();
        if done(&v) {
            return v;
        }
        assert!(
            start.elapsed() < within,
            "job {id} still {v} after {within:?}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn state_is(s: &'static str) -> impl Fn(&Value) -> bool {
    move |v: &Value| v["state"] == json!(s)
}

#[tokio::test]
async fn a_job_runs_reports_and_keeps_the_clis_result() {
    let r = router(app());
    let a = call(
        &r,
        Method::POST,
        "/v1/jobs",
        Some(r#"{"kind": "pareto", "config": {"optimise": {"terms": 8}}, "points": 4}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let id = a.json()["id"].as_i64().unwrap();
    assert_eq!(a.headers[header::LOCATION], format!("/v1/jobs/{id}"));
    let v = wait_for(&r, id, Duration::from_secs(60), state_is("succeeded")).await;
    // Progress counts shards: 4 points are one shard.
    assert_eq!(v["progress"], json!({"done": 1, "total": 1}));
    let cfg = tether_api::Config::from_bytes(br#"{"optimise": {"terms": 8}}"#).unwrap();
    let want = tether_api::pareto(&format!("job-{id}"), &cfg, 4, &tether_api::Silent).unwrap();
    let result = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(result.status, StatusCode::OK);
    assert_eq!(result.content_type, "application/json");
    // Exactly the CLI's JSON, whose size the job reports.
    assert_eq!(result.body, cli_json(&want).unwrap());
    assert_eq!(v["result_bytes"], json!(result.body.len()));
    // Every kind runs.
    let feedforward: Value = serde_json::from_str(include_str!(
        "../../../../configs/verify-feedforward-f100.json"
    ))
    .unwrap();
    for kind in crate::kinds::names() {
        let config = match kind {
            "verify" => feedforward.clone(),
            "dispersion" => json!({"dispersion": {"samples": 8, "parameters":
                {"tug_position_m": {"uniform": [20, 26]}}}}),
            _ => json!({"optimise": {"terms": 6}}),
        };
        let body = json!({"kind": kind, "config": config});
        let a = call(&r, Method::POST, "/v1/jobs", Some(&body.to_string())).await;
        assert_eq!(a.status, StatusCode::ACCEPTED, "{kind}: {}", a.body);
        let id = a.json()["id"].as_i64().unwrap();
        let v = wait_for(&r, id, Duration::from_secs(60), state_is("succeeded")).await;
        let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
        assert_eq!(v["result_bytes"], json!(got.body.len()), "{kind}");
        if kind != "dispersion" {
            // (A dispersion summary names no config.)
            assert_eq!(got.json()["config"], json!(format!("job-{id}")), "{kind}");
        }
        if kind == "dispersion" {
            let cfg = tether_api::Config::from_value(config).unwrap();
            let opts = tether_api::DispersionOptions::default();
            let run = tether_api::dispersion_run(&cfg, &opts, &tether_api::Silent).unwrap();
            let want = tether_api::dispersion_summary(&run);
            let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
            assert_eq!(got.json(), serde_json::to_value(&want).unwrap());
        }
    }
    let list = call(&r, Method::GET, "/v1/jobs", None).await.json();
    assert_eq!(
        list.as_array().unwrap().len(),
        1 + crate::kinds::KINDS.len()
    );
    assert_eq!(list[0]["id"].as_i64().unwrap(), id_max(&list));
    // A finished job stays as it is when cancelled.
    let a = call(&r, Method::POST, &format!("/v1/jobs/{id}/cancel"), None).await;
    assert_eq!(a.json()["state"], json!("succeeded"));
}

/// The job kinds carry feedback laws: a `simulate` job of the shipped feedback config keeps
/// its control record, a `solve` job designs the gains of a `tension_feedback` law, and a
/// `dispersion` job disperses one; each result is exactly the library's JSON.
#[tokio::test]
async fn jobs_carry_feedback_simulate_solve_and_dispersion() {
    let r = router(app());
    let law: Value =
        serde_json::from_str(include_str!("../../../../configs/feedback-law8-f100.json")).unwrap();
    let mut design = law.clone();
    design["optimise"] = json!({"model": "viscoelastic", "thrust_n": 100,
        "scenarios": [{"name": "a", "tug_position_m": 20}],
        "law": law["law"].clone(),
        "feedback": {"search": {"max_generations": 2, "restarts": 0}}});
    let mut dispersed = law.clone();
    dispersed["dispersion"] = json!({"samples": 4, "parameters":
        {"tug_position_m": {"uniform": [20, 26]}}});
    for (kind, config) in [
        ("simulate", law),
        ("solve", design),
        ("dispersion", dispersed),
    ] {
        let body = json!({"kind": kind, "config": config});
        let a = call(&r, Method::POST, "/v1/jobs", Some(&body.to_string())).await;
        assert_eq!(a.status, StatusCode::ACCEPTED, "{kind}: {}", a.body);
        let id = a.json()["id"].as_i64().unwrap();
        wait_for(&r, id, Duration::from_secs(120), state_is("succeeded")).await;
        let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
        let name = format!("job-{id}");
        let want = match kind {
            "simulate" => {
                let doc = tether_api::Document::from_value(config).unwrap();
                let v = serde_json::to_value(tether_api::simulate(&name, &doc).unwrap()).unwrap();
                let samples = v["control"]["samples"].as_array();
                assert!(samples.is_some_and(|s| !s.is_empty()), "{v}");
                v
            }
            "solve" => {
                let cfg = tether_api::Config::from_value(config).unwrap();
                let s = tether_api::solve(&name, &cfg, &tether_api::Silent).unwrap();
                let v = serde_json::to_value(s).unwrap();
                assert_eq!(v["law"]["family"], json!("tension_feedback"), "{v}");
                v
            }
            _ => {
                let cfg = tether_api::Config::from_value(config).unwrap();
                let opts = tether_api::DispersionOptions::default();
                let run = tether_api::dispersion_run(&cfg, &opts, &tether_api::Silent).unwrap();
                serde_json::to_value(tether_api::dispersion_summary(&run)).unwrap()
            }
        };
        assert_eq!(got.json(), want, "{kind}");
    }
}

fn id_max(list: &Value) -> i64 {
    list.as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_i64().unwrap())
        .max()
        .unwrap()
}

#[tokio::test]
async fn invalid_jobs_are_422_with_their_paths() {
    let r = router(app());
    for (body, path) in [
        (
            r#"{"kind": "pareto", "config": {"system": {"tug_mass_kg": 0}}}"#,
            "config.system.tug_mass_kg",
        ),
        (r#"{"kind": "fly"}"#, "kind"),
        (r#"{"config": {}}"#, "kind"),
        (r#"{"kind": "pareto", "points": 1}"#, "points"),
        (r#"{"kind": "pareto", "points": -3}"#, "points"),
        (r#"{"kind": "solve", "points": 5}"#, "points"),
        (r#"{"kind": "solve", "config": 3}"#, "config"),
        (r#"{"kind": "solve", "extra": 3}"#, "extra"),
        (
            r#"{"kind": "solve", "config": {"optimise": {"model": "elastic"}}}"#,
            "config.optimise.model",
        ),
        // A law plan goes to simulate alone; the other kinds refuse it before it is queued.
        (
            r#"{"kind": "solve", "config": {"law_plan": {"thrust_n": 90}}}"#,
            "config.law_plan",
        ),
        (
            r#"{"kind": "verify", "config": {"law_plan": {"thrust_n": 90}}}"#,
            "config.law_plan",
        ),
        (
            r#"{"kind": "simulate", "config": {"law_plan": {"initial_length_m": 9}}}"#,
            "config.law_plan.initial_length_m",
        ),
    ] {
        let a = call(&r, Method::POST, "/v1/jobs", Some(body)).await;
        let p = assert_problem(&a, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(p["errors"][0]["path"], json!(path), "{body}: {}", a.body);
    }
    assert!(call(&r, Method::GET, "/v1/jobs", None)
        .await
        .json()
        .as_array()
        .unwrap()
        .is_empty());
}

/// Twenty shards of 50 points of 40 terms, about a second each: a worker stays on one long
/// enough for the checks between two of them.
const LONG: &str = r#"{"kind": "pareto", "config": {"optimise": {"terms": 40}}, "points": 1000}"#;

#[tokio::test]
async fn a_full_queue_answers_503_and_cancelled_jobs_stop_within_a_second() {
    let r = router(app_with(1, 1, None, settings()));
    let a = call(&r, Method::POST, "/v1/jobs", Some(LONG)).await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let running = a.json()["id"].as_i64().unwrap();
    wait_for(&r, running, Duration::from_secs(10), |v| {
        v["state"] == json!("running") && v["progress"]["done"].as_u64().unwrap() > 0
    })
    .await;
    // The worker goes on to the job's next shard unless a task waits: the next job is posted
    // once it has claimed that shard, not in the moment between a commit and the claim (when
    // it would take the new job's task and leave the queue empty).
    let start = Instant::now();
    while metric(
        &call(&r, Method::GET, "/metrics", None).await.body,
        "tether_claims_total",
    ) < 2
    {
        assert!(start.elapsed() < Duration::from_secs(10), "no second shard");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let a = call(&r, Method::POST, "/v1/jobs", Some(LONG)).await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let queued = a.json()["id"].as_i64().unwrap();
    // Worker busy, queue full: jobs and synchronous requests are refused, readyz says so.
    for (route, body) in [("/v1/jobs", LONG), ("/v1/solve", SMALL)] {
        let a = call(&r, Method::POST, route, Some(body)).await;
        assert_problem(&a, StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(a.headers[header::RETRY_AFTER], "1");
    }
    assert_problem(
        &call(&r, Method::GET, "/readyz", None).await,
        StatusCode::SERVICE_UNAVAILABLE,
    );
    let m = call(&r, Method::GET, "/metrics", None).await.body;
    assert!(m.contains("tether_queue_depth 1\n"), "{m}");
    assert!(m.contains("tether_jobs{state=\"running\"} 1\n"), "{m}");
    // Cancel the queued one, then the running one: it stops within a second.
    let a = call(&r, Method::POST, &format!("/v1/jobs/{queued}/cancel"), None).await;
    assert_eq!(a.status, StatusCode::ACCEPTED);
    assert_eq!(a.json()["state"], json!("cancelled"));
    let asked = Instant::now();
    let a = call(
        &r,
        Method::POST,
        &format!("/v1/jobs/{running}/cancel"),
        None,
    )
    .await;
    assert_eq!(a.status, StatusCode::ACCEPTED);
    let v = wait_for(&r, running, Duration::from_secs(1), state_is("cancelled")).await;
    assert!(asked.elapsed() < Duration::from_secs(1));
    let (done, total) = (
        v["progress"]["done"].as_u64().unwrap(),
        v["progress"]["total"].as_u64().unwrap(),
    );
    assert!(done > 0 && done < total, "{v}");
    assert!(v.get("result_bytes").is_none());
    // Its running shard stops at its next check: the worker is free within the second.
    while metric(
        &call(&r, Method::GET, "/metrics", None).await.body,
        "tether_workers_busy",
    ) > 0
    {
        assert!(
            asked.elapsed() < Duration::from_secs(1),
            "the worker is still busy"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // The queued job never ran.
    assert_eq!(
        call(&r, Method::GET, &format!("/v1/jobs/{queued}"), None)
            .await
            .json()["progress"]["done"],
        json!(0)
    );
    assert_eq!(
        call(&r, Method::POST, "/v1/solve", Some(SMALL))
            .await
            .status,
        StatusCode::OK
    );
    assert_eq!(
        call(&r, Method::GET, "/readyz", None).await.status,
        StatusCode::OK
    );
}

#[tokio::test]
async fn past_the_time_limit_is_504() {
    let mut s = settings();
    s.time_limit = Duration::from_millis(1);
    let r = router(app_with(1, 4, None, s));
    // A solve of the schema's most terms takes about half a second optimised, so it is
    // hundreds of times past the limit on any machine; a simulation of the default config
    // once finished inside the millisecond. The solve watches its observer, so the worker
    // stops soon after the 504.
    let a = call(
        &r,
        Method::POST,
        "/v1/solve",
        Some(r#"{"optimise": {"terms": 120}}"#),
    )
    .await;
    let p = assert_problem(&a, StatusCode::GATEWAY_TIMEOUT);
    assert!(p["detail"].as_str().unwrap().contains("time limit"), "{p}");
}

#[tokio::test]
async fn health_and_metrics() {
    let r = router(app());
    let a = call(&r, Method::GET, "/livez", None).await;
    assert_eq!(a.status, StatusCode::OK);
    assert_eq!(a.json()["status"], json!("ok"));
    assert_eq!(
        call(&r, Method::GET, "/readyz", None).await.status,
        StatusCode::OK
    );
    call(&r, Method::POST, "/v1/solve", Some(SMALL)).await;
    call(&r, Method::POST, "/v1/solve", Some("{")).await;
    let a = call(&r, Method::GET, "/metrics", None).await;
    assert!(a.content_type.starts_with("text/plain; version=0.0.4"));
    let m = a.body;
    for line in [
        "tether_http_requests_total{method=\"POST\",route=\"/v1/solve\",status=\"200\"} 1",
        "tether_http_requests_total{method=\"POST\",route=\"/v1/solve\",status=\"422\"} 1",
        "tether_http_request_duration_seconds_count{method=\"POST\",route=\"/v1/solve\"} 2",
        "tether_http_request_duration_seconds_bucket{method=\"POST\",route=\"/v1/solve\",le=\"+Inf\"} 2",
        "tether_queue_capacity 16",
        "tether_workers 2",
        "tether_jobs{state=\"queued\"} 0",
    ] {
        assert!(m.contains(line), "{line} not in\n{m}");
    }
    // Every sample line is `name{labels} value` with a number.
    for l in m.lines().filter(|l| !l.starts_with('#')) {
        let v = l.rsplit(' ').next().unwrap();
        assert!(v.parse::<f64>().is_ok(), "{l}");
    }
}

#[tokio::test]
async fn a_job_without_config_runs_table_1_as_the_schema_says() {
    let r = router(app());
    let doc = call(&r, Method::GET, "/openapi.json", None).await.json();
    let schema =
        &doc["paths"]["/v1/jobs"]["post"]["requestBody"]["content"]["application/json"]["schema"];
    assert_eq!(schema["required"], json!(["kind"]));
    assert_eq!(schema["properties"]["config"]["default"], json!({}));
    let mut results = Vec::new();
    for body in [
        r#"{"kind": "simulate"}"#,
        r#"{"kind": "simulate", "config": {}}"#,
    ] {
        let a = call(&r, Method::POST, "/v1/jobs", Some(body)).await;
        assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
        let id = a.json()["id"].as_i64().unwrap();
        wait_for(&r, id, Duration::from_secs(30), state_is("succeeded")).await;
        let mut v = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None)
            .await
            .json();
        v["config"] = json!("job");
        results.push(v);
    }
    assert_eq!(results[0], results[1]);
}

#[tokio::test]
async fn a_request_line_past_the_limit_is_414_as_a_problem() {
    let r = router(app());
    let max = Limits::DEFAULT.max_uri_bytes;
    // "/v1/jobs?x=" is 11 bytes: the longest allowed line passes, one byte more does not.
    let ok = format!("/v1/jobs?x={}", "a".repeat(max - 11));
    assert_eq!(
        call(&r, Method::GET, &ok, None).await.status,
        StatusCode::OK
    );
    let long = format!("/v1/jobs?x={}", "a".repeat(max - 10));
    let p = assert_problem(
        &call(&r, Method::GET, &long, None).await,
        StatusCode::URI_TOO_LONG,
    );
    assert!(
        p["detail"].as_str().unwrap().contains(&max.to_string()),
        "{p}"
    );
}

fn metric(text: &str, name: &str) -> u64 {
    text.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {text}"))
}

mod page;
mod replicas;
mod results;
mod shards;
