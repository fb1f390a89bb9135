//! Capture scenarios for the viscoelastic tether (issue 4, items 1 and 5): the scenario list,
//! the tension forms, the `optimise` section of a `"model": "viscoelastic"` problem, and
//! [`evaluate`], which simulates a law in every scenario × form (in parallel, collected in input
//! order) and checks the requirements: no collision before docking, docking reached, docking
//! speed, peak tension, taut after a settling time, and the reel limits of the commanded length.
//!
//! ```
//! use tether_optim::scenario::{evaluate, ElasticSettings, Forms};
//! use tether_sim::{LawSpec, SystemParams, TensionForm};
//! let mut s = ElasticSettings::default(); // the paper's cases (29) a–d
//! s.tension = Forms::Many(vec![TensionForm::Paper, TensionForm::NoCompression]);
//! let p = tether_optim::ElasticProblem { system: SystemParams::table1(), settings: s };
//! let out = evaluate(&p, &LawSpec::paper_law8(), &tether_optim::Silent)?; // F = 100 N
//! assert_eq!(out.len(), 8);
//! // Fig. 4d: law (8) at 100 N collides in case d, under either form; a–c dock.
//! assert!(out.iter().all(|o| o.ok == (o.scenario != "d")));
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

use crate::error::{OptimError, Result};
use crate::validate::{count_in, finite, non_negative, num, positive};
use crate::problem::ThrustSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tether_sim::chebyshev;
use tether_sim::FieldPath;
use tether_sim::{
    simulate, EndReason, EventKind, InitialState, Integrator, LawSpec, LengthLaw, Model, SimError,
    SimSettings, StopAt, SystemParams, TensionForm,
};

/// One capture state: where the bodies are and how they move when the tether is attached, and
/// optionally a variation of the tether and the masses. JSON:
/// `{"name": "d", "tug_position_m": 26, "debris_position_m": 0, "tug_velocity_mps": 0,
/// "debris_velocity_mps": 0, "stiffness_n": 5000}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name shown in results and messages (required, unique).
    pub name: String,
    /// x1(0) (m), required: it cannot be guessed.
    pub tug_position_m: f64,
    /// x2(0) (m), default 0.
    #[serde(default)]
    pub debris_position_m: f64,
    /// ẋ1(0) (m/s), default 0.
    #[serde(default)]
    pub tug_velocity_mps: f64,
    /// ẋ2(0) (m/s), default 0.
    #[serde(default)]
    pub debris_velocity_mps: f64,
    /// EA (N) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_n: Option<f64>,
    /// C (N·s) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ns: Option<f64>,
    /// m1 (kg) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tug_mass_kg: Option<f64>,
    /// m2 (kg) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub debris_mass_kg: Option<f64>,
}

impl Scenario {
    /// The paper's cases (29) for initial length `l0`: a, b, c, d with x1(0) = L0, 0.85 L0,
    /// 1.15 L0, 1.3 L0, x2(0) = 0 (the paper prints x1(0) = 0: paper notes, item 5), both at
    /// rest. For Table 1 (L0 = 20 m): 20, 17, 23 and 26 m.
    pub fn paper_cases(l0: f64) -> Vec<Self> {
        [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)]
            .into_iter()
            .map(|(name, factor)| Self::at_rest(name, factor * l0))
            .collect()
    }

    /// A scenario with the tug at `tug_position_m`, the debris at 0, both at rest, and the
    /// system's tether and masses.
    pub fn at_rest(name: &str, tug_position_m: f64) -> Self {
        Self {
            name: name.into(),
            tug_position_m,
            debris_position_m: 0.0,
            tug_velocity_mps: 0.0,
            debris_velocity_mps: 0.0,
            stiffness_n: None,
            damping_ns: None,
            tug_mass_kg: None,
            debris_mass_kg: None,
        }
    }

    /// The capture state.
    pub fn initial_state(&self) -> InitialState {
        InitialState {
            tug_position_m: self.tug_position_m,
            debris_position_m: self.debris_position_m,
            tug_velocity_mps: self.tug_velocity_mps,
            debris_velocity_mps: self.debris_velocity_mps,
        }
    }

    /// The system with this scenario's overrides applied.
    pub fn system(&self, base: &SystemParams) -> SystemParams {
        SystemParams {
            tug_mass_kg: self.tug_mass_kg.unwrap_or(base.tug_mass_kg),
            debris_mass_kg: self.debris_mass_kg.unwrap_or(base.debris_mass_kg),
            tether: tether_sim::Tether {
                stiffness_n: self.stiffness_n.unwrap_or(base.tether.stiffness_n),
                damping_ns: self.damping_ns.unwrap_or(base.tether.damping_ns),
                ..base.tether
            },
            ..*base
        }
    }

    /// Checks the fields; errors name them relative to the scenario (`tug_position_m`).
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(OptimError::invalid(
                "name",
                format!("{:?}", self.name),
                "must not be empty",
            ));
        }
        for (key, v) in [
            ("tug_position_m", self.tug_position_m),
            ("debris_position_m", self.debris_position_m),
            ("tug_velocity_mps", self.tug_velocity_mps),
            ("debris_velocity_mps", self.debris_velocity_mps),
        ] {
            finite(key, v, if key.ends_with("_m") { "m" } else { "m/s" })?;
        }
        if self.tug_position_m <= self.debris_position_m {
            return Err(OptimError::invalid(
                "tug_position_m",
                num(self.tug_position_m),
                format!(
                    "must be > debris_position_m ({} m): the tug leads",
                    num(self.debris_position_m)
                ),
            ));
        }
        for (key, v, unit) in [
            ("stiffness_n", self.stiffness_n, "N"),
            ("damping_ns", self.damping_ns, "N·s"),
        ] {
            if let Some(v) = v {
                non_negative(key, v, unit)?;
            }
        }
        for (key, v) in [
            ("tug_mass_kg", self.tug_mass_kg),
            ("debris_mass_kg", self.debris_mass_kg),
        ] {
            if let Some(v) = v {
                positive(key, v, "kg")?;
            }
        }
        Ok(())
    }

    /// A `tether-sim` error raised while building or running this scenario (index `i`), named
    /// relative to an [`ElasticProblem`]: the simulation's `initial_state.x` and the system
    /// fields this scenario overrides are `settings.scenarios[i].x`; other system fields stay
    /// `system.…`, law fields `law.…`.
    fn sim_error(&self, i: usize, e: SimError) -> OptimError {
        let here = FieldPath::root().key("settings").key("scenarios").index(i);
        let overridden = |key: &str| match key {
            "stiffness_n" => self.stiffness_n.is_some(),
            "damping_ns" => self.damping_ns.is_some(),
            "tug_mass_kg" => self.tug_mass_kg.is_some(),
            "debris_mass_kg" => self.debris_mass_kg.is_some(),
            _ => false,
        };
        let rename = |field: &FieldPath| -> Option<FieldPath> {
            let segs = field.segments();
            let key = |j: usize| match segs.get(j) {
                Some(tether_sim::Segment::Key(k)) => Some(k.as_str()),
                _ => None,
            };
            let last = match (key(0), key(1), key(2)) {
                (Some("initial_state"), Some(k), None) => k,
                (Some("system"), Some("tether"), Some(k)) if overridden(k) => k,
                (Some("system"), Some(k), None) if overridden(k) => k,
                _ => return None,
            };
            Some(here.clone().key(last))
        };
        OptimError::Sim(match e {
            SimError::InvalidParameter {
                field,
                value,
                requirement,
            } => SimError::InvalidParameter {
                field: rename(&field).unwrap_or(field),
                value,
                requirement,
            },
            other => other,
        })
    }
}

