//! The `dispersion` section of a config and its validation against the parameter registry.

use super::mode::Mode;
use super::parameters::{check_parameter, Parameters};
use crate::distribution::Distribution;
use crate::error::{OptimError, Result};
use crate::rare::{ImportanceSettings, SubsetSettings, MAX_SENSITIVITY_SAMPLES, MAX_SOBOL_DIMS};
use crate::validate::num;
use serde::{Deserialize, Serialize};
use tether_sim::settings::MIN_STEP_S;
use tether_sim::{
    Dispersible, FieldPath, InitialState, Integrator, LawParam, LawSpec, Model, Param, SimSettings,
    StopAt, SystemParams, TensionForm,
};

/// Most samples one dispersion may have. A result keeps one record per sample — 128 bytes
/// plus 8 bytes per parameter on the heap, about 180 bytes with four parameters — and its JSON
/// file about 200 bytes a sample, so 10⁷ samples are about 1.8 GB in memory and 2 GB on disk,
/// twice that in memory while a merge holds the shards and their union: the most one machine
/// (24 GiB here) should be asked to merge. At 10⁷ samples a Clopper–Pearson interval already
/// resolves failure probabilities of 10⁻⁶, the scale of a mission's collision budget.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Most trajectory samples the replay of one dispersion sample holds (a sample itself runs
/// without output samples): about 1 MB. Up to t_k = 1000 s the output interval stays the
/// default 0.1 s.
pub const MAX_SAMPLE_OUTPUTS: f64 = 1e4;

/// The randomisations of a `sobol` or `lhs` plan when `replicates` is not given.
pub const DEFAULT_REPLICATES: u64 = 10;

/// Most independent randomisations of a `sobol` or `lhs` plan.
pub const MAX_REPLICATES: u64 = 1000;

/// How the samples' uniform numbers are placed (see `docs/dispersion.md`, "Sampling plans").
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Independent draws: sample i takes the uniforms of its stream (seed, i); exact
    /// Clopper–Pearson intervals.
    #[default]
    MonteCarlo,
    /// Scrambled Sobol points (Joe–Kuo directions, Matoušek's linear scrambling and a digital
    /// shift): sample i is point ⌊i/R⌋ of scramble i mod R; the interval is Student's t over
    /// the R scrambles' estimates.
    Sobol,
    /// Latin hypercubes: sample i is point ⌊i/R⌋ of design i mod R, each design of
    /// samples/R points; the interval is Student's t over the R designs' estimates.
    Lhs,
    /// Subset simulation in the standard-normal space of the draws (settings in `subset`);
    /// `samples` is not used. Runs level by level: it does not shard.
    Subset,
    /// Cross-entropy importance sampling in the standard-normal space of the draws (settings
    /// in `importance`); `samples` is not used.
    Importance,
}

impl Method {
    /// Whether the method estimates in the standard-normal space with the samples' margins
    /// (subset simulation, importance sampling) rather than placing `samples` points.
    pub fn is_rare_event(self) -> bool {
        matches!(self, Method::Subset | Method::Importance)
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
    /// How the samples are placed: `monte_carlo` (default), `sobol` or `lhs`.
    pub method: Method,
    /// Independent randomisations R of a `sobol` or `lhs` plan, default 10 (2 to
    /// [`MAX_REPLICATES`], dividing `samples`); `null` for `monte_carlo`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replicates: Option<u64>,
    /// Subset simulation's settings (method `subset` only; defaults as
    /// [`SubsetSettings::default`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subset: Option<SubsetSettings>,
    /// Importance sampling's settings (method `importance` only; defaults as
    /// [`ImportanceSettings::default`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub importance: Option<ImportanceSettings>,
    /// The failure modes a `subset` or `importance` run estimates, each with its own run;
    /// default `null`: collision, no docking, the modes whose limits are set, and any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rare_modes: Option<Vec<Mode>>,
    /// Variance-based sensitivity indices computed beside a whole run of samples (methods
    /// `monte_carlo`, `sobol`, `lhs`); default `null`: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivityRequest>,
}

/// How sensitivity indices are estimated: only `sobol` so far.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SensitivityMethod {
    /// First-order and total Sobol indices: Saltelli's design, Saltelli's and Jansen's
    /// estimators, bootstrap percentile intervals.
    Sobol,
}

/// `dispersion.sensitivity`: which indices, from how many rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensitivityRequest {
    /// `sobol`.
    pub method: SensitivityMethod,
    /// Rows N of the design, 10 to 10⁶, with N (d + 2) runs at most [`MAX_SAMPLES`].
    pub samples: u64,
}

