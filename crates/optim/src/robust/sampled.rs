//! Robust viscoelastic designs by the scenario approach (Campi & Garatti): [`Uncertainty`]
//! (the dispersed parameters, ε, β, the check), the drawn [`Scenario`]s, [`robust_min_thrust`]
//! and [`robust_design`], and what their results guarantee ([`Guarantee`]) and observed
//! ([`PosterioriCheck`]). See `docs/robust.md`, "Viscoelastic tether: the scenario approach".

use crate::dispersion::{draw, DispersionSettings, Parameters};
use crate::stats::{
    campi_garatti_bound, clopper_pearson, clopper_pearson_upper, scenario_min_samples,
    scenario_sample_size, Interval,
};
use crate::{
    evaluate, first_violation, ElasticObjective, ElasticProblem, ElasticSettings, Observer,
    OptimError, Result, Scenario, Silent, Status,
};
use serde::{Deserialize, Serialize};
use tether_sim::{FieldPath, InitialState, LawSpec, Param, SystemParams};

/// Most scenarios a robust solve may draw (N): 1375 for ε = 0.01, β = 10⁻⁶, d = 1; 10⁵ allows
/// ε down to about 10⁻⁴ at that β.
pub const MAX_SCENARIOS: u64 = 100_000;

/// Most check samples (M).
pub const MAX_CHECK_SAMPLES: u64 = 1_000_000;

/// Check samples simulated between two checks of [`Observer::cancelled`].
const CHECK_CHUNK: usize = 256;

/// Failed check samples listed in a result.
pub const LISTED_FAILURES: usize = 10;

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
        for (param, _) in &self.parameters.0 {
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
        self.draws(0).validate(system, initial)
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
                };
                for ((param, _), v) in self.parameters.0.iter().zip(draw(&ds, i)) {
                    sc.set(*param, v);
                }
                sc
            })
            .collect()
    }

    /// The drawn values of stream index `i`, in the order of the parameters.
    fn values(&self, i: u64) -> Vec<f64> {
        draw(&self.draws(i + 1), i)
    }
}

/// The a-priori guarantee of a scenario design, and whether it applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Guarantee {
    /// N: scenarios drawn (stream indices 0..N).
    pub scenarios: u64,
    /// d: decision variables the count was sized for.
    pub decision_variables: u64,
    /// ε.
    pub violation_probability: f64,
    /// β, the residual risk.
    pub residual_risk: f64,
    /// Σ_{i<d} C(N, i) εⁱ (1 − ε)^(N−i) ≤ β: the probability, over the draw of the N
    /// scenarios, that a convex scenario design violates with probability above ε.
    pub a_priori_bound: f64,
    /// The sufficient N ≥ (2/ε)(ln(1/β) + d), for comparison.
    pub sufficient_scenarios: u64,
    /// Whether "P(violation) ≤ ε with confidence 1 − β" is established for this result.
    pub applies: bool,
    /// Why it does or does not apply, in words.
    pub basis: String,
}

impl Guarantee {
    fn new(u: &Uncertainty, n: u64, d: u64, applies: bool, basis: String) -> Result<Self> {
        Ok(Self {
            scenarios: n,
            decision_variables: d,
            violation_probability: u.violation_probability,
            residual_risk: u.confidence,
            a_priori_bound: campi_garatti_bound(n, u.violation_probability, d)?,
            sufficient_scenarios: scenario_sample_size(u.violation_probability, u.confidence, d)?,
            applies,
            basis,
        })
    }
}

/// A check sample that violated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FailedSample {
    /// Stream index (a scenario `s{index}`).
    pub index: u64,
    /// The drawn values, in the order of the parameters.
    pub values: Vec<f64>,
    /// What failed first: `form: message (requirement)`, or the peak above the design's.
    pub failure: String,
}

/// The a-posteriori check on fresh samples: valid whatever the design method, since the
/// samples are independent of the design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PosterioriCheck {
    /// M.
    pub samples: u64,
    /// Their first stream index (N): they are indices N..N+M.
    pub first_index: u64,
    /// Samples failing a requirement under some tension form.
    pub requirement_failures: u64,
    /// Samples whose peak tension exceeds the design's peak over the drawn scenarios (the
    /// epigraph constraint of a peak design); `null` for a thrust threshold.
    pub peak_exceedances: Option<u64>,
    /// Samples violating either: k.
    pub violations: u64,
    /// k / M.
    pub rate: f64,
    /// Level of `upper_bound`.
    pub confidence: f64,
    /// One-sided Clopper–Pearson upper bound on P(violation) at `confidence`.
    pub upper_bound: f64,
    /// Two-sided 95 % Clopper–Pearson interval.
    pub ci95: Interval,
    /// Largest peak tension over the check runs (N).
    pub peak_tension_n: f64,
    /// The first violating samples (at most [`LISTED_FAILURES`]).
    pub failed: Vec<FailedSample>,
}

