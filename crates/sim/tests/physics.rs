//! Known-answer tests of the models: closed forms, conservation laws, independent methods that
//! must agree, and the paper's figures.
#![allow(clippy::unwrap_used, missing_docs)]

use approx::{assert_abs_diff_eq, assert_relative_eq};
use tether_sim::viscoelastic::idx;
use tether_sim::*;

fn law8() -> LengthLaw {
    LengthLaw::from_spec(&LawSpec::paper_law8(), 20.0, 50.0).unwrap()
}

fn odd(a: &[f64]) -> LawSpec {
    LawSpec::OddCosine {
        coefficients: a.to_vec(),
    }
}

fn continue_through(integrator: Integrator) -> SimSettings {
    SimSettings {
        integrator,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    }
}

fn times(r: &SimResult, kind: EventKind) -> Vec<f64> {
    r.events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| e.time_s)
        .collect()
}

#[test]
fn eq20_least_thrust_for_law8_is_29_85_n() {
    let p = SystemParams::table1();
    let law = SeriesLaw::new(&LawSpec::paper_law8(), 20.0, 50.0).unwrap();
    let rigid = Rigid::new(&p, &law).unwrap();
    let exact = p.tug_mass_kg * p.initial_length_m * p.omega().powi(2) / 2.0;
    // The generalised bound comes from the exact maximum of L̈ (a root-finding result): it equals
    // eq. (20) to rounding.
    assert_relative_eq!(rigid.least_thrust(0.0), exact, max_relative = 1e-12);
    assert_abs_diff_eq!(exact, 29.85, epsilon = 0.005);
    // At that thrust the minimum tension is zero, at t_k (docs/model.md, erratum E4: not where (19) says).
    let at = Rigid::new(&p.with_thrust(exact), &law)
        .unwrap()
        .tension_extrema();
    assert_abs_diff_eq!(at.min_n, 0.0, epsilon = 1e-9);
    assert_relative_eq!(at.min_time_s, 50.0, max_relative = 1e-9);
}

#[test]
fn work_closed_form_matches_quadrature() {
    let p = SystemParams::table1();
    for spec in [
        odd(&[1.0]),
        odd(&[0.5, 0.25, 0.25]),
        odd(&[0.2, 0.2, 0.6]),
        odd(&[1.3, -0.3]),
    ] {
        let law = SeriesLaw::new(&spec, 20.0, 50.0).unwrap();
        let rigid = Rigid::new(&p, &law).unwrap();
        // Eq. (23): W = (m2/m) L0 F = 1389.34 J for Table 1, whatever the coefficients.
        assert_relative_eq!(
            rigid.work_closed_form(),
            1720.0 / 2476.0 * 20.0 * 100.0,
            max_relative = 1e-14
        );
        // 5-point Gauss–Legendre on 200 panels integrates these smooth trigonometric
        // polynomials to near machine precision.
        assert_relative_eq!(
            rigid.work_quadrature(50.0, 200),
            rigid.work_closed_form(),
            max_relative = 1e-10
        );
    }
}

#[test]
fn fig3_a1_0_6_gives_negative_tension_and_a1_1_does_not() {
    let p = SystemParams::table1();
    let mins: Vec<f64> = [1.0, 0.9, 0.8, 0.7, 0.6]
        .iter()
        .map(|a1| {
            let law = SeriesLaw::new(&odd(&[*a1, 1.0 - a1]), 20.0, 50.0).unwrap();
            let ex = Rigid::new(&p, &law).unwrap().tension_extrema();
            // The exact minimum is no larger than any sample of T.
            let rigid = Rigid::new(&p, &law).unwrap();
            for i in 0..=5000 {
                assert!(rigid.tension(50.0 * i as f64 / 5000.0) >= ex.min_n - 1e-9);
            }
            ex.min_n
        })
        .collect();
    assert!(mins[0] > 0.0, "a1 = 1: {}", mins[0]);
    assert!(mins[4] < 0.0, "a1 = 0.6: {}", mins[4]);
    // For n = 1 the tension at t_k is M(F/m1 − L0ω²/2 (a1 + 9 a3)); with all a >= 0 that is the
    // minimum (docs/model.md, erratum E4), so it falls linearly as a1 decreases.
    let m = p.reduced_mass();
    let w2 = p.omega().powi(2);
    for (a1, min) in [1.0, 0.9, 0.8, 0.7, 0.6].iter().zip(&mins) {
        let at_tk = m * (100.0 / 756.0 - 10.0 * w2 * (a1 + 9.0 * (1.0 - a1)));
        assert_relative_eq!(*min, at_tk, max_relative = 1e-9);
    }
    // The rigid run reports the slack interval of a1 = 0.6 as an event pair.
    let law = LengthLaw::from_spec(&odd(&[0.6, 0.4]), 20.0, 50.0).unwrap();
    let set = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    let r = simulate(
        &p.with_tension(TensionForm::Paper),
        &law,
        &InitialState::at_rest(20.0),
        &set,
    )
    .unwrap();
    assert_eq!(times(&r, EventKind::Slack).len(), 1);
    assert!(!r.summary.slack_intervals.is_empty());
}

