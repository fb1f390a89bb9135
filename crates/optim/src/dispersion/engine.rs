//! Shards and the run over one of them, in parallel and reproducible; the replay of one
//! sample.

use super::sample::{apply, draw, sample_law, Context, SampleRecord};
use super::settings::DispersionSettings;
use crate::error::{OptimError, Result};
use crate::Observer;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tether_sim::{simulate, InitialState, LawSpec, LengthLaw, Model, SimError, SystemParams};

/// Sample `index` exactly as a run simulates it ([`replay`]): the system it runs on, the
/// system its law is built on, its capture state and its law.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SampleInputs {
    /// The system the sample runs on: the nominal one with the drawn fields and the
    /// dispersion's tension form.
    pub system: SystemParams,
    /// The system its law is built on ([`SystemParams::plan_for`]): the nominal masses,
    /// thrust, EA and C with `system`'s L0, t_k and tension form.
    pub plan: SystemParams,
    /// Its capture state.
    pub initial: InitialState,
    /// Its law ([`sample_law`]: a feedback law with its drawn fields and the sample's noise
    /// seed).
    pub law: LawSpec,
}

impl SampleInputs {
    /// The law built as the run builds it (on [`Self::plan`]).
    pub fn build_law(&self) -> std::result::Result<LengthLaw, SimError> {
        LengthLaw::build(&self.law, &self.plan, &self.initial)
    }
}

/// Sample `index` exactly as a run simulates it, to print as a `simulate` config (with the
/// plan as its `law_plan`) or to run again: simulate [`SampleInputs::build_law`] on
/// [`SampleInputs::system`].
pub fn replay(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    index: u64,
) -> Result<SampleInputs> {
    s.validate(system, law, initial)?;
    if index >= s.samples {
        return Err(OptimError::invalid(
            "index",
            index,
            format!("must be < samples ({})", s.samples),
        ));
    }
    let values = draw(s, index);
    let (sys, init) = apply(s, system, initial, &values);
    Ok(SampleInputs {
        system: sys,
        plan: system.plan_for(&sys),
        initial: init,
        law: sample_law(s, law, index, &values).into_owned(),
    })
}

/// Which samples a run simulates: those with index i ≡ `index` (mod `count`) — a strided
/// split, so every shard gets a similar mix of samples. Written `K/N` (`3/8`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// K, in 0..count.
    pub index: u64,
    /// N >= 1.
    pub count: u64,
}

impl Shard {
    /// All samples: shard 0 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Checks 0 <= index < count.
    pub fn validate(&self) -> Result<()> {
        if self.count == 0 {
            return Err(OptimError::invalid("shard", self, "count must be >= 1"));
        }
        if self.index >= self.count {
            return Err(OptimError::invalid("shard", self, "index must be < count"));
        }
        Ok(())
    }

    /// The sample indices of this shard among `samples`, ascending.
    pub fn indices(&self, samples: u64) -> impl Iterator<Item = u64> {
        (self.index..samples).step_by(usize::try_from(self.count.max(1)).unwrap_or(usize::MAX))
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = OptimError;
    /// Parses `K/N` and validates it.
    fn from_str(text: &str) -> Result<Self> {
        let bad = || OptimError::invalid("shard", text, "must be K/N with 0 <= K < N");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let shard = Shard {
            index: k.trim().parse().map_err(|_| bad())?,
            count: n.trim().parse().map_err(|_| bad())?,
        };
        shard.validate().map_err(|_| bad())?;
        Ok(shard)
    }
}

/// What one run produced: the inputs (so shards can be checked to belong together), the shard,
/// and one record per sample of the shard, sorted by index. A merged result has shard `0/1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShardResult {
    /// The dispersion settings.
    pub settings: DispersionSettings,
    /// The nominal system.
    pub system: SystemParams,
    /// The length law.
    pub law: LawSpec,
    /// The nominal initial state.
    pub initial: InitialState,
    /// Which samples.
    pub shard: Shard,
    /// The records, sorted by index.
    pub samples: Vec<SampleRecord>,
}

/// Samples simulated between two checks of [`Observer::cancelled`] and two progress reports:
/// small enough that a cancellation acts well under a second (64 samples of Table 1 take
/// about 10 ms on two threads), large enough to keep both threads busy.
const CHUNK: usize = 64;

/// Runs the samples of `shard`: for each index i, draws its values, builds its system, initial
/// state and law (`LengthLaw::build`, any family, rebuilt per sample on the system it plans
/// with, [`SystemParams::plan_for`]: the nominal masses, thrust, EA and C), simulates it on the
/// sample's system to the first collision or docking, and keeps its scalars. Samples run in parallel (rayon) in chunks
/// of 64, with progress reported and [`Observer::cancelled`] checked between chunks; the
/// records do not depend on the number of threads. A sample that cannot be simulated is
/// recorded as [`Outcome::Error`] with its message; the run goes on.
///
/// Errors: invalid settings (see [`DispersionSettings::validate`]) or shard, a law that cannot
/// be built for the nominal system, a rigid dispersion whose nominal law or capture state the
/// rigid model cannot take, and [`OptimError::Cancelled`].
pub fn run_dispersion(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ShardResult> {
    s.validate(system, law, initial)?;
    shard.validate()?;
    if s.method.is_rare_event() {
        return Err(OptimError::invalid(
            "method",
            format!("{:?}", s.method).to_lowercase(),
            "chooses its own samples (run it with run_rare_event); subset simulation runs \
             level by level and does not shard",
        ));
    }
    let (sys0, init0) = apply(s, system, initial, &[]);
    let law0 = LengthLaw::build(law, &sys0, &init0)?;
    if s.model == Model::Rigid {
        // The rigid model takes only some laws and capture states (a series law, x1 − x2 = L0,
        // equal velocities), and none of those is drawn (settings validation): the nominal
        // sample, a closed form, says whether every sample can run.
        let nominal = simulate(&sys0, &law0, &init0, &s.sample_settings(sys0.duration_s));
        if let Err(e @ (SimError::InvalidParameter { .. } | SimError::UnsupportedLaw { .. })) =
            nominal
        {
            return Err(e.into());
        }
    }
    let ctx = Context {
        s,
        system,
        initial,
        law,
    };
    let indices: Vec<u64> = shard.indices(s.samples).collect();
    let total = indices.len() as u64;
    observer.message(&format!(
        "dispersion: {total} samples of {} (shard {shard})",
        s.samples
    ));
    observer.progress(0, total);
    let mut samples = Vec::with_capacity(indices.len());
    for chunk in indices.chunks(CHUNK) {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        let part: Vec<SampleRecord> = chunk.par_iter().map(|&i| ctx.run(i)).collect();
        samples.extend(part);
        observer.progress(samples.len() as u64, total);
    }
    Ok(ShardResult {
        settings: s.clone(),
        system: *system,
        law: law.clone(),
        initial: *initial,
        shard,
        samples,
    })
}
