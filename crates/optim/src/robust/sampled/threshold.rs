//! The robust thrust threshold of a given law over drawn scenarios.

use super::check::{check, FailedSample, PosterioriCheck};
use super::guarantee::Guarantee;
use super::settings::{prepare, with_scenarios, Uncertainty};
use crate::{ElasticObjective, ElasticProblem, ElasticSettings, Observer, Result, Status};
use serde::{Deserialize, Serialize};
use tether_sim::{InitialState, LawSpec};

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
