//! Probability distributions of uncertain parameters (uniform, normal with optional truncation,
//! lognormal, a list of values) drawn by inverse CDF, and the per-sample random streams that
//! make a Monte Carlo dispersion reproducible for any thread count and sharding
//! (see `docs/dispersion.md`, "Determinism").

use crate::error::{OptimError, Result};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tether_sim::FieldPath;

/// The distribution of one uncertain parameter. JSON, externally tagged:
/// `{"uniform": [a, b]}`, `{"normal": {"mean": 100, "std": 2, "min": 95, "max": 105}}` (`min`
/// and `max` optional: truncation), `{"lognormal": {"median": 6000, "sigma": 0.2}}`,
/// `{"values": [1500, 1720, 2000]}` (each value equally likely).
///
/// Every distribution is drawn by inverse CDF from one uniform number in (0, 1), so a draw is a
/// deterministic function of that number ([`Distribution::quantile`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on [a, b], a < b.
    Uniform([f64; 2]),
    /// Normal, optionally truncated to [min, max].
    Normal(Normal),
    /// Lognormal: ln X is normal with mean ln(median) and standard deviation sigma.
    Lognormal(Lognormal),
    /// A uniform choice from a non-empty list.
    Values(Vec<f64>),
}

/// A normal distribution, optionally truncated. `mean` and `std` have no default (they cannot
/// be guessed); `min` and `max` default to `null` (no truncation on that side).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    /// Mean μ (required).
    pub mean: f64,
    /// Standard deviation σ > 0 (required).
    pub std: f64,
    /// Lower truncation bound; default `null` (none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper truncation bound; default `null` (none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// A lognormal distribution. Both fields are required.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lognormal {
    /// Median e^μ > 0 (required).
    pub median: f64,
    /// Standard deviation σ >= 0 of ln X (required; 0 gives the median always).
    pub sigma: f64,
}

fn finite(path: &FieldPath, key: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(OptimError::invalid(
            path.clone().key(key),
            v,
            "must be finite",
        ))
    }
}

