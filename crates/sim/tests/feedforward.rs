//! The elastic feedforward length law: the closed form against its ODE and finite differences,
//! the viscoelastic simulation reproducing the rigid reference, docking of the paper's cases
//! (29) a–d, the winch's direction at the start, and invalid inputs.
#![allow(clippy::unwrap_used, missing_docs)]

use approx::{assert_abs_diff_eq, assert_relative_eq};
use tether_sim::*;

/// The paper's cases (29): x1(0) = factor·L0, x2(0) = 0, at rest.
const CASES: [(&str, f64); 4] = [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)];

fn ff_spec(reference: LawSpec) -> LawSpec {
    LawSpec::elastic_feedforward(reference, FeedforwardOptions::default())
}

fn odd(a: &[f64]) -> LawSpec {
    LawSpec::OddCosine {
        coefficients: a.to_vec(),
    }
}

/// Reference laws to exercise: law (8), a 3-term odd law (Fig. 2) and a full cosine law with
/// even harmonics (c = [0.9, 1.0, 0.1]: Σ c = 2, alternating sum 0).
fn references() -> Vec<LawSpec> {
    vec![
        LawSpec::paper_law8(),
        odd(&[0.5, 0.25, 0.25]),
        LawSpec::Cosine {
            coefficients: vec![0.9, 1.0, 0.1],
        },
    ]
}

fn build(reference: LawSpec, p: &SystemParams, factor: f64) -> FeedforwardLaw {
    let init = InitialState::stretched(p.initial_length_m, factor);
    match LengthLaw::build(&ff_spec(reference), p, &init).unwrap() {
        LengthLaw::Feedforward(f) => *f,
        LengthLaw::Series(_) | LengthLaw::Feedback(_) => panic!("expected a feedforward law"),
    }
}

fn field_of(e: &SimError) -> String {
    e.field().map(ToString::to_string).unwrap_or_default()
}

#[test]
fn closed_form_solves_the_strain_ode() {
    let p = SystemParams::table1();
    for reference in references() {
        for (_, factor) in CASES {
            let ff = build(reference.clone(), &p, factor);
            let d0 = factor * p.initial_length_m;
            let (ea, c, m) = (p.tether.stiffness_n, p.tether.damping_ns, p.reduced_mass());
            assert_relative_eq!(ff.initial_strain(), factor - 1.0, max_relative = 1e-12);
            assert_relative_eq!(
                ff.strain(0.0).strain,
                ff.initial_strain(),
                epsilon = 1e-14,
                max_relative = 1e-12
            );
            assert_relative_eq!(ff.eval(0.0).l, p.initial_length_m, max_relative = 1e-15);
            // L(t_k) = l_ref(t_k)/(1 + ε) with l_ref(t_k) = 0 to the series' rounding.
            assert_abs_diff_eq!(ff.eval(p.duration_s).l, 0.0, epsilon = 1e-12 * d0);
            assert_abs_diff_eq!(ff.eval(p.duration_s).ldot, 0.0, epsilon = 1e-12 * d0);
            for i in 0..=500 {
                let t = p.duration_s * i as f64 / 500.0;
                let s = ff.strain(t);
                let r = ff.reference().eval(t);
                // T_ref from its cosine coefficients equals eq. (10) from the reference law.
                let t_ref = m * (p.thrust_n / p.tug_mass_kg - r.lddot);
                assert_relative_eq!(ff.reference_tension(t), t_ref, max_relative = 1e-12);
                // EA ε + C ε̇ = T_ref, and its derivative EA ε̇ + C ε̈ = Ṫ_ref = −M l⃛_ref: the
                // closed form is exact, so the residual is rounding of terms of size ≈ scale.
                let scale = t_ref.abs().max(ea * s.strain.abs()).max(c * s.rate.abs());
                assert_abs_diff_eq!(
                    ea * s.strain + c * s.rate - t_ref,
                    0.0,
                    epsilon = 1e-9 * scale
                );
                let scale1 = (m * r.jerk)
                    .abs()
                    .max(ea * s.rate.abs())
                    .max(c * s.accel.abs());
                assert_abs_diff_eq!(
                    ea * s.rate + c * s.accel + m * r.jerk,
                    0.0,
                    epsilon = 1e-9 * scale1 + 1e-12
                );
                // The length is the reference over 1 + ε.
                if i > 0 {
                    assert_relative_eq!(
                        ff.eval(t).l * (1.0 + s.strain),
                        r.l,
                        epsilon = 1e-13 * d0,
                        max_relative = 1e-12
                    );
                }
            }
        }
    }
}

