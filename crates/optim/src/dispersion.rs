//! The Monte Carlo dispersion of a length law: the `dispersion` settings, [`run_dispersion`]
//! over one shard of the samples (in parallel, reproducible), [`merge`] of shard results and
//! the one [`summarize`] function both go through, [`replay`] of a single sample, and the
//! points of a failure scatter plot. See `docs/dispersion.md`.
//!
//! ```
//! use tether_optim::dispersion::{run_dispersion, summarize, DispersionSettings, Shard};
//! use tether_optim::{distribution::Distribution, Silent};
//! use tether_sim::{InitialState, LawSpec, SystemParams};
//! let mut s = DispersionSettings::default();
//! s.samples = 40;
//! s.parameters.push("tug_position_m", Distribution::Uniform([20.0, 26.0]));
//! let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
//! let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent)?;
//! let summary = summarize(&run);
//! let any = summary.mode(tether_optim::dispersion::Mode::Any);
//! assert!(any.ci95.lower <= any.probability && any.probability <= any.ci95.upper);
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

use crate::distribution::{Distribution, SampleStream};
use crate::error::{OptimError, Result};
use crate::stats::{clopper_pearson, nearest_rank, Interval};
use crate::Observer;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tether_sim::{
    simulate, EndReason, FieldPath, InitialState, Integrator, LawSpec, LengthLaw, Model,
    SimSettings, StopAt, SystemParams, TensionForm,
};

/// Most samples one dispersion may have. A result keeps one record per sample — 128 bytes
/// plus 8 bytes per parameter on the heap, about 180 bytes with four parameters — and its JSON
/// file about 200 bytes a sample, so 10⁷ samples are about 1.8 GB in memory and 2 GB on disk,
/// twice that in memory while a merge holds the shards and their union: the most one machine
/// (24 GiB here) should be asked to merge. At 10⁷ samples a Clopper–Pearson interval already
/// resolves failure probabilities of 10⁻⁶, the scale of a mission's collision budget.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Samples simulated between two checks of [`Observer::cancelled`] and two progress reports.
const CHUNK: usize = 512;

/// A field of the system or of the initial state that a dispersion may vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// `tug_mass_kg`: m1 (kg), > 0.
    TugMass,
    /// `debris_mass_kg`: m2 (kg), > 0.
    DebrisMass,
    /// `thrust_n`: F (N), any sign.
    Thrust,
    /// `initial_length_m`: L0 (m), > 0.
    InitialLength,
    /// `duration_s`: t_k (s), > 0.
    Duration,
    /// `stiffness_n`: EA (N), >= 0.
    Stiffness,
    /// `damping_ns`: C (N·s), >= 0.
    Damping,
    /// `tug_position_m`: x1(0) (m), above every debris position.
    TugPosition,
    /// `debris_position_m`: x2(0) (m), below every tug position.
    DebrisPosition,
    /// `tug_velocity_mps`: ẋ1(0) (m/s), any.
    TugVelocity,
    /// `debris_velocity_mps`: ẋ2(0) (m/s), any.
    DebrisVelocity,
}

impl Field {
    /// Every field, in the order of the system then the initial state.
    pub const ALL: [Field; 11] = [
        Field::TugMass,
        Field::DebrisMass,
        Field::Thrust,
        Field::InitialLength,
        Field::Duration,
        Field::Stiffness,
        Field::Damping,
        Field::TugPosition,
        Field::DebrisPosition,
        Field::TugVelocity,
        Field::DebrisVelocity,
    ];

