//! The `solve` operation: the rigid optimiser, or with `"model": "viscoelastic"` the least
//! thrust of a law over capture scenarios (`min_thrust`) or a feedforward design
//! (`peak_tension`). The response is a valid `simulate` and `verify` input.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use tether_optim::{
    Design, ElasticObjective, ElasticProblem, ElasticSettings, Observer, OptimiseSettings, Problem,
    Solution, Status, Threshold,
};
use tether_sim::{LawSpec, SystemParams};

use crate::config::{Config, Document, Optimise, Uncertainty};
use crate::curve::{rigid_curve, scenario_runs, RigidCurve, ScenarioRuns};
use crate::error::{ApiError, Result};
use crate::input::{self, optimise_error};
use crate::limits::{self, MAX_SCENARIOS};

/// A rigid solve: every field of [`Solution`], then the config name, the system (with the
/// solution's thrust) and the settings used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RigidSolve {
    /// The solution.
    #[serde(flatten)]
    pub solution: Solution,
    /// The config's name.
    pub config: String,
    /// The system, its `thrust_n` the solution's thrust.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: OptimiseSettings,
    /// L, dL/dt and T of the law at its thrust on the rigid tether (for the figure; not part
    /// of the JSON, and absent without a law).
    #[serde(skip)]
    pub curve: Option<RigidCurve>,
}

/// A least-thrust search over capture scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ThresholdSolve {
    /// The threshold.
    #[serde(flatten)]
    pub threshold: Threshold,
    /// The law whose threshold this is.
    pub law: LawSpec,
    /// The config's name.
    pub config: String,
    /// The system, its `thrust_n` the threshold.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// A feedforward design over capture scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DesignSolve {
    /// The design.
    #[serde(flatten)]
    pub design: Design,
    /// The config's name.
    pub config: String,
    /// The system, its `thrust_n` the design's thrust.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// A robust rigid solve: the law certified over a box of masses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RobustRigidSolve {
    /// The robust solution.
    #[serde(flatten)]
    pub solution: tether_optim::RobustSolution,
    /// The config's name.
    pub config: String,
    /// The nominal system, its `thrust_n` the solution's thrust.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: OptimiseSettings,
}

/// A robust least-thrust search (the scenario approach).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RobustThresholdSolve {
    /// The robust threshold.
    #[serde(flatten)]
    pub threshold: tether_optim::robust::RobustThreshold,
    /// The config's name.
    pub config: String,
    /// The nominal system, its `thrust_n` the threshold.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// A robust feedforward design (the scenario approach).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RobustDesignSolve {
    /// The robust design.
    #[serde(flatten)]
    pub design: tether_optim::RobustDesign,
    /// The config's name.
    pub config: String,
    /// The nominal system, its `thrust_n` the design's thrust.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// A feedback design over capture scenarios (the gains of a `tension_feedback` law).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FeedbackDesignSolve {
    /// The design.
    #[serde(flatten)]
    pub design: tether_optim::FeedbackDesign,
    /// The config's name.
    pub config: String,
    /// The system, its `thrust_n` the design's thrust.
    pub system: SystemParams,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// A robust feedback design (drawn scenarios, the a-posteriori check).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RobustFeedbackDesignSolve {
    /// The robust design.
    #[serde(flatten)]
    pub design: tether_optim::robust::RobustFeedbackDesign,
    /// The config's name.
    pub config: String,
    /// The nominal system, its `thrust_n` the design's thrust.
    pub system: SystemParams,
    /// The nominal capture state the scenarios and the check samples were drawn about.
    pub initial_state: tether_sim::InitialState,
    /// The uncertainty they were drawn from: with it `verify` re-runs the check's samples.
    pub uncertainty: tether_optim::robust::Uncertainty,
    /// The settings used.
    pub optimise: ElasticSettings,
    /// Every scenario × tension form of the settings simulated at the result's law and thrust
    /// (for the figure; not part of the JSON, and absent without a law or when read back).
    #[serde(skip)]
    pub runs: Option<Vec<ScenarioRuns>>,
}

/// Whether the viscoelastic settings ask for a feedback design: objective `peak_tension` with
/// a `tension_feedback` law.
pub fn is_feedback_design(s: &ElasticSettings) -> bool {
    s.objective == ElasticObjective::PeakTension
        && matches!(s.law, Some(LawSpec::TensionFeedback { .. }))
}

