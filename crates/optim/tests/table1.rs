//! Acceptance figures for Table 1 (m1 = 756 kg, m2 = 1720 kg, L0 = 20 m, t_k = 50 s): the
//! physical limit, the odd-cosine limit, law (8), and the certified optima approaching them.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_optim::{solve, Family, Problem, Solution, Status, ThrustSpec};
use tether_sim::{LawSpec, Rigid, SeriesLaw, SystemParams};

fn run(family: Family, terms: usize, thrust: Option<f64>, t_min: f64) -> Solution {
    let mut p = Problem::table1();
    p.settings.family = family;
    p.settings.terms = terms;
    p.settings.min_tension_n = t_min;
    if let Some(f) = thrust {
        p.settings.thrust_n = ThrustSpec::Fixed(f);
    }
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Optimal, "{:?}", s.message);
    assert!(s.certificate.as_ref().unwrap().certified);
    s
}

#[test]
fn physical_limits_match_the_closed_forms() {
    let p = SystemParams::table1();
    // docs/optimisation.md §7 quotes 4 significant figures: 79.03, 33.61 at 24.19, 86.27.
    let b = tether_optim::peak_lower_bound_fixed(&p, 100.0, 0.0).unwrap();
    assert_relative_eq!(b.peak_tension_n, 79.03, max_relative = 1e-4);
    let b = tether_optim::peak_lower_bound_range(&p, 0.0, 500.0, 0.0).unwrap();
    assert_relative_eq!(b.peak_tension_n, 33.61, max_relative = 1e-4);
    assert_relative_eq!(b.thrust_n, 24.19, max_relative = 1e-4);
    let o = tether_optim::odd_cosine_peak_limit(&p, 100.0, 0.0).unwrap();
    assert_relative_eq!(o.peak_tension_n, 86.27, max_relative = 1e-4);
}

#[test]
fn law8_peak_is_90_20() {
    let p = SystemParams::table1();
    let law = SeriesLaw::new(&LawSpec::paper_law8(), 20.0, 50.0).unwrap();
    let ex = Rigid::new(&p, &law).unwrap().tension_extrema();
    assert_relative_eq!(ex.max_n, 90.20, max_relative = 1e-4);
    assert_relative_eq!(ex.max_time_s, 0.0, epsilon = 1e-9);
}

#[test]
fn cosine_20_terms_within_half_percent_of_79_03() {
    let s = run(Family::Cosine, 20, Some(100.0), 0.0);
    let peak = s.peak_tension_n.unwrap();
    let lb = s.lower_bound_peak_tension_n.unwrap();
    assert_relative_eq!(lb, 79.0258, max_relative = 1e-5);
    // Measured: 79.164 N, gap 0.175 %. The bound is a true lower bound.
    assert!(peak >= lb);
    assert!(s.gap_to_bound_percent.unwrap() < 0.5, "{s:?}");
    assert_relative_eq!(s.thrust_n.unwrap(), 100.0, max_relative = 1e-12);
    // Work W = (m2/m) L0 F.
    assert_relative_eq!(
        s.work_j.unwrap(),
        1720.0 / 2476.0 * 20.0 * 100.0,
        max_relative = 1e-12
    );
}

#[test]
fn odd_cosine_approaches_symmetric_limit() {
    // Measured: 4 terms 86.757 N, 8 terms 86.416 N (0.17 % above 86.272 N).
    let limit = tether_optim::odd_cosine_peak_limit(&SystemParams::table1(), 100.0, 0.0)
        .unwrap()
        .peak_tension_n;
    let s8 = run(Family::OddCosine, 8, Some(100.0), 0.0);
    let p8 = s8.peak_tension_n.unwrap();
    assert!(p8 >= limit, "{p8} < {limit}");
    assert!(
        p8 <= limit * 1.005,
        "8 terms: {p8} not within 0.5 % of {limit}"
    );
    let s4 = run(Family::OddCosine, 4, Some(100.0), 0.0);
    let p4 = s4.peak_tension_n.unwrap();
    assert!(p4 >= p8 - 1e-6 && p4 <= limit * 1.01, "4 terms: {p4}");
    // Better than law (8) (90.20 N), worse than the unrestricted family's bound.
    assert!(p8 < 90.19);
}

#[test]
fn free_thrust_optimum_near_33_61_at_24_19() {
    // Measured (T_min = 0): 20 terms 33.801 N at 24.329 N; the optimum approaches the bound
    // from above as terms grow (30 terms: 33.700 N at 24.256 N).
    let s = run(Family::Cosine, 20, None, 0.0);
    let peak = s.peak_tension_n.unwrap();
    let f = s.thrust_n.unwrap();
    assert!(peak >= 33.6109);
    assert_relative_eq!(peak, 33.61, max_relative = 0.01);
    assert_relative_eq!(f, 24.19, max_relative = 0.01);
    assert_relative_eq!(
        s.lower_bound_peak_tension_n.unwrap(),
        33.6109,
        max_relative = 1e-5
    );
}

#[test]
fn work_objective_minimises_thrust() {
    let mut p = Problem::table1();
    p.settings.objective = tether_optim::Objective::Work;
    let s = solve(&p).unwrap();
    assert_eq!(s.status, Status::Optimal);
    let f = s.thrust_n.unwrap();
    // No law of any family needs less than m1(T_min/M + 2L0/t_k²).
    assert!(f > tether_optim::least_thrust_any_law(&p.system, 1.0));
    // The law's own least thrust (eq. (20) generalised) is just below F: F is minimal to the
    // tightening δ·m1/M of the two-stage solve.
    let law = SeriesLaw::new(s.law.as_ref().unwrap(), 20.0, 50.0).unwrap();
    let rigid = Rigid::new(&p.system.with_thrust(f), &law).unwrap();
    let least = rigid.least_thrust(1.0);
    assert!(least <= f && f - least < 1e-3, "{least} vs {f}");
    // A peak-optimal solve uses more thrust.
    let peak = solve(&Problem::table1()).unwrap();
    assert!(peak.thrust_n.unwrap() > f);
}

#[test]
fn coefficients_the_reflection_symmetry_makes_zero_are_exactly_zero() {
    // Free thrust, cosine family: the optimal set is symmetric under L(t) ↦ L0 − L(t_k − t),
    // so c_2 = c_4 = … = 0 (docs/optimisation.md). Exactly, not as rounding noise.
    let s = tether_optim::solve(&Problem::table1()).unwrap();
    assert_eq!(s.status, tether_optim::Status::Optimal);
    let Some(tether_sim::LawSpec::Cosine { coefficients: c }) = s.law else {
        panic!("a cosine law");
    };
    for (k, v) in c.iter().enumerate().skip(2).step_by(2) {
        assert!(*v == 0.0, "c_{k} = {v:e}, not exactly 0");
    }
    assert!(c[0] == 1.0, "c_0 = 1 − Σ even = {}", c[0]);
    assert!(s.certificate.unwrap().certified);
}
