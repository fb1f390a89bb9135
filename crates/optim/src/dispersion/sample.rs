//! One sample: the values it draws, its system and initial state, its run, and its record
//! with the failure modes it shows.

use super::mode::Mode;
use super::settings::{DispersionRequirements, DispersionSettings, Method};
use crate::distribution::{noise_seed, SampleStream};
use crate::rare::{LatinPlan, SobolPlan};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use tether_sim::{
    simulate, Dispersible, EndReason, InitialState, LawSpec, LengthLaw, SimSettings, Summary,
    SystemParams,
};

/// The values drawn for sample `index` (one per parameter, in order): each is its
/// distribution's inverse CDF at the sample's uniform number for it ([`uniforms`]), so they
/// depend on (seed, method, samples, index) alone.
pub fn draw(s: &DispersionSettings, index: u64) -> Vec<f64> {
    s.parameters
        .0
        .iter()
        .zip(uniforms(s, index))
        .map(|((_, d), u)| d.quantile(u))
        .collect()
}

/// The uniform numbers of sample `index`, one per parameter: for `monte_carlo` the next
/// numbers of its stream ([`SampleStream::new`]`(seed, index)`); for `sobol` and `lhs`,
/// point ⌊index/R⌋ of randomisation index mod R of the plan (R = `replicates`).
pub fn uniforms(s: &DispersionSettings, index: u64) -> Vec<f64> {
    let dims = s.parameters.len();
    let r = s.replicate_count();
    match s.method {
        // Subset simulation and importance sampling choose their own points; a sample index
        // of theirs (a replay) is a plain Monte Carlo draw.
        Method::MonteCarlo | Method::Subset | Method::Importance => {
            let mut stream = SampleStream::new(s.seed, index);
            (0..dims).map(|_| stream.uniform()).collect()
        }
        Method::Sobol if dims > 0 => SobolPlan::scrambled(dims, s.seed, index % r).point(index / r),
        Method::Lhs => LatinPlan::new(s.samples / r, dims, s.seed, index % r).point(index / r),
        Method::Sobol => Vec::new(),
    }
}

/// The system and initial state of a sample with drawn `values` (unvaried fields nominal).
pub(super) fn apply(
    s: &DispersionSettings,
    system: &SystemParams,
    initial: &InitialState,
    values: &[f64],
) -> (SystemParams, InitialState) {
    let (mut sys, mut init) = (*system, *initial);
    sys.tether.tension = s.tension;
    for ((param, _), v) in s.parameters.0.iter().zip(values) {
        if let Dispersible::System(p) = param {
            p.set(&mut sys, &mut init, *v);
        }
    }
    (sys, init)
}

/// The law of sample `index` with drawn `values`: `law` itself, or for a `tension_feedback`
/// law a copy with the drawn fields of the law set and the sample's own sensor-noise seed,
/// [`noise_seed`]`(seed, index)` — a function of the dispersion's seed and the index alone,
/// so a sample's noise depends on neither threads nor shards, and the replay of a sample
/// (this law in a `simulate` config) runs it again exactly.
pub fn sample_law<'a>(
    s: &DispersionSettings,
    law: &'a LawSpec,
    index: u64,
    values: &[f64],
) -> Cow<'a, LawSpec> {
    let LawSpec::TensionFeedback { reference, options } = law else {
        return Cow::Borrowed(law);
    };
    let mut options = options.clone();
    options.seed = noise_seed(s.seed, index);
    for ((param, _), v) in s.parameters.0.iter().zip(values) {
        if let Dispersible::Law(p) = param {
            p.set(&mut options, *v);
        }
    }
    Cow::Owned(LawSpec::TensionFeedback {
        reference: reference.clone(),
        options,
    })
}

/// How a sample's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The bodies docked (the docking speed and tension may still exceed their limits).
    Docked,
    /// They collided before docking (the run stops there).
    Collision,
    /// The manoeuvre ended (length floor) without docking.
    NoDocking,
    /// The sample could not be simulated (its law could not be built, or the integration
    /// failed); the message is kept.
    Error,
}

impl Mode {
    /// The key of this mode's margin in [`Margins`] (`error` and `any` have none; their own
    /// names are returned).
    pub fn margin_key(self) -> &'static str {
        match self {
            Mode::Collision => "collision_clearance_m",
            Mode::NoDocking => "no_docking_m",
            Mode::DockingSpeed => "docking_speed_mps",
            Mode::PeakTension => "peak_tension_n",
            Mode::Error => "error",
            Mode::Any => "any",
        }
    }
}

