//! Statistics of Monte Carlo results: the exact (Clopper–Pearson) binomial interval through the
//! Beta quantile, nearest-rank quantiles, and the sample sizes of the scenario approach
//! (Campi & Garatti). See `docs/dispersion.md`, "What the statistics mean".

use crate::error::{OptimError, Result};
use serde::{Deserialize, Serialize};

/// A two-sided interval [lower, upper] for a probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Interval {
    /// Lower end.
    pub lower: f64,
    /// Upper end.
    pub upper: f64,
}

impl Interval {
    /// Whether `p` lies in [lower, upper].
    pub fn contains(&self, p: f64) -> bool {
        self.lower <= p && p <= self.upper
    }
}

/// ln Γ(x) for x > 0: the Lanczos approximation (g = 7, 9 terms), relative error about 1e-15,
/// with the reflection formula below ½.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The continued fraction of the incomplete beta function (modified Lentz), converging for
/// x < (a + 1)/(a + b + 2).
fn beta_cf(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=1_000_000u32 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// The regularised incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1], by its
/// continued fraction (on the side where it converges fast). Its accuracy is set by ln Γ of
/// a + b: about 1e-15 relative for a + b ≈ 10³, 1e-9 for 10⁷.
pub fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (-x).ln_1p();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(x, a, b) / a
    } else {
        1.0 - front * beta_cf(1.0 - x, b, a) / b
    }
}

/// The Beta(a, b) quantile: the x in [0, 1] with I_x(a, b) = q, by bisection to a relative
/// width of 1e-13 (I_x is increasing in x).
pub fn beta_quantile(q: f64, a: f64, b: f64) -> f64 {
    if q <= 0.0 {
        return 0.0;
    }
    if q >= 1.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if regularized_beta(mid, a, b) < q {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

fn check_counts(k: u64, n: u64, confidence: f64) -> Result<()> {
    if n == 0 {
        return Err(OptimError::invalid("n", n, "must be > 0"));
    }
    if k > n {
        return Err(OptimError::invalid("k", k, format!("must be <= n ({n})")));
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(OptimError::invalid(
            "confidence",
            confidence,
            "must be in (0, 1)",
        ));
    }
    Ok(())
}

/// The exact two-sided Clopper–Pearson interval at level `confidence` (0.95 for 95 %) for `k`
/// events in `n` independent trials: lower = B(α/2; k, n − k + 1) (0 when k = 0),
/// upper = B(1 − α/2; k + 1, n − k) (1 when k = n), α = 1 − confidence, B the Beta quantile.
/// It covers the true probability with at least that confidence, whatever it is. The ends
/// with a closed form (k = 0: upper 1 − (α/2)^(1/n); k = n: lower (α/2)^(1/n)) use it.
///
/// ```
/// let ci = tether_optim::stats::clopper_pearson(0, 1000, 0.95)?;
/// assert_eq!(ci.lower, 0.0);
/// assert!((ci.upper - 0.003682).abs() < 5e-7);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> Result<Interval> {
    check_counts(k, n, confidence)?;
    let half = 0.5 * (1.0 - confidence);
    let (kf, nf) = (k as f64, n as f64);
    let lower = match k {
        0 => 0.0,
        _ if k == n => half.powf(1.0 / nf),
        _ => beta_quantile(half, kf, nf - kf + 1.0),
    };
    let upper = match k {
        _ if k == n => 1.0,
        0 => 1.0 - half.powf(1.0 / nf),
        _ => beta_quantile(1.0 - half, kf + 1.0, nf - kf),
    };
    Ok(Interval { lower, upper })
}

/// The exact one-sided Clopper–Pearson upper bound at level `confidence`: the p with
/// P(X ≤ k | n, p) = 1 − confidence, i.e. B(confidence; k + 1, n − k) (1 when k = n). For
/// k = 0 it is 1 − (1 − confidence)^(1/n) (0.002991 for n = 1000 at 95 %).
pub fn clopper_pearson_upper(k: u64, n: u64, confidence: f64) -> Result<f64> {
    check_counts(k, n, confidence)?;
    let (kf, nf) = (k as f64, n as f64);
    Ok(match k {
        _ if k == n => 1.0,
        0 => 1.0 - (1.0 - confidence).powf(1.0 / nf),
        _ => beta_quantile(confidence, kf + 1.0, nf - kf),
    })
}

/// The nearest-rank quantile of sorted data: the value of rank ⌈q·n⌉ (1-based, at least 1), so
/// every reported quantile is an observed value. `None` for empty data. `q` = 1 gives the max.
pub fn nearest_rank(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    sorted.get(rank - 1).copied()
}

fn check_eps_beta(eps: f64, beta: Option<f64>) -> Result<()> {
    if !(eps > 0.0 && eps < 1.0) {
        return Err(OptimError::invalid("epsilon", eps, "must be in (0, 1)"));
    }
    if let Some(beta) = beta {
        if !(beta > 0.0 && beta < 1.0) {
            return Err(OptimError::invalid("beta", beta, "must be in (0, 1)"));
        }
    }
    Ok(())
}

/// The exact Campi–Garatti bound (SIAM J. Optim. 19(3), 2008) on the probability that the
/// solution of a convex scenario program with `d` decision variables and `n` scenarios has a
/// violation probability above `eps`: Σ_{i<d} C(n, i) εⁱ (1 − ε)^(n−i), summed in logarithms
/// (for d = 1 it is (1 − ε)ⁿ). Equal to 1 when n < d.
pub fn campi_garatti_bound(n: u64, eps: f64, d: u64) -> Result<f64> {
    check_eps_beta(eps, None)?;
    if d == 0 {
        return Err(OptimError::invalid("d", d, "must be >= 1"));
    }
    if n < d {
        return Ok(1.0);
    }
    let nf = n as f64;
    let (le, l1e) = (eps.ln(), (-eps).ln_1p());
    let ln_n1 = ln_gamma(nf + 1.0);
    let sum: f64 = (0..d)
        .map(|i| {
            let i = i as f64;
            (ln_n1 - ln_gamma(i + 1.0) - ln_gamma(nf - i + 1.0) + i * le + (nf - i) * l1e).exp()
        })
        .sum();
    Ok(sum.min(1.0))
}

/// The sufficient scenario sample size N = ⌈(2/ε)(ln(1/β) + d)⌉ of Campi & Garatti: with that
/// many scenarios the bound [`campi_garatti_bound`] is at most β.
pub fn scenario_sample_size(eps: f64, beta: f64, d: u64) -> Result<u64> {
    check_eps_beta(eps, Some(beta))?;
    Ok(((2.0 / eps) * ((1.0 / beta).ln() + d as f64)).ceil() as u64)
}

/// The smallest N whose exact Campi–Garatti bound is at most β (the bound decreases in N);
/// for d = 1 this is ⌈ln β / ln(1 − ε)⌉ (ε = 0.01, β = 1e-6: 1375).
///
/// ```
/// assert_eq!(tether_optim::stats::scenario_min_samples(0.01, 1e-6, 1)?, 1375);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
pub fn scenario_min_samples(eps: f64, beta: f64, d: u64) -> Result<u64> {
    let mut hi = scenario_sample_size(eps, beta, d)?.max(d);
    while campi_garatti_bound(hi, eps, d)? > beta {
        hi = hi.saturating_mul(2);
        if hi == u64::MAX {
            return Err(OptimError::invalid("beta", beta, "needs too many samples"));
        }
    }
    let mut lo = d.saturating_sub(1); // bound(lo) > beta or lo < d (bound 1)
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if campi_garatti_bound(mid, eps, d)? <= beta {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}
