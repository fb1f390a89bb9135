//! Design of an elastic feedforward law against the viscoelastic tether (docs/elastic.md, "Optimised designs"):
//! objective `peak_tension` with `"model": "viscoelastic"` — the least peak tension over every
//! scenario × form, subject to every requirement of [`crate::scenario`] in every scenario ×
//! form, with the winch limits of the settings built into the law.
//!
//! **The design.** An `elastic_feedforward` law ([`tether_sim::FeedforwardLaw`]) whose
//! `max_reel_speed_mps` / `max_reel_accel_mps2` are the settings' (so its commanded length
//! respects them exactly, through the winch limiter), with free parameters x:
//! - the thrust F (when `thrust_n` is a range);
//! - the reference's shape: full cosine coefficients c = c_base + Σ_j θ_j (e_{2j+1} − e_1),
//!   j = 1..`design.extra_harmonics` (each direction keeps Σ c_k = 2 and Σ (−1)^k c_k = 0, so
//!   every x meets the boundary conditions (4)); c_base is law (8) or a rigid optimum;
//! - ln τ, the shaping time (`shaping_time_s`), when the chosen seed is shaped.
//!
//! **Method.**
//! 1. *Seeds*, simulated together in parallel: law (8) and the rigid optimiser's peak-optimal
//!    cosine law (12 terms, at the seed thrust; once without and once with a reel-speed limit
//!    scaled so the reference, stretched to the largest captured separation, stays under
//!    90 % of the winch's), at thrusts 20 %, 30 % and 50 % up the thrust range, with the
//!    natural transient and with τ = 5 s; plus the settings' `law` if given. The best seed
//!    (passing with the least objective, else the least violation) and the next
//!    `design.starts − 1` each start a search; the best end point is the answer.
//! 2. *Trust-region SLP.* At the current x, forward differences (all n perturbed designs
//!    simulated together, in parallel) give the sensitivities of each scenario × form's peak
//!    tension, docking speed, smallest stretch (x1 − x2)/L (the collision margin: 0 at
//!    contact), slack time after `settle_time_s` and the shortfall below `min_tension_n` after
//!    it. Clarabel solves the LP
//!    min  w·(t + λ·mean_j ∇P_j·δ)/P_s + μ Σ σ_k
//!    s.t. P_j + ∇P_j·δ ≤ t·P_s (every j),  g_k + ∇g_k·δ ≤ σ_k, σ ≥ 0,  |δ_i| ≤ Δ_i, x + δ in
//!    bounds,
//!    where g_k are the scaled requirements (stretch ≥ 5 %, docking speed ≤ 99 % of the limit,
//!    peak ≤ 99 % of its limit, no slack and no tension below `min_tension_n` after the
//!    settling time), λ = [`MEAN_PEAK_WEIGHT`]
//!    breaks ties when one scenario pins the maximum (a stretched capture starts at
//!    T(0) = EA ε0 − C L̇(0) d0/L0², which no design below the winch limit can lower), and
//!    the elastic slacks σ make every LP feasible. While no design passes, w = 0.01: the LP is
//!    a *feasibility restoration* step that reduces the violation first. The LP is solved at
//!    radii Δ, Δ/2 and Δ/4 and the three candidates are simulated together; the best is
//!    accepted if, once the search has a passing design, it passes every scenario × form and
//!    lowers the objective, and before that, if it passes or lowers the violation. Δ doubles
//!    after a full-radius success and falls fourfold after a failure.
//! 3. It stops when the LP predicts less than `design.tolerance_n` of improvement, when Δ falls
//!    below the finite-difference steps, or after `design.max_iterations` iterations.
//!
//! The objective is J = max_j P_j + λ·mean_j P_j, with P_j the peak tension of scenario × form
//! j (at step ends and events, as `simulate` reports it); the result reports the max and the
//! mean separately. Least thrust is not a design objective here: for a given law it is
//! [`crate::threshold::min_thrust`].
//!
//! **What it guarantees.** Every design it returns (status `optimal` or `not_converged` with a
//! law) was simulated in every scenario × form with the settings' integrator and passes every
//! requirement there at that simulation tolerance; its outcomes are the `scenarios` of the
//! result (the same numbers [`crate::scenario::evaluate`] gives for the returned law and
//! thrust). The search is deterministic: the same answer on any number of threads.
//!
//! **What it does not guarantee.** Optimality beyond a local one in the searched family (the
//! peak and the margins are non-smooth in x: slack phases, taut snaps and collisions switch on
//! and off, so finite differences can mislead; the trust region only rejects bad steps).
//! Nothing between the simulated scenarios (another capture state, EA or mass) and nothing
//! the elastic model leaves out. Peaks are taken at integrator step ends and events, so a peak
//! between step ends may be slightly underestimated.
//!
//! ```
//! use tether_optim::{ElasticSettings, Forms, Scenario};
//! use tether_optim::{design, ElasticProblem, Status};
//! use tether_sim::SystemParams;
//! let mut s = ElasticSettings {
//!     tension: Forms::both(),
//!     max_reel_speed_mps: Some(1.0),
//!     max_docking_speed_mps: Some(0.1),
//!     // Two of the paper's cases (the default is all four, a–d).
//!     scenarios: Some(vec![Scenario::at_rest("b", 17.0), Scenario::at_rest("d", 26.0)]),
//!     ..ElasticSettings::default()
//! };
//! s.design.starts = 1; // a short search for the example
//! s.design.max_iterations = 2;
//! s.design.rigid_seeds = false;
//! let d = design(&ElasticProblem { system: SystemParams::table1(), settings: s }, &tether_optim::Silent)?;
//! assert!(matches!(d.status, Status::Optimal | Status::NotConverged));
//! assert!(d.scenarios.iter().all(|o| o.ok)); // simulated: every scenario × form passes
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