#[test]
fn derivatives_match_central_differences() {
    // Central differences with h = 1e-4 s: truncation h²/6·|f'''| and rounding ≈ 1e-16·|f|/h.
    // The derivatives of L up to the fifth are bounded by ≈ d0·|ε0 − ε_p(0)|·(EA/C)^5·(a few)
    // ≈ 26·0.28·7.6·5 ≈ 300 for Table 1 case d (the start transient dominates), so the
    // truncation is below 1e-8/6·300 = 5e-7 and rounding below 1e-10: tolerance 1e-6.
    let p = SystemParams::table1();
    let h = 1e-4;
    for reference in references() {
        for (_, factor) in CASES {
            let ff = build(reference.clone(), &p, factor);
            for i in 0..=400 {
                let t = h + (p.duration_s - 2.0 * h) * i as f64 / 400.0;
                let (a, e, b) = (ff.eval(t - h), ff.eval(t), ff.eval(t + h));
                let tol = 1e-6;
                assert_abs_diff_eq!(e.ldot, (b.l - a.l) / (2.0 * h), epsilon = tol);
                assert_abs_diff_eq!(e.lddot, (b.ldot - a.ldot) / (2.0 * h), epsilon = tol);
                assert_abs_diff_eq!(e.jerk, (b.lddot - a.lddot) / (2.0 * h), epsilon = tol);
                // Second difference of L itself: rounding 4·1e-16·|L|/h² ≈ 2e-6 for L ≈ 26 m.
                assert_abs_diff_eq!(e.lddot, (b.l - 2.0 * e.l + a.l) / (h * h), epsilon = 1e-5);
                // The strain's own derivatives, the same way.
                let (sa, sb) = (ff.strain(t - h), ff.strain(t + h));
                let s = ff.strain(t);
                assert_abs_diff_eq!(s.rate, (sb.strain - sa.strain) / (2.0 * h), epsilon = 1e-8);
                assert_abs_diff_eq!(s.accel, (sb.rate - sa.rate) / (2.0 * h), epsilon = 1e-8);
                assert_abs_diff_eq!(s.jerk, (sb.accel - sa.accel) / (2.0 * h), epsilon = 1e-8);
            }
        }
    }
}

fn tight() -> SimSettings {
    SimSettings {
        integrator: Integrator::Dopri5,
        rtol: 1e-10,
        atol: 1e-12,
        output_step_s: 0.01,
        ..SimSettings::default()
    }
}

/// max |T_sim − T_ref| / max T_ref and max |d − l_ref| over the trajectory samples before
/// docking.
fn tracking(ff: &FeedforwardLaw, r: &SimResult) -> (f64, f64) {
    let td = r.summary.docking.unwrap().time_s;
    let t_max = (0..=1000)
        .map(|i| ff.reference_tension(ff.duration() * i as f64 / 1000.0))
        .fold(0.0, f64::max);
    let (mut dt, mut dl) = (0.0_f64, 0.0_f64);
    for s in r.trajectory.iter().filter(|s| s.time_s < td) {
        dt = dt.max((s.tension_n - ff.reference_tension(s.time_s)).abs());
        let sep = s.tug_position_m - s.debris_position_m;
        dl = dl.max((sep - ff.reference().eval(s.time_s).l).abs());
    }
    (dt / t_max, dl)
}

#[test]
fn simulation_reproduces_the_reference_tension_for_taut_starts() {
    // Starting on the reference (d = l_ref, ḋ = 0, ε = ε0), the rigid reference is an exact
    // solution of the viscoelastic model under this law, so every deviation is integration
    // error. Measured with rtol 1e-10, atol 1e-12: relative tension error 1.3e-7 to 1.7e-7 and
    // separation error 1.5e-10 to 5e-10 m (cases c, a, d). The tension error is the separation
    // rate's error amplified by C/L (L ≈ 0.05 m just before docking) and scales with rtol: at
    // rtol 1e-11 it is ≈ 12× smaller. Tolerances: 1e-6 relative and 1e-8 m, and a > 4× drop
    // when rtol falls tenfold.
    let p = SystemParams::table1();
    for (name, factor) in CASES {
        if factor < 1.0 {
            continue; // case b starts slack: see docking_of_the_paper_cases
        }
        let ff = build(LawSpec::paper_law8(), &p, factor);
        let init = InitialState::stretched(p.initial_length_m, factor);
        let law = LengthLaw::Feedforward(Box::new(ff.clone()));
        for form in [TensionForm::Paper, TensionForm::NoCompression] {
            let r = simulate(&p.with_tension(form), &law, &init, &tight()).unwrap();
            assert!(r.summary.slack_intervals.is_empty(), "case {name}: slack");
            let (dt, dl) = tracking(&ff, &r);
            assert!(dt < 1e-6, "case {name} {form:?}: tension error {dt:e}");
            assert!(dl < 1e-8, "case {name} {form:?}: separation error {dl:e}");
            let finer = SimSettings {
                rtol: 1e-11,
                ..tight()
            };
            let (dt2, _) = tracking(
                &ff,
                &simulate(&p.with_tension(form), &law, &init, &finer).unwrap(),
            );
            assert!(
                dt2 < dt / 4.0,
                "case {name}: error {dt:e} -> {dt2:e} does not follow rtol"
            );
        }
    }
}

