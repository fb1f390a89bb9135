//! The robust feedback design over drawn scenarios: the gains designed over N drawn
//! captures (each with its own sensor-noise stream), then the a-posteriori check on M fresh
//! ones.

use super::check::{check, PosterioriCheck};
use super::guarantee::Guarantee;
use super::settings::{prepare, with_scenarios, Uncertainty};
use crate::feedback::design_over;
use crate::{
    feedback_decision_variables, ElasticProblem, ElasticSettings, FeedbackDesign,
    FeedbackObjective, Observer, Result,
};
use serde::{Deserialize, Serialize};
use tether_sim::{InitialState, LawSpec};

/// The answer of [`robust_feedback_design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RobustFeedbackDesign {
    /// The design over the drawn scenarios.
    #[serde(flatten)]
    pub design: FeedbackDesign,
    /// The dispersed parameters.
    pub parameters: Vec<String>,
    /// The a-priori guarantee: not established (the design is non-convex).
    pub guarantee: Guarantee,
    /// The a-posteriori check on fresh samples (`null` when infeasible).
    pub check: Option<PosterioriCheck>,
}

/// A feedback design ([`crate::feedback_design`]) over the settings' `feedback.scenarios`
/// captures drawn from `u` (stream indices 0..N, each with the sensor-noise seed of its
/// index), then the a-posteriori check on `u.check_samples` fresh ones (indices N..N+M): a
/// fresh sample violates if it fails a requirement or, for the `peak_tension` objective, if
/// its peak exceeds the design's largest drawn peak.
///
/// **Guarantee.** The search is non-convex and its answer local; the convex Campi–Garatti
/// bound does not apply and no support set is computed, so [`Guarantee::applies`] is false.
/// The Clopper–Pearson bound of the check is valid (its samples are independent of the
/// design) and is the statement to use.
pub fn robust_feedback_design(
    problem: &ElasticProblem,
    initial: &InitialState,
    u: &Uncertainty,
    observer: &dyn Observer,
) -> Result<RobustFeedbackDesign> {
    let (system, s) = prepare(problem, initial, u)?;
    let d = feedback_decision_variables(s);
    let n = s.feedback.scenarios;
    let drawn = u.scenarios(initial, 0..n);
    let st = with_scenarios(s, drawn.clone())?;
    observer.message(&format!(
        "robust: feedback design over {n} drawn scenarios (d = {d}); no a-priori bound applies"
    ));
    let design = design_over(system, &st, &drawn, observer)?;
    let basis = format!(
        "the feedback design is a non-convex derivative-free search (a local optimum over \
         {n} drawn scenarios, d = {d}): the convex scenario bound does not apply and no \
         support set was computed, so no a-priori guarantee is established; the a-posteriori \
         check on fresh samples is valid"
    );
    let cap = peak_cap(s, design.peak_tension_n);
    let check = match (&design.law, design.thrust_n) {
        (Some(law), Some(f)) => Some(check(system, initial, law, f, &st, u, n, cap, observer)?),
        _ => None,
    };
    Ok(RobustFeedbackDesign {
        design,
        parameters: u.parameters.names(),
        guarantee: Guarantee::new(u, n, d, false, basis)?,
        check,
    })
}

/// The epigraph cap of a feedback design's check: its largest drawn peak for the
/// `peak_tension` objective, none for `work`.
fn peak_cap(s: &ElasticSettings, design_peak_n: f64) -> Option<f64> {
    match s.feedback.objective {
        FeedbackObjective::PeakTension => Some(design_peak_n),
        FeedbackObjective::Work => None,
    }
}

/// The a-posteriori check of a robust feedback design re-run from what its result states: the
/// designed `law` at `thrust_n` on the `samples` fresh captures drawn from `u` from stream
/// index `first_index` on (the same draws and sensor-noise seeds as the design's check), a
/// sample violating as in [`robust_feedback_design`] (`design_peak_n`: the design's largest
/// drawn peak, the cap of the `peak_tension` objective). `verify` compares it with the
/// stated check.
///
/// Errors: invalid settings or uncertainty, simulation errors, [`crate::OptimError::Cancelled`].
#[allow(clippy::too_many_arguments)]
pub fn rerun_feedback_check(
    problem: &ElasticProblem,
    initial: &InitialState,
    u: &Uncertainty,
    law: &LawSpec,
    thrust_n: f64,
    first_index: u64,
    samples: u64,
    design_peak_n: f64,
    observer: &dyn Observer,
) -> Result<PosterioriCheck> {
    let (system, s) = prepare(problem, initial, u)?;
    let u = Uncertainty {
        check_samples: samples,
        ..u.clone()
    };
    u.validate(system, initial)
        .map_err(|e| e.within("uncertainty"))?;
    let cap = peak_cap(s, design_peak_n);
    check(
        system,
        initial,
        law,
        thrust_n,
        s,
        &u,
        first_index,
        cap,
        observer,
    )
}