/// A sample's continuous margin to each failure mode, g ≤ 0 exactly when it fails in that mode
/// (docs/dispersion.md, "Margins"). A mode a run cannot decide has none: no docking for a
/// collision (the run stopped before), docking speed without docking, a limit not set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Margins {
    /// Collision (m): the least separation x1 − x2 before docking; for a collision, how far
    /// past contact the separation goes (≤ 0). At most the docking radius for a docked sample,
    /// so flat on the safe side: the limit state of the collision mode is
    /// [`Self::collision_clearance_m`].
    pub collision_m: f64,
    /// Collision (m), the mode's limit state g: the least separation before the final
    /// approach ([`tether_sim::Summary::clearance_m`]: up to the last minimum of the
    /// separation while slack, the dip the thrust turns the bodies round from); for a
    /// collision, `collision_m`. It varies with the draws on the safe side, where
    /// `collision_m` is the docking radius.
    pub collision_clearance_m: f64,
    /// No docking (m): docked, the length L left above the length floor at docking (> 0);
    /// ended at the floor, r − |x1 − x2| there (< 0: how far outside the docking radius r).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_docking_m: Option<f64>,
    /// Docking speed (m/s): the limit minus the docking speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub docking_speed_mps: Option<f64>,
    /// Peak tension (N): the limit minus the peak tension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_tension_n: Option<f64>,
}

impl Margins {
    /// The margins of a run with summary `m`, made with `set`, under `req`.
    fn of_run(m: &Summary, set: &SimSettings, req: &DispersionRequirements) -> Self {
        let fin = &m.final_state;
        let ((collision_m, collision_clearance_m), no_docking_m) = match m.end_reason {
            // A grazing contact whose located dip stays a rounding error above zero counts
            // as zero: the run did collide.
            EndReason::Collision => {
                let g = m.least_separation_m.min(0.0);
                ((g, g), None)
            }
            EndReason::Docking => (
                (m.least_separation_m, m.clearance_m),
                Some(fin.length_m - set.length_floor_m),
            ),
            EndReason::LengthFloor => (
                (m.least_separation_m, m.clearance_m),
                Some(set.docking_radius_m - (fin.tug_position_m - fin.debris_position_m).abs()),
            ),
            // A feedback run that reached its time limit did not dock: at most zero, by how
            // far the bodies were from the docking radius.
            EndReason::TimeLimit => (
                (m.least_separation_m, m.clearance_m),
                Some(
                    (set.docking_radius_m - (fin.tug_position_m - fin.debris_position_m).abs())
                        .min(0.0),
                ),
            ),
        };
        Self {
            collision_m,
            collision_clearance_m,
            no_docking_m,
            docking_speed_mps: m
                .docking
                .zip(req.max_docking_speed_mps)
                .map(|(d, lim)| lim - d.relative_speed_mps),
            peak_tension_n: req.max_peak_tension_n.map(|lim| lim - m.peak_tension_n),
        }
    }

    /// The margin to `mode`, if this sample has one (none for `error` and `any`).
    pub fn of(&self, mode: Mode) -> Option<f64> {
        match mode {
            Mode::Collision => Some(self.collision_clearance_m),
            Mode::NoDocking => self.no_docking_m,
            Mode::DockingSpeed => self.docking_speed_mps,
            Mode::PeakTension => self.peak_tension_n,
            Mode::Error | Mode::Any => None,
        }
    }
}

/// What is wrong with a record's margins ([`SampleRecord::margin_disagreement`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MarginFault {
    /// A sample that ran has none.
    Missing,
    /// The margin of this key in [`Margins`] disagrees with the record's failure in its mode.
    Disagrees(&'static str),
}

/// One sample's scalars: what was drawn and how its run went (no trajectory).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SampleRecord {
    /// Sample index i (its random stream).
    pub index: u64,
    /// The drawn values, in the order of the parameters.
    pub values: Vec<f64>,
    /// How the run ended.
    pub outcome: Outcome,
    /// Largest tension over the run (N); `null` for an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_tension_n: Option<f64>,
    /// Docking time (s), when docked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub docking_time_s: Option<f64>,
    /// Relative speed at docking (m/s), when docked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub docking_speed_mps: Option<f64>,
    /// Time of the collision (s), when collided.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision_time_s: Option<f64>,
    /// The error message, for an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The margin to each failure mode; `null` for an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margins: Option<Margins>,
}