#[test]
fn docking_of_the_paper_cases() {
    // All four cases (29), Table 1, F = 100 N, law (8) as reference, no winch limits.
    let p = SystemParams::table1();
    let spec = ff_spec(LawSpec::paper_law8());
    let set = SimSettings {
        docking_radius_m: 0.05,
        stop_at: StopAt::Docking,
        ..tight()
    };
    for (name, factor) in CASES {
        let init = InitialState::stretched(p.initial_length_m, factor);
        let law = LengthLaw::build(&spec, &p, &init).unwrap();
        for form in [TensionForm::Paper, TensionForm::NoCompression] {
            let r = simulate(&p.with_tension(form), &law, &init, &set).unwrap();
            let s = &r.summary;
            assert!(
                !s.collided,
                "case {name} {form:?}: collided at {:?}",
                s.first_collision_s
            );
            assert_eq!(s.end_reason, EndReason::Docking, "case {name} {form:?}");
            let dock = s.docking.unwrap();
            assert!(
                dock.relative_speed_mps < 0.1,
                "case {name} {form:?}: docking speed {}",
                dock.relative_speed_mps
            );
            if factor < 1.0 {
                // Case b starts slack (d0 = 17 m < L0 = 20 m): the tension is zero while the
                // winch reels in the slack and the thrust opens the gap, until d = L at
                // t ≈ 1.3 s; the tether then snaps taut (T jumps to C·ε̇ > 0, the run's peak
                // tension) and the bodies, having left the reference, return to it through the
                // damped spring.
                assert_eq!(r.trajectory[0].tension_n, 0.0);
                let [t0, t1] = s.slack_intervals[0];
                assert_eq!(t0, 0.0);
                assert!(t1 > 0.5 && t1 < 3.0, "slack until {t1}");
                assert_eq!(s.slack_intervals.len(), 1);
            }
        }
    }
    // Contrast: law (8) itself, commanded as the length, collides in case d (Fig. 4d).
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let law8 = LengthLaw::build(&LawSpec::paper_law8(), &p, &init).unwrap();
    let r = simulate(&p.with_tension(TensionForm::Paper), &law8, &init, &set).unwrap();
    assert!(r.summary.collided);
}

#[test]
fn stretched_start_pays_out_and_slack_start_reels_in() {
    let p = SystemParams::table1();
    for (name, factor) in CASES {
        let ff = build(LawSpec::paper_law8(), &p, factor);
        let e0 = ff.eval(0.0);
        let s0 = ff.strain(0.0);
        // l̇_ref(0) = 0, so L̇(0) = −l_ref(0) ε̇(0)/(1 + ε0)², with ε̇(0) = (T_ref(0) − EA ε0)/C.
        let eps0 = ff.initial_strain();
        let rate0 = (ff.reference_tension(0.0) - p.tether.stiffness_n * eps0) / p.tether.damping_ns;
        assert_relative_eq!(s0.rate, rate0, max_relative = 1e-12);
        let closed = -ff.captured_separation() * rate0 / (1.0 + eps0).powi(2);
        assert_relative_eq!(e0.ldot, closed, max_relative = 1e-12);
        let just_after = ff.eval(1e-3).ldot;
        match name {
            "d" | "c" => assert!(
                e0.ldot > 0.0 && just_after > 0.0,
                "case {name} must pay out"
            ),
            _ => assert!(
                e0.ldot < 0.0 && just_after < 0.0,
                "case {name} must reel in"
            ),
        }
        // The grid extrema include t = 0, so they bound L̇(0).
        let ex = ff.rate_extrema();
        assert!(ex.max_payout_mps >= e0.ldot && ex.max_reel_in_mps >= -e0.ldot);
        assert_eq!(ex.grid_points, 4001 + 999);
    }
    // Case d: the start transient dominates; its pay-out peak is at t = 0.
    let d = build(LawSpec::paper_law8(), &p, 1.3);
    assert_relative_eq!(d.rate_extrema().max_payout_mps, 6.5522, max_relative = 1e-4);
    assert_eq!(d.rate_extrema().max_payout_time_s, 0.0);
}

