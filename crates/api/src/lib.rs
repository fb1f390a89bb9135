//! `tether-api`: the requests every tether-opt front end shares — the CLI, the Python package
//! and the HTTP service are thin shells over it.
//!
//! - [`Config`] / [`Document`]: the one config schema (sections `system`, `law`,
//!   `initial_state`, `simulation`, `optimise`, `verify`, `dispersion`), its defaults, strict parsing
//!   ([`parse::document`]: one JSON object, no duplicate keys, nothing after it) and a `solve`
//!   result read back as an input.
//! - Operations, request in, response out: [`simulate`], [`solve`], [`verify`], [`pareto`],
//!   [`dispersion_run`] (with [`dispersion_merge`], [`dispersion_summary`], [`dispersion_replay`]).
//!   Each response serialises to exactly the JSON the CLI prints.
//! - [`ApiError`]: invalid input with the JSON path of the bad value, a failed run, or a
//!   cancelled call. An infeasible optimisation is a response, not an error.
//! - [`schema`]: the config's JSON Schema; [`limits`]: every bound on an input
//!   (`docs/limits.md`); [`finite`]: the last check of every operation, finite numbers only.
//!
//! Embedding, as the README's section "From Rust" shows it (a crate that depends on
//! tether-api alone; `tests/readme.rs` checks the two stay the same):
//!
//! ```
//! use tether_api::{simulate, solve, verify, ApiError, Config, Silent, Status};
//!
//! let cfg = Config::from_bytes(br#"{"optimise": {"terms": 8}}"#)?;
//! let law = solve("example", &cfg, &Silent)?;
//! assert_eq!(law.status(), Status::Optimal);
//! let doc = law.as_document()?; // as its JSON read back from a file
//! assert!(verify("example", &doc, &Silent)?.ok());
//! let run = simulate("example", &doc)?;
//! assert!(run.summary.peak_tension_n > 0.0);
//! // Invalid input lists every offending field with its JSON path.
//! let bad = br#"{"system": {"tug_mass_kg": "heavy"}, "optimise": {"terms": -1}}"#;
//! let issues = Config::from_bytes(bad).err().map(|e| e.issues()).unwrap_or_default();
//! let paths: Vec<String> = issues.iter().map(|i| i.path.to_string()).collect();
//! assert_eq!(paths, ["optimise.terms", "system.tug_mass_kg"]);
//! # Ok::<(), ApiError>(())
//! ```

mod config;
mod curve;
mod dispersion;
mod error;
pub mod finite;
mod input;
pub mod limits;
mod pareto;
pub mod parse;
mod plan;
mod reading;
mod schema;
mod simulate;
mod solve;
mod verify;

pub use config::{Config, Document, Optimise, SolveResult, Uncertainty};
pub use curve::{rigid_curve, scenario_runs, RigidCurve, ScenarioRuns, RIGID_CURVE_POINTS};
pub use dispersion::{
    dispersion_importance_merge, dispersion_importance_shard, dispersion_merge, dispersion_rare,
    dispersion_replay, dispersion_run, dispersion_sensitivity, dispersion_settings,
    dispersion_summary, dispersion_whole_summary, is_rare_event, method_named, DispersionOptions,
};
pub use error::{ApiError, FieldIssue, Result};
pub use input::SimInput;
pub use pareto::{pareto, pareto_merge, pareto_shard, ParetoResponse, ParetoShardResponse};
/// `law_plan`: the system a law plans with where it differs from the one it runs on.
pub use plan::{plan_fields, LawPlan};
pub use schema::schema;
pub use simulate::{simulate, RigidComparison, SimulateInput, SimulateResponse};
pub use solve::{
    is_feedback_design, solve, solve_response_of, DesignSolve, FeedbackDesignSolve, RigidSolve,
    RobustFeedbackDesignSolve, SolveResponse, ThresholdSolve,
};
/// A dispersion's sampling plan or rare-event estimator (`dispersion.method`).
pub use tether_optim::dispersion::Method;
/// A rare-event dispersion's answer (subset simulation or importance sampling).
pub use tether_optim::dispersion::{FailurePoint, RareEventResult, RareMode};
/// One shard of an importance-sampling dispersion (`--shard K/N` with method `importance`).
pub use tether_optim::dispersion::{ImportanceShard, ImportanceShardMode};
/// The Sobol indices of `dispersion.sensitivity`.
pub use tether_optim::dispersion::{OutputIndices, SensitivityOutput, SensitivityResult};
/// One Sobol index with its bootstrap interval.
pub use tether_optim::rare::Index as SobolIndex;
/// The number formatter of every message (shortest round-trip, exponent form for large and
/// small magnitudes), shared with the libraries.
pub use tether_sim::number;
pub use verify::{
    verify, CornerCheck, RigidReport, ScenarioReport, ScenarioViolation, VerifyReport,
};

// What a caller of the operations needs from the libraries, so that a front end (or a crate
// embedding tether-opt) depends on tether-api alone.
/// What a response's runs are made of: a run ([`SimResult`]) with its events, its model and
/// tension form; a rigid solution; a dispersion's failure modes and scatter points (for
/// figures and other readers of responses).
pub use tether_optim::dispersion::{Mode, ScatterPoint};
pub use tether_optim::{scatter, Solution};
/// A `solve` result's status, and the dispersion's shard types (`--shard K/N`, merge).
pub use tether_optim::{DispersionSummary, Shard, ShardResult, Status};
/// Progress, messages and cancellation for long operations ([`Silent`]: none; [`Tracker`]:
/// counters a front end can poll from another thread).
pub use tether_optim::{Observer, Silent, Tracker};
/// A feedback run's controller record (commands, payout, measured tension) and energy balance.
pub use tether_sim::{ControlRecord, ControlSample, EnergyBalance};
/// The parameter registries: every dispersible or overridable field of the system and capture
/// state ([`Param`]) and of a feedback law ([`LawParam`]), either one a [`Dispersible`], with its
/// name, unit and range.
pub use tether_sim::{Dispersible, LawParam, Param, Range as ParamRange};
pub use tether_sim::{Event, EventKind, Model, SimResult, TensionForm};
/// The JSON path an error names, and its segments (a key or an index).
pub use tether_sim::{FieldPath, Segment};
/// One sample of a trajectory and what it marks (an output sample, an event, an extremum).
pub use tether_sim::{Sample, SampleKind};
