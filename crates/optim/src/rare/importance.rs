//! Importance sampling in the standard-normal space with a cross-entropy adapted proposal
//! (Kurtz & Song, Struct. Saf. 42, 2013): a mixture of K unit-covariance Gaussians whose
//! means and weights are fitted, stage by stage, to the samples below an intermediate
//! threshold (the ρ-quantile of g) weighted by φ/q, until the threshold reaches 0. The final
//! estimate draws fresh samples from the last proposal:
//! P̂ = (1/N) Σ 1{g(z_j) ≤ 0} φ(z_j)/q(z_j).
//!
//! Sample j of stage t draws from the stream keyed by (seed, t, j), so every stage and the
//! final samples are index-addressable: the final samples shard and merge exactly once the
//! proposal is fixed (every shard fits the same proposal from the same pilot stages).

use super::streams::{normals, stream, Purpose};
use super::subset::norm2;
use crate::error::{OptimError, Result};
use crate::stats::Interval;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most samples per cross-entropy stage and most final samples.
pub const MAX_IMPORTANCE_SAMPLES: u64 = 1_000_000;

/// Most cross-entropy stages.
pub const MAX_CE_STAGES: u32 = 30;

/// Most mixture components.
pub const MAX_COMPONENTS: usize = 8;

/// ln √(2π).
const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_7;

/// The settings of cross-entropy importance sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ImportanceSettings {
    /// Samples per cross-entropy stage. Default 1000.
    pub stage_samples: u64,
    /// Share ρ of a stage's samples that define its threshold, in [0.01, 0.5]. Default 0.1.
    pub rho: f64,
    /// Most cross-entropy stages. Default 20.
    pub max_stages: u32,
    /// Gaussians in the proposal, 1 to 8: more than one finds several far-apart failure
    /// regions (a series system). Default 2.
    pub components: usize,
    /// Final samples N. Default 4000.
    pub samples: u64,
}

impl Default for ImportanceSettings {
    fn default() -> Self {
        Self {
            stage_samples: 1000,
            rho: 0.1,
            max_stages: 20,
            components: 2,
            samples: 4000,
        }
    }
}

impl ImportanceSettings {
    /// Checks the ranges; errors name the field (`rho`).
    pub fn validate(&self) -> Result<()> {
        let count = |field: &str, v: u64, lo: u64| {
            if v < lo || v > MAX_IMPORTANCE_SAMPLES {
                Err(OptimError::invalid(
                    field,
                    v,
                    format!("must be in [{lo}, {MAX_IMPORTANCE_SAMPLES}]"),
                ))
            } else {
                Ok(())
            }
        };
        count("stage_samples", self.stage_samples, 100)?;
        count("samples", self.samples, 100)?;
        if !(0.01..=0.5).contains(&self.rho) {
            return Err(OptimError::invalid(
                "rho",
                self.rho,
                "must be in [0.01, 0.5]",
            ));
        }
        if self.max_stages == 0 || self.max_stages > MAX_CE_STAGES {
            return Err(OptimError::invalid(
                "max_stages",
                self.max_stages,
                format!("must be in [1, {MAX_CE_STAGES}]"),
            ));
        }
        if self.components == 0 || self.components > MAX_COMPONENTS {
            return Err(OptimError::invalid(
                "components",
                self.components,
                format!("must be in [1, {MAX_COMPONENTS}]"),
            ));
        }
        Ok(())
    }
}

/// A mixture of unit-covariance Gaussians in z.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Proposal {
    /// The components' means.
    pub means: Vec<Vec<f64>>,
    /// The components' weights (summing to 1).
    pub weights: Vec<f64>,
}

impl Proposal {
    /// The standard normal itself (one component at the origin).
    fn standard(dims: usize) -> Self {
        Self {
            means: vec![vec![0.0; dims]],
            weights: vec![1.0],
        }
    }

    /// ln q(z).
    fn ln_density(&self, z: &[f64]) -> f64 {
        let terms: Vec<f64> = self
            .means
            .iter()
            .zip(&self.weights)
            .map(|(m, w)| w.ln() + ln_phi_shifted(z, m))
            .collect();
        log_sum_exp(&terms)
    }

    /// The sample drawn from `stream`: a component by the first uniform, then z = μ + ξ.
    fn draw(&self, rng: &mut crate::distribution::SampleStream, dims: usize) -> Vec<f64> {
        let u = rng.uniform();
        let mut acc = 0.0;
        let mut k = self.weights.len() - 1;
        for (i, w) in self.weights.iter().enumerate() {
            acc += w;
            if u < acc {
                k = i;
                break;
            }
        }
        normals(rng, dims)
            .into_iter()
            .zip(&self.means[k])
            .map(|(x, m)| x + m)
            .collect()
    }

