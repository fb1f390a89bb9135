//! Several replicas on one store: progress seen and cancels reaching across, and an expired
//! lease rerun by another replica.

use super::*;

/// Two replicas on one store: a split job whose shards run on both shows its progress on
/// either, is cancelled through one and stops on the other within two seconds.
#[tokio::test]
async fn replicas_share_jobs_and_cancel_across() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let a = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let b = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    // Eight shards of seconds each (50 points of 60 terms).
    let eight = r#"{"kind": "pareto", "config": {"optimise": {"terms": 60}}, "points": 400}"#;
    let posted = call(&a, Method::POST, "/v1/jobs", Some(eight)).await;
    assert_eq!(posted.status, StatusCode::ACCEPTED, "{}", posted.body);
    let id = posted.json()["id"].as_i64().unwrap();
    // Replica b sees the shards committed on either.
    wait_for(&b, id, Duration::from_secs(120), |v| {
        v["state"] == json!("running") && v["progress"]["done"].as_u64().unwrap() > 0
    })
    .await;
    // Its shards run on both replicas; a has just started its second, so it is still running
    // it at a's next heartbeat (at most a second away), which must find the job cancelled.
    // (Cancelled late in a shard, a could finish the shard before that heartbeat.)
    let busy = |m: &str| metric(m, "tether_workers_busy");
    let start = Instant::now();
    loop {
        let m = call(&a, Method::GET, "/metrics", None).await.body;
        if busy(&m) == 1 && metric(&m, "tether_claims_total") >= 2 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "a never started a second shard: {m}"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let asked = Instant::now();
    let c = call(&b, Method::POST, &format!("/v1/jobs/{id}/cancel"), None).await;
    assert_eq!(c.json()["state"], json!("cancelled"));
    wait_for(&a, id, Duration::from_secs(1), state_is("cancelled")).await;
    // a's runner learns it at its next heartbeat and frees its worker; b's stops at once.
    loop {
        let m = call(&a, Method::GET, "/metrics", None).await.body;
        let mb = call(&b, Method::GET, "/metrics", None).await.body;
        if busy(&m) == 0 && busy(&mb) == 0 {
            assert_eq!(metric(&m, "tether_leases_lost_total"), 1);
            break;
        }
        assert!(asked.elapsed() < Duration::from_secs(2), "{m}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let v = wait_for(&b, id, Duration::from_secs(1), state_is("cancelled")).await;
    assert!(v.get("result_bytes").is_none());
}

/// A job claimed by a replica that died (its lease not renewed) is queued again and run by a
/// live replica as attempt 2, with the same result a first run gives.
#[tokio::test]
async fn an_expired_lease_is_rerun_by_another_replica() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let live = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let config = r#"{"optimise":{"terms":8}}"#;
    let id = store.insert("solve", config, None).unwrap();
    let dead = store
        .claim(Some(id), "dead", Duration::ZERO)
        .unwrap()
        .unwrap();
    assert_eq!(dead.attempt, 1);
    let v = wait_for(&live, id, Duration::from_secs(10), state_is("succeeded")).await;
    assert_eq!(store.get(id).unwrap().unwrap().attempt, 2);
    let m = call(&live, Method::GET, "/metrics", None).await.body;
    assert_eq!(metric(&m, "tether_reruns_total"), 1);
    assert!(metric(&m, "tether_lease_expiries_total") >= 1);
    // The dead attempt's late end is refused; the result is the rerun's, the CLI's JSON.
    let late = Transition {
        from: State::Running,
        to: State::Failed,
        progress: (0, 0),
        result: None,
        error: Some("{}"),
        attempt: Some(dead.attempt),
    };
    assert!(!store.transition(id, late).unwrap());
    let got = call(&live, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(got.body.len() as u64, v["result_bytes"].as_u64().unwrap());
    let cfg = tether_api::Config::from_bytes(config.as_bytes()).unwrap();
    let want = tether_api::solve(&format!("job-{id}"), &cfg, &tether_api::Silent).unwrap();
    assert_eq!(got.body, cli_json(&want).unwrap());
}
