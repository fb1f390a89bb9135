//! Sobol sensitivity indices: first-order and total indices of each input by Saltelli's
//! design (Saltelli et al., Comput. Phys. Commun. 181, 2010) — matrices A and B of N rows
//! and, for each input i, A with column i from B — and the estimators
//! V_i = (1/N) Σ f(B)(f(A_B⁽ⁱ⁾) − f(A)) (Saltelli 2010) and
//! V_Ti = (1/2N) Σ (f(A) − f(A_B⁽ⁱ⁾))² (Jansen), over V the variance of f(A) and f(B) pooled:
//! N (d + 2) runs. Intervals by the bootstrap: resample the N rows of A, B and every A_B⁽ⁱ⁾
//! together and take the percentiles of the recomputed indices.
//!
//! The inputs are uniform numbers in (0, 1) (the caller maps them through its inverse CDFs);
//! row j of A and B comes from the stream keyed by (seed, j), so the design does not depend
//! on the thread count. A failure indicator is a Bernoulli output: its indices split the
//! variance p(1 − p) of pass/fail, and need many failures among the N(d + 2) runs to mean
//! anything.

use super::streams::{stream, Purpose};
use crate::error::{OptimError, Result};
use crate::stats::Interval;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most rows N of a Saltelli design.
pub const MAX_SENSITIVITY_SAMPLES: u64 = 1_000_000;

/// Most bootstrap resamples.
pub const MAX_BOOTSTRAP: u32 = 10_000;

/// The settings of a Sobol-index estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensitivitySettings {
    /// Rows N of A and B (N (d + 2) runs). Default 1000.
    pub samples: u64,
    /// Bootstrap resamples. Default 500.
    pub bootstrap: u32,
    /// Two-sided confidence of the intervals, in (0, 1). Default 0.95.
    pub confidence: f64,
}

impl Default for SensitivitySettings {
    fn default() -> Self {
        Self {
            samples: 1000,
            bootstrap: 500,
            confidence: 0.95,
        }
    }
}

impl SensitivitySettings {
    /// Checks the ranges; errors name the field.
    pub fn validate(&self) -> Result<()> {
        if self.samples < 10 || self.samples > MAX_SENSITIVITY_SAMPLES {
            return Err(OptimError::invalid(
                "samples",
                self.samples,
                format!("must be in [10, {MAX_SENSITIVITY_SAMPLES}]"),
            ));
        }
        if self.bootstrap < 10 || self.bootstrap > MAX_BOOTSTRAP {
            return Err(OptimError::invalid(
                "bootstrap",
                self.bootstrap,
                format!("must be in [10, {MAX_BOOTSTRAP}]"),
            ));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(OptimError::invalid(
                "confidence",
                self.confidence,
                "must be in (0, 1)",
            ));
        }
        Ok(())
    }
}

/// One index with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Index {
    /// The estimate.
    pub value: f64,
    /// The bootstrap percentile interval.
    pub interval: Interval,
}

/// The indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SobolIndices {
    /// First-order indices S_i, one per input.
    pub first: Vec<Index>,
    /// Total indices S_Ti, one per input.
    pub total: Vec<Index>,
    /// The output's variance V.
    pub variance: f64,
}

/// The outputs of one row of the design: f(A_j), f(B_j) and f(A_B⁽ⁱ⁾_j) for each input i.
struct Row {
    a: Vec<f64>,
    b: Vec<f64>,
    ab: Vec<Vec<f64>>,
}

/// The indices of output `o` from the rows `pick` (indices into `rows`, repeats allowed).
fn indices(rows: &[Row], pick: &[usize], o: usize, dims: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let n = pick.len() as f64;
    let (mut s, mut s2) = (0.0, 0.0);
    for &j in pick {
        for y in [rows[j].a[o], rows[j].b[o]] {
            s += y;
            s2 += y * y;
        }
    }
    let mean = s / (2.0 * n);
    let var = s2 / (2.0 * n) - mean * mean;
    let mut first = vec![0.0; dims];
    let mut total = vec![0.0; dims];
    for i in 0..dims {
        let (mut v, mut vt) = (0.0, 0.0);
        for &j in pick {
            let r = &rows[j];
            v += r.b[o] * (r.ab[i][o] - r.a[o]);
            vt += (r.a[o] - r.ab[i][o]).powi(2);
        }
        first[i] = v / n / var;
        total[i] = vt / (2.0 * n) / var;
    }
    (first, total, var)
}

