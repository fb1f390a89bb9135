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
    assert!(least > tether_optim::bound::least_thrust_any_law(&p.system, 1.0));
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
