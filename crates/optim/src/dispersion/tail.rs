//! Rare failures of a dispersion: subset simulation or importance sampling of each failure
//! mode in the standard-normal space of the draws, with the tether's margins as the limit
//! state, and the most probable failure point in physical units. Parameter k of a point z
//! takes the draw quantile_k(Φ(z_k)) (its inverse CDF at the uniform Φ(z_k)), so the
//! standard-normal space is exactly the space the Monte Carlo streams sample.

use super::mode::Mode;
use super::sample::{Context, SampleRecord};
use super::settings::{DispersionSettings, Method};
use super::summary::{IntervalKind, ModeStats};
use crate::distribution::{normal_cdf, U_MAX, U_MIN};
use crate::error::{OptimError, Result};
use crate::rare::{
    design_point, importance_sampling, subset_simulation, DesignPoint, FormSettings,
    ImportanceResult, ImportanceSettings, SubsetResult,
};
use crate::Observer;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use tether_sim::{InitialState, LawSpec, LengthLaw, SystemParams};

/// Most iterations of the design-point search on the tether (each costs 2d + 2 runs).
const DESIGN_POINT_ITERATIONS: u32 = 30;

/// Central-difference step in z of the design-point search: the margins are continuous in
/// the draws, and 1e-3 in z moves a draw by a thousandth of its spread.
const DESIGN_POINT_STEP: f64 = 1e-3;

/// The most probable failure point of a mode in physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FailurePoint {
    /// The drawn values there, in the order of the parameters: "the most likely way it fails".
    pub values: Vec<f64>,
    /// The design point in the standard-normal space.
    pub design: DesignPoint,
}

/// One failure mode's rare-event estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RareMode {
    /// The record every method gives (`count`: failing samples at the last level or among the
    /// final importance samples).
    pub stats: ModeStats,
    /// Subset simulation's levels and diagnostics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subset: Option<SubsetResult>,
    /// Importance sampling's weights, proposal and warnings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub importance: Option<ImportanceResult>,
    /// The most probable failure point, searched from the failing sample nearest the origin
    /// (absent when no sample failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub most_probable_failure: Option<FailurePoint>,
    /// Samples that could not be simulated (counted as failing `any` only).
    pub errors: u64,
}

/// What a rare-event dispersion found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RareEventResult {
    /// `subset` or `importance`.
    pub method: Method,
    /// The seed.
    pub seed: u64,
    /// The parameters, in order (the order of every `values` list).
    pub parameters: Vec<String>,
    /// One estimate per mode of `rare_modes`.
    pub modes: Vec<RareMode>,
}

/// The drawn values at z: each parameter's inverse CDF at Φ(z_k) (kept inside the uniforms
/// a stream can give, so every draw is one a Monte Carlo sample could have).
pub fn values_at(s: &DispersionSettings, z: &[f64]) -> Vec<f64> {
    s.parameters
        .0
        .iter()
        .zip(z)
        .map(|((_, d), z)| d.quantile(normal_cdf(*z).clamp(U_MIN, U_MAX)))
        .collect()
}

/// The margin of `rec` to `mode`: g ≤ 0 exactly when it fails there. A mode a run does not
/// reach (no docking speed after a collision) is not failed: +∞. An error fails `any` only.
fn margin(rec: &SampleRecord, mode: Mode) -> f64 {
    let Some(m) = rec.margins else {
        return if mode == Mode::Any {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    };
    match mode {
        Mode::Any => Mode::ALL[..4]
            .iter()
            .filter_map(|k| m.of(*k))
            .fold(f64::INFINITY, f64::min),
        other => m.of(other).unwrap_or(f64::INFINITY),
    }
}

/// Runs subset simulation or importance sampling (the settings' `method`) for every mode of
/// `rare_modes`, one run per mode, and searches each mode's most probable failure point.
/// Deterministic for the seed on any number of threads.
///
/// Errors: invalid settings, a method that is not a rare-event one, a law that cannot be
/// built for the nominal system, [`OptimError::Cancelled`] (checked between modes).
pub fn run_rare_event(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    observer: &dyn Observer,
) -> Result<RareEventResult> {
    s.validate(system, initial)?;
    if !s.method.is_rare_event() {
        return Err(OptimError::invalid(
            "method",
            format!("{:?}", s.method),
            "must be subset or importance for a rare-event run",
        ));
    }
    let (sys0, init0) = super::sample::apply(s, system, initial, &[]);
    LengthLaw::build(law, &sys0, &init0)?;
    let ctx = Context {
        s,
        system,
        initial,
        law,
    };
    let dims = s.parameters.len();
    let mut modes = Vec::new();
    for mode in s.rare_event_modes() {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        observer.message(&format!("dispersion: {:?} of {mode:?}", s.method));
        let errors = AtomicU64::new(0);
        let g = |z: &[f64]| {
            let rec = ctx.run_values(0, values_at(s, z));
            if rec.margins.is_none() {
                errors.fetch_add(1, Ordering::Relaxed);
            }
            margin(&rec, mode)
        };
        let (stats, subset, importance, nearest) = match s.method {
            Method::Subset => {
                let set = s.subset.clone().unwrap_or_default();
                let r =
                    subset_simulation(dims, &g, &set, s.seed).map_err(|e| e.within("subset"))?;
                let stats = ModeStats {
                    mode,
                    count: r.levels.last().map_or(0, |l| {
                        (l.probability * set.samples_per_level as f64).round() as u64
                    }),
                    probability: r.probability,
                    ci95: r.ci95,
                    interval: IntervalKind::Subset,
                    cov: r.cov,
                    runs: r.runs,
                };
                let near = r.nearest_failure.clone();
                (stats, Some(r), None, near)
            }
            _ => {
                let set: ImportanceSettings = s.importance.clone().unwrap_or_default();
                let r = importance_sampling(dims, &g, &set, s.seed)
                    .map_err(|e| e.within("importance"))?;
                let stats = ModeStats {
                    mode,
                    count: r.failures,
                    probability: r.probability,
                    ci95: r.ci95,
                    interval: IntervalKind::Importance,
                    cov: r.cov,
                    runs: r.runs,
                };
                let near = r.nearest_failure.clone();
                (stats, None, Some(r), near)
            }
        };
        let most_probable_failure = match nearest {
            Some(start) => {
                let form = FormSettings {
                    step: DESIGN_POINT_STEP,
                    max_iterations: DESIGN_POINT_ITERATIONS,
                    ..FormSettings::default()
                };
                let design = design_point(dims, &g, Some(&start), &form)?;
                Some(FailurePoint {
                    values: values_at(s, &design.z),
                    design,
                })
            }
            None => None,
        };
        modes.push(RareMode {
            stats,
            subset,
            importance,
            most_probable_failure,
            errors: errors.load(Ordering::Relaxed),
        });
    }
    Ok(RareEventResult {
        method: s.method,
        seed: s.seed,
        parameters: s.parameters.names(),
        modes,
    })
}
