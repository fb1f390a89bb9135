//! The result of an optimisation: status, the law (a `tether_sim::LawSpec`, so it feeds back
//! into simulate/verify), the thrust, the exact tension extrema, the work, the physical bound
//! and the certificate.

use crate::certificate::Certificate;
use serde::{Deserialize, Serialize};
use tether_sim::LawSpec;

/// How the optimisation ended.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Solved, the exchange converged and the certificate passed.
    Optimal,
    /// No law of the family meets the constraints (the message says why and what to change).
    Infeasible,
    /// The LP solver or the exchange/certificate loop did not converge; any law returned is
    /// the last iterate and is *not* certified.
    NotConverged,
}

/// The answer to one problem. For `infeasible` the law and all numeric fields except
/// `least_thrust_n` (when known) are `null`; for `not_converged` they hold the last iterate
/// when there is one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Solution {
    /// How it ended.
    pub status: Status,
    /// Why (always set unless `optimal`; for `optimal` it may carry a note).
    pub message: Option<String>,
    /// The optimal law.
    pub law: Option<LawSpec>,
    /// Thrust F (N).
    pub thrust_n: Option<f64>,
    /// Exact max_t T (N), from the roots of dT/dx.
    pub peak_tension_n: Option<f64>,
    /// Its time (s).
    pub peak_tension_time_s: Option<f64>,
    /// Exact min_t T (N).
    pub min_tension_n: Option<f64>,
    /// Its time (s).
    pub min_tension_time_s: Option<f64>,
    /// Work of the tension W = (m2/m) L0 F (J), eq. (23) as corrected in docs/model.md, erratum E6.
    pub work_j: Option<f64>,
    /// Least peak any law could have (the physical limit, `crate::bound`): over the allowed
    /// thrust range for `peak_tension`, at the solution's thrust for `work` and for fixed F.
    pub lower_bound_peak_tension_n: Option<f64>,
    /// 100·(peak − bound)/bound.
    pub gap_to_bound_percent: Option<f64>,
    /// The family's least feasible thrust (N), when it was computed (infeasible answers).
    pub least_thrust_n: Option<f64>,
    /// The certificate of the constraints.
    pub certificate: Option<Certificate>,
    /// Exchange rounds (over all LPs of this solve).
    pub iterations: usize,
    /// LPs solved.
    pub lp_solves: usize,
    /// Newton steps of the KKT polish (over all its attempts in this solve; see
    /// docs/optimisation.md). Absent in older JSON: 0.
    #[serde(default)]
    pub newton_steps: usize,
}

/// A certified optimal answer with plain fields: what [`Solution::optimal`] gives when the
/// status is `optimal` and the solve was certified.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimal {
    /// The optimal law (feeds back into `tether_sim` and [`crate::verify`]).
    pub law: LawSpec,
    /// Thrust F (N).
    pub thrust_n: f64,
    /// Exact max_t T (N).
    pub peak_tension_n: f64,
    /// Its time (s).
    pub peak_tension_time_s: f64,
    /// Exact min_t T (N).
    pub min_tension_n: f64,
    /// Its time (s).
    pub min_tension_time_s: f64,
    /// Work of the tension (J).
    pub work_j: f64,
    /// 100·(peak − bound)/bound against the physical limit (`NaN` if no bound applies).
    pub gap_to_bound_percent: f64,
    /// The certificate (it passed).
    pub certificate: Certificate,
}

impl Solution {
    /// The certified optimum with plain fields (copied), or `None` when this is not one
    /// (status not `optimal`, or no passing certificate, e.g. [`crate::solve_on_grid`]).
    ///
    /// ```
    /// let s = tether_optim::solve(&tether_optim::Problem::table1())?;
    /// let o = s.optimal().expect("Table 1 solves");
    /// assert!(o.peak_tension_n >= o.min_tension_n && o.certificate.certified);
    /// # Ok::<(), tether_optim::OptimError>(())
    /// ```
    pub fn optimal(&self) -> Option<Optimal> {
        let certified = self.certificate.as_ref().is_some_and(|c| c.certified);
        if self.status != Status::Optimal || !certified {
            return None;
        }
        match (
            self.law.clone(),
            self.thrust_n,
            self.peak_tension_n,
            self.peak_tension_time_s,
            self.min_tension_n,
            self.min_tension_time_s,
            self.work_j,
            self.certificate.clone(),
        ) {
            (Some(law), Some(f), Some(pk), Some(pt), Some(mn), Some(mt), Some(w), Some(c)) => {
                Some(Optimal {
                    law,
                    thrust_n: f,
                    peak_tension_n: pk,
                    peak_tension_time_s: pt,
                    min_tension_n: mn,
                    min_tension_time_s: mt,
                    work_j: w,
                    gap_to_bound_percent: self.gap_to_bound_percent.unwrap_or(f64::NAN),
                    certificate: c,
                })
            }
            _ => None,
        }
    }

    /// An answer with no law.
    pub(crate) fn empty(status: Status, message: String) -> Self {
        Self {
            status,
            message: Some(message),
            law: None,
            thrust_n: None,
            peak_tension_n: None,
            peak_tension_time_s: None,
            min_tension_n: None,
            min_tension_time_s: None,
            work_j: None,
            lower_bound_peak_tension_n: None,
            gap_to_bound_percent: None,
            least_thrust_n: None,
            certificate: None,
            iterations: 0,
            lp_solves: 0,
            newton_steps: 0,
        }
    }
}
