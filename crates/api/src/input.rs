//! Validated inputs built from a config: the system with its physical ranges, a law within
//! the size limits, the initial state and the simulation settings. Paths are the config's.

use tether_optim::{Input, OptimError};
use tether_sim::{FieldPath, InitialState, LawSpec, LengthLaw, SimSettings, SystemParams};

use crate::config::Config;
use crate::error::{ApiError, Result};
use crate::limits::{self, MAX_LAW_COEFFICIENTS};

/// A simulation ready to run.
#[derive(Debug, Clone)]
pub struct SimInput {
    /// Validated parameters.
    pub params: SystemParams,
    /// The law, built.
    pub law: LengthLaw,
    /// The law as written (echoed in the response).
    pub law_spec: LawSpec,
    /// What the law plans with, where it differs from `params` (echoed in the response).
    pub law_plan: Option<crate::plan::LawPlan>,
    /// Initial state.
    pub initial: InitialState,
    /// Settings.
    pub settings: SimSettings,
}

/// The validated system of a config (paths `system.…`).
pub fn system(p: &SystemParams) -> Result<SystemParams> {
    limits::check_system(p).map_err(|e| e.within("system"))?;
    Ok(*p)
}

/// Checks a law's size against [`MAX_LAW_COEFFICIENTS`]; paths relative to the law.
pub fn law_size(law: &LawSpec) -> Result<()> {
    match law {
        LawSpec::OddCosine { coefficients } | LawSpec::Cosine { coefficients } => {
            limits::check_len(
                "coefficients",
                coefficients.len(),
                MAX_LAW_COEFFICIENTS,
                "exact extrema cost grows as the cube of the number of terms",
            )
        }
        LawSpec::ElasticFeedforward { reference, .. } => {
            law_size(reference).map_err(|e| e.within("reference"))
        }
        LawSpec::TensionFeedback { reference, .. } => {
            law_size(reference).map_err(|e| e.within("reference"))
        }
    }
}

/// An optimiser error seen from the document: the input its field belongs to is placed where
/// `place` says the document holds it (`None`: a field named without an input), and the
/// field's path relative to that input is kept.
pub fn placed(e: OptimError, place: impl Fn(Option<Input>) -> FieldPath) -> ApiError {
    let split = e.split();
    match (ApiError::from(e), split) {
        (ApiError::Invalid { message, more, .. }, Some((input, field))) => ApiError::Invalid {
            path: field.within(place(Some(input))),
            message,
            more,
        },
        (invalid @ ApiError::Invalid { .. }, None) => invalid.within(place(None)),
        (other, _) => other,
    }
}

/// Where a config holds each input of an optimiser call: the settings (and anything named
/// without an input) in `optimise`, the system, law and initial state in their sections (the
/// law in `optimise.law` when it came from there), a box of masses or dispersed parameters in
/// `optimise.uncertainty`.
pub fn config_place(input: Option<Input>, law_in_optimise: bool) -> FieldPath {
    match input {
        Some(Input::System) => "system".into(),
        Some(Input::InitialState) => "initial_state".into(),
        Some(Input::Law) if law_in_optimise => FieldPath::from("optimise").key("law"),
        Some(Input::Law) => "law".into(),
        Some(Input::MassBox | Input::Uncertainty) => FieldPath::from("optimise").key("uncertainty"),
        _ => "optimise".into(),
    }
}

/// An optimiser error seen from a config ([`config_place`]).
pub fn optimise_error(e: OptimError, law_in_optimise: bool) -> ApiError {
    placed(e, |i| config_place(i, law_in_optimise))
}

impl SimInput {
    /// Validates everything `simulate` needs from a config, naming the JSON path of the first
    /// bad value.
    pub fn from_config(cfg: &Config) -> Result<Self> {
        let params = system(&cfg.system)?;
        let law_spec = cfg.law_or_default();
        law_size(&law_spec).map_err(|e| e.within("law"))?;
        let initial = cfg.initial_or_default();
        initial
            .validate()
            .map_err(|e| ApiError::from(e.within("initial_state")))?;
        // `build` names the config's paths (`law.…`, `system.…`, `initial_state.…`); the law
        // plans with `law_plan` where it is given (its fields named there).
        let law = match &cfg.law_plan {
            None => LengthLaw::build(&law_spec, &params, &initial)?,
            Some(plan) => {
                plan.validate()?;
                LengthLaw::build(&law_spec, &plan.apply(&params), &initial)
                    .map_err(|e| plan.place(e))?
            }
        };
        cfg.simulation
            .validate()
            .map_err(|e| ApiError::from(e.within("simulation")))?;
        limits::check_run(&cfg.simulation, &params).map_err(|e| e.within("simulation"))?;
        Ok(Self {
            params,
            law,
            law_spec,
            law_plan: cfg.law_plan.clone(),
            initial,
            settings: cfg.simulation,
        })
    }
}