mod report;
mod score;
mod search;
mod space;
mod step;
mod tuning;

pub use report::{Design, DesignIteration};
// The scoring of simulated candidates, shared with the feedback design.
pub(crate) use score::{score as score_outcomes, Scored};

use crate::error::{OptimError, Result};
use crate::progress::Observer;
use crate::scenario::{evaluate_candidates, first_violation, ElasticObjective, ElasticProblem};
use crate::solution::Status;
use tether_sim::LawSpec;

use score::*;
use search::*;
use space::*;

/// Designs an elastic feedforward law for every scenario × form of `s` (objective
/// `peak_tension`, `"model": "viscoelastic"`): see the module docs for the method and what the
/// result guarantees. `system.thrust_n` is ignored (the thrust is `s.thrust_n`, fixed or free).
/// `observer` hears of each iteration (done of starts × max iterations) and may cancel between
/// iterations ([`OptimError::Cancelled`]).
///
/// Errors: an invalid problem (`system.…`, `settings.…`; the settings' starting law that
/// cannot be built: `settings.law.…`), or every seed failing to build or integrate (the first
/// such error). A problem with no passing design found is not an error: status `infeasible`,
/// with the closest candidate.
pub fn design(problem: &ElasticProblem, observer: &dyn Observer) -> Result<Design> {
    problem.validate()?;
    let (system, s) = (&problem.system, &problem.settings);
    if s.objective != ElasticObjective::PeakTension {
        return Err(OptimError::invalid(
            "settings.objective",
            format!("{:?}", s.objective.name()),
            "must be \"peak_tension\" for a design (min_thrust is threshold::min_thrust)",
        ));
    }
    let scenarios = problem.scenarios();
    if let (Some(law), Some(first)) = (&s.law, scenarios.first()) {
        // The settings' starting law must build (on the system it plans with).
        let sys = system.with_thrust(s.thrust_n.bounds().1);
        tether_sim::LengthLaw::build(law, &sys, &first.initial_state())
            .map_err(|e| crate::scenario::settings_law_path(OptimError::Sim(e)))?;
    }
    let ctx = Ctx {
        system,
        s,
        scenarios: &scenarios,
        per: scenarios.len() * s.tension.list().len(),
        tk: system.duration_s,
        observer,
        done: std::sync::atomic::AtomicU64::new(0),
        budget: (s.design.starts * s.design.max_iterations).max(1) as u64,
    };
    observer.progress(0, ctx.budget);
    let seeds = seeds(system, s, &scenarios);
    // Every seed simulated and scored, best first.
    let scored = scored_seeds(&ctx, &seeds)?;
    // The search from each of the best seeds; the best end kept.
    let starts = run_starts(&ctx, &seeds, scored)?;
    Ok(report(s, &seeds, starts))
}

