//! Running scenarios: one job per (law, thrust, scenario) under every form, in parallel with
//! rayon and collected in input order; `evaluate` with progress and cancellation.

use crate::error::Result;
use rayon::prelude::*;
use tether_sim::{simulate, LawSpec, LengthLaw, SystemParams, TensionForm};

use super::capture::Scenario;
use super::outcome::{outcome, ScenarioOutcome};
use super::problem::ElasticProblem;
use super::settings::ElasticSettings;

/// One job of an evaluation: a thrust, a scenario (index) and the forms to run.
pub(crate) struct Job<'a> {
    pub system: SystemParams,
    pub law: &'a LawSpec,
    pub index: usize,
    pub scenario: &'a Scenario,
}

/// Runs one scenario under every form. The law is built once per scenario, on the system it
/// plans with ([`SystemParams::plan_for`]: the problem's masses, EA and C at the candidate's
/// thrust, with the scenario's capture state): a feedforward law's stretch and a feedback
/// law's T_ref do not know a scenario's overridden masses, EA or C, which only its run sees.
pub(crate) fn run_job(
    job: &Job<'_>,
    forms: &[TensionForm],
    s: &ElasticSettings,
) -> Result<Vec<ScenarioOutcome>> {
    let sys = job.scenario.system(&job.system);
    let init = job.scenario.initial_state();
    let spec = job.scenario.law_spec(job.law);
    let law = LengthLaw::build(&spec, &job.system.plan_for(&sys), &init)
        .map_err(|e| job.scenario.build_error(job.index, e))?;
    let set = s.sim_settings();
    forms
        .iter()
        .map(|&form| {
            let run = simulate(&sys.with_tension(form), &law, &init, &set)
                .map_err(|e| job.scenario.sim_error(job.index, e))?;
            Ok(outcome(
                job.scenario,
                sys.duration_s,
                sys.thrust_n,
                form,
                &law,
                &run,
                s,
            ))
        })
        .collect()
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

impl ElasticProblem {
    /// [`evaluate`] of `law` at `system.thrust_n`.
    pub fn evaluate(&self, law: &LawSpec) -> Result<Vec<ScenarioOutcome>> {
        evaluate_observed(self, law, &crate::Silent)
    }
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
