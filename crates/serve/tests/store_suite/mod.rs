//! The job store's contract, as one suite that every implementation passes (`tests/store.rs`
//! runs it on SQLite, `tests/store_pg.rs` on PostgreSQL): each check starts from an empty
//! store and asserts what the trait's documentation promises.
#![allow(clippy::unwrap_used, dead_code)]

use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::Duration;

use tether_serve::{JobStore, Retention, State, Transition, CHUNK_BYTES};

/// A long lease: the check does not let it expire.
const LONG: Duration = Duration::from_secs(600);

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

fn end(to: State, attempt: Option<u32>, result: Option<&str>) -> Transition<'_> {
    Transition {
        from: State::Running,
        to,
        progress: (3, 4),
        result,
        error: None,
        attempt,
    }
}

/// One check, given an empty store.
pub type Check = fn(&dyn JobStore);

/// Every check: its name and itself.
pub const CHECKS: &[(&str, Check)] = &[
    ("insert_and_get", insert_and_get),
    ("claims_oldest_once", claims_oldest_once),
    ("heartbeat_holds_and_records_progress", heartbeat),
    ("result_chunks_round_trip", result_chunks),
    ("expired_lease_reruns_and_stale_commit_is_refused", expiry),
    ("remove_and_counts", remove_and_counts),
    ("list_pages_newest_first", list_pages),
    ("prune_keeps_newest_and_unfinished", prune),
    ("cancel_running_elsewhere", cancel_running),
];

