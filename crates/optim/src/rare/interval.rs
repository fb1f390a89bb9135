//! Intervals of the rare-event estimators: Student's t over R independent replicates (the
//! randomised quasi-Monte Carlo plans), and the log-normal interval of an estimate with a
//! coefficient of variation (subset simulation, whose estimate is a product of level
//! probabilities).

use crate::stats::{beta_quantile, Interval};
use serde::{Deserialize, Serialize};

/// An estimate from R independent randomisations (scrambles of a Sobol set, Latin hypercube
/// designs): their mean, its standard error (their standard deviation over √R), and the
/// two-sided Student-t interval with R − 1 degrees of freedom at the given confidence. The
/// interval is about the randomisation: it says how far the mean would move under fresh
/// scrambles, and it is only as honest as R is large (R ≥ 10 is a sound default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ReplicateEstimate {
    /// The mean of the replicates' estimates.
    pub mean: f64,
    /// Its standard error.
    pub std_error: f64,
    /// The t interval, clipped to [0, 1] for a probability by the caller if it wants.
    pub interval: Interval,
    /// R.
    pub replicates: u64,
}

/// Student's t quantile t_{ν}(1 − α/2) through the Beta quantile: with x the α-quantile of
/// Beta(ν/2, ½), t = √(ν (1 − x) / x).
pub fn student_t_two_sided(alpha: f64, nu: f64) -> f64 {
    let x = beta_quantile(alpha, 0.5 * nu, 0.5);
    (nu * (1.0 - x) / x).sqrt()
}

/// The replicate estimate of `estimates` (at least two) at `confidence` in (0, 1); `None`
/// for fewer than two.
pub fn replicate_estimate(estimates: &[f64], confidence: f64) -> Option<ReplicateEstimate> {
    let r = estimates.len();
    if r < 2 {
        return None;
    }
    let n = r as f64;
    let mean = estimates.iter().sum::<f64>() / n;
    let var = estimates.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let se = (var / n).sqrt();
    let t = student_t_two_sided(1.0 - confidence, n - 1.0);
    Some(ReplicateEstimate {
        mean,
        std_error: se,
        interval: Interval {
            lower: mean - t * se,
            upper: mean + t * se,
        },
        replicates: r as u64,
    })
}

/// The log-normal interval P̂ · exp(∓ z δ) of an estimate `p` with coefficient of variation
/// `cov` (z the two-sided normal quantile at `confidence`): the natural interval of a product
/// of level probabilities, never below 0.
pub fn lognormal_interval(p: f64, cov: f64, confidence: f64) -> Interval {
    let z = crate::distribution::normal_quantile(0.5 + 0.5 * confidence);
    let s = (1.0 + cov * cov).ln().sqrt();
    Interval {
        lower: p * (-z * s).exp(),
        upper: p * (z * s).exp(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // t_{0.975} with 1, 9 and 1000 degrees of freedom: 12.706, 2.262, 1.962.
        assert!((student_t_two_sided(0.05, 1.0) - 12.706_2).abs() < 1e-3);
        assert!((student_t_two_sided(0.05, 9.0) - 2.262_16).abs() < 1e-4);
        assert!((student_t_two_sided(0.05, 1000.0) - 1.962_34).abs() < 1e-4);
    }

    #[test]
    fn replicate_interval_is_mean_plus_minus_t_se() {
        let e = replicate_estimate(&[1.0, 2.0, 3.0, 4.0], 0.95).expect("four replicates");
        // mean 2.5, sd √(5/3), se √(5/12), t_3 = 3.182.
        assert!((e.mean - 2.5).abs() < 1e-15);
        assert!((e.std_error - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert!((e.interval.upper - 2.5 - 3.182_446 * (5.0f64 / 12.0).sqrt()).abs() < 1e-5);
        assert!(replicate_estimate(&[1.0], 0.95).is_none());
    }
}