/// The tension form(s) every scenario is checked under: JSON `"paper"`, `"no_compression"`, or
/// a list such as `["paper", "no_compression"]`.
///
/// Deserialised by hand rather than as an untagged enum, so that a bad form is named
/// (`tension: unknown variant "elastic", expected one of …`).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Forms {
    /// One form.
    One(TensionForm),
    /// Several forms, each checked.
    Many(Vec<TensionForm>),
}

impl Default for Forms {
    fn default() -> Self {
        Self::One(TensionForm::Paper)
    }
}

impl<'de> Deserialize<'de> for Forms {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Forms;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"paper\", \"no_compression\" or a list of them")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Forms, E> {
                TensionForm::deserialize(serde::de::value::StrDeserializer::<E>::new(v))
                    .map(Forms::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> std::result::Result<Forms, A::Error> {
                Vec::<TensionForm>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(Forms::Many)
            }
        }
        d.deserialize_any(V)
    }
}

impl Forms {
    /// Both forms: `["paper", "no_compression"]`.
    pub fn both() -> Self {
        Self::Many(vec![TensionForm::Paper, TensionForm::NoCompression])
    }

    /// The forms in the order written.
    pub fn list(&self) -> Vec<TensionForm> {
        match self {
            Self::One(f) => vec![*f],
            Self::Many(v) => v.clone(),
        }
    }
}

/// What a `"model": "viscoelastic"` problem asks for.
#[non_exhaustive]
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ElasticObjective {
    /// The least thrust at which the given `law` passes every scenario × form
    /// ([`crate::threshold::min_thrust`]).
    MinThrust,
    /// A feedforward design that passes every scenario × form with the least peak tension
    /// ([`crate::design::design`]).
    #[default]
    PeakTension,
}

impl ElasticObjective {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::MinThrust => "min_thrust",
            Self::PeakTension => "peak_tension",
        }
    }
}

/// Settings of the design search (`optimise.design`, objective `peak_tension`). Every field
/// has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DesignSettings {
    /// Most trust-region iterations per start (default 30).
    pub max_iterations: usize,
    /// Searches started from the best seeds (default 3).
    pub starts: usize,
    /// Whether the rigid optimiser's peak-optimal laws are among the seed references (default
    /// true; false leaves law (8) and the settings' law).
    pub rigid_seeds: bool,
    /// Odd harmonics of the reference beyond a1 that the search may use: the reference is
    /// `odd_cosine` with `1 + extra_harmonics` coefficients (default 1; 0 keeps law (8)'s shape).
    pub extra_harmonics: usize,
    /// Stop when the objective improves by less than this (N) over an iteration and the trust
    /// region is this small (default 0.5 N).
    pub tolerance_n: f64,
}

impl Default for DesignSettings {
    fn default() -> Self {
        Self {
            max_iterations: 30,
            starts: 3,
            rigid_seeds: true,
            extra_harmonics: 1,
            tolerance_n: 0.5,
        }
    }
}

/// Finest thrust resolution a threshold may ask for (N): far below any thruster's resolution,
/// and well above the floating-point spacing of thrusts of up to ~1e8 N, so the bisection
/// always ends.
pub const MIN_THRUST_TOLERANCE_N: f64 = 1e-6;

/// Most harmonics the design search may add to its reference.
pub const MAX_EXTRA_HARMONICS: usize = 6;

/// Most candidate thrusts per threshold round.
pub const MAX_THRESHOLD_CANDIDATES: usize = 16;