#[test]
fn zero_damping_jumps_at_capture_then_tracks_exactly() {
    // C = 0: ε = T_ref/EA for t > 0, so L jumps at t = 0 from L0 to d0/(1 + T_ref(0)/EA);
    // eval(0) returns the value after the jump and length_jump() reports it.
    let p = SystemParams {
        tether: tether_sim::Tether {
            damping_ns: 0.0,
            ..tether_sim::Tether::default()
        },
        ..SystemParams::table1()
    };
    for (name, factor) in CASES {
        let ff = build(LawSpec::paper_law8(), &p, factor);
        let d0 = ff.captured_separation();
        let after = d0 / (1.0 + ff.reference_tension(0.0) / p.tether.stiffness_n);
        assert_relative_eq!(ff.eval(0.0).l, after, max_relative = 1e-14);
        assert_relative_eq!(
            ff.length_jump(),
            after - p.initial_length_m,
            max_relative = 1e-12
        );
        let init = InitialState::stretched(p.initial_length_m, factor);
        let law = LengthLaw::Feedforward(Box::new(ff.clone()));
        let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &tight()).unwrap();
        assert!(!r.summary.collided, "case {name}");
        assert!(r.summary.docking.unwrap().relative_speed_mps < 0.1);
        // After the jump the start is on the reference, so even the slack start tracks it.
        let (dt, _) = tracking(&ff, &r);
        assert!(dt < 1e-6, "case {name}: {dt:e}");
    }
    // With C > 0 there is no jump.
    assert_eq!(
        build(LawSpec::paper_law8(), &SystemParams::table1(), 1.3).length_jump(),
        0.0
    );
}

#[test]
fn captured_relative_velocity_is_absorbed_not_rejected() {
    // The reference assumes l̇(0) = 0; with v1(0) ≠ v2(0) the law still commands it and the
    // tether's spring–damper absorbs the mismatch (the perturbation decays long before t_k).
    let p = SystemParams::table1();
    let mut init = InitialState::stretched(p.initial_length_m, 1.15);
    init.tug_velocity_mps = 0.1;
    let spec = ff_spec(LawSpec::paper_law8());
    let law = LengthLaw::build(&spec, &p, &init).unwrap();
    let at_rest = InitialState::stretched(p.initial_length_m, 1.15);
    assert_eq!(law, LengthLaw::build(&spec, &p, &at_rest).unwrap());
    for form in [TensionForm::Paper, TensionForm::NoCompression] {
        let r = simulate(&p.with_tension(form), &law, &init, &tight()).unwrap();
        assert!(!r.summary.collided);
        let dock = r.summary.docking.unwrap();
        let ref_dock = simulate(&p.with_tension(form), &law, &at_rest, &tight())
            .unwrap()
            .summary
            .docking
            .unwrap();
        assert_abs_diff_eq!(dock.time_s, ref_dock.time_s, epsilon = 1e-6);
        assert!(dock.relative_speed_mps < 0.1);
    }
}

#[test]
fn rk4_path_falls_back_to_eval() {
    // The fast RK4 path rotates the phase of a series law; the feedforward law is not a series
    // (as_series() is None) and is evaluated directly. RK4 with h = 1e-3 s and Dormand–Prince
    // agree on the docking time to well within the RK4 error (h⁴ ≈ 1e-12 times the rates).
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let law = LengthLaw::build(&ff_spec(LawSpec::paper_law8()), &p, &init).unwrap();
    assert!(law.as_series().is_none());
    let rk4 = SimSettings {
        integrator: Integrator::Rk4,
        ..SimSettings::default()
    };
    let a = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &rk4).unwrap();
    let b = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &tight()).unwrap();
    assert_abs_diff_eq!(
        a.summary.docking.unwrap().time_s,
        b.summary.docking.unwrap().time_s,
        epsilon = 1e-6
    );
}

