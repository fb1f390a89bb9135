//! The Pareto front: ordered, monotone, and identical for 1 and 2 threads.
#![allow(clippy::unwrap_used)]

use std::sync::atomic::{AtomicUsize, Ordering};
use tether_optim::{pareto, Family, Observer, Problem, Silent, Solution, Status, ThrustSpec};

/// Counts the points reported finished.
struct Count(AtomicUsize);

impl Observer for Count {
    fn progress(&self, done: u64, total: u64) {
        assert!(done <= total);
        if done > 0 {
            self.0.fetch_add(1, Ordering::Relaxed);
        }
    }
}

fn front(threads: usize) -> Vec<Solution> {
    let mut p = Problem::table1();
    p.settings.terms = 10;
    let count = Count(AtomicUsize::new(0));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let f = pool.install(|| pareto(&p, 8, &count)).unwrap();
    assert_eq!(count.0.load(Ordering::Relaxed), 8);
    f
}

#[test]
fn front_is_monotone_and_thread_independent() {
    let one = front(1);
    let two = front(2);
    assert_eq!(one, two);
    assert_eq!(one.len(), 8);
    for w in one.windows(2) {
        assert_eq!(w[0].status, Status::Optimal);
        assert!(w[1].thrust_n.unwrap() > w[0].thrust_n.unwrap());
        assert!(w[1].peak_tension_n.unwrap() < w[0].peak_tension_n.unwrap());
        assert!(w[1].work_j.unwrap() > w[0].work_j.unwrap());
    }
    // The last point is the peak-optimal thrust.
    let mut p = Problem::table1();
    p.settings.terms = 10;
    let best = tether_optim::solve(&p).unwrap();
    approx::assert_relative_eq!(
        one[7].thrust_n.unwrap(),
        best.thrust_n.unwrap(),
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        one[7].peak_tension_n.unwrap(),
        best.peak_tension_n.unwrap(),
        max_relative = 1e-6
    );
}

#[test]
fn front_needs_a_range() {
    let mut p = Problem::table1();
    p.settings.thrust_n = ThrustSpec::Fixed(100.0);
    assert!(pareto(&p, 5, &Silent).is_err());
    assert!(pareto(&Problem::table1(), 1, &Silent).is_err());
}

#[test]
fn few_term_fronts_are_feasible_where_solve_is() {
    // With one odd term the family is the single law (8); with a few terms it is nearly so.
    for (family, terms) in [
        (Family::OddCosine, 1),
        (Family::OddCosine, 2),
        (Family::OddCosine, 3),
        (Family::Cosine, 2),
    ] {
        let mut p = Problem::table1();
        p.settings.family = family;
        p.settings.terms = terms;
        let best = tether_optim::solve(&p).unwrap();
        assert_eq!(best.status, Status::Optimal, "{family:?} {terms}");
        let f = pareto(&p, 3, &Silent).unwrap();
        assert_eq!(f.len(), 3);
        for s in &f {
            assert_eq!(
                s.status,
                Status::Optimal,
                "{family:?} {terms}: {:?}",
                s.message
            );
        }
        approx::assert_relative_eq!(
            f[2].thrust_n.unwrap(),
            best.thrust_n.unwrap(),
            max_relative = 1e-12
        );
    }
}

/// A front run as shards (points i ≡ K mod N), merged in any order, is the whole front; a
/// missing, doubled or foreign shard is refused.
#[test]
fn shards_merge_into_the_whole_front() {
    use tether_optim::{merge_pareto, pareto_shard, Shard};
    let mut p = Problem::table1();
    p.settings.terms = 8;
    let whole = pareto(&p, 7, &Silent).unwrap();
    let shard = |index, count| pareto_shard(&p, 7, Shard { index, count }, &Silent).unwrap();
    let parts = [shard(2, 3), shard(0, 3), shard(1, 3)];
    assert_eq!(
        parts.iter().map(|s| s.solutions.len()).collect::<Vec<_>>(),
        [2, 3, 2]
    );
    assert_eq!(merge_pareto(&parts).unwrap(), whole);
    // Through JSON, as the service stores them: still the whole front, bit for bit.
    let read: Vec<tether_optim::ParetoShard> = parts
        .iter()
        .map(|s| serde_json::from_str(&serde_json::to_string(s).unwrap()).unwrap())
        .collect();
    assert_eq!(merge_pareto(&read).unwrap(), whole);
    // More shards than points: the last ones are empty.
    let many: Vec<_> = (0..9).map(|k| shard(k, 9)).collect();
    assert_eq!(many[8].solutions.len(), 0);
    assert_eq!(merge_pareto(&many).unwrap(), whole);
    for (bad, why) in [
        (
            vec![parts[0].clone(), parts[1].clone()],
            "3 shards, 2 given",
        ),
        (
            vec![parts[0].clone(), parts[0].clone(), parts[2].clone()],
            "given twice",
        ),
        (
            vec![parts[0].clone(), parts[1].clone(), shard(0, 2)],
            "another front",
        ),
        (vec![], "no shards"),
    ] {
        let e = merge_pareto(&bad).unwrap_err().to_string();
        assert!(e.contains(why), "{why}: {e}");
    }
    // A fault of one shard names it by its place in the list.
    let e = merge_pareto(&[parts[0].clone(), parts[0].clone(), parts[2].clone()]).unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "shards[1]", "{e}");
    let mut short = parts.clone();
    short[2].solutions.pop();
    let e = merge_pareto(&short).unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "shards[2]", "{e}");
    assert!(pareto_shard(&p, 7, Shard { index: 3, count: 3 }, &Silent).is_err());
}

/// An infeasible front is one solution: shard 0 holds it, the others none, and their merge is
/// the whole run's.
#[test]
fn an_infeasible_front_merges_to_its_one_solution() {
    use tether_optim::{merge_pareto, pareto_shard, Shard};
    let mut p = Problem::table1();
    p.settings.thrust_n = ThrustSpec::Range(tether_optim::ThrustRange { min: 0.0, max: 1.0 });
    let whole = pareto(&p, 5, &Silent).unwrap();
    assert_eq!(whole.len(), 1);
    assert_eq!(whole[0].status, Status::Infeasible);
    let parts: Vec<_> = (0..2)
        .map(|k| pareto_shard(&p, 5, Shard { index: k, count: 2 }, &Silent).unwrap())
        .collect();
    assert!(parts[0].single && parts[1].solutions.is_empty());
    assert_eq!(merge_pareto(&parts).unwrap(), whole);
}
