//! The `uncertainty` of a robust problem: the dispersed parameters (from the registry), ε, β
//! and the check's size; the scenarios they draw; the problem's validation with them.

use crate::dispersion::{draw, DispersionSettings, Parameters};
use crate::distribution::noise_seed;
use crate::stats::scenario_min_samples;
use crate::{ElasticProblem, ElasticSettings, OptimError, Result, Scenario};
use serde::{Deserialize, Serialize};
use tether_sim::{Dispersible, FieldPath, InitialState, LawSpec, Param, SystemParams};

/// Most scenarios a robust solve may draw (N): 1375 for ε = 0.01, β = 10⁻⁶, d = 1; 10⁵ allows
/// ε down to about 10⁻⁴ at that β.
pub const MAX_SCENARIOS: u64 = 100_000;

/// Most check samples (M).
pub const MAX_CHECK_SAMPLES: u64 = 1_000_000;

/// The `uncertainty` of a robust viscoelastic problem: the dispersed parameters and what the
/// design must guarantee. JSON (every key has a default):
/// `{"parameters": {"debris_mass_kg": {"uniform": [1500, 2000]}}, "violation_probability": 0.01,
/// "confidence": 1e-6, "check_samples": 1000, "check_confidence": 0.95, "seed": 1}`.
///
/// The guarantee reads "P(violation) ≤ ε with confidence 1 − β": `violation_probability` is ε
/// and `confidence` is **β, the residual risk** (small, e.g. 10⁻⁶), not 1 − β.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Uncertainty {
    /// The dispersed fields and their distributions, as a dispersion's `parameters`; default
    /// none. Only fields a capture [`Scenario`] can carry: `tug_mass_kg`, `debris_mass_kg`,
    /// `stiffness_n`, `damping_ns`, `tug_position_m`, `debris_position_m`, `tug_velocity_mps`,
    /// `debris_velocity_mps` (the thrust is decided by the design; L0 and t_k are fixed).
    pub parameters: Parameters,
    /// ε in (0, 1): the largest acceptable probability that a new draw violates a
    /// requirement; default 0.01.
    pub violation_probability: f64,
    /// β in (0, 0.5], the residual risk: the guarantee holds with confidence 1 − β; default
    /// 10⁻⁶.
    pub confidence: f64,
    /// M: fresh samples of the a-posteriori check, 1 to 10⁶; default 1000.
    pub check_samples: u64,
    /// Level of the check's one-sided Clopper–Pearson upper bound, in (0, 1); default 0.95.
    pub check_confidence: f64,
    /// Seed of the draws, default 1. The scenarios are stream indices 0..N, the check samples
    /// N..N+M of the same seed, so the two sets are independent.
    pub seed: u64,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Self {
            parameters: Parameters::default(),
            violation_probability: 0.01,
            confidence: 1e-6,
            check_samples: 1000,
            check_confidence: 0.95,
            seed: 1,
        }
    }
}

impl Uncertainty {
    /// Checks the settings against the nominal system and capture state; errors name the path
    /// inside the `uncertainty` section (`violation_probability`, `parameters.thrust_n`, …).
    ///
    /// ```
    /// use tether_optim::robust::Uncertainty;
    /// use tether_optim::distribution::Distribution;
    /// let mut u = Uncertainty::default();
    /// u.parameters.push(tether_sim::Param::Thrust, Distribution::Uniform([90.0, 110.0]));
    /// let e = u.validate(&tether_sim::SystemParams::table1(),
    ///                    &tether_sim::InitialState::at_rest(20.0)).unwrap_err();
    /// assert!(e.to_string().starts_with("parameters.thrust_n: is the decision variable"), "{e}");
    /// // A scenario holds the system and the capture state, not a feedback law's fields.
    /// let mut u = Uncertainty::default();
    /// u.parameters.push(tether_sim::LawParam::TensionBias, Distribution::Uniform([0.0, 0.1]));
    /// let e = u.validate(&tether_sim::SystemParams::table1(),
    ///                    &tether_sim::InitialState::at_rest(20.0)).unwrap_err();
    /// assert!(e.to_string().starts_with("parameters.tension_bias: is a field of a feedback law"), "{e}");
    /// ```
    pub fn validate(&self, system: &SystemParams, initial: &InitialState) -> Result<()> {
        let eps = self.violation_probability;
        if !(eps > 0.0 && eps < 1.0) {
            return Err(OptimError::invalid(
                "violation_probability",
                eps,
                "must be in (0, 1)",
            ));
        }
        let beta = self.confidence;
        if !(beta > 0.0 && beta <= 0.5) {
            return Err(OptimError::invalid(
                "confidence",
                beta,
                "is the residual risk β (the guarantee holds with confidence 1 − β) and \
                 must be in (0, 0.5]; for 99.9999 % confidence write 1e-6",
            ));
        }
        if !(1..=MAX_CHECK_SAMPLES).contains(&self.check_samples) {
            return Err(OptimError::invalid(
                "check_samples",
                self.check_samples,
                format!("must be in 1..={MAX_CHECK_SAMPLES}"),
            ));
        }
        let c = self.check_confidence;
        if !(c > 0.0 && c < 1.0) {
            return Err(OptimError::invalid(
                "check_confidence",
                c,
                "must be in (0, 1)",
            ));
        }
        for (drawn, _) in &self.parameters.0 {
            let Dispersible::System(param) = drawn else {
                return Err(OptimError::invalid(
                    FieldPath::from("parameters").key(drawn.name()),
                    format!("{:?}", drawn.name()),
                    "is a field of a feedback law: a design's scenarios draw the system and \
                     the capture state only (a dispersion draws a feedback law's fields); \
                     remove it",
                ));
            };
            let why = match param {
                Param::Thrust => Some(
                    "is the decision variable of a robust design (the thrust is found, not \
                     drawn); remove it",
                ),
                Param::InitialLength | Param::Duration => Some(
                    "cannot vary between capture scenarios (L0 and t_k define the law); \
                     remove it",
                ),
                _ => None,
            };
            if let Some(why) = why {
                return Err(OptimError::invalid(
                    FieldPath::from("parameters").key(param.name()),
                    format!("{:?}", param.name()),
                    why,
                ));
            }
        }
        // Only system fields are drawn (above), so any law validates them alike.
        self.draws(0)
            .validate(system, &LawSpec::paper_law8(), initial)
    }