    /// The config name (`debris_mass_kg`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::TugMass => "tug_mass_kg",
            Self::DebrisMass => "debris_mass_kg",
            Self::Thrust => "thrust_n",
            Self::InitialLength => "initial_length_m",
            Self::Duration => "duration_s",
            Self::Stiffness => "stiffness_n",
            Self::Damping => "damping_ns",
            Self::TugPosition => "tug_position_m",
            Self::DebrisPosition => "debris_position_m",
            Self::TugVelocity => "tug_velocity_mps",
            Self::DebrisVelocity => "debris_velocity_mps",
        }
    }

    /// The field of a config name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Sets this field of the system or the initial state to `v`.
    pub fn apply(self, v: f64, sys: &mut SystemParams, init: &mut InitialState) {
        match self {
            Self::TugMass => sys.tug_mass_kg = v,
            Self::DebrisMass => sys.debris_mass_kg = v,
            Self::Thrust => sys.thrust_n = v,
            Self::InitialLength => sys.initial_length_m = v,
            Self::Duration => sys.duration_s = v,
            Self::Stiffness => sys.tether.stiffness_n = v,
            Self::Damping => sys.tether.damping_ns = v,
            Self::TugPosition => init.tug_position_m = v,
            Self::DebrisPosition => init.debris_position_m = v,
            Self::TugVelocity => init.tug_velocity_mps = v,
            Self::DebrisVelocity => init.debris_velocity_mps = v,
        }
    }

    /// The nominal value of this field.
    pub fn nominal(self, sys: &SystemParams, init: &InitialState) -> f64 {
        match self {
            Self::TugMass => sys.tug_mass_kg,
            Self::DebrisMass => sys.debris_mass_kg,
            Self::Thrust => sys.thrust_n,
            Self::InitialLength => sys.initial_length_m,
            Self::Duration => sys.duration_s,
            Self::Stiffness => sys.tether.stiffness_n,
            Self::Damping => sys.tether.damping_ns,
            Self::TugPosition => init.tug_position_m,
            Self::DebrisPosition => init.debris_position_m,
            Self::TugVelocity => init.tug_velocity_mps,
            Self::DebrisVelocity => init.debris_velocity_mps,
        }
    }

    fn allowed() -> String {
        Self::ALL.map(Self::name).join(", ")
    }
}

/// The uncertain parameters: field name → distribution, in the order written. The order is
/// kept (not a sorted map) because it is the order in which each sample draws its numbers and
/// the order of every per-parameter list in the results. JSON: an object
/// `{"debris_mass_kg": {"uniform": [1500, 2000]}, …}`; a repeated key is an error. Default: empty
/// (every sample is the nominal system).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Parameters(pub Vec<(String, Distribution)>);

impl Parameters {
    /// Appends `name` with its distribution.
    pub fn push(&mut self, name: &str, dist: Distribution) {
        self.0.push((name.to_string(), dist));
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.0.iter().map(|(n, _)| n.clone()).collect()
    }

    /// How many parameters.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Serialize for Parameters {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = ser.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Parameters {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Parameters;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object from field names to distributions")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Parameters, A::Error> {
                let mut out: Vec<(String, Distribution)> = Vec::new();
                while let Some(k) = map.next_key::<String>()? {
                    if out.iter().any(|(n, _)| *n == k) {
                        return Err(serde::de::Error::custom(format!(
                            "parameter `{k}` is given twice"
                        )));
                    }
                    let v = map.next_value::<Distribution>()?;
                    out.push((k, v));
                }
                Ok(Parameters(out))
            }
        }
        de.deserialize_map(Visit)
    }
}

impl schemars::JsonSchema for Parameters {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "DispersionParameters".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        <std::collections::BTreeMap<String, Distribution>>::json_schema(generator)
    }
}

/// The integrator of every sample (defaults as [`SimSettings`]').
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DispersionIntegrator {
    /// `dopri5` (default) or `rk4`.
    pub method: Integrator,
    /// Relative tolerance of Dormand–Prince, default 1e-9.
    pub rtol: f64,
    /// Absolute tolerance of Dormand–Prince, default 1e-12.
    pub atol: f64,
    /// Fixed RK4 step (s), default 1e-3.
    pub step_s: f64,
    /// Largest Dormand–Prince step (s); default `null`: t_k/100.
    pub max_step_s: Option<f64>,
}

