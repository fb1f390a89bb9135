//! Subset simulation (Au & Beck, Probab. Eng. Mech. 16(4), 2001) in the standard-normal space
//! of the draws: P(g ≤ 0) as a product of conditional level probabilities, each about p₀,
//! with intermediate thresholds at the p₀-quantile of g and conditional samples from
//! Markov chains seeded by the samples below the threshold: preconditioned Crank–Nicolson
//! proposals with the adaptive scaling of Papaioannou et al. (Probab. Eng. Mech. 41, 2015).
//! (Au & Beck's component-wise modified Metropolis with unit proposals moves a coordinate
//! that g depends on too rarely deep in a tail: on g = 4.75 − z₁ its estimates spread far
//! more than its reported coefficient of variation, which neglects the levels' correlation.)
//!
//! Levels run one after the other; the chains of a level run in parallel (rayon), each from
//! its own stream keyed by (seed, level, chain), so the result does not depend on the number
//! of threads. A subset simulation cannot be split into shards: each level needs the whole of
//! the previous one.

use super::streams::{mix, normals, stream, Purpose, SplitMix};
use crate::distribution::normal_quantile;
use crate::error::{OptimError, Result};
use crate::stats::Interval;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most samples per level (10⁶ samples of 11 parameters hold about 100 MB).
pub const MAX_SUBSET_SAMPLES: u64 = 1_000_000;

/// Most levels: with p₀ = 0.1, probabilities down to 10⁻²⁰.
pub const MAX_SUBSET_LEVELS: u32 = 20;

/// The settings of a subset simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SubsetSettings {
    /// Samples per level N (N p₀ chains of 1/p₀ states). Default 2000.
    pub samples_per_level: u64,
    /// Level probability p₀ in [0.01, 0.5], with N p₀ and 1/p₀ whole numbers. Default 0.1.
    pub p0: f64,
    /// Most levels (the last one counts the failures it has). Default 20.
    pub max_levels: u32,
}

impl Default for SubsetSettings {
    fn default() -> Self {
        Self {
            samples_per_level: 2000,
            p0: 0.1,
            max_levels: MAX_SUBSET_LEVELS,
        }
    }
}

impl SubsetSettings {
    /// Checks the ranges; errors name the field (`p0`).
    pub fn validate(&self) -> Result<()> {
        if !(0.01..=0.5).contains(&self.p0) {
            return Err(OptimError::invalid("p0", self.p0, "must be in [0.01, 0.5]"));
        }
        let chains = (self.samples_per_level as f64 * self.p0).round();
        let length = (1.0 / self.p0).round();
        if (chains - self.samples_per_level as f64 * self.p0).abs() > 1e-9 * chains.max(1.0)
            || (length - 1.0 / self.p0).abs() > 1e-9 * length
        {
            return Err(OptimError::invalid(
                "p0",
                self.p0,
                format!(
                    "1/p0 and samples_per_level × p0 ({}) must be whole numbers",
                    self.samples_per_level
                ),
            ));
        }
        if self.samples_per_level < 100 || self.samples_per_level > MAX_SUBSET_SAMPLES {
            return Err(OptimError::invalid(
                "samples_per_level",
                self.samples_per_level,
                format!("must be in [100, {MAX_SUBSET_SAMPLES}]"),
            ));
        }
        if self.max_levels == 0 || self.max_levels > MAX_SUBSET_LEVELS {
            return Err(OptimError::invalid(
                "max_levels",
                self.max_levels,
                format!("must be in [1, {MAX_SUBSET_LEVELS}]"),
            ));
        }
        Ok(())
    }

    /// (chains, states per chain) = (N p₀, 1/p₀).
    fn chains(&self) -> (usize, usize) {
        let nc = (self.samples_per_level as f64 * self.p0).round() as usize;
        (nc, self.samples_per_level as usize / nc.max(1))
    }
}

