//! The `simulate` operation: a config (or a `solve` result) in, the run's summary, events and
//! trajectory out.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use tether_sim::{
    InitialState, LawSpec, Model, SimError, SimResult, SimSettings, SystemParams, TensionForm,
};

use crate::config::{Config, Document, Optimise};
use crate::error::{ApiError, Result};
use crate::input::SimInput;

/// What a simulation ran: the validated inputs, echoed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulateInput {
    /// The system.
    pub system: SystemParams,
    /// The tension form of the run (`system.tether.tension`).
    pub tension: TensionForm,
    /// The law.
    pub law: LawSpec,
    /// The system fields the law planned with where they differ from `system` (the config's
    /// `law_plan`); absent when the law planned with `system`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law_plan: Option<crate::plan::LawPlan>,
    /// The initial state.
    pub initial_state: InitialState,
    /// The settings.
    pub simulation: SimSettings,
}

/// How a viscoelastic run of a rigid `solve` result compares with the rigid certificate: the
/// certificate proves the rigid tether's extrema, not the elastic one's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RigidComparison {
    /// The certified peak of the rigid tether (N).
    pub certified_peak_tension_n: f64,
    /// The peak of this elastic run (N).
    pub elastic_peak_tension_n: f64,
    /// Elastic minus certified peak (N).
    pub peak_difference_n: f64,
    /// The certified minimum of the rigid tether (N).
    pub certified_min_tension_n: f64,
    /// The minimum of this elastic run (N).
    pub elastic_min_tension_n: f64,
    /// Elastic minus certified minimum (N).
    pub min_difference_n: f64,
    /// What the numbers mean.
    pub note: String,
}

/// The response of `simulate`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulateResponse {
    /// The config's name.
    pub config: String,
    /// What was run.
    pub input: SimulateInput,
    /// The run: its summary (peak/minimum tension, work, collisions, docking), its events and
    /// its trajectory at `simulation.output_step_s`, as the simulator returned them (a figure
    /// draws from it by reference).
    #[serde(flatten)]
    pub run: SimResult,
    /// For a rigid `solve` result run on the viscoelastic model: how far this run is from the
    /// certified rigid extrema.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_certificate: Option<RigidComparison>,
}

impl SimulateResponse {
    /// The run (for figures).
    pub fn result(&self) -> &SimResult {
        &self.run
    }
}

/// The run's fields read through the response (`response.summary`, `response.trajectory`).
impl std::ops::Deref for SimulateResponse {
    type Target = SimResult;
    fn deref(&self) -> &SimResult {
        &self.run
    }
}

impl std::ops::DerefMut for SimulateResponse {
    fn deref_mut(&mut self) -> &mut SimResult {
        &mut self.run
    }
}

/// The config a document asks to simulate: a config as it is, or a result's `system` and
/// `law` with the default initial state and simulation settings.
fn config_of(doc: &Document) -> Result<(Config, Option<(f64, f64)>)> {
    match doc {
        Document::Config(c) => Ok((c.as_ref().clone(), None)),
        Document::Result(r) => {
            let Some(law) = r.law.clone() else {
                return Err(ApiError::invalid(
                    "law",
                    format!(
                        "the result holds no law (status {}): nothing to simulate",
                        serde_json::to_value(r.status).unwrap_or_default()
                    ),
                ));
            };
            // A mass-box result's extrema are over its box, not the nominal system's.
            let certified = match (&r.optimise, r.peak_tension_n, r.min_tension_n) {
                (Some(Optimise::Rigid(_)), Some(p), Some(m)) if r.mass_box.is_none() => {
                    Some((p, m))
                }
                _ => None,
            };
            Ok((
                Config {
                    system: r.system,
                    law: Some(law),
                    ..Config::default()
                },
                certified,
            ))
        }
    }
}

/// Runs `simulate` on a document named `name`.
///
/// ```
/// use tether_api::{simulate, Document};
/// let doc = Document::from_bytes(br#"{"simulation": {"model": "rigid"}}"#)?;
/// let r = simulate("example", &doc)?;
/// assert!((r.summary.peak_tension_n - 90.20).abs() < 0.01); // Table 1, law (8)
/// # Ok::<(), tether_api::ApiError>(())
/// ```
pub fn simulate(name: &str, doc: &Document) -> Result<SimulateResponse> {
    let (cfg, certified) = config_of(doc)?;
    let i = SimInput::from_config(&cfg)?;
    let r =
        tether_sim::simulate(&i.params, &i.law, &i.initial, &i.settings).map_err(|e| match e {
            SimError::IntegrationFailed { .. } => ApiError::failed(e.to_string()),
            other => ApiError::from(other),
        })?;
    let rigid_certificate = certified
        .filter(|_| r.summary.model == Model::Viscoelastic)
        .map(|(peak, min)| RigidComparison {
            certified_peak_tension_n: peak,
            elastic_peak_tension_n: r.summary.peak_tension_n,
            peak_difference_n: r.summary.peak_tension_n - peak,
            certified_min_tension_n: min,
            elastic_min_tension_n: r.summary.min_tension_n,
            min_difference_n: r.summary.min_tension_n - min,
            note: "the certificate of a rigid solve bounds the rigid tether's tension only; \
                   this run is the viscoelastic tether, whose peak and minimum differ as shown \
                   (check elastic designs with \"model\": \"viscoelastic\")"
                .into(),
        });
    crate::finite::checked(SimulateResponse {
        config: name.to_string(),
        input: SimulateInput {
            system: i.params,
            tension: i.params.tether.tension,
            law: i.law_spec,
            law_plan: i.law_plan,
            initial_state: i.initial,
            simulation: i.settings,
        },
        run: r,
        rigid_certificate,
    })
}
