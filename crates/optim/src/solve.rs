//! The certified solve: sampled LP (lp.rs), exchange of the exact violators (roots of the
//! derivative from the colleague matrix) until the exact extrema meet the constraints, then the
//! certificate, raising the tightening δ of T_min by the deficit if it falls short.

use crate::basis::{Basis, Scales};
use crate::bound;
use crate::certificate::{certify, Certificate, Limits};
use crate::error::Result;
use crate::lp::{solve_lp, uniform_grid, GridPoint, LpLevels, LpObjective, LpOutcome};
use crate::problem::{Objective, Problem, ThrustSpec};
use crate::series::u_to_t;
use crate::solution::{Solution, Status};
use tether_sim::chebyshev::{self, eval_t};
use tether_sim::{Rigid, SeriesLaw, SystemParams};

/// Most exchange rounds per certified LP sequence.
pub const MAX_EXCHANGE_ROUNDS: usize = 40;
/// Most tightening rounds (re-solves after a failed certificate).
pub const MAX_TIGHTENING_ROUNDS: usize = 5;
/// Initial tightening of T_min, relative to the tension scale M·L0ω²/2 + T_min.
pub const TIGHTENING_REL: f64 = 1e-6;

/// Per-problem constants.
pub(crate) struct Ctx<'a> {
    pub p: SystemParams,
    pub problem: &'a Problem,
    pub basis: Basis,
    pub sc: Scales,
    pub limits: Limits,
}

impl<'a> Ctx<'a> {
    pub fn new(problem: &'a Problem) -> Result<Self> {
        problem.validate()?;
        let s = &problem.settings;
        Ok(Self {
            p: problem.system,
            problem,
            basis: Basis::new(s.family, s.terms),
            sc: Scales::new(&problem.system),
            limits: Limits {
                min_tension_n: s.min_tension_n,
                reel_in_only: s.reel_in_only,
                max_reel_speed_mps: s.max_reel_speed_mps,
                max_reel_accel_mps2: s.max_reel_accel_mps2,
            },
        })
    }

    fn tension_scale(&self) -> f64 {
        self.sc.tension + self.limits.min_tension_n
    }
}

/// Tightenings of each constraint (same units as the constraint).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Deltas {
    pub t: f64,
    pub q: f64,
    pub v: f64,
    pub a: f64,
}

impl Deltas {
    fn initial(ctx: &Ctx) -> Self {
        Self {
            t: TIGHTENING_REL * ctx.tension_scale(),
            q: TIGHTENING_REL,
            v: TIGHTENING_REL * ctx.limits.max_reel_speed_mps.unwrap_or(1.0),
            a: TIGHTENING_REL * ctx.limits.max_reel_accel_mps2.unwrap_or(1.0),
        }
    }

    fn levels(&self, ctx: &Ctx, thrust_min: f64, thrust_max: Option<f64>) -> LpLevels {
        let l = &ctx.limits;
        LpLevels {
            tension_floor: l.min_tension_n + self.t,
            reel_floor: l.reel_in_only.then_some(self.q),
            speed_cap: l.max_reel_speed_mps.map(|v| v - self.v),
            accel_cap: l.max_reel_accel_mps2.map(|a| a - self.a),
            thrust_min,
            thrust_max,
        }
    }
}

/// A converged exchange.
#[derive(Debug, Clone)]
pub(crate) struct Iterate {
    pub v: Vec<f64>,
    pub thrust: f64,
    pub reduced: bool,
}

/// How an exchange ended.
pub(crate) enum Exchange {
    Done(Iterate),
    Infeasible,
    NotConverged(String, Option<Iterate>),
}

/// Counters over a solve.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Counters {
    pub rounds: usize,
    pub lp_solves: usize,
}

/// Candidates for extrema of a T-series: both ends and the roots of its derivative.
fn critical_points(series: &[f64]) -> Vec<f64> {
    let mut c = chebyshev::roots_in_unit_interval(&chebyshev::derivative(series));
    c.push(-1.0);
    c.push(1.0);
    c
}