fn insert_and_get(s: &dyn JobStore) {
    assert!(s.healthy());
    let a = s.insert("pareto", r#"{"x":1}"#, Some(7)).unwrap();
    let b = s.insert("solve", "{}", None).unwrap();
    assert!(b > a);
    let r = s.get(a).unwrap().unwrap();
    assert_eq!(
        (r.kind.as_str(), r.config.as_str(), r.points),
        ("pareto", r#"{"x":1}"#, Some(7))
    );
    assert_eq!((r.state, r.progress, r.attempt), (State::Queued, (0, 0), 0));
    assert_eq!((r.result_bytes, r.error), (None, None));
    assert!((r.created_s - now()).abs() < 60.0 && r.updated_s >= r.created_s);
    assert_eq!(s.get(b + 1000).unwrap(), None);
    assert_eq!(s.ids_in(State::Queued).unwrap(), vec![a, b]);
}

fn claims_oldest_once(s: &dyn JobStore) {
    let a = s.insert("solve", "{}", None).unwrap();
    let b = s.insert("solve", "{}", None).unwrap();
    // A named job that is queued; then the same again: no longer queued.
    let rb = s.claim(Some(b), "r1", LONG).unwrap().unwrap();
    assert_eq!((rb.id, rb.state, rb.attempt), (b, State::Running, 1));
    assert_eq!(s.claim(Some(b), "r2", LONG).unwrap(), None);
    // The oldest queued one, then none.
    let ra = s.claim(None, "r2", LONG).unwrap().unwrap();
    assert_eq!((ra.id, ra.attempt), (a, 1));
    assert_eq!(s.claim(None, "r3", LONG).unwrap(), None);
    assert_eq!(s.ids_in(State::Running).unwrap(), vec![a, b]);
}

fn heartbeat(s: &dyn JobStore) {
    let a = s.insert("solve", "{}", None).unwrap();
    let r = s.claim(None, "r1", LONG).unwrap().unwrap();
    assert!(s.heartbeat(a, r.attempt, (5, 9), LONG).unwrap());
    assert_eq!(s.get(a).unwrap().unwrap().progress, (5, 9));
    assert!(!s.heartbeat(a, r.attempt + 1, (6, 9), LONG).unwrap());
    assert_eq!(s.get(a).unwrap().unwrap().progress, (5, 9));
    // A lease renewed for long does not expire now.
    assert_eq!(s.expire_leases(now()).unwrap(), 0);
}

fn result_chunks(s: &dyn JobStore) {
    let a = s.insert("dispersion", "{}", None).unwrap();
    let r = s.claim(None, "r1", LONG).unwrap().unwrap();
    // Two and a half chunks of text that differs from chunk to chunk.
    let text: String = (0..CHUNK_BYTES * 5 / 2)
        .map(|i| char::from(b'a' + u8::try_from(i % 26).unwrap()))
        .collect();
    assert!(s
        .transition(a, end(State::Succeeded, Some(r.attempt), Some(&text)))
        .unwrap());
    let row = s.get(a).unwrap().unwrap();
    assert_eq!((row.state, row.progress), (State::Succeeded, (3, 4)));
    assert_eq!(row.result_bytes, Some(text.len() as u64));
    let mut back = Vec::new();
    let mut i = 0;
    while let Some(chunk) = s.result_chunk(a, i).unwrap() {
        assert!(chunk.len() <= CHUNK_BYTES);
        back.extend(chunk);
        i += 1;
    }
    assert_eq!(i, 3);
    assert_eq!(back, text.as_bytes());
    // Committed once: the same attempt's second end is refused and changes nothing.
    assert!(!s
        .transition(a, end(State::Succeeded, Some(r.attempt), Some("other")))
        .unwrap());
    assert_eq!(
        s.get(a).unwrap().unwrap().result_bytes,
        Some(text.len() as u64)
    );
}

fn expiry(s: &dyn JobStore) {
    let a = s.insert("solve", "{}", None).unwrap();
    let first = s.claim(None, "dead", Duration::ZERO).unwrap().unwrap();
    assert_eq!(s.expire_leases(now() + 1.0).unwrap(), 1);
    assert_eq!(s.get(a).unwrap().unwrap().state, State::Queued);
    let second = s.claim(None, "alive", LONG).unwrap().unwrap();
    assert_eq!((second.id, second.attempt), (a, first.attempt + 1));
    // The dead attempt neither renews nor commits.
    assert!(!s.heartbeat(a, first.attempt, (1, 1), LONG).unwrap());
    assert!(!s
        .transition(a, end(State::Succeeded, Some(first.attempt), Some("stale")))
        .unwrap());
    assert!(s
        .transition(
            a,
            end(State::Succeeded, Some(second.attempt), Some("fresh"))
        )
        .unwrap());
    assert_eq!(s.result_chunk(a, 0).unwrap().unwrap(), b"fresh");
    assert_eq!(s.get(a).unwrap().unwrap().attempt, 2);
}

fn remove_and_counts(s: &dyn JobStore) {
    let a = s.insert("solve", "{}", None).unwrap();
    let b = s.insert("solve", "{}", None).unwrap();
    let c = s.insert("solve", "{}", None).unwrap();
    let r = s.claim(Some(a), "r1", LONG).unwrap().unwrap();
    s.transition(a, end(State::Succeeded, Some(r.attempt), Some("x")))
        .unwrap();
    s.claim(Some(b), "r1", LONG).unwrap().unwrap();
    let counts = s.counts().unwrap();
    let n = |st: State| counts.iter().find(|(x, _)| *x == st).unwrap().1;
    assert_eq!(counts.len(), State::ALL.len());
    assert_eq!(
        (n(State::Queued), n(State::Running), n(State::Succeeded)),
        (1, 1, 1)
    );
    // A running job is not removed by `remove_finished`; a finished one is, with its result.
    assert_eq!(s.remove_finished(b).unwrap(), Some(State::Running));
    assert!(s.get(b).unwrap().is_some());
    assert_eq!(s.remove_finished(a).unwrap(), Some(State::Succeeded));
    assert_eq!(
        (s.get(a).unwrap(), s.result_chunk(a, 0).unwrap()),
        (None, None)
    );
    assert_eq!(s.remove_finished(a).unwrap(), None);
    assert!(s.remove(c).unwrap());
    assert!(!s.remove(c).unwrap());
}

fn list_pages(s: &dyn JobStore) {
    let ids: Vec<i64> = (0..5)
        .map(|_| s.insert("solve", "{}", None).unwrap())
        .collect();
    let page = s.list(None, 2).unwrap();
    assert_eq!(
        page.iter().map(|r| r.id).collect::<Vec<_>>(),
        vec![ids[4], ids[3]]
    );
    let next = s.list(Some(ids[3]), 10).unwrap();
    assert_eq!(
        next.iter().map(|r| r.id).collect::<Vec<_>>(),
        vec![ids[2], ids[1], ids[0]]
    );
}

fn finish_now(s: &dyn JobStore, id: i64) {
    let r = s.claim(Some(id), "r1", LONG).unwrap().unwrap();
    assert!(s
        .transition(id, end(State::Failed, Some(r.attempt), None))
        .unwrap());
}

fn prune(s: &dyn JobStore) {
    let ids: Vec<i64> = (0..6)
        .map(|_| s.insert("solve", "{}", None).unwrap())
        .collect();
    for &id in &ids[..4] {
        finish_now(s, id);
    }
    // Four finished, two queued: keep the newest two finished.
    let keep = Retention {
        count: Some(2),
        age: None,
    };
    assert_eq!(s.prune(keep, now()).unwrap(), 2);
    let left: BTreeSet<i64> = s.list(None, 100).unwrap().iter().map(|r| r.id).collect();
    assert_eq!(left, ids[2..].iter().copied().collect());
    // By age: an hour from now, every finished job is older than a minute; queued ones stay.
    let keep = Retention {
        count: None,
        age: Some(Duration::from_secs(60)),
    };
    assert_eq!(s.prune(keep, now() + 3600.0).unwrap(), 2);
    assert_eq!(s.ids_in(State::Queued).unwrap(), ids[4..].to_vec());
    assert_eq!(s.prune(Retention::default(), now()).unwrap(), 0);
}

fn cancel_running(s: &dyn JobStore) {
    let a = s.insert("solve", "{}", None).unwrap();
    let r = s.claim(None, "r1", LONG).unwrap().unwrap();
    let cancel = Transition {
        from: State::Running,
        to: State::Cancelled,
        progress: (1, 2),
        result: None,
        error: None,
        attempt: None,
    };
    assert!(s.transition(a, cancel).unwrap());
    // Its runner learns at its next heartbeat, and cannot commit.
    assert!(!s.heartbeat(a, r.attempt, (2, 2), LONG).unwrap());
    assert!(!s
        .transition(a, end(State::Succeeded, Some(r.attempt), Some("late")))
        .unwrap());
    assert_eq!(s.get(a).unwrap().unwrap().state, State::Cancelled);
    assert_eq!(s.result_chunk(a, 0).unwrap(), None);
}

/// Several runners (threads, each with its own handle on the store) claim `jobs` jobs at
/// once: every job is claimed exactly once.
pub fn concurrent_claims(stores: &[Arc<dyn JobStore>], jobs: usize) {
    let ids: BTreeSet<i64> = (0..jobs)
        .map(|_| stores[0].insert("solve", "{}", None).unwrap())
        .collect();
    let threads: Vec<_> = stores
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let s = Arc::clone(s);
            std::thread::spawn(move || {
                let mut mine = Vec::new();
                while let Some(r) = s.claim(None, &format!("r{i}"), LONG).unwrap() {
                    assert_eq!(r.attempt, 1);
                    mine.push(r.id);
                }
                mine
            })
        })
        .collect();
    let mut all: Vec<i64> = threads
        .into_iter()
        .flat_map(|t| t.join().unwrap())
        .collect();
    all.sort_unstable();
    assert_eq!(all.len(), jobs, "a job was claimed twice or not at all");
    assert_eq!(all.into_iter().collect::<BTreeSet<_>>(), ids);
}

