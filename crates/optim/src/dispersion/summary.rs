//! The summary of a result: failure modes with their exact intervals, nearest-rank quantiles,
//! the worst samples, per-parameter quintile sensitivities and the failure scatter points. An
//! empty statistic is absent from the JSON, never `null`.

use super::engine::ShardResult;
use super::indices::SensitivityResult;
use super::mode::Mode;
use super::sample::{Outcome, SampleRecord};
use super::settings::Method;
use crate::error::{OptimError, Result};
use crate::rare::replicate_estimate;
use crate::stats::{clopper_pearson, nearest_rank, Interval};
use serde::{Deserialize, Serialize};

/// What a failure mode's interval is.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IntervalKind {
    /// Exact binomial (Clopper–Pearson) interval of independent samples.
    ClopperPearson,
    /// Student's t over the independent randomisations of a Sobol or Latin-hypercube plan:
    /// how far the estimate would move under fresh scrambles.
    Replicates,
    /// Subset simulation's log-normal interval from its coefficient of variation (the levels'
    /// correlation neglected).
    Subset,
    /// Importance sampling's normal interval P̂ ± 1.96 se.
    Importance,
}

/// Count, probability, 95 % interval, coefficient of variation and runs of one failure mode:
/// the same record whatever the method, so scripts and CI gates read every method alike.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ModeStats {
    /// The mode.
    pub mode: Mode,
    /// Samples failing in it.
    pub count: u64,
    /// The estimate: count / samples (for a plan, the mean of its randomisations' rates,
    /// the same number when every randomisation is complete).
    pub probability: f64,
    /// Two-sided 95 % interval of the probability (see `interval`).
    pub ci95: Interval,
    /// How `ci95` was found.
    pub interval: IntervalKind,
    /// The estimate's coefficient of variation: √((1 − p)/(p n)) for independent samples,
    /// the replicates' standard error over the mean for a plan; absent when p = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cov: Option<f64>,
    /// Model runs behind the estimate (the samples summarised).
    pub runs: u64,
}

/// Nearest-rank quantiles of a quantity over the samples that have it (each absent when no
/// sample has it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Quantiles {
    /// How many samples have the quantity.
    pub count: u64,
    /// Median.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p50: Option<f64>,
    /// 90th percentile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p90: Option<f64>,
    /// 99th percentile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p99: Option<f64>,
    /// Largest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

impl Quantiles {
    fn of(mut v: Vec<f64>) -> Self {
        v.sort_by(f64::total_cmp);
        Self {
            count: v.len() as u64,
            p50: nearest_rank(&v, 0.5),
            p90: nearest_rank(&v, 0.9),
            p99: nearest_rank(&v, 0.99),
            max: nearest_rank(&v, 1.0),
        }
    }
}

/// One of the worst samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WorstSample {
    /// Sample index (give it to [`replay`]).
    pub index: u64,
    /// The drawn values, in the order of the parameters.
    pub values: Vec<f64>,
    /// How the run ended.
    pub outcome: Outcome,
    /// Its failure modes (empty if it passed).
    pub failures: Vec<Mode>,
    /// Its peak tension (N); absent for an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_tension_n: Option<f64>,
    /// Its docking speed (m/s), when docked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub docking_speed_mps: Option<f64>,
    /// The error message, for an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The failure rate in each quintile of one parameter's drawn values. With fewer than five
/// samples some quintiles hold none: they are left out of the three lists (which then have
/// fewer than five entries), so no entry is `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Sensitivity {
    /// The parameter.
    pub parameter: String,
    /// [smallest, largest] drawn value in each non-empty quintile.
    pub ranges: Vec<[f64; 2]>,
    /// Samples in each non-empty quintile.
    pub counts: Vec<u64>,
    /// Failure rate (any mode) in each non-empty quintile.
    pub failure_rates: Vec<f64>,
    /// Largest minus smallest failure rate over the quintiles: how strongly it drives failures.
    pub spread: f64,
}

/// What a dispersion found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DispersionSummary {
    /// Number of samples summarised.
    pub samples: u64,
    /// The seed.
    pub seed: u64,
    /// How the samples were placed.
    pub method: Method,
    /// The randomisations of a `sobol` or `lhs` plan (absent for `monte_carlo`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replicates: Option<u64>,
    /// The parameters, in order (the order of every `values` list).
    pub parameters: Vec<String>,
    /// Each failure mode, then `any`.
    pub modes: Vec<ModeStats>,
    /// Peak tension (N) over the samples that ran (collided ones up to the collision).
    pub peak_tension_n: Quantiles,
    /// Docking speed (m/s) over the docked samples.
    pub docking_speed_mps: Quantiles,
    /// Docking time (s) over the docked samples.
    pub docking_time_s: Quantiles,
    /// The worst samples: failures first, then by peak tension (largest first; errors, with
    /// no tension, lead), then by index.
    pub worst: Vec<WorstSample>,
    /// Failure rate per quintile of each parameter.
    pub sensitivity: Vec<Sensitivity>,
    /// The (up to) two parameters with the largest spread of quintile failure rates, largest
    /// first (ties: the earlier parameter) — the axes of the failure scatter plot.
    pub drivers: Vec<String>,
    /// The Sobol indices of `dispersion.sensitivity`, computed beside a whole run
    /// ([`super::run_sensitivity`]); absent when it asks none (and from [`summarize`], which
    /// sees only the records).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sobol_indices: Option<SensitivityResult>,
}