    /// The log importance weight ln φ(z) − ln q(z).
    fn ln_weight(&self, z: &[f64]) -> f64 {
        ln_phi_shifted(z, &vec![0.0; z.len()]) - self.ln_density(z)
    }
}

/// ln φ(z − m) for the d-dimensional standard normal density φ.
fn ln_phi_shifted(z: &[f64], m: &[f64]) -> f64 {
    let d2: f64 = z.iter().zip(m).map(|(a, b)| (a - b) * (a - b)).sum();
    -0.5 * d2 - LN_SQRT_2PI * z.len() as f64
}

/// ln Σ e^(x_i), without overflow.
fn log_sum_exp(x: &[f64]) -> f64 {
    let m = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + x.iter().map(|v| (v - m).exp()).sum::<f64>().ln()
}

/// One cross-entropy stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CeStage {
    /// The stage's threshold: max(0, the ρ-quantile of its margins).
    pub threshold: f64,
    /// The effective size (Σw)²/Σw² of the weighted samples the next proposal is fitted to.
    pub fit_ess: f64,
}

/// Why an importance-sampling estimate may not be trusted.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ImportanceWarning {
    /// The cross-entropy stages ran out before the threshold reached 0: the proposal was
    /// never fitted to the failure set.
    NotAdapted,
    /// Fewer than 30 final samples failed.
    FewFailures,
    /// The failing samples' effective sample size is below 30: a few weights dominate.
    LowEffectiveSize,
    /// One weight is more than a tenth of all the failing samples' weights.
    DominantWeight,
}

/// What importance sampling found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportanceResult {
    /// The estimate P̂ = mean of 1{g ≤ 0} w over the final samples.
    pub probability: f64,
    /// Its standard error (the weighted indicator's standard deviation over √N).
    pub std_error: f64,
    /// std_error / P̂; `None` when no sample failed.
    pub cov: Option<f64>,
    /// The normal 95 % interval P̂ ± 1.96 se, its lower end at least 0.
    pub ci95: Interval,
    /// Final samples that failed.
    pub failures: u64,
    /// Effective sample size (Σw)²/Σw² of the failing samples' weights.
    pub effective_sample_size: f64,
    /// The largest failing weight over the sum of them (near 1/failures when healthy).
    pub max_weight_share: f64,
    /// The cross-entropy stages.
    pub stages: Vec<CeStage>,
    /// The final proposal.
    pub proposal: Proposal,
    /// How many times g was evaluated (stages and final samples).
    pub runs: u64,
    /// Why the estimate may not be trusted (empty: no warning).
    pub warnings: Vec<ImportanceWarning>,
    /// The failing sample nearest the origin.
    pub nearest_failure: Option<Vec<f64>>,
}

/// The samples of one stage from `q` and their margins.
fn stage<G: Fn(&[f64]) -> f64 + Sync>(
    g: &G,
    q: &Proposal,
    dims: usize,
    key: (u64, Purpose, u64),
    indices: impl IntoParallelIterator<Item = u64>,
) -> Vec<(u64, Vec<f64>, f64)> {
    let (seed, purpose, t) = key;
    indices
        .into_par_iter()
        .map(|i| {
            let z = q.draw(&mut stream(seed, purpose, t, i), dims);
            let gz = g(&z);
            (i, z, gz)
        })
        .collect()
}

/// Fits a K-component unit-covariance mixture to the weighted points by expectation–
/// maximisation from `start` (its means; the weights restart equal). Components that lose
/// every point are dropped.
fn fit(points: &[(&[f64], f64)], start: &[Vec<f64>]) -> Proposal {
    let mut means = start.to_vec();
    let mut weights = vec![1.0 / means.len() as f64; means.len()];
    let total: f64 = points.iter().map(|(_, w)| w).sum();
    for _ in 0..50 {
        let k = means.len();
        let mut sum_r = vec![0.0; k];
        let mut sum_rz = vec![vec![0.0; points[0].0.len()]; k];
        for (z, w) in points {
            let ln: Vec<f64> = means
                .iter()
                .zip(&weights)
                .map(|(m, p)| p.ln() + ln_phi_shifted(z, m))
                .collect();
            let lse = log_sum_exp(&ln);
            for c in 0..k {
                let r = w * (ln[c] - lse).exp();
                sum_r[c] += r;
                for (s, x) in sum_rz[c].iter_mut().zip(z.iter()) {
                    *s += r * x;
                }
            }
        }
        let mut next_means = Vec::with_capacity(k);
        let mut next_weights = Vec::with_capacity(k);
        for c in 0..k {
            if sum_r[c] > 1e-12 * total {
                next_means.push(sum_rz[c].iter().map(|s| s / sum_r[c]).collect::<Vec<_>>());
                next_weights.push(sum_r[c] / total);
            }
        }
        let shift: f64 = if next_means.len() == means.len() {
            next_means
                .iter()
                .zip(&means)
                .map(|(a, b)| norm2(&a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>()))
                .fold(0.0, f64::max)
        } else {
            f64::INFINITY
        };
        means = next_means;
        weights = next_weights;
        if shift < 1e-12 {
            break;
        }
    }
    let s: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= s);
    Proposal { means, weights }
}