/// The `optimise` section of a viscoelastic problem. Every field has a default; unknown keys
/// are rejected. JSON (issue 4):
/// `{"model": "viscoelastic", "objective": "min_thrust", "law": {"family": "odd_cosine",
/// "coefficients": [1.0]}, "tension": ["paper", "no_compression"], "thrust_n": {"min": 0,
/// "max": 500}, "docking_radius_m": 0.05, "max_docking_speed_mps": null, "scenarios": […]}`.
///
/// The simulation keys (`integrator`, `rtol`, `atol`, `step_s`, `max_step_s`) default to
/// Dormand–Prince 5(4) at rtol 1e-9, atol 1e-12, the `simulate` defaults: a run of Table 1
/// takes about 0.2 ms there (700 steps), so accuracy costs nothing worth saving, and a
/// collision that only grazes (case d, `no_compression`, near 160 N) is decided by the
/// separation to ~1e-8 m rather than by the step size; the same defaults make `simulate` and
/// `verify` agree with what the optimiser saw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ElasticSettings {
    /// Must be `"viscoelastic"` (default).
    pub model: String,
    /// `peak_tension` (default: design a law) or `min_thrust` (the threshold of `law`).
    pub objective: ElasticObjective,
    /// The law: required for `min_thrust`; for `peak_tension`, optional, a starting design (an
    /// `elastic_feedforward` law or the series reference of one). Default `null`.
    pub law: Option<LawSpec>,
    /// Tension form(s): `"paper"` (default), `"no_compression"` or a list of both.
    pub tension: Forms,
    /// Thrust: a number (fixed) or `{"min", "max"}` (N); default `{"min": 0, "max": 500}`.
    /// `system.thrust_n` is ignored by `min_thrust` and `peak_tension`.
    pub thrust_n: ThrustSpec,
    /// Docking radius (m, default 0.05): docked when separation and length are both within it.
    pub docking_radius_m: f64,
    /// Largest relative speed at docking (m/s); default `null`: any speed.
    pub max_docking_speed_mps: Option<f64>,
    /// Largest tension (N) allowed in any scenario; default `null`: no limit.
    pub max_peak_tension_n: Option<f64>,
    /// After this time (s) the tether must stay taut until docking; default `null`: slack
    /// allowed.
    pub settle_time_s: Option<f64>,
    /// Largest |L̇| of the commanded length (m/s); default `null`: no limit.
    pub max_reel_speed_mps: Option<f64>,
    /// Largest |L̈| of the commanded length (m/s²); default `null`: no limit.
    pub max_reel_accel_mps2: Option<f64>,
    /// Capture scenarios; default `null`: the paper's cases (29) a–d for the system's L0
    /// (20, 17, 23, 26 m for Table 1), x2(0) = 0, at rest.
    pub scenarios: Option<Vec<Scenario>>,
    /// Resolution of the thrust threshold (N, default 0.5).
    pub thrust_tolerance_n: f64,
    /// Candidate thrusts simulated together in each threshold round (default 3: each round
    /// shrinks the bracket fourfold); any value gives the same kind of answer, and the answer
    /// does not depend on the number of threads.
    pub threshold_candidates: usize,
    /// `dopri5` (default) or `rk4`.
    pub integrator: Integrator,
    /// Dormand–Prince relative tolerance (default 1e-9).
    pub rtol: f64,
    /// Dormand–Prince absolute tolerance (default 1e-12).
    pub atol: f64,
    /// RK4 step (s, default 1e-3).
    pub step_s: f64,
    /// Largest Dormand–Prince step (s); default `null`: t_k/100.
    pub max_step_s: Option<f64>,
    /// Design search settings (objective `peak_tension`).
    pub design: DesignSettings,
}

impl Default for ElasticSettings {
    fn default() -> Self {
        let sim = SimSettings::default();
        Self {
            model: "viscoelastic".into(),
            objective: ElasticObjective::default(),
            law: None,
            tension: Forms::default(),
            thrust_n: ThrustSpec::default(),
            docking_radius_m: 0.05,
            max_docking_speed_mps: None,
            max_peak_tension_n: None,
            settle_time_s: None,
            max_reel_speed_mps: None,
            max_reel_accel_mps2: None,
            scenarios: None,
            thrust_tolerance_n: 0.5,
            threshold_candidates: 3,
            integrator: sim.integrator,
            rtol: sim.rtol,
            atol: sim.atol,
            step_s: sim.step_s,
            max_step_s: sim.max_step_s,
            design: DesignSettings::default(),
        }
    }
}

impl ElasticSettings {
    /// The scenarios to check: the listed ones, or the paper's cases (29) for `system`'s L0.
    pub fn scenario_list(&self, system: &SystemParams) -> Vec<Scenario> {
        self.scenarios
            .clone()
            .unwrap_or_else(|| Scenario::paper_cases(system.initial_length_m))
    }

    /// The simulation settings of every run: the viscoelastic model with this section's
    /// integrator and docking radius, continuing through collisions to docking (so a failing
    /// run still reports all its collisions and its docking speed).
    pub fn sim_settings(&self) -> SimSettings {
        SimSettings {
            model: Model::Viscoelastic,
            integrator: self.integrator,
            rtol: self.rtol,
            atol: self.atol,
            step_s: self.step_s,
            max_step_s: self.max_step_s,
            output_step_s: OUTPUT_STEP_S,
            docking_radius_m: self.docking_radius_m,
            stop_at: StopAt::Docking,
            ..SimSettings::default()
        }
    }

