//! The search box and the settings of a derivative-free minimisation, validated with the path
//! of the offending field.

use super::rank::Ranking;
use crate::error::{OptimError, Result};
use crate::validate::{count_in, positive};
use serde::{Deserialize, Serialize};
use tether_sim::FieldPath;

/// Most decision variables a search may have (CMA-ES's covariance is n × n and its sample size
/// grows with ln n; the feedback designs have two or three).
pub const MAX_DFO_DIMENSION: usize = 32;

/// Largest population a generation may have (restarts double it up to this).
pub const MAX_DFO_POPULATION: usize = 1024;

/// Most objective evaluations a search may spend over all its restarts.
pub const MAX_DFO_EVALUATIONS: usize = 1_000_000;

/// A box `lo ≤ x ≤ hi`, each side finite with `lo < hi`.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Bounds {
    /// The box, checked: equal non-zero lengths (at most [`MAX_DFO_DIMENSION`]), finite sides,
    /// `lo[i] < hi[i]` (errors name `lo[i]`/`hi[i]`).
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self> {
        if lo.len() != hi.len() {
            return Err(OptimError::invalid(
                "hi",
                format!("{} values", hi.len()),
                format!("must have as many values as lo ({})", lo.len()),
            ));
        }
        count_in("lo", lo.len(), 1, MAX_DFO_DIMENSION)?;
        for (i, (&a, &b)) in lo.iter().zip(&hi).enumerate() {
            for (key, v) in [("lo", a), ("hi", b)] {
                if !v.is_finite() {
                    return Err(OptimError::invalid(
                        FieldPath::root().key(key).index(i),
                        v,
                        "must be finite",
                    ));
                }
            }
            if a >= b {
                return Err(OptimError::invalid(
                    FieldPath::root().key("hi").index(i),
                    b,
                    format!("must be > lo[{i}] ({a})"),
                ));
            }
        }
        Ok(Self { lo, hi })
    }

    /// The number of variables.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// The lower corner.
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }

    /// The upper corner.
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }

    /// The point of unit-cube coordinates `y` (clamped to [0, 1] first: the repair onto the
    /// box).
    pub(super) fn point_of(&self, y: &[f64]) -> Vec<f64> {
        y.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(&u, (&a, &b))| a + u.clamp(0.0, 1.0) * (b - a))
            .collect()
    }

    /// The unit-cube coordinates of `x` (clamped onto the box).
    pub(super) fn unit_of(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(&v, (&a, &b))| ((v - a) / (b - a)).clamp(0.0, 1.0))
            .collect()
    }
}

/// Settings of [`super::minimise`]. Every field has a default; unknown keys are rejected.
/// JSON: `{"seed": 1, "population": null, "initial_step": 0.3, "max_generations": 200,
/// "max_evaluations": 20000, "restarts": 1, "tolerance": 1e-8, "ranking": "feasibility_first"}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DfoSettings {
    /// Seed of the sampling (default 1): restart r draws from stream r of this seed.
    pub seed: u64,
    /// Candidates per generation λ of the first run; default `null`: 4 + ⌊3 ln n⌋.
    pub population: Option<usize>,
    /// Initial step σ₀ as a fraction of each side of the box (default 0.3).
    pub initial_step: f64,
    /// Most generations per run (default 200).
    pub max_generations: usize,
    /// Most evaluations over all runs (default 20,000).
    pub max_evaluations: usize,
    /// Runs after the first, each from the best point so far with twice the population
    /// (default 1).
    pub restarts: usize,
    /// A run stops when the step in unit-cube coordinates and the spread of a generation's
    /// objective values are both below this (default 1e-8).
    pub tolerance: f64,
    /// How candidates are ranked (default `feasibility_first`).
    pub ranking: Ranking,
    /// Starting point (default `null`: the centre of the box).
    pub start: Option<Vec<f64>>,
}

impl Default for DfoSettings {
    fn default() -> Self {
        Self {
            seed: 1,
            population: None,
            initial_step: 0.3,
            max_generations: 200,
            max_evaluations: 20_000,
            restarts: 1,
            tolerance: 1e-8,
            ranking: Ranking::default(),
            start: None,
        }
    }
}

impl DfoSettings {
    /// Checks every field for a search over `bounds` (errors name the field).
    pub fn validate(&self, bounds: &Bounds) -> Result<()> {
        if let Some(p) = self.population {
            count_in("population", p, 2, MAX_DFO_POPULATION)?;
        }
        if !(self.initial_step > 0.0 && self.initial_step <= 1.0) {
            return Err(OptimError::invalid(
                "initial_step",
                self.initial_step,
                "must be in (0, 1] (a fraction of each side of the box)",
            ));
        }
        count_in("max_generations", self.max_generations, 1, 100_000)?;
        count_in(
            "max_evaluations",
            self.max_evaluations,
            1,
            MAX_DFO_EVALUATIONS,
        )?;
        count_in("restarts", self.restarts, 0, 16)?;
        positive("tolerance", self.tolerance, "")?;
        if let Ranking::Penalty { weight } = self.ranking {
            positive("ranking.penalty.weight", weight, "")?;
        }
        if let Some(s) = &self.start {
            if s.len() != bounds.dim() {
                return Err(OptimError::invalid(
                    "start",
                    format!("{} values", s.len()),
                    format!("must have one value per variable ({})", bounds.dim()),
                ));
            }
            for (i, &v) in s.iter().enumerate() {
                if !(v >= bounds.lo[i] && v <= bounds.hi[i]) {
                    return Err(OptimError::invalid(
                        FieldPath::root().key("start").index(i),
                        v,
                        format!("must be in [{}, {}]", bounds.lo[i], bounds.hi[i]),
                    ));
                }
            }
        }
        Ok(())
    }

    /// λ of the first run for `n` variables.
    pub(super) fn first_population(&self, n: usize) -> usize {
        self.population
            .unwrap_or_else(|| 4 + (3.0 * (n as f64).ln()).floor() as usize)
    }
}
