//! `dispersion.sensitivity`: first-order and total Sobol indices of a dispersion's outputs
//! (peak tension, collision margin, docking speed, failure) over its parameters, from a
//! Saltelli design of N (d + 2) runs of the samples' model ([`crate::rare::sobol_indices`]).
//! The design's uniform numbers go through each parameter's inverse CDF, as a Monte Carlo
//! sample's do, so the indices are those of the dispersion's own distributions.

use super::sample::Context;
use super::settings::{DispersionSettings, SensitivityMethod};
use crate::error::{OptimError, Result};
use crate::rare::{sobol_indices, SensitivitySettings, SobolIndices};
use crate::Observer;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use tether_sim::{InitialState, LawSpec, LengthLaw, SystemParams};

/// The least spread (max − min) of an output, relative to its largest magnitude, for which
/// indices are reported: a thousand times the samples' default rtol (1e-9), so that what
/// the indices apportion is the parameters' effect and not the integrator's error.
pub const LEAST_RELATIVE_SPREAD: f64 = 1e-6;

/// An output whose indices a sensitivity run reports.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SensitivityOutput {
    /// The peak tension (N).
    PeakTensionN,
    /// The collision margin: the least separation before docking (m), see `Margins`.
    CollisionM,
    /// The docking speed (m/s); only a run that docked has one.
    DockingSpeedMps,
    /// 1 for a run that fails in any mode (an error included), 0 otherwise.
    Failure,
}

impl SensitivityOutput {
    /// The outputs, in the order of a result.
    pub const ALL: [SensitivityOutput; 4] = [
        SensitivityOutput::PeakTensionN,
        SensitivityOutput::CollisionM,
        SensitivityOutput::DockingSpeedMps,
        SensitivityOutput::Failure,
    ];

    /// The output's key, as the JSON writes it.
    pub fn key(self) -> &'static str {
        match self {
            SensitivityOutput::PeakTensionN => "peak_tension_n",
            SensitivityOutput::CollisionM => "collision_m",
            SensitivityOutput::DockingSpeedMps => "docking_speed_mps",
            SensitivityOutput::Failure => "failure",
        }
    }
}

/// The indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputIndices {
    /// Which output.
    pub output: SensitivityOutput,
    /// Runs of the design that did not give it (a docking speed without docking, a run that
    /// could not be simulated).
    pub missing: u64,
    /// The least and the largest value over the runs that gave it.
    pub range: [f64; 2],
    /// First-order and total indices, one per parameter, with their intervals; absent unless
    /// every run gave the output (a Saltelli estimator needs every row) and it varies by more
    /// than [`LEAST_RELATIVE_SPREAD`] of its size (below that the indices are ratios of
    /// integration noise: the collision margin of runs that all dock is the docking radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indices: Option<SobolIndices>,
}

/// What `dispersion.sensitivity` found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensitivityResult {
    /// `sobol`.
    pub method: SensitivityMethod,
    /// Rows N of the design.
    pub samples: u64,
    /// Model runs, N (d + 2).
    pub runs: u64,
    /// Bootstrap resamples behind each interval.
    pub bootstrap: u32,
    /// Two-sided confidence of the intervals.
    pub confidence: f64,
    /// The parameters, in order (the order of every `first` and `total` list).
    pub parameters: Vec<String>,
    /// Peak tension, collision margin, docking speed and failure, in that order.
    pub outputs: Vec<OutputIndices>,
}

/// The outputs of one run, `NaN` where the run gave none.
fn outputs_of(ctx: &Context<'_>, values: Vec<f64>) -> [f64; 4] {
    // Index 0: a feedback law's noise is that of sample 0 in every run, so the outputs are
    // functions of the parameters alone (docs/dispersion.md).
    let rec = ctx.run_values(0, values);
    let failed = if rec.failures(&ctx.s.requirements).is_empty() {
        0.0
    } else {
        1.0
    };
    [
        rec.peak_tension_n.unwrap_or(f64::NAN),
        rec.margins.map_or(f64::NAN, |m| m.collision_m),
        rec.docking_speed_mps.unwrap_or(f64::NAN),
        failed,
    ]
}

/// The Sobol indices `dispersion.sensitivity` asks for, under the dispersion's seed
/// (`None` when it asks none). Every run is a sample's run (its system, initial state and law
/// from the drawn values); runs go in parallel, the result is the same on any number of
/// threads. Progress is reported every 64 runs; after a cancellation the remaining runs are
/// skipped and the call returns [`OptimError::Cancelled`].
///
/// Errors: invalid settings, a law that cannot be built for the nominal system,
/// [`OptimError::Cancelled`].
pub fn run_sensitivity(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    observer: &dyn Observer,
) -> Result<Option<SensitivityResult>> {
    s.validate(system, law, initial)?;
    let Some(req) = s.sensitivity else {
        return Ok(None);
    };
    let (sys0, init0) = super::sample::apply(s, system, initial, &[]);
    LengthLaw::build(law, &sys0, &init0)?;
    let ctx = Context {
        s,
        system,
        initial,
        law,
    };
    let dims = s.parameters.len();
    let set = SensitivitySettings {
        samples: req.samples,
        ..SensitivitySettings::default()
    };
    let runs = req.runs(dims);
    let done = AtomicU64::new(0);
    let stopped = AtomicBool::new(false);
    let missing: [AtomicU64; 4] = Default::default();
    let ranges = Mutex::new([[f64::INFINITY, f64::NEG_INFINITY]; 4]);
    observer.message(&format!(
        "dispersion: Sobol indices from {runs} runs (N = {})",
        req.samples
    ));
    observer.progress(0, runs);
    let f = |u: &[f64]| {
        if stopped.load(Ordering::Relaxed) || observer.cancelled() {
            stopped.store(true, Ordering::Relaxed);
            return vec![f64::NAN; 4];
        }
        let values = s
            .parameters
            .0
            .iter()
            .zip(u)
            .map(|((_, d), u)| d.quantile(*u))
            .collect();
        let out = outputs_of(&ctx, values);
        for (m, y) in missing.iter().zip(out) {
            if y.is_nan() {
                m.fetch_add(1, Ordering::Relaxed);
            }
        }
        if let Ok(mut r) = ranges.lock() {
            for (r, y) in r.iter_mut().zip(out).filter(|(_, y)| !y.is_nan()) {
                *r = [r[0].min(y), r[1].max(y)];
            }
        }
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if n % 64 == 0 {
            observer.progress(n, runs);
        }
        out.to_vec()
    };
    let indices = sobol_indices(dims, 4, &f, &set, s.seed)?;
    if stopped.load(Ordering::Relaxed) {
        return Err(OptimError::Cancelled);
    }
    observer.progress(runs, runs);
    let ranges = ranges.into_inner().unwrap_or_default();
    let outputs = SensitivityOutput::ALL
        .iter()
        .zip(indices)
        .zip(missing.iter().zip(ranges))
        .map(|((output, ix), (m, range))| {
            let missing = m.load(Ordering::Relaxed);
            let size = range[0].abs().max(range[1].abs());
            let varies = range[1] - range[0] > LEAST_RELATIVE_SPREAD * size;
            OutputIndices {
                output: *output,
                missing,
                // No run gave it: no range either (JSON has no infinity).
                range: if missing == runs { [0.0, 0.0] } else { range },
                indices: (missing == 0 && varies).then_some(ix),
            }
        })
        .collect();
    Ok(Some(SensitivityResult {
        method: req.method,
        samples: req.samples,
        runs,
        bootstrap: set.bootstrap,
        confidence: set.confidence,
        parameters: s.parameters.names(),
        outputs,
    }))
}