impl Default for DispersionIntegrator {
    fn default() -> Self {
        let d = SimSettings::default();
        Self {
            method: d.integrator,
            rtol: d.rtol,
            atol: d.atol,
            step_s: d.step_s,
            max_step_s: d.max_step_s,
        }
    }
}

/// What a sample must meet. A sample fails if it collides, does not dock within the
/// manoeuvre, docks faster than the limit, exceeds the tension limit, or cannot be simulated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DispersionRequirements {
    /// Docking radius (m), default 0.05: the bodies dock when their separation and the
    /// commanded length are both within it. Must exceed the 1 mm length floor.
    pub docking_radius_m: f64,
    /// Largest relative speed at docking (m/s), default 0.1; `null`: no limit.
    pub max_docking_speed_mps: Option<f64>,
    /// Largest tension over the run (N); default `null`: no limit.
    pub max_peak_tension_n: Option<f64>,
}

impl Default for DispersionRequirements {
    fn default() -> Self {
        Self {
            docking_radius_m: 0.05,
            max_docking_speed_mps: Some(0.1),
            max_peak_tension_n: None,
        }
    }
}

/// The `dispersion` section of a config: how many samples, the seed, the model and the
/// uncertain parameters, and what each sample must meet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DispersionSettings {
    /// Number of samples, default 1000, at most [`MAX_SAMPLES`] (10⁷).
    pub samples: u64,
    /// Seed of every sample's random stream, default 1.
    pub seed: u64,
    /// `viscoelastic` (default) or `rigid`.
    pub model: Model,
    /// Tension form of every sample: `paper` (default) or `no_compression` (the system's
    /// `tether.tension` is replaced by it).
    pub tension: TensionForm,
    /// The integrator, default Dormand–Prince at rtol 1e-9.
    pub integrator: DispersionIntegrator,
    /// The uncertain parameters, default none.
    pub parameters: Parameters,
    /// The requirements, defaults as [`DispersionRequirements`].
    pub requirements: DispersionRequirements,
    /// How many worst samples the summary lists, default 10.
    pub worst: usize,
}

impl Default for DispersionSettings {
    fn default() -> Self {
        Self {
            samples: 1000,
            seed: 1,
            model: Model::Viscoelastic,
            tension: TensionForm::Paper,
            integrator: DispersionIntegrator::default(),
            parameters: Parameters::default(),
            requirements: DispersionRequirements::default(),
            worst: 10,
        }
    }
}

fn positive_setting(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(OptimError::invalid(field, v, "must be finite and > 0"))
    }
}