/// One level of a subset simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SubsetLevel {
    /// The threshold b of the level's event g ≤ b (0 at the last level).
    pub threshold: f64,
    /// The estimated conditional probability P(g ≤ b | previous level's event).
    pub probability: f64,
    /// Au & Beck's γ: the correlation of the level's chains (0 at the first level, whose
    /// samples are independent).
    pub gamma: f64,
    /// The level's coefficient of variation √((1 − p)(1 + γ)/(p N)).
    pub cov: f64,
    /// The share of the chains' candidates accepted (1 at the first level).
    pub acceptance: f64,
}

/// What a subset simulation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SubsetResult {
    /// The estimate of P(g ≤ 0): the product of the level probabilities.
    pub probability: f64,
    /// Its coefficient of variation √(Σ δ_i²) (the levels' correlation neglected, as Au & Beck
    /// do: the estimates spread somewhat more, by up to 1.6 times on the limit states of
    /// `tests/rare.rs`); `None` when no failure was found.
    pub cov: Option<f64>,
    /// The coefficient of variation if the levels were fully correlated, Σ δ_i: an upper
    /// bound; `None` when no failure was found.
    pub cov_bound: Option<f64>,
    /// The log-normal 95 % interval P̂ e^(∓1.96 s), s² = ln(1 + cov²); with no failure found,
    /// [0, (product of the earlier levels' probabilities) · 3/N] (the one-sided 95 % bound of
    /// no failure among the last level's N samples).
    pub ci95: Interval,
    /// The levels, first to last.
    pub levels: Vec<SubsetLevel>,
    /// How many times g was evaluated.
    pub runs: u64,
    /// Whether the last level reached g ≤ 0 (false: the levels ran out or stopped moving).
    pub reached_failure: bool,
    /// The failing sample nearest the origin (a start for the most probable failure point).
    pub nearest_failure: Option<Vec<f64>>,
}

/// One chain: its states, their margins, its evaluations and its accepted moves.
type Chain = (Vec<Vec<f64>>, Vec<f64>, u64, u64);

/// A level's population: the states of its chains, chain after chain.
struct Population {
    z: Vec<Vec<f64>>,
    g: Vec<f64>,
    /// States per chain (1 for the independent first level).
    chain_len: usize,
}

/// Au & Beck's γ for the indicator `hit` of a population of chains of `len` states each:
/// γ = 2 Σ_{τ=1}^{len−1} (1 − τ/len) ρ(τ), ρ the indicator's lag-τ correlation over the chains.
fn gamma(hit: &[bool], len: usize) -> f64 {
    let n = hit.len();
    if len < 2 || n == 0 {
        return 0.0;
    }
    let p = hit.iter().filter(|h| **h).count() as f64 / n as f64;
    let r0 = p * (1.0 - p);
    if r0 <= 0.0 {
        return 0.0;
    }
    let chains = n / len;
    (1..len)
        .map(|tau| {
            let mut s = 0.0;
            for c in 0..chains {
                let chain = &hit[c * len..(c + 1) * len];
                s += (0..len - tau)
                    .filter(|&k| chain[k] && chain[k + tau])
                    .count() as f64;
            }
            let r = s / (n - tau * chains) as f64 - p * p;
            2.0 * (1.0 - tau as f64 / len as f64) * r / r0
        })
        .sum()
}

/// One conditional-sampling chain of `len` states from `start` (whose margin is `g0`), kept
/// in the event g ≤ `b`: preconditioned Crank–Nicolson candidates v_k = ρ_k z_k + σ_k ξ_k
/// (ρ_k = √(1 − σ_k²), ξ standard normal), which leave the standard normal invariant, accepted
/// iff g(v) ≤ b. Returns the states, their margins, the evaluations and the accepted moves.
fn chain<G: Fn(&[f64]) -> f64>(
    g: &G,
    start: (&[f64], f64),
    b: f64,
    sigma: &[f64],
    len: usize,
    key: (u64, u64, u64),
) -> Chain {
    let (seed, level, index) = key;
    let mut rng = stream(seed, Purpose::SubsetChain, level, index);
    let (mut z, mut gz) = (start.0.to_vec(), start.1);
    let (mut zs, mut gs) = (vec![z.clone()], vec![gz]);
    let mut moves = 0;
    for _ in 1..len {
        let cand: Vec<f64> = z
            .iter()
            .zip(sigma)
            .map(|(x, s)| (1.0 - s * s).sqrt() * x + s * normal_quantile(rng.uniform()))
            .collect();
        let gc = g(&cand);
        if gc <= b {
            (z, gz) = (cand, gc);
            moves += 1;
        }
        zs.push(z.clone());
        gs.push(gz);
    }
    (zs, gs, len as u64 - 1, moves)
}

