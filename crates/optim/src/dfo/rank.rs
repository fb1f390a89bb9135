//! What an evaluation returns ([`Score`]) and how a generation is ordered ([`Ranking`]).

use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// The value of one candidate: the objective and the aggregated constraint violation (≥ 0;
/// 0 means feasible). A non-finite objective or violation ranks last.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Score {
    /// The objective to minimise.
    pub objective: f64,
    /// Σ of the constraint violations, each in its own scale (0 when feasible).
    pub violation: f64,
}

impl Score {
    /// A feasible point of objective `f`.
    pub fn feasible(f: f64) -> Self {
        Self {
            objective: f,
            violation: 0.0,
        }
    }

    /// Whether the point violates nothing.
    pub fn is_feasible(&self) -> bool {
        self.violation == 0.0
    }

    fn usable(&self) -> bool {
        self.objective.is_finite() && self.violation.is_finite() && self.violation >= 0.0
    }
}

/// How candidates are ordered. JSON: `"feasibility_first"` or `{"penalty": {"weight": 100}}`.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Ranking {
    /// Deb's rule: a feasible point beats an infeasible one; feasible points by objective,
    /// infeasible ones by violation (so no weight has to be tuned).
    #[default]
    FeasibilityFirst,
    /// By objective + weight × violation.
    Penalty {
        /// The weight of the violation (> 0).
        weight: f64,
    },
}

impl Ranking {
    /// The total order of two scores (`Less`: `a` is better); unusable scores rank last, ties
    /// keep their generation order (the sort is stable).
    pub fn compare(self, a: &Score, b: &Score) -> Ordering {
        match (a.usable(), b.usable()) {
            (false, false) => return Ordering::Equal,
            (false, true) => return Ordering::Greater,
            (true, false) => return Ordering::Less,
            (true, true) => {}
        }
        match self {
            Self::FeasibilityFirst => match (a.is_feasible(), b.is_feasible()) {
                (true, true) => a.objective.total_cmp(&b.objective),
                (true, false) => Ordering::Less,
                (false, true) => Ordering::Greater,
                (false, false) => a
                    .violation
                    .total_cmp(&b.violation)
                    .then(a.objective.total_cmp(&b.objective)),
            },
            Self::Penalty { weight } => {
                let f = |s: &Score| s.objective + weight * s.violation;
                f(a).total_cmp(&f(b))
            }
        }
    }

    /// The scalar a run's stagnation test looks at.
    pub(super) fn level(self, s: &Score) -> f64 {
        match self {
            Self::FeasibilityFirst if !s.is_feasible() => s.violation,
            Self::FeasibilityFirst => s.objective,
            Self::Penalty { weight } => s.objective + weight * s.violation,
        }
    }
}
