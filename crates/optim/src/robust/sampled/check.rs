//! The a-posteriori check: a law at its thrust on M fresh samples, with the Clopper–Pearson
//! bound on its violation probability.

use super::settings::Uncertainty;
use crate::stats::{clopper_pearson, clopper_pearson_upper, Interval};
use crate::{
    evaluate, first_violation, ElasticProblem, ElasticSettings, Observer, OptimError, Result,
    Silent,
};
use serde::{Deserialize, Serialize};
use tether_sim::{InitialState, LawSpec, SystemParams};

/// Check samples simulated between two checks of [`Observer::cancelled`].
const CHECK_CHUNK: usize = 256;

/// Failed check samples listed in a result.
pub const LISTED_FAILURES: usize = 10;

/// A check sample that violated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FailedSample {
    /// Stream index (a scenario `s{index}`).
    pub index: u64,
    /// The drawn values, in the order of the parameters.
    pub values: Vec<f64>,
    /// What failed first: `form: message (requirement)`, or the peak above the design's.
    pub failure: String,
}

/// The a-posteriori check on fresh samples: valid whatever the design method, since the
/// samples are independent of the design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PosterioriCheck {
    /// M.
    pub samples: u64,
    /// Their first stream index (N): they are indices N..N+M.
    pub first_index: u64,
    /// Samples failing a requirement under some tension form.
    pub requirement_failures: u64,
    /// Samples whose peak tension exceeds the design's peak over the drawn scenarios (the
    /// epigraph constraint of a peak design); `null` for a thrust threshold.
    pub peak_exceedances: Option<u64>,
    /// Samples violating either: k.
    pub violations: u64,
    /// k / M.
    pub rate: f64,
    /// Level of `upper_bound`.
    pub confidence: f64,
    /// One-sided Clopper–Pearson upper bound on P(violation) at `confidence`.
    pub upper_bound: f64,
    /// Two-sided 95 % Clopper–Pearson interval.
    pub ci95: Interval,
    /// Largest peak tension over the check runs (N).
    pub peak_tension_n: f64,
    /// The first violating samples (at most [`LISTED_FAILURES`]).
    pub failed: Vec<FailedSample>,
}

/// Runs `law` at `thrust` on the check samples and counts the violations (`peak_cap`: the
/// design's peak, for the epigraph part).
#[allow(clippy::too_many_arguments)]
pub(super) fn check(
    system: &SystemParams,
    initial: &InitialState,
    law: &LawSpec,
    thrust: f64,
    s: &ElasticSettings,
    u: &Uncertainty,
    n: u64,
    peak_cap: Option<f64>,
    observer: &dyn Observer,
) -> Result<PosterioriCheck> {
    let m = u.check_samples;
    let all = u.scenarios(initial, n..n + m);
    let sys = system.with_thrust(thrust);
    let (mut req_fail, mut exceed, mut viol) = (0u64, 0u64, 0u64);
    let mut peak = f64::NEG_INFINITY;
    let mut failed = Vec::new();
    observer.message(&format!(
        "robust: a-posteriori check on {m} fresh samples at F = {thrust:.4} N"
    ));
    for (c, chunk) in all.chunks(CHECK_CHUNK).enumerate() {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        let mut sc = s.clone();
        sc.scenarios = Some(chunk.to_vec());
        let outs = evaluate(
            &ElasticProblem {
                system: sys,
                settings: sc,
            },
            law,
            &Silent,
        )?;
        let forms = s.tension.list().len().max(1);
        for (k, runs) in outs.chunks(forms).enumerate() {
            let index = n + (c * CHECK_CHUNK + k) as u64;
            let p = runs
                .iter()
                .map(|o| o.peak_tension_n)
                .fold(f64::NEG_INFINITY, f64::max);
            peak = peak.max(p);
            let bad_req = runs.iter().any(|o| !o.ok);
            let bad_peak = peak_cap.is_some_and(|cap| p > cap);
            req_fail += u64::from(bad_req);
            exceed += u64::from(bad_peak);
            if bad_req || bad_peak {
                viol += 1;
                if failed.len() < LISTED_FAILURES {
                    let failure = match first_violation(runs) {
                        Some((o, v)) => format!(
                            "{}: {} ({})",
                            o.tension.name(),
                            v.message,
                            v.requirement.name()
                        ),
                        None => format!(
                            "peak tension {p:.3} N above the design's {:.3} N",
                            peak_cap.unwrap_or(f64::NAN)
                        ),
                    };
                    failed.push(FailedSample {
                        index,
                        values: u.values(index),
                        failure,
                    });
                }
            }
        }
    }
    Ok(PosterioriCheck {
        samples: m,
        first_index: n,
        requirement_failures: req_fail,
        peak_exceedances: peak_cap.map(|_| exceed),
        violations: viol,
        rate: viol as f64 / m as f64,
        confidence: u.check_confidence,
        upper_bound: clopper_pearson_upper(viol, m, u.check_confidence)?,
        ci95: clopper_pearson(viol, m, 0.95)?,
        peak_tension_n: peak,
        failed,
    })
}
