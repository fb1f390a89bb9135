//! Jobs and the store: a failing job's problem and a broken store's readiness, the result
//! limit at submission and at run, results of several chunks streamed back whole, deletion and
//! paging, retention by count and by age.

use super::*;

#[tokio::test]
async fn a_failing_job_keeps_its_problem_and_a_broken_store_is_not_ready() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let app = app_on(Arc::clone(&store), &options(2, 16, None, settings()));
    let r = router(Arc::clone(&app));
    // Reads at submission, fails when run: verify needs a law.
    let a = call(
        &r,
        Method::POST,
        "/v1/jobs",
        Some(r#"{"kind": "verify", "config": {}}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let id = a.json()["id"].as_i64().unwrap();
    let v = wait_for(&r, id, Duration::from_secs(30), state_is("failed")).await;
    assert_eq!(v["error"]["status"], json!(422));
    assert_eq!(v["error"]["errors"][0]["path"], json!("law"));
    assert!(v.get("result_bytes").is_none());
    // Without its table the store does not answer: not ready, and job routes say 503.
    store.execute("DROP TABLE jobs").unwrap();
    let a = call(&r, Method::GET, "/readyz", None).await;
    let p = assert_problem(&a, StatusCode::SERVICE_UNAVAILABLE);
    assert!(p["detail"].as_str().unwrap().contains("store"), "{p}");
    assert_eq!(
        call(&r, Method::GET, "/livez", None).await.status,
        StatusCode::OK
    );
    assert_problem(
        &call(&r, Method::GET, "/v1/jobs", None).await,
        StatusCode::SERVICE_UNAVAILABLE,
    );
    assert_problem(
        &call(&r, Method::POST, "/v1/jobs", Some(r#"{"kind": "solve"}"#)).await,
        StatusCode::SERVICE_UNAVAILABLE,
    );
    // Synchronous work does not need the store.
    assert_eq!(
        call(&r, Method::POST, "/v1/solve", Some(SMALL))
            .await
            .status,
        StatusCode::OK
    );
}

#[tokio::test]
async fn a_result_past_the_limit_is_refused_at_submission_or_fails_the_job() {
    // 1e6 samples over the default 50 s, far past the default limit.
    let r = router(app());
    let body = r#"{"kind": "simulate", "config": {"simulation": {"output_step_s": 5e-5}}}"#;
    let a = call(&r, Method::POST, "/v1/jobs", Some(body)).await;
    let p = assert_problem(&a, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(
        p["errors"][0]["path"],
        json!("config.simulation.output_step_s"),
        "{p}"
    );
    assert!(call(&r, Method::GET, "/v1/jobs", None)
        .await
        .json()
        .as_array()
        .unwrap()
        .is_empty());
    // The default simulation's result, run synchronously, sets a limit just below it: the
    // submission cannot know a trajectory's exact size, so the job runs and fails.
    let doc = tether_api::Document::from_bytes(b"{}").unwrap();
    let full = cli_json(&tether_api::simulate("job-1", &doc).unwrap()).unwrap();
    let mut s = settings();
    s.jobs.result_bytes = full.len() - 1;
    let r = router(app_with(1, 4, None, s));
    let a = call(
        &r,
        Method::POST,
        "/v1/jobs",
        Some(r#"{"kind": "simulate"}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let id = a.json()["id"].as_i64().unwrap();
    let v = wait_for(&r, id, Duration::from_secs(30), state_is("failed")).await;
    assert_eq!(
        v["error"]["type"],
        json!("/problems/result-too-large"),
        "{v}"
    );
    assert!(v.get("result_bytes").is_none());
    assert_problem(
        &call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await,
        StatusCode::NOT_FOUND,
    );
    // At the limit exactly it is kept, and served byte for byte.
    let mut s = settings();
    s.jobs.result_bytes = full.len();
    let r = router(app_with(1, 4, None, s));
    let a = call(
        &r,
        Method::POST,
        "/v1/jobs",
        Some(r#"{"kind": "simulate"}"#),
    )
    .await;
    let id = a.json()["id"].as_i64().unwrap();
    wait_for(&r, id, Duration::from_secs(30), state_is("succeeded")).await;
    let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(got.body, full.replace("job-1", &format!("job-{id}")));
}

#[tokio::test]
async fn a_result_larger_than_a_chunk_streams_back_whole() {
    // A simulation whose JSON spans several chunks of the store.
    let r = router(app());
    let config = json!({"simulation": {"output_step_s": 0.005}});
    let body = json!({"kind": "simulate", "config": config}).to_string();
    let a = call(&r, Method::POST, "/v1/jobs", Some(&body)).await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let id = a.json()["id"].as_i64().unwrap();
    let v = wait_for(&r, id, Duration::from_secs(60), state_is("succeeded")).await;
    let doc = tether_api::Document::from_value(config).unwrap();
    let want = cli_json(&tether_api::simulate(&format!("job-{id}"), &doc).unwrap()).unwrap();
    assert!(want.len() > 3 * crate::store::CHUNK_BYTES, "{}", want.len());
    let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(got.headers[header::CONTENT_LENGTH], want.len().to_string());
    assert_eq!(v["result_bytes"], json!(want.len()));
    assert!(got.body == want, "the streamed result differs");
}

#[tokio::test]
async fn finished_jobs_are_deleted_unfinished_ones_are_409_and_pages_link_on() {
    let r = router(app_with(1, 4, None, settings()));
    let mut ids = Vec::new();
    for _ in 0..3 {
        let a = call(
            &r,
            Method::POST,
            "/v1/jobs",
            Some(r#"{"kind": "simulate"}"#),
        )
        .await;
        let id = a.json()["id"].as_i64().unwrap();
        wait_for(&r, id, Duration::from_secs(30), state_is("succeeded")).await;
        ids.push(id);
    }
    // Pages of two, newest first; the full page names the next.
    let a = call(&r, Method::GET, "/v1/jobs?limit=2", None).await;
    let page: Vec<i64> = a
        .json()
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_i64().unwrap())
        .collect();
    assert_eq!(page, vec![ids[2], ids[1]]);
    // Summaries: no result inline.
    assert!(a.json()[0].get("result").is_none());
    let next = a.headers[header::LINK].to_str().unwrap().to_string();
    assert_eq!(
        next,
        format!("</v1/jobs?limit=2&after={}>; rel=\"next\"", ids[1])
    );
    let url = &next[1..next.find('>').unwrap()];
    let a = call(&r, Method::GET, url, None).await;
    assert_eq!(a.json().as_array().unwrap().len(), 1);
    assert_eq!(a.json()[0]["id"], json!(ids[0]));
    assert!(!a.headers.contains_key(header::LINK));
    // Delete a finished job: 204, then it is gone, with its result.
    let a = call(&r, Method::DELETE, &format!("/v1/jobs/{}", ids[0]), None).await;
    assert_eq!(a.status, StatusCode::NO_CONTENT);
    assert!(a.body.is_empty());
    for path in [
        format!("/v1/jobs/{}", ids[0]),
        format!("/v1/jobs/{}/result", ids[0]),
    ] {
        assert_problem(
            &call(&r, Method::GET, &path, None).await,
            StatusCode::NOT_FOUND,
        );
    }
    assert_problem(
        &call(&r, Method::DELETE, &format!("/v1/jobs/{}", ids[0]), None).await,
        StatusCode::NOT_FOUND,
    );
    // A running job is not deleted: 409, and it runs on.
    let long = r#"{"kind": "pareto", "config": {"optimise": {"terms": 6}}, "points": 1000}"#;
    let a = call(&r, Method::POST, "/v1/jobs", Some(long)).await;
    let running = a.json()["id"].as_i64().unwrap();
    wait_for(&r, running, Duration::from_secs(30), state_is("running")).await;
    let a = call(&r, Method::DELETE, &format!("/v1/jobs/{running}"), None).await;
    let p = assert_problem(&a, StatusCode::CONFLICT);
    assert!(p["detail"].as_str().unwrap().contains("cancel"), "{p}");
    call(
        &r,
        Method::POST,
        &format!("/v1/jobs/{running}/cancel"),
        None,
    )
    .await;
    // (Cancellation is checked between the front's points, after its first stage.)
    wait_for(&r, running, Duration::from_secs(60), state_is("cancelled")).await;
    let a = call(&r, Method::DELETE, &format!("/v1/jobs/{running}"), None).await;
    assert_eq!(a.status, StatusCode::NO_CONTENT);
}

#[tokio::test]
async fn retention_keeps_the_newest_finished_jobs() {
    let mut s = settings();
    s.jobs.keep = crate::store::Retention::parse("2").unwrap();
    let store = Arc::new(SqliteStore::memory().unwrap());
    let r = router(app_on(Arc::clone(&store), &options(1, 4, None, s)));
    let mut ids = Vec::new();
    for _ in 0..4 {
        let a = call(
            &r,
            Method::POST,
            "/v1/jobs",
            Some(r#"{"kind": "simulate"}"#),
        )
        .await;
        let id = a.json()["id"].as_i64().unwrap();
        wait_for(&r, id, Duration::from_secs(30), state_is("succeeded")).await;
        ids.push(id);
    }
    let list: Vec<i64> = call(&r, Method::GET, "/v1/jobs", None)
        .await
        .json()
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_i64().unwrap())
        .collect();
    assert_eq!(list, vec![ids[3], ids[2]]);
    // Their results went with them.
    use crate::store::JobStore as _;
    assert_eq!(store.result_chunk(ids[0], 0).unwrap(), None);
    // By age: a job finished 61 s ago is past `1m`.
    let kept = store
        .prune(
            crate::store::Retention::parse("1m").unwrap(),
            crate::sqlite::now_s() + 61.0,
        )
        .unwrap();
    assert_eq!(kept, 2);
    assert!(store.list(None, 10).unwrap().is_empty());
}

#[test]
fn keep_jobs_reads_counts_ages_and_all() {
    use crate::store::Retention;
    assert_eq!(
        Retention::parse("1000,7d").unwrap(),
        Retention {
            count: Some(1000),
            age: Some(Duration::from_secs(7 * 86_400)),
        }
    );
    assert_eq!(
        Retention::parse("90s").unwrap().age,
        Some(Duration::from_secs(90))
    );
    assert_eq!(Retention::parse("all").unwrap(), Retention::default());
    for bad in ["", "x", "7w", "0d", "1,2", "1d,2h", "-3", "99999999999d"] {
        assert!(Retention::parse(bad).is_err(), "{bad}");
    }
}
