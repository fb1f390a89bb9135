//! Design of an elastic feedforward law against the viscoelastic tether (issue 4, item 4):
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
//!    contact) and slack time after `settle_time_s`. Clarabel solves the LP
//!    min  w·(t + λ·mean_j ∇P_j·δ)/P_s + μ Σ σ_k
//!    s.t. P_j + ∇P_j·δ ≤ t·P_s (every j),  g_k + ∇g_k·δ ≤ σ_k, σ ≥ 0,  |δ_i| ≤ Δ_i, x + δ in
//!    bounds,
//!    where g_k are the scaled requirements (stretch ≥ 5 %, docking speed ≤ 99 % of the limit,
//!    peak ≤ 99 % of its limit, no slack after the settling time), λ = [`MEAN_PEAK_WEIGHT`]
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

use crate::error::{OptimError, Result};
use crate::problem::{Family, OptimiseSettings, Problem, ThrustSpec};
use crate::progress::Observer;
use crate::scenario::{
    evaluate_candidates, first_violation, ElasticObjective, ElasticProblem, ElasticSettings,
    Scenario, ScenarioOutcome,
};
use crate::solution::Status;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tether_sim::{FeedforwardOptions, LawSpec, SystemParams};

/// Weight λ of the mean peak in the objective J = max P + λ·mean P.
pub const MEAN_PEAK_WEIGHT: f64 = 0.1;
/// Least smallest-stretch (x1 − x2)/L the LP steps aim for: a margin against grazing contact.
pub const STRETCH_MARGIN: f64 = 0.05;
/// Fraction of the docking-speed and peak limits the LP steps aim for.
pub const LIMIT_FRACTION: f64 = 0.99;
/// Penalty μ on the scaled requirement slacks in the LP.
pub const PENALTY: f64 = 10.0;
/// Weight w of the objective in the restoration LP (before a passing design is found).
pub const RESTORATION_WEIGHT: f64 = 0.01;
/// Shaping times of the shaped seeds (s).
pub const SEED_SHAPING_S: [f64; 1] = [5.0];
/// Seed thrusts, as fractions of the thrust range.
pub const SEED_THRUST_FRACTIONS: [f64; 3] = [0.2, 0.3, 0.5];
/// Terms of the rigid optimiser's cosine law used as a seed reference.
pub const RIGID_SEED_TERMS: usize = 12;
/// Least shaping time the search may use (s).
pub const MIN_SHAPING_S: f64 = 0.5;
/// Bound on each harmonic parameter |θ_j|.
pub const MAX_HARMONIC_STEP: f64 = 1.0;

/// One search iteration, for the result's history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DesignIteration {
    /// Which start (0: the best seed).
    pub start: usize,
    /// Iteration (1-based, within its start).
    pub iteration: usize,
    /// Whether a step was accepted.
    pub accepted: bool,
    /// The current design passes every scenario × form.
    pub passes: bool,
    /// Largest peak tension over scenarios × forms at the current design (N).
    pub peak_tension_n: f64,
    /// Mean peak over scenarios × forms (N).
    pub mean_peak_tension_n: f64,
    /// Scaled violation (0 when passing).
    pub violation: f64,
    /// Thrust (N).
    pub thrust_n: f64,
    /// Trust radius after the iteration, relative to its initial value.
    pub trust_radius: f64,
    /// Improvement of J the LP predicted at the accepted (or last tried) step (N).
    pub predicted_n: f64,
}

