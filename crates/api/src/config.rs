//! The config schema every front end reads: the `system`, `law`, `initial_state`,
//! `simulation`, `optimise` and `verify` sections, with their defaults, and a `solve` result
//! read back as an input. Unknown keys are rejected everywhere with their path.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use tether_optim::{ElasticSettings, OptimiseSettings, Requirements, Status};
use tether_sim::{InitialState, LawSpec, SimSettings, SystemParams};

use crate::error::{ApiError, Result};
use crate::parse;

/// A whole config. Every section is optional (Table 1, law (8), the paper's initial state and
/// simulation defaults); each operation reads the sections it needs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The JSON Schema this file follows (for editors' completion; `tether-opt schema` prints
    /// it). Ignored by every operation.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// The two-body system (default: Table 1).
    #[serde(default)]
    pub system: SystemParams,
    /// The length law (default: the paper's law (8)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<LawSpec>,
    /// The initial state (default: x1 = L0, x2 = 0, at rest — the paper's (14)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_state: Option<InitialState>,
    /// Simulation settings (every field has a default).
    #[serde(default)]
    pub simulation: SimSettings,
    /// Optimisation settings for `solve` and `pareto`: the rigid optimiser, or with
    /// `"model": "viscoelastic"` the capture-scenario threshold and design; `uncertainty`
    /// makes the solve robust.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<OptimiseSchema>")]
    pub optimise: Option<Optimise>,
    /// Requirements for `verify` of a cosine-series law against the rigid tether.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verify: Option<Requirements>,
    /// A Monte Carlo dispersion of the law over uncertain parameters, for `dispersion`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<tether_optim::DispersionSettings>,
    /// The system fields the law plans with where they differ from `system` (the run's), for
    /// `simulate`: a replayed dispersion sample's law planned with the nominal masses, thrust,
    /// EA and C. Default: none (the law plans with `system`). Other commands refuse it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law_plan: Option<crate::plan::LawPlan>,
    /// `optimise.uncertainty`, read with the `optimise` section (its shape depends on the
    /// section's model): what a robust `solve` must hold for.
    #[serde(skip)]
    #[schemars(skip)]
    pub uncertainty: Option<Uncertainty>,
}

/// `optimise.uncertainty`: with the rigid model a box of masses (the law is certified over the
/// whole box), with the viscoelastic model dispersed parameters and a violation probability
/// (the scenario approach). See docs/robust.md.
#[derive(Debug, Clone, PartialEq)]
pub enum Uncertainty {
    /// `{"tug_mass_kg": [lo, hi], "debris_mass_kg": [lo, hi]}`.
    MassBox(tether_optim::MassBox),
    /// `{"parameters": {...}, "violation_probability": ε, "confidence": β, ...}`.
    Sampled(Box<tether_optim::robust::Uncertainty>),
}

/// The JSON Schema of an `optimise` section (schema only: reading goes through
/// [`Optimise::from_value`]).
#[derive(JsonSchema)]
#[serde(untagged, deny_unknown_fields)]
#[allow(dead_code, clippy::large_enum_variant)]
enum OptimiseSchema {
    /// The rigid optimiser, optionally over a box of masses.
    Rigid {
        #[serde(flatten)]
        settings: OptimiseSettings,
        /// A box of masses the law must hold for (certified at its corners).
        uncertainty: Option<tether_optim::MassBox>,
    },
    /// Capture scenarios, optionally drawn from dispersed parameters.
    Viscoelastic {
        #[serde(flatten)]
        settings: ElasticSettings,
        /// Dispersed parameters, ε and β of the scenario approach.
        uncertainty: Option<tether_optim::robust::Uncertainty>,
    },
}

/// The `optimise` section: which settings it holds is decided by its `model` key (absent or
/// `"rigid"`: [`OptimiseSettings`]; `"viscoelastic"`: [`ElasticSettings`]).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Optimise {
    /// The certified rigid-tether optimiser.
    Rigid(OptimiseSettings),
    /// Capture scenarios on the viscoelastic tether.
    Viscoelastic(Box<ElasticSettings>),
}

impl<'de> Deserialize<'de> for Optimise {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Optimise::from_value(v).map_err(serde::de::Error::custom)
    }
}

