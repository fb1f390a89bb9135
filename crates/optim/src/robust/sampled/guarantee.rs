//! What a scenario design's count guarantees a priori, and whether it applies.

use super::settings::Uncertainty;
use crate::stats::{campi_garatti_bound, scenario_sample_size};
use crate::Result;
use serde::{Deserialize, Serialize};

/// The a-priori guarantee of a scenario design, and whether it applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Guarantee {
    /// N: scenarios drawn (stream indices 0..N).
    pub scenarios: u64,
    /// d: decision variables the count was sized for.
    pub decision_variables: u64,
    /// ε.
    pub violation_probability: f64,
    /// β, the residual risk.
    pub residual_risk: f64,
    /// Σ_{i<d} C(N, i) εⁱ (1 − ε)^(N−i) ≤ β: the probability, over the draw of the N
    /// scenarios, that a convex scenario design violates with probability above ε.
    pub a_priori_bound: f64,
    /// The sufficient N ≥ (2/ε)(ln(1/β) + d), for comparison.
    pub sufficient_scenarios: u64,
    /// Whether "P(violation) ≤ ε with confidence 1 − β" is established for this result.
    pub applies: bool,
    /// Why it does or does not apply, in words.
    pub basis: String,
}

impl Guarantee {
    pub(super) fn new(
        u: &Uncertainty,
        n: u64,
        d: u64,
        applies: bool,
        basis: String,
    ) -> Result<Self> {
        Ok(Self {
            scenarios: n,
            decision_variables: d,
            violation_probability: u.violation_probability,
            residual_risk: u.confidence,
            a_priori_bound: campi_garatti_bound(n, u.violation_probability, d)?,
            sufficient_scenarios: scenario_sample_size(u.violation_probability, u.confidence, d)?,
            applies,
            basis,
        })
    }
}