/// The answer of [`design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Design {
    /// `optimal` (converged, passes), `not_converged` (passes, stopped by the iteration limit)
    /// or `infeasible` (no simulated design passed).
    pub status: Status,
    /// Why, or a note.
    pub message: Option<String>,
    /// The law (an `elastic_feedforward` spec `simulate` accepts); `null` if infeasible.
    pub law: Option<LawSpec>,
    /// Its thrust (N); `null` if infeasible.
    pub thrust_n: Option<f64>,
    /// Largest peak tension over scenarios × forms (N).
    pub peak_tension_n: Option<f64>,
    /// Where it occurs, `scenario/form`.
    pub peak_scenario: Option<String>,
    /// Mean peak over scenarios × forms (N).
    pub mean_peak_tension_n: Option<f64>,
    /// Outcomes of the returned design (of the closest candidate when infeasible).
    pub scenarios: Vec<ScenarioOutcome>,
    /// When infeasible: the candidate with the least violation, and its thrust.
    pub closest_law: Option<LawSpec>,
    /// Its thrust (N).
    pub closest_thrust_n: Option<f64>,
    /// The seed the search started from.
    pub seed: String,
    /// Trust-region iterations, over all starts.
    pub iterations: usize,
    /// Simulations run (scenario × form runs).
    pub simulations: usize,
    /// LPs solved by Clarabel.
    pub lp_solves: usize,
    /// One entry per iteration.
    pub history: Vec<DesignIteration>,
}

/// The searched family around one seed.
#[derive(Debug, Clone)]
struct Space {
    /// Full cosine coefficients of the seed reference.
    base: Vec<f64>,
    /// Whether the base is an odd series (c0 = 1, no even harmonics): the reference is then
    /// written as `odd_cosine`.
    odd: bool,
    harmonics: usize,
    /// Free thrust bounds, or `None` (fixed).
    thrust: Option<(f64, f64)>,
    fixed_thrust: f64,
    shaped: bool,
    limits: FeedforwardOptions,
    tk: f64,
}

impl Space {
    /// Bounds of each coordinate.
    fn bounds(&self) -> Vec<(f64, f64)> {
        let mut b = Vec::new();
        if let Some(r) = self.thrust {
            b.push(r);
        }
        for _ in 0..self.harmonics {
            b.push((-MAX_HARMONIC_STEP, MAX_HARMONIC_STEP));
        }
        if self.shaped {
            b.push((MIN_SHAPING_S.ln(), (self.tk / 2.0).max(MIN_SHAPING_S).ln()));
        }
        b
    }

    /// Initial trust radius and finite-difference step of each coordinate.
    fn scales(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut r, mut h) = (Vec::new(), Vec::new());
        if let Some((lo, hi)) = self.thrust {
            r.push((0.1 * (hi - lo)).max(5.0));
            h.push(0.25);
        }
        for _ in 0..self.harmonics {
            r.push(0.05);
            h.push(2e-3);
        }
        if self.shaped {
            r.push(0.5);
            h.push(0.02);
        }
        (r, h)
    }

    fn coefficients(&self, theta: &[f64]) -> Vec<f64> {
        let len = self.base.len().max(2 * self.harmonics + 2);
        let mut c = self.base.clone();
        c.resize(len, 0.0);
        for (j, t) in theta.iter().enumerate() {
            c[2 * j + 3] += t;
            c[1] -= t;
        }
        c
    }

    /// The law and thrust at x.
    fn decode(&self, x: &[f64]) -> (LawSpec, f64) {
        let mut i = 0;
        let thrust = if self.thrust.is_some() {
            i += 1;
            x[0]
        } else {
            self.fixed_thrust
        };
        let c = self.coefficients(&x[i..i + self.harmonics]);
        i += self.harmonics;
        let shaping = self.shaped.then(|| x[i].exp());
        let reference = if self.odd {
            LawSpec::OddCosine {
                coefficients: c.iter().skip(1).step_by(2).copied().collect(),
            }
        } else {
            LawSpec::Cosine { coefficients: c }
        };
        (
            LawSpec::elastic_feedforward(
                reference,
                FeedforwardOptions {
                    shaping_time_s: shaping,
                    ..self.limits
                },
            ),
            thrust,
        )
    }
}

/// A simulated candidate and its scores.
#[derive(Debug, Clone)]
struct Scored {
    outs: Vec<ScenarioOutcome>,
    pass: bool,
    max_peak: f64,
    mean_peak: f64,
    j: f64,
    viol: f64,
}

/// Per scenario × form metrics the LP linearises.
#[derive(Debug, Clone, Copy)]
struct Metrics {
    peak: f64,
    stretch: f64,
    /// Docking speed, NaN when not docked.
    speed: f64,
    /// Slack time after the settling time (0 without one).
    slack: f64,
}