impl DispersionSettings {
    /// Checks the settings against the nominal system and initial state. Setting errors
    /// ([`OptimError::InvalidSetting`]) name the path inside the section
    /// (`parameters.thrust_n.normal.std`, `samples`, …); errors of the nominal system or state
    /// ([`OptimError::Sim`]) carry full config paths (`system.…`, `initial_state.…`), as
    /// `LengthLaw::build`'s do.
    ///
    /// Besides each distribution's own numbers, the support of every distribution must be
    /// physically valid for its field: masses, L0 and t_k > 0 (a lognormal qualifies; a normal
    /// must be truncated with `min` > 0), EA and C >= 0, and every tug position above every
    /// debris position. A distribution that could draw an invalid value is rejected here, so
    /// no sample is ever invalid by construction.
    pub fn validate(&self, system: &SystemParams, initial: &InitialState) -> Result<()> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(OptimError::invalid(
                "samples",
                self.samples,
                "must be in 1..=10000000",
            ));
        }
        let ig = &self.integrator;
        positive_setting("integrator.rtol", ig.rtol)?;
        if ig.rtol >= 1.0 {
            return Err(OptimError::invalid(
                "integrator.rtol",
                ig.rtol,
                "must be < 1",
            ));
        }
        positive_setting("integrator.atol", ig.atol)?;
        positive_setting("integrator.step_s", ig.step_s)?;
        if let Some(m) = ig.max_step_s {
            positive_setting("integrator.max_step_s", m)?;
        }
        let rq = &self.requirements;
        positive_setting("requirements.docking_radius_m", rq.docking_radius_m)?;
        let floor = SimSettings::default().length_floor_m;
        if rq.docking_radius_m <= floor {
            return Err(OptimError::invalid(
                "requirements.docking_radius_m",
                rq.docking_radius_m,
                format!("must exceed the length floor ({floor} m)"),
            ));
        }
        if let Some(v) = rq.max_docking_speed_mps {
            if !(v.is_finite() && v >= 0.0) {
                return Err(OptimError::invalid(
                    "requirements.max_docking_speed_mps",
                    v,
                    "must be finite and >= 0",
                ));
            }
        }
        if let Some(v) = rq.max_peak_tension_n {
            if !v.is_finite() {
                return Err(OptimError::invalid(
                    "requirements.max_peak_tension_n",
                    v,
                    "must be finite",
                ));
            }
        }
        system.validate().map_err(|e| e.within("system"))?;
        initial.validate().map_err(|e| e.within("initial_state"))?;
        let base = FieldPath::from("parameters");
        let mut seen: Vec<Field> = Vec::new();
        for (name, dist) in &self.parameters.0 {
            let path = base.clone().key(name);
            let Some(field) = Field::from_name(name) else {
                return Err(OptimError::invalid(
                    path,
                    format!("{name:?}"),
                    format!(
                        "is not a parameter that can be dispersed; allowed: {}",
                        Field::allowed()
                    ),
                ));
            };
            if seen.contains(&field) {
                return Err(OptimError::invalid(
                    path,
                    format!("{name:?}"),
                    "is given twice",
                ));
            }
            seen.push(field);
            dist.validate(&path)?;
            let (lo, _) = dist.support();
            let lognormal = matches!(dist, Distribution::Lognormal(_));
            let requirement = match field {
                Field::TugMass | Field::DebrisMass | Field::InitialLength | Field::Duration => {
                    (lo <= 0.0 && !lognormal).then_some(
                        "every draw must be > 0: the support reaches <= 0 \
                         (truncate a normal with min > 0, or use a lognormal)",
                    )
                }
                Field::Stiffness | Field::Damping => (lo < 0.0).then_some(
                    "every draw must be >= 0: the support reaches below 0 \
                     (truncate a normal with min >= 0, or use a lognormal)",
                ),
                _ => None,
            };
            if let Some(requirement) = requirement {
                return Err(OptimError::invalid(
                    path,
                    format!("support from {lo}"),
                    requirement,
                ));
            }
        }
        let range = |field: Field| -> (f64, f64) {
            self.dist(field)
                .map(Distribution::support)
                .unwrap_or_else(|| {
                    let v = field.nominal(system, initial);
                    (v, v)
                })
        };
        let (tug_lo, _) = range(Field::TugPosition);
        let (_, debris_hi) = range(Field::DebrisPosition);
        // A lognormal's support (0, ∞) is open at 0: it may touch a debris position of 0.
        let open = matches!(
            self.dist(Field::TugPosition),
            Some(Distribution::Lognormal(_))
        ) && tug_lo == debris_hi;
        if tug_lo <= debris_hi && !open {
            let field = if self.dist(Field::TugPosition).is_some() {
                Field::TugPosition
            } else {
                Field::DebrisPosition
            };
            return Err(OptimError::invalid(
                base.key(field.name()),
                format!("tug from {tug_lo}, debris up to {debris_hi}"),
                "every tug position must exceed every debris position (the tug leads); \
                 bound the supports (truncate a normal with min/max)",
            ));
        }
        Ok(())
    }

    fn dist(&self, field: Field) -> Option<&Distribution> {
        self.parameters
            .0
            .iter()
            .find(|(n, _)| n == field.name())
            .map(|(_, d)| d)
    }

    /// The simulation settings of every sample: the model, the integrator, the docking radius,
    /// stop at the first collision, and one output interval of `output_step_s` (no trajectory
    /// is kept).
    pub fn sim_settings(&self, output_step_s: f64) -> SimSettings {
        SimSettings {
            model: self.model,
            integrator: self.integrator.method,
            rtol: self.integrator.rtol,
            atol: self.integrator.atol,
            step_s: self.integrator.step_s,
            max_step_s: self.integrator.max_step_s,
            output_step_s,
            docking_radius_m: self.requirements.docking_radius_m,
            stop_at: StopAt::Collision,
            ..SimSettings::default()
        }
    }
}