/// The checks of split jobs: every one given an empty store.
pub const SHARD_CHECKS: &[(&str, Check)] = &[
    (
        "shards_are_claimed_each_once_and_the_job_never_whole",
        shard_claims,
    ),
    (
        "an_expired_shard_lease_reruns_and_a_stale_commit_is_refused",
        shard_expiry,
    ),
    ("a_shard_commits_once_and_counts_once", shard_commit_once),
    (
        "the_merge_is_claimed_once_and_an_expired_merge_again",
        merge_once,
    ),
    ("a_cancel_ends_every_shard", shard_cancel),
    ("shards_go_with_their_job", shard_removal),
];

fn shard_claims(s: &dyn JobStore) {
    let whole = s.insert("solve", "{}", None).unwrap();
    let a = s
        .insert_sharded("dispersion", r#"{"d":1}"#, None, 3)
        .unwrap();
    let r = s.get(a).unwrap().unwrap();
    assert_eq!((r.state, r.progress, r.attempt), (State::Queued, (0, 3), 0));
    // A job claim takes the whole job, never the split one.
    assert_eq!(s.claim(None, "r1", LONG).unwrap().unwrap().id, whole);
    assert_eq!(s.claim(None, "r1", LONG).unwrap(), None);
    assert_eq!(s.claim(Some(a), "r1", LONG).unwrap(), None);
    // Its shards, lowest index first, each once; the job is then running.
    let got: Vec<(i64, u32, u32, u32)> = (0..3)
        .map(|i| {
            let sh = s
                .claim_shard(None, &format!("r{i}"), LONG)
                .unwrap()
                .unwrap();
            assert_eq!(
                (sh.kind.as_str(), sh.config.as_str()),
                ("dispersion", r#"{"d":1}"#)
            );
            (sh.job, sh.index, sh.count, sh.attempt)
        })
        .collect();
    assert_eq!(got, vec![(a, 0, 3, 1), (a, 1, 3, 1), (a, 2, 3, 1)]);
    assert_eq!(s.claim_shard(None, "r9", LONG).unwrap(), None);
    assert_eq!(s.claim_shard(Some(a), "r9", LONG).unwrap(), None);
    let r = s.get(a).unwrap().unwrap();
    assert_eq!((r.state, r.progress), (State::Running, (0, 3)));
    // A heartbeat holds the lease of the attempt that has it, only.
    assert!(s.heartbeat_shard(a, 1, 1, LONG).unwrap());
    assert!(!s.heartbeat_shard(a, 1, 2, LONG).unwrap());
    assert_eq!(s.expire_shard_leases(now()).unwrap(), 0);
    // A job's own claim: shards of the job named.
    let b = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let c = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let sh = s.claim_shard(Some(c), "r1", LONG).unwrap().unwrap();
    assert_eq!((sh.job, sh.index), (c, 0));
    assert_eq!(s.get(b).unwrap().unwrap().state, State::Queued);
}

fn shard_expiry(s: &dyn JobStore) {
    let a = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let first = s
        .claim_shard(None, "dead", Duration::ZERO)
        .unwrap()
        .unwrap();
    let other = s.claim_shard(None, "alive", LONG).unwrap().unwrap();
    assert_eq!((first.index, other.index), (0, 1));
    assert_eq!(s.expire_shard_leases(now() + 1.0).unwrap(), 1);
    let second = s.claim_shard(None, "alive", LONG).unwrap().unwrap();
    assert_eq!(
        (second.job, second.index, second.attempt),
        (a, 0, first.attempt + 1)
    );
    // The dead attempt neither renews nor commits; the live one commits.
    assert!(!s.heartbeat_shard(a, 0, first.attempt, LONG).unwrap());
    assert!(!s.commit_shard(a, 0, first.attempt, "stale").unwrap());
    assert!(s.commit_shard(a, 0, second.attempt, "fresh").unwrap());
    assert!(s.commit_shard(a, 1, other.attempt, "one").unwrap());
    assert_eq!(docs(s, a, 2), kept(&["fresh", "one"]));
    // A shard put back (a shutdown) is claimed again by the next attempt.
    let b = s.insert_sharded("dispersion", "{}", None, 1).unwrap();
    let sh = s.claim_shard(Some(b), "r1", LONG).unwrap().unwrap();
    assert!(s.requeue_shard(b, 0, sh.attempt).unwrap());
    assert!(!s.requeue_shard(b, 0, sh.attempt).unwrap());
    assert_eq!(
        s.claim_shard(Some(b), "r2", LONG).unwrap().unwrap().attempt,
        2
    );
}

fn shard_commit_once(s: &dyn JobStore) {
    let a = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let sh = s.claim_shard(None, "r1", LONG).unwrap().unwrap();
    assert!(s.commit_shard(a, sh.index, sh.attempt, "first").unwrap());
    assert!(!s.commit_shard(a, sh.index, sh.attempt, "second").unwrap());
    assert_eq!(s.get(a).unwrap().unwrap().progress, (1, 2));
    // A committed shard is not claimed, renewed or expired again.
    assert!(!s.heartbeat_shard(a, sh.index, sh.attempt, LONG).unwrap());
    assert_eq!(s.expire_shard_leases(now() + 3600.0).unwrap(), 0);
    let next = s.claim_shard(None, "r1", LONG).unwrap().unwrap();
    assert_eq!(next.index, 1 - sh.index);
    assert_eq!(s.claim_shard(None, "r1", LONG).unwrap(), None);
    assert!(s.commit_shard(a, next.index, next.attempt, "last").unwrap());
    assert_eq!(s.get(a).unwrap().unwrap().progress, (2, 2));
    let mut want = ["first", "last"];
    if sh.index == 1 {
        want.reverse();
    }
    assert_eq!(docs(s, a, 2), kept(&want));
}

/// The documents of shards `0..n` of `job` (`None`: none kept).
fn docs(s: &dyn JobStore, job: i64, n: u32) -> Vec<Option<String>> {
    (0..n).map(|k| s.shard_result(job, k).unwrap()).collect()
}

/// Every one of `texts` kept, as [`docs`] reads them.
fn kept(texts: &[&str]) -> Vec<Option<String>> {
    texts.iter().map(|t| Some((*t).to_string())).collect()
}

fn run_all_shards(s: &dyn JobStore, job: i64) {
    while let Some(sh) = s.claim_shard(Some(job), "r1", LONG).unwrap() {
        assert!(s
            .commit_shard(job, sh.index, sh.attempt, &format!("shard {}", sh.index))
            .unwrap());
    }
}

fn merge_once(s: &dyn JobStore) {
    let a = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let whole = s.insert("solve", "{}", None).unwrap();
    let sh = s.claim_shard(None, "r1", LONG).unwrap().unwrap();
    assert!(s.commit_shard(a, sh.index, sh.attempt, "x").unwrap());
    // Not ripe while a shard is left; an unsplit job never is.
    assert_eq!(s.claim_merge(Some(a), "r1", LONG).unwrap(), None);
    assert_eq!(s.claim_merge(Some(whole), "r1", LONG).unwrap(), None);
    let sh = s.claim_shard(None, "r1", LONG).unwrap().unwrap();
    assert!(s.commit_shard(a, sh.index, sh.attempt, "y").unwrap());
    // Ripe: one claim of the merge, a dead one's lease expires, the next attempt merges.
    let dead = s
        .claim_merge(None, "dead", Duration::ZERO)
        .unwrap()
        .unwrap();
    assert_eq!(dead, (a, 1));
    assert_eq!(s.get(a).unwrap().unwrap().state, State::Running);
    assert_eq!(s.expire_leases(now() + 1.0).unwrap(), 1);
    let live = s.claim_merge(Some(a), "alive", LONG).unwrap().unwrap();
    assert_eq!(live, (a, 2));
    assert_eq!(s.claim_merge(Some(a), "late", LONG).unwrap(), None);
    assert_eq!(s.claim_merge(None, "late", LONG).unwrap(), None);
    // The merge's result is committed by the attempt holding it, once.
    let done = |attempt, text| {
        s.transition(
            a,
            Transition {
                from: State::Running,
                to: State::Succeeded,
                progress: (2, 2),
                result: Some(text),
                error: None,
                attempt: Some(attempt),
            },
        )
        .unwrap()
    };
    assert!(!done(dead.1, "stale"));
    assert!(done(live.1, "merged"));
    assert!(!done(live.1, "again"));
    let r = s.get(a).unwrap().unwrap();
    assert_eq!(
        (r.state, r.progress, r.attempt),
        (State::Succeeded, (2, 2), 2)
    );
    assert_eq!(s.result_chunk(a, 0).unwrap().unwrap(), b"merged");
    assert_eq!(s.claim_merge(None, "late", LONG).unwrap(), None);
    // Its shard documents go once the result is kept.
    assert_eq!(s.drop_shard_results(a).unwrap(), 2);
    assert_eq!(docs(s, a, 2), [None, None]);
}

fn shard_cancel(s: &dyn JobStore) {
    let a = s.insert_sharded("dispersion", "{}", None, 3).unwrap();
    let done = s.claim_shard(None, "r1", LONG).unwrap().unwrap();
    assert!(s.commit_shard(a, done.index, done.attempt, "x").unwrap());
    let running = s.claim_shard(None, "r2", LONG).unwrap().unwrap();
    assert!(s.end_sharded(a, State::Cancelled, None).unwrap());
    let r = s.get(a).unwrap().unwrap();
    assert_eq!((r.state, r.progress), (State::Cancelled, (1, 3)));
    // The running shard's runner learns at its next heartbeat and cannot commit; the
    // queued one is not claimed; nothing merges.
    assert!(!s
        .heartbeat_shard(a, running.index, running.attempt, LONG)
        .unwrap());
    assert!(!s
        .commit_shard(a, running.index, running.attempt, "late")
        .unwrap());
    assert_eq!(s.claim_shard(None, "r3", LONG).unwrap(), None);
    assert_eq!(s.claim_merge(None, "r3", LONG).unwrap(), None);
    assert_eq!(s.get(a).unwrap().unwrap().progress, (1, 3));
    // Once final, or for an unsplit job, it does nothing.
    assert!(!s.end_sharded(a, State::Failed, Some("{}")).unwrap());
    let whole = s.insert("solve", "{}", None).unwrap();
    assert!(!s.end_sharded(whole, State::Cancelled, None).unwrap());
    assert_eq!(s.get(whole).unwrap().unwrap().state, State::Queued);
    // A shard's failure fails the job with its problem.
    let b = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    s.claim_shard(Some(b), "r1", LONG).unwrap().unwrap();
    assert!(s
        .end_sharded(b, State::Failed, Some(r#"{"status":422}"#))
        .unwrap());
    let r = s.get(b).unwrap().unwrap();
    assert_eq!(
        (r.state, r.error.as_deref()),
        (State::Failed, Some(r#"{"status":422}"#))
    );
    assert_eq!(s.claim_shard(None, "r3", LONG).unwrap(), None);
}

fn shard_removal(s: &dyn JobStore) {
    let a = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    let b = s.insert_sharded("dispersion", "{}", None, 2).unwrap();
    run_all_shards(s, a);
    run_all_shards(s, b);
    assert_eq!(docs(s, a, 2), kept(&["shard 0", "shard 1"]));
    for id in [a, b] {
        assert!(s.end_sharded(id, State::Cancelled, None).is_ok());
    }
    // Nothing to merge once cancelled; then removed with their jobs, by delete and by prune.
    assert_eq!(s.remove_finished(a).unwrap(), Some(State::Cancelled));
    assert_eq!(docs(s, a, 2), [None, None]);
    let keep = Retention {
        count: Some(0),
        age: None,
    };
    assert_eq!(s.prune(keep, now()).unwrap(), 1);
    assert_eq!(docs(s, b, 2), [None, None]);
    // A new split job's shards are its own (no row of a removed job is reused).
    let c = s.insert_sharded("dispersion", "{}", None, 1).unwrap();
    run_all_shards(s, c);
    assert_eq!(docs(s, c, 1), kept(&["shard 0"]));
}

/// Several runners (threads, each with its own handle on the store) commit the shards of
/// `jobs` split jobs and claim merges as they go: every shard is committed once and every job
/// merged once.
pub fn concurrent_shards(stores: &[Arc<dyn JobStore>], jobs: usize, shards: u32) {
    let ids: BTreeSet<i64> = (0..jobs)
        .map(|_| {
            stores[0]
                .insert_sharded("dispersion", "{}", None, shards)
                .unwrap()
        })
        .collect();
    let threads: Vec<_> = stores
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let s = Arc::clone(s);
            std::thread::spawn(move || {
                let (mut committed, mut merged) = (0usize, Vec::new());
                let me = format!("r{i}");
                while let Some(sh) = s.claim_shard(None, &me, LONG).unwrap() {
                    assert_eq!(sh.attempt, 1);
                    assert!(s.commit_shard(sh.job, sh.index, sh.attempt, "x").unwrap());
                    committed += 1;
                    if let Some((job, _)) = s.claim_merge(Some(sh.job), &me, LONG).unwrap() {
                        merged.push(job);
                    }
                }
                (committed, merged)
            })
        })
        .collect();
    let mut committed = 0;
    let mut merged: Vec<i64> = Vec::new();
    for t in threads {
        let (c, m) = t.join().unwrap();
        committed += c;
        merged.extend(m);
    }
    // Merges a runner missed (another committed the last shard while it claimed) are left
    // for the keepers: one more pass claims each at most once.
    while let Some((job, _)) = stores[0].claim_merge(None, "keeper", LONG).unwrap() {
        merged.push(job);
    }
    merged.sort_unstable();
    assert_eq!(committed, jobs * shards as usize);
    assert_eq!(merged.len(), jobs, "a job was merged twice or not at all");
    assert_eq!(merged.into_iter().collect::<BTreeSet<_>>(), ids);
}