impl Optimise {
    /// Reads the section from its JSON value; paths are relative to the section.
    pub fn from_value(v: Value) -> Result<Self> {
        let model = match v.get("model") {
            None => "rigid".to_string(),
            Some(Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(ApiError::invalid(
                    "model",
                    format!("must be \"rigid\" or \"viscoelastic\", got {other}"),
                ))
            }
        };
        if !v.is_object() {
            return Err(ApiError::invalid("", format!("must be an object, got {v}")));
        }
        match model.as_str() {
            "rigid" => Ok(Self::Rigid(parse::typed(v)?)),
            "viscoelastic" => Ok(Self::Viscoelastic(Box::new(parse::typed(v)?))),
            other => Err(ApiError::invalid(
                "model",
                format!(
                    "unknown model \"{other}\": expected \"rigid\" or \"viscoelastic\" \
                     (lower case)"
                ),
            )),
        }
    }

    /// Reads the section and its `uncertainty` member (whose shape follows the model).
    pub fn with_uncertainty(mut v: Value) -> Result<(Self, Option<Uncertainty>)> {
        let u = v.as_object_mut().and_then(|m| m.remove("uncertainty"));
        let o = Self::from_value(v)?;
        let u = match (u, &o) {
            (None | Some(Value::Null), _) => None,
            (Some(u), Optimise::Rigid(_)) => {
                Some(Uncertainty::MassBox(parse::section(u, "uncertainty")?))
            }
            (Some(u), Optimise::Viscoelastic(_)) => Some(Uncertainty::Sampled(Box::new(
                parse::section(u, "uncertainty")?,
            ))),
        };
        Ok((o, u))
    }

    /// The settings of the rigid optimiser, if that is what the section holds.
    pub fn rigid(&self) -> Option<&OptimiseSettings> {
        match self {
            Self::Rigid(s) => Some(s),
            Self::Viscoelastic(_) => None,
        }
    }
}

impl Config {
    /// The typed reading alone: the first fault, in its own words (`crate::reading` adds the
    /// schema's account of every other one).
    pub(crate) fn read(v: Value) -> Result<Self> {
        let Value::Object(mut map) = v else {
            return Err(ApiError::invalid("", "expected a JSON object"));
        };
        // `optimise` is read on its own so that its errors keep their inner path.
        let (optimise, uncertainty) = match map.remove("optimise") {
            None => (None, None),
            Some(o) => {
                let (o, u) = Optimise::with_uncertainty(o).map_err(|e| e.within("optimise"))?;
                (Some(o), u)
            }
        };
        let mut cfg: Config = parse::typed(Value::Object(map))?;
        cfg.optimise = optimise;
        cfg.uncertainty = uncertainty;
        Ok(cfg)
    }

    /// Refuses a `law_plan` in a config for `command`, which does not read one (solve,
    /// verify, pareto and dispersion plan every law with their own systems).
    pub fn refuse_law_plan(&self, command: &str) -> Result<()> {
        match self.law_plan {
            Some(_) => Err(ApiError::invalid(
                "law_plan",
                format!(
                    "is read by simulate only ({command} plans the law with `system` and its \
                     own scenarios or samples); remove it"
                ),
            )),
            None => Ok(()),
        }
    }

    /// The law, defaulting to the paper's law (8).
    pub fn law_or_default(&self) -> LawSpec {
        self.law.clone().unwrap_or_else(LawSpec::paper_law8)
    }

    /// The initial state, defaulting to the paper's (14): at rest, x1 = L0.
    pub fn initial_or_default(&self) -> InitialState {
        self.initial_state
            .unwrap_or_else(|| InitialState::at_rest(self.system.initial_length_m))
    }
}

