//! `verify` on the paper's laws: Fig. 3's a1 = 0.6 goes slack, a1 = 1 (law (8)) passes, and a
//! law that reaches L = 0 early collides.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_optim::{verify, Requirements};
use tether_sim::{LawSpec, SystemParams};

#[test]
fn fig3_a1_0_6_goes_slack_at_t_k() {
    let p = SystemParams::table1();
    let law = LawSpec::OddCosine {
        coefficients: vec![0.6, 0.4],
    };
    let v = verify(&p, &law, &Requirements::default()).unwrap();
    assert!(!v.ok);
    let first = v.first_violation.unwrap();
    assert!(first.requirement.contains("tension"), "{first:?}");
    // T = M(F/m1 + L0ω²/2 (0.6 cos θ + 3.6 cos 3θ)). The interior local minimum
    // (sin²θ = 33/43.2, θ ≈ 1.065) has 0.6cosθ + 3.6cos3θ ≈ −3.30, but θ = π gives −4.2:
    // the minimum is at t_k = 50 s, T = M(100/756 − 4.2·10·(π/50)²) ≈ −17.6 N.
    let m = p.reduced_mass();
    let w = std::f64::consts::PI / 50.0;
    let t_end = m * (100.0 / 756.0 - 4.2 * 10.0 * w * w);
    assert_relative_eq!(first.time_s, 50.0, epsilon = 1e-9);
    assert_relative_eq!(first.value, t_end, max_relative = 1e-12);
    // It first drops to zero where T = 0 near the end: bisect T(t) on [40, 50].
    let tension = |t: f64| {
        let th = w * t;
        m * (100.0 / 756.0 + 10.0 * w * w * (0.6 * th.cos() + 3.6 * (3.0 * th).cos()))
    };
    let (mut a, mut b) = (40.0, 50.0);
    for _ in 0..100 {
        let c = 0.5 * (a + b);
        if tension(c) > 0.0 {
            a = c;
        } else {
            b = c;
        }
    }
    assert_relative_eq!(first.first_failure_s.unwrap(), a, epsilon = 1e-7);
}

#[test]
fn law8_passes() {
    let v = verify(
        &SystemParams::table1(),
        &LawSpec::paper_law8(),
        &Requirements::default(),
    )
    .unwrap();
    assert!(v.ok && v.first_violation.is_none());
    let t = v
        .checks
        .iter()
        .find(|c| c.requirement.contains("tension"))
        .unwrap();
    // min T = M(F/m1 − L0ω²/2) at t_k
    let p = SystemParams::table1();
    let w = std::f64::consts::PI / 50.0;
    assert_relative_eq!(
        t.value,
        p.reduced_mass() * (100.0 / 756.0 - 10.0 * w * w),
        max_relative = 1e-12
    );
    // Reel-in and limits: law (8) has |L̇| ≤ L0ω/2 = 0.628 m/s, |L̈| ≤ L0ω²/2.
    let req = Requirements {
        reel_in_only: true,
        max_reel_speed_mps: Some(0.6),
        ..Requirements::default()
    };
    let v = verify(&p, &LawSpec::paper_law8(), &req).unwrap();
    let f = v.first_violation.unwrap();
    assert!(f.requirement.contains("reel speed"));
    assert_relative_eq!(f.value, 10.0 * w, max_relative = 1e-12);
    assert_relative_eq!(f.time_s, 25.0, max_relative = 1e-9);
}

