//! One sample: the values it draws, its system and initial state, its run, and its record
//! with the failure modes it shows.

use super::settings::{DispersionRequirements, DispersionSettings, Method};
use crate::distribution::SampleStream;
use crate::rare::{LatinPlan, SobolPlan};
use serde::{Deserialize, Serialize};
use tether_sim::{simulate, EndReason, InitialState, LawSpec, LengthLaw, SystemParams};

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
        Method::MonteCarlo => {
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
        param.set(&mut sys, &mut init, *v);
    }
    (sys, init)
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

/// A failure mode of a sample, or `any` (at least one) in a summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// A collision before docking.
    Collision,
    /// No docking within the manoeuvre.
    NoDocking,
    /// Docked faster than `max_docking_speed_mps`.
    DockingSpeed,
    /// Peak tension over `max_peak_tension_n`.
    PeakTension,
    /// The sample could not be simulated.
    Error,
    /// Any of the above.
    Any,
}

impl Mode {
    /// The modes of a summary, in its order (`any` last).
    pub const ALL: [Mode; 6] = [
        Mode::Collision,
        Mode::NoDocking,
        Mode::DockingSpeed,
        Mode::PeakTension,
        Mode::Error,
        Mode::Any,
    ];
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
        let values = draw(self.s, index);
        let (sys, init) = apply(self.s, self.system, self.initial, &values);
        let mut rec = SampleRecord {
            index,
            values,
            outcome: Outcome::Error,
            peak_tension_n: None,
            docking_time_s: None,
            docking_speed_mps: None,
            collision_time_s: None,
            error: None,
        };
        let run = LengthLaw::build(self.law, &sys, &init).and_then(|law| {
            let set = self.s.sample_settings(sys.duration_s);
            simulate(&sys, &law, &init, &set)
        });
        match run {
            Err(e) => rec.error = Some(e.to_string()),
            Ok(r) => {
                let m = &r.summary;
                rec.peak_tension_n = Some(m.peak_tension_n);
                rec.collision_time_s = m.first_collision_s;
                rec.docking_time_s = m.docking.map(|d| d.time_s);
                rec.docking_speed_mps = m.docking.map(|d| d.relative_speed_mps);
                rec.outcome = match m.end_reason {
                    EndReason::Docking => Outcome::Docked,
                    EndReason::Collision => Outcome::Collision,
                    EndReason::LengthFloor => Outcome::NoDocking,
                };
            }
        }
        rec
    }
}