/// A `solve` result read back as an input (`simulate` and `verify` accept one). Its sections
/// are validated as strictly as a config's; its other keys must be ones a result carries.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveResult {
    /// The config name recorded by `solve`.
    pub config: Option<String>,
    /// How the solve ended.
    pub status: Status,
    /// The optimised system; its `thrust_n` is the solution's thrust.
    pub system: SystemParams,
    /// The law (`None` when the solve found none).
    pub law: Option<LawSpec>,
    /// The settings the law was optimised for: their limits are the requirements (`verify`
    /// requires them).
    pub optimise: Option<Optimise>,
    /// The solution's thrust (N), which must agree with `system.thrust_n`.
    pub thrust_n: Option<f64>,
    /// The certified rigid extrema (N), for comparison with an elastic run.
    pub peak_tension_n: Option<f64>,
    /// See `peak_tension_n`.
    pub min_tension_n: Option<f64>,
    /// The box of masses a robust rigid solve certified its law over (`verify` checks the
    /// requirements at its four corners; see docs/robust.md).
    pub mass_box: Option<tether_optim::MassBox>,
    /// The nominal capture state of a robust feedback design (its draws are about it).
    pub initial_state: Option<InitialState>,
    /// The uncertainty a robust feedback design drew its scenarios and check from.
    pub uncertainty: Option<tether_optim::robust::Uncertainty>,
    /// The a-posteriori check a robust design states (`verify` re-runs a feedback design's).
    pub check: Option<tether_optim::robust::PosterioriCheck>,
}

/// The keys a `solve` result carries besides its sections: the fields of every kind of
/// solve (rigid, threshold, design, and their robust forms: mass box, drawn scenarios).
fn result_keys() -> Vec<String> {
    let mut keys = Vec::new();
    for schema in [
        schemars::schema_for!(tether_optim::Solution),
        schemars::schema_for!(tether_optim::Threshold),
        schemars::schema_for!(tether_optim::Design),
        schemars::schema_for!(tether_optim::RobustSolution),
        schemars::schema_for!(tether_optim::robust::RobustThreshold),
        schemars::schema_for!(tether_optim::RobustDesign),
        schemars::schema_for!(tether_optim::FeedbackDesign),
        schemars::schema_for!(tether_optim::robust::RobustFeedbackDesign),
    ] {
        if let Some(props) = schema.get("properties").and_then(Value::as_object) {
            keys.extend(props.keys().cloned());
        }
    }
    keys.extend(
        [
            "config",
            "system",
            "optimise",
            "law",
            "initial_state",
            "uncertainty",
        ]
        .map(String::from),
    );
    keys
}

impl SolveResult {
    /// Reads a result document (one with a top-level `status`).
    pub fn from_value(v: Value) -> Result<Self> {
        let Value::Object(map) = v else {
            return Err(ApiError::invalid("", "expected a JSON object"));
        };
        let known = result_keys();
        if let Some(k) = map.keys().find(|k| !known.contains(k)) {
            return Err(ApiError::invalid(
                k.as_str(),
                "unknown field: not a key of a `solve` result (a result is read back as \
                 written; edit the config and solve again instead)",
            ));
        }
        let get = |k: &str| map.get(k).cloned().unwrap_or(Value::Null);
        let status: Status = parse::section(get("status"), "status")?;
        let system: SystemParams = match map.get("system") {
            Some(s) => parse::section(s.clone(), "system")?,
            None => {
                return Err(ApiError::invalid(
                    "system",
                    "missing: a result holds its system",
                ))
            }
        };
        let law: Option<LawSpec> = parse::section(get("law"), "law")?;
        let optimise = map
            .get("optimise")
            .map(|o| Optimise::from_value(o.clone()).map_err(|e| e.within("optimise")))
            .transpose()?;
        let num = |k: &str| -> Result<Option<f64>> { parse::section(get(k), k) };
        let config: Option<String> = parse::section(get("config"), "config")?;
        Ok(Self {
            config,
            status,
            system,
            law,
            optimise,
            thrust_n: num("thrust_n")?,
            peak_tension_n: num("peak_tension_n")?,
            min_tension_n: num("min_tension_n")?,
            mass_box: parse::section(get("mass_box"), "mass_box")?,
            initial_state: parse::section(get("initial_state"), "initial_state")?,
            uncertainty: parse::section(get("uncertainty"), "uncertainty")?,
            check: parse::section(get("check"), "check")?,
        })
    }
}

/// An input document: a config, or a `solve` result read back.
#[derive(Debug, Clone, PartialEq)]
pub enum Document {
    /// A config.
    Config(Box<Config>),
    /// A `solve` result.
    Result(Box<SolveResult>),
}