/// The values drawn for sample `index` (one per parameter, in order): each is its
/// distribution's inverse CDF at the next uniform number of the sample's stream
/// ([`SampleStream::new`]`(seed, index)`), so they depend on (seed, index) alone.
pub fn draw(s: &DispersionSettings, index: u64) -> Vec<f64> {
    let mut stream = SampleStream::new(s.seed, index);
    s.parameters
        .0
        .iter()
        .map(|(_, d)| d.quantile(stream.uniform()))
        .collect()
}

/// The system and initial state of a sample with drawn `values` (unvaried fields nominal).
fn apply(
    s: &DispersionSettings,
    system: &SystemParams,
    initial: &InitialState,
    values: &[f64],
) -> (SystemParams, InitialState) {
    let (mut sys, mut init) = (*system, *initial);
    sys.tether.tension = s.tension;
    for ((name, _), v) in s.parameters.0.iter().zip(values) {
        if let Some(f) = Field::from_name(name) {
            f.apply(*v, &mut sys, &mut init);
        }
    }
    (sys, init)
}

/// Sample `index` exactly as a run simulates it: its system (with the dispersion's tension
/// form) and its initial state, to print as a `simulate` config.
pub fn replay(
    system: &SystemParams,
    initial: &InitialState,
    s: &DispersionSettings,
    index: u64,
) -> Result<(SystemParams, InitialState)> {
    s.validate(system, initial)?;
    if index >= s.samples {
        return Err(OptimError::invalid(
            "index",
            index,
            format!("must be < samples ({})", s.samples),
        ));
    }
    Ok(apply(s, system, initial, &draw(s, index)))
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

/// The inputs every sample shares.
struct Context<'a> {
    s: &'a DispersionSettings,
    system: &'a SystemParams,
    initial: &'a InitialState,
    law: &'a LawSpec,
}

impl Context<'_> {
    fn run(&self, index: u64) -> SampleRecord {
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
            // The output interval of a default `simulate`: the run's extrema include its
            // output samples, so a replayed sample reproduces its record exactly.
            let set = self.s.sim_settings(SimSettings::default().output_step_s);
            simulate(&sys, self.s.tension, &law, &init, &set)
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

/// Runs the samples of `shard`: for each index i, draws its values, builds its system, initial
/// state and law (`LengthLaw::build`, any family, rebuilt per sample), simulates it to the
/// first collision or docking, and keeps its scalars. Samples run in parallel (rayon) in chunks
/// of 512, with progress reported and [`Observer::cancelled`] checked between chunks; the
/// records do not depend on the number of threads. A sample that cannot be simulated is
/// recorded as [`Outcome::Error`] with its message; the run goes on.
///
/// Errors: invalid settings (see [`DispersionSettings::validate`]) or shard, a law that cannot
/// be built for the nominal system, and [`OptimError::Cancelled`].
pub fn run_dispersion(
    system: &SystemParams,
    law: &LawSpec,
    initial: &InitialState,
    s: &DispersionSettings,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ShardResult> {
    s.validate(system, initial)?;
    shard.validate()?;
    let (sys0, init0) = apply(s, system, initial, &[]);
    LengthLaw::build(law, &sys0, &init0)?;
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

/// Joins shard results into the complete result (shard `0/1`, records sorted by index).
/// Errors name the shard (`shards[2].settings`, …) when the shards come from different inputs or
/// shard counts, when a shard is missing or repeated, or when the records do not cover every
/// index of `0..samples` exactly once.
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
    let mut samples: Vec<SampleRecord> = shards
        .iter()
        .flat_map(|s| s.samples.iter().cloned())
        .collect();
    samples.sort_by_key(|r| r.index);
    let n = first.settings.samples;
    if samples.len() as u64 != n || samples.iter().zip(0u64..).any(|(r, i)| r.index != i) {
        return Err(OptimError::invalid(
            "shards",
            format!("{} records", samples.len()),
            format!("must cover every sample index 0..{n} exactly once"),
        ));
    }
    Ok(ShardResult {
        settings: first.settings.clone(),
        system: first.system,
        law: first.law.clone(),
        initial: first.initial,
        shard: Shard::WHOLE,
        samples,
    })
}

/// Merges shard results and summarises them: exactly [`summarize`] of [`merge_shards`], hence
/// bit for bit the summary of a single run over all samples.
pub fn merge(shards: &[ShardResult]) -> Result<DispersionSummary> {
    Ok(summarize(&merge_shards(shards)?))
}

/// Count, probability and exact 95 % interval of one failure mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ModeStats {
    /// The mode.
    pub mode: Mode,
    /// Samples failing in it.
    pub count: u64,
    /// count / samples.
    pub probability: f64,
    /// Two-sided 95 % Clopper–Pearson interval of the probability.
    pub ci95: Interval,
}

/// Nearest-rank quantiles of a quantity over the samples that have it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Quantiles {
    /// How many samples have the quantity.
    pub count: u64,
    /// Median.
    pub p50: Option<f64>,
    /// 90th percentile.
    pub p90: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Largest.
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
    /// Its peak tension (N), `null` for an error.
    pub peak_tension_n: Option<f64>,
    /// Its docking speed (m/s), when docked.
    pub docking_speed_mps: Option<f64>,
    /// The error message, for an error.
    pub error: Option<String>,
}