/// The response of `solve`, by what was solved.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum SolveResponse {
    /// The rigid optimiser.
    Rigid(Box<RigidSolve>),
    /// `min_thrust` over scenarios.
    Threshold(Box<ThresholdSolve>),
    /// `peak_tension` design over scenarios.
    Design(Box<DesignSolve>),
    /// The rigid optimiser over a box of masses.
    RobustRigid(Box<RobustRigidSolve>),
    /// `min_thrust` over drawn scenarios.
    RobustThreshold(Box<RobustThresholdSolve>),
    /// `peak_tension` design over drawn scenarios.
    RobustDesign(Box<RobustDesignSolve>),
    /// The gains of a `tension_feedback` law over scenarios.
    FeedbackDesign(Box<FeedbackDesignSolve>),
    /// The gains of a `tension_feedback` law over drawn scenarios.
    RobustFeedbackDesign(Box<RobustFeedbackDesignSolve>),
}

impl SolveResponse {
    /// How the solve ended.
    pub fn status(&self) -> Status {
        match self {
            Self::Rigid(r) => r.solution.status,
            Self::Threshold(t) => t.threshold.status,
            Self::Design(d) => d.design.status,
            Self::RobustRigid(r) => r.solution.status,
            Self::RobustThreshold(t) => t.threshold.status,
            Self::RobustDesign(d) => d.design.status,
            Self::FeedbackDesign(d) => d.design.status,
            Self::RobustFeedbackDesign(d) => d.design.design.status,
        }
    }

    /// Why it ended so (set unless optimal).
    pub fn message(&self) -> Option<&str> {
        match self {
            Self::Rigid(r) => r.solution.message.as_deref(),
            Self::Threshold(t) => t.threshold.message.as_deref(),
            Self::Design(d) => d.design.message.as_deref(),
            Self::RobustRigid(r) => r.solution.message.as_deref(),
            Self::RobustThreshold(t) => t.threshold.message.as_deref(),
            Self::RobustDesign(d) => d.design.message.as_deref(),
            Self::FeedbackDesign(d) => d.design.message.as_deref(),
            Self::RobustFeedbackDesign(d) => d.design.design.message.as_deref(),
        }
    }

    /// The response read back as an input document, exactly as its JSON written to a file
    /// and read again would be (a valid `simulate` and `verify` input).
    pub fn as_document(&self) -> Result<Document> {
        let v = serde_json::to_value(self)
            .map_err(|e| ApiError::failed(format!("the response is not JSON: {e}")))?;
        Document::from_value(v)
    }

    /// The law and thrust found, when there is one.
    pub fn law_and_thrust(&self) -> Option<(&LawSpec, f64)> {
        match self {
            Self::Rigid(r) => r.solution.law.as_ref().zip(r.solution.thrust_n),
            Self::Threshold(t) => Some(&t.law).zip(t.threshold.thrust_n),
            Self::Design(d) => d.design.law.as_ref().zip(d.design.thrust_n),
            Self::RobustRigid(r) => r.solution.law.as_ref().zip(r.solution.thrust_n),
            Self::RobustThreshold(t) => Some(&t.threshold.law).zip(t.threshold.thrust_n),
            Self::RobustDesign(d) => d.design.law.as_ref().zip(d.design.thrust_n),
            Self::FeedbackDesign(d) => d.design.law.as_ref().zip(d.design.thrust_n),
            Self::RobustFeedbackDesign(d) => {
                d.design.design.law.as_ref().zip(d.design.design.thrust_n)
            }
        }
    }
}

/// The rigid problem of a config: its `system` (its thrust ignored: the settings decide it)
/// and its rigid `optimise` settings.
pub fn rigid_problem(cfg: &Config, settings: &OptimiseSettings) -> Result<Problem> {
    let system = input::system(&cfg.system)?;
    let problem = Problem {
        system,
        settings: settings.clone(),
    };
    problem.validate().map_err(|e| optimise_error(e, false))?;
    limits::check_lp_size(settings.samples, settings.terms)
        .and_then(|()| limits::check_thrust(&settings.thrust_n))
        .map_err(|e| e.within("optimise"))?;
    Ok(problem)
}

/// The validated viscoelastic problem of a config: its system and elastic settings.
pub fn elastic_problem(cfg: &Config, s: &ElasticSettings) -> Result<ElasticProblem> {
    let system = input::system(&cfg.system)?;
    if let Some(list) = &s.scenarios {
        limits::check_len(
            "scenarios",
            list.len(),
            MAX_SCENARIOS,
            "each is simulated under each tension form at every candidate",
        )
        .map_err(|e| e.within("optimise"))?;
    }
    if let Some(law) = &s.law {
        input::law_size(law).map_err(|e| e.within("optimise.law"))?;
    }
    let problem = ElasticProblem {
        system,
        settings: s.clone(),
    };
    problem.validate().map_err(|e| optimise_error(e, true))?;
    limits::check_steps(&s.sim_settings(), system.duration_s)
        .and_then(|()| limits::check_docking(s.docking_radius_m, system.initial_length_m))
        .and_then(|()| limits::check_thrust(&s.thrust_n))
        .map_err(|e| e.within("optimise"))?;
    Ok(problem)
}

