//! The driver of a search: runs with restarts, evaluation in parallel, the budget, the stopping
//! tests and cancellation; the best point over every run.

use super::cmaes::{Params, State};
use super::rank::{Ranking, Score};
use super::settings::{Bounds, DfoSettings, MAX_DFO_POPULATION};
use crate::distribution::SampleStream;
use crate::error::{OptimError, Result};
use crate::progress::Observer;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Generations without an improvement of the run's best (in the ranking's level) beyond the
/// tolerance, after which a run stops.
const STALL_GENERATIONS: usize = 30;

/// A point and its score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Evaluated {
    /// The point (inside the box).
    pub x: Vec<f64>,
    /// Its score.
    pub score: Score,
}

/// Why the last run stopped.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Step and spread of the objective below the tolerance.
    Converged,
    /// No improvement over many generations.
    Stalled,
    /// `max_generations` reached.
    Generations,
    /// `max_evaluations` reached.
    Evaluations,
}

/// What [`minimise`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Minimum {
    /// The best point of every run (by the ranking).
    pub best: Evaluated,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Generations over all runs.
    pub generations: usize,
    /// Runs made (1 + restarts used).
    pub runs: usize,
    /// Why the last run stopped.
    pub stop: StopReason,
}

/// Minimises `f` over `bounds` (see the module's documentation). `f` is called from rayon's
/// threads, on points inside the box; errors are in the settings' fields, or
/// [`OptimError::Cancelled`] when `observer` asks, checked each generation.
pub fn minimise<F>(
    bounds: &Bounds,
    settings: &DfoSettings,
    f: &F,
    observer: &dyn Observer,
) -> Result<Minimum>
where
    F: Fn(&[f64]) -> Score + Sync,
{
    settings.validate(bounds)?;
    let n = bounds.dim();
    let start = match &settings.start {
        Some(s) => bounds.unit_of(s),
        None => vec![0.5; n],
    };
    let x0 = bounds.point_of(&start);
    let mut best = Evaluated {
        score: f(&x0),
        x: x0,
    };
    let mut spent = 1usize;
    let (mut generations, mut runs) = (0usize, 0usize);
    let mut stop = StopReason::Evaluations;
    let mut lambda = settings.first_population(n);
    for r in 0..=settings.restarts {
        if spent + lambda > settings.max_evaluations {
            break;
        }
        let mean = bounds.unit_of(&best.x);
        let stream = SampleStream::new(settings.seed, r as u64);
        let mut state = State::new(Params::new(n, lambda), mean, settings.initial_step, stream);
        let out = one_run(bounds, settings, f, observer, &mut state, &mut spent)?;
        generations += out.generations;
        runs += 1;
        stop = out.stop;
        if settings
            .ranking
            .compare(&out.best.score, &best.score)
            .is_lt()
        {
            best = out.best;
        }
        lambda = (2 * lambda).min(MAX_DFO_POPULATION);
    }
    Ok(Minimum {
        best,
        evaluations: spent,
        generations,
        runs,
        stop,
    })
}

/// What one run found.
struct RunOutcome {
    best: Evaluated,
    generations: usize,
    stop: StopReason,
}

/// Generations of one run until a stopping test holds.
fn one_run<F>(
    bounds: &Bounds,
    settings: &DfoSettings,
    f: &F,
    observer: &dyn Observer,
    state: &mut State,
    spent: &mut usize,
) -> Result<RunOutcome>
where
    F: Fn(&[f64]) -> Score + Sync,
{
    let ranking = settings.ranking;
    let mut best: Option<Evaluated> = None;
    let (mut last_gain, mut level) = (0usize, f64::INFINITY);
    for g in 0..settings.max_generations {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        if *spent + state.p.lambda > settings.max_evaluations {
            return Ok(finish(best, g, StopReason::Evaluations));
        }
        let ranked = evaluate_generation(bounds, ranking, f, state);
        *spent += ranked.len();
        let top = &ranked[0];
        if best
            .as_ref()
            .is_none_or(|b| ranking.compare(&top.1.score, &b.score).is_lt())
        {
            best = Some(top.1.clone());
        }
        let now = ranking.level(&best.as_ref().map_or(top.1.score, |b| b.score));
        if !level.is_finite() || now < level - settings.tolerance * level.abs().max(1.0) {
            (level, last_gain) = (now, g);
        }
        let units: Vec<Vec<f64>> = ranked.iter().map(|(u, _)| u.clone()).collect();
        state.update(&units);
        let first = ranking.level(&ranked[0].1.score);
        let last = ranking.level(&ranked[ranked.len() - 1].1.score);
        if state.spread() < settings.tolerance && (last - first).abs() <= settings.tolerance {
            return Ok(finish(best, g + 1, StopReason::Converged));
        }
        if g >= last_gain + STALL_GENERATIONS {
            return Ok(finish(best, g + 1, StopReason::Stalled));
        }
    }
    Ok(finish(
        best,
        settings.max_generations,
        StopReason::Generations,
    ))
}

/// Samples a generation, evaluates it in parallel (collected in sampling order) and ranks it
/// (a stable sort: ties keep that order). Each entry: unit-cube point (repaired), evaluation.
fn evaluate_generation<F>(
    bounds: &Bounds,
    ranking: Ranking,
    f: &F,
    state: &mut State,
) -> Vec<(Vec<f64>, Evaluated)>
where
    F: Fn(&[f64]) -> Score + Sync,
{
    let units: Vec<Vec<f64>> = state
        .sample()
        .into_iter()
        .map(|y| y.into_iter().map(|u| u.clamp(0.0, 1.0)).collect())
        .collect();
    let mut out: Vec<(Vec<f64>, Evaluated)> = units
        .into_par_iter()
        .map(|u| {
            let x = bounds.point_of(&u);
            let score = f(&x);
            (u, Evaluated { x, score })
        })
        .collect();
    out.sort_by(|a, b| ranking.compare(&a.1.score, &b.1.score));
    out
}

fn finish(best: Option<Evaluated>, generations: usize, stop: StopReason) -> RunOutcome {
    RunOutcome {
        // A run makes at least one generation before any test but the budget's, which the
        // caller checks before starting a run; an empty run keeps a point of the box.
        best: best.unwrap_or(Evaluated {
            x: Vec::new(),
            score: Score {
                objective: f64::INFINITY,
                violation: f64::INFINITY,
            },
        }),
        generations,
        stop,
    }
}
