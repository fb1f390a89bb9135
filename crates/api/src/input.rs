//! Validated inputs built from a config: the system with its physical ranges, a law within
//! the size limits, the initial state and the simulation settings. Paths are the config's.

use tether_optim::OptimError;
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
    }
}

/// Relabels an error whose path starts with the library's name for an input (`from`, e.g.
/// `requirements`) to the config section the user wrote (`to`, e.g. `verify`).
pub fn relabel(e: ApiError, from: &str, to: &str) -> ApiError {
    match e {
        ApiError::Invalid {
            path,
            message,
            more,
        } => {
            let p = FieldPath::parse(from);
            let path = if path.starts_with(&p) {
                let rest: Vec<_> = path.segments()[p.segments().len()..].to_vec();
                let mut out = FieldPath::parse(to);
                for s in rest {
                    out = match s {
                        tether_sim::Segment::Key(k) => out.key(&k),
                        tether_sim::Segment::Index(i) => out.index(i),
                    };
                }
                out
            } else {
                path
            };
            ApiError::Invalid {
                path,
                message,
                more,
            }
        }
        other => other,
    }
}

/// An optimiser error seen from the config: settings paths are under `optimise`, system
/// paths under `system`, law paths under `law` (or `optimise.law` when the law came from
/// there).
pub fn optimise_error(e: OptimError, law_in_optimise: bool) -> ApiError {
    let e = ApiError::from(e);
    let Some(path) = e.path() else {
        return e;
    };
    let first = path.to_string();
    let head = first.split(['.', '[']).next().unwrap_or("").to_string();
    match head.as_str() {
        "settings" => relabel(e, "settings", "optimise"),
        "optimise" | "system" | "initial_state" => e,
        "law" if law_in_optimise => e.within("optimise"),
        "law" => e,
        _ => e.within("optimise"),
    }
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
        // `build` names the config's paths (`law.…`, `system.…`, `initial_state.…`).
        let law = LengthLaw::build(&law_spec, &params, &initial)?;
        cfg.simulation
            .validate()
            .map_err(|e| ApiError::from(e.within("simulation")))?;
        limits::check_run(&cfg.simulation, &params).map_err(|e| e.within("simulation"))?;
        Ok(Self {
            params,
            law,
            law_spec,
            initial,
            settings: cfg.simulation,
        })
    }
}