/// Starting means for a fit: the first stage picks K far-apart elite points (the one with the
/// least margin, then repeatedly the one farthest from those chosen); later stages start
/// from the previous proposal's means.
fn start_means(elite: &[(&[f64], f64)], k: usize) -> Vec<Vec<f64>> {
    let mut chosen: Vec<Vec<f64>> = vec![elite[0].0.to_vec()];
    while chosen.len() < k.min(elite.len()) {
        let far = elite
            .iter()
            .map(|(z, _)| {
                let d = chosen
                    .iter()
                    .map(|c| norm2(&z.iter().zip(c).map(|(a, b)| a - b).collect::<Vec<_>>()))
                    .fold(f64::INFINITY, f64::min);
                (d, z)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, z)| z.to_vec());
        match far {
            Some(z) => chosen.push(z),
            None => break,
        }
    }
    chosen
}

/// Cross-entropy importance sampling of P(g(z) ≤ 0), z standard normal in `dims`
/// dimensions, under `seed`: the adapted proposal ([`importance_proposal`]) and then
/// [`importance_estimate`] over all of the final samples.
///
/// Errors: invalid settings (field relative to the settings).
pub fn importance_sampling<G>(
    dims: usize,
    g: &G,
    s: &ImportanceSettings,
    seed: u64,
) -> Result<ImportanceResult>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    let (proposal, stages, runs) = importance_proposal(dims, g, s, seed)?;
    let terms = importance_terms(dims, g, &proposal, seed, 0..s.samples);
    Ok(importance_estimate(proposal, stages, runs, &terms))
}

/// The cross-entropy stages: from the standard normal, each stage draws `stage_samples`
/// samples, takes its threshold γ_t = max(0, ρ-quantile of g), and fits the next proposal to
/// the samples with g ≤ γ_t weighted by φ/q; it stops once γ_t = 0. Returns the proposal, the
/// stages and the evaluations they took ([`importance_adaptation`] without its nearest
/// failure).
pub fn importance_proposal<G>(
    dims: usize,
    g: &G,
    s: &ImportanceSettings,
    seed: u64,
) -> Result<(Proposal, Vec<CeStage>, u64)>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    let a = importance_adaptation(dims, g, s, seed)?;
    Ok((a.proposal, a.stages, a.runs))
}

/// What the cross-entropy stages give: everything of an importance-sampling run that comes
/// before its final samples. It depends on (g, settings, seed) alone, so every shard of the
/// final samples computes the same one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Adaptation {
    /// The final proposal.
    pub proposal: Proposal,
    /// The stages.
    pub stages: Vec<CeStage>,
    /// Evaluations of g the stages took.
    pub runs: u64,
    /// The failing stage sample nearest the origin (ties: the earlier stage, then the lesser
    /// margin and index), where a design-point search starts; `None` when no stage sample
    /// failed.
    pub nearest_failure: Option<Vec<f64>>,
}

/// The cross-entropy stages of [`importance_proposal`], with the failing stage sample nearest
/// the origin.
///
/// Errors: invalid settings (field relative to the settings).
pub fn importance_adaptation<G>(
    dims: usize,
    g: &G,
    s: &ImportanceSettings,
    seed: u64,
) -> Result<Adaptation>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    s.validate()?;
    let mut q = Proposal::standard(dims);
    let mut stages = Vec::new();
    let mut runs = 0;
    let mut nearest: Option<(f64, Vec<f64>)> = None;
    for t in 0..s.max_stages {
        let mut samples = stage(
            g,
            &q,
            dims,
            (seed, Purpose::ImportanceStage, u64::from(t)),
            0..s.stage_samples,
        );
        runs += s.stage_samples;
        samples.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
        for (_, z, _) in samples.iter().take_while(|x| x.2 <= 0.0) {
            let r = norm2(z);
            if nearest.as_ref().is_none_or(|(best, _)| r < *best) {
                nearest = Some((r, z.clone()));
            }
        }
        let k = ((s.rho * s.stage_samples as f64).ceil() as usize).max(1);
        let threshold = samples[k - 1].2.max(0.0);
        let elite_w: Vec<(&[f64], f64)> = samples
            .iter()
            .filter(|x| x.2 <= threshold)
            .map(|(_, z, _)| {
                let lw = q.ln_weight(z);
                (z.as_slice(), lw)
            })
            .collect();
        // Normalise the weights by the largest before exponentiating.
        let top = elite_w
            .iter()
            .map(|x| x.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let elite: Vec<(&[f64], f64)> = elite_w
            .iter()
            .map(|(z, lw)| (*z, (lw - top).exp()))
            .collect();
        let (sw, sw2) = elite
            .iter()
            .fold((0.0, 0.0), |(a, b), (_, w)| (a + w, b + w * w));
        stages.push(CeStage {
            threshold,
            fit_ess: sw * sw / sw2,
        });
        let start = if t == 0 {
            start_means(&elite, s.components)
        } else {
            q.means.clone()
        };
        q = fit(&elite, &start);
        if threshold <= 0.0 {
            break;
        }
    }
    Ok(Adaptation {
        proposal: q,
        stages,
        runs,
        nearest_failure: nearest.map(|(_, z)| z),
    })
}