/// The exact violators of the constraints for coefficients `c`, thrust `f` and epigraph `tau`.
/// Each violator is `(x, reel)`: `reel` when a reel constraint (reel-in, speed, acceleration)
/// is violated there, so that the point gets reel rows too.
fn violators(
    ctx: &Ctx,
    lv: &LpLevels,
    c: &[f64],
    f: f64,
    tau: Option<f64>,
    d: &Deltas,
) -> Vec<(f64, bool)> {
    let tol_n = ctx.problem.settings.tolerance_n;
    let tol_floor = tol_n.min(0.5 * d.t);
    let ts = ctx.sc.tension_series(c, f);
    let crit = critical_points(&ts);
    let mut out = Vec::new();
    for &x in &crit {
        let v = eval_t(&ts, x);
        if v < lv.tension_floor - tol_floor || tau.is_some_and(|t| v > t + tol_n) {
            out.push((x, false));
        }
        if let Some(ac) = lv.accel_cap {
            let a = -ctx.sc.accel * (v - ts[0]) / ctx.sc.tension;
            if a.abs() > ac + 0.5 * d.a {
                out.push((x, true));
            }
        }
    }
    if lv.reel_floor.is_some() || lv.speed_cap.is_some() {
        let q = u_to_t(&Scales::reel_u_series(c));
        if let Some(qf) = lv.reel_floor {
            for x in critical_points(&q) {
                if eval_t(&q, x) < qf - 0.5 * d.q {
                    out.push((x, true));
                }
            }
        }
        if let Some(vc) = lv.speed_cap {
            // Extrema of L̇ in t are where L̈ = 0.
            let acc = ctx.sc.accel_series(c);
            for x in chebyshev::roots_in_unit_interval(&acc) {
                let s = (1.0 - x * x).max(0.0).sqrt();
                if (ctx.sc.rate * s * eval_t(&q, x)).abs() > vc + 0.5 * d.v {
                    out.push((x, true));
                }
            }
        }
    }
    out
}

/// Runs the exchange on `grid` (which it extends) for fixed tightenings.
pub(crate) fn exchange(
    ctx: &Ctx,
    grid: &mut Vec<GridPoint>,
    objective: LpObjective,
    lv: &LpLevels,
    d: &Deltas,
    k: &mut Counters,
) -> Result<Exchange> {
    let mut last: Option<Iterate> = None;
    for _ in 0..MAX_EXCHANGE_ROUNDS {
        k.rounds += 1;
        k.lp_solves += 1;
        let (v, thrust, tau, reduced) = match solve_lp(&ctx.basis, &ctx.sc, grid, objective, lv)? {
            LpOutcome::Solved {
                v,
                thrust,
                tau,
                reduced,
            } => (v, thrust, tau, reduced),
            LpOutcome::Infeasible => return Ok(Exchange::Infeasible),
            LpOutcome::Failed(msg) => return Ok(Exchange::NotConverged(msg, last)),
        };
        let c = ctx.basis.full(&v);
        let tau = (objective == LpObjective::MinPeak).then_some(tau);
        let new = violators(ctx, lv, &c, thrust, tau, d);
        let it = Iterate { v, thrust, reduced };
        let mut added = false;
        for (x, reel) in new {
            match grid.iter_mut().find(|g| (g.x - x).abs() <= 1e-13) {
                Some(g) if reel && !g.reel_rows => {
                    g.reel_rows = true;
                    added = true;
                }
                Some(_) => {}
                None => {
                    grid.push(GridPoint::new(&ctx.basis, x, reel));
                    added = true;
                }
            }
        }
        if !added {
            // Converged (or stalled at the LP's accuracy: the certificate decides).
            return Ok(Exchange::Done(it));
        }
        last = Some(it);
    }
    Ok(Exchange::NotConverged(
        format!("the exchange did not converge in {MAX_EXCHANGE_ROUNDS} rounds"),
        last,
    ))
}

/// The outcome of a certified LP sequence.
pub(crate) enum Certified {
    Done(Iterate, Certificate),
    Infeasible,
    NotConverged(String, Option<(Iterate, Option<Certificate>)>),
}

/// Exchange, certify, and raise the tightenings by the deficits until the certificate passes.
pub(crate) fn certified(
    ctx: &Ctx,
    objective: LpObjective,
    thrust_min: f64,
    thrust_max: Option<f64>,
    k: &mut Counters,
) -> Result<Certified> {
    let mut d = Deltas::initial(ctx);
    let mut grid = uniform_grid(&ctx.basis, ctx.problem.settings.samples);
    let mut last = None;
    for _ in 0..MAX_TIGHTENING_ROUNDS {
        let lv = d.levels(ctx, thrust_min, thrust_max);
        let it = match exchange(ctx, &mut grid, objective, &lv, &d, k)? {
            Exchange::Done(it) => it,
            Exchange::Infeasible => return Ok(Certified::Infeasible),
            Exchange::NotConverged(m, it) => {
                return Ok(Certified::NotConverged(m, it.map(|i| (i, None))))
            }
        };
        let c = ctx.basis.full(&it.v);
        let cert = certify(&ctx.sc, &c, it.thrust, &ctx.limits, d.t);
        if cert.certified {
            return Ok(Certified::Done(it, cert));
        }
        let [dt, dq, dv, da] = cert.deficits();
        d.t += 2.0 * dt + if dt > 0.0 { d.t } else { 0.0 };
        d.q += 2.0 * dq + if dq > 0.0 { d.q } else { 0.0 };
        d.v += 2.0 * dv + if dv > 0.0 { d.v } else { 0.0 };
        d.a += 2.0 * da + if da > 0.0 { d.a } else { 0.0 };
        last = Some((it, Some(cert)));
    }
    Ok(Certified::NotConverged(
        format!("the certificate still failed after {MAX_TIGHTENING_ROUNDS} tightening rounds"),
        last,
    ))
}