impl Distribution {
    /// The config name of the variant (`uniform`, `normal`, `lognormal`, `values`).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Uniform(_) => "uniform",
            Self::Normal(_) => "normal",
            Self::Lognormal(_) => "lognormal",
            Self::Values(_) => "values",
        }
    }

    /// Checks the distribution's own numbers; `path` is where it sits (for example
    /// `parameters.thrust_n`), and errors name the field inside it:
    /// `parameters.thrust_n.normal.std: must be > 0, got -1`.
    ///
    /// ```
    /// use tether_optim::distribution::{Distribution, Normal};
    /// let d = Distribution::Normal(Normal { mean: 100.0, std: -1.0, min: None, max: None });
    /// let e = d.validate(&"parameters.thrust_n".into()).unwrap_err();
    /// assert_eq!(e.to_string(), "parameters.thrust_n.normal.std: must be > 0, got -1");
    /// ```
    pub fn validate(&self, path: &FieldPath) -> Result<()> {
        let here = path.clone().key(self.kind());
        match self {
            Self::Uniform([a, b]) => {
                for (k, x) in [a, b].into_iter().enumerate() {
                    if !x.is_finite() {
                        return Err(OptimError::invalid(
                            here.clone().index(k),
                            x,
                            "must be finite",
                        ));
                    }
                }
                if a >= b {
                    return Err(OptimError::invalid(
                        here,
                        format!("[{}, {}]", tether_sim::number(*a), tether_sim::number(*b)),
                        "must be [a, b] with a < b",
                    ));
                }
            }
            Self::Normal(n) => {
                finite(&here, "mean", n.mean)?;
                finite(&here, "std", n.std)?;
                if n.std <= 0.0 {
                    return Err(OptimError::invalid(here.key("std"), n.std, "must be > 0"));
                }
                if let Some(lo) = n.min {
                    finite(&here, "min", lo)?;
                }
                if let Some(hi) = n.max {
                    finite(&here, "max", hi)?;
                }
                if let (Some(lo), Some(hi)) = (n.min, n.max) {
                    if lo >= hi {
                        return Err(OptimError::invalid(
                            here.key("min"),
                            lo,
                            format!("must be < max ({})", tether_sim::number(hi)),
                        ));
                    }
                }
                if n.truncated_mass() <= 0.0 {
                    return Err(OptimError::invalid(
                        here.key(if n.min.is_some() { "min" } else { "max" }),
                        format!(
                            "[{}, {}]",
                            tether_sim::number(n.lower()),
                            tether_sim::number(n.upper())
                        ),
                        "the truncation window must hold some probability \
                         (it lies too far in a tail of the normal)",
                    ));
                }
            }
            Self::Lognormal(l) => {
                finite(&here, "median", l.median)?;
                finite(&here, "sigma", l.sigma)?;
                if l.median <= 0.0 {
                    return Err(OptimError::invalid(
                        here.key("median"),
                        l.median,
                        "must be > 0",
                    ));
                }
                if l.sigma < 0.0 {
                    return Err(OptimError::invalid(
                        here.key("sigma"),
                        l.sigma,
                        "must be >= 0",
                    ));
                }
            }
            Self::Values(v) => {
                if v.is_empty() {
                    return Err(OptimError::invalid(here, "[]", "must not be empty"));
                }
                for (k, x) in v.iter().enumerate() {
                    if !x.is_finite() {
                        return Err(OptimError::invalid(
                            here.clone().index(k),
                            x,
                            "must be finite",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The closed support [inf, sup] of the distribution (either end may be infinite): every
    /// draw lies in it. For a lognormal the lower end is 0 (never reached).
    pub fn support(&self) -> (f64, f64) {
        match self {
            Self::Uniform([a, b]) => (*a, *b),
            Self::Normal(n) => (n.lower(), n.upper()),
            Self::Lognormal(l) if l.sigma == 0.0 => (l.median, l.median),
            Self::Lognormal(_) => (0.0, f64::INFINITY),
            Self::Values(v) => v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(*x), hi.max(*x))
                }),
        }
    }

    /// The least and largest value a sample can actually draw: the inverse CDF at the extreme
    /// uniform numbers a [`SampleStream`] gives ([`U_MIN`], [`U_MAX`]); the inverse CDF is
    /// monotone, so every draw lies between them. For `uniform` and `values` this is the
    /// support; for an untruncated normal about mean ± 8 σ; for a lognormal
    /// median · e^(±8 σ). Assumes a validated distribution.
    pub fn reachable(&self) -> (f64, f64) {
        match self {
            Self::Uniform(_) | Self::Values(_) => self.support(),
            Self::Normal(_) | Self::Lognormal(_) => (self.quantile(U_MIN), self.quantile(U_MAX)),
        }
    }

    /// The draw for the uniform number `u` in (0, 1): the inverse CDF at `u` (for `values`, the
    /// entry ⌊u·n⌋). Assumes a validated distribution.
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Self::Uniform([a, b]) => (a + u * (b - a)).clamp(*a, *b),
            Self::Normal(n) => {
                let lo = (n.lower() - n.mean) / n.std;
                let hi = (n.upper() - n.mean) / n.std;
                (n.mean + n.std * truncated_standard_normal(u, lo, hi)).clamp(n.lower(), n.upper())
            }
            Self::Lognormal(l) => (l.median.ln() + l.sigma * normal_quantile(u)).exp(),
            Self::Values(v) => {
                let k = ((u * v.len() as f64) as usize).min(v.len().saturating_sub(1));
                v.get(k).copied().unwrap_or(f64::NAN)
            }
        }
    }
}

impl Normal {
    /// The lower truncation bound, −∞ if none.
    pub fn lower(&self) -> f64 {
        self.min.unwrap_or(f64::NEG_INFINITY)
    }

    /// The upper truncation bound, +∞ if none.
    pub fn upper(&self) -> f64 {
        self.max.unwrap_or(f64::INFINITY)
    }

    /// The probability Φ(β) − Φ(α) that the untruncated normal falls in [min, max], computed
    /// in the tail nearer the window so that it does not cancel.
    fn truncated_mass(&self) -> f64 {
        let lo = (self.lower() - self.mean) / self.std;
        let hi = (self.upper() - self.mean) / self.std;
        if lo > 0.0 {
            normal_cdf(-lo) - normal_cdf(-hi)
        } else {
            normal_cdf(hi) - normal_cdf(lo)
        }
    }
}

/// Φ(z), the standard normal CDF, as erfc(−z/√2)/2 (accurate in the lower tail).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// Φ⁻¹(p) for p in (0, 1): Acklam's rational approximation (relative error 1.2e-9) refined by
/// one Halley step on [`normal_cdf`], which brings it to about machine precision. Returns ∓∞
/// at p = 0 and 1.
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    };
    // One Halley step: e = Φ(x) − p, u = e / φ(x).
    let e = if x > 0.0 {
        // Upper half: work with the upper tail 1 − Φ(x) = Φ(−x) to keep digits.
        (1.0 - p) - normal_cdf(-x)
    } else {
        normal_cdf(x) - p
    };
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    let refined = x - u / (1.0 + 0.5 * x * u);
    if refined.is_finite() {
        refined
    } else {
        x
    }
}