impl DispersionSummary {
    /// The statistics of `mode`.
    pub fn mode(&self, mode: Mode) -> ModeStats {
        self.modes
            .iter()
            .copied()
            .find(|m| m.mode == mode)
            .unwrap_or(ModeStats {
                mode,
                count: 0,
                probability: 0.0,
                ci95: Interval {
                    lower: 0.0,
                    upper: 1.0,
                },
                interval: IntervalKind::ClopperPearson,
                cov: None,
                runs: 0,
            })
    }
}

/// The statistics of `mode` over `recs`: Clopper–Pearson for independent samples; for a plan
/// of R randomisations, Student's t over their rates, unless fewer than two randomisations
/// have samples or their rates are all equal (no spread to go by, for example no failure at
/// all) — then the Clopper–Pearson interval of the pooled count, said so in `interval`.
fn mode_stats(
    mode: Mode,
    recs: &[SampleRecord],
    req: &super::settings::DispersionRequirements,
    replicates: u64,
) -> ModeStats {
    let n = recs.len() as u64;
    let count = recs.iter().filter(|r| r.fails(mode, req)).count() as u64;
    let pooled = if n > 0 { count as f64 / n as f64 } else { 0.0 };
    // No samples (an empty shard): nothing is known, [0, 1].
    let exact = clopper_pearson(count, n, 0.95).unwrap_or(Interval {
        lower: 0.0,
        upper: 1.0,
    });
    let binomial = ModeStats {
        mode,
        count,
        probability: pooled,
        ci95: exact,
        interval: IntervalKind::ClopperPearson,
        cov: (count > 0).then(|| ((1.0 - pooled) / (pooled * n as f64)).sqrt()),
        runs: n,
    };
    if replicates < 2 {
        return binomial;
    }
    let r = usize::try_from(replicates).unwrap_or(usize::MAX);
    let (mut fails, mut sizes) = (vec![0u64; r], vec![0u64; r]);
    for rec in recs {
        let k = usize::try_from(rec.index % replicates).unwrap_or(0);
        sizes[k] += 1;
        fails[k] += u64::from(rec.fails(mode, req));
    }
    let rates: Vec<f64> = sizes
        .iter()
        .zip(&fails)
        .filter(|(n, _)| **n > 0)
        .map(|(n, f)| *f as f64 / *n as f64)
        .collect();
    match replicate_estimate(&rates, 0.95) {
        Some(e) if e.std_error > 0.0 => ModeStats {
            probability: e.mean,
            ci95: Interval {
                lower: e.interval.lower.max(0.0),
                upper: e.interval.upper.min(1.0),
            },
            interval: IntervalKind::Replicates,
            cov: (e.mean > 0.0).then(|| e.std_error / e.mean),
            ..binomial
        },
        _ => binomial,
    }
}

fn sensitivity(name: &str, j: usize, records: &[SampleRecord], failed: &[bool]) -> Sensitivity {
    let n = records.len();
    let mut order: Vec<usize> = (0..n).collect();
    let value = |k: usize| records[k].values.get(j).copied().unwrap_or(f64::NAN);
    order.sort_by(|&a, &b| {
        value(a)
            .total_cmp(&value(b))
            .then(records[a].index.cmp(&records[b].index))
    });
    let mut ranges: Vec<Option<[f64; 2]>> = vec![None; 5];
    let mut counts = [0u64; 5];
    let mut fails = [0u64; 5];
    for (rank, &k) in order.iter().enumerate() {
        let q = (5 * rank / n.max(1)).min(4);
        let v = value(k);
        ranges[q] = Some(match ranges[q] {
            None => [v, v],
            Some([lo, hi]) => [f64::min(lo, v), f64::max(hi, v)],
        });
        counts[q] += 1;
        fails[q] += u64::from(failed[k]);
    }
    let kept: Vec<usize> = (0..5).filter(|&q| counts[q] > 0).collect();
    let failure_rates: Vec<f64> = kept
        .iter()
        .map(|&q| fails[q] as f64 / counts[q] as f64)
        .collect();
    let rates = &failure_rates;
    let spread = rates.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - rates.iter().copied().fold(f64::INFINITY, f64::min);
    Sensitivity {
        parameter: name.to_string(),
        ranges: kept.iter().filter_map(|&q| ranges[q]).collect(),
        counts: kept.iter().map(|&q| counts[q]).collect(),
        failure_rates,
        spread: if spread.is_finite() { spread } else { 0.0 },
    }
}