/// Runs `law` at `thrust` on the check samples and counts the violations (`peak_cap`: the
/// design's peak, for the epigraph part).
#[allow(clippy::too_many_arguments)]
fn check(
    system: &SystemParams,
    initial: &InitialState,
    law: &LawSpec,
    thrust: f64,
    s: &ElasticSettings,
    u: &Uncertainty,
    n: u64,
    peak_cap: Option<f64>,
    observer: &dyn Observer,
) -> Result<PosterioriCheck> {
    let m = u.check_samples;
    let all = u.scenarios(initial, n..n + m);
    let sys = system.with_thrust(thrust);
    let (mut req_fail, mut exceed, mut viol) = (0u64, 0u64, 0u64);
    let mut peak = f64::NEG_INFINITY;
    let mut failed = Vec::new();
    observer.message(&format!(
        "robust: a-posteriori check on {m} fresh samples at F = {thrust:.4} N"
    ));
    for (c, chunk) in all.chunks(CHECK_CHUNK).enumerate() {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        let mut sc = s.clone();
        sc.scenarios = Some(chunk.to_vec());
        let outs = evaluate(
            &ElasticProblem {
                system: sys,
                settings: sc,
            },
            law,
            &Silent,
        )?;
        let forms = s.tension.list().len().max(1);
        for (k, runs) in outs.chunks(forms).enumerate() {
            let index = n + (c * CHECK_CHUNK + k) as u64;
            let p = runs
                .iter()
                .map(|o| o.peak_tension_n)
                .fold(f64::NEG_INFINITY, f64::max);
            peak = peak.max(p);
            let bad_req = runs.iter().any(|o| !o.ok);
            let bad_peak = peak_cap.is_some_and(|cap| p > cap);
            req_fail += u64::from(bad_req);
            exceed += u64::from(bad_peak);
            if bad_req || bad_peak {
                viol += 1;
                if failed.len() < LISTED_FAILURES {
                    let failure = match first_violation(runs) {
                        Some((o, v)) => format!(
                            "{}: {} ({})",
                            o.tension.name(),
                            v.message,
                            v.requirement.name()
                        ),
                        None => format!(
                            "peak tension {p:.3} N above the design's {:.3} N",
                            peak_cap.unwrap_or(f64::NAN)
                        ),
                    };
                    failed.push(FailedSample {
                        index,
                        values: u.values(index),
                        failure,
                    });
                }
            }
        }
    }
    Ok(PosterioriCheck {
        samples: m,
        first_index: n,
        requirement_failures: req_fail,
        peak_exceedances: peak_cap.map(|_| exceed),
        violations: viol,
        rate: viol as f64 / m as f64,
        confidence: u.check_confidence,
        upper_bound: clopper_pearson_upper(viol, m, u.check_confidence)?,
        ci95: clopper_pearson(viol, m, 0.95)?,
        peak_tension_n: peak,
        failed,
    })
}

/// Validates the problem (`system.…`, `settings.…`) and then the uncertainty
/// (`uncertainty.…`) against its system and the nominal capture state.
fn prepare<'a>(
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
fn with_scenarios(s: &ElasticSettings, drawn: Vec<Scenario>) -> Result<ElasticSettings> {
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

/// The answer of [`robust_min_thrust`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RobustThreshold {
    /// `optimal` (a thrust passes every drawn scenario) or `infeasible`.
    pub status: Status,
    /// The threshold search's message.
    pub message: Option<String>,
    /// The law whose thrust was sought.
    pub law: LawSpec,
    /// The least thrust passing every drawn scenario × form (N), to `thrust_tolerance_n`.
    pub thrust_n: Option<f64>,
    /// The highest simulated thrust below it that fails in some drawn scenario (N).
    pub failing_below_n: Option<f64>,
    /// The dispersed parameters (the order of every `values` list).
    pub parameters: Vec<String>,
    /// The drawn scenarios failing at `failing_below_n`: those that set the threshold (the
    /// support scenarios of the d = 1 program).
    pub binding: Vec<FailedSample>,
    /// Evidence that passing is not monotone in the thrust (a failure above a pass), in words.
    pub non_monotone: Vec<String>,
    /// The a-priori guarantee and whether it applies.
    pub guarantee: Guarantee,
    /// The a-posteriori check at `thrust_n` (`null` when infeasible).
    pub check: Option<PosterioriCheck>,
    /// Threshold rounds.
    pub rounds: usize,
    /// Simulations of the threshold search (the check's M × forms not included).
    pub simulations: usize,
}

