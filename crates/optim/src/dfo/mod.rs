//! Derivative-free minimisation over a box (docs/feedback.md, "The design search"): CMA-ES
//! (Hansen's (μ/μ_w, λ) evolution strategy with cumulative step-size adaptation) in the box
//! scaled to the unit cube, candidates repaired onto the box, restarts with a doubled
//! population. Each generation's candidates are evaluated in parallel with rayon and collected
//! in order, and every random number comes from a stream keyed by (seed, restart), so a result
//! is the same for any number of threads.
//!
//! Constrained problems return a [`Score`] (objective and aggregated violation) and rank
//! candidates feasibility-first or by a penalty ([`Ranking`]).
//!
//! ```
//! use tether_optim::dfo::{minimise, Bounds, DfoSettings, Score};
//! let b = Bounds::new(vec![-5.0, -5.0], vec![5.0, 5.0])?;
//! let r = minimise(&b, &DfoSettings::default(), &|x: &[f64]| {
//!     Score::feasible((x[0] - 1.0).powi(2) + (x[1] + 2.0).powi(2))
//! }, &tether_optim::Silent)?;
//! assert!((r.best.x[0] - 1.0).abs() < 1e-4 && (r.best.x[1] + 2.0).abs() < 1e-4);
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

// The box, the settings and their validation.
mod settings;
// Scores of candidates and how they are ranked.
mod rank;
// One CMA-ES run: the strategy's state and its generation step.
mod cmaes;
// The driver: restarts, budget, cancellation, the best point.
mod run;

pub use rank::{Ranking, Score};
pub use run::{minimise, Evaluated, Minimum, StopReason};
pub use settings::{
    Bounds, DfoSettings, MAX_DFO_DIMENSION, MAX_DFO_EVALUATIONS, MAX_DFO_POPULATION,
};

#[cfg(test)]
mod tests;