fn metrics(o: &ScenarioOutcome, s: &ElasticSettings) -> Metrics {
    Metrics {
        peak: o.peak_tension_n,
        stretch: o.min_stretch,
        speed: o.docking_speed_mps.unwrap_or(f64::NAN),
        slack: s.settle_time_s.map_or(0.0, |t0| {
            let end = o.docking_time_s.unwrap_or(o.end_time_s);
            o.slack_intervals
                .iter()
                .map(|[a, b]| (b.min(end) - a.max(t0)).max(0.0))
                .sum()
        }),
    }
}

fn score(outs: Vec<ScenarioOutcome>, s: &ElasticSettings, tk: f64) -> Scored {
    let n = outs.len().max(1) as f64;
    let max_peak = outs
        .iter()
        .map(|o| o.peak_tension_n)
        .fold(f64::NEG_INFINITY, f64::max);
    let mean_peak = outs.iter().map(|o| o.peak_tension_n).sum::<f64>() / n;
    let mut viol = 0.0;
    for o in &outs {
        let m = metrics(o, s);
        viol += (0.01 - m.stretch).max(0.0);
        viol += f64::from(u8::from(o.collisions > 0));
        if !o.docked {
            viol += 1.0;
        } else if let Some(v) = s.max_docking_speed_mps {
            viol += ((m.speed - v) / v).max(0.0);
        }
        if let Some(p) = s.max_peak_tension_n {
            viol += ((m.peak - p) / p).max(0.0);
        }
        viol += m.slack / tk;
        // Any other broken requirement (the reel limits are built into the law, so this is
        // not expected) counts fully.
        viol += o
            .violations
            .iter()
            .filter(|v| {
                matches!(
                    v.requirement,
                    crate::scenario::Requirement::ReelSpeed
                        | crate::scenario::Requirement::ReelAccel
                )
            })
            .count() as f64;
    }
    let pass = outs.iter().all(|o| o.ok);
    Scored {
        pass,
        max_peak,
        mean_peak,
        j: max_peak + MEAN_PEAK_WEIGHT * mean_peak,
        viol: if pass { 0.0 } else { viol.max(1e-12) },
        outs,
    }
}

/// Is `a` better than `b` (passing first, then the objective; else the violation)?
fn better(a: &Scored, b: &Scored) -> bool {
    match (a.pass, b.pass) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.j < b.j,
        (false, false) => a.viol < b.viol,
    }
}

/// The rigid optimiser's peak-optimal cosine law at thrust `f`, optionally reel-speed limited:
/// its full cosine coefficients, or `None` if it has none to offer.
fn rigid_seed(system: &SystemParams, f: f64, speed: Option<f64>) -> Option<Vec<f64>> {
    let p = Problem {
        system: *system,
        settings: OptimiseSettings {
            family: Family::Cosine,
            terms: RIGID_SEED_TERMS,
            thrust_n: ThrustSpec::Fixed(f),
            max_reel_speed_mps: speed,
            ..OptimiseSettings::default()
        },
    };
    let sol = crate::solve::solve(&p).ok()?;
    if sol.status != Status::Optimal {
        return None;
    }
    Some(sol.law?.full_cosine_coefficients())
}

/// A seed: its family and starting point.
struct Seed {
    space: Space,
    x: Vec<f64>,
    label: String,
}