/// The final samples `indices` of `proposal` under `seed`: each one's index, z, margin and
/// log weight ln φ(z) − ln q(z). A shard computes its own indices; [`importance_estimate`]
/// takes the union.
pub fn importance_terms<G>(
    dims: usize,
    g: &G,
    proposal: &Proposal,
    seed: u64,
    indices: impl IntoParallelIterator<Item = u64>,
) -> Vec<ImportanceTerm>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    indices
        .into_par_iter()
        .map(|index| {
            let z = importance_point(proposal, dims, seed, index);
            let margin = g(&z);
            importance_term(proposal, index, z, margin)
        })
        .collect()
}

/// Final sample `index` of `proposal` under `seed`: its point in z, a function of (seed,
/// index, proposal) alone, so a merge recomputes it from the index.
pub fn importance_point(proposal: &Proposal, dims: usize, seed: u64, index: u64) -> Vec<f64> {
    proposal.draw(&mut stream(seed, Purpose::ImportanceFinal, 0, index), dims)
}

/// The term of final sample `index` at `z` (its [`importance_point`]) with margin g(z).
pub fn importance_term(
    proposal: &Proposal,
    index: u64,
    z: Vec<f64>,
    margin: f64,
) -> ImportanceTerm {
    ImportanceTerm {
        index,
        ln_weight: proposal.ln_weight(&z),
        z,
        margin,
    }
}

/// One final importance sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportanceTerm {
    /// Its index (its stream).
    pub index: u64,
    /// Its point in z.
    pub z: Vec<f64>,
    /// g there.
    pub margin: f64,
    /// ln φ(z) − ln q(z).
    pub ln_weight: f64,
}

/// The estimate from all the final samples `terms` (in any order: they are summed in index
/// order), with its standard error, effective sample size and warnings.
pub fn importance_estimate(
    proposal: Proposal,
    stages: Vec<CeStage>,
    stage_runs: u64,
    terms: &[ImportanceTerm],
) -> ImportanceResult {
    let mut sorted: Vec<&ImportanceTerm> = terms.iter().collect();
    sorted.sort_by_key(|t| t.index);
    let n = sorted.len().max(1) as f64;
    let fails: Vec<&ImportanceTerm> = sorted.iter().copied().filter(|t| t.margin <= 0.0).collect();
    let w: Vec<f64> = fails.iter().map(|t| t.ln_weight.exp()).collect();
    let (sw, sw2) = w.iter().fold((0.0, 0.0), |(a, b), x| (a + x, b + x * x));
    let p = sw / n;
    let var = ((sw2 / n - p * p) * n / (n - 1.0).max(1.0)).max(0.0);
    let se = (var / n).sqrt();
    let ess = if sw2 > 0.0 { sw * sw / sw2 } else { 0.0 };
    let max_share = if sw > 0.0 {
        w.iter().copied().fold(0.0, f64::max) / sw
    } else {
        0.0
    };
    let mut warnings = Vec::new();
    if stages.last().is_none_or(|st| st.threshold > 0.0) {
        warnings.push(ImportanceWarning::NotAdapted);
    }
    if fails.len() < 30 {
        warnings.push(ImportanceWarning::FewFailures);
    }
    if ess < 30.0 {
        warnings.push(ImportanceWarning::LowEffectiveSize);
    }
    if max_share > 0.1 {
        warnings.push(ImportanceWarning::DominantWeight);
    }
    let nearest_failure = fails
        .iter()
        .map(|t| &t.z)
        .min_by(|a, b| norm2(a).total_cmp(&norm2(b)))
        .cloned();
    ImportanceResult {
        probability: p,
        std_error: se,
        cov: (p > 0.0).then(|| se / p),
        ci95: Interval {
            lower: (p - 1.96 * se).max(0.0),
            upper: p + 1.96 * se,
        },
        failures: fails.len() as u64,
        effective_sample_size: ess,
        max_weight_share: max_share,
        stages,
        proposal,
        runs: stage_runs + terms.len() as u64,
        warnings,
        nearest_failure,
    }
}
