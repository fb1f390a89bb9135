//! Running a model: [`simulate`] validates the inputs and runs the rigid closed form or the
//! viscoelastic driver. The input and result types are re-exported here under their
//! historical paths.

use crate::driver::run_viscoelastic;
use crate::error::{Result, SimError};
use crate::law::LengthLaw;
use crate::params::SystemParams;
use crate::rigid::simulate_rigid;
use crate::viscoelastic::Viscoelastic;
pub use crate::initial::InitialState;
pub use crate::params::TensionForm;
pub use crate::result::{Docking, EndReason, Sample, SimResult, Summary};
pub use crate::settings::{Integrator, Model, SimSettings, StopAt, MAX_OUTPUT_SAMPLES};

/// Runs one simulation: the rigid closed form or the viscoelastic model, from `initial`.
///
/// ```
/// use tether_sim::*;
/// let p = SystemParams::table1();
/// let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
/// let init = InitialState::stretched(p.initial_length_m, 1.3); // Fig. 4d
/// let set = SimSettings { stop_at: StopAt::Docking, ..SimSettings::default() };
/// let r = simulate(&p, TensionForm::Paper, &law, &init, &set).unwrap();
/// assert!(r.summary.collided);
/// assert!((r.summary.first_collision_s.unwrap() - 13.0).abs() < 1.5);
/// ```
pub fn simulate(
    params: &SystemParams,
    form: TensionForm,
    law: &LengthLaw,
    initial: &InitialState,
    settings: &SimSettings,
) -> Result<SimResult> {
    params.validate()?;
    initial.validate().map_err(|e| e.within("initial_state"))?;
    settings.validate().map_err(|e| e.within("simulation"))?;
    let samples = law.duration() / settings.output_step_s;
    if samples > MAX_OUTPUT_SAMPLES {
        return Err(SimError::invalid(
            "simulation.output_step_s",
            settings.output_step_s,
            "must give at most 1e7 trajectory samples over the manoeuvre \
             (duration / output_step_s <= MAX_OUTPUT_SAMPLES)",
        ));
    }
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
                "simulation.step_s",
                settings.step_s,
                "must be small enough for RK4 on this tether: step_s·max(√(EA/(L0·M)), C/(L0·M)) <= 2.5",
            ));
        }
    }
    match settings.model {
        Model::Rigid => simulate_rigid(params, law, initial, settings),
        Model::Viscoelastic => run_viscoelastic(
            &Viscoelastic {
                params: *params,
                law: law.clone(),
                form,
            },
            initial,
            settings,
        ),
    }
}