fn seeds(system: &SystemParams, s: &ElasticSettings, scenarios: &[Scenario]) -> Vec<Seed> {
    let (lo, hi) = s.thrust_n.bounds();
    let thrusts: Vec<f64> = if hi > lo {
        SEED_THRUST_FRACTIONS
            .iter()
            .map(|q| lo + q * (hi - lo))
            .collect()
    } else {
        vec![hi]
    };
    let limits = FeedforwardOptions {
        shaping_time_s: None,
        max_reel_speed_mps: s.max_reel_speed_mps,
        max_reel_accel_mps2: s.max_reel_accel_mps2,
    };
    let d_max = scenarios
        .iter()
        .map(|c| c.tug_position_m - c.debris_position_m)
        .fold(system.initial_length_m, f64::max);
    let ref_speed = s
        .max_reel_speed_mps
        .map(|v| 0.9 * v * system.initial_length_m / d_max);
    // Shapes: law (8), the user's law, then the rigid optima (solved in parallel).
    let mut shapes: Vec<(Vec<f64>, bool, String, Option<f64>)> =
        vec![(vec![1.0, 1.0], true, "law (8)".into(), None)];
    if let Some(law) = &s.law {
        let (reference, tau) = match law {
            LawSpec::ElasticFeedforward {
                reference,
                shaping_time_s,
                ..
            } => (reference.as_ref().clone(), *shaping_time_s),
            other => (other.clone(), None),
        };
        let odd = matches!(reference, LawSpec::OddCosine { .. });
        shapes.push((
            reference.full_cosine_coefficients(),
            odd,
            "the settings' law".into(),
            tau,
        ));
    }
    let mut rigid_jobs: Vec<(f64, Option<f64>)> = Vec::new();
    if s.design.rigid_seeds {
        rigid_jobs.extend(thrusts.iter().map(|&f| (f, None)));
    }
    if s.design.rigid_seeds && ref_speed.is_some() {
        rigid_jobs.extend(thrusts.iter().map(|&f| (f, ref_speed)));
    }
    let rigid: Vec<Option<Vec<f64>>> = rigid_jobs
        .par_iter()
        .map(|&(f, v)| rigid_seed(system, f, v))
        .collect();
    for ((f, v), c) in rigid_jobs.iter().zip(rigid) {
        if let Some(c) = c {
            let label = match v {
                Some(v) => format!("rigid optimum at {f:.1} N with |dl/dt| <= {v:.3} m/s"),
                None => format!("rigid optimum at {f:.1} N"),
            };
            shapes.push((c, false, label, None));
        }
    }
    let mut out = Vec::new();
    for (base, odd, label, tau) in shapes {
        let mut taus: Vec<Option<f64>> = vec![None];
        taus.extend(SEED_SHAPING_S.iter().map(|t| Some(*t)));
        if let Some(t) = tau {
            if !taus.contains(&Some(t)) {
                taus.push(Some(t));
            }
        }
        for tau in taus {
            for &f in &thrusts {
                let space = Space {
                    base: base.clone(),
                    odd,
                    harmonics: s.design.extra_harmonics,
                    thrust: (hi > lo).then_some((lo, hi)),
                    fixed_thrust: hi,
                    shaped: tau.is_some(),
                    limits,
                    tk: system.duration_s,
                };
                let mut x = Vec::new();
                if space.thrust.is_some() {
                    x.push(f);
                }
                x.extend(std::iter::repeat_n(0.0, space.harmonics));
                if let Some(t) = tau {
                    x.push(t.max(MIN_SHAPING_S).ln());
                }
                out.push(Seed {
                    space,
                    x,
                    label: format!(
                        "{label}, F = {f:.1} N, {}",
                        match tau {
                            Some(t) => format!("shaping {t} s"),
                            None => "natural transient".into(),
                        }
                    ),
                });
            }
        }
    }
    out
}

/// LP data at the current point.
struct Linear {
    /// Metrics at x, per scenario × form.
    m0: Vec<Metrics>,
    /// d(metric)/dx_i, per coordinate i then scenario × form.
    grad: Vec<Vec<Metrics>>,
    peak_scale: f64,
}