#[test]
fn invalid_inputs_name_the_field() {
    let p = SystemParams::table1();
    let spec = ff_spec(LawSpec::paper_law8());
    let init = InitialState::stretched(20.0, 1.3);
    // EA = 0 (also with C = 0).
    for c in [4000.0, 0.0] {
        let q = SystemParams {
            tether: tether_sim::Tether {
                stiffness_n: 0.0,
                damping_ns: c,
                ..p.tether
            },
            ..p
        };
        let e = LengthLaw::build(&spec, &q, &init).unwrap_err();
        assert_eq!(field_of(&e), "system.tether.stiffness_n");
        assert!(
            e.to_string().contains("elastic_feedforward needs EA > 0"),
            "{e}"
        );
    }
    // EA so small that EA² underflows: the strain is not finite, and EA is named (not C).
    let tiny = SystemParams {
        tether: tether_sim::Tether {
            stiffness_n: 1e-300,
            ..p.tether
        },
        ..p
    };
    let e = LengthLaw::build(&spec, &tiny, &init).unwrap_err();
    assert_eq!(field_of(&e), "system.tether.stiffness_n", "{e}");
    assert!(e.to_string().contains("non-finite strain"), "{e}");
    // Nested feedforward: the spec type cannot hold one (a feedforward reference contributes its
    // series shape), a config naming one is rejected at `family`, and the law's own builder
    // rejects a feedforward reference at `law.reference.family`.
    assert_eq!(ff_spec(spec.clone()), spec);
    let e = FeedforwardLaw::new(&spec, &p, &init).unwrap_err();
    assert_eq!(field_of(&e), "law.reference.family");
    let nested = r#"{"family": "elastic_feedforward", "reference": {"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}}}"#;
    let e = serde_json::from_str::<LawSpec>(nested)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("reference.family: must be a cosine-series family"),
        "{e}"
    );
    // A non-positive captured separation.
    for x1 in [0.0, -1.0] {
        let bad = InitialState {
            tug_position_m: x1,
            ..init
        };
        let e = LengthLaw::build(&spec, &p, &bad).unwrap_err();
        assert_eq!(field_of(&e), "initial_state.tug_position_m");
    }
    // A reference failing its own checks.
    let e = LengthLaw::build(&ff_spec(odd(&[0.6, 0.3])), &p, &init).unwrap_err();
    assert_eq!(field_of(&e), "law.reference.coefficients");
    // A reference tension so negative that 1 + ε would reach 0: T_ref/EA ≈ M F/(m1 EA) ≈ −116.
    let e = LengthLaw::build(&spec, &p.with_thrust(-1e6), &init).unwrap_err();
    assert_eq!(field_of(&e), "law.reference");
    // An invalid system parameter, with its config path.
    let q = SystemParams {
        tether: tether_sim::Tether {
            damping_ns: -1.0,
            ..p.tether
        },
        ..p
    };
    assert_eq!(
        field_of(&LengthLaw::build(&spec, &q, &init).unwrap_err()),
        "system.tether.damping_ns"
    );
    // The series-only constructors and the rigid model refuse the feedforward.
    let e = LengthLaw::from_spec(&spec, 20.0, 50.0).unwrap_err();
    assert_eq!(field_of(&e), "family");
    assert!(e.to_string().contains("(LengthLaw::build)"), "{e}");
    assert!(SeriesLaw::new(&spec, 20.0, 50.0).is_err());
    let law = LengthLaw::build(&spec, &p, &InitialState::at_rest(20.0)).unwrap();
    let rigid = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    let e = simulate(
        &p.with_tension(TensionForm::Paper),
        &law,
        &InitialState::at_rest(20.0),
        &rigid,
    )
    .unwrap_err();
    assert_eq!(field_of(&e), "law.family");
    // Series families through build: same law as from_spec, errors prefixed `law.`.
    assert_eq!(
        LengthLaw::build(&LawSpec::paper_law8(), &p, &init).unwrap(),
        LengthLaw::from_spec(&LawSpec::paper_law8(), 20.0, 50.0).unwrap()
    );
    let e = LengthLaw::build(&odd(&[0.6, 0.3]), &p, &init).unwrap_err();
    assert_eq!(field_of(&e), "law.coefficients");
}

#[test]
fn config_json_parses_and_rejects_unknown_keys() {
    let text = r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}}"#;
    let spec: LawSpec = serde_json::from_str(text).unwrap();
    assert_eq!(spec, ff_spec(LawSpec::paper_law8()));
    assert_eq!(spec.family_name(), "elastic_feedforward");
    assert!(!spec.is_series());
    assert_eq!(spec.coefficients(), &[1.0]);
    let back: LawSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
    assert_eq!(back, spec);
    for bad in [
        r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}, "extra": 1}"#,
        r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0], "extra": 1}}"#,
        r#"{"family": "elastic_feedforward", "coefficients": [1.0]}"#,
        r#"{"family": "elastic_feedforward"}"#,
    ] {
        assert!(serde_json::from_str::<LawSpec>(bad).is_err(), "{bad}");
    }
}
