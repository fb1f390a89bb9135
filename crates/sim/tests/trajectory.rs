//! The trajectory holds what the output samples miss: every event and the run's tension
//! extremes as marked points, in time order (docs/ARCHITECTURE.md, tether-sim).
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_sim::*;

/// `configs/fig4d-no-compression.json`, field by field: Table 1 with F = 100 N and the
/// no-compression tension, law (8), x1(0) = 26 m, RK4 at 1 ms to docking (default output step).
fn fig4d_no_compression() -> (SystemParams, LengthLaw, InitialState, SimSettings) {
    let mut p = SystemParams::table1();
    p.thrust_n = 100.0;
    p.tether.tension = TensionForm::NoCompression;
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    let init = InitialState {
        tug_position_m: 26.0,
        debris_position_m: 0.0,
        tug_velocity_mps: 0.0,
        debris_velocity_mps: 0.0,
    };
    let set = SimSettings {
        model: Model::Viscoelastic,
        integrator: Integrator::Rk4,
        step_s: 0.001,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    };
    (p, law, init, set)
}

fn max_tension(r: &SimResult) -> f64 {
    r.trajectory
        .iter()
        .map(|s| s.tension_n)
        .fold(f64::MIN, f64::max)
}

fn min_tension(r: &SimResult) -> f64 {
    r.trajectory
        .iter()
        .map(|s| s.tension_n)
        .fold(f64::MAX, f64::min)
}

#[test]
fn fig4d_no_compression_trajectory_reaches_the_summary_peak() {
    let (p, law, init, set) = fig4d_no_compression();
    let r = simulate(&p, &law, &init, &set).unwrap();
    let s = &r.summary;
    // The peak the output samples alone miss (about 3150 N of about 7000 N).
    let regular = r
        .trajectory
        .iter()
        .filter(|x| x.kind == SampleKind::Output)
        .map(|x| x.tension_n)
        .fold(f64::MIN, f64::max);
    assert!(
        regular < 0.8 * s.peak_tension_n,
        "{regular} vs {}",
        s.peak_tension_n
    );
    assert_relative_eq!(max_tension(&r), s.peak_tension_n, max_relative = 1e-12);
    assert_relative_eq!(min_tension(&r), s.min_tension_n, max_relative = 1e-12);
    let peak = r
        .trajectory
        .iter()
        .find(|x| x.kind == SampleKind::PeakTension)
        .unwrap();
    assert_relative_eq!(peak.time_s, s.peak_tension_time_s, max_relative = 1e-12);
}

#[test]
fn trajectory_is_in_time_order_and_holds_every_event() {
    let (p, law, init, set) = fig4d_no_compression();
    for integrator in [Integrator::Rk4, Integrator::Dopri5] {
        let set = SimSettings { integrator, ..set };
        let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &set).unwrap();
        assert!(r.trajectory.windows(2).all(|w| w[0].time_s <= w[1].time_s));
        assert!(r.events.len() >= 3, "{:?}", r.events);
        for e in &r.events {
            let point = r
                .trajectory
                .iter()
                .find(|x| {
                    x.kind == SampleKind::from(e.kind) && (x.time_s - e.time_s).abs() <= 1e-12
                })
                .unwrap();
            assert_relative_eq!(
                point.tug_position_m - point.debris_position_m,
                e.separation_m,
                max_relative = 1e-12
            );
            assert_relative_eq!(point.length_m, e.length_m, max_relative = 1e-12);
        }
        // The run ends at docking: the last point is the docking event, the final state.
        let last = r.trajectory.last().unwrap();
        assert_eq!(last.kind, SampleKind::Docking);
        assert_relative_eq!(last.time_s, r.summary.end_time_s, max_relative = 1e-15);
        assert_relative_eq!(
            last.tug_position_m,
            r.summary.final_state.tug_position_m,
            max_relative = 1e-15
        );
    }
}

#[test]
fn rigid_trajectory_holds_the_exact_extrema() {
    let p = SystemParams::table1();
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    let set = SimSettings {
        model: Model::Rigid,
        output_step_s: 0.7,
        ..SimSettings::default()
    };
    let r = simulate(
        &p.with_tension(TensionForm::Paper),
        &law,
        &InitialState::at_rest(20.0),
        &set,
    )
    .unwrap();
    // Law (8): T = M (F/m1 + L0 ω²/2 cos ωt), largest at t = 0 and smallest at docking.
    let m = p.reduced_mass();
    let w = p.omega();
    assert_relative_eq!(
        r.summary.peak_tension_n,
        m * (p.thrust_n / p.tug_mass_kg + 10.0 * w * w),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        max_tension(&r),
        r.summary.peak_tension_n,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        min_tension(&r),
        r.summary.min_tension_n,
        max_relative = 1e-12
    );
}

#[test]
fn sample_kind_is_left_out_of_regular_samples_json() {
    let (p, law, init, set) = fig4d_no_compression();
    let r = simulate(&p, &law, &init, &set).unwrap();
    let json = serde_json::to_value(&r.trajectory).unwrap();
    let arr = json.as_array().unwrap();
    assert!(arr[0].get("kind").is_none());
    assert!(arr
        .iter()
        .any(|x| x.get("kind").and_then(|k| k.as_str()) == Some("peak_tension")));
    let back: Vec<Sample> = serde_json::from_value(json).unwrap();
    assert_eq!(back.len(), r.trajectory.len());
    for (a, b) in back.iter().zip(&r.trajectory) {
        assert_eq!(a.kind, b.kind);
        assert_relative_eq!(a.tension_n, b.tension_n, max_relative = 1e-15);
    }
}
