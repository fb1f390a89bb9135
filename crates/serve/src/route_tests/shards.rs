//! Jobs split into shards: dispersions and Pareto fronts run on several replicas equal the
//! whole run byte for byte, are split by the documented rules, and a cancel reaches every
//! replica's shards.

use super::*;
use crate::store::ShardStore as _;

/// The summary the CLI prints for a whole dispersion of `config`.
fn whole_dispersion(config: &str) -> String {
    let cfg = tether_api::Config::from_bytes(config.as_bytes()).unwrap();
    let opts = tether_api::DispersionOptions::default();
    let run = tether_api::dispersion_run(&cfg, &opts, &tether_api::Silent).unwrap();
    cli_json(&tether_api::dispersion_summary(&run)).unwrap()
}

/// A dispersion split into three shards, one of them claimed by a replica that died: two
/// live replicas run the others and rerun it, the job's progress counts shards, and its
/// result is the whole run's, byte for byte; the shard documents go once it is merged.
#[tokio::test]
async fn a_split_dispersion_runs_on_two_replicas_and_equals_the_whole_run() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let config = r#"{"dispersion": {"samples": 13, "seed": 5, "parameters":
        {"tug_position_m": {"uniform": [20, 26]}, "thrust_n": {"uniform": [90, 110]}}}}"#;
    let config = serde_json::from_str::<Value>(config).unwrap().to_string();
    let id = store
        .insert_sharded("dispersion", &config, None, 3)
        .unwrap();
    let dead = store
        .claim_shard(Some(id), "dead", Duration::ZERO)
        .unwrap()
        .unwrap();
    assert_eq!((dead.index, dead.attempt), (0, 1));
    let a = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let b = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let v = wait_for(&b, id, Duration::from_secs(60), state_is("succeeded")).await;
    assert_eq!(v["progress"], json!({"done": 3, "total": 3}));
    let got = call(&a, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(got.body, whole_dispersion(&config));
    assert_eq!(v["result_bytes"], json!(got.body.len()));
    // Two first claims and one rerun over both replicas; one merge (attempt 1).
    let sum = |name: &str, ma: &str, mb: &str| metric(ma, name) + metric(mb, name);
    let ma = call(&a, Method::GET, "/metrics", None).await.body;
    let mb = call(&b, Method::GET, "/metrics", None).await.body;
    assert_eq!(sum("tether_claims_total", &ma, &mb), 3);
    assert_eq!(sum("tether_reruns_total", &ma, &mb), 1);
    assert_eq!(store.get(id).unwrap().unwrap().attempt, 1);
    let docs = |id| {
        (0..3)
            .map(|k| store.shard_result(id, k).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(docs(id), [None, None, None], "shard documents kept");
    // Removed with the job.
    let d = call(&a, Method::DELETE, &format!("/v1/jobs/{id}"), None).await;
    assert_eq!(d.status, StatusCode::NO_CONTENT);
    assert_eq!(docs(id), [None, None, None]);
    assert_eq!(store.get(id).unwrap(), None);
}

/// A submitted dispersion is split by the documented rule (one shard per
/// [`crate::kinds::SHARD_SAMPLES`] samples): a small one into one shard, whose result is the
/// whole run's.
#[tokio::test]
async fn a_submitted_dispersion_is_split_by_its_samples() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let r = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let config =
        r#"{"dispersion":{"samples":9,"parameters":{"tug_position_m":{"uniform":[20,26]}}}}"#;
    let body = format!(r#"{{"kind": "dispersion", "config": {config}}}"#);
    let a = call(&r, Method::POST, "/v1/jobs", Some(&body)).await;
    assert_eq!(a.status, StatusCode::ACCEPTED, "{}", a.body);
    let id = a.json()["id"].as_i64().unwrap();
    let v = wait_for(&r, id, Duration::from_secs(60), state_is("succeeded")).await;
    assert_eq!(v["progress"], json!({"done": 1, "total": 1}));
    let got = call(&r, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    assert_eq!(got.body, whole_dispersion(config));
    // The rule's counts, at its edges and its bound.
    let count = |samples: u64| {
        let input = crate::kinds::Input {
            config: json!({"dispersion": {"samples": samples,
                "parameters": {"tug_position_m": {"uniform": [20, 26]}}}}),
            points: None,
        };
        let split = crate::kinds::find("dispersion").unwrap().split.unwrap();
        (split.shards)(&input)
    };
    let per = crate::kinds::SHARD_SAMPLES;
    assert_eq!(
        [count(1), count(per), count(per + 1), count(10_000_000)],
        [
            Some(1),
            Some(1),
            Some(2),
            Some(crate::kinds::MAX_SHARDS as u32)
        ]
    );
    // A rare-event dispersion runs whole.
    let rare = crate::kinds::Input {
        config: json!({"dispersion": {"method": "subset",
            "parameters": {"tug_position_m": {"normal": {"mean": 22, "std": 0.5}}}}}),
        points: None,
    };
    let split = crate::kinds::find("dispersion").unwrap().split.unwrap();
    assert_eq!((split.shards)(&rare), None);
}

/// A Pareto front of 120 points on two replicas: three shards (one per
/// [`crate::kinds::PARETO_SHARD_POINTS`] points), whose merge is the whole front's JSON,
/// byte for byte.
#[tokio::test]
async fn a_split_pareto_front_runs_on_two_replicas_and_equals_the_whole_front() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    let a = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let b = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let config = json!({"optimise": {"terms": 6, "thrust_n": {"min": 0.0, "max": 500.0}}});
    let body = json!({"kind": "pareto", "config": config, "points": 120}).to_string();
    let p = call(&a, Method::POST, "/v1/jobs", Some(&body)).await;
    assert_eq!(p.status, StatusCode::ACCEPTED, "{}", p.body);
    let id = p.json()["id"].as_i64().unwrap();
    let v = wait_for(&b, id, Duration::from_secs(120), state_is("succeeded")).await;
    assert_eq!(v["progress"], json!({"done": 3, "total": 3}));
    let got = call(&b, Method::GET, &format!("/v1/jobs/{id}/result"), None).await;
    let cfg = tether_api::Config::from_value(config).unwrap();
    let whole = tether_api::pareto(&format!("job-{id}"), &cfg, 120, &tether_api::Silent).unwrap();
    assert_eq!(whole.points.len(), 120);
    assert_eq!(got.body, cli_json(&whole).unwrap());
    // The rule's counts, at its edges and its bound.
    let count = |points: usize| {
        let input = crate::kinds::Input {
            config: json!({}),
            points: Some(points),
        };
        let split = crate::kinds::find("pareto").unwrap().split.unwrap();
        (split.shards)(&input)
    };
    let per = crate::kinds::PARETO_SHARD_POINTS as usize;
    assert_eq!(
        [count(2), count(per), count(per + 1), count(1000)],
        [Some(1), Some(1), Some(2), Some(20)]
    );
}

/// A split dispersion running on two replicas, cancelled through one: every shard ends at once
/// in the store and both replicas' workers are free within two seconds; nothing merges.
#[tokio::test]
async fn cancelling_a_split_job_stops_its_shards_on_every_replica() {
    let store = Arc::new(SqliteStore::memory().unwrap());
    // Samples of two simulated seconds: a chunk between two checks of the cancel flag is
    // short even in a debug build on a loaded machine, so the heartbeat decides the delay.
    let config = json!({"system": {"duration_s": 2.0}, "dispersion": {"samples": 40_000,
        "parameters": {"tug_position_m": {"uniform": [20, 26]}}}})
    .to_string();
    let id = store
        .insert_sharded("dispersion", &config, None, 4)
        .unwrap();
    let a = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let b = router(app_on(Arc::clone(&store), &options(1, 4, None, settings())));
    let busy = |m: &str| metric(m, "tether_workers_busy");
    let start = Instant::now();
    loop {
        let ma = call(&a, Method::GET, "/metrics", None).await.body;
        let mb = call(&b, Method::GET, "/metrics", None).await.body;
        if (busy(&ma), busy(&mb)) == (1, 1) {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "{ma}\n{mb}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let asked = Instant::now();
    let c = call(&b, Method::POST, &format!("/v1/jobs/{id}/cancel"), None).await;
    assert_eq!(c.json()["state"], json!("cancelled"));
    loop {
        let ma = call(&a, Method::GET, "/metrics", None).await.body;
        let mb = call(&b, Method::GET, "/metrics", None).await.body;
        if (busy(&ma), busy(&mb)) == (0, 0) {
            break;
        }
        assert!(asked.elapsed() < Duration::from_secs(2), "{ma}\n{mb}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // No shard is left to claim and none was committed; the job stays cancelled.
    assert_eq!(
        store
            .claim_shard(None, "r", Duration::from_secs(60))
            .unwrap(),
        None
    );
    let v = wait_for(&a, id, Duration::from_secs(1), state_is("cancelled")).await;
    assert_eq!(v["progress"], json!({"done": 0, "total": 4}));
    assert!(v.get("result_bytes").is_none());
}