/// Builds and solves the LP for radius `radius` (per coordinate); returns δ and the predicted
/// J at x + δ, or `None` if Clarabel fails.
fn solve_step(
    lin: &Linear,
    x: &[f64],
    bounds: &[(f64, f64)],
    radius: &[f64],
    s: &ElasticSettings,
    tk: f64,
    restoring: bool,
) -> Result<Option<Vec<f64>>> {
    let n = x.len();
    let np = lin.m0.len();
    let ps = lin.peak_scale;
    // Requirement rows: (value g, gradient a) with g + a·δ ≤ σ.
    let mut req: Vec<(f64, Vec<f64>)> = Vec::new();
    for (j, m) in lin.m0.iter().enumerate() {
        let col = |f: &dyn Fn(&Metrics) -> f64| -> Vec<f64> {
            lin.grad.iter().map(|g| f(&g[j])).collect()
        };
        req.push((STRETCH_MARGIN - m.stretch, col(&|g| -g.stretch)));
        if let Some(v) = s.max_docking_speed_mps {
            if m.speed.is_finite() {
                req.push((
                    (m.speed - LIMIT_FRACTION * v) / v,
                    col(&|g| {
                        if g.speed.is_finite() {
                            g.speed / v
                        } else {
                            0.0
                        }
                    }),
                ));
            }
        }
        if let Some(p) = s.max_peak_tension_n {
            req.push(((m.peak - LIMIT_FRACTION * p) / p, col(&|g| g.peak / p)));
        }
        if s.settle_time_s.is_some() {
            req.push((m.slack / tk, col(&|g| g.slack / tk)));
        }
    }
    let nr = req.len();
    let nv = n + 1 + nr; // δ, t, σ
    let i_t = n;
    let w = if restoring { RESTORATION_WEIGHT } else { 1.0 };
    let mut q = vec![0.0; nv];
    q[i_t] = w;
    for (qi, g) in q.iter_mut().zip(&lin.grad) {
        let mean: f64 = g.iter().map(|g| g.peak).sum::<f64>() / np.max(1) as f64;
        *qi = w * MEAN_PEAK_WEIGHT * mean / ps;
    }
    for qk in q.iter_mut().skip(n + 1) {
        *qk = PENALTY;
    }
    // Dense rows, A x ≤ b.
    let mut a: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    for (j, m) in lin.m0.iter().enumerate() {
        let mut row: Vec<(usize, f64)> = (0..n).map(|i| (i, lin.grad[i][j].peak / ps)).collect();
        row.push((i_t, -1.0));
        a.push(row);
        b.push(-m.peak / ps);
    }
    for (k, (g, grad)) in req.iter().enumerate() {
        let mut row: Vec<(usize, f64)> = grad.iter().copied().enumerate().collect();
        row.push((n + 1 + k, -1.0));
        a.push(row);
        b.push(-g);
        a.push(vec![(n + 1 + k, -1.0)]);
        b.push(0.0);
    }
    for i in 0..n {
        let (lo, hi) = bounds[i];
        a.push(vec![(i, 1.0)]);
        b.push(radius[i].min(hi - x[i]).max(0.0));
        a.push(vec![(i, -1.0)]);
        b.push(radius[i].min(x[i] - lo).max(0.0));
    }
    let m = b.len();
    let mut trip = crate::sparse::Triplets::with_capacity(a.iter().map(Vec::len).sum());
    for row in a {
        // A non-finite sensitivity (a failed finite difference) carries no information.
        trip.push_row(row.into_iter().filter(|(_, v)| v.is_finite()));
    }
    let am = trip.csc(nv);
    let pm = CscMatrix::<f64>::zeros((nv, nv));
    let cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(m)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    let mut solver = DefaultSolver::new(&pm, &q, &am, &b, &cones, settings)
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    Ok(match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(sol.x[..n].to_vec()),
        _ => None,
    })
}

/// J predicted by the linear model at δ.
fn predicted_j(lin: &Linear, d: &[f64]) -> f64 {
    let np = lin.m0.len().max(1) as f64;
    let peaks: Vec<f64> = lin
        .m0
        .iter()
        .enumerate()
        .map(|(j, m)| {
            m.peak
                + d.iter()
                    .enumerate()
                    .map(|(i, di)| di * lin.grad[i][j].peak)
                    .sum::<f64>()
        })
        .collect();
    let max = peaks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    max + MEAN_PEAK_WEIGHT * peaks.iter().sum::<f64>() / np
}

/// Everything the search needs besides its start.
struct Ctx<'a> {
    system: &'a SystemParams,
    s: &'a ElasticSettings,
    scenarios: &'a [Scenario],
    per: usize,
    tk: f64,
    observer: &'a dyn Observer,
    /// Iterations done over all starts, and the budget (starts × iterations), for progress.
    done: std::sync::atomic::AtomicU64,
    budget: u64,
}