/// The acceptance rate the adaptive conditional sampler aims at (Papaioannou et al. 2015).
const TARGET_ACCEPTANCE: f64 = 0.44;

/// The first scaling λ of a run's proposals.
const LAMBDA_START: f64 = 0.6;

/// Groups of chains between two adaptations of λ.
const ADAPT_GROUPS: usize = 10;

/// A level's chains by adaptive conditional sampling (Papaioannou et al., Probab. Eng. Mech.
/// 41, 2015): the chains run in groups of about a tenth of them, each group in parallel, with
/// σ_k = min(1, λ s_k) for s_k the seeds' standard deviation in coordinate k; after each
/// group, ln λ moves by (acceptance − 0.44)/√(group number). The groups are fixed by the
/// settings and each chain has its own stream, so the chains do not depend on the threads.
fn level_chains<G: Fn(&[f64]) -> f64 + Sync>(
    g: &G,
    seeds: &[(&[f64], f64)],
    b: f64,
    len: usize,
    lambda: &mut f64,
    key: (u64, u64),
) -> Vec<Chain> {
    let dims = seeds[0].0.len();
    let n = seeds.len() as f64;
    let spread: Vec<f64> = (0..dims)
        .map(|k| {
            let m = seeds.iter().map(|s| s.0[k]).sum::<f64>() / n;
            let v = seeds.iter().map(|s| (s.0[k] - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            v.sqrt()
        })
        .collect();
    let group = seeds.len().div_ceil(ADAPT_GROUPS).max(1);
    let mut out = Vec::with_capacity(seeds.len());
    for (i, part) in seeds.chunks(group).enumerate() {
        let sigma: Vec<f64> = spread.iter().map(|s| (*lambda * s).min(1.0)).collect();
        let first = i * group;
        let done: Vec<_> = part
            .par_iter()
            .enumerate()
            .map(|(c, st)| chain(g, *st, b, &sigma, len, (key.0, key.1, (first + c) as u64)))
            .collect();
        let (tried, moved) = done.iter().fold((0, 0), |(t, m), c| (t + c.2, m + c.3));
        let rate = moved as f64 / tried.max(1) as f64;
        *lambda = (lambda.ln() + (rate - TARGET_ACCEPTANCE) / ((i + 1) as f64).sqrt()).exp();
        out.extend(done);
    }
    out
}

/// Subset simulation of P(g(z) ≤ 0) for z standard normal in `dims` dimensions, under `seed`.
///
/// Level 0 draws N independent samples; while the p₀-quantile b of their margins is above 0,
/// the N p₀ samples with the least margins seed chains of 1/p₀ states in g ≤ b (a level
/// probability of exactly p₀), and the next level's population is those chains. When the
/// quantile sits on a plateau of g, the threshold goes just below it and the level's
/// probability is the smaller share under it (with longer chains). The last level counts its
/// samples with g ≤ 0. A level whose threshold cannot go down (g flat below the quantile)
/// ends the run with `reached_failure` false.
///
/// Errors: invalid settings (field relative to the settings).
pub fn subset_simulation<G>(
    dims: usize,
    g: &G,
    s: &SubsetSettings,
    seed: u64,
) -> Result<SubsetResult>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    s.validate()?;
    let (nc, len) = s.chains();
    let n = s.samples_per_level as usize;
    let z: Vec<Vec<f64>> = (0..n as u64)
        .into_par_iter()
        .map(|i| normals(&mut stream(seed, Purpose::SubsetLevel0, 0, i), dims))
        .collect();
    let gs: Vec<f64> = z.par_iter().map(|x| g(x)).collect();
    let mut pop = Population {
        z,
        g: gs,
        chain_len: 1,
    };
    let mut runs = n as u64;
    let mut acceptance = 1.0;
    let mut levels = Vec::new();
    let mut probability = 1.0;
    let mut prev_b = f64::INFINITY;
    let mut reached = false;
    let mut lambda = LAMBDA_START;
    for level in 0..s.max_levels {
        let n_pop = pop.g.len();
        let mut order: Vec<usize> = (0..n_pop).collect();
        order.sort_by(|&a, &b| pop.g[a].total_cmp(&pop.g[b]).then(a.cmp(&b)));
        let sorted: Vec<f64> = order.iter().map(|&k| pop.g[k]).collect();
        let split = split(&sorted, nc);
        let b = split.map_or(f64::INFINITY, |(b, _)| b);
        let last = b <= 0.0 || level + 1 == s.max_levels || b >= prev_b;
        let (threshold, p) = if last {
            let k = pop.g.iter().filter(|x| **x <= 0.0).count();
            reached = k > 0;
            (0.0, k as f64 / n_pop as f64)
        } else {
            let m = split.map_or(0, |(_, m)| m);
            (b, m as f64 / n_pop as f64)
        };
        let hit: Vec<bool> = pop.g.iter().map(|x| *x <= threshold).collect();
        let gam = gamma(&hit, pop.chain_len);
        let cov = ((1.0 - p) * (1.0 + gam) / (p * n_pop as f64)).sqrt();
        levels.push(SubsetLevel {
            threshold,
            probability: p,
            gamma: gam,
            cov,
            acceptance,
        });
        probability *= p;
        if last {
            break;
        }
        prev_b = b;
        // The seeds in a random order (keyed by seed and level): the groups between two
        // adaptations must each be a random share of the seeds, or the deepest seeds would all
        // move with one scaling and the shallowest with another, and the chains together
        // would no longer keep the conditional distribution.
        let m = split.map_or(nc, |(_, m)| m);
        // Fewer seeds than N p₀ (the quantile sat on a plateau of g): longer chains keep about
        // N samples in the level.
        let len = if m == nc { len } else { n.div_ceil(m) };
        let mut picked = order[..m].to_vec();
        let mut rng = SplitMix::new(mix(&[seed, 0x5eed, u64::from(level)]));
        for i in (1..picked.len()).rev() {
            let j = (rng.next() % (i as u64 + 1)) as usize;
            picked.swap(i, j);
        }
        let seeds: Vec<(&[f64], f64)> = picked
            .iter()
            .map(|&j| (pop.z[j].as_slice(), pop.g[j]))
            .collect();
        let chains = level_chains(g, &seeds, b, len, &mut lambda, (seed, u64::from(level) + 1));
        let mut next = Population {
            z: Vec::with_capacity(n),
            g: Vec::with_capacity(n),
            chain_len: len,
        };
        let mut moves = 0;
        for (zs, gs, r, m) in chains {
            next.z.extend(zs);
            next.g.extend(gs);
            runs += r;
            moves += m;
        }
        acceptance = moves as f64 / (m * (len - 1)).max(1) as f64;
        pop = next;
    }
    let nearest_failure = pop
        .z
        .iter()
        .zip(&pop.g)
        .filter(|(_, g)| **g <= 0.0)
        .map(|(z, _)| z)
        .min_by(|a, b| norm2(a).total_cmp(&norm2(b)))
        .cloned();
    let found = probability > 0.0;
    let cov = found.then(|| levels.iter().map(|l| l.cov * l.cov).sum::<f64>().sqrt());
    let cov_bound = found.then(|| levels.iter().map(|l| l.cov).sum::<f64>());
    let ci95 = match cov {
        Some(c) => super::interval::lognormal_interval(probability, c, 0.95),
        None => Interval {
            lower: 0.0,
            upper: levels[..levels.len() - 1]
                .iter()
                .map(|l| l.probability)
                .product::<f64>()
                * 3.0
                / pop.g.len() as f64,
        },
    };
    Ok(SubsetResult {
        probability,
        cov,
        cov_bound,
        ci95,
        levels,
        runs,
        reached_failure: reached,
        nearest_failure,
    })
}

/// The threshold between the `nc` least margins and the rest of `sorted` (ascending), and
/// how many lie below it: the midpoint of the nc-th and (nc+1)-th least, or — when those two
/// are equal up to rounding (a plateau of g, such as a least separation that is the docking
/// radius for every sample that docks cleanly) — the midpoint below the plateau, with the
/// fewer samples under it. `None` when nothing lies below the plateau.
fn split(sorted: &[f64], nc: usize) -> Option<(f64, usize)> {
    let hi = *sorted.get(nc)?;
    let tol = 1e-9 * hi.abs() + f64::MIN_POSITIVE;
    let m = sorted[..nc].iter().filter(|g| **g < hi - tol).count();
    if m == 0 {
        return None;
    }
    Some((0.5 * (sorted[m - 1] + sorted[m]), m))
}

/// ‖z‖².
pub(crate) fn norm2(z: &[f64]) -> f64 {
    z.iter().map(|x| x * x).sum()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::distribution::normal_cdf;

    #[test]
    fn gamma_is_zero_for_independent_levels_and_positive_for_sticky_chains() {
        assert_eq!(gamma(&[true, false, true, false], 1), 0.0);
        // Chains that never change state: ρ(τ) = 1 for every lag, γ = 2 Σ (1 − τ/len).
        let hit: Vec<bool> = (0..40).map(|i| (i / 10) % 2 == 0).collect();
        let want: f64 = (1..10).map(|t| 2.0 * (1.0 - t as f64 / 10.0)).sum();
        assert!((gamma(&hit, 10) - want).abs() < 1e-12);
    }

    #[test]
    fn a_plateau_at_the_quantile_moves_the_threshold_below_it() {
        let g = [-1.0, 0.5, 0.7, 1.0, 1.0 + 1e-15, 1.0, 1.0, 2.0];
        assert_eq!(split(&g, 2), Some((0.6, 2)));
        // The 4th and 5th least are 1 up to rounding: three lie below, split at 0.85.
        assert_eq!(split(&g, 4), Some((0.85, 3)));
        assert_eq!(split(&[1.0, 1.0, 1.0], 1), None);
    }

    #[test]
    fn settings_are_checked_with_their_field() {
        let mut s = SubsetSettings {
            p0: 0.3,
            ..SubsetSettings::default()
        };
        assert_eq!(
            s.validate().unwrap_err().field().map(|f| f.to_string()),
            Some("p0".into())
        );
        s.p0 = 0.1;
        s.samples_per_level = 1005;
        assert!(s.validate().is_err());
        s.samples_per_level = 10;
        assert_eq!(
            s.validate().unwrap_err().field().map(|f| f.to_string()),
            Some("samples_per_level".into())
        );
    }

    #[test]
    fn moderate_probability_matches_the_closed_form() {
        // P(z1 + z2 ≥ 3√2) = Φ(−3) = 1.35e-3 in two dimensions.
        let g = |z: &[f64]| 3.0 - (z[0] + z[1]) / 2f64.sqrt();
        let r = subset_simulation(2, &g, &SubsetSettings::default(), 4).expect("valid");
        let p = normal_cdf(-3.0);
        let cov = r.cov.expect("failures found");
        assert!(r.reached_failure && r.levels.len() == 3, "{r:?}");
        assert!(
            (r.probability / p).ln().abs() < 3.0 * cov,
            "{} vs {p}",
            r.probability
        );
        assert!(r.ci95.lower < r.probability && r.probability < r.ci95.upper);
    }
}
