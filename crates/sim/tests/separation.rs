//! The least separation x1 − x2 of a run (`Summary::least_separation_m`), located inside steps
//! on the interpolant, against an independent reference: the same run's trajectory on a fine
//! output grid (docs/model.md, events and extrema).
#![allow(clippy::unwrap_used, missing_docs)]

use tether_sim::*;

/// Fig. 4d: Table 1, law (8), the tether 30 % stretched at capture; it collides twice.
fn fig4d(integrator: Integrator, stop_at: StopAt, output_step_s: f64) -> SimResult {
    let p = SystemParams::table1();
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let set = SimSettings {
        integrator,
        stop_at,
        output_step_s,
        ..SimSettings::default()
    };
    simulate(&p, &law, &init, &set).unwrap()
}

fn separation(s: &Sample) -> f64 {
    s.tug_position_m - s.debris_position_m
}

/// The least separation over the trajectory points in [t0, t1], with its time.
fn grid_min(r: &SimResult, t0: f64, t1: f64) -> (f64, f64) {
    r.trajectory
        .iter()
        .filter(|s| s.time_s >= t0 && s.time_s <= t1)
        .map(|s| (separation(s), s.time_s))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// On a 0.1 ms grid the sampled minimum is within (a/2)·(0.05 ms)² of the true one for a
/// relative acceleration a of a few m/s²: far below 1e-7 m.
const FINE: f64 = 1e-4;

#[test]
fn least_separation_matches_a_fine_grid_through_both_collisions() {
    for integrator in [Integrator::Dopri5, Integrator::Rk4] {
        let r = fig4d(integrator, StopAt::Docking, FINE);
        let s = &r.summary;
        assert_eq!(s.collisions, 2, "{integrator:?}");
        let (g, tg) = grid_min(&r, 0.0, s.end_time_s);
        // Located on the same interpolant the grid samples: never above any sample, and
        // within the grid's own error below the sampled minimum.
        assert!(
            s.least_separation_m <= g + 1e-12,
            "{integrator:?}: {} vs {g}",
            s.least_separation_m
        );
        assert!(
            s.least_separation_m >= g - 1e-7,
            "{integrator:?}: {} vs {g}",
            s.least_separation_m
        );
        assert!(
            g < 0.0,
            "the bodies pass through each other between the collisions"
        );
        assert!(
            (s.least_separation_time_s - tg).abs() <= FINE,
            "{integrator:?}"
        );
    }
}

#[test]
fn a_run_stopped_at_a_collision_reports_how_far_past_contact_it_goes() {
    for integrator in [Integrator::Dopri5, Integrator::Rk4] {
        let stopped = fig4d(integrator, StopAt::Collision, 0.1);
        let through = fig4d(integrator, StopAt::Docking, FINE);
        let s = &stopped.summary;
        assert_eq!(s.end_reason, EndReason::Collision);
        let tc = s.first_collision_s.unwrap();
        assert_eq!(s.end_time_s, tc, "the run still ends at contact");
        assert_eq!(Some(tc), through.summary.first_collision_s);
        // The reference: the run continued through, from contact to the separation's next
        // minimum (where the relative velocity turns non-negative).
        let t_turn = through
            .trajectory
            .iter()
            .find(|x| x.time_s > tc && x.tug_velocity_mps - x.debris_velocity_mps >= 0.0)
            .unwrap()
            .time_s;
        let (g, tg) = grid_min(&through, tc, t_turn);
        assert!(s.least_separation_m < 0.0);
        assert!(
            s.least_separation_m <= g + 1e-12,
            "{integrator:?}: {} vs {g}",
            s.least_separation_m
        );
        assert!(
            s.least_separation_m >= g - 1e-7,
            "{integrator:?}: {} vs {g}",
            s.least_separation_m
        );
        assert!(
            (s.least_separation_time_s - tg).abs() <= FINE,
            "{integrator:?}"
        );
        // Nothing past contact enters the record: no event after it, no point after it.
        assert!(stopped.events.iter().all(|e| e.time_s <= tc));
        assert!(stopped.trajectory.iter().all(|x| x.time_s <= tc));
        assert!(s.peak_tension_time_s <= tc && s.min_tension_time_s <= tc);
    }
}

#[test]
fn rigid_least_separation_is_the_least_length_on_a_fine_grid() {
    let p = SystemParams::table1();
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    let set = SimSettings {
        model: Model::Rigid,
        output_step_s: FINE,
        ..SimSettings::default()
    };
    let r = simulate(&p, &law, &InitialState::at_rest(20.0), &set).unwrap();
    let s = &r.summary;
    let (g, _) = grid_min(&r, 0.0, s.end_time_s);
    assert!(s.least_separation_m <= g + 1e-12);
    assert!(s.least_separation_m >= g - 1e-7);
    // Law (8) falls monotonically: the least is at docking, on the docking radius.
    let d = s.docking.unwrap();
    assert!((s.least_separation_m - d.separation_m).abs() < 1e-9);
}

#[test]
fn clearance_is_the_least_separation_up_to_the_last_slack_minimum_of_a_fine_grid() {
    // Law (8) at Table 1 from x1(0) = 24 m: the stretched tether throws the bodies together,
    // they coast slack and the thrust turns them round (a dip near 8.7 m), then they close
    // taut with the law and dock at the docking radius.
    let p = SystemParams::table1();
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    for integrator in [Integrator::Dopri5, Integrator::Rk4] {
        let set = SimSettings {
            integrator,
            output_step_s: FINE,
            ..SimSettings::default()
        };
        let r = simulate(&p, &law, &InitialState::at_rest(24.0), &set).unwrap();
        let s = &r.summary;
        assert_eq!(s.end_reason, EndReason::Docking, "{integrator:?}");
        // The reference: the last grid minimum of the separation while slack (|d| < L), and
        // the least separation of the grid up to it.
        let tr = &r.trajectory;
        let t_last = tr
            .windows(3)
            .rev()
            .find(|w| {
                let d = [separation(&w[0]), separation(&w[1]), separation(&w[2])];
                d[1] < d[0] && d[1] <= d[2] && d[1].abs() < w[1].length_m
            })
            .map(|w| w[1].time_s)
            .unwrap();
        let (g, tg) = grid_min(&r, 0.0, t_last);
        assert!(
            s.clearance_m <= g + 1e-12 && s.clearance_m >= g - 1e-7,
            "{integrator:?}: {} vs {g}",
            s.clearance_m
        );
        assert!((s.clearance_time_s - tg).abs() <= FINE, "{integrator:?}");
        // Far above the docking radius, where the least separation ends.
        assert!(g > 1.0 && (s.least_separation_m - set.docking_radius_m).abs() < 1e-9);
    }
    // A rigid tether is never slack: the clearance is the initial separation L0.
    let rigid = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    let r = simulate(&p, &law, &InitialState::at_rest(p.initial_length_m), &rigid).unwrap();
    assert_eq!(
        (r.summary.clearance_m, r.summary.clearance_time_s),
        (p.initial_length_m, 0.0)
    );
}