#[test]
fn rigid_run_follows_the_closed_form_and_docks_where_l_meets_the_radius() {
    let p = SystemParams::table1();
    let law = law8();
    let set = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    let r = simulate(
        &p.with_tension(TensionForm::Paper),
        &law,
        &InitialState::at_rest(20.0),
        &set,
    )
    .unwrap();
    let d = r.summary.docking.unwrap();
    // L = 10 (1 + cos ωt) = 0.05  ⇔  t = t_k − acos(1 − 0.005)/ω.
    let w = std::f64::consts::PI / 50.0;
    let t_dock = (1.0 - 0.005f64).acos();
    assert_relative_eq!(d.time_s, 50.0 - t_dock / w, max_relative = 1e-10);
    assert_relative_eq!(
        d.relative_speed_mps,
        10.0 * w * t_dock.sin(),
        max_relative = 1e-9
    );
    // Positions: x1 − x2 = L, and the centre of mass moves under F/m.
    for s in &r.trajectory {
        assert_abs_diff_eq!(
            s.tug_position_m - s.debris_position_m,
            s.length_m,
            epsilon = 1e-12
        );
        let xc = (756.0 * s.tug_position_m + 1720.0 * s.debris_position_m) / 2476.0;
        let xc_exact = 756.0 * 20.0 / 2476.0 + 0.5 * 100.0 / 2476.0 * s.time_s * s.time_s;
        assert_abs_diff_eq!(xc, xc_exact, epsilon = 1e-10);
    }
    // Peak tension of law (8) at t = 0: M (F/m1 + L0 ω²/2) = 90.20 N.
    assert_abs_diff_eq!(r.summary.peak_tension_n, 90.20, epsilon = 0.005);
    assert_abs_diff_eq!(r.summary.peak_tension_time_s, 0.0, epsilon = 1e-9);
}

#[test]
fn stiff_viscoelastic_tether_converges_to_the_rigid_closed_form() {
    // Start each run on the rigid solution (stretched by T(0)/EA, at rest) so no transient is
    // excited; the remaining difference is the quasi-static lag, O(1/EA).
    let law = law8();
    let series = law.as_series().unwrap().clone();
    let mut errs = Vec::new();
    for ea in [1e5, 1e6, 1e7] {
        let p = SystemParams {
            tether: tether_sim::Tether {
                stiffness_n: ea,
                ..tether_sim::Tether::default()
            },
            ..SystemParams::table1()
        };
        let rigid = Rigid::new(&p, &series).unwrap();
        let t0 = rigid.tension(0.0);
        let init = InitialState::stretched(20.0, 1.0 + t0 / ea);
        let set = SimSettings {
            rtol: 1e-10,
            atol: 1e-12,
            output_step_s: 0.5,
            ..SimSettings::default()
        };
        let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set).unwrap();
        assert!(!r.summary.collided);
        let worst = r
            .trajectory
            .iter()
            .filter(|s| s.time_s <= 45.0)
            .map(|s| (s.tension_n - rigid.tension(s.time_s)).abs())
            .fold(0.0, f64::max);
        errs.push(worst);
    }
    // Each tenfold stiffer tether tracks the rigid tension at least five times better, and the
    // stiffest within 0.1 N of 90 N.
    assert!(
        errs[1] < errs[0] / 5.0 && errs[2] < errs[1] / 5.0,
        "{errs:?}"
    );
    assert!(errs[2] < 0.1, "{errs:?}");
}