/// Runs `solve` on a config named `name`; `observer` hears of progress and may cancel.
/// Infeasible and unconverged solves are responses (see [`SolveResponse::status`]).
///
/// ```
/// use tether_api::{solve, Config};
/// let r = solve("default", &Config::default(), &tether_optim::Silent)?;
/// assert_eq!(r.status(), tether_optim::Status::Optimal);
/// # Ok::<(), tether_api::ApiError>(())
/// ```
pub fn solve(name: &str, cfg: &Config, observer: &dyn Observer) -> Result<SolveResponse> {
    cfg.refuse_law_plan("solve")?;
    let optimise = cfg
        .optimise
        .clone()
        .unwrap_or_else(|| Optimise::Rigid(OptimiseSettings::default()));
    match optimise {
        Optimise::Rigid(settings) if cfg.uncertainty.is_some() => {
            let problem = rigid_problem(cfg, &settings)?;
            let Some(Uncertainty::MassBox(b)) = &cfg.uncertainty else {
                return Err(ApiError::invalid(
                    "optimise.uncertainty",
                    "with the rigid model the uncertainty is a box of masses",
                ));
            };
            let solution =
                tether_optim::solve_robust(&problem, b).map_err(|e| optimise_error(e, false))?;
            let mut system = cfg.system;
            if let Some(f) = solution.thrust_n {
                system.thrust_n = f;
            }
            crate::finite::checked(SolveResponse::RobustRigid(Box::new(RobustRigidSolve {
                solution,
                config: name.to_string(),
                system,
                optimise: problem.settings,
            })))
        }
        Optimise::Viscoelastic(s) if cfg.uncertainty.is_some() => {
            let problem = elastic_problem(cfg, &s)?;
            let Some(Uncertainty::Sampled(u)) = &cfg.uncertainty else {
                return Err(ApiError::invalid(
                    "optimise.uncertainty",
                    "with the viscoelastic model the uncertainty is dispersed parameters",
                ));
            };
            let initial = cfg.initial_or_default();
            let mut out_system = cfg.system;
            let s = problem.settings.clone();
            match s.objective {
                ElasticObjective::MinThrust => {
                    let Some(law) = s.law.clone() else {
                        return Err(ApiError::invalid(
                            "optimise.law",
                            "missing: min_thrust needs the law whose threshold is sought",
                        ));
                    };
                    let t = tether_optim::robust_min_thrust(&problem, &initial, &law, u, observer)
                        .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = t.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs = scenario_runs_of(Some(&t.law).zip(t.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::RobustThreshold(Box::new(
                        RobustThresholdSolve {
                            threshold: t,
                            config: name.to_string(),
                            system: out_system,
                            optimise: s,
                            runs,
                        },
                    )))
                }
                _ if is_feedback_design(&s) => {
                    let d = tether_optim::robust::robust_feedback_design(
                        &problem, &initial, u, observer,
                    )
                    .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = d.design.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs =
                        scenario_runs_of(d.design.law.as_ref().zip(d.design.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::RobustFeedbackDesign(Box::new(
                        RobustFeedbackDesignSolve {
                            design: d,
                            config: name.to_string(),
                            system: out_system,
                            initial_state: initial,
                            uncertainty: (**u).clone(),
                            optimise: s,
                            runs,
                        },
                    )))
                }
                _ => {
                    let d = tether_optim::robust_design(&problem, &initial, u, observer)
                        .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = d.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs = scenario_runs_of(d.law.as_ref().zip(d.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::RobustDesign(Box::new(
                        RobustDesignSolve {
                            design: d,
                            config: name.to_string(),
                            system: out_system,
                            optimise: s,
                            runs,
                        },
                    )))
                }
            }
        }
        Optimise::Rigid(settings) => {
            let problem = rigid_problem(cfg, &settings)?;
            let solution = tether_optim::solve(&problem).map_err(|e| optimise_error(e, false))?;
            let mut system = cfg.system;
            if let Some(f) = solution.thrust_n {
                system.thrust_n = f;
            }
            let curve = match (&solution.law, solution.thrust_n) {
                (Some(law), Some(f)) => Some(rigid_curve(&problem.system, law, f)?),
                _ => None,
            };
            crate::finite::checked(SolveResponse::Rigid(Box::new(RigidSolve {
                solution,
                config: name.to_string(),
                system,
                optimise: problem.settings,
                curve,
            })))
        }
        Optimise::Viscoelastic(s) => {
            let problem = elastic_problem(cfg, &s)?;
            let s = problem.settings.clone();
            let mut out_system = cfg.system;
            match s.objective {
                ElasticObjective::MinThrust => {
                    let Some(law) = s.law.clone() else {
                        return Err(ApiError::invalid(
                            "optimise.law",
                            "missing: min_thrust needs the law whose threshold is sought",
                        ));
                    };
                    let t = tether_optim::min_thrust(&problem, &law, observer)
                        .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = t.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs = scenario_runs_of(Some(&law).zip(t.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::Threshold(Box::new(ThresholdSolve {
                        threshold: t,
                        law,
                        config: name.to_string(),
                        system: out_system,
                        optimise: s,
                        runs,
                    })))
                }
                _ if is_feedback_design(&s) => {
                    let d = tether_optim::feedback_design(&problem, observer)
                        .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = d.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs = scenario_runs_of(d.law.as_ref().zip(d.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::FeedbackDesign(Box::new(
                        FeedbackDesignSolve {
                            design: d,
                            config: name.to_string(),
                            system: out_system,
                            optimise: s,
                            runs,
                        },
                    )))
                }
                _ => {
                    let d = tether_optim::design(&problem, observer)
                        .map_err(|e| optimise_error(e, true))?;
                    if let Some(f) = d.thrust_n {
                        out_system.thrust_n = f;
                    }
                    let runs = scenario_runs_of(d.law.as_ref().zip(d.thrust_n), cfg, &s)?;
                    crate::finite::checked(SolveResponse::Design(Box::new(DesignSolve {
                        design: d,
                        config: name.to_string(),
                        system: out_system,
                        optimise: s,
                        runs,
                    })))
                }
            }
        }
    }
}

/// The scenario runs a viscoelastic response carries for its figure: every scenario × form of
/// `s` at the result's law and thrust, simulated once here (the optimiser's own runs are
/// summaries), `None` when the solve found no law.
fn scenario_runs_of(
    result: Option<(&LawSpec, f64)>,
    cfg: &Config,
    s: &ElasticSettings,
) -> Result<Option<Vec<ScenarioRuns>>> {
    result
        .map(|(law, f)| scenario_runs(&cfg.system, law, f, s))
        .transpose()
}

/// The response `solve` gave for `cfg`, read back from its JSON document `result` (a front end
/// that holds only the document: Python's result dict, a saved `--out` file), for its figure.
/// The variant is the one `solve` makes of `cfg`. A rigid result gets its curves again
/// ([`rigid_curve`], closed form); a viscoelastic one has no runs (the JSON does not hold
/// them), so its figure re-runs them. A document that is not such a result is invalid input.
pub fn solve_response_of(cfg: &Config, result: serde_json::Value) -> Result<SolveResponse> {
    fn read<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<Box<T>> {
        serde_path_to_error::deserialize(v)
            .map(Box::new)
            .map_err(|e| {
                let at = e.path().to_string();
                ApiError::invalid(
                    if at == "." { String::new() } else { at },
                    format!("not a solve result of this config: {}", e.inner()),
                )
            })
    }
    let elastic = |s: &ElasticSettings| s.objective == ElasticObjective::MinThrust;
    let response = match (&cfg.optimise, cfg.uncertainty.is_some()) {
        (None | Some(Optimise::Rigid(_)), true) => SolveResponse::RobustRigid(read(result)?),
        (None | Some(Optimise::Rigid(_)), false) => {
            let mut r: Box<RigidSolve> = read(result)?;
            if let (Some(law), Some(f)) = (&r.solution.law, r.solution.thrust_n) {
                r.curve = Some(rigid_curve(&input::system(&cfg.system)?, law, f)?);
            }
            SolveResponse::Rigid(r)
        }
        (Some(Optimise::Viscoelastic(s)), true) if is_feedback_design(s) => {
            SolveResponse::RobustFeedbackDesign(read(result)?)
        }
        (Some(Optimise::Viscoelastic(s)), false) if is_feedback_design(s) => {
            SolveResponse::FeedbackDesign(read(result)?)
        }
        (Some(Optimise::Viscoelastic(s)), true) if elastic(s) => {
            SolveResponse::RobustThreshold(read(result)?)
        }
        (Some(Optimise::Viscoelastic(_)), true) => SolveResponse::RobustDesign(read(result)?),
        (Some(Optimise::Viscoelastic(s)), false) if elastic(s) => {
            SolveResponse::Threshold(read(result)?)
        }
        (Some(Optimise::Viscoelastic(_)), false) => SolveResponse::Design(read(result)?),
    };
    Ok(response)
}