/// The end of one trust-region search.
struct Searched {
    x: Vec<f64>,
    cur: Scored,
    iterations: usize,
    converged: bool,
    note: String,
    sims: usize,
    lp_solves: usize,
    history: Vec<DesignIteration>,
}

/// The trust-region SLP from `x` (simulated: `cur`) in `space`; see the module docs.
fn search(
    ctx: &Ctx<'_>,
    space: &Space,
    mut x: Vec<f64>,
    mut cur: Scored,
    start: usize,
) -> Result<Searched> {
    let (system, s, scenarios, per, tk) = (ctx.system, ctx.s, ctx.scenarios, ctx.per, ctx.tk);
    let bounds = space.bounds();
    let (radius0, steps) = space.scales();
    let mut scale = 1.0f64;
    // Below this every coordinate's radius is under its finite-difference step.
    let min_scale = steps
        .iter()
        .zip(&radius0)
        .map(|(h, r)| h / r)
        .fold(f64::INFINITY, f64::min);
    let mut out = Searched {
        x: Vec::new(),
        cur: cur.clone(),
        iterations: 0,
        converged: false,
        note: String::new(),
        sims: 0,
        lp_solves: 0,
        history: Vec::new(),
    };
    let n = x.len();
    if n == 0 {
        out.x = x;
        out.converged = true;
        out.note = "nothing to search: fixed thrust and no harmonics".into();
        return Ok(out);
    }
    while out.iterations < s.design.max_iterations {
        out.iterations += 1;
        // Sensitivities: the n perturbed designs, simulated together.
        let mut pert = Vec::with_capacity(n);
        let mut signs = Vec::with_capacity(n);
        for i in 0..n {
            let mut xp = x.clone();
            let h = if x[i] + steps[i] <= bounds[i].1 {
                steps[i]
            } else {
                -steps[i]
            };
            xp[i] += h;
            signs.push(h);
            pert.push(space.decode(&xp));
        }
        let fd = evaluate_candidates(system, s, scenarios, &pert);
        out.sims += n * per;
        let m0: Vec<Metrics> = cur.outs.iter().map(|o| metrics(o, s)).collect();
        let zero = Metrics {
            peak: 0.0,
            stretch: 0.0,
            speed: 0.0,
            slack: 0.0,
        };
        let grad: Vec<Vec<Metrics>> = fd
            .iter()
            .zip(&signs)
            .map(|(r, h)| match r {
                Ok(outs) => outs
                    .iter()
                    .zip(&m0)
                    .map(|(o, a)| {
                        let b = metrics(o, s);
                        let d = |u: f64, v: f64| {
                            if u.is_finite() && v.is_finite() {
                                (u - v) / h
                            } else {
                                0.0
                            }
                        };
                        Metrics {
                            peak: d(b.peak, a.peak),
                            stretch: d(b.stretch, a.stretch),
                            speed: d(b.speed, a.speed),
                            slack: d(b.slack, a.slack),
                        }
                    })
                    .collect(),
                Err(_) => vec![zero; m0.len()],
            })
            .collect();
        let lin = Linear {
            m0,
            grad,
            peak_scale: cur.max_peak.abs().max(1.0),
        };
        let mut accepted = false;
        let mut predicted = 0.0;
        let mut tries = 0;
        while !accepted && tries < 3 && scale >= min_scale {
            tries += 1;
            let mut steps_tried: Vec<(Vec<f64>, f64)> = Vec::new();
            for frac in [1.0, 0.5, 0.25] {
                let r: Vec<f64> = radius0.iter().map(|r| r * scale * frac).collect();
                out.lp_solves += 1;
                if let Some(d) = solve_step(&lin, &x, &bounds, &r, s, tk, !cur.pass)? {
                    if d.iter().zip(&steps).any(|(di, h)| di.abs() >= 0.5 * h)
                        && !steps_tried.iter().any(|(e, _)| e == &d)
                    {
                        steps_tried.push((d, frac));
                    }
                }
            }
            if steps_tried.is_empty() {
                scale /= 4.0;
                continue;
            }
            predicted = cur.j - predicted_j(&lin, &steps_tried[0].0);
            if cur.pass && predicted < s.design.tolerance_n {
                out.converged = true;
                out.note = format!(
                    "the linear model predicts {predicted:.3} N of improvement, below design.tolerance_n"
                );
                break;
            }
            let trial: Vec<(LawSpec, f64)> = steps_tried
                .iter()
                .map(|(d, _)| {
                    let xt: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + b).collect();
                    space.decode(&xt)
                })
                .collect();
            let res = evaluate_candidates(system, s, scenarios, &trial);
            out.sims += trial.len() * per;
            let mut pick: Option<(usize, Scored)> = None;
            for (k, r) in res.into_iter().enumerate() {
                let Ok(outs) = r else { continue };
                let sc = score(outs, s, tk);
                let ok = if cur.pass {
                    sc.pass && sc.j < cur.j
                } else {
                    sc.pass || sc.viol < cur.viol
                };
                if ok && pick.as_ref().is_none_or(|(_, b)| better(&sc, b)) {
                    pick = Some((k, sc));
                }
            }
            match pick {
                Some((k, sc)) => {
                    let (d, frac) = &steps_tried[k];
                    x = x.iter().zip(d).map(|(a, b)| a + b).collect();
                    cur = sc;
                    accepted = true;
                    if *frac == 1.0 {
                        scale = (scale * 2.0).min(4.0);
                    } else {
                        scale *= frac;
                    }
                }
                None => scale /= 4.0,
            }
        }
        let (_, thrust) = space.decode(&x);
        out.history.push(DesignIteration {
            start,
            iteration: out.iterations,
            accepted,
            passes: cur.pass,
            peak_tension_n: cur.max_peak,
            mean_peak_tension_n: cur.mean_peak,
            violation: cur.viol,
            thrust_n: thrust,
            trust_radius: scale,
            predicted_n: predicted,
        });
        let d = ctx.done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        ctx.observer.progress(d.min(ctx.budget), ctx.budget);
        if ctx.observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        ctx.observer.message(&format!(
            "design: start {start}, iteration {}: {} peak {:.2} N (mean {:.2} N), F = {thrust:.2} N, {}, radius {scale:.3}",
            out.iterations,
            if cur.pass { "passes," } else { "fails," },
            cur.max_peak,
            cur.mean_peak,
            if accepted { "step accepted" } else { "no step accepted" }
        ));
        if out.converged {
            break;
        }
        if !accepted && scale < min_scale {
            out.converged = cur.pass;
            out.note = "the trust region shrank below the finite-difference steps".into();
            break;
        }
    }
    out.x = x;
    out.cur = cur;
    Ok(out)
}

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
        // The settings' starting law must build.
        let sys = first.system(system).with_thrust(s.thrust_n.bounds().1);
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
    let cands: Vec<(LawSpec, f64)> = seeds.iter().map(|sd| sd.space.decode(&sd.x)).collect();
    let results = evaluate_candidates(system, s, &scenarios, &cands);
    let mut sims = cands.len() * ctx.per;
    let mut lp_solves = 0;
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
    observer.message(&format!(
        "design: {} seeds simulated ({} pass); searching from the best {}",
        seeds.len(),
        scored.iter().filter(|(_, sc)| sc.pass).count(),
        s.design.starts.min(scored.len())
    ));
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
        let r = search(&ctx, &seed.space, seed.x.clone(), sc, start)?;
        sims += r.sims;
        lp_solves += r.lp_solves;
        iterations += r.iterations;
        history.extend(r.history.iter().cloned());
        if best.as_ref().is_none_or(|(_, b)| better(&r.cur, &b.cur)) {
            best = Some((k, r));
        }
    }
    let Some((k0, r)) = best else {
        return Err(OptimError::Solver("the design search ran no start".into()));
    };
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
        iterations,
        simulations: sims,
        lp_solves,
        history,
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
    Ok(d)
}