/// The nearest-rank percentile of sorted values.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let k = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

/// Sobol indices of every output of `f` (`outputs` numbers from a point of `dims` uniforms)
/// under `seed`. Outputs that do not vary get indices of 0 with a zero variance.
///
/// Errors: invalid settings; `dims` of 0.
pub fn sobol_indices<F>(
    dims: usize,
    outputs: usize,
    f: &F,
    s: &SensitivitySettings,
    seed: u64,
) -> Result<Vec<SobolIndices>>
where
    F: Fn(&[f64]) -> Vec<f64> + Sync,
{
    s.validate()?;
    if dims == 0 {
        return Err(OptimError::invalid("parameters", "{}", "must not be empty"));
    }
    let rows: Vec<Row> = (0..s.samples)
        .into_par_iter()
        .map(|j| {
            let mut rng = stream(seed, Purpose::Saltelli, 0, j);
            let ab: Vec<f64> = (0..2 * dims).map(|_| rng.uniform()).collect();
            let (a, b) = ab.split_at(dims);
            let cross = (0..dims)
                .map(|i| {
                    let mut x = a.to_vec();
                    x[i] = b[i];
                    f(&x)
                })
                .collect();
            Row {
                a: f(a),
                b: f(b),
                ab: cross,
            }
        })
        .collect();
    let n = rows.len();
    let all: Vec<usize> = (0..n).collect();
    let resamples: Vec<Vec<usize>> = (0..u64::from(s.bootstrap))
        .map(|r| {
            let mut rng = stream(seed, Purpose::Bootstrap, r, 0);
            (0..n)
                .map(|_| ((rng.uniform() * n as f64) as usize).min(n - 1))
                .collect()
        })
        .collect();
    let alpha = 0.5 * (1.0 - s.confidence);
    Ok((0..outputs)
        .map(|o| {
            let (first, total, var) = indices(&rows, &all, o, dims);
            if var.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                let zero = Index {
                    value: 0.0,
                    interval: Interval {
                        lower: 0.0,
                        upper: 0.0,
                    },
                };
                return SobolIndices {
                    first: vec![zero; dims],
                    total: vec![zero; dims],
                    variance: 0.0,
                };
            }
            let boot: Vec<(Vec<f64>, Vec<f64>, f64)> = resamples
                .par_iter()
                .map(|pick| indices(&rows, pick, o, dims))
                .collect();
            let interval = |k: usize, total: bool| {
                let mut v: Vec<f64> = boot
                    .iter()
                    .map(|b| if total { b.1[k] } else { b.0[k] })
                    .filter(|x| x.is_finite())
                    .collect();
                v.sort_by(f64::total_cmp);
                if v.is_empty() {
                    return Interval {
                        lower: 0.0,
                        upper: 0.0,
                    };
                }
                Interval {
                    lower: percentile(&v, alpha),
                    upper: percentile(&v, 1.0 - alpha),
                }
            };
            SobolIndices {
                first: (0..dims)
                    .map(|k| Index {
                        value: first[k],
                        interval: interval(k, false),
                    })
                    .collect(),
                total: (0..dims)
                    .map(|k| Index {
                        value: total[k],
                        interval: interval(k, true),
                    })
                    .collect(),
                variance: var,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn additive_function_has_its_closed_form_indices() {
        // f = u1 + 2 u2: V = 1/12 + 4/12, S = S_T = (0.2, 0.8).
        let f = |u: &[f64]| vec![u[0] + 2.0 * u[1]];
        let s = SensitivitySettings {
            samples: 5000,
            bootstrap: 200,
            ..SensitivitySettings::default()
        };
        let r = sobol_indices(2, 1, &f, &s, 1).expect("valid");
        for (k, want) in [0.2, 0.8].into_iter().enumerate() {
            assert!(r[0].first[k].interval.contains(want), "{:?}", r[0].first[k]);
            assert!(r[0].total[k].interval.contains(want), "{:?}", r[0].total[k]);
        }
        // The Jansen estimator of an additive input's total index is exact up to sampling.
        assert!((r[0].variance - 5.0 / 12.0).abs() < 0.03);
    }
}