#[test]
fn fig4d_collides_near_13_and_33_s_and_fig5_does_not() {
    let p = SystemParams::table1();
    let r = simulate(
        &p.with_tension(TensionForm::Paper),
        &law8(),
        &InitialState::stretched(20.0, 1.3),
        &continue_through(Integrator::Rk4),
    )
    .unwrap();
    let c = times(&r, EventKind::Collision);
    assert_eq!(c.len(), 2, "{c:?}");
    // The paper reads t1 ≈ 13 s and t2 ≈ 33 s off its plot.
    assert_abs_diff_eq!(c[0], 13.0, epsilon = 1.0);
    assert_abs_diff_eq!(c[1], 33.0, epsilon = 1.0);
    assert_eq!(r.summary.first_collision_s, Some(c[0]));
    // By default a run stops at the first collision.
    let stop = simulate(
        &p.with_tension(TensionForm::Paper),
        &law8(),
        &InitialState::stretched(20.0, 1.3),
        &SimSettings::default(),
    )
    .unwrap();
    assert_eq!(stop.summary.end_reason, EndReason::Collision);
    assert_abs_diff_eq!(stop.summary.end_time_s, c[0], epsilon = 1e-3);
    // Fig. 5: F = 150 N, the paper's tension form: no collision, docking.
    let r5 = simulate(
        &p.with_thrust(150.0).with_tension(TensionForm::Paper),
        &law8(),
        &InitialState::stretched(20.0, 1.3),
        &SimSettings::default(),
    )
    .unwrap();
    assert!(!r5.summary.collided);
    assert_eq!(r5.summary.end_reason, EndReason::Docking);
    // … but a tether that cannot push does collide at 150 N.
    let r5n = simulate(
        &p.with_thrust(150.0)
            .with_tension(TensionForm::NoCompression),
        &law8(),
        &InitialState::stretched(20.0, 1.3),
        &SimSettings::default(),
    )
    .unwrap();
    assert!(r5n.summary.collided);
    assert!(r5n.summary.min_tension_n >= 0.0);
}

#[test]
fn rk4_and_dopri_agree_on_event_times() {
    let p = SystemParams::table1();
    for (factor, form) in [
        (1.3, TensionForm::Paper),
        (0.85, TensionForm::Paper),
        (1.3, TensionForm::NoCompression),
        (1.15, TensionForm::NoCompression),
    ] {
        let init = InitialState::stretched(20.0, factor);
        let a = simulate(
            &p.with_tension(form),
            &law8(),
            &init,
            &continue_through(Integrator::Rk4),
        )
        .unwrap();
        let b = simulate(
            &p.with_tension(form),
            &law8(),
            &init,
            &continue_through(Integrator::Dopri5),
        )
        .unwrap();
        let ka: Vec<EventKind> = a.events.iter().map(|e| e.kind).collect();
        let kb: Vec<EventKind> = b.events.iter().map(|e| e.kind).collect();
        assert_eq!(ka, kb, "factor {factor} {form:?}");
        for (ea, eb) in a.events.iter().zip(&b.events) {
            // RK4 at 1e-3 s is accurate to O(h⁴) in the state; event times agree to 1e-3 s.
            assert_abs_diff_eq!(ea.time_s, eb.time_s, epsilon = 1e-3);
        }
    }
}

#[test]
fn without_damping_or_thrust_momentum_is_conserved_and_energy_balances_the_winch() {
    let p = SystemParams {
        thrust_n: 0.0,
        tether: tether_sim::Tether {
            damping_ns: 0.0,
            ..tether_sim::Tether::default()
        },
        ..SystemParams::table1()
    };
    let init = InitialState {
        tug_position_m: 23.0,
        debris_position_m: 0.0,
        tug_velocity_mps: 0.3,
        debris_velocity_mps: -0.1,
    };
    let set = SimSettings {
        rtol: 1e-11,
        atol: 1e-12,
        output_step_s: 0.25,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    };
    let law = law8();
    let model = Viscoelastic {
        params: p,
        law: law.clone(),
    };
    let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set).unwrap();
    assert!(
        r.summary.slack_intervals.len() + r.events.len() > 1,
        "the run must switch at least once"
    );
    let p0 = 756.0 * 0.3 - 1720.0 * 0.1;
    let y = |s: &Sample, w: f64| {
        let mut v = [0.0; 6];
        v[idx::X1] = s.tug_position_m;
        v[idx::X2] = s.debris_position_m;
        v[idx::V1] = s.tug_velocity_mps;
        v[idx::V2] = s.debris_velocity_mps;
        v[idx::W_WINCH] = w;
        v
    };
    let e0 = model.energy(&law.eval(0.0), &y(&r.trajectory[0], 0.0));
    for s in &r.trajectory {
        let mom = 756.0 * s.tug_velocity_mps + 1720.0 * s.debris_velocity_mps;
        // Internal forces only: momentum is exact up to the integrator's rounding.
        assert_abs_diff_eq!(mom, p0, epsilon = 1e-8);
    }
    let fin = &r.summary.final_state;
    let e_end = model.energy(&law.eval(fin.time_s), &y(fin, 0.0));
    // The winch's work is integrated as its own quadrature state, −∫ EA L̇ (ε + ε²/2) dt; the
    // mechanical energy is computed from the final positions and velocities. With Dormand–Prince
    // at rtol 1e-11 the balance closes to 1e-6 of the energy change.
    let winch = r.summary.winch_work_j.unwrap();
    assert!(winch.abs() > 1.0, "the winch must do work: {winch}");
    assert_relative_eq!(e_end - e0, winch, max_relative = 1e-6);
}

