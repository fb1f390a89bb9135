//! The Monte Carlo dispersion of a length law: the `dispersion` settings, [`run_dispersion`]
//! over one shard of the samples (in parallel, reproducible), [`merge`] of shard results and
//! the one [`summarize`] function both go through, [`replay`] of a single sample, and the
//! points of a failure scatter plot. See `docs/dispersion.md`.
//!
//! ```
//! use tether_optim::dispersion::{run_dispersion, summarize, DispersionSettings, Shard};
//! use tether_optim::{distribution::Distribution, Silent};
//! use tether_sim::{InitialState, LawSpec, SystemParams};
//! let mut s = DispersionSettings::default();
//! s.samples = 40;
//! s.parameters.push(tether_sim::Param::TugPosition, Distribution::Uniform([20.0, 26.0]));
//! let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
//! let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent)?;
//! let summary = summarize(&run);
//! let any = summary.mode(tether_optim::dispersion::Mode::Any);
//! assert!(any.ci95.lower <= any.probability && any.probability <= any.ci95.upper);
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

// The failure modes.
mod mode;
// The drawn fields with their distributions, and the checks of each against its field.
mod parameters;
// The `dispersion` section: integrator, requirements, method and their validation.
mod settings;
// One sample: its draws, its system and initial state, its run and its record.
mod sample;
// Shards and the parallel run over one of them; replay of one sample.
mod engine;
// Joining shard results, checking every record against its recomputed draws.
mod merge;
// Rare failures: the margins as limit states, subset simulation, the design point.
mod tail;
// Importance sampling in shards: the shard document, its run and its bit-exact merge.
mod importance_shard;
// The rare-event entry point (subset simulation, or importance sampling as one shard).
mod rare_event;
// Sobol sensitivity indices of the outputs over a Saltelli design of sample runs.
mod indices;
// The summary: failure modes with their intervals, quantiles, worst samples, sensitivities.
mod summary;

pub use engine::{replay, run_dispersion, SampleInputs, Shard, ShardResult};
pub use importance_shard::{
    merge_importance, run_importance_shard, ImportanceShard, ImportanceShardMode,
};
pub use indices::{
    run_sensitivity, OutputIndices, SensitivityOutput, SensitivityResult, LEAST_RELATIVE_SPREAD,
};
pub use merge::{check_record, merge, merge_shards};
pub use mode::Mode;
pub use parameters::Parameters;
pub use rare_event::run_rare_event;
pub use sample::{draw, sample_law, uniforms, MarginFault, Margins, Outcome, SampleRecord};
pub use settings::{
    DispersionIntegrator, DispersionRequirements, DispersionSettings, Method, SensitivityMethod,
    SensitivityRequest, DEFAULT_REPLICATES, MAX_REPLICATES, MAX_SAMPLES,
};
pub use summary::{
    scatter, summarize, DispersionSummary, IntervalKind, ModeStats, Quantiles, ScatterPoint,
    Sensitivity, WorstSample,
};
pub use tail::{values_at, FailurePoint, RareEventResult, RareMode};
