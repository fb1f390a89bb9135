//! Properties over random systems, settings and laws (proptest, a bounded number of cases):
//! the certified minimum tension is never above a dense evaluation of the returned law, and
//! the certified peak bound never below it.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use tether_optim::{solve, Family, Problem, Status, ThrustRange, ThrustSpec};
use tether_sim::{Rigid, SeriesLaw, SystemParams};

/// A random two-body system near Table 1's scale.
fn system() -> impl Strategy<Value = SystemParams> {
    (
        200.0..2000.0f64,
        500.0..5000.0f64,
        5.0..60.0f64,
        20.0..120.0f64,
    )
        .prop_map(|(m1, m2, l0, tk)| SystemParams {
            tug_mass_kg: m1,
            debris_mass_kg: m2,
            initial_length_m: l0,
            duration_s: tk,
            ..SystemParams::table1()
        })
}

/// A random problem: family, terms, thrust (free in a range or fixed), T_min, reel-in.
fn problem() -> impl Strategy<Value = Problem> {
    (
        system(),
        prop_oneof![Just(Family::Cosine), Just(Family::OddCosine)],
        2usize..16,
        prop::option::of(1.5..4.0f64),
        0.0..5.0f64,
        any::<bool>(),
    )
        .prop_map(|(system, family, terms, fixed, t_min, reel_in)| {
            let mut p = Problem {
                system,
                settings: Default::default(),
            };
            p.settings.family = family;
            p.settings.terms = terms;
            p.settings.min_tension_n = t_min;
            p.settings.reel_in_only = reel_in;
            // A fixed thrust a factor above the least any law needs, or a wide range.
            let least = tether_optim::least_thrust_any_law(&system, t_min);
            p.settings.thrust_n = match fixed {
                Some(k) => ThrustSpec::Fixed(k * least),
                None => ThrustSpec::Range(ThrustRange {
                    min: 0.0,
                    max: 20.0 * least,
                }),
            };
            p
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn certified_minimum_is_never_above_a_dense_evaluation(p in problem()) {
        let s = solve(&p).unwrap();
        prop_assume!(s.status == Status::Optimal);
        let cert = s.certificate.clone().unwrap();
        prop_assert!(cert.certified);
        let sys = p.system.with_thrust(s.thrust_n.unwrap());
        let law = SeriesLaw::new(
            s.law.as_ref().unwrap(),
            sys.initial_length_m,
            sys.duration_s,
        )
        .unwrap();
        let rigid = Rigid::new(&sys, &law).unwrap();
        let n = 20_000;
        for i in 0..=n {
            let t = sys.duration_s * i as f64 / n as f64;
            let v = rigid.tension(t);
            prop_assert!(v >= cert.tension.bound, "T({t}) = {v} < {}", cert.tension.bound);
            prop_assert!(v <= cert.peak_upper_bound_n, "T({t}) = {v} > peak bound");
        }
        prop_assert!(cert.tension.bound >= p.settings.min_tension_n);
    }
}
