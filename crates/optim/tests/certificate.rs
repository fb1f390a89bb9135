//! The certificate is a true minimum: a dense evaluation never goes below the certified bound,
//! and the bound is at least T_min; reel limits are certified and agree with `verify`.
#![allow(clippy::unwrap_used)]

use tether_optim::{solve, solve_on_grid, verify, Problem, Requirements, Status, ThrustSpec};
use tether_sim::{Rigid, SeriesLaw};

#[test]
fn dense_evaluation_never_below_certified_bound() {
    for (terms, thrust, t_min) in [(12, None, 1.0), (22, Some(100.0), 0.0), (8, None, 5.0)] {
        let mut p = Problem::table1();
        p.settings.terms = terms;
        p.settings.min_tension_n = t_min;
        if let Some(f) = thrust {
            p.settings.thrust_n = ThrustSpec::Fixed(f);
        }
        let s = solve(&p).unwrap();
        assert_eq!(s.status, Status::Optimal);
        let cert = s.certificate.as_ref().unwrap();
        assert!(cert.certified);
        assert!(cert.tension.bound >= t_min);
        let law = SeriesLaw::new(s.law.as_ref().unwrap(), 20.0, 50.0).unwrap();
        let rigid = Rigid::new(&p.system.with_thrust(s.thrust_n.unwrap()), &law).unwrap();
        let n = 100_000;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=n {
            let t = 50.0 * i as f64 / n as f64;
            let v = rigid.tension(t);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        assert!(lo >= cert.tension.bound, "{lo} < {}", cert.tension.bound);
        assert!(hi <= cert.peak_upper_bound_n);
        // The exact extrema lie between the dense samples' and the certified bounds.
        assert!(s.min_tension_n.unwrap() <= lo && s.min_tension_n.unwrap() >= cert.tension.bound);
        assert!(
            s.peak_tension_n.unwrap() >= hi && s.peak_tension_n.unwrap() <= cert.peak_upper_bound_n
        );
        // The exchange met the tightened floor T_min + δ to its tolerance (1e-6 N).
        assert!(s.min_tension_n.unwrap() >= t_min + cert.tightening_n - p.settings.tolerance_n);
    }
}

#[test]
fn reel_limits_are_certified_and_verified() {
    let mut p = Problem::table1();
    p.settings.terms = 14;
    // The unconstrained optimum closes at up to ~0.8 m/s with accelerations ~0.032 m/s²; a
    // trapezoid at 0.6 m/s needs ≥ 0.036 m/s², so both limits shape the law.
    p.settings.max_reel_speed_mps = Some(0.6);
    p.settings.max_reel_accel_mps2 = Some(0.06);
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Optimal, "{:?}", s.message);
    let cert = s.certificate.as_ref().unwrap();
    assert!(cert.reel_speed.as_ref().unwrap().ok);
    assert!(cert.reel_accel_upper.as_ref().unwrap().ok);
    assert!(cert.reel_in.as_ref().unwrap().ok);
    let req = Requirements {
        min_tension_n: 1.0,
        reel_in_only: true,
        max_reel_speed_mps: Some(0.6),
        max_reel_accel_mps2: Some(0.06),
    };
    let v = verify(
        &p.system.with_thrust(s.thrust_n.unwrap()),
        s.law.as_ref().unwrap(),
        &req,
    )
    .unwrap();
    assert!(v.ok, "{v:?}");
    // Optimal with the limits too: a brute-force LP with every row at 2000 uniform points (an
    // independent relaxation, no tightening) agrees to the tightenings δ = 1e-6 relative that
    // the exchange applies to each of the three constraints.
    let g = solve_on_grid(&p, 2000).unwrap();
    approx::assert_relative_eq!(
        s.peak_tension_n.unwrap(),
        g.peak_tension_n.unwrap(),
        max_relative = 3e-6
    );
    assert!(s.peak_tension_n.unwrap() >= g.peak_tension_n.unwrap());
    // The limits cost peak tension relative to the unconstrained optimum.
    let mut free = p.clone();
    free.settings.max_reel_speed_mps = None;
    free.settings.max_reel_accel_mps2 = None;
    let f = solve(&free).unwrap();
    assert!(f.peak_tension_n.unwrap() < s.peak_tension_n.unwrap());
}
