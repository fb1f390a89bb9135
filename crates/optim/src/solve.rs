//! The certified solve: sampled LP (lp.rs), exchange of the exact violators (roots of the
//! derivative from the colleague matrix) until the exact extrema meet the constraints — with a
//! Newton polish of the semi-infinite LP's KKT system from each LP's active set, which usually
//! ends the exchange after the first LP — then the certificate, raising the tightening δ of
//! T_min by the deficit if it falls short.

use crate::bound;
use crate::certificate::{certify, Certificate};
use crate::error::Result;
use crate::exact::{violators, Counters, Ctx, Deltas, Iterate, LpPoint};
use crate::lp::{solve_lp, uniform_grid, GridPoint, LpLevels, LpObjective, LpOutcome, Row};
use crate::polish::{polish, Polish};
use crate::problem::{Objective, Problem, ThrustSpec};
use crate::solution::{Solution, Status};
use tether_sim::{Rigid, SeriesLaw};

/// Most exchange rounds per certified LP sequence.
pub const MAX_EXCHANGE_ROUNDS: usize = 40;
/// Most tightening rounds (re-solves after a failed certificate).
pub const MAX_TIGHTENING_ROUNDS: usize = 5;

/// How an exchange ended.
pub(crate) enum Exchange {
    Done(Iterate),
    Infeasible,
    NotConverged(String, Option<Iterate>),
}

/// Points closer than this in x are the same grid point.
const SAME_POINT: f64 = 1e-13;

/// Adds `row` at x (a new point, or a new row at an existing one); returns whether it is new.
fn add_row(ctx: &Ctx, grid: &mut Vec<GridPoint>, x: f64, row: Row) -> bool {
    match grid.iter_mut().find(|g| (g.x - x).abs() <= SAME_POINT) {
        Some(g) => g.add(row),
        None => {
            let mut g = GridPoint::new(&ctx.basis, x);
            g.add(row);
            grid.push(g);
            true
        }
    }
}

/// Runs the exchange on `grid` (which it extends) for fixed tightenings.
///
/// Each round solves the LP on the grid, finds the exact violators of its solution and, before
/// adding them, tries the Newton polish ([`polish`]) from the LP's active set: when the polish
/// converges to a law whose exact extrema meet every constraint, the exchange ends there.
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
        let lp = match solve_lp(&ctx.basis, &ctx.sc, grid, objective, lv)? {
            LpOutcome::Solved {
                v,
                thrust,
                tau,
                reduced,
                duals,
            } => {
                let it = Iterate { v, thrust, reduced };
                (it, tau, duals)
            }
            LpOutcome::Infeasible => return Ok(Exchange::Infeasible),
            LpOutcome::Failed(msg) => return Ok(Exchange::NotConverged(msg, last)),
        };
        let (it, tau, duals) = lp;
        let c = ctx.basis.full(&it.v);
        let tau = (objective == LpObjective::MinPeak).then_some(tau);
        let new = violators(ctx, lv, &c, it.thrust, tau, d);
        if new.is_empty() {
            return Ok(Exchange::Done(it));
        }
        let start = LpPoint {
            v: it.v.clone(),
            thrust: it.thrust,
            tau: tau.unwrap_or(f64::NAN),
            duals,
        };
        let mut added = false;
        match polish(ctx, grid, objective, lv, d, &start, k) {
            Polish::Done(p) => return Ok(Exchange::Done(p)),
            Polish::Violators(extra) => {
                for (x, row) in extra {
                    added |= add_row(ctx, grid, x, row);
                }
            }
            Polish::Failed => {}
        }
        for (x, row) in new {
            added |= add_row(ctx, grid, x, row);
        }
        if !added {
            // Stalled at the LP's accuracy: the certificate decides.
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
        let mut it = match exchange(ctx, &mut grid, objective, &lv, &d, k)? {
            Exchange::Done(it) => it,
            Exchange::Infeasible => return Ok(Certified::Infeasible),
            Exchange::NotConverged(m, it) => {
                return Ok(Certified::NotConverged(m, it.map(|i| (i, None))))
            }
        };
        ctx.basis.snap_symmetric(&mut it.v);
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
        newton_steps: k.newton_steps,
    })
}

fn describe_family(ctx: &Ctx) -> String {
    let s = &ctx.problem.settings;
    let mut d = format!(
        "{}, {} terms, T_min {} N",
        s.family.name(),
        s.terms,
        tether_sim::number(s.min_tension_n)
    );
    if s.reel_in_only {
        d.push_str(", reel-in only");
    }
    if let Some(v) = s.max_reel_speed_mps {
        d.push_str(&format!(", |L̇| ≤ {} m/s", tether_sim::number(v)));
    }
    if let Some(a) = s.max_reel_accel_mps2 {
        d.push_str(&format!(", |L̈| ≤ {} m/s²", tether_sim::number(a)));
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
        ThrustSpec::Fixed(f) => format!("thrust {} N", tether_sim::number(f)),
        ThrustSpec::Range(_) => format!("thrust max {} N", tether_sim::number(hi)),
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
    sol.newton_steps = k.newton_steps;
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
            s.newton_steps = k.newton_steps;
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

/// Reference method for tests: one LP on `samples` uniform θ points (every row at every
/// point, reel rows included), no tightening, no exchange, no certificate
/// (`certificate: None`). Its peak is a lower bound on the family's
/// true optimum (fewer constraints), so it brackets the certified solve from below.
pub fn solve_on_grid(problem: &Problem, samples: usize) -> Result<Solution> {
    let ctx = Ctx::new(problem)?;
    let mut k = Counters {
        rounds: 1,
        lp_solves: 1,
        newton_steps: 0,
    };
    let (lo, hi) = problem.settings.thrust_n.bounds();
    let zero = Deltas {
        t: 0.0,
        q: 0.0,
        v: 0.0,
        a: 0.0,
    };
    let mut grid = uniform_grid(&ctx.basis, samples);
    for g in &mut grid {
        g.reel_rows = true;
    }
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