    /// Checks every field, naming the first bad one relative to these settings
    /// (`scenarios[2].tug_position_m`). `system` gives L0 for the default scenarios; it is
    /// validated by [`ElasticProblem::validate`], not here.
    ///
    /// ```
    /// use tether_optim::scenario::{ElasticSettings, Scenario};
    /// let mut s = ElasticSettings::default();
    /// let mut sc = Scenario::paper_cases(20.0);
    /// sc[2].tug_position_m = -1.0;
    /// s.scenarios = Some(sc);
    /// let e = s.validate(&tether_sim::SystemParams::table1()).unwrap_err().to_string();
    /// assert!(e.starts_with("scenarios[2].tug_position_m: must be > debris_position_m (0 m)"), "{e}");
    /// ```
    pub fn validate(&self, system: &SystemParams) -> Result<()> {
        if self.model != "viscoelastic" {
            return Err(OptimError::invalid(
                "model",
                format!("{:?}", self.model),
                "must be \"viscoelastic\" for these settings",
            ));
        }
        if self.objective == ElasticObjective::MinThrust && self.law.is_none() {
            return Err(OptimError::invalid(
                "law",
                "null",
                "is required for objective min_thrust",
            ));
        }
        let forms = self.tension.list();
        if forms.is_empty() {
            return Err(OptimError::invalid(
                "tension",
                "[]",
                "must name at least one form",
            ));
        }
        for (i, f) in forms.iter().enumerate() {
            if forms[..i].contains(f) {
                return Err(OptimError::invalid(
                    FieldPath::root().key("tension").index(i),
                    format!("{:?}", f.name()),
                    "is listed twice",
                ));
            }
        }
        self.thrust_n.validate()?;
        positive("docking_radius_m", self.docking_radius_m, "m")?;
        for (key, v, unit) in [
            ("max_docking_speed_mps", self.max_docking_speed_mps, "m/s"),
            ("max_peak_tension_n", self.max_peak_tension_n, "N"),
            ("max_reel_speed_mps", self.max_reel_speed_mps, "m/s"),
            ("max_reel_accel_mps2", self.max_reel_accel_mps2, "m/s²"),
        ] {
            if let Some(v) = v {
                positive(key, v, unit)?;
            }
        }
        if let Some(t) = self.settle_time_s {
            non_negative("settle_time_s", t, "s")?;
        }
        if !(self.thrust_tolerance_n.is_finite()
            && self.thrust_tolerance_n >= MIN_THRUST_TOLERANCE_N)
        {
            return Err(OptimError::invalid(
                "thrust_tolerance_n",
                num(self.thrust_tolerance_n),
                format!("must be finite and >= {MIN_THRUST_TOLERANCE_N} N"),
            ));
        }
        count_in(
            "threshold_candidates",
            self.threshold_candidates,
            1,
            MAX_THRESHOLD_CANDIDATES,
        )?;
        // The simulation settings' fields are this section's own keys of the same names.
        self.sim_settings().validate().map_err(OptimError::from)?;
        let d = &self.design;
        count_in("design.max_iterations", d.max_iterations, 1, usize::MAX)?;
        count_in("design.starts", d.starts, 1, usize::MAX)?;
        count_in(
            "design.extra_harmonics",
            d.extra_harmonics,
            0,
            MAX_EXTRA_HARMONICS,
        )?;
        positive("design.tolerance_n", d.tolerance_n, "N")?;
        let list = self.scenario_list(system);
        if list.is_empty() {
            return Err(OptimError::invalid(
                "scenarios",
                "[]",
                "must list at least one scenario",
            ));
        }
        for (i, sc) in list.iter().enumerate() {
            let path = FieldPath::root().key("scenarios").index(i);
            sc.validate().map_err(|e| e.within(path.clone()))?;
            if let Some(j) = list[..i].iter().position(|o| o.name == sc.name) {
                return Err(OptimError::invalid(
                    path.key("name"),
                    format!("{:?}", sc.name),
                    format!("must be unique (also scenarios[{j}].name)"),
                ));
            }
        }
        Ok(())
    }
}

/// A viscoelastic capture problem, mirroring [`crate::Problem`]: the system and the
/// `"model": "viscoelastic"` settings. Errors of the calls that take it name `system.…` and
/// `settings.…` (a law passed separately: `law.…`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ElasticProblem {
    /// The two-body system; its `thrust_n` is the thrust [`ElasticProblem::evaluate`] uses.
    pub system: SystemParams,
    /// Scenarios, requirements, thrust range, integrator and design settings.
    #[serde(default)]
    pub settings: ElasticSettings,
}

impl ElasticProblem {
    /// Table 1 with the default settings (the paper's cases (29), the paper's tension form).
    pub fn table1() -> Self {
        Self {
            system: SystemParams::table1(),
            settings: ElasticSettings::default(),
        }
    }

    /// Validates the system (`system.…`) and the settings (`settings.…`).
    ///
    /// ```
    /// let mut p = tether_optim::ElasticProblem::table1();
    /// p.settings.docking_radius_m = 0.0;
    /// let e = p.validate().unwrap_err();
    /// assert_eq!(e.field().unwrap().to_string(), "settings.docking_radius_m");
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.system
            .validate()
            .map_err(|e| OptimError::from(e.within("system")))?;
        self.settings
            .validate(&self.system)
            .map_err(|e| e.within("settings"))
    }

    /// The scenarios checked: the listed ones, or the paper's cases (29).
    pub fn scenarios(&self) -> Vec<Scenario> {
        self.settings.scenario_list(&self.system)
    }

    /// [`evaluate`] of `law` at `system.thrust_n`.
    pub fn evaluate(&self, law: &LawSpec) -> Result<Vec<ScenarioOutcome>> {
        evaluate_observed(self, law, &crate::Silent)
    }
}

/// An error about the settings' own law (`law.…` from `tether-sim`) named `settings.law.…`.
pub(crate) fn settings_law_path(e: OptimError) -> OptimError {
    let law = FieldPath::root().key("law");
    match e.field() {
        Some(f) if f.starts_with(&law) => e.within("settings"),
        _ => e,
    }
}

/// Interval of the trajectory samples each run keeps for [`ScenarioOutcome::min_stretch`] (s).
pub const OUTPUT_STEP_S: f64 = 0.1;

/// Relative slack allowed on the reel limits when checking them (rounding of L̇, L̈).
pub const REEL_LIMIT_REL_TOL: f64 = 1e-9;

/// Which requirement of issue 4, item 5, a violation breaks.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Requirement {
    /// The bodies met (x1 − x2 = 0) before docking, condition (15). `value`: relative speed at
    /// the first collision (m/s); `limit`: 0.
    NoCollision,
    /// The run ended without docking. `value`: separation at the end (m); `limit`: the docking
    /// radius.
    Docking,
    /// Docked too fast. `value`: relative speed at docking (m/s); `limit`:
    /// `max_docking_speed_mps`.
    DockingSpeed,
    /// The tension exceeded `max_peak_tension_n`. `value`: the peak (N).
    PeakTension,
    /// The tether was slack after `settle_time_s`. `value`: slack time after it (s); `limit`:
    /// 0; `time_s`: when it first went slack after the settling time.
    Taut,
    /// The commanded length reels faster than `max_reel_speed_mps`. `value`: max |L̇| (m/s).
    ReelSpeed,
    /// The commanded length accelerates faster than `max_reel_accel_mps2`. `value`: max |L̈|.
    ReelAccel,
}