impl SensitivityRequest {
    /// The model runs N (d + 2) of the design over `dims` parameters.
    pub fn runs(&self, dims: usize) -> u64 {
        self.samples.saturating_mul(dims as u64 + 2)
    }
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
            method: Method::MonteCarlo,
            replicates: None,
            subset: None,
            importance: None,
            rare_modes: None,
            sensitivity: None,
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
    /// Checks the settings against the nominal system, law and initial state. Setting errors
    /// ([`OptimError::InvalidSetting`]) name the path inside the section
    /// (`parameters.thrust_n.normal.std`, `samples`, …); errors of the nominal system or state
    /// ([`OptimError::Sim`]) carry full config paths (`system.…`, `initial_state.…`), as
    /// `LengthLaw::build`'s do.
    ///
    /// Besides each distribution's own numbers, every value a distribution can draw must be
    /// valid for its field: masses, L0 and t_k > 0 (a lognormal qualifies; a normal must be
    /// truncated with `min` > 0), EA and C >= 0, every reachable draw
    /// ([`Distribution::reachable`]) inside the field's registry range ([`Param::range`]),
    /// and every tug position above every debris position. The docking radius must be below
    /// every L0 that can be drawn, and the rigid model takes neither a drawn capture state nor
    /// a drawn L0. A field of a feedback law ([`tether_sim::LawParam`]) is drawn only with a
    /// `tension_feedback` law, and its gains only when they are not scheduled. A distribution
    /// that could draw an invalid value is rejected here, so no sample is ever invalid by
    /// construction.
    pub fn validate(
        &self,
        system: &SystemParams,
        law: &LawSpec,
        initial: &InitialState,
    ) -> Result<()> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(OptimError::invalid(
                "samples",
                self.samples,
                "must be in 1..=10000000",
            ));
        }
        self.check_integrator()?;
        self.check_requirements()?;
        self.check_method()?;
        self.check_sensitivity()?;
        system.validate().map_err(|e| e.within("system"))?;
        initial.validate().map_err(|e| e.within("initial_state"))?;
        for (param, dist) in &self.parameters.0 {
            check_parameter(*param, dist)?;
        }
        self.check_law(law)?;
        self.check_order(system, initial)?;
        self.check_docking(system, initial)?;
        self.check_model()
    }

    /// The modes a `subset` or `importance` run estimates (see `rare_modes`).
    pub fn rare_event_modes(&self) -> Vec<Mode> {
        self.rare_modes.clone().unwrap_or_else(|| {
            let mut m = vec![Mode::Collision, Mode::NoDocking];
            if self.requirements.max_docking_speed_mps.is_some() {
                m.push(Mode::DockingSpeed);
            }
            if self.requirements.max_peak_tension_n.is_some() {
                m.push(Mode::PeakTension);
            }
            m.push(Mode::Any);
            m
        })
    }

    /// R, the randomisations of the plan (1 for `monte_carlo`, whose samples are all
    /// independent).
    pub fn replicate_count(&self) -> u64 {
        match self.method {
            Method::MonteCarlo | Method::Subset | Method::Importance => 1,
            Method::Sobol | Method::Lhs => self.replicates.unwrap_or(DEFAULT_REPLICATES),
        }
    }

    /// `sensitivity`: a whole run of samples with at least one parameter, N in range, at most
    /// [`MAX_SAMPLES`] runs.
    fn check_sensitivity(&self) -> Result<()> {
        let Some(req) = &self.sensitivity else {
            return Ok(());
        };
        if self.method.is_rare_event() {
            return Err(OptimError::invalid(
                "sensitivity",
                "{…}",
                "goes with a run of samples (method monte_carlo, sobol or lhs), not with a \
                 rare-event method; remove it",
            ));
        }
        if self.parameters.is_empty() {
            return Err(OptimError::invalid(
                "sensitivity",
                "{…}",
                "needs at least one uncertain parameter",
            ));
        }
        if req.samples < 10 || req.samples > MAX_SENSITIVITY_SAMPLES {
            return Err(OptimError::invalid(
                "sensitivity.samples",
                req.samples,
                format!("must be in [10, {MAX_SENSITIVITY_SAMPLES}]"),
            ));
        }
        let runs = req.runs(self.parameters.len());
        if runs > MAX_SAMPLES {
            return Err(OptimError::invalid(
                "sensitivity.samples",
                req.samples,
                format!(
                    "gives N (d + 2) = {runs} runs with {} parameters; at most {MAX_SAMPLES}",
                    self.parameters.len()
                ),
            ));
        }
        Ok(())
    }

    fn check_method(&self) -> Result<()> {
        if self.subset.is_some() && self.method != Method::Subset {
            return Err(OptimError::invalid(
                "subset",
                "{…}",
                "applies to method subset only; remove it or set method \"subset\"",
            ));
        }
        if self.importance.is_some() && self.method != Method::Importance {
            return Err(OptimError::invalid(
                "importance",
                "{…}",
                "applies to method importance only; remove it or set method \"importance\"",
            ));
        }
        if self.method.is_rare_event() {
            if let Some(r) = self.replicates {
                return Err(OptimError::invalid(
                    "replicates",
                    r,
                    "applies to method sobol or lhs only; remove it",
                ));
            }
            if self.parameters.is_empty() {
                return Err(OptimError::invalid(
                    "parameters",
                    "{}",
                    "method subset or importance needs at least one uncertain parameter",
                ));
            }
            if let Some(v) = self
                .parameters
                .0
                .iter()
                .find(|(_, d)| matches!(d, Distribution::Values(_)))
            {
                return Err(OptimError::invalid(
                    FieldPath::from("parameters").key(v.0.name()),
                    "values",
                    "method subset or importance needs continuous distributions (a list of \
                     values has no standard-normal image to move in)",
                ));
            }
            if let Some(modes) = &self.rare_modes {
                for (k, m) in modes.iter().enumerate() {
                    let unset = match m {
                        Mode::Error => true,
                        Mode::DockingSpeed => self.requirements.max_docking_speed_mps.is_none(),
                        Mode::PeakTension => self.requirements.max_peak_tension_n.is_none(),
                        _ => false,
                    };
                    if unset {
                        return Err(OptimError::invalid(
                            FieldPath::from("rare_modes").index(k),
                            format!("{m:?}"),
                            "must be a mode with a margin: collision, no_docking, any, or \
                             docking_speed / peak_tension with their limit set",
                        ));
                    }
                }
                if modes.is_empty() {
                    return Err(OptimError::invalid("rare_modes", "[]", "must not be empty"));
                }
            }
            if let Some(s) = &self.subset {
                s.validate().map_err(|e| e.within("subset"))?;
            }
            if let Some(s) = &self.importance {
                s.validate().map_err(|e| e.within("importance"))?;
            }
            return Ok(());
        }
        if self.method == Method::MonteCarlo {
            if let Some(r) = self.replicates {
                return Err(OptimError::invalid(
                    "replicates",
                    r,
                    "applies to method sobol or lhs only (monte_carlo samples are all \
                     independent); remove it",
                ));
            }
            return Ok(());
        }
        let r = self.replicate_count();
        if !(2..=MAX_REPLICATES).contains(&r) {
            return Err(OptimError::invalid(
                "replicates",
                r,
                format!("must be in [2, {MAX_REPLICATES}]"),
            ));
        }
        if self.samples % r != 0 || self.samples / r < 2 {
            return Err(OptimError::invalid(
                "samples",
                self.samples,
                format!(
                    "must be a multiple of replicates ({r}) with at least 2 samples per \
                     replicate"
                ),
            ));
        }
        if self.parameters.len() > MAX_SOBOL_DIMS {
            return Err(OptimError::invalid(
                "parameters",
                self.parameters.len(),
                format!("method sobol takes at most {MAX_SOBOL_DIMS} parameters"),
            ));
        }
        Ok(())
    }

    fn check_integrator(&self) -> Result<()> {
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
        let floor = |key: &str, v: f64| {
            if v < MIN_STEP_S {
                Err(OptimError::invalid(
                    key,
                    v,
                    format!("must be >= {MIN_STEP_S:e} s (MIN_STEP_S)"),
                ))
            } else {
                Ok(())
            }
        };
        floor("integrator.step_s", ig.step_s)?;
        if let Some(m) = ig.max_step_s {
            positive_setting("integrator.max_step_s", m)?;
            floor("integrator.max_step_s", m)?;
        }
        Ok(())
    }

    fn check_requirements(&self) -> Result<()> {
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
        Ok(())
    }

    /// Every tug position above every debris position.
    fn check_order(&self, system: &SystemParams, initial: &InitialState) -> Result<()> {
        let (tug_lo, _) = self.support(Param::TugPosition, system, initial);
        let (_, debris_hi) = self.support(Param::DebrisPosition, system, initial);
        // A lognormal's support (0, ∞) is open at 0: it may touch a debris position of 0.
        let open = matches!(
            self.parameters.get(Param::TugPosition),
            Some(Distribution::Lognormal(_))
        ) && tug_lo == debris_hi;
        if tug_lo <= debris_hi && !open {
            let param = if self.parameters.get(Param::TugPosition).is_some() {
                Param::TugPosition
            } else {
                Param::DebrisPosition
            };
            return Err(OptimError::invalid(
                FieldPath::from("parameters").key(param.name()),
                format!("tug from {tug_lo}, debris up to {debris_hi}"),
                "every tug position must exceed every debris position (the tug leads); \
                 bound the supports (truncate a normal with min/max)",
            ));
        }
        Ok(())
    }

    /// The docking radius below every L0 that can be drawn (a larger one docks at t = 0).
    fn check_docking(&self, system: &SystemParams, initial: &InitialState) -> Result<()> {
        let (l0_lo, _) = self.reachable(Param::InitialLength, system, initial);
        let r = self.requirements.docking_radius_m;
        if r >= l0_lo {
            return Err(OptimError::invalid(
                "requirements.docking_radius_m",
                num(r),
                format!(
                    "must be below every initial_length_m a sample can have (down to {} m): \
                     the bodies would dock before the manoeuvre starts",
                    num(l0_lo)
                ),
            ));
        }
        Ok(())
    }

    /// The rigid model fixes x1(0) − x2(0) = L0 and equal velocities: none of them may be drawn.
    fn check_model(&self) -> Result<()> {
        if self.model != Model::Rigid {
            return Ok(());
        }
        let fixed = [
            Param::InitialLength,
            Param::TugPosition,
            Param::DebrisPosition,
            Param::TugVelocity,
            Param::DebrisVelocity,
        ];
        let drawn = |p: &Dispersible| p.system().is_some_and(|p| fixed.contains(&p));
        if let Some((p, _)) = self.parameters.0.iter().find(|(p, _)| drawn(p)) {
            return Err(OptimError::invalid(
                FieldPath::from("parameters").key(p.name()),
                format!("{:?}", p.name()),
                "cannot be drawn with model rigid (it needs x1(0) − x2(0) = L0 and equal \
                 velocities); remove it or use model viscoelastic",
            ));
        }
        Ok(())
    }

    /// A drawn field of the law needs a `tension_feedback` law, and a drawn gain constant
    /// gains (a schedule's knots would override it after the first knot).
    fn check_law(&self, law: &LawSpec) -> Result<()> {
        for (param, _) in &self.parameters.0 {
            let Some(p) = param.law() else { continue };
            let why = match law.feedback_options() {
                None => format!(
                    "is a field of a tension_feedback law, and the law here is {}; remove it \
                     or disperse a feedback law",
                    law.family_name()
                ),
                Some(o)
                    if matches!(p, LawParam::TensionGain | LawParam::LengthGain)
                        && !o.gains.schedule.is_empty() =>
                {
                    "cannot be drawn for a law whose gains are scheduled (law.gains.schedule \
                     sets them after its first knot); draw it with constant gains"
                        .to_string()
                }
                Some(_) => continue,
            };
            return Err(OptimError::invalid(
                FieldPath::from("parameters").key(p.name()),
                format!("{:?}", p.name()),
                why,
            ));
        }
        // RK4 steps the winch's lag with step_s: every τ a sample can draw must take it.
        if let (Integrator::Rk4, Some(d)) = (
            self.integrator.method,
            self.parameters.get(LawParam::WinchTimeConstant),
        ) {
            let (least, _) = d.reachable();
            let step = self.integrator.step_s;
            if step > 2.5 * least {
                return Err(OptimError::invalid(
                    FieldPath::from("parameters").key(LawParam::WinchTimeConstant.name()),
                    format!("draws from {}", num(least)),
                    format!(
                        "every draw must be >= step_s / 2.5 = {} s for RK4 on the winch's lag \
                         (integrator.step_s = {} s); raise its least value or lower step_s",
                        num(step / 2.5),
                        num(step)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The closed support of `param` over the samples: its distribution's, or its nominal value.
    fn support(&self, param: Param, system: &SystemParams, initial: &InitialState) -> (f64, f64) {
        self.parameters
            .get(param)
            .map(Distribution::support)
            .unwrap_or_else(|| {
                let v = param.get(system, initial);
                (v, v)
            })
    }

    /// The least and largest value of `param` any sample can have (its reachable draws, or
    /// its nominal value).
    pub fn reachable(
        &self,
        param: Param,
        system: &SystemParams,
        initial: &InitialState,
    ) -> (f64, f64) {
        self.parameters
            .get(param)
            .map(Distribution::reachable)
            .unwrap_or_else(|| {
                let v = param.get(system, initial);
                (v, v)
            })
    }

    /// The simulation settings of a sample whose manoeuvre lasts `duration_s`: those of
    /// [`Self::sim_settings`] with the output interval of a default `simulate`, widened for
    /// long manoeuvres so that a replayed sample holds at most [`MAX_SAMPLE_OUTPUTS`]
    /// trajectory samples. A sample itself runs with these settings and `output_samples` off;
    /// the summary does not depend on output samples, so the replay reproduces its record.
    pub fn sample_settings(&self, duration_s: f64) -> SimSettings {
        let step = SimSettings::default().output_step_s;
        self.sim_settings(step.max(duration_s / MAX_SAMPLE_OUTPUTS))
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
