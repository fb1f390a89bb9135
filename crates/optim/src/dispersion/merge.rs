//! Joining shard results into one, trusting nothing a shard file says that can be checked:
//! the inputs agree, every index once, every record's draws recomputed, every record
//! consistent in itself.

use super::engine::{Shard, ShardResult};
use super::sample::{draw, MarginFault, Outcome, SampleRecord};
use super::settings::DispersionSettings;
use super::summary::{summarize, DispersionSummary};
use crate::error::{Input, OptimError, Result};
use crate::validate::num;
use tether_sim::FieldPath;

/// The inputs of `shards[0]` (which every shard must equal) are what a run accepts: the
/// draws are recomputed from its settings, so a shard file's edited distribution (a uniform
/// range upside down, a mean outside its bounds) is an error naming it, never a draw from it.
/// Errors name `shards[0].system.…`, `shards[0].initial.…` or `shards[0].settings.…`.
pub(super) fn check_inputs(
    settings: &DispersionSettings,
    system: &tether_sim::SystemParams,
    law: &tether_sim::LawSpec,
    initial: &tether_sim::InitialState,
) -> Result<()> {
    let at = FieldPath::from("shards").index(0);
    initial
        .validate()
        .map_err(|e| e.within(at.clone().key("initial")))?;
    settings
        .validate(system, law, initial)
        .map_err(|e| match e.split() {
            Some((Input::System, _)) => e.within(at),
            _ => e.within(at.key("settings")),
        })
}

