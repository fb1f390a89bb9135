//! Infeasible problems are answers with an actionable message; invalid settings are errors
//! naming the field.
#![allow(clippy::unwrap_used)]

use tether_optim::{solve, OptimError, Problem, Status, ThrustRange, ThrustSpec};

#[test]
fn thrust_max_below_family_need() {
    let mut p = Problem::table1();
    p.settings.thrust_n = ThrustSpec::Range(ThrustRange {
        min: 0.0,
        max: 14.0,
    });
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Infeasible);
    let msg = s.message.unwrap();
    let least = s.least_thrust_n.unwrap();
    assert!(least > 14.0);
    // Measured: 15.17 N (the physical minimum for any law is 13.54 N).
    assert!(least > tether_optim::least_thrust_any_law(&p.system, 1.0));
    assert!(
        msg.starts_with("infeasible: thrust max 14 N is below the")
            && msg.contains(&format!(
                "{least:.2} N this family (cosine, 12 terms, T_min 1 N"
            )),
        "{msg}"
    );
    assert!(s.law.is_none() && s.peak_tension_n.is_none());
    // Just above the reported least thrust the problem is feasible.
    p.settings.thrust_n = ThrustSpec::Range(ThrustRange {
        min: 0.0,
        max: least * 1.01,
    });
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Optimal, "{:?}", s.message);
    // Fixed thrust below the need.
    p.settings.thrust_n = ThrustSpec::Fixed(12.0);
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Infeasible);
    assert!(s
        .message
        .unwrap()
        .starts_with("infeasible: thrust 12 N is below the"));
}

#[test]
fn min_tension_too_high() {
    let mut p = Problem::table1();
    // T ≥ 400 N needs F ≥ m1·400/M ≈ 576 N > 500 N.
    p.settings.min_tension_n = 400.0;
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Infeasible);
    assert!(s.message.unwrap().contains("T_min 400 N"));
    assert!(s.least_thrust_n.unwrap() > 576.0);
}

fn field(e: OptimError) -> String {
    match e {
        OptimError::InvalidSetting { field, .. } => field.to_string(),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn invalid_settings_name_the_field() {
    let mut p = Problem::table1();
    p.settings.terms = 0;
    assert_eq!(field(solve(&p).unwrap_err()), "settings.terms");
    let mut p = Problem::table1();
    p.settings.min_tension_n = -1.0;
    assert_eq!(field(solve(&p).unwrap_err()), "settings.min_tension_n");
    let mut p = Problem::table1();
    p.settings.thrust_n = ThrustSpec::Range(ThrustRange {
        min: 50.0,
        max: 10.0,
    });
    assert_eq!(field(solve(&p).unwrap_err()), "settings.thrust_n.min");
    let mut p = Problem::table1();
    p.settings.model = "viscoelastic".into();
    assert_eq!(field(solve(&p).unwrap_err()), "settings.model");
    let mut p = Problem::table1();
    p.system.tug_mass_kg = -1.0;
    let e = solve(&p).unwrap_err();
    assert_eq!(e.to_string(), "system.tug_mass_kg: must be > 0, got -1");
}

/// Unoptimised, Clarabel and the polish take minutes at 120 terms (0.6 s each in release), so
/// this runs with `cargo test --release`.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "minutes unoptimised: run with cargo test --release"
)]
fn the_largest_accepted_terms_solve() {
    // Every accepted `terms` must work: the two largest (they ended in Clarabel's
    // NumericalError before the LP's columns were scaled by 1/k²).
    for terms in [tether_optim::MAX_TERMS - 1, tether_optim::MAX_TERMS] {
        let mut p = Problem::table1();
        p.settings.terms = terms;
        let s = solve(&p).unwrap();
        assert_eq!(s.status, Status::Optimal, "{terms}: {:?}", s.message);
        assert!(s.certificate.unwrap().certified);
        // Within 0.1 % of the physical limit 33.61 N (34.61 N with T_min = 1 N).
        assert!(s.gap_to_bound_percent.unwrap() < 0.1, "{terms}");
    }
    let mut p = Problem::table1();
    p.settings.terms = tether_optim::MAX_TERMS + 1;
    assert_eq!(field(solve(&p).unwrap_err()), "settings.terms");
}

#[test]
fn absurd_limits_and_lp_sizes_are_rejected_up_front() {
    let mut p = Problem::table1();
    p.settings.max_reel_speed_mps = Some(1e300);
    let e = solve(&p).unwrap_err();
    assert_eq!(field(e.clone()), "settings.max_reel_speed_mps");
    assert!(e.to_string().contains("got 1e300"), "{e}");
    let mut p = Problem::table1();
    p.settings.max_reel_accel_mps2 = Some(1e300);
    assert_eq!(
        field(solve(&p).unwrap_err()),
        "settings.max_reel_accel_mps2"
    );
    // The largest accepted limit gives a finite certificate.
    let mut p = Problem::table1();
    p.settings.max_reel_speed_mps = Some(tether_optim::MAX_REEL_SPEED_MPS);
    p.settings.max_reel_accel_mps2 = Some(tether_optim::MAX_REEL_ACCEL_MPS2);
    let s = solve(&p).unwrap();
    let c = s.certificate.unwrap();
    assert!(c.certified);
    for b in [c.reel_speed.unwrap(), c.reel_accel_upper.unwrap()] {
        assert!(b.bound.is_finite() && b.margin.is_finite(), "{b:?}");
    }
    // samples × terms beyond the LP size limit names samples, the limit and why.
    let mut p = Problem::table1();
    p.settings.terms = 120;
    p.settings.samples = 100_000;
    let e = solve(&p).unwrap_err();
    assert_eq!(field(e.clone()), "settings.samples");
    let m = e.to_string();
    assert!(m.contains("must be in 8..=10000"), "{m}");
    p.settings.samples = 5_000;
    let m = solve(&p).unwrap_err().to_string();
    assert!(m.contains("must be <= 1000 with 120 terms"), "{m}");
}
