//! Running a model: [`simulate`] validates the inputs and runs the rigid closed form or the
//! viscoelastic driver. The input and result types are re-exported here under their
//! historical paths.

use crate::closed_loop::run_closed_loop;
use crate::driver::run_viscoelastic;
use crate::error::{Result, SimError};
pub use crate::initial::InitialState;
use crate::input::Input;
use crate::law::LengthLaw;
use crate::params::SystemParams;
pub use crate::params::TensionForm;
pub use crate::result::{Docking, EndReason, Sample, SampleKind, SimResult, Summary};
use crate::rigid::simulate_rigid;
pub use crate::settings::{
    Integrator, Model, SimSettings, StopAt, MAX_OUTPUT_SAMPLES, MAX_STEPS, MIN_STEP_S,
};
use crate::viscoelastic::Viscoelastic;

/// Runs one simulation: the rigid closed form or the viscoelastic model, from `initial`.
///
/// ```
/// use tether_sim::*;
/// let p = SystemParams::table1();
/// let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
/// let init = InitialState::stretched(p.initial_length_m, 1.3); // Fig. 4d
/// let set = SimSettings { stop_at: StopAt::Docking, ..SimSettings::default() };
/// let r = simulate(&p, &law, &init, &set).unwrap();
/// assert!(r.summary.collided);
/// assert!((r.summary.first_collision_s.unwrap() - 13.0).abs() < 1.5);
/// ```
pub fn simulate(
    params: &SystemParams,
    law: &LengthLaw,
    initial: &InitialState,
    settings: &SimSettings,
) -> Result<SimResult> {
    params.validate()?;
    initial
        .validate()
        .map_err(|e| e.within(Input::InitialState))?;
    settings
        .validate_for(params, law.duration())
        .map_err(|e| e.within(Input::Simulation))?;
    if settings.model == Model::Viscoelastic && settings.integrator == Integrator::Rk4 {
        // Classic RK4 is stable for |h·λ| up to about 2.8 on the real and imaginary axes. At the
        // start the tether's fastest rates are its natural frequency √(EA/(L M)) and its
        // damping rate C/(L M); a step beyond the limit there gives garbage, not a run.
        let l = law.eval(0.0).l;
        let m = params.reduced_mass();
        let rate = (params.tether.stiffness_n / (l * m))
            .sqrt()
            .max(params.tether.damping_ns / (l * m));
        if settings.step_s * rate > 2.5 {
            return Err(SimError::invalid(
                Input::Simulation.field("step_s"),
                settings.step_s,
                "must be small enough for RK4 on this tether: step_s·max(√(EA/(L0·M)), C/(L0·M)) <= 2.5",
            ));
        }
    }
    if let Some(feedback) = law.as_feedback() {
        let tau = feedback.options().winch.time_constant_s;
        if settings.model == Model::Rigid {
            return Err(SimError::unsupported_law(
                Input::Law.field("family"),
                "tension_feedback",
                "a feedback law needs the viscoelastic model (the rigid tether has no tension \
                 to feed back)",
            ));
        }
        if settings.integrator == Integrator::Rk4 && settings.step_s > 2.5 * tau {
            // RK4's real-axis stability limit for the winch's lag rate 1/τ.
            return Err(SimError::invalid(
                Input::Simulation.field("step_s"),
                settings.step_s,
                "must be small enough for RK4 on the winch's lag: step_s <= 2.5·law.winch.time_constant_s",
            ));
        }
        let result = run_closed_loop(feedback, params, initial, settings)?;
        check_finite(&result)?;
        return Ok(result);
    }
    let result = match settings.model {
        Model::Rigid => simulate_rigid(params, law, initial, settings),
        Model::Viscoelastic => run_viscoelastic(
            &Viscoelastic {
                params: *params,
                law: law.clone(),
            },
            initial,
            settings,
        ),
    }?;
    check_finite(&result)?;
    Ok(result)
}

/// [`SimError::IntegrationFailed`] if any number of `r` is not finite: finite inputs can still
/// overflow (masses near `f64::MAX` give an infinite reduced mass, a huge thrust an infinite
/// position), and such a run is a failure, not a result. The error's time is the first
/// non-finite point's, or the end of the run for a non-finite summary value.
fn check_finite(r: &SimResult) -> Result<()> {
    let point = |s: &Sample| {
        [
            s.time_s,
            s.tug_position_m,
            s.debris_position_m,
            s.tug_velocity_mps,
            s.debris_velocity_mps,
            s.length_m,
            s.tension_n,
        ]
        .iter()
        .all(|v| v.is_finite())
    };
    let fail = |time_s: f64, what: &str| {
        Err(SimError::IntegrationFailed {
            time_s,
            reason: format!("the result holds a non-finite {what} (the inputs overflow)"),
        })
    };
    if let Some(s) = r.trajectory.iter().find(|s| !point(s)) {
        return fail(s.time_s, "trajectory sample");
    }
    if let Some(e) = r.events.iter().find(|e| {
        ![e.time_s, e.separation_m, e.relative_speed_mps, e.length_m]
            .iter()
            .all(|v| v.is_finite())
    }) {
        return fail(e.time_s, "event");
    }
    let s = &r.summary;
    let t_end = s.end_time_s;
    let scalars = [
        ("peak tension", s.peak_tension_n),
        ("peak tension time", s.peak_tension_time_s),
        ("minimum tension", s.min_tension_n),
        ("minimum tension time", s.min_tension_time_s),
        ("tether work", s.tether_work_j),
        ("winch work", s.winch_work_j.unwrap_or(0.0)),
        ("end time", t_end),
    ];
    if let Some((what, _)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
        return fail(t_end, what);
    }
    if !point(&s.final_state) {
        return fail(t_end, "final state");
    }
    if let Some(c) = &r.control {
        let e = &c.energy;
        let numbers = [
            c.max_payout_rate_mps,
            c.max_winch_accel_mps2,
            e.thrust_work_j,
            e.kinetic_change_j,
            e.elastic_change_j,
            e.damping_j,
            e.winch_absorbed_j,
            e.clamp_j,
            e.residual_j,
        ];
        let sample_ok = |k: &crate::result::ControlSample| {
            [
                k.time_s,
                k.command_mps,
                k.payout_rate_mps,
                k.length_m,
                k.reference_length_m,
                k.tension_n,
                k.measured_tension_n,
                k.reference_tension_n,
                k.measured_range_m.unwrap_or(0.0),
            ]
            .iter()
            .all(|v| v.is_finite())
        };
        if let Some(k) = c.samples.iter().find(|k| !sample_ok(k)) {
            return fail(k.time_s, "controller sample");
        }
        if !numbers.iter().all(|v| v.is_finite()) {
            return fail(t_end, "control record");
        }
    }
    if let Some(d) = &s.docking {
        if !(d.time_s.is_finite() && d.relative_speed_mps.is_finite() && d.separation_m.is_finite())
        {
            return fail(t_end, "docking");
        }
    }
    Ok(())
}
