//! The search of a feedback design over a list of scenarios, and its answer.

use super::space::Space;
use crate::design::{score_outcomes, Scored};
use crate::dfo::{minimise, Score, StopReason};
use crate::error::Result;
use crate::scenario::{evaluate_candidates, first_violation, ElasticSettings, FeedbackObjective};
use crate::{ElasticProblem, Observer, Scenario, Status};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};
use tether_sim::{LawSpec, SystemParams};

/// How the search went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FeedbackSearch {
    /// Candidates evaluated (each in every scenario × form).
    pub evaluations: usize,
    /// CMA-ES generations over all runs.
    pub generations: usize,
    /// Runs (1 + restarts made).
    pub runs: usize,
    /// Why the last run stopped.
    pub stop: StopReason,
}

/// The answer of [`feedback_design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FeedbackDesign {
    /// `optimal` (the search converged on a passing design: a local optimum, the problem is
    /// non-convex), `not_converged` (passes, stopped by its budget) or `infeasible` (no
    /// candidate passed every scenario × form).
    pub status: Status,
    /// Why, or a note.
    pub message: Option<String>,
    /// The designed `tension_feedback` law; `null` if infeasible.
    pub law: Option<LawSpec>,
    /// Its thrust (N); `null` if infeasible.
    pub thrust_n: Option<f64>,
    /// The best candidate's gain k_T (m/s per N), passing or not.
    pub k_t: f64,
    /// Its k_L (1/s).
    pub k_l: f64,
    /// Its k_T schedule when `feedback.schedule_s` names knots (k_T there, k_L = `k_l`);
    /// absent for constant gains.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule: Vec<tether_sim::GainKnot>,
    /// Its thrust (N).
    pub candidate_thrust_n: f64,
    /// What was minimised.
    pub objective: FeedbackObjective,
    /// The objective's value at the best candidate (N for `peak_tension`, J for `work`).
    pub objective_value: f64,
    /// Largest peak tension over scenarios × forms (N).
    pub peak_tension_n: f64,
    /// Where, `scenario/form`.
    pub peak_scenario: String,
    /// Mean peak over scenarios × forms (N).
    pub mean_peak_tension_n: f64,
    /// Largest work of the tension over scenarios × forms (J).
    pub max_tether_work_j: f64,
    /// Scenarios × forms simulated per candidate.
    pub runs_per_candidate: usize,
    /// Of them, the best candidate's failing runs.
    pub failing_runs: usize,
    /// Its first failure, `scenario/form: message (requirement)`.
    pub first_failure: Option<String>,
    /// Its aggregated violation (0 when it passes).
    pub violation: f64,
    /// The search.
    pub search: FeedbackSearch,
    /// Scenario × form runs simulated.
    pub simulations: usize,
}

/// Designs the gains (and the thrust when `thrust_n` is a range) of the settings'
/// `tension_feedback` law over the settings' scenarios (listed, or the paper's cases).
///
/// Errors: invalid settings (the law must be a `tension_feedback` law with constant gains),
/// simulation errors of the starting law, [`crate::OptimError::Cancelled`].
pub fn feedback_design(
    problem: &ElasticProblem,
    observer: &dyn Observer,
) -> Result<FeedbackDesign> {
    problem.validate()?;
    let scenarios = problem.settings.scenario_list(&problem.system);
    design_over(&problem.system, &problem.settings, &scenarios, observer)
}