#[test]
fn a_collision_inside_one_huge_slack_step_is_found() {
    // Slack tether (L0 = 20 m, separation 1 m), tug thrusting away at 0.4 m/s² while closing at
    // 1 m/s: the separation d(t) = 1 − t + 0.2 t² dips below zero between
    // t = (1 ∓ √0.2)/0.4. The motion is an exact parabola, so Dormand–Prince takes one step over
    // both roots; a step-end sign test would see d > 0 at both ends and miss them.
    let p = SystemParams {
        thrust_n: 0.4 * 756.0,
        ..SystemParams::table1()
    };
    let init = InitialState {
        tug_position_m: 1.0,
        debris_position_m: 0.0,
        tug_velocity_mps: -1.0,
        debris_velocity_mps: 0.0,
    };
    let set = SimSettings {
        max_step_s: Some(50.0),
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    };
    let r = simulate(&p.with_tension(TensionForm::Paper), &law8(), &init, &set).unwrap();
    let c = times(&r, EventKind::Collision);
    assert!(c.len() >= 2, "{c:?}");
    // Located on the interpolant to better than 1e-6 s.
    assert_abs_diff_eq!(c[0], (1.0 - 0.2f64.sqrt()) / 0.4, epsilon = 1e-6);
    assert_abs_diff_eq!(c[1], (1.0 + 0.2f64.sqrt()) / 0.4, epsilon = 1e-6);
    let first = r
        .events
        .iter()
        .find(|e| e.kind == EventKind::Collision)
        .unwrap();
    // Closing speed at the first root: |ḋ| = |−1 + 0.4 t|.
    assert_abs_diff_eq!(
        first.relative_speed_mps,
        (1.0 - 0.4 * c[0]).abs(),
        epsilon = 1e-6
    );
}

#[test]
fn a_run_that_cannot_dock_ends_at_the_length_floor_without_nan() {
    // A very soft tether cannot hold the tug: the separation stays large while L → 0.
    let p = SystemParams {
        tether: tether_sim::Tether {
            stiffness_n: 5.0,
            damping_ns: 0.0,
            ..tether_sim::Tether::default()
        },
        ..SystemParams::table1()
    };
    for integrator in [Integrator::Rk4, Integrator::Dopri5] {
        let r = simulate(
            &p.with_tension(TensionForm::Paper),
            &law8(),
            &InitialState::at_rest(20.0),
            &continue_through(integrator),
        )
        .unwrap();
        assert_eq!(r.summary.end_reason, EndReason::LengthFloor);
        assert!(r.summary.docking.is_none());
        assert_abs_diff_eq!(r.summary.final_state.length_m, 1e-3, epsilon = 1e-9);
        assert!(r
            .trajectory
            .iter()
            .all(|s| s.tension_n.is_finite() && s.tug_position_m.is_finite()));
    }
}

#[test]
fn case_a_docks_softly_under_both_forms() {
    let p = SystemParams::table1();
    for form in [TensionForm::Paper, TensionForm::NoCompression] {
        let r = simulate(
            &p.with_tension(form),
            &law8(),
            &InitialState::at_rest(20.0),
            &SimSettings::default(),
        )
        .unwrap();
        let d = r.summary.docking.unwrap();
        assert!(!r.summary.collided);
        assert!(d.separation_m <= 0.05 + 1e-9);
        // The bodies dock at about the commanded rate |L̇| where L = 0.05 m: 0.063 m/s.
        assert_abs_diff_eq!(d.relative_speed_mps, 0.063, epsilon = 0.002);
    }
}

#[test]
fn invalid_inputs_name_the_field() {
    let mut p = SystemParams::table1();
    p.debris_mass_kg = f64::NAN;
    assert_eq!(
        p.validate().unwrap_err().to_string(),
        "debris_mass_kg: must be finite, got NaN"
    );
    let p = SystemParams::table1();
    let bad = SimSettings {
        length_floor_m: 0.1,
        ..SimSettings::default()
    };
    let e = simulate(
        &p.with_tension(TensionForm::Paper),
        &law8(),
        &InitialState::at_rest(20.0),
        &bad,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("simulation.length_floor_m: must be below docking_radius_m"),
        "{e}"
    );
    let init = InitialState::stretched(20.0, 1.3);
    let rigid = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    let e = simulate(&p.with_tension(TensionForm::Paper), &law8(), &init, &rigid).unwrap_err();
    assert!(
        e.to_string().starts_with("initial_state.tug_position_m"),
        "{e}"
    );
    let behind = InitialState {
        tug_position_m: -1.0,
        ..InitialState::at_rest(20.0)
    };
    let e = simulate(
        &p.with_tension(TensionForm::Paper),
        &law8(),
        &behind,
        &SimSettings::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("initial_state.tug_position_m: must exceed"),
        "{e}"
    );
}
