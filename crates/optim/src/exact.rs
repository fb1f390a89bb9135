//! The per-problem context of a certified solve (system scales, basis, limits, tightenings)
//! and the exact violators of an LP solution: the roots of the derivatives of its tension and
//! reel polynomials (colleague matrices), checked against the constraints.

use crate::basis::{Basis, Scales};
use crate::certificate::Limits;
use crate::error::Result;
use crate::lp::{LpLevels, Row, RowTag};
use crate::problem::Problem;
use crate::series::u_to_t;
use tether_sim::chebyshev::{self, eval_t};
use tether_sim::SystemParams;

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

    pub(crate) fn tension_scale(&self) -> f64 {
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
    pub(crate) fn initial(ctx: &Ctx) -> Self {
        Self {
            t: TIGHTENING_REL * ctx.tension_scale(),
            q: TIGHTENING_REL,
            v: TIGHTENING_REL * ctx.limits.max_reel_speed_mps.unwrap_or(1.0),
            a: TIGHTENING_REL * ctx.limits.max_reel_accel_mps2.unwrap_or(1.0),
        }
    }

    pub(crate) fn levels(&self, ctx: &Ctx, thrust_min: f64, thrust_max: Option<f64>) -> LpLevels {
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

/// Counters over a solve.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Counters {
    pub rounds: usize,
    pub lp_solves: usize,
    pub newton_steps: usize,
}

/// Candidates for extrema of a T-series: both ends and the roots of its derivative.
fn critical_points(series: &[f64]) -> Vec<f64> {
    let mut c = chebyshev::roots_in_unit_interval(&chebyshev::derivative(series));
    c.push(-1.0);
    c.push(1.0);
    c
}

/// `(c0 − Σ_{k≥1} |c_k|, c0 + Σ_{k≥1} |c_k|)`: bounds of a T-series on [−1, 1] (|T_k| ≤ 1),
/// used to skip root finding when a constraint cannot be violated anywhere.
fn crude_range(series: &[f64]) -> (f64, f64) {
    let Some((&c0, rest)) = series.split_first() else {
        return (0.0, 0.0);
    };
    let r: f64 = rest.iter().map(|v| v.abs()).sum();
    (c0 - r, c0 + r)
}

/// The exact violators of the constraints for coefficients `c`, thrust `f` and epigraph `tau`,
/// each with the kind of row that is violated there.
pub(crate) fn violators(
    ctx: &Ctx,
    lv: &LpLevels,
    c: &[f64],
    f: f64,
    tau: Option<f64>,
    d: &Deltas,
) -> Vec<(f64, Row)> {
    let tol_n = ctx.problem.settings.tolerance_n;
    let tol_floor = tol_n.min(0.5 * d.t);
    let ts = ctx.sc.tension_series(c, f);
    let crit = critical_points(&ts);
    let mut out = Vec::new();
    for &x in &crit {
        let v = eval_t(&ts, x);
        if v < lv.tension_floor - tol_floor {
            out.push((x, Row::Floor));
        }
        if tau.is_some_and(|t| v > t + tol_n) {
            out.push((x, Row::Peak));
        }
        if let Some(ac) = lv.accel_cap {
            let a = -ctx.sc.accel * (v - ts[0]) / ctx.sc.tension;
            if a.abs() > ac + 0.5 * d.a {
                out.push((x, Row::Reel));
            }
        }
    }
    if lv.reel_floor.is_some() || lv.speed_cap.is_some() {
        let q = u_to_t(&Scales::reel_u_series(c));
        let (q_lo, q_hi) = crude_range(&q);
        if let Some(qf) = lv.reel_floor.filter(|&qf| q_lo < qf - 0.5 * d.q) {
            for x in critical_points(&q) {
                if eval_t(&q, x) < qf - 0.5 * d.q {
                    out.push((x, Row::Reel));
                }
            }
        }
        let q_abs = q_hi.max(-q_lo);
        if let Some(vc) = lv
            .speed_cap
            .filter(|&vc| ctx.sc.rate * q_abs > vc + 0.5 * d.v)
        {
            // Extrema of L̇ in t are where L̈ = 0.
            let acc = ctx.sc.accel_series(c);
            for x in chebyshev::roots_in_unit_interval(&acc) {
                let s = (1.0 - x * x).max(0.0).sqrt();
                if (ctx.sc.rate * s * eval_t(&q, x)).abs() > vc + 0.5 * d.v {
                    out.push((x, Row::Reel));
                }
            }
        }
    }
    out
}

/// One LP's solution with the duals the polish needs.
pub(crate) struct LpPoint {
    pub v: Vec<f64>,
    pub thrust: f64,
    pub tau: f64,
    pub duals: Vec<(RowTag, f64)>,
}
