//! The robust feedforward design over drawn scenarios.

use super::check::{check, PosterioriCheck};
use super::guarantee::Guarantee;
use super::settings::{prepare, with_scenarios, Uncertainty};
use crate::{ElasticObjective, ElasticProblem, ElasticSettings, Observer, Result, Status};
use serde::{Deserialize, Serialize};
use tether_sim::{InitialState, LawSpec};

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
