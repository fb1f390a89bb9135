//! scratch
#![allow(missing_docs, clippy::unwrap_used)]
use tether_sim::*;
fn main() {
    let p = SystemParams::table1();
    for (f, fac) in [
        (100.0, 1.0),
        (100.0, 0.85),
        (100.0, 1.15),
        (100.0, 1.3),
        (150.0, 1.3),
    ] {
        let p = p.with_thrust(f);
        let law = LengthLaw::from_spec(&LawSpec::paper_law8(), 20.0, 50.0).unwrap();
        for integ in [Integrator::Rk4, Integrator::Dopri5] {
            for form in [TensionForm::Paper, TensionForm::NoCompression] {
                let set = SimSettings {
                    integrator: integ,
                    stop_at: StopAt::Docking,
                    ..SimSettings::default()
                };
                let t0 = std::time::Instant::now();
                let r =
                    simulate(&p, form, &law, &InitialState::stretched(20.0, fac), &set).unwrap();
                let s = &r.summary;
                let cols: Vec<String> = r
                    .events
                    .iter()
                    .filter(|e| e.kind == EventKind::Collision)
                    .map(|e| format!("{:.4}", e.time_s))
                    .collect();
                println!("F={f} fac={fac} {integ:?} {form:?}: cols={cols:?} peak={:.2}@{:.2} min={:.2} dock={:?} end={:?} steps={} rej={} nev={} W={:.1} slack={} {:?}",
                    s.peak_tension_n, s.peak_tension_time_s, s.min_tension_n, s.docking.map(|d| (d.time_s, d.relative_speed_mps)), s.end_reason, s.steps, s.rejected_steps, r.events.len(), s.tether_work_j, s.slack_intervals.len(), t0.elapsed());
            }
        }
    }
}