/// The least thrust at which `law` meets every requirement of `problem.settings` for a random
/// system and capture state drawn from `u`, with the scenario approach: N scenarios
/// ([`Uncertainty::scenario_count`] for d = 1) drawn from `u` around `problem.system` and the
/// nominal `initial` state, the thrust threshold over all of them ([`crate::min_thrust`] with
/// `scenarios: Some(drawn)`), then the a-posteriori check on M fresh samples.
///
/// **Guarantee.** The threshold is the largest of the per-scenario thresholds F_i; if pass/fail
/// is monotone in F in every scenario this is a convex scenario program with one decision
/// variable, and with probability at least 1 − β over the draw, a new system fails at the
/// returned thrust with probability at most ε ([`Guarantee::applies`] is then true; it is
/// false when the search saw a failure above a pass, or nothing passes). The check's
/// Clopper–Pearson bound holds either way.
///
/// Errors name paths relative to the call's inputs: the problem (`system.…`, `settings.…`;
/// `settings.scenarios` must be null), the law (`law.…`), the uncertainty (`uncertainty.…`,
/// e.g. `uncertainty.parameters.thrust_n`); a run that fails to integrate;
/// [`OptimError::Cancelled`].
pub fn robust_min_thrust(
    problem: &ElasticProblem,
    initial: &InitialState,
    law: &LawSpec,
    u: &Uncertainty,
    observer: &dyn Observer,
) -> Result<RobustThreshold> {
    let (system, s) = prepare(problem, initial, u)?;
    let n = u.scenario_count(1).map_err(|e| e.within("uncertainty"))?;
    let drawn = u.scenarios(initial, 0..n);
    let st = with_scenarios(
        &ElasticSettings {
            objective: ElasticObjective::MinThrust,
            law: Some(law.clone()),
            ..s.clone()
        },
        drawn,
    )?;
    observer.message(&format!(
        "robust: threshold over {n} drawn scenarios (ε = {}, β = {})",
        u.violation_probability, u.confidence
    ));
    let th = crate::min_thrust(
        &ElasticProblem {
            system: *system,
            settings: st.clone(),
        },
        law,
        observer,
    )?;
    let index_of = |name: &str| name.strip_prefix('s').and_then(|i| i.parse::<u64>().ok());
    let mut binding: Vec<FailedSample> = Vec::new();
    for o in th.scenarios_below.iter().filter(|o| !o.ok) {
        let Some(i) = index_of(&o.scenario) else {
            continue;
        };
        if binding.iter().any(|b| b.index == i) {
            continue;
        }
        let failure = o.first_violation().map_or(String::new(), |v| {
            format!(
                "{}: {} ({})",
                o.tension.name(),
                v.message,
                v.requirement.name()
            )
        });
        binding.push(FailedSample {
            index: i,
            values: u.values(i),
            failure,
        });
    }
    let non_monotone: Vec<String> = th
        .non_monotone
        .iter()
        .map(|nm| {
            format!(
                "passes at {} N, fails at {} N: {}",
                nm.passes_n, nm.fails_n, nm.failure
            )
        })
        .collect();
    let ok = th.status == Status::Optimal;
    let (applies, basis) = if !ok {
        (
            false,
            "no thrust in the range passes every drawn scenario: nothing is guaranteed".into(),
        )
    } else if !non_monotone.is_empty() {
        (
            false,
            "passing was seen to be non-monotone in the thrust, so the threshold program is \
             not convex and the Campi–Garatti bound does not apply; rely on the a-posteriori \
             check"
                .into(),
        )
    } else {
        (
            true,
            format!(
                "convex scenario program with d = 1 (the threshold is the largest per-scenario \
                 threshold when pass/fail is monotone in F, which no tested thrust \
                 contradicted): P(violation) <= {} with confidence 1 - {}, for i.i.d. draws from \
                 the stated distributions and within the model",
                u.violation_probability, u.confidence
            ),
        )
    };
    let check = match th.thrust_n {
        Some(f) if ok => Some(check(system, initial, law, f, &st, u, n, None, observer)?),
        _ => None,
    };
    Ok(RobustThreshold {
        status: th.status,
        message: th.message,
        law: law.clone(),
        thrust_n: th.thrust_n,
        failing_below_n: th.failing_below_n,
        parameters: u.parameters.names(),
        binding,
        non_monotone,
        guarantee: Guarantee::new(u, n, 1, applies, basis)?,
        check,
        rounds: th.rounds,
        simulations: th.simulations,
    })
}