impl SampleRecord {
    /// Whether this sample fails in `mode` under `req` (for [`Mode::Any`]: in any mode).
    pub fn fails(&self, mode: Mode, req: &DispersionRequirements) -> bool {
        match mode {
            Mode::Collision => self.outcome == Outcome::Collision,
            Mode::NoDocking => self.outcome == Outcome::NoDocking,
            Mode::DockingSpeed => matches!(
                (self.docking_speed_mps, req.max_docking_speed_mps),
                (Some(v), Some(lim)) if v > lim
            ),
            Mode::PeakTension => matches!(
                (self.peak_tension_n, req.max_peak_tension_n),
                (Some(v), Some(lim)) if v > lim
            ),
            Mode::Error => self.outcome == Outcome::Error,
            Mode::Any => Mode::ALL[..5].iter().any(|m| self.fails(*m, req)),
        }
    }

    /// The first margin that disagrees with the record's failure in its mode (a margin ≤ 0 for
    /// a mode it passes, > 0 for one it fails, or one missing where the run decides the mode):
    /// both collision margins, then each other mode's; `None` when they all agree. At a limit
    /// exactly (a margin of 0) the sample passes, as [`Self::fails`] says, so 0 agrees either
    /// way.
    pub fn margin_disagreement(&self, req: &DispersionRequirements) -> Option<MarginFault> {
        let Some(g) = self.margins else {
            return (self.outcome != Outcome::Error).then_some(MarginFault::Missing);
        };
        let least = ("collision_m", Mode::Collision, Some(g.collision_m));
        std::iter::once(least)
            .chain(Mode::ALL[..4].iter().map(|&m| (m.margin_key(), m, g.of(m))))
            .find(|&(_, mode, value)| {
                let fails = self.fails(mode, req);
                match value {
                    Some(v) => !v.is_finite() || (fails && v > 0.0) || (!fails && v < 0.0),
                    None => fails,
                }
            })
            .map(|(key, _, _)| MarginFault::Disagrees(key))
    }

    /// The failure modes of this sample (without `any`).
    pub fn failures(&self, req: &DispersionRequirements) -> Vec<Mode> {
        Mode::ALL[..5]
            .iter()
            .copied()
            .filter(|m| self.fails(*m, req))
            .collect()
    }
}

/// The inputs every sample shares.
pub(super) struct Context<'a> {
    pub(super) s: &'a DispersionSettings,
    pub(super) system: &'a SystemParams,
    pub(super) initial: &'a InitialState,
    pub(super) law: &'a LawSpec,
}

impl Context<'_> {
    pub(super) fn run(&self, index: u64) -> SampleRecord {
        self.run_values(index, draw(self.s, index))
    }

    /// The record of a sample with the given drawn `values` (the rare-event methods choose
    /// their points themselves).
    pub(super) fn run_values(&self, index: u64, values: Vec<f64>) -> SampleRecord {
        let (sys, init) = apply(self.s, self.system, self.initial, &values);
        let law = sample_law(self.s, self.law, index, &values);
        let mut rec = SampleRecord {
            index,
            values,
            outcome: Outcome::Error,
            peak_tension_n: None,
            docking_time_s: None,
            docking_speed_mps: None,
            collision_time_s: None,
            error: None,
            margins: None,
        };
        // No output samples: a record keeps only the summary, which does not depend on them
        // (a replay with them reproduces it).
        let set = SimSettings {
            output_samples: false,
            ..self.s.sample_settings(sys.duration_s)
        };
        let run = LengthLaw::build(&law, &self.system.plan_for(&sys), &init)
            .and_then(|law| simulate(&sys, &law, &init, &set));
        match run {
            Err(e) => rec.error = Some(e.to_string()),
            Ok(r) => {
                let m = &r.summary;
                rec.peak_tension_n = Some(m.peak_tension_n);
                rec.collision_time_s = m.first_collision_s;
                rec.docking_time_s = m.docking.map(|d| d.time_s);
                rec.docking_speed_mps = m.docking.map(|d| d.relative_speed_mps);
                rec.margins = Some(Margins::of_run(m, &set, &self.s.requirements));
                rec.outcome = match m.end_reason {
                    EndReason::Docking => Outcome::Docked,
                    EndReason::Collision => Outcome::Collision,
                    EndReason::LengthFloor | EndReason::TimeLimit => Outcome::NoDocking,
                };
            }
        }
        rec
    }
}
