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
