//! Properties over random inputs (proptest): RK4 and Dormand–Prince locate the same events to
//! the order of the RK4 step, and the viscoelastic model tends to the rigid closed form as the
//! tether stiffens.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use proptest::prelude::*;
use tether_sim::*;

fn law8(p: &SystemParams) -> LengthLaw {
    LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap()
}

/// The RK4 step of the comparison (s).
const RK4_STEP: f64 = 1e-3;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// From a stretched or slack start (cases (29) and between), the first event of a run to
    /// the first collision — a slack, taut or collision event — has the same kind under RK4 at
    /// 1 ms and Dormand–Prince at rtol 1e-10, at times within one RK4 step.
    #[test]
    fn event_times_agree_between_integrators(
        stretch in 0.85f64..1.3,
        thrust in 50.0f64..150.0,
    ) {
        let p = SystemParams::table1().with_thrust(thrust);
        let law = law8(&p);
        let init = InitialState::stretched(p.initial_length_m, stretch);
        let run = |integrator, rtol| {
            let set = SimSettings {
                integrator,
                step_s: RK4_STEP,
                rtol,
                atol: 1e-12,
                ..SimSettings::default()
            };
            simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set).unwrap()
        };
        let a = run(Integrator::Rk4, 1e-9);
        let b = run(Integrator::Dopri5, 1e-10);
        prop_assert!(!a.events.is_empty());
        let (ea, eb) = (&a.events[0], &b.events[0]);
        prop_assert_eq!(ea.kind, eb.kind);
        prop_assert!(
            (ea.time_s - eb.time_s).abs() <= RK4_STEP,
            "{:?} at {} vs {}", ea.kind, ea.time_s, eb.time_s
        );
        prop_assert_eq!(a.summary.end_reason, b.summary.end_reason);
        prop_assert!((a.summary.end_time_s - b.summary.end_time_s).abs() <= RK4_STEP);
    }

    /// Law (8) from rest at L0 under a thrust that keeps the rigid tension positive: the
    /// viscoelastic separation follows the rigid one, L(t), within the static stretch
    /// L·T/EA (a few times it, for the damped transient), and ten times the stiffness brings
    /// it at least three times closer.
    #[test]
    fn rigid_limit_as_the_tether_stiffens(
        stiffness in 2e4f64..2e5,
        thrust in 60.0f64..200.0,
    ) {
        let base = SystemParams::table1().with_thrust(thrust);
        let law = law8(&base);
        let init = InitialState::at_rest(base.initial_length_m);
        let rigid = simulate(
            &base.with_tension(TensionForm::Paper),
            &law,
            &init,
            &SimSettings { model: Model::Rigid, ..SimSettings::default() },)
        .unwrap();
        let gap = |ea: f64| {
            let mut p = base;
            p.tether.stiffness_n = ea;
            let set = SimSettings { output_step_s: 0.5, ..SimSettings::default() };
            let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set).unwrap();
            r.trajectory
                .iter()
                .filter(|s| s.time_s <= 40.0)
                .map(|s| (s.tug_position_m - s.debris_position_m - s.length_m).abs())
                .fold(0.0, f64::max)
        };
        let (g1, g10) = (gap(stiffness), gap(10.0 * stiffness));
        let static_stretch = base.initial_length_m * rigid.summary.peak_tension_n / stiffness;
        prop_assert!(g1 <= 3.0 * static_stretch, "{g1} vs {static_stretch}");
        prop_assert!(g10 <= g1 / 3.0, "{g10} vs {g1}");
        // Docking is reached in both models, at about the same time.
        let t_rigid = rigid.summary.docking.unwrap().time_s;
        let mut p = base;
        p.tether.stiffness_n = 10.0 * stiffness;
        let stiff = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &SimSettings::default()).unwrap();
        assert_relative_eq!(stiff.summary.docking.unwrap().time_s, t_rigid, max_relative = 1e-2);
    }
}
