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