/// The failure rate in each quintile of one parameter's drawn values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Sensitivity {
    /// The parameter.
    pub parameter: String,
    /// [smallest, largest] drawn value in each quintile (`null` for an empty quintile).
    pub ranges: Vec<Option<[f64; 2]>>,
    /// Samples in each quintile.
    pub counts: Vec<u64>,
    /// Failure rate (any mode) in each quintile (`null` for an empty quintile).
    pub failure_rates: Vec<Option<f64>>,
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
            })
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
    let mut counts = vec![0u64; 5];
    let mut fails = vec![0u64; 5];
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
    let failure_rates: Vec<Option<f64>> = counts
        .iter()
        .zip(&fails)
        .map(|(&c, &f)| (c > 0).then(|| f as f64 / c as f64))
        .collect();
    let rates: Vec<f64> = failure_rates.iter().flatten().copied().collect();
    let spread = rates.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - rates.iter().copied().fold(f64::INFINITY, f64::min);
    Sensitivity {
        parameter: name.to_string(),
        ranges,
        counts,
        failure_rates,
        spread: if spread.is_finite() { spread } else { 0.0 },
    }
}

/// Summarises a result: per failure mode and `any` the count, probability and exact 95 %
/// Clopper–Pearson interval; nearest-rank p50/p90/p99/max of peak tension, docking speed and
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
        .map(|&mode| {
            let count = recs.iter().filter(|r| r.fails(mode, req)).count() as u64;
            ModeStats {
                mode,
                count,
                probability: if n > 0 { count as f64 / n as f64 } else { 0.0 },
                // No samples (an empty shard): nothing is known, [0, 1].
                ci95: clopper_pearson(count, n, 0.95).unwrap_or(Interval {
                    lower: 0.0,
                    upper: 1.0,
                }),
            }
        })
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
        parameters: names,
        modes,
        peak_tension_n: Quantiles::of(recs.iter().filter_map(|r| r.peak_tension_n).collect()),
        docking_speed_mps: Quantiles::of(recs.iter().filter_map(|r| r.docking_speed_mps).collect()),
        docking_time_s: Quantiles::of(recs.iter().filter_map(|r| r.docking_time_s).collect()),
        worst,
        sensitivity: sens,
        drivers,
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
