//! The limits that keep every run finite: steps and output sizes bounded before anything is
//! allocated, a docking radius that can be reached, and no success carrying a non-finite
//! number (docs/ARCHITECTURE.md, tether-sim).
#![allow(clippy::unwrap_used)]

use tether_sim::simulate::{MAX_OUTPUT_SAMPLES, MAX_STEPS, MIN_STEP_S};
use tether_sim::*;

fn law8(p: &SystemParams) -> LengthLaw {
    LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap()
}

fn run(p: &SystemParams, set: &SimSettings) -> Result<SimResult> {
    simulate(
        &p.with_tension(TensionForm::Paper),
        &law8(p),
        &InitialState::at_rest(p.initial_length_m),
        set,
    )
}

fn field(e: &SimError) -> String {
    e.field().map(ToString::to_string).unwrap_or_default()
}

#[test]
fn steps_below_the_floor_are_rejected() {
    let p = SystemParams::table1();
    let tiny = 0.5 * MIN_STEP_S;
    let e = run(
        &p,
        &SimSettings {
            step_s: tiny,
            ..SimSettings::default()
        },
    )
    .unwrap_err();
    assert_eq!(field(&e), "simulation.step_s");
    assert!(e.to_string().contains("MIN_STEP_S"), "{e}");
    let e = run(
        &p,
        &SimSettings {
            max_step_s: Some(tiny),
            ..SimSettings::default()
        },
    )
    .unwrap_err();
    assert_eq!(field(&e), "simulation.max_step_s");
    let e = SimSettings {
        max_steps: MAX_STEPS + 1,
        ..SimSettings::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(field(&e), "max_steps");
}

#[test]
fn rk4_step_count_is_checked_before_the_run() {
    let p = SystemParams::table1();
    // 50 s at 1 ms is 50,000 steps: allowed 60,000, refused 40,000, before any stepping.
    let ok = SimSettings {
        integrator: Integrator::Rk4,
        max_steps: 60_000,
        ..SimSettings::default()
    };
    assert!(run(&p, &ok).is_ok());
    let e = run(
        &p,
        &SimSettings {
            max_steps: 40_000,
            ..ok
        },
    )
    .err()
    .unwrap();
    assert_eq!(field(&e), "simulation.step_s");
    assert!(e.to_string().contains("max_steps"), "{e}");
}

#[test]
fn output_samples_are_bounded_with_the_actual_duration() {
    let mut p = SystemParams::table1();
    p.duration_s = 5000.0;
    let set = SimSettings {
        model: Model::Rigid,
        output_step_s: 0.5 * p.duration_s / MAX_OUTPUT_SAMPLES,
        ..SimSettings::default()
    };
    // 2·MAX_OUTPUT_SAMPLES samples over the 5000 s manoeuvre: refused before the run (an output
    // step that t_k = 50 s would allow).
    assert!(set.validate_for(&p, 50.0).is_ok());
    let e = run(&p, &set).err().unwrap();
    assert_eq!(field(&e), "simulation.output_step_s");
    let fine = SimSettings {
        output_step_s: 2.0 * p.duration_s / MAX_OUTPUT_SAMPLES,
        ..set
    };
    assert!(fine.validate_for(&p, p.duration_s).is_ok());
}

#[test]
fn a_docking_radius_at_or_above_l0_is_rejected() {
    let p = SystemParams::table1();
    for r in [p.initial_length_m, 2.0 * p.initial_length_m] {
        for model in [Model::Rigid, Model::Viscoelastic] {
            let e = run(
                &p,
                &SimSettings {
                    model,
                    docking_radius_m: r,
                    ..SimSettings::default()
                },
            )
            .unwrap_err();
            assert_eq!(field(&e), "simulation.docking_radius_m");
        }
    }
}

#[test]
fn overflowing_inputs_fail_instead_of_returning_non_finite_numbers() {
    // Rigid: m1 = 1e308 makes m1·m2 overflow, so the reduced mass and the tension are infinite.
    let mut p = SystemParams::table1();
    p.tug_mass_kg = 1e308;
    let e = run(
        &p,
        &SimSettings {
            model: Model::Rigid,
            ..SimSettings::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, SimError::IntegrationFailed { .. }), "{e:?}");
    // Viscoelastic, both integrators: a thrust of 1e308 N overflows the state.
    let p = SystemParams::table1().with_thrust(1e308);
    for integrator in [Integrator::Rk4, Integrator::Dopri5] {
        let e = run(
            &p,
            &SimSettings {
                integrator,
                ..SimSettings::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, SimError::IntegrationFailed { .. }), "{e:?}");
    }
    // The viscoelastic model with m1 = 1e308 is a finite run (the tug does not move, 1/m1
    // stays finite), and its success carries only finite numbers.
    let mut p = SystemParams::table1();
    p.tug_mass_kg = 1e308;
    let r = run(&p, &SimSettings::default()).unwrap();
    assert!(r.summary.peak_tension_n.is_finite() && r.summary.tether_work_j.is_finite());
    assert!(r.trajectory.iter().all(|s| s.tension_n.is_finite()));
}

#[test]
fn boundary_condition_messages_give_the_residual_with_its_unit() {
    let e = SeriesLaw::new(
        &LawSpec::OddCosine {
            coefficients: vec![0.6, 0.3],
        },
        20.0,
        50.0,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "coefficients: boundary condition sum of a_(2i+1) = 1 (eq. 7), i.e. L(0) = L0 fails, \
         residual -1 m"
    );
}
