//! Rare failures and what drives them, in the standard-normal space of a dispersion's draws
//! (z = Φ⁻¹(u), u the uniform number each parameter's inverse CDF takes): sampling plans
//! (scrambled Sobol, Latin hypercube) with intervals from independent randomisations, subset
//! simulation, cross-entropy importance sampling, the most probable failure point (FORM), and
//! Sobol sensitivity indices. Every method takes a limit state g(z) (failure is g ≤ 0) and a
//! seed, and is deterministic for the seed on any number of threads. See
//! `docs/dispersion.md`, "Rare failures".
//!
//! ```
//! use tether_optim::rare::{subset_simulation, SubsetSettings};
//! use tether_optim::distribution::normal_cdf;
//! // P(z1 ≥ 3.5) = Φ(−3.5) = 2.3e-4.
//! let g = |z: &[f64]| 3.5 - z[0];
//! let r = subset_simulation(2, &g, &SubsetSettings::default(), 1)?;
//! let p = normal_cdf(-3.5);
//! assert!((r.probability / p).ln().abs() < 3.0 * r.cov.expect("failures found"));
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

// Keyed random streams: SplitMix64 keys over the dispersion's ChaCha8 sample streams.
mod streams;
// Scrambled Sobol points (Joe–Kuo directions, Matoušek scrambling).
mod sobol;
// Latin hypercube points, index-addressable.
mod lhs;
// Student-t intervals over replicates; the log-normal interval of a product estimate.
mod interval;
// Subset simulation with modified-Metropolis chains.
mod subset;
// Cross-entropy importance sampling with a Gaussian-mixture proposal.
mod importance;
// The design point (HL-RF with a merit line search).
mod form;
// Sobol indices: Saltelli design, Jansen estimators, bootstrap intervals.
mod sensitivity;

pub use form::{design_point, DesignPoint, FormSettings, MAX_FORM_ITERATIONS};
pub use importance::{
    importance_adaptation, importance_estimate, importance_point, importance_proposal,
    importance_sampling, importance_term, importance_terms, Adaptation, CeStage, ImportanceResult,
    ImportanceSettings, ImportanceTerm, ImportanceWarning, Proposal, MAX_CE_STAGES, MAX_COMPONENTS,
    MAX_IMPORTANCE_SAMPLES,
};
pub use interval::{
    lognormal_interval, replicate_estimate, student_t_two_sided, ReplicateEstimate,
};
pub use lhs::LatinPlan;
pub use sensitivity::{
    sobol_indices, Index, SensitivitySettings, SobolIndices, MAX_BOOTSTRAP, MAX_SENSITIVITY_SAMPLES,
};
pub use sobol::{SobolPlan, MAX_SOBOL_DIMS};
pub use subset::{
    subset_simulation, SubsetLevel, SubsetResult, SubsetSettings, MAX_SUBSET_LEVELS,
    MAX_SUBSET_SAMPLES,
};