/// Summarises a result: per failure mode and `any` the count, probability, 95 % interval
/// (Clopper–Pearson, or Student's t over a plan's randomisations: [`IntervalKind`]),
/// coefficient of variation and runs; nearest-rank p50/p90/p99/max of peak tension, docking speed and
/// docking time; the worst samples; per-parameter quintile failure rates; the two driving
/// parameters. A deterministic function of the records alone (sorted by index), so a merged
/// result and a single run summarise identically. For a shard it summarises that shard's
/// samples.
pub fn summarize(result: &ShardResult) -> DispersionSummary {
    let s = &result.settings;
    let req = &s.requirements;
    let recs = &result.samples;
    let n = recs.len() as u64;
    let modes = Mode::ALL
        .iter()
        .map(|&mode| mode_stats(mode, recs, req, s.replicate_count()))
        .collect();
    let failed: Vec<bool> = recs.iter().map(|r| r.fails(Mode::Any, req)).collect();
    let mut order: Vec<usize> = (0..recs.len()).collect();
    let peak = |k: usize| recs[k].peak_tension_n.unwrap_or(f64::INFINITY);
    order.sort_by(|&a, &b| {
        failed[b]
            .cmp(&failed[a])
            .then(peak(b).total_cmp(&peak(a)))
            .then(recs[a].index.cmp(&recs[b].index))
    });
    let worst = order
        .iter()
        .take(s.worst)
        .map(|&k| {
            let r = &recs[k];
            WorstSample {
                index: r.index,
                values: r.values.clone(),
                outcome: r.outcome,
                failures: r.failures(req),
                peak_tension_n: r.peak_tension_n,
                docking_speed_mps: r.docking_speed_mps,
                error: r.error.clone(),
            }
        })
        .collect();
    let names = s.parameters.names();
    let sens: Vec<Sensitivity> = names
        .iter()
        .enumerate()
        .map(|(j, name)| sensitivity(name, j, recs, &failed))
        .collect();
    let mut by_spread: Vec<usize> = (0..sens.len()).collect();
    by_spread.sort_by(|&a, &b| sens[b].spread.total_cmp(&sens[a].spread).then(a.cmp(&b)));
    let drivers = by_spread
        .iter()
        .take(2)
        .map(|&j| sens[j].parameter.clone())
        .collect();
    DispersionSummary {
        samples: n,
        seed: s.seed,
        method: s.method,
        replicates: (s.method != Method::MonteCarlo).then(|| s.replicate_count()),
        parameters: names,
        modes,
        peak_tension_n: Quantiles::of(recs.iter().filter_map(|r| r.peak_tension_n).collect()),
        docking_speed_mps: Quantiles::of(recs.iter().filter_map(|r| r.docking_speed_mps).collect()),
        docking_time_s: Quantiles::of(recs.iter().filter_map(|r| r.docking_time_s).collect()),
        worst,
        sensitivity: sens,
        drivers,
        sobol_indices: None,
    }
}

/// One point of a failure scatter plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScatterPoint {
    /// Sample index.
    pub index: u64,
    /// The drawn value of the x parameter.
    pub x: f64,
    /// The drawn value of the y parameter (the x value again when there is one parameter).
    pub y: f64,
    /// How the run ended.
    pub outcome: Outcome,
    /// Whether it failed in any mode.
    pub failed: bool,
}

/// The (index, x, y, outcome) points of every sample for the parameters `x` and `y` (for
/// example the summary's `drivers`), in index order. Errors name an unknown parameter.
pub fn scatter(result: &ShardResult, x: &str, y: &str) -> Result<Vec<ScatterPoint>> {
    let names = result.settings.parameters.names();
    let find = |key: &str, name: &str| {
        names.iter().position(|n| n == name).ok_or_else(|| {
            OptimError::invalid(
                key,
                format!("{name:?}"),
                format!("must be a dispersed parameter ({})", names.join(", ")),
            )
        })
    };
    let (jx, jy) = (find("x", x)?, find("y", y)?);
    let req = &result.settings.requirements;
    Ok(result
        .samples
        .iter()
        .map(|r| ScatterPoint {
            index: r.index,
            x: r.values.get(jx).copied().unwrap_or(f64::NAN),
            y: r.values.get(jy).copied().unwrap_or(f64::NAN),
            outcome: r.outcome,
            failed: r.fails(Mode::Any, req),
        })
        .collect())
}
