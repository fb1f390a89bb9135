//! The tension extremes located inside steps (docs/model.md, reported extremes): independent of
//! the output grid (bit for bit, and with output samples off), against a fine output grid,
//! and the events of a run against a reference integrated at a far tighter tolerance.
#![allow(clippy::unwrap_used, missing_docs)]

use tether_sim::*;

/// Fig. 4d: Table 1, law (8), the tether 30 % stretched at capture, through both collisions.
fn fig4d(set: SimSettings) -> SimResult {
    run(1.3, set)
}

/// Table 1, law (8), the tether stretched by `factor` at capture, to docking.
fn run(factor: f64, set: SimSettings) -> SimResult {
    let p = SystemParams::table1();
    let law =
        LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
    let init = InitialState::stretched(p.initial_length_m, factor);
    simulate(
        &p,
        &law,
        &init,
        &SimSettings {
            stop_at: StopAt::Docking,
            ..set
        },
    )
    .unwrap()
}

fn with(integrator: Integrator) -> SimSettings {
    SimSettings {
        integrator,
        ..SimSettings::default()
    }
}

#[test]
fn the_summary_does_not_depend_on_the_output_grid() {
    for integrator in [Integrator::Dopri5, Integrator::Rk4] {
        let base = fig4d(with(integrator));
        for set in [
            SimSettings {
                output_step_s: 0.0371,
                ..with(integrator)
            },
            SimSettings {
                output_step_s: 2.0,
                ..with(integrator)
            },
            SimSettings {
                output_samples: false,
                ..with(integrator)
            },
        ] {
            let r = fig4d(set);
            assert_eq!(r.summary, base.summary, "{integrator:?} {set:?}");
            assert_eq!(r.events, base.events, "{integrator:?} {set:?}");
        }
        // Without output samples the trajectory holds only the marked points.
        let off = fig4d(SimSettings {
            output_samples: false,
            ..with(integrator)
        });
        assert!(off.trajectory.iter().all(|s| s.kind != SampleKind::Output));
        // The events, the peak, the minimum, and the end unless the run ended at an event.
        assert!(
            (off.events.len() + 2..=off.events.len() + 3).contains(&off.trajectory.len()),
            "{}",
            off.trajectory.len()
        );
    }
}

#[test]
fn the_located_peak_is_the_peak_of_a_fine_grid() {
    // Fig. 4d (its peak is at a taut event, where the damper's tension jumps) and a capture at
    // rest (smooth tension, its extremes inside steps), with both integrators.
    for (factor, integrator) in [
        (1.3, Integrator::Dopri5),
        (1.3, Integrator::Rk4),
        (1.0, Integrator::Dopri5),
        (1.0, Integrator::Rk4),
    ] {
        let fine = 1e-4;
        let r = run(
            factor,
            SimSettings {
                output_step_s: fine,
                ..with(integrator)
            },
        );
        let s = &r.summary;
        // The reference: every output sample and event point (not the located extremes).
        let grid = r
            .trajectory
            .iter()
            .filter(|x| !matches!(x.kind, SampleKind::PeakTension | SampleKind::MinTension));
        let (mut hi, mut t_hi, mut lo) = (f64::MIN, 0.0, f64::MAX);
        for x in grid {
            if x.tension_n > hi {
                (hi, t_hi) = (x.tension_n, x.time_s);
            }
            lo = lo.min(x.tension_n);
        }
        // The grid samples the same interpolant: it never exceeds the located peak (beyond
        // rounding). Inside a step it comes within (T''/2)·(0.05 ms)² of it on a 0.1 ms grid;
        // Fig. 4d's peak is the damper's jump at a taut event (an event point carries the
        // tension of the mode it leaves, zero), which a grid approaches only to first order:
        // |Ṫ|·0.1 ms, about 350 N/s there.
        let scale = s.peak_tension_n.abs();
        let at_event = r
            .events
            .iter()
            .any(|e| e.kind == EventKind::Taut && e.time_s == s.peak_tension_time_s);
        assert_eq!(at_event, factor == 1.3, "{integrator:?}");
        let close = if at_event { 1e-5 } else { 1e-6 };
        assert!(
            hi <= s.peak_tension_n + 1e-9 * scale,
            "{integrator:?}: {hi} vs {}",
            s.peak_tension_n
        );
        assert!(
            hi >= s.peak_tension_n - close * scale,
            "{integrator:?}: {hi} vs {}",
            s.peak_tension_n
        );
        assert!(
            (t_hi - s.peak_tension_time_s).abs() <= fine,
            "{integrator:?}"
        );
        if !at_event {
            // At rest the peak is no event: it was located inside a step.
            assert!(r.events.iter().all(|e| e.time_s != s.peak_tension_time_s));
        }
        assert!(
            lo >= s.min_tension_n - 1e-9 * scale,
            "{integrator:?}: {lo} vs {}",
            s.min_tension_n
        );
        assert!(
            lo <= s.min_tension_n + 1e-6 * scale,
            "{integrator:?}: {lo} vs {}",
            s.min_tension_n
        );
    }
}

#[test]
fn events_agree_with_a_tight_tolerance_reference_to_1e_7_s() {
    let r = fig4d(with(Integrator::Dopri5));
    let reference = fig4d(SimSettings {
        rtol: 1e-13,
        atol: 1e-15,
        ..with(Integrator::Dopri5)
    });
    assert_eq!(r.events.len(), reference.events.len());
    for (a, b) in r.events.iter().zip(&reference.events) {
        assert_eq!(a.kind, b.kind);
        assert!((a.time_s - b.time_s).abs() <= 1e-7, "{a:?} vs {b:?}");
    }
    let (s, sr) = (&r.summary, &reference.summary);
    assert!((s.peak_tension_n - sr.peak_tension_n).abs() <= 1e-6 * sr.peak_tension_n.abs());
}
