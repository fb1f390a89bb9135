//! Known answers of the search: sphere, Rosenbrock, a disc-constrained linear objective under
//! both rankings, an optimum on the box, and the same result on 1 and 2 threads.

#![allow(clippy::unwrap_used)]

use super::*;
use crate::Silent;

fn cube(n: usize, a: f64, b: f64) -> Bounds {
    Bounds::new(vec![a; n], vec![b; n]).unwrap()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

#[test]
fn sphere_off_centre() {
    let target = [1.5, -2.0, 0.25, 3.0, -0.75];
    let f = |x: &[f64]| Score::feasible(x.iter().zip(&target).map(|(a, b)| (a - b).powi(2)).sum());
    let r = minimise(&cube(5, -5.0, 5.0), &DfoSettings::default(), &f, &Silent).unwrap();
    for (x, t) in r.best.x.iter().zip(&target) {
        assert!((x - t).abs() < 1e-5, "{:?}", r.best.x);
    }
    assert!(r.best.score.objective < 1e-10, "{r:?}");
}

#[test]
fn rosenbrock_in_two_and_four_dimensions() {
    for n in [2, 4] {
        let s = DfoSettings {
            max_generations: 2000,
            max_evaluations: 100_000,
            ..DfoSettings::default()
        };
        let r = minimise(
            &cube(n, -5.0, 5.0),
            &s,
            &|x: &[f64]| Score::feasible(rosenbrock(x)),
            &Silent,
        )
        .unwrap();
        for x in &r.best.x {
            assert!((x - 1.0).abs() < 1e-4, "n = {n}: {r:?}");
        }
        assert!(r.best.score.objective < 1e-8, "n = {n}: {r:?}");
    }
}

/// min x + y over the unit disc: x = y = −1/√2, f = −√2. The violation is max(0, x² + y² − 1);
/// its multiplier is 1/√2, so a penalty of weight 10 is exact.
#[test]
fn disc_constrained_under_both_rankings() {
    let f = |x: &[f64]| Score {
        objective: x[0] + x[1],
        violation: (x[0] * x[0] + x[1] * x[1] - 1.0).max(0.0),
    };
    let want = -std::f64::consts::FRAC_1_SQRT_2;
    for ranking in [Ranking::FeasibilityFirst, Ranking::Penalty { weight: 10.0 }] {
        let s = DfoSettings {
            ranking,
            max_generations: 1000,
            ..DfoSettings::default()
        };
        let r = minimise(&cube(2, -3.0, 3.0), &s, &f, &Silent).unwrap();
        assert!((r.best.x[0] - want).abs() < 1e-3, "{ranking:?}: {r:?}");
        assert!((r.best.x[1] - want).abs() < 1e-3, "{ranking:?}: {r:?}");
        assert!(
            (r.best.score.objective + std::f64::consts::SQRT_2).abs() < 1e-4,
            "{ranking:?}: {r:?}"
        );
        if ranking == Ranking::FeasibilityFirst {
            assert!(r.best.score.is_feasible());
        } else {
            assert!(r.best.score.violation < 1e-4, "{r:?}");
        }
    }
}

#[test]
fn optimum_on_the_box() {
    let f = |x: &[f64]| Score::feasible((x[0] - 10.0).powi(2) + (x[1] + 0.5).powi(2));
    let r = minimise(&cube(2, 0.0, 5.0), &DfoSettings::default(), &f, &Silent).unwrap();
    assert_eq!(r.best.x[0], 5.0);
    assert!((r.best.x[1] - 0.0).abs() < 1e-12, "{r:?}");
}

#[test]
fn same_result_on_one_and_two_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                minimise(
                    &cube(3, -2.0, 2.0),
                    &DfoSettings {
                        seed: 7,
                        ..DfoSettings::default()
                    },
                    &|x: &[f64]| Score::feasible(rosenbrock(x)),
                    &Silent,
                )
                .unwrap()
            })
    };
    assert_eq!(run(1), run(2));
    // And another seed takes another path.
    let other = minimise(
        &cube(3, -2.0, 2.0),
        &DfoSettings {
            seed: 8,
            ..DfoSettings::default()
        },
        &|x: &[f64]| Score::feasible(rosenbrock(x)),
        &Silent,
    )
    .unwrap();
    assert_ne!(run(1).best.x, other.best.x);
}

#[test]
fn settings_errors_name_the_field() {
    let b = cube(2, 0.0, 1.0);
    let e = |s: DfoSettings| s.validate(&b).unwrap_err().to_string();
    assert!(e(DfoSettings {
        initial_step: 0.0,
        ..DfoSettings::default()
    })
    .starts_with("initial_step:"));
    assert!(e(DfoSettings {
        population: Some(1),
        ..DfoSettings::default()
    })
    .starts_with("population:"));
    assert!(e(DfoSettings {
        start: Some(vec![0.5, 2.0]),
        ..DfoSettings::default()
    })
    .starts_with("start[1]: must be in [0, 1]"));
    let e = Bounds::new(vec![0.0, 1.0], vec![1.0, 1.0])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("hi[1]: must be > lo[1]"), "{e}");
}