/// The search over `scenarios` (validated settings).
pub(crate) fn design_over(
    system: &SystemParams,
    s: &ElasticSettings,
    scenarios: &[Scenario],
    observer: &dyn Observer,
) -> Result<FeedbackDesign> {
    let space = Space::new(s, system)?;
    let tk = system.duration_s;
    let runs = scenarios.len() * s.tension.list().len().max(1);
    let simulations = AtomicUsize::new(0);
    let run = |x: &[f64]| -> Result<Scored> {
        let (law, f) = space.law_at(x);
        simulations.fetch_add(runs, Ordering::Relaxed);
        let mut out = evaluate_candidates(system, s, scenarios, &[(law, f)]);
        let outs = out.pop().unwrap_or_else(|| Ok(Vec::new()))?;
        Ok(score_outcomes(outs, s, tk))
    };
    // The start is run first: an error of the law (not of a candidate's gains) is the caller's.
    run(&space.start)?;
    let objective = s.feedback.objective;
    let value = |sc: &Scored| match objective {
        FeedbackObjective::PeakTension => sc.j,
        FeedbackObjective::Work => max_work(sc),
    };
    let mut search = s.feedback.search.clone();
    search.start = Some(space.start.clone());
    let f = |x: &[f64]| match run(x) {
        Ok(sc) => Score {
            objective: value(&sc),
            violation: sc.viol,
        },
        // A candidate whose run fails (a non-finite state) ranks last.
        Err(_) => Score {
            objective: f64::INFINITY,
            violation: f64::INFINITY,
        },
    };
    observer.message(&format!(
        "feedback: CMA-ES over {} variables, {} scenario × form runs a candidate",
        space.bounds.dim(),
        runs
    ));
    let m = minimise(&space.bounds, &search, &f, observer)?;
    let best = run(&m.best.x)?;
    Ok(report(
        &space,
        &m.best.x,
        &best,
        value(&best),
        objective,
        &m,
        runs,
        &simulations,
    ))
}

fn max_work(sc: &Scored) -> f64 {
    sc.outs
        .iter()
        .map(|o| o.tether_work_j)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[allow(clippy::too_many_arguments)]
fn report(
    space: &Space,
    x: &[f64],
    best: &Scored,
    value: f64,
    objective: FeedbackObjective,
    m: &crate::dfo::Minimum,
    runs: usize,
    simulations: &AtomicUsize,
) -> FeedbackDesign {
    let (law, f) = space.law_at(x);
    let peak = best
        .outs
        .iter()
        .max_by(|a, b| a.peak_tension_n.total_cmp(&b.peak_tension_n));
    let (status, message) = match (best.pass, m.stop) {
        (false, _) => (
            Status::Infeasible,
            Some(format!(
                "no candidate passed every scenario × form in {} evaluations; the closest \
                 violates {:.4} (widen the gain box, the thrust range or the winch limits)",
                m.evaluations, best.viol
            )),
        ),
        (true, StopReason::Converged | StopReason::Stalled) => (
            Status::Optimal,
            Some("a local optimum of a non-convex search (CMA-ES), not a certified one".into()),
        ),
        (true, _) => (
            Status::NotConverged,
            Some("passes every scenario × form; the search stopped at its budget".into()),
        ),
    };
    FeedbackDesign {
        status,
        message,
        law: best.pass.then(|| law.clone()),
        thrust_n: best.pass.then_some(f),
        k_t: x[0],
        k_l: x[1],
        schedule: space.schedule_at(x),
        candidate_thrust_n: f,
        objective,
        objective_value: value,
        peak_tension_n: best.max_peak,
        peak_scenario: peak.map_or_else(String::new, |o| {
            format!("{}/{}", o.scenario, o.tension.name())
        }),
        mean_peak_tension_n: best.mean_peak,
        max_tether_work_j: max_work(best),
        runs_per_candidate: runs,
        failing_runs: best.outs.iter().filter(|o| !o.ok).count(),
        first_failure: first_violation(&best.outs).map(|(o, v)| {
            format!(
                "{}/{}: {} ({})",
                o.scenario,
                o.tension.name(),
                v.message,
                v.requirement.name()
            )
        }),
        violation: best.viol,
        search: FeedbackSearch {
            evaluations: m.evaluations,
            generations: m.generations,
            runs: m.runs,
            stop: m.stop,
        },
        simulations: simulations.load(Ordering::Relaxed),
    }
}