/// The answer of [`robust_design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RobustDesign {
    /// The design's status (`optimal`, `not_converged` with a passing law, `infeasible`).
    pub status: Status,
    /// The design's message.
    pub message: Option<String>,
    /// The law (an `elastic_feedforward` spec), passing every drawn scenario × form.
    pub law: Option<LawSpec>,
    /// Its thrust (N).
    pub thrust_n: Option<f64>,
    /// Largest peak tension over the drawn scenarios × forms (N): the epigraph level τ the
    /// check compares fresh samples with.
    pub peak_tension_n: Option<f64>,
    /// Where, `scenario/form`.
    pub peak_scenario: Option<String>,
    /// The dispersed parameters.
    pub parameters: Vec<String>,
    /// The a-priori guarantee (not established for this non-convex design).
    pub guarantee: Guarantee,
    /// The a-posteriori check (`null` when infeasible).
    pub check: Option<PosterioriCheck>,
    /// Trust-region iterations.
    pub iterations: usize,
    /// Simulations of the design (the check's not included).
    pub simulations: usize,
    /// LPs solved.
    pub lp_solves: usize,
}

/// d of a feedforward design: its free parameters — the `extra_harmonics` shape
/// coefficients θ_j (a1 is fixed by the boundary conditions, eq. (7)), the shaping time, and
/// the thrust when it is free. The shaping time is counted even when the chosen seed is
/// unshaped, so d is an upper bound (more scenarios, never fewer).
pub fn design_decision_variables(s: &ElasticSettings) -> u64 {
    let (lo, hi) = s.thrust_n.bounds();
    (s.design.extra_harmonics + 1 + usize::from(hi > lo)) as u64
}

/// A feedforward design (objective `peak_tension`, [`crate::design`]) over N scenarios drawn
/// from `u` (N from the convex bound for d = [`design_decision_variables`]), then the
/// a-posteriori check on M fresh samples: a fresh sample violates if it fails a requirement
/// or its peak exceeds the design's largest drawn peak.
///
/// **Guarantee.** The trust-region design is non-convex and returns a local solution, so the
/// convex Campi–Garatti bound does not apply: [`Guarantee::applies`] is false. A guarantee
/// would rest on the size of a support (compression) set (Campi, Garatti & Ramponi, IEEE TAC
/// 63(12), 2018), which is not computed. The a-posteriori Clopper–Pearson bound of the check
/// is valid (the check samples are independent of the design) and is the statement to use.
///
/// Errors: as [`robust_min_thrust`], and those of [`crate::design`].
pub fn robust_design(
    problem: &ElasticProblem,
    initial: &InitialState,
    u: &Uncertainty,
    observer: &dyn Observer,
) -> Result<RobustDesign> {
    let (system, s) = prepare(problem, initial, u)?;
    let d = design_decision_variables(s);
    let n = u.scenario_count(d).map_err(|e| e.within("uncertainty"))?;
    let st = with_scenarios(
        &ElasticSettings {
            objective: ElasticObjective::PeakTension,
            ..s.clone()
        },
        u.scenarios(initial, 0..n),
    )?;
    observer.message(&format!(
        "robust: feedforward design over {n} drawn scenarios (d = {d}, ε = {}, β = {})",
        u.violation_probability, u.confidence
    ));
    let ds = crate::design(
        &ElasticProblem {
            system: *system,
            settings: st.clone(),
        },
        observer,
    )?;
    let basis = format!(
        "the trust-region design is non-convex (a local optimum), so the convex bound \
         with d = {d} does not apply and no support set was computed: the a-priori guarantee \
         is not established; the a-posteriori check is valid"
    );
    let check = match (&ds.law, ds.thrust_n) {
        (Some(law), Some(f)) => Some(check(
            system,
            initial,
            law,
            f,
            &st,
            u,
            n,
            ds.peak_tension_n,
            observer,
        )?),
        _ => None,
    };
    Ok(RobustDesign {
        status: ds.status,
        message: ds.message,
        law: ds.law,
        thrust_n: ds.thrust_n,
        peak_tension_n: ds.peak_tension_n,
        peak_scenario: ds.peak_scenario,
        parameters: u.parameters.names(),
        guarantee: Guarantee::new(u, n, d, false, basis)?,
        check,
        iterations: ds.iterations,
        simulations: ds.simulations,
        lp_solves: ds.lp_solves,
    })
}