#[test]
fn early_zero_length_is_a_collision() {
    // L = L0/2 (1 − 0.5 cos ωt + 1.5 cos 3ωt): at ωt = π/3, 1 + (−0.25) − 1.5 < 0.
    let law = LawSpec::OddCosine {
        coefficients: vec![-0.5, 1.5],
    };
    let v = verify(&SystemParams::table1(), &law, &Requirements::default()).unwrap();
    assert!(!v.ok);
    let c = v
        .checks
        .iter()
        .find(|c| c.requirement.contains("collision"))
        .unwrap();
    assert!(!c.ok);
    assert!(c.value < 50.0 / 3.0, "{c:?}");
    // The first root of 1 − 0.5 cos θ + 1.5 cos 3θ, by bisection on θ ∈ [0, π/3].
    let g = |th: f64| 1.0 - 0.5 * th.cos() + 1.5 * (3.0 * th).cos();
    let (mut a, mut b) = (0.0, std::f64::consts::PI / 3.0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if g(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    assert_relative_eq!(c.value, a * 50.0 / std::f64::consts::PI, epsilon = 1e-8);
    // A boundary-condition miss is a failed check, not an error.
    let bad = LawSpec::OddCosine {
        coefficients: vec![0.6, 0.3],
    };
    let v = verify(&SystemParams::table1(), &bad, &Requirements::default()).unwrap();
    assert!(!v.ok);
    assert!(v.first_violation.unwrap().requirement.starts_with("L(0)"));
    // A law with too few coefficients is an input error.
    let e = verify(
        &SystemParams::table1(),
        &LawSpec::Cosine {
            coefficients: vec![2.0],
        },
        &Requirements::default(),
    );
    assert!(e.is_err());
}

/// |L̇| of law (8) at time t, from tether-sim's own evaluation of the law.
fn law8_speed(t: f64) -> f64 {
    let p = SystemParams::table1();
    let law = tether_sim::SeriesLaw::new(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s)
        .unwrap();
    law.eval(t).ldot.abs()
}

#[test]
fn reel_speed_first_fails_at_its_first_crossing_not_at_its_worst() {
    // Law (8): L̇ = −(L0ω/2) sin ωt, |L̇| peaks at 0.628 m/s at t_k/2 = 25 s and first
    // exceeds 0.5 m/s where sin ωt = 0.5/(L0ω/2), i.e. t = asin(0.5·50/(10π))/ω = 14.647 s.
    let req = Requirements {
        max_reel_speed_mps: Some(0.5),
        ..Requirements::default()
    };
    let v = verify(&SystemParams::table1(), &LawSpec::paper_law8(), &req).unwrap();
    let c = v.first_violation.unwrap();
    assert!(c.requirement.contains("reel speed"), "{c:?}");
    assert_relative_eq!(c.time_s, 25.0, max_relative = 1e-9);
    let w = std::f64::consts::PI / 50.0;
    let expected = (0.5 / (10.0 * w)).asin() / w;
    let first = c.first_failure_s.unwrap();
    assert_relative_eq!(first, expected, max_relative = 1e-9);
    assert_relative_eq!(first, 14.647, epsilon = 5e-4);
    // Independently: the law's own L̇ is at the limit there and below it just before.
    assert_relative_eq!(law8_speed(first), 0.5, max_relative = 1e-9);
    assert!((0..1000).all(|i| law8_speed(first * i as f64 / 1000.0) < 0.5));
}

#[test]
fn reel_accel_first_fails_at_its_first_crossing_and_checks_are_ordered_by_time() {
    // Law (8): L̈ = −(L0ω²/2) cos ωt, |L̈| = 0.0395 m/s² at both ends; 0.03 m/s² is first
    // exceeded at t = 0 and the speed limit 0.5 m/s at 14.647 s: acceleration comes first.
    let req = Requirements {
        max_reel_speed_mps: Some(0.5),
        max_reel_accel_mps2: Some(0.03),
        ..Requirements::default()
    };
    let v = verify(&SystemParams::table1(), &LawSpec::paper_law8(), &req).unwrap();
    let first = v.first_violation.unwrap();
    assert!(first.requirement.contains("acceleration"), "{first:?}");
    assert_relative_eq!(first.first_failure_s.unwrap(), 0.0, epsilon = 1e-12);
    let times: Vec<f64> = v.checks.iter().filter_map(|c| c.first_failure_s).collect();
    assert_eq!(times.len(), 2);
    assert!(times.windows(2).all(|p| p[0] <= p[1]), "{times:?}");
    // L = L0/2 (1.1 + cos θ − 0.1 cos 2θ): L̈ = −(L0ω²/2)(cos θ − 0.4 cos 2θ), |L̈| is 0.6 and
    // 1.4 (units of L0ω²/2) at the ends, so a limit of 1.0 is first crossed inside, where
    // −cos θ + 0.4 cos 2θ = 1 (bisected here independently).
    let w = std::f64::consts::PI / 50.0;
    let a_scale = 10.0 * w * w;
    let law = LawSpec::Cosine {
        coefficients: vec![1.1, 1.0, -0.1],
    };
    let req = Requirements {
        max_reel_accel_mps2: Some(a_scale),
        ..Requirements::default()
    };
    let v = verify(&SystemParams::table1(), &law, &req).unwrap();
    let c = v.first_violation.unwrap();
    assert!(c.requirement.contains("acceleration"), "{c:?}");
    assert_relative_eq!(c.value, 1.4 * a_scale, max_relative = 1e-12);
    assert_relative_eq!(c.time_s, 50.0, max_relative = 1e-12);
    let h = |th: f64| -th.cos() + 0.4 * (2.0 * th).cos() - 1.0;
    let (mut a, mut b) = (0.0, std::f64::consts::PI);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if h(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    assert_relative_eq!(c.first_failure_s.unwrap(), a / w, max_relative = 1e-9);
}

#[test]
fn reel_in_first_fails_where_q_changes_sign() {
    // L = L0/2 (0.5 + cos θ + 0.5 cos 2θ): L̇ = −(L0ω/2) sin θ (1 + 2 cos θ) turns positive at
    // cos θ = −1/2, i.e. t = 2 t_k/3.
    let law = LawSpec::Cosine {
        coefficients: vec![0.5, 1.0, 0.5],
    };
    let req = Requirements {
        reel_in_only: true,
        ..Requirements::default()
    };
    let v = verify(&SystemParams::table1(), &law, &req).unwrap();
    let c = v
        .checks
        .iter()
        .find(|c| c.requirement.contains("reel-in"))
        .unwrap();
    assert!(!c.ok);
    assert_relative_eq!(c.first_failure_s.unwrap(), 100.0 / 3.0, max_relative = 1e-9);
    assert!(c.time_s > 100.0 / 3.0);
}
