//! Importance sampling over shards. The cross-entropy adaptation and the design-point search
//! are sequential and deterministic for a seed, so every shard repeats them and writes them
//! down; the final samples are split between the shards (shard K/N: the indices i ≡ K mod N
//! of `importance.samples`), each drawn from its own (seed, index) stream, and each shard
//! writes its samples' margins. A merge checks that every shard made the same adaptation,
//! recomputes every final point and weight from (seed, index, proposal) and sums the weights
//! in index order, so the estimate, its standard error, effective sample size and weight
//! diagnostics equal the single run's bit for bit.

use super::engine::Shard;
use super::merge::check_inputs;
use super::mode::Mode;
use super::sample::Context;
use super::settings::{DispersionSettings, Method};
use super::summary::{IntervalKind, ModeStats};
use super::tail::{
    check_rare, error_margin, failure_point, limit_state, margin, values_at, FailurePoint,
    RareEventResult, RareMode,
};
use crate::error::{OptimError, Result};
use crate::rare::{
    importance_adaptation, importance_estimate, importance_point, importance_term, Adaptation,
    ImportanceTerm,
};
use crate::validate::num;
use crate::Observer;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use tether_sim::{FieldPath, InitialState, LawSpec, SystemParams};

/// Final samples run between two checks of [`Observer::cancelled`] and two progress reports.
const CHUNK: usize = 64;

/// One failure mode of an importance-sampling shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportanceShardMode {
    /// The failure mode.
    pub mode: Mode,
    /// The cross-entropy stages and the proposal they end with: the same in every shard.
    pub adaptation: Adaptation,
    /// The most probable failure point, searched from the adaptation's nearest failure: the
    /// same in every shard.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub most_probable_failure: Option<FailurePoint>,
    /// Samples of the adaptation and of the design-point search that could not be simulated:
    /// the same in every shard.
    pub shared_errors: u64,
    /// The margins of the shard's final samples, in index order; `null` where a margin is not
    /// finite: +∞ (the mode was not reached, or for a mode other than `any` the sample could
    /// not be simulated), and for `any` −∞ (the sample could not be simulated).
    pub margins: Vec<Option<f64>>,
    /// The indices of the shard's final samples that could not be simulated, ascending.
    pub errors: Vec<u64>,
}

/// One shard of an importance-sampling dispersion: the inputs (so shards can be checked to
/// belong together), the shard, and per mode of `rare_modes` the adaptation and the margins
/// of the shard's final samples. [`merge_importance`] of all shards is the run's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportanceShard {
    /// The dispersion settings (method `importance`).
    pub settings: DispersionSettings,
    /// The nominal system.
    pub system: SystemParams,
    /// The length law.
    pub law: LawSpec,
    /// The nominal initial state.
    pub initial: InitialState,
    /// Which final samples.
    pub shard: Shard,
    /// One entry per mode of `rare_modes`, in order.
    pub modes: Vec<ImportanceShardMode>,
}