    /// The dispersion whose streams the draws come from (`samples` = `n` + M).
    fn draws(&self, n: u64) -> DispersionSettings {
        DispersionSettings {
            samples: (n + self.check_samples).max(1),
            seed: self.seed,
            parameters: self.parameters.clone(),
            ..DispersionSettings::default()
        }
    }

    /// N, the scenarios to draw for `d` decision variables: the least N whose exact
    /// Campi–Garatti bound Σ_{i<d} C(N, i) εⁱ (1 − ε)^(N−i) is ≤ β
    /// ([`scenario_min_samples`]; for d = 1, ⌈ln β / ln(1 − ε)⌉). Errors name
    /// `violation_probability` when N would exceed [`MAX_SCENARIOS`].
    ///
    /// ```
    /// let u = tether_optim::robust::Uncertainty::default(); // ε = 0.01, β = 1e-6
    /// assert_eq!(u.scenario_count(1)?, 1375);
    /// # Ok::<(), tether_optim::OptimError>(())
    /// ```
    pub fn scenario_count(&self, d: u64) -> Result<u64> {
        let n = scenario_min_samples(self.violation_probability, self.confidence, d)?;
        if n > MAX_SCENARIOS {
            return Err(OptimError::invalid(
                "violation_probability",
                self.violation_probability,
                format!(
                    "needs {n} scenarios at confidence {} with {d} decision variables, more \
                     than {MAX_SCENARIOS}; raise it or the residual risk",
                    self.confidence
                ),
            ));
        }
        Ok(n)
    }

    /// The capture scenarios of stream indices `indices` (named `s{i}`): the nominal `initial`
    /// state with the drawn fields replacing their values (masses, EA and C as the scenario's
    /// overrides). Assumes validated settings.
    pub fn scenarios(
        &self,
        initial: &InitialState,
        indices: std::ops::Range<u64>,
    ) -> Vec<Scenario> {
        let ds = self.draws(indices.end);
        indices
            .map(|i| {
                let mut sc = Scenario {
                    name: format!("s{i}"),
                    tug_position_m: initial.tug_position_m,
                    debris_position_m: initial.debris_position_m,
                    tug_velocity_mps: initial.tug_velocity_mps,
                    debris_velocity_mps: initial.debris_velocity_mps,
                    stiffness_n: None,
                    damping_ns: None,
                    tug_mass_kg: None,
                    debris_mass_kg: None,
                    noise_seed: Some(noise_seed(self.seed, i)),
                };
                for ((param, _), v) in self.parameters.0.iter().zip(draw(&ds, i)) {
                    if let Dispersible::System(p) = param {
                        sc.set(*p, v);
                    }
                }
                sc
            })
            .collect()
    }

    /// The drawn values of stream index `i`, in the order of the parameters.
    pub(super) fn values(&self, i: u64) -> Vec<f64> {
        draw(&self.draws(i + 1), i)
    }
}

/// Validates the problem (`system.…`, `settings.…`) and then the uncertainty
/// (`uncertainty.…`) against its system and the nominal capture state.
pub(super) fn prepare<'a>(
    problem: &'a ElasticProblem,
    initial: &InitialState,
    u: &Uncertainty,
) -> Result<(&'a SystemParams, &'a ElasticSettings)> {
    problem.validate()?;
    if problem.settings.scenarios.is_some() {
        with_scenarios(&problem.settings, Vec::new())?;
    }
    u.validate(&problem.system, initial)
        .map_err(|e| e.within("uncertainty"))?;
    Ok((&problem.system, &problem.settings))
}

/// The settings of a robust solve: `s` with the drawn scenarios (a listed `scenarios` is an
/// error: they are drawn).
pub(super) fn with_scenarios(s: &ElasticSettings, drawn: Vec<Scenario>) -> Result<ElasticSettings> {
    if s.scenarios.is_some() {
        return Err(OptimError::invalid(
            "settings.scenarios",
            "a list",
            "must be null with an uncertainty: the scenarios are drawn from its parameters",
        ));
    }
    Ok(ElasticSettings {
        scenarios: Some(drawn),
        ..s.clone()
    })
}
