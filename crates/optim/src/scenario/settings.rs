//! The `optimise` section of a viscoelastic capture problem (`ElasticSettings`, with the
//! design search's settings) and its validation.

use super::capture::Scenario;
use super::forms::Forms;
use crate::dfo::DfoSettings;
use crate::error::{OptimError, Result};
use crate::problem::ThrustSpec;
use crate::validate::{at_least, count_in, non_negative, positive};
use serde::{Deserialize, Serialize};
use tether_sim::FieldPath;
use tether_sim::{Integrator, LawSpec, Model, SimSettings, StopAt, SystemParams};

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

/// Settings of the design search (the settings' `design`, objective `peak_tension`). Every field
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

/// What a feedback design minimises over its scenarios.
#[non_exhaustive]
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum FeedbackObjective {
    /// The largest peak tension over scenarios × forms, plus 0.1 × their mean (the mean breaks
    /// the ties of captures whose peak is their initial tension, which no gain changes).
    #[default]
    PeakTension,
    /// The largest work of the tension on the bodies, −∫ T ḋ dt, over scenarios × forms.
    Work,
}

impl FeedbackObjective {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::PeakTension => "peak_tension",
            Self::Work => "work",
        }
    }
}

/// Settings of a feedback design (the settings' `feedback`, used when `law` is a
/// `tension_feedback` law and the objective is `peak_tension`): the gain box the search
/// covers, what it minimises, how many scenarios it draws from an `uncertainty`, and the
/// derivative-free search. Every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FeedbackDesignSettings {
    /// [min, max] of the tension gain k_T searched (m/s per N); default [0, 0.01].
    pub k_t: [f64; 2],
    /// [min, max] of the length gain k_L searched (1/s); default [0, 1].
    pub k_l: [f64; 2],
    /// Knot times (s) of a designed k_T schedule, > 0 and increasing; default empty (constant
    /// gains). With n knots the search designs k_T at t = 0 and at each knot (each in the
    /// `k_t` box; piecewise linear between them, held after the last) and one k_L.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule_s: Vec<f64>,
    /// `peak_tension` (default) or `work`.
    pub objective: FeedbackObjective,
    /// With an `uncertainty`: the scenarios drawn for the design (N, default 200). No
    /// a-priori scenario bound applies to this non-convex design, so N is not derived from ε
    /// and β; the a-posteriori check is the guarantee.
    pub scenarios: u64,
    /// The CMA-ES search over (k_T, k_L) and, when `thrust_n` is a range, the thrust
    /// (default: seed 1, 60 generations, 1 restart, feasibility-first ranking).
    pub search: DfoSettings,
}

impl Default for FeedbackDesignSettings {
    fn default() -> Self {
        Self {
            k_t: [0.0, 0.01],
            k_l: [0.0, 1.0],
            schedule_s: Vec::new(),
            objective: FeedbackObjective::default(),
            scenarios: 200,
            search: DfoSettings {
                max_generations: 60,
                tolerance: 1e-4,
                ..DfoSettings::default()
            },
        }
    }
}

/// Most scenarios a feedback design may draw.
pub const MAX_FEEDBACK_SCENARIOS: u64 = 10_000;

/// Finest thrust resolution a threshold may ask for (N): far below any thruster's resolution,
/// and well above the floating-point spacing of thrusts of up to ~1e8 N, so the bisection
/// always ends.
pub const MIN_THRUST_TOLERANCE_N: f64 = 1e-6;

/// Most harmonics the design search may add to its reference.
pub const MAX_EXTRA_HARMONICS: usize = 6;

/// Most searches a design may start (each runs up to `max_iterations` trust-region LPs, each
/// simulating every scenario × form).
pub const MAX_DESIGN_STARTS: usize = 64;

/// Most trust-region iterations per design start.
pub const MAX_DESIGN_ITERATIONS: usize = 1000;

/// Most candidate thrusts per threshold round.
pub const MAX_THRESHOLD_CANDIDATES: usize = 16;

