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
    design_point, subset_simulation, DesignPoint, FormSettings, ImportanceResult, SubsetResult,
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
pub(super) fn margin(rec: &SampleRecord, mode: Mode) -> f64 {
    let Some(m) = rec.margins else {
        return error_margin(mode);
    };
    match mode {
        Mode::Any => Mode::ALL[..4]
            .iter()
            .filter_map(|k| m.of(*k))
            .fold(f64::INFINITY, f64::min),
        other => m.of(other).unwrap_or(f64::INFINITY),
    }
}

/// The margin of a sample that could not be simulated: it fails `any` (−∞) and no other
/// mode (+∞).
pub(super) fn error_margin(mode: Mode) -> f64 {
    if mode == Mode::Any {
        f64::NEG_INFINITY
    } else {
        f64::INFINITY
    }
}

/// Checks the settings, the method and the nominal law of a rare-event run.
pub(super) fn check_rare(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
) -> Result<()> {
    s.validate(system, law, initial)?;
    if !s.method.is_rare_event() {
        return Err(OptimError::invalid(
            "method",
            format!("{:?}", s.method),
            "must be subset or importance for a rare-event run",
        ));
    }
    let (sys0, init0) = super::sample::apply(s, system, initial, &[]);
    LengthLaw::build(law, &sys0, &init0)?;
    Ok(())
}

/// The limit state of `mode` at z: the margin of the sample with the draws at z, counting
/// the samples that could not be simulated in `errors`.
pub(super) fn limit_state<'a>(
    ctx: &'a Context<'a>,
    mode: Mode,
    errors: &'a AtomicU64,
) -> impl Fn(&[f64]) -> f64 + Sync + 'a {
    move |z: &[f64]| {
        // Index 0: a feedback law's noise is that of sample 0 at every point, so the limit
        // state is a function of z alone (docs/dispersion.md).
        let rec = ctx.run_values(0, values_at(ctx.s, z));
        if rec.margins.is_none() {
            errors.fetch_add(1, Ordering::Relaxed);
        }
        margin(&rec, mode)
    }
}

/// The most probable failure point of `g`, searched from `start` (a failing sample).
pub(super) fn failure_point<G: Fn(&[f64]) -> f64 + Sync>(
    s: &DispersionSettings,
    g: &G,
    start: Option<&[f64]>,
) -> Result<Option<FailurePoint>> {
    let Some(start) = start else {
        return Ok(None);
    };
    let form = FormSettings {
        step: DESIGN_POINT_STEP,
        max_iterations: DESIGN_POINT_ITERATIONS,
        ..FormSettings::default()
    };
    let design = design_point(s.parameters.len(), g, Some(start), &form)?;
    Ok(Some(FailurePoint {
        values: values_at(s, &design.z),
        design,
    }))
}

/// Subset simulation of every mode of `rare_modes` (after [`check_rare`]), one run per
/// mode, and each mode's most probable failure point searched from the failing sample
/// nearest the origin.
///
/// Errors: [`OptimError::Cancelled`] (checked between modes), the design-point search's.
pub(super) fn run_subset(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    observer: &dyn Observer,
) -> Result<RareEventResult> {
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
        let g = limit_state(&ctx, mode, &errors);
        let set = s.subset.clone().unwrap_or_default();
        let r = subset_simulation(dims, &g, &set, s.seed).map_err(|e| e.within("subset"))?;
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
        let most_probable_failure = failure_point(s, &g, r.nearest_failure.as_deref())?;
        modes.push(RareMode {
            stats,
            subset: Some(r),
            importance: None,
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