/// The standard normal truncated to [lo, hi] at the uniform number `u`, by inverse CDF:
/// Φ⁻¹(Φ(lo) + u (Φ(hi) − Φ(lo))). A window in the upper half is mirrored into the lower tail
/// first, where Φ keeps its digits.
fn truncated_standard_normal(u: f64, lo: f64, hi: f64) -> f64 {
    if lo > 0.0 {
        return -truncated_standard_normal(1.0 - u, -hi, -lo);
    }
    let (plo, phi) = (normal_cdf(lo), normal_cdf(hi));
    normal_quantile(plo + u * (phi - plo)).clamp(lo, hi)
}

/// The least uniform number a [`SampleStream`] gives, ½ · 2⁻⁵³.
pub const U_MIN: f64 = 0.5 / (1u64 << 53) as f64;

/// The largest uniform number a [`SampleStream`] gives, 1 − 2⁻⁵³ (the largest double below 1).
pub const U_MAX: f64 = 1.0 - f64::EPSILON / 2.0;

/// The random stream of one sample: ChaCha8 keyed by `seed` (via `seed_from_u64`) on stream
/// `index`, so the numbers of sample i depend on (seed, i) alone — not on the thread that draws
/// them, nor on the other samples of its shard.
#[derive(Debug, Clone)]
pub struct SampleStream(ChaCha8Rng);

impl SampleStream {
    /// The stream of sample `index` under `seed`.
    pub fn new(seed: u64, index: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index);
        Self(rng)
    }

    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// The next uniform number in the open interval (0, 1): (k + ½)·2⁻⁵³ for the top 53 bits k
    /// of the next 64-bit output, at most [`U_MAX`] (k + ½ rounds to 2⁵³ for the top k): never
    /// 0 or 1, so every inverse CDF is finite.
    pub fn uniform(&mut self) -> f64 {
        (((self.0.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)).min(U_MAX)
    }
}

/// The sensor-noise seed of sample (or scenario) `index` under `seed`: the first 64 bits of
/// ChaCha8 stream 2⁶³ + `index` of that seed — a stream no parameter draw uses (those are
/// streams 0..2⁶³), so the noise is independent of the drawn parameters, and a function of
/// (seed, index) alone.
///
/// ```
/// use tether_optim::distribution::noise_seed;
/// assert_eq!(noise_seed(1, 5), noise_seed(1, 5));
/// assert_ne!(noise_seed(1, 5), noise_seed(1, 6));
/// assert_ne!(noise_seed(1, 5), noise_seed(2, 5));
/// ```
pub fn noise_seed(seed: u64, index: u64) -> u64 {
    SampleStream::new(seed, (1u64 << 63) | index).bits()
}