impl Requirement {
    /// The config-style name.
    pub fn name(self) -> &'static str {
        match self {
            Self::NoCollision => "no_collision",
            Self::Docking => "docking",
            Self::DockingSpeed => "docking_speed",
            Self::PeakTension => "peak_tension",
            Self::Taut => "taut",
            Self::ReelSpeed => "reel_speed",
            Self::ReelAccel => "reel_accel",
        }
    }
}

/// One broken requirement in one scenario × form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Violation {
    /// Which requirement.
    pub requirement: Requirement,
    /// When it is first broken (s).
    pub time_s: f64,
    /// The offending value (see [`Requirement`] for its meaning).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
    /// The same in words, e.g. `collides at 12.520 s at 1.349 m/s`.
    pub message: String,
}

/// Largest reel speed and acceleration of a commanded length over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ReelExtrema {
    /// max |L̇| (m/s) on the grid.
    pub max_speed_mps: f64,
    /// When (s).
    pub max_speed_time_s: f64,
    /// max |L̈| (m/s²) on the grid.
    pub max_accel_mps2: f64,
    /// When (s).
    pub max_accel_time_s: f64,
}

/// max |L̇| and |L̈| of the commanded length `law` up to `t_end`. For a feedforward law, its
/// own [`tether_sim::FeedforwardLaw::rate_extrema`] over its whole duration: exact for a
/// winch-limited law (piecewise quadratic), on its grid (which includes the start transient)
/// otherwise; a length jump at capture (C = 0, unshaped, unlimited) counts as an infinite
/// speed (`null` in JSON). For a series law, exact over [0, `t_end`]: the ends and the roots of
/// L̈ and of its derivative as polynomials in x = cos ωt (colleague-matrix roots, as in
/// [`crate::verify`]).
pub fn reel_extrema(law: &LengthLaw, t_end: f64) -> ReelExtrema {
    if let Some(ff) = law.as_feedforward() {
        let r = ff.rate_extrema();
        let (v, vt) = if ff.length_jump() != 0.0 {
            // C = 0, unshaped and unlimited: the length jumps at capture (an infinite rate).
            (f64::INFINITY, 0.0)
        } else if r.max_payout_mps >= r.max_reel_in_mps {
            (r.max_payout_mps, r.max_payout_time_s)
        } else {
            (r.max_reel_in_mps, r.max_reel_in_time_s)
        };
        return ReelExtrema {
            max_speed_mps: v,
            max_speed_time_s: vt,
            max_accel_mps2: r.max_accel_mps2,
            max_accel_time_s: r.max_accel_time_s,
        };
    }
    let t_end = t_end.clamp(0.0, law.duration());
    let mut ex = ReelExtrema {
        max_speed_mps: 0.0,
        max_speed_time_s: 0.0,
        max_accel_mps2: 0.0,
        max_accel_time_s: 0.0,
    };
    let mut visit = |t: f64| {
        let e = law.eval(t);
        if e.ldot.abs() > ex.max_speed_mps {
            ex.max_speed_mps = e.ldot.abs();
            ex.max_speed_time_s = t;
        }
        if e.lddot.abs() > ex.max_accel_mps2 {
            ex.max_accel_mps2 = e.lddot.abs();
            ex.max_accel_time_s = t;
        }
    };
    visit(0.0);
    visit(t_end);
    if let Some(series) = law.as_series() {
        // Exact: with x = cos ωt, L̈ = P(x), so L̇ is extreme where P = 0 and L̈ where P' = 0
        // (or at the ends); t ↦ x is monotone on [0, t_k].
        let p = series.accel_series();
        let w = series.omega();
        let roots = chebyshev::roots_in_unit_interval(p)
            .into_iter()
            .chain(chebyshev::roots_in_unit_interval(&chebyshev::derivative(p)));
        for x in roots {
            let t = x.clamp(-1.0, 1.0).acos() / w;
            if t <= t_end {
                visit(t);
            }
        }
    }
    ex
}

/// What one scenario × form run gave, and which requirements it broke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScenarioOutcome {
    /// Scenario name.
    pub scenario: String,
    /// Tension form.
    pub tension: TensionForm,
    /// Thrust of the run (N).
    pub thrust_n: f64,
    /// Every requirement met.
    pub ok: bool,
    /// The bodies docked.
    pub docked: bool,
    /// Docking time (s).
    pub docking_time_s: Option<f64>,
    /// Relative speed at docking (m/s).
    pub docking_speed_mps: Option<f64>,
    /// Largest tension (N), at step ends and events.
    pub peak_tension_n: f64,
    /// When (s).
    pub peak_tension_time_s: f64,
    /// Smallest tension (N).
    pub min_tension_n: f64,
    /// When (s).
    pub min_tension_time_s: f64,
    /// Slack intervals [start, end] (s).
    pub slack_intervals: Vec<[f64; 2]>,
    /// Number of collisions (the run continues through them to docking).
    pub collisions: usize,
    /// First collision (s).
    pub first_collision_s: Option<f64>,
    /// Smallest (x1 − x2)/L over the trajectory samples (every [`OUTPUT_STEP_S`]) and the
    /// events before docking: ≥ 1 while taut, near 0 before a collision, negative after one
    /// (the bodies pass through each other). A smooth margin for the design search.
    pub min_stretch: f64,
    /// Largest reel speed and acceleration of the commanded length up to the end of the run.
    pub reel: ReelExtrema,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// When (s).
    pub end_time_s: f64,
    /// Integration steps taken.
    pub steps: u64,
    /// Broken requirements, in time order.
    pub violations: Vec<Violation>,
}