/// Fills a solution from a law and thrust: exact extrema (`tether_sim::Rigid`), work, bound.
pub(crate) fn build(
    ctx: &Ctx,
    status: Status,
    message: Option<String>,
    it: &Iterate,
    certificate: Option<Certificate>,
    k: Counters,
) -> Result<Solution> {
    let s = &ctx.problem.settings;
    let spec = ctx.basis.spec(&it.v);
    let p = ctx.p.with_thrust(it.thrust);
    let law = SeriesLaw::new(&spec, p.initial_length_m, p.duration_s)?;
    let rigid = Rigid::new(&p, &law)?;
    let ex = rigid.tension_extrema();
    let lb = match (s.objective, s.thrust_n) {
        (Objective::PeakTension, ThrustSpec::Range(r)) => {
            bound::peak_lower_bound_range(&ctx.p, r.min, r.max, s.min_tension_n)
        }
        _ => bound::peak_lower_bound_fixed(&ctx.p, it.thrust, s.min_tension_n),
    }
    .map(|b| b.peak_tension_n);
    let mut message = message;
    if it.reduced && message.is_none() {
        message = Some("the last LP was solved to reduced accuracy (Clarabel AlmostSolved)".into());
    }
    Ok(Solution {
        status,
        message,
        law: Some(spec),
        thrust_n: Some(it.thrust),
        peak_tension_n: Some(ex.max_n),
        peak_tension_time_s: Some(ex.max_time_s),
        min_tension_n: Some(ex.min_n),
        min_tension_time_s: Some(ex.min_time_s),
        work_j: Some(rigid.work_closed_form()),
        lower_bound_peak_tension_n: lb,
        gap_to_bound_percent: lb.map(|b| 100.0 * (ex.max_n - b) / b),
        least_thrust_n: None,
        certificate,
        iterations: k.rounds,
        lp_solves: k.lp_solves,
    })
}

fn describe_family(ctx: &Ctx) -> String {
    let s = &ctx.problem.settings;
    let mut d = format!(
        "{}, {} terms, T_min {} N",
        s.family.name(),
        s.terms,
        s.min_tension_n
    );
    if s.reel_in_only {
        d.push_str(", reel-in only");
    }
    if let Some(v) = s.max_reel_speed_mps {
        d.push_str(&format!(", |L̇| ≤ {v} m/s"));
    }
    if let Some(a) = s.max_reel_accel_mps2 {
        d.push_str(&format!(", |L̈| ≤ {a} m/s²"));
    }
    d
}

/// The family's least feasible thrust (N), exact for the law the auxiliary LP finds
/// (F = m1 (T_min/M + max L̈), eq. (20) generalised), or `None` if no thrust works.
pub(crate) fn least_thrust(
    ctx: &Ctx,
    thrust_min: f64,
    k: &mut Counters,
) -> Result<Option<(Iterate, f64)>> {
    match certified(ctx, LpObjective::MinThrust, thrust_min, None, k)? {
        Certified::Done(it, _) => {
            let law = SeriesLaw::new(
                &ctx.basis.spec(&it.v),
                ctx.p.initial_length_m,
                ctx.p.duration_s,
            )?;
            let rigid = Rigid::new(&ctx.p, &law)?;
            let f = rigid.least_thrust(ctx.limits.min_tension_n).max(thrust_min);
            Ok(Some((it, f)))
        }
        Certified::Infeasible | Certified::NotConverged(..) => Ok(None),
    }
}

/// The infeasible answer, with the family's least thrust in the message.
fn infeasible(ctx: &Ctx, k: &mut Counters) -> Result<Solution> {
    let s = &ctx.problem.settings;
    let (lo, hi) = s.thrust_n.bounds();
    let aux_lo = match s.thrust_n {
        ThrustSpec::Fixed(_) => 0.0,
        ThrustSpec::Range(r) => r.min,
    };
    let fam = describe_family(ctx);
    let any = bound::least_thrust_any_law(&ctx.p, s.min_tension_n);
    let what = match s.thrust_n {
        ThrustSpec::Fixed(f) => format!("thrust {f} N"),
        ThrustSpec::Range(_) => format!("thrust max {hi} N"),
    };
    let _ = lo;
    let (msg, least) = match least_thrust(ctx, aux_lo, k)? {
        Some((_, f)) if f > hi => (
            format!(
                "infeasible: {what} is below the {f:.2} N this family ({fam}) needs \
                 (no law of any family can do with less than {any:.2} N); raise the thrust, \
                 lower min_tension_n or lengthen duration_s"
            ),
            Some(f),
        ),
        Some((_, f)) => (
            format!(
                "infeasible at the LP's accuracy: {what} is within rounding of the {f:.4} N \
                 this family ({fam}) needs; raise the thrust slightly"
            ),
            Some(f),
        ),
        None => (
            format!(
                "infeasible: no thrust makes this family ({fam}) meet the constraints; relax \
                 the reel limits or add terms"
            ),
            None,
        ),
    };
    let mut sol = Solution::empty(Status::Infeasible, msg);
    sol.least_thrust_n = least;
    sol.iterations = k.rounds;
    sol.lp_solves = k.lp_solves;
    Ok(sol)
}