/// Runs shard `shard` of an importance-sampling dispersion: for every mode of `rare_modes`,
/// the cross-entropy adaptation and the design-point search (the same in every shard), then
/// the final samples i ≡ K (mod N) of `importance.samples`, in parallel in chunks of 64 with
/// progress and [`Observer::cancelled`] between chunks. Deterministic for the seed on any
/// number of threads.
///
/// Errors: those of [`super::run_rare_event`], an invalid shard, and a method other than
/// `importance` (subset simulation runs level by level and does not shard).
pub fn run_importance_shard(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ImportanceShard> {
    check_rare(system, law, initial, s)?;
    shard.validate()?;
    if s.method != Method::Importance {
        return Err(OptimError::invalid(
            "method",
            format!("{:?}", s.method).to_lowercase(),
            "must be importance to run a shard: subset simulation runs level by level and does \
             not shard",
        ));
    }
    let ctx = Context {
        s,
        system,
        initial,
        law,
    };
    let set = s.importance.clone().unwrap_or_default();
    let dims = s.parameters.len();
    let indices: Vec<u64> = shard.indices(set.samples).collect();
    let modes = s.rare_event_modes();
    let total = indices.len() as u64 * modes.len() as u64;
    let mut done = 0;
    observer.progress(0, total);
    let mut parts = Vec::with_capacity(modes.len());
    for mode in modes {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        observer.message(&format!(
            "dispersion: importance of {mode:?} (shard {shard})"
        ));
        let errors = AtomicU64::new(0);
        let g = limit_state(&ctx, mode, &errors);
        let adaptation =
            importance_adaptation(dims, &g, &set, s.seed).map_err(|e| e.within("importance"))?;
        let most_probable_failure = failure_point(s, &g, adaptation.nearest_failure.as_deref())?;
        let shared_errors = errors.load(Ordering::Relaxed);
        let mut margins = Vec::with_capacity(indices.len());
        let mut failed = Vec::new();
        for chunk in indices.chunks(CHUNK) {
            if observer.cancelled() {
                return Err(OptimError::Cancelled);
            }
            let part: Vec<(u64, f64, bool)> = chunk
                .par_iter()
                .map(|&i| {
                    let z = importance_point(&adaptation.proposal, dims, s.seed, i);
                    // Index 0: the noise of sample 0, as the limit state's (tail.rs).
                    let rec = ctx.run_values(0, values_at(s, &z));
                    (i, margin(&rec, mode), rec.margins.is_none())
                })
                .collect();
            for (i, m, error) in part {
                margins.push(m.is_finite().then_some(m));
                if error {
                    failed.push(i);
                }
            }
            done += chunk.len() as u64;
            observer.progress(done, total);
        }
        parts.push(ImportanceShardMode {
            mode,
            adaptation,
            most_probable_failure,
            shared_errors,
            margins,
            errors: failed,
        });
    }
    Ok(ImportanceShard {
        settings: s.clone(),
        system: *system,
        law: law.clone(),
        initial: *initial,
        shard,
        modes: parts,
    })
}

/// Joins the shards of an importance-sampling dispersion into its result, bit for bit the
/// single run's. Errors name the shard (`shards[2].settings`, `shards[1].modes[0].adaptation`)
/// when the shards come from different inputs, shard counts or adaptations (proposals), when a
/// shard is missing or repeated, and the entry (`shards[1].modes[0].margins`) whose margins do
/// not cover the shard's final samples or disagree with its list of errors.
pub fn merge_importance(shards: &[ImportanceShard]) -> Result<RareEventResult> {
    let Some(first) = shards.first() else {
        return Err(OptimError::invalid("shards", "[]", "must not be empty"));
    };
    let count = first.shard.count;
    if shards.len() as u64 != count {
        return Err(OptimError::invalid(
            "shards",
            format!("{} shard results", shards.len()),
            format!("must be all {count} shards of shards[0] ({})", first.shard),
        ));
    }
    check_inputs(&first.settings, &first.system, &first.law, &first.initial)?;
    let s = &first.settings;
    if s.method != Method::Importance {
        return Err(OptimError::invalid(
            FieldPath::from("shards")
                .index(0)
                .key("settings")
                .key("method"),
            format!("{:?}", s.method).to_lowercase(),
            "must be importance for an importance-sampling shard",
        ));
    }
    let samples = s.importance.clone().unwrap_or_default().samples;
    let modes = s.rare_event_modes();
    let mut seen = vec![false; shards.len()];
    for (k, sh) in shards.iter().enumerate() {
        check_shard(first, &modes, samples, k, sh)?;
        let slot = usize::try_from(sh.shard.index)
            .ok()
            .and_then(|i| seen.get_mut(i));
        match slot {
            Some(seen) if !*seen => *seen = true,
            _ => {
                return Err(OptimError::invalid(
                    FieldPath::from("shards").index(k).key("shard"),
                    sh.shard,
                    "is given twice",
                ))
            }
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(OptimError::invalid(
            "shards",
            format!("{missing}/{count}"),
            "every shard must be given; missing",
        ));
    }
    let results = modes
        .iter()
        .enumerate()
        .map(|(j, mode)| mode_result(s, shards, samples, j, *mode))
        .collect();
    Ok(RareEventResult {
        method: s.method,
        seed: s.seed,
        parameters: s.parameters.names(),
        modes: results,
    })
}

/// Checks shard `k` against `shards[0]` (`first`): the same inputs and shard count, one entry
/// per mode with the same adaptation, and margins that cover its final samples.
fn check_shard(
    first: &ImportanceShard,
    modes: &[Mode],
    samples: u64,
    k: usize,
    sh: &ImportanceShard,
) -> Result<()> {
    let here = FieldPath::from("shards").index(k);
    let differs = |at: FieldPath, what: &str| {
        OptimError::invalid(
            at,
            format!("a different {what}"),
            "must equal that of shards[0]",
        )
    };
    if sh.settings != first.settings {
        return Err(differs(here.key("settings"), "value"));
    }
    if sh.system != first.system {
        return Err(differs(here.key("system"), "value"));
    }
    if sh.law != first.law {
        return Err(differs(here.key("law"), "value"));
    }
    if sh.initial != first.initial {
        return Err(differs(here.key("initial"), "value"));
    }
    if sh.shard.count != first.shard.count {
        return Err(OptimError::invalid(
            here.key("shard"),
            sh.shard,
            format!("must be one of {} shards, as shards[0]", first.shard.count),
        ));
    }
    sh.shard.validate().map_err(|_| {
        OptimError::invalid(here.clone().key("shard"), sh.shard, "index must be < count")
    })?;
    if sh.modes.len() != modes.len() {
        return Err(OptimError::invalid(
            here.key("modes"),
            format!("{} modes", sh.modes.len()),
            format!("must be one per mode of rare_modes ({})", modes.len()),
        ));
    }
    for (j, ((part, mode), base)) in sh.modes.iter().zip(modes).zip(&first.modes).enumerate() {
        let at = here.clone().key("modes").index(j);
        if part.mode != *mode {
            return Err(OptimError::invalid(
                at.key("mode"),
                part.mode.key(),
                format!("must be {}, mode {j} of rare_modes", mode.key()),
            ));
        }
        if part.adaptation != base.adaptation {
            return Err(differs(at.key("adaptation"), "proposal or stages"));
        }
        if part.most_probable_failure != base.most_probable_failure {
            return Err(differs(at.key("most_probable_failure"), "point"));
        }
        if part.shared_errors != base.shared_errors {
            return Err(differs(at.key("shared_errors"), "count"));
        }
        check_margins(part, sh.shard, samples).map_err(|e| e.within(at))?;
    }
    Ok(())
}

/// A shard's margins of one mode: one per final sample of the shard, finite or `null`; its
/// errors ascending samples of the shard whose margin is `null`; for `any`, every `null`
/// margin an error. Paths relative to the mode's entry.
fn check_margins(part: &ImportanceShardMode, shard: Shard, samples: u64) -> Result<()> {
    let want = shard.indices(samples).count();
    if part.margins.len() != want {
        return Err(OptimError::invalid(
            "margins",
            format!("{} margins", part.margins.len()),
            format!("must be one per final sample of shard {shard} ({want})"),
        ));
    }
    if let Some(p) = part
        .margins
        .iter()
        .position(|m| m.is_some_and(|x| !x.is_finite()))
    {
        return Err(OptimError::invalid(
            FieldPath::from("margins").index(p),
            num(part.margins[p].unwrap_or(f64::NAN)),
            "must be finite or null",
        ));
    }
    let position = |i: u64| {
        (i < samples && i % shard.count == shard.index)
            .then(|| usize::try_from((i - shard.index) / shard.count).ok())
            .flatten()
    };
    let mut previous = None;
    for (e, &i) in part.errors.iter().enumerate() {
        let ok = previous.is_none_or(|p| i > p)
            && position(i).is_some_and(|p| part.margins.get(p).is_some_and(Option::is_none));
        if !ok {
            return Err(OptimError::invalid(
                FieldPath::from("errors").index(e),
                i,
                format!("must be a final sample of shard {shard} whose margin is null, ascending"),
            ));
        }
        previous = Some(i);
    }
    if part.mode == Mode::Any
        && part.errors.len() != part.margins.iter().filter(|m| m.is_none()).count()
    {
        return Err(OptimError::invalid(
            "margins",
            "a null margin",
            "must be a number for mode any unless the sample could not be simulated (listed in \
             errors)",
        ));
    }
    Ok(())
}

/// The result of mode `j` from every shard's final samples: the points and weights
/// recomputed from (seed, index, proposal), summed in index order.
fn mode_result(
    s: &DispersionSettings,
    shards: &[ImportanceShard],
    samples: u64,
    j: usize,
    mode: Mode,
) -> RareMode {
    let base = &shards[0].modes[j];
    let proposal = &base.adaptation.proposal;
    let dims = s.parameters.len();
    let pairs: Vec<(u64, f64)> = shards
        .iter()
        .flat_map(|sh| {
            sh.shard
                .indices(samples)
                .zip(&sh.modes[j].margins)
                .map(|(i, m)| (i, m.unwrap_or(error_margin(mode))))
        })
        .collect();
    let terms: Vec<ImportanceTerm> = pairs
        .into_par_iter()
        .map(|(i, m)| importance_term(proposal, i, importance_point(proposal, dims, s.seed, i), m))
        .collect();
    let final_errors: u64 = shards
        .iter()
        .map(|sh| sh.modes[j].errors.len() as u64)
        .sum();
    let r = importance_estimate(
        proposal.clone(),
        base.adaptation.stages.clone(),
        base.adaptation.runs,
        &terms,
    );
    RareMode {
        stats: ModeStats {
            mode,
            count: r.failures,
            probability: r.probability,
            ci95: r.ci95,
            interval: IntervalKind::Importance,
            cov: r.cov,
            runs: r.runs,
        },
        subset: None,
        importance: Some(r),
        most_probable_failure: base.most_probable_failure.clone(),
        errors: base.shared_errors + final_errors,
    }
}