impl ScenarioOutcome {
    /// The earliest violation, if any.
    pub fn first_violation(&self) -> Option<&Violation> {
        self.violations.first()
    }

    /// Slack time after `t0` (s).
    pub fn slack_after(&self, t0: f64) -> f64 {
        self.slack_intervals
            .iter()
            .map(|[a, b]| (b - a.max(t0)).max(0.0))
            .sum()
    }
}

/// The earliest violation over `outcomes` (ties: the first in input order), with its outcome.
pub fn first_violation(outcomes: &[ScenarioOutcome]) -> Option<(&ScenarioOutcome, &Violation)> {
    let mut best: Option<(&ScenarioOutcome, &Violation)> = None;
    for o in outcomes {
        if let Some(v) = o.first_violation() {
            if best.is_none_or(|(_, b)| v.time_s < b.time_s) {
                best = Some((o, v));
            }
        }
    }
    best
}

/// One job of an evaluation: a thrust, a scenario (index) and the forms to run.
pub(crate) struct Job<'a> {
    pub system: SystemParams,
    pub law: &'a LawSpec,
    pub index: usize,
    pub scenario: &'a Scenario,
}

/// Runs one scenario under every form (the law is built once per scenario: a feedforward law
/// depends on the capture state, the system and the thrust).
pub(crate) fn run_job(
    job: &Job<'_>,
    forms: &[TensionForm],
    s: &ElasticSettings,
) -> Result<Vec<ScenarioOutcome>> {
    let sys = job.scenario.system(&job.system);
    let init = job.scenario.initial_state();
    let law =
        LengthLaw::build(job.law, &sys, &init).map_err(|e| job.scenario.sim_error(job.index, e))?;
    let set = s.sim_settings();
    forms
        .iter()
        .map(|&form| {
            let run = simulate(&sys, form, &law, &init, &set)
                .map_err(|e| job.scenario.sim_error(job.index, e))?;
            Ok(outcome(job.scenario, sys.thrust_n, form, &law, &run, s))
        })
        .collect()
}

/// Checks one run against the requirements.
fn outcome(
    sc: &Scenario,
    thrust: f64,
    form: TensionForm,
    law: &LengthLaw,
    run: &tether_sim::SimResult,
    s: &ElasticSettings,
) -> ScenarioOutcome {
    let sm = &run.summary;
    let dock_t = sm.docking.map(|d| d.time_s);
    let horizon = dock_t.unwrap_or(sm.end_time_s);
    let mut min_stretch = f64::INFINITY;
    for p in &run.trajectory {
        if p.time_s <= horizon && p.length_m > 0.0 {
            min_stretch = min_stretch.min((p.tug_position_m - p.debris_position_m) / p.length_m);
        }
    }
    for e in &run.events {
        if e.time_s <= horizon && e.length_m > 0.0 && e.kind != EventKind::Docking {
            min_stretch = min_stretch.min(e.separation_m / e.length_m);
        }
    }
    let reel = reel_extrema(law, horizon);
    let mut v = Vec::new();
    if let Some(e) = run
        .events
        .iter()
        .find(|e| e.kind == EventKind::Collision && e.time_s <= horizon)
    {
        v.push(Violation {
            requirement: Requirement::NoCollision,
            time_s: e.time_s,
            value: e.relative_speed_mps,
            limit: 0.0,
            message: format!(
                "collides at {:.3} s at {:.3} m/s ({} collision{} before {})",
                e.time_s,
                e.relative_speed_mps,
                sm.collisions,
                if sm.collisions == 1 { "" } else { "s" },
                if sm.docking.is_some() {
                    "docking"
                } else {
                    "the end of the run"
                }
            ),
        });
    }
    match sm.docking {
        None => v.push(Violation {
            requirement: Requirement::Docking,
            time_s: sm.end_time_s,
            value: sm.final_state.tug_position_m - sm.final_state.debris_position_m,
            limit: s.docking_radius_m,
            message: format!(
                "does not dock: the run ends at {:.3} s ({:?}) with separation {:.4} m",
                sm.end_time_s,
                sm.end_reason,
                sm.final_state.tug_position_m - sm.final_state.debris_position_m
            ),
        }),
        Some(d) => {
            if let Some(lim) = s.max_docking_speed_mps {
                if d.relative_speed_mps > lim {
                    v.push(Violation {
                        requirement: Requirement::DockingSpeed,
                        time_s: d.time_s,
                        value: d.relative_speed_mps,
                        limit: lim,
                        message: format!(
                            "docks at {:.3} s at {:.4} m/s, above the limit {lim} m/s",
                            d.time_s, d.relative_speed_mps
                        ),
                    });
                }
            }
        }
    }
    if let Some(lim) = s.max_peak_tension_n {
        if sm.peak_tension_n > lim {
            v.push(Violation {
                requirement: Requirement::PeakTension,
                time_s: sm.peak_tension_time_s,
                value: sm.peak_tension_n,
                limit: lim,
                message: format!(
                    "tension {:.3} N at {:.3} s exceeds the limit {lim} N",
                    sm.peak_tension_n, sm.peak_tension_time_s
                ),
            });
        }
    }
    if let Some(t0) = s.settle_time_s {
        let after: Vec<[f64; 2]> = sm
            .slack_intervals
            .iter()
            .filter(|[a, b]| *b > t0 && *a < horizon)
            .copied()
            .collect();
        if let Some(first) = after.first() {
            let total: f64 = after
                .iter()
                .map(|[a, b]| (b.min(horizon) - a.max(t0)).max(0.0))
                .sum();
            let start = first[0].max(t0);
            v.push(Violation {
                requirement: Requirement::Taut,
                time_s: start,
                value: total,
                limit: 0.0,
                message: format!(
                    "slack at {start:.3} s, after the settling time {t0} s ({total:.3} s slack in all)"
                ),
            });
        }
    }
    if let Some(lim) = s.max_reel_speed_mps {
        if reel.max_speed_mps > lim * (1.0 + REEL_LIMIT_REL_TOL) {
            v.push(Violation {
                requirement: Requirement::ReelSpeed,
                time_s: reel.max_speed_time_s,
                value: reel.max_speed_mps,
                limit: lim,
                message: format!(
                    "commands |dL/dt| = {:.4} m/s at {:.3} s, above the limit {lim} m/s",
                    reel.max_speed_mps, reel.max_speed_time_s
                ),
            });
        }
    }
    if let Some(lim) = s.max_reel_accel_mps2 {
        if reel.max_accel_mps2 > lim * (1.0 + REEL_LIMIT_REL_TOL) {
            v.push(Violation {
                requirement: Requirement::ReelAccel,
                time_s: reel.max_accel_time_s,
                value: reel.max_accel_mps2,
                limit: lim,
                message: format!(
                    "commands |d²L/dt²| = {:.4} m/s² at {:.3} s, above the limit {lim} m/s²",
                    reel.max_accel_mps2, reel.max_accel_time_s
                ),
            });
        }
    }
    v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    ScenarioOutcome {
        scenario: sc.name.clone(),
        tension: form,
        thrust_n: thrust,
        ok: v.is_empty(),
        docked: sm.docking.is_some(),
        docking_time_s: dock_t,
        docking_speed_mps: sm.docking.map(|d| d.relative_speed_mps),
        peak_tension_n: sm.peak_tension_n,
        peak_tension_time_s: sm.peak_tension_time_s,
        min_tension_n: sm.min_tension_n,
        min_tension_time_s: sm.min_tension_time_s,
        slack_intervals: sm.slack_intervals.clone(),
        collisions: sm.collisions,
        first_collision_s: sm.first_collision_s,
        min_stretch: if min_stretch.is_finite() {
            min_stretch
        } else {
            1.0
        },
        reel,
        end_reason: sm.end_reason,
        end_time_s: sm.end_time_s,
        steps: sm.steps,
        violations: v,
    }
}

