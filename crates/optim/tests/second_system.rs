//! A second system (m1 = 300 kg, m2 = 5000 kg, L0 = 50 m, t_k = 200 s): the closed-form bound
//! against an independent construction, and the exchange against a brute-force fine-grid LP.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_optim::{solve, solve_on_grid, Problem, Status, ThrustSpec};
use tether_sim::SystemParams;

fn system() -> SystemParams {
    SystemParams {
        tug_mass_kg: 300.0,
        debris_mass_kg: 5000.0,
        thrust_n: 10.0,
        initial_length_m: 50.0,
        duration_s: 200.0,
        tether: tether_sim::Tether {
            stiffness_n: 0.0,
            damping_ns: 0.0,
            ..tether_sim::Tether::default()
        },
    }
}

/// Farthest distance in t_k with closing acceleration `a` and braking `b` (triangular speed
/// profile), by stepping the speed with a fine time step (independent of the closed form).
fn distance(a: f64, b: f64, tk: f64) -> f64 {
    let n = 200_000;
    let dt = tk / n as f64;
    let t_switch = b * tk / (a + b);
    let (mut v, mut d) = (0.0_f64, 0.0);
    for i in 0..n {
        // Mean acceleration over the step, so that the switch inside a step is exact in v.
        let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
        let before = (t_switch.min(t1) - t0).max(0.0);
        let acc = (a * before - b * (dt - before)) / dt;
        let v1 = v + acc * dt;
        d += 0.5 * (v + v1) * dt;
        v = v1;
    }
    d
}

#[test]
fn closed_form_bound_matches_independent_construction() {
    let p = system();
    let m = p.reduced_mass();
    for (f, t_min) in [(10.0, 0.0), (4.0, 1.0), (25.0, 0.5)] {
        let b = tether_optim::peak_lower_bound_fixed(&p, f, t_min).unwrap();
        let a = b.peak_tension_n / m - f / p.tug_mass_kg;
        let brake = f / p.tug_mass_kg - t_min / m;
        // With the bound's closing acceleration the triangle covers exactly L0 (to the
        // midpoint rule's O(dt²) error).
        assert_relative_eq!(distance(a, brake, 200.0), 50.0, max_relative = 1e-6);
    }
    // Free thrust: a scan over F never beats the closed-form minimum 4cM + T_min.
    let best = tether_optim::peak_lower_bound_range(&p, 0.0, 1000.0, 1.0).unwrap();
    let c = 2.0 * 50.0 / (200.0 * 200.0);
    assert_relative_eq!(best.peak_tension_n, 4.0 * c * m + 1.0, max_relative = 1e-13);
    let scan = (1..4000)
        .filter_map(|i| tether_optim::peak_lower_bound_fixed(&p, 0.01 * i as f64, 1.0))
        .map(|b| b.peak_tension_n)
        .fold(f64::INFINITY, f64::min);
    assert!(scan >= best.peak_tension_n && scan < best.peak_tension_n * 1.001);
}

#[test]
fn exchange_agrees_with_brute_force_grid() {
    let mut p = Problem {
        system: system(),
        settings: Default::default(),
    };
    p.settings.terms = 10;
    for thrust in [ThrustSpec::Fixed(10.0), ThrustSpec::default()] {
        p.settings.thrust_n = thrust;
        let s = solve(&p).unwrap();
        assert_eq!(s.status, Status::Optimal);
        let g = solve_on_grid(&p, 20_000).unwrap();
        let (ps, pg) = (s.peak_tension_n.unwrap(), g.peak_tension_n.unwrap());
        // The brute force's discretisation error at 20,000 points is ~M2 h²/8 ≈ 1e-8 N; the
        // exchange's tightening δ = 1e-6·(M L0 ω²/2 + T_min) moves its peak by about as much
        // relative. Measured difference: see the assertion message on failure.
        assert_relative_eq!(ps, pg, max_relative = 2e-6);
        assert!(ps >= s.lower_bound_peak_tension_n.unwrap());
        assert_relative_eq!(
            s.thrust_n.unwrap(),
            g.thrust_n.unwrap(),
            max_relative = 1e-3
        );
    }
}