/// Joins shard results into the complete result (shard `0/1`, records sorted by index).
/// Errors name the shard (`shards[2].settings`, …) when the shards come from different inputs or
/// shard counts, when a shard is missing or repeated, or when the records do not cover every
/// index of `0..samples` exactly once; and the record (`shards[2].samples[0].values[0]`) whose
/// values differ from the draws recomputed from (seed, index), whose index is not one of its
/// shard's, or whose outcome and numbers do not agree ([`check_record`]).
pub fn merge_shards(shards: &[ShardResult]) -> Result<ShardResult> {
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
    let mut seen = vec![false; shards.len()];
    let width = first.settings.parameters.len();
    for (k, sh) in shards.iter().enumerate() {
        let here = FieldPath::from("shards").index(k);
        let differs = |key: &str| {
            OptimError::invalid(
                here.clone().key(key),
                "a different value",
                "must equal that of shards[0]",
            )
        };
        if sh.settings != first.settings {
            return Err(differs("settings"));
        }
        if sh.system != first.system {
            return Err(differs("system"));
        }
        if sh.law != first.law {
            return Err(differs("law"));
        }
        if sh.initial != first.initial {
            return Err(differs("initial"));
        }
        if sh.shard.count != count {
            return Err(OptimError::invalid(
                here.key("shard"),
                sh.shard,
                format!("must be one of {count} shards, as shards[0]"),
            ));
        }
        sh.shard.validate().map_err(|_| {
            OptimError::invalid(here.clone().key("shard"), sh.shard, "index must be < count")
        })?;
        if let Some(r) = sh.samples.iter().find(|r| r.values.len() != width) {
            return Err(OptimError::invalid(
                here.key("samples"),
                format!("sample {} with {} values", r.index, r.values.len()),
                format!("must have one value per parameter ({width})"),
            ));
        }
        for (j, r) in sh.samples.iter().enumerate() {
            check_record(&first.settings, sh.shard, r)
                .map_err(|e| e.within(here.clone().key("samples").index(j)))?;
        }
        check_coverage(first.settings.samples, sh, here.clone().key("samples"))?;
        let slot = usize::try_from(sh.shard.index)
            .ok()
            .and_then(|i| seen.get_mut(i));
        match slot {
            Some(s) if !*s => *s = true,
            _ => {
                return Err(OptimError::invalid(
                    here.key("shard"),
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
    // Each shard holds exactly its own indices (checked above) and every shard is given once,
    // so the sorted records are 0..samples.
    let mut samples: Vec<SampleRecord> = shards
        .iter()
        .flat_map(|s| s.samples.iter().cloned())
        .collect();
    samples.sort_by_key(|r| r.index);
    Ok(ShardResult {
        settings: first.settings.clone(),
        system: first.system,
        law: first.law.clone(),
        initial: first.initial,
        shard: Shard::WHOLE,
        samples,
    })
}

/// Checks that shard K/N holds each of its indices (K, K + N, … below `samples`) exactly
/// once, naming the first index repeated or missing. The records' indices are already known
/// to be the shard's ([`check_record`]), so with none repeated the records are the shard's
/// whole set when they are as many. Errors name `at` (the shard's `samples`).
fn check_coverage(samples: u64, sh: &ShardResult, at: FieldPath) -> Result<()> {
    let mut got: Vec<u64> = sh.samples.iter().map(|r| r.index).collect();
    got.sort_unstable();
    if let Some(w) = got.windows(2).find(|w| w[0] == w[1]) {
        return Err(OptimError::invalid(
            at,
            format!("sample {} twice", w[0]),
            format!("must hold each sample of shard {} once", sh.shard),
        ));
    }
    let mut own = sh.shard.indices(samples);
    // Sorted, unique and each the shard's own: the first place where the two differ is a
    // sample missing; past the records, the next own index is.
    let first_missing = got
        .iter()
        .find_map(|&g| own.next().filter(|&w| w != g))
        .or_else(|| own.next());
    let Some(first_missing) = first_missing else {
        return Ok(());
    };
    let want = sh.shard.indices(samples).count();
    Err(OptimError::invalid(
        at,
        format!("{} records, sample {first_missing} missing", got.len()),
        format!(
            "must hold all {want} samples of shard {} below samples ({samples})",
            sh.shard
        ),
    ))
}

/// Merges shard results and summarises them: exactly [`summarize`] of [`merge_shards`], hence
/// bit for bit the summary of a single run over all samples.
pub fn merge(shards: &[ShardResult]) -> Result<DispersionSummary> {
    Ok(summarize(&merge_shards(shards)?))
}

/// Checks one record read back from a shard of `settings`: its index belongs to `shard` and is
/// below `samples`; its values are exactly the draws of (seed, index) (the draws are a pure
/// function of them, so an edited value is found bit for bit); and its outcome agrees with its
/// numbers — a docked sample has a finite peak ≥ 0, a docking time in [0, ∞) and a docking
/// speed ≥ 0; a collision has a finite peak ≥ 0 and a collision time ≥ 0; a sample without
/// docking has a peak and no docking; an error has its message and no numbers. Paths are
/// relative to the record.
pub fn check_record(settings: &DispersionSettings, shard: Shard, r: &SampleRecord) -> Result<()> {
    if r.index >= settings.samples || r.index % shard.count.max(1) != shard.index {
        return Err(OptimError::invalid(
            "index",
            r.index,
            format!(
                "must be a sample of shard {shard} below samples ({})",
                settings.samples
            ),
        ));
    }
    for (k, (got, want)) in r.values.iter().zip(draw(settings, r.index)).enumerate() {
        if got.to_bits() != want.to_bits() {
            return Err(OptimError::invalid(
                FieldPath::from("values").index(k),
                num(*got),
                format!(
                    "must be the draw of seed {} at index {}, {} (the shard was edited or \
                     comes from other settings)",
                    settings.seed,
                    r.index,
                    num(want)
                ),
            ));
        }
    }
    check_outcome(r)?;
    match r.margin_disagreement(&settings.requirements) {
        None => Ok(()),
        Some(MarginFault::Missing) => Err(OptimError::invalid(
            "margins",
            "absent",
            "are required for a sample that ran",
        )),
        Some(MarginFault::Disagrees(key)) => Err(OptimError::invalid(
            FieldPath::from("margins").key(key),
            "a margin",
            "must be <= 0 exactly when the sample fails in that mode",
        )),
    }
}

/// What a record's outcome requires of its numbers.
fn check_outcome(r: &SampleRecord) -> Result<()> {
    let present = |key: &str, v: Option<f64>, why: &str| match v {
        Some(x) if x.is_finite() && x >= 0.0 => Ok(()),
        Some(x) => Err(OptimError::invalid(key, num(x), "must be finite and >= 0")),
        None => Err(OptimError::invalid(
            key,
            "absent",
            format!("is required {why}"),
        )),
    };
    let absent = |key: &str, v: Option<f64>, why: &str| match v {
        None => Ok(()),
        Some(x) => Err(OptimError::invalid(
            key,
            num(x),
            format!("must be absent {why}"),
        )),
    };
    match r.outcome {
        Outcome::Docked => {
            present("peak_tension_n", r.peak_tension_n, "for a docked sample")?;
            present("docking_time_s", r.docking_time_s, "for a docked sample")?;
            present(
                "docking_speed_mps",
                r.docking_speed_mps,
                "for a docked sample",
            )?;
        }
        Outcome::Collision => {
            present("peak_tension_n", r.peak_tension_n, "for a collision")?;
            present("collision_time_s", r.collision_time_s, "for a collision")?;
            absent("docking_time_s", r.docking_time_s, "for a collision")?;
            absent("docking_speed_mps", r.docking_speed_mps, "for a collision")?;
        }
        Outcome::NoDocking => {
            present("peak_tension_n", r.peak_tension_n, "for a sample that ran")?;
            absent("docking_time_s", r.docking_time_s, "without docking")?;
            absent("docking_speed_mps", r.docking_speed_mps, "without docking")?;
        }
        Outcome::Error => {
            if r.error.is_none() {
                return Err(OptimError::invalid(
                    "error",
                    "absent",
                    "is required for outcome error",
                ));
            }
            absent("peak_tension_n", r.peak_tension_n, "for an error")?;
            absent("docking_time_s", r.docking_time_s, "for an error")?;
            absent("docking_speed_mps", r.docking_speed_mps, "for an error")?;
            absent("collision_time_s", r.collision_time_s, "for an error")?;
        }
    }
    if r.outcome != Outcome::Error && r.error.is_some() {
        return Err(OptimError::invalid(
            "error",
            "a message",
            "must be absent unless the outcome is error",
        ));
    }
    if let Some(t) = r.collision_time_s {
        present("collision_time_s", Some(t), "")?;
    }
    Ok(())
}