/// Evaluates each candidate (law, thrust) in every scenario × form, in parallel over
/// (candidate, scenario) jobs; `out[k]` holds candidate k's outcomes, scenario-major then form,
/// in input order whatever the number of threads, or the first error of its runs. The settings
/// must have been validated.
pub(crate) fn evaluate_candidates(
    system: &SystemParams,
    s: &ElasticSettings,
    scenarios: &[Scenario],
    candidates: &[(LawSpec, f64)],
) -> Vec<Result<Vec<ScenarioOutcome>>> {
    let forms = s.tension.list();
    let jobs: Vec<(usize, Job<'_>)> = candidates
        .iter()
        .enumerate()
        .flat_map(|(k, (law, f))| {
            scenarios.iter().enumerate().map(move |(i, sc)| {
                (
                    k,
                    Job {
                        system: system.with_thrust(*f),
                        law,
                        index: i,
                        scenario: sc,
                    },
                )
            })
        })
        .collect();
    let results: Vec<Result<Vec<ScenarioOutcome>>> = jobs
        .par_iter()
        .map(|(_, job)| run_job(job, &forms, s))
        .collect();
    let mut out: Vec<Result<Vec<ScenarioOutcome>>> =
        (0..candidates.len()).map(|_| Ok(Vec::new())).collect();
    for ((k, _), r) in jobs.iter().zip(results) {
        match (&mut out[*k], r) {
            (Ok(acc), Ok(v)) => acc.extend(v),
            (slot @ Ok(_), Err(e)) => *slot = Err(e),
            (Err(_), _) => {}
        }
    }
    out
}

/// [`evaluate_candidates`] for one law at several thrusts, failing on the first error.
pub(crate) fn evaluate_at(
    system: &SystemParams,
    law: &LawSpec,
    s: &ElasticSettings,
    scenarios: &[Scenario],
    thrusts: &[f64],
) -> Result<Vec<Vec<ScenarioOutcome>>> {
    let cands: Vec<(LawSpec, f64)> = thrusts.iter().map(|f| (law.clone(), *f)).collect();
    evaluate_candidates(system, s, scenarios, &cands)
        .into_iter()
        .collect()
}

/// Simulates `law` at `system.thrust_n` in every scenario × form of the problem
/// (scenario-major, then the forms in the order written), in parallel with rayon and collected
/// in input order, and checks the requirements of docs/elastic.md on each run. The problem is
/// validated first (errors name `system.…` / `settings.…`; the law's `law.…`; a scenario's
/// own field `settings.scenarios[i].…`).
///
/// `observer` hears of each finished scenario (all its forms) and may cancel between them
/// ([`OptimError::Cancelled`]). Each run uses [`ElasticSettings::sim_settings`]: it continues
/// through collisions to docking (or the length floor), so a failing run reports every
/// collision.
///
/// ```
/// use tether_optim::{evaluate, ElasticProblem, Silent};
/// use tether_sim::LawSpec;
/// let out = evaluate(&ElasticProblem::table1(), &LawSpec::paper_law8(), &Silent)?;
/// assert_eq!(out.len(), 4); // cases (29) a–d under the paper's form
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
pub fn evaluate(
    problem: &ElasticProblem,
    law: &LawSpec,
    observer: &dyn crate::Observer,
) -> Result<Vec<ScenarioOutcome>> {
    evaluate_observed(problem, law, observer)
}

fn evaluate_observed(
    problem: &ElasticProblem,
    law: &LawSpec,
    observer: &dyn crate::Observer,
) -> Result<Vec<ScenarioOutcome>> {
    problem.validate()?;
    let s = &problem.settings;
    let scenarios = problem.scenarios();
    let forms = s.tension.list();
    let counter = crate::progress::Counter::new(observer, scenarios.len() as u64);
    let runs: Vec<Vec<ScenarioOutcome>> = scenarios
        .par_iter()
        .enumerate()
        .map(|(i, sc)| {
            counter.check()?;
            let job = Job {
                system: problem.system,
                law,
                index: i,
                scenario: sc,
            };
            let r = run_job(&job, &forms, s);
            counter.tick();
            r
        })
        .collect::<Result<_>>()?;
    Ok(runs.into_iter().flatten().collect())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Law (8): L = L0/2 (1 + cos ωt), so max |L̇| = L0 ω/2 at t_k/2 and max |L̈| = L0 ω²/2
    /// at t = 0; a three-term law's exact extrema bound a 100,000-point sampling from above and
    /// meet it to the sampling's O(h²) (h = t_k/1e5).
    #[test]
    fn series_reel_extrema_are_exact() {
        let p = SystemParams::table1();
        let (l0, tk) = (p.initial_length_m, p.duration_s);
        let w = std::f64::consts::PI / tk;
        let law8 = LengthLaw::from_spec(&LawSpec::paper_law8(), l0, tk).unwrap();
        let r = reel_extrema(&law8, tk);
        approx::assert_relative_eq!(r.max_speed_mps, l0 * w / 2.0, max_relative = 1e-12);
        approx::assert_relative_eq!(r.max_speed_time_s, tk / 2.0, max_relative = 1e-9);
        approx::assert_relative_eq!(r.max_accel_mps2, l0 * w * w / 2.0, max_relative = 1e-12);
        let spec = LawSpec::OddCosine {
            coefficients: vec![0.8, 0.15, 0.05],
        };
        let law = LengthLaw::from_spec(&spec, l0, tk).unwrap();
        let t_end = 0.7 * tk;
        let r = reel_extrema(&law, t_end);
        let (mut v, mut a) = (0.0_f64, 0.0_f64);
        for i in 0..=100_000 {
            let e = law.eval(t_end * i as f64 / 100_000.0);
            v = v.max(e.ldot.abs());
            a = a.max(e.lddot.abs());
        }
        assert!(r.max_speed_mps >= v * (1.0 - 1e-12) && r.max_accel_mps2 >= a * (1.0 - 1e-12));
        approx::assert_relative_eq!(r.max_speed_mps, v, max_relative = 1e-8);
        approx::assert_relative_eq!(r.max_accel_mps2, a, max_relative = 1e-8);
        assert!(r.max_speed_time_s <= t_end && r.max_accel_time_s <= t_end);
    }

    #[test]
    fn json_forms_and_defaults() {
        let s: ElasticSettings = serde_json::from_str(
            r#"{"model": "viscoelastic", "objective": "min_thrust",
                "law": {"family": "odd_cosine", "coefficients": [1.0]},
                "tension": "paper", "thrust_n": {"min": 0, "max": 500},
                "docking_radius_m": 0.05, "max_docking_speed_mps": null,
                "scenarios": [{"name": "d", "tug_position_m": 26, "debris_position_m": 0,
                               "tug_velocity_mps": 0, "debris_velocity_mps": 0}]}"#,
        )
        .unwrap();
        assert_eq!(s.objective, ElasticObjective::MinThrust);
        assert_eq!(s.tension.list(), vec![TensionForm::Paper]);
        assert_eq!(s.scenarios.as_ref().unwrap()[0].tug_position_m, 26.0);
        s.validate(&SystemParams::table1()).unwrap();
        let s: ElasticSettings =
            serde_json::from_str(r#"{"tension": ["paper", "no_compression"]}"#).unwrap();
        assert_eq!(s.tension, Forms::both());
        let sc = s.scenario_list(&SystemParams::table1());
        let x: Vec<f64> = sc.iter().map(|c| c.tug_position_m).collect();
        approx::assert_relative_eq!(
            x.as_slice(),
            [20.0, 17.0, 23.0, 26.0].as_slice(),
            max_relative = 1e-15
        );
        assert!(serde_json::from_str::<ElasticSettings>(r#"{"bogus": 1}"#).is_err());
        assert!(serde_json::from_str::<Scenario>(r#"{"name": "x"}"#).is_err());
        assert!(serde_json::from_str::<Scenario>(
            r#"{"name": "x", "tug_position_m": 3, "mass": 1}"#
        )
        .is_err());
    }

    #[test]
    fn validation_names_the_field() {
        let sys = SystemParams::table1();
        let check = |f: &dyn Fn(&mut ElasticSettings), want: &str| {
            let mut s = ElasticSettings::default();
            f(&mut s);
            let e = s.validate(&sys).unwrap_err().to_string();
            assert!(e.starts_with(want), "{e} (wanted {want})");
        };
        check(
            &|s| s.objective = ElasticObjective::MinThrust,
            "law: is required",
        );
        check(&|s| s.model = "rigid".into(), "model");
        check(&|s| s.tension = Forms::Many(vec![]), "tension");
        check(
            &|s| s.tension = Forms::Many(vec![TensionForm::Paper, TensionForm::Paper]),
            "tension[1]: is listed twice",
        );
        check(&|s| s.docking_radius_m = 0.0, "docking_radius_m");
        check(&|s| s.rtol = -1.0, "rtol");
        check(&|s| s.settle_time_s = Some(-1.0), "settle_time_s");
        check(
            &|s| {
                let mut v = Scenario::paper_cases(20.0);
                v[1].damping_ns = Some(-3.0);
                s.scenarios = Some(v);
            },
            "scenarios[1].damping_ns: must be finite and >= 0 N·s, got -3",
        );
        check(
            &|s| {
                let mut v = Scenario::paper_cases(20.0);
                v[3].name = "a".into();
                s.scenarios = Some(v);
            },
            "scenarios[3].name: must be unique (also scenarios[0].name)",
        );
        check(
            &|s| s.scenarios = Some(vec![]),
            "scenarios: must list",
        );
    }
}