/// The `optimise` section of a viscoelastic problem. Every field has a default; unknown keys
/// are rejected. JSON:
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
    /// With `settle_time_s`, the total slack time (s) allowed after it before docking;
    /// default `null`: none (the tether stays taut).
    pub max_slack_time_s: Option<f64>,
    /// With `settle_time_s`, the least tension (N, > 0) from it until docking: the tension
    /// must stay at or above it (a slack tether has none); default `null`: no floor.
    pub min_tension_n: Option<f64>,
    /// Docking must happen within this many seconds of t_k (s); default `null`: at any time.
    pub docking_window_s: Option<f64>,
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
    /// Feedback design settings (objective `peak_tension` with a `tension_feedback` law).
    pub feedback: FeedbackDesignSettings,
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
            max_slack_time_s: None,
            min_tension_n: None,
            docking_window_s: None,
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
            feedback: FeedbackDesignSettings::default(),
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
    /// use tether_optim::{ElasticSettings, Scenario};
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
        if let Some(t) = self.max_slack_time_s {
            non_negative("max_slack_time_s", t, "s")?;
            if self.settle_time_s.is_none() {
                return Err(OptimError::invalid(
                    "max_slack_time_s",
                    tether_sim::number(t),
                    "needs settle_time_s (the slack it bounds is counted after it)",
                ));
            }
        }
        if let Some(t) = self.min_tension_n {
            positive("min_tension_n", t, "N")?;
            if self.settle_time_s.is_none() {
                return Err(OptimError::invalid(
                    "min_tension_n",
                    tether_sim::number(t),
                    "needs settle_time_s (the tension it bounds is the tension after it)",
                ));
            }
        }
        if let Some(t) = self.docking_window_s {
            positive("docking_window_s", t, "s")?;
        }
        at_least(
            "thrust_tolerance_n",
            self.thrust_tolerance_n,
            MIN_THRUST_TOLERANCE_N,
            "N",
        )?;
        count_in(
            "threshold_candidates",
            self.threshold_candidates,
            1,
            MAX_THRESHOLD_CANDIDATES,
        )?;
        // Every run stops at a length floor below the docking radius; the floor is not a key
        // of this section, so the radius is what is named.
        let floor = SimSettings::default().length_floor_m;
        if self.docking_radius_m <= floor {
            return Err(OptimError::invalid(
                "docking_radius_m",
                tether_sim::number(self.docking_radius_m),
                format!(
                    "must be > {} m (the length floor at which every run stops)",
                    tether_sim::number(floor)
                ),
            ));
        }
        // The simulation settings' fields are this section's own keys of the same names.
        self.sim_settings().validate().map_err(OptimError::from)?;
        let d = &self.design;
        count_in(
            "design.max_iterations",
            d.max_iterations,
            1,
            MAX_DESIGN_ITERATIONS,
        )?;
        count_in("design.starts", d.starts, 1, MAX_DESIGN_STARTS)?;
        count_in(
            "design.extra_harmonics",
            d.extra_harmonics,
            0,
            MAX_EXTRA_HARMONICS,
        )?;
        positive("design.tolerance_n", d.tolerance_n, "N")?;
        self.feedback.validate()?;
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

impl FeedbackDesignSettings {
    /// The search box of (k_T, k_L, then k_T at each knot of `schedule_s`), checked (errors
    /// name `feedback.k_t[1]`, `feedback.schedule_s[2]`, …).
    pub fn gain_bounds(&self) -> Result<crate::dfo::Bounds> {
        for (key, [lo, hi]) in [("k_t", self.k_t), ("k_l", self.k_l)] {
            let at = |i: usize| FieldPath::root().key("feedback").key(key).index(i);
            if !(lo.is_finite() && lo >= 0.0) {
                return Err(OptimError::invalid(at(0), lo, "must be finite and >= 0"));
            }
            if !(hi.is_finite() && hi > lo) {
                return Err(OptimError::invalid(
                    at(1),
                    hi,
                    format!("must be finite and > {key}[0] ({lo})"),
                ));
            }
        }
        self.check_schedule()?;
        let knots = self.schedule_s.len();
        let mut lo = vec![self.k_t[0], self.k_l[0]];
        let mut hi = vec![self.k_t[1], self.k_l[1]];
        lo.extend(std::iter::repeat_n(self.k_t[0], knots));
        hi.extend(std::iter::repeat_n(self.k_t[1], knots));
        crate::dfo::Bounds::new(lo, hi)
    }

    /// `schedule_s`: at most [`tether_sim::feedback_spec::MAX_GAIN_KNOTS`] finite times, > 0, increasing.
    fn check_schedule(&self) -> Result<()> {
        let path = FieldPath::root().key("feedback").key("schedule_s");
        count_in(
            path.clone(),
            self.schedule_s.len(),
            0,
            tether_sim::feedback_spec::MAX_GAIN_KNOTS,
        )?;
        let mut last = 0.0;
        for (i, &t) in self.schedule_s.iter().enumerate() {
            if !(t.is_finite() && t > last) {
                return Err(OptimError::invalid(
                    path.clone().index(i),
                    t,
                    if i == 0 {
                        "must be finite and > 0".to_string()
                    } else {
                        format!("must be finite and > schedule_s[{}] ({last})", i - 1)
                    },
                ));
            }
            last = t;
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        let b = self.gain_bounds()?;
        if !(1..=MAX_FEEDBACK_SCENARIOS).contains(&self.scenarios) {
            return Err(OptimError::invalid(
                "feedback.scenarios",
                self.scenarios,
                format!("must be in 1..={MAX_FEEDBACK_SCENARIOS}"),
            ));
        }
        // The start, when given, is checked against the search's own box by the design (it
        // may hold a thrust); the other search fields against the gain box.
        let search = DfoSettings {
            start: None,
            ..self.search.clone()
        };
        search
            .validate(&b)
            .map_err(|e| e.within(FieldPath::root().key("feedback").key("search")))
    }
}

/// Interval of the trajectory samples each run keeps for [`ScenarioOutcome::min_stretch`] (s).
pub const OUTPUT_STEP_S: f64 = 0.1;