/// The seeds simulated together and scored, best first (a stable sort: ties keep the seed
/// order), each with its index; the first error if none could be simulated.
fn scored_seeds(ctx: &Ctx<'_>, seeds: &[Seed]) -> Result<Vec<(usize, Scored)>> {
    let (system, s, scenarios) = (ctx.system, ctx.s, ctx.scenarios);
    let cands: Vec<(LawSpec, f64)> = seeds.iter().map(|sd| sd.space.decode(&sd.x)).collect();
    let results = evaluate_candidates(system, s, scenarios, &cands);
    let mut first_err: Option<OptimError> = None;
    let mut scored: Vec<(usize, Scored)> = Vec::new();
    for (k, r) in results.into_iter().enumerate() {
        match r {
            Ok(outs) => scored.push((k, score(outs, s, ctx.tk))),
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    if scored.is_empty() {
        return Err(first_err.unwrap_or_else(|| {
            OptimError::Solver("the design search has no seed to start from".into())
        }));
    }
    // The best seeds, best first (a stable sort: ties keep the seed order).
    scored.sort_by(|(_, a), (_, b)| {
        if better(a, b) {
            std::cmp::Ordering::Less
        } else if better(b, a) {
            std::cmp::Ordering::Greater
        } else {
            std::cmp::Ordering::Equal
        }
    });
    ctx.observer.message(&format!(
        "design: {} seeds simulated ({} pass); searching from the best {}",
        seeds.len(),
        scored.iter().filter(|(_, sc)| sc.pass).count(),
        s.design.starts.min(scored.len())
    ));
    Ok(scored)
}

/// The searches from the best `design.starts` seeds: the best end (with its seed's index),
/// every iteration, and the counts over all starts and the seeds' runs.
struct Starts {
    best: (usize, Searched),
    history: Vec<DesignIteration>,
    iterations: usize,
    sims: usize,
    lp_solves: usize,
}

/// Searches from each of the best seeds in turn (cancelled between starts), keeping the best
/// end.
fn run_starts(ctx: &Ctx<'_>, seeds: &[Seed], scored: Vec<(usize, Scored)>) -> Result<Starts> {
    let (s, observer) = (ctx.s, ctx.observer);
    let mut sims = seeds.len() * ctx.per;
    let mut lp_solves = 0;
    let mut best: Option<(usize, Searched)> = None;
    let mut history = Vec::new();
    let mut iterations = 0;
    for (start, (k, sc)) in scored.into_iter().take(s.design.starts).enumerate() {
        let seed = &seeds[k];
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        observer.message(&format!(
            "design: start {start} from {} ({}, peak {:.1} N)",
            seed.label,
            if sc.pass { "passes" } else { "fails" },
            sc.max_peak
        ));
        let r = search(ctx, &seed.space, seed.x.clone(), sc, start)?;
        sims += r.sims;
        lp_solves += r.lp_solves;
        iterations += r.iterations;
        history.extend(r.history.iter().cloned());
        if best.as_ref().is_none_or(|(_, b)| better(&r.cur, &b.cur)) {
            best = Some((k, r));
        }
    }
    let Some(best) = best else {
        return Err(OptimError::Solver("the design search ran no start".into()));
    };
    Ok(Starts {
        best,
        history,
        iterations,
        sims,
        lp_solves,
    })
}

/// The Design of the best end: its law and thrust if it passes (optimal when the search
/// converged, else not converged), else infeasible with the closest candidate and what it
/// breaks first.
fn report(s: &crate::scenario::ElasticSettings, seeds: &[Seed], starts: Starts) -> Design {
    let (k0, r) = starts.best;
    let space = &seeds[k0].space;
    let (law, thrust) = space.decode(&r.x);
    let cur = r.cur;
    let peak_at = cur
        .outs
        .iter()
        .max_by(|a, b| a.peak_tension_n.total_cmp(&b.peak_tension_n))
        .map(|o| format!("{}/{}", o.scenario, o.tension.name()));
    let mut d = Design {
        status: Status::Optimal,
        message: None,
        law: None,
        thrust_n: None,
        peak_tension_n: Some(cur.max_peak),
        peak_scenario: peak_at,
        mean_peak_tension_n: Some(cur.mean_peak),
        scenarios: Vec::new(),
        closest_law: None,
        closest_thrust_n: None,
        seed: seeds[k0].label.clone(),
        iterations: starts.iterations,
        simulations: starts.sims,
        lp_solves: starts.lp_solves,
        history: starts.history,
    };
    if cur.pass {
        d.law = Some(law);
        d.thrust_n = Some(thrust);
        if r.converged {
            d.message = Some(format!(
                "locally optimal in the searched family (from {}): {}",
                seeds[k0].label, r.note
            ));
        } else {
            d.status = Status::NotConverged;
            d.message = Some(format!(
                "stopped after design.max_iterations = {} iterations; the design passes every scenario but may improve",
                s.design.max_iterations
            ));
        }
    } else {
        d.status = Status::Infeasible;
        let what = match first_violation(&cur.outs) {
            Some((o, v)) => format!(
                "scenario {} under {} {} ({})",
                o.scenario,
                o.tension.name(),
                v.message,
                v.requirement.name()
            ),
            None => "a run failed".into(),
        };
        d.message = Some(format!(
            "no simulated design passes every scenario × form; the closest (F = {thrust:.1} N) fails: {what}"
        ));
        d.closest_law = Some(law);
        d.closest_thrust_n = Some(thrust);
        d.peak_tension_n = None;
        d.mean_peak_tension_n = None;
        d.peak_scenario = None;
    }
    d.scenarios = cur.outs;
    d
}