fn from_certified(ctx: &Ctx, r: Certified, k: &mut Counters) -> Result<Solution> {
    match r {
        Certified::Done(it, cert) => build(ctx, Status::Optimal, None, &it, Some(cert), *k),
        Certified::Infeasible => infeasible(ctx, k),
        Certified::NotConverged(msg, Some((it, cert))) => {
            build(ctx, Status::NotConverged, Some(msg), &it, cert, *k)
        }
        Certified::NotConverged(msg, None) => {
            let mut s = Solution::empty(Status::NotConverged, msg);
            s.iterations = k.rounds;
            s.lp_solves = k.lp_solves;
            Ok(s)
        }
    }
}

/// Solves a problem: the certified optimum of the chosen objective over the chosen family.
///
/// Peak objective: min τ s.t. T(t) ≤ τ, T(t) ≥ T_min (eq. (10)), reel constraints, thrust in
/// its range. Work objective: W = (m2/m) L0 F, so first min F, then (tie-break) min τ at that
/// thrust, raised by δ·m1/M so that the second stage stays feasible on the refined grid.
///
/// ```
/// use tether_optim::{solve, Problem, Status, ThrustSpec};
/// let mut problem = Problem::table1();
/// problem.settings.thrust_n = ThrustSpec::Fixed(100.0);
/// problem.settings.min_tension_n = 0.0;
/// let s = solve(&problem)?;
/// assert_eq!(s.status, Status::Optimal);
/// assert!(s.certificate.as_ref().unwrap().certified);
/// // Within 2 % of the physical limit 79.03 N with 12 terms.
/// assert!(s.gap_to_bound_percent.unwrap() < 2.0);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
pub fn solve(problem: &Problem) -> Result<Solution> {
    let ctx = Ctx::new(problem)?;
    let mut k = Counters::default();
    let s = &problem.settings;
    let (lo, hi) = s.thrust_n.bounds();
    match s.objective {
        Objective::PeakTension => {
            let r = certified(&ctx, LpObjective::MinPeak, lo, Some(hi), &mut k)?;
            from_certified(&ctx, r, &mut k)
        }
        Objective::Work => {
            let it = match certified(&ctx, LpObjective::MinThrust, lo, Some(hi), &mut k)? {
                Certified::Done(it, _) => it,
                other => return from_certified(&ctx, other, &mut k),
            };
            let d = Deltas::initial(&ctx);
            let f = (it.thrust + d.t * ctx.sc.m1 / ctx.sc.m)
                .min(hi)
                .max(it.thrust);
            let r = certified(&ctx, LpObjective::MinPeak, f, Some(f), &mut k)?;
            from_certified(&ctx, r, &mut k)
        }
    }
}

/// Reference method for tests: one LP on `samples` uniform θ points, no tightening, no
/// exchange, no certificate (`certificate: None`). Its peak is a lower bound on the family's
/// true optimum (fewer constraints), so it brackets the certified solve from below.
pub fn solve_on_grid(problem: &Problem, samples: usize) -> Result<Solution> {
    let ctx = Ctx::new(problem)?;
    let mut k = Counters {
        rounds: 1,
        lp_solves: 1,
    };
    let (lo, hi) = problem.settings.thrust_n.bounds();
    let zero = Deltas {
        t: 0.0,
        q: 0.0,
        v: 0.0,
        a: 0.0,
    };
    let grid = uniform_grid(&ctx.basis, samples);
    let lv = zero.levels(&ctx, lo, Some(hi));
    let objective = match problem.settings.objective {
        Objective::PeakTension => LpObjective::MinPeak,
        Objective::Work => LpObjective::MinThrust,
    };
    match solve_lp(&ctx.basis, &ctx.sc, &grid, objective, &lv)? {
        LpOutcome::Solved {
            v, thrust, reduced, ..
        } => build(
            &ctx,
            Status::Optimal,
            Some("grid LP only: not exchanged, not certified".into()),
            &Iterate { v, thrust, reduced },
            None,
            k,
        ),
        LpOutcome::Infeasible => infeasible(&ctx, &mut k),
        LpOutcome::Failed(m) => Ok(Solution::empty(Status::NotConverged, m)),
    }
}
