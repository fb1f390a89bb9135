//! How a run is made: the model, the integrator and its tolerances, output and stopping
//! (the `simulation` section of a config), and the limits that keep every run finite.

use crate::error::{positive, Result, SimError};
use crate::params::SystemParams;
use serde::{Deserialize, Serialize};

/// Which tether model to run.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Inextensible tether, in closed form (§II): the separation follows L(t) exactly.
    Rigid,
    /// Viscoelastic tether, eqs. (24)–(28), integrated numerically.
    #[default]
    Viscoelastic,
}

/// Which integrator to use for the viscoelastic model.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classic fixed-step fourth-order Runge–Kutta (the paper's method), step `step_s`.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with dense output, tolerances `rtol`/`atol`.
    #[default]
    Dopri5,
}

/// When a run stops.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum StopAt {
    /// At the first collision, or at docking.
    #[default]
    Collision,
    /// Only at docking (or the length floor): continue through collisions, as the paper's
    /// plots do (the 1-D bodies pass through each other).
    Docking,
}

/// How to run a simulation. Every field has a default; configs may give any subset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// `rigid` or `viscoelastic` (default).
    pub model: Model,
    /// `rk4` or `dopri5` (default).
    pub integrator: Integrator,
    /// Relative tolerance of Dormand–Prince (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance of Dormand–Prince (default 1e-12).
    pub atol: f64,
    /// Fixed step of RK4 (s, default 1e-3).
    pub step_s: f64,
    /// Largest Dormand–Prince step (s); `null` (default) means t_k/100.
    pub max_step_s: Option<f64>,
    /// Interval of the output trajectory (s, default 0.1).
    pub output_step_s: f64,
    /// Whether the trajectory holds samples at `output_step_s` (default `true`). With `false`
    /// it holds only the events, the tension extremes and the end, and nothing is
    /// interpolated for output: the summary is the same either way (no extremum is taken
    /// at output samples), so a run that needs only the summary (a dispersion sample) sets it.
    pub output_samples: bool,
    /// Docking radius (m, default 0.05): the bodies dock when their separation and the
    /// commanded length are both within it.
    pub docking_radius_m: f64,
    /// Length floor (m, default 1e-3): a run that has not docked ends when L falls to it,
    /// rather than integrating into the 1/L singularity at t_k. Must be below the docking radius.
    pub length_floor_m: f64,
    /// `collision` (default: stop at the first collision) or `docking` (continue through).
    pub stop_at: StopAt,
    /// Most steps a run may take before it is declared failed (default 10,000,000).
    pub max_steps: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            model: Model::Viscoelastic,
            integrator: Integrator::Dopri5,
            rtol: 1e-9,
            atol: 1e-12,
            step_s: 1e-3,
            max_step_s: None,
            output_step_s: 0.1,
            output_samples: true,
            docking_radius_m: 0.05,
            length_floor_m: 1e-3,
            stop_at: StopAt::Collision,
            max_steps: 10_000_000,
        }
    }
}

impl SimSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("rtol", self.rtol)?;
        if self.rtol >= 1.0 {
            return Err(SimError::invalid("rtol", self.rtol, "must be < 1"));
        }
        positive("atol", self.atol)?;
        positive("step_s", self.step_s)?;
        if self.step_s < MIN_STEP_S {
            return Err(SimError::invalid(
                "step_s",
                self.step_s,
                "must be >= 1e-9 s (MIN_STEP_S)",
            ));
        }
        if let Some(m) = self.max_step_s {
            positive("max_step_s", m)?;
            if m < MIN_STEP_S {
                return Err(SimError::invalid(
                    "max_step_s",
                    m,
                    "must be >= 1e-9 s (MIN_STEP_S)",
                ));
            }
        }
        positive("output_step_s", self.output_step_s)?;
        positive("docking_radius_m", self.docking_radius_m)?;
        positive("length_floor_m", self.length_floor_m)?;
        if self.length_floor_m >= self.docking_radius_m {
            return Err(SimError::invalid(
                "length_floor_m",
                self.length_floor_m,
                "must be below docking_radius_m",
            ));
        }
        if self.max_steps == 0 {
            return Err(SimError::invalid("max_steps", 0.0, "must be > 0"));
        }
        if self.max_steps > MAX_STEPS {
            return Err(SimError::invalid(
                "max_steps",
                self.max_steps as f64,
                "must be <= 1e9 (MAX_STEPS)",
            ));
        }
        Ok(())
    }

    /// [`Self::validate`], then the checks that need the system and the law's duration
    /// `duration_s` (t_k, or longer for a winch-limited feedforward law), made before anything
    /// is allocated or integrated:
    ///
    /// - `docking_radius_m` below the initial length L0 (at or above it the docking condition
    ///   holds from the start and the run would be a docking at t = 0, not a manoeuvre);
    /// - with `output_samples`, `output_step_s` giving at most [`MAX_OUTPUT_SAMPLES`] samples
    ///   over `duration_s`;
    /// - for RK4 on the viscoelastic model, `duration_s / step_s` at most `max_steps`.
    ///
    /// Fields are named relative to the settings (`docking_radius_m`, …).
    ///
    /// ```
    /// use tether_sim::{SimSettings, SystemParams};
    /// let p = SystemParams::table1();
    /// let set = SimSettings { docking_radius_m: 25.0, ..SimSettings::default() };
    /// let e = set.validate_for(&p, p.duration_s).unwrap_err();
    /// assert_eq!(e.field().unwrap().to_string(), "docking_radius_m");
    /// ```
    pub fn validate_for(&self, system: &SystemParams, duration_s: f64) -> Result<()> {
        self.validate()?;
        if self.docking_radius_m >= system.initial_length_m {
            return Err(SimError::invalid(
                "docking_radius_m",
                self.docking_radius_m,
                "must be below the system's initial_length_m (the bodies would dock at once)",
            ));
        }
        if self.output_samples && duration_s / self.output_step_s > MAX_OUTPUT_SAMPLES {
            return Err(SimError::invalid(
                "output_step_s",
                self.output_step_s,
                "must give at most 1e7 trajectory samples over the manoeuvre \
                 (duration / output_step_s <= MAX_OUTPUT_SAMPLES)",
            ));
        }
        if self.model == Model::Viscoelastic
            && self.integrator == Integrator::Rk4
            && duration_s / self.step_s > self.max_steps as f64
        {
            return Err(SimError::invalid(
                "step_s",
                self.step_s,
                "must give at most max_steps RK4 steps over the manoeuvre \
                 (duration / step_s <= max_steps)",
            ));
        }
        Ok(())
    }
}

/// Smallest step (s) accepted for `step_s` and `max_step_s`. Below it a manoeuvre of seconds
/// needs more than 10⁹ steps, beyond [`MAX_STEPS`], and the step is close to the resolution of
/// the clock itself: at t = 50 s one ulp of t is 7·10⁻¹⁵ s, so t + h carries h only to about
/// 10⁻⁵ relative, while events are located to 10⁻¹⁰ s ([`crate::events::TIME_TOLERANCE`]).
/// An absolute floor, not one relative to t_k, because it guards the clock, whose resolution
/// is absolute for a given t.
pub const MIN_STEP_S: f64 = 1e-9;

/// Largest `max_steps` accepted: 10⁹ steps, about a minute of RK4 at the measured speed
/// (docs/performance.md), so a run cannot be told to go on for hours.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// Most trajectory samples a run may produce (duration / `output_step_s`): about 1 GB of
/// samples, far beyond any plot or CSV, and a guard against an output step typed too small.
pub const MAX_OUTPUT_SAMPLES: f64 = 1e7;
