//! The trust-region SLP from one start: finite-difference sensitivities, the step LP,
//! acceptance by simulation, radius updates and the history.

use crate::error::{OptimError, Result};
use crate::progress::Observer;
use crate::scenario::{evaluate_candidates, ElasticSettings, Scenario};
use tether_sim::{LawSpec, SystemParams};

use super::report::*;
use super::score::*;
use super::space::*;
use super::step::*;

/// Everything the search needs besides its start.
pub(super) struct Ctx<'a> {
    pub(super) system: &'a SystemParams,
    pub(super) s: &'a ElasticSettings,
    pub(super) scenarios: &'a [Scenario],
    pub(super) per: usize,
    pub(super) tk: f64,
    pub(super) observer: &'a dyn Observer,
    /// Iterations done over all starts, and the budget (starts × iterations), for progress.
    pub(super) done: std::sync::atomic::AtomicU64,
    pub(super) budget: u64,
}

/// The end of one trust-region search.
pub(super) struct Searched {
    pub(super) x: Vec<f64>,
    pub(super) cur: Scored,
    pub(super) iterations: usize,
    pub(super) converged: bool,
    pub(super) note: String,
    pub(super) sims: usize,
    pub(super) lp_solves: usize,
    pub(super) history: Vec<DesignIteration>,
}

/// The trust-region SLP from `x` (simulated: `cur`) in `space`; see the module docs.
pub(super) fn search(
    ctx: &Ctx<'_>,
    space: &Space,
    mut x: Vec<f64>,
    mut cur: Scored,
    start: usize,
) -> Result<Searched> {
    let slp = Slp::new(ctx, space, start);
    let mut scale = 1.0f64;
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
    if x.is_empty() {
        out.x = x;
        out.converged = true;
        out.note = "nothing to search: fixed thrust and no harmonics".into();
        return Ok(out);
    }
    while out.iterations < ctx.s.design.max_iterations {
        out.iterations += 1;
        // Sensitivities: the n perturbed designs, simulated together.
        let lin = slp.sensitivities(&x, &cur, &mut out);
        // Steps within the trust region, simulated; the best acceptable one taken.
        let (accepted, predicted) = slp.step(&lin, &mut x, &mut cur, &mut scale, &mut out)?;
        slp.record(&x, &cur, &mut out, accepted, scale, predicted)?;
        if out.converged {
            break;
        }
        if !accepted && scale < slp.min_scale {
            out.converged = cur.pass;
            out.note = "the trust region shrank below the finite-difference steps".into();
            break;
        }
    }
    out.x = x;
    out.cur = cur;
    Ok(out)
}

/// One start's search: its context, the space's bounds and scales, and the smallest trust
/// radius scale worth trying.
struct Slp<'a> {
    ctx: &'a Ctx<'a>,
    space: &'a Space,
    start: usize,
    bounds: Vec<(f64, f64)>,
    /// Trust radius per coordinate at scale 1.
    radius0: Vec<f64>,
    /// Finite-difference step per coordinate.
    steps: Vec<f64>,
    /// Below this every coordinate's radius is under its finite-difference step.
    min_scale: f64,
}

impl<'a> Slp<'a> {
    /// The bounds and scales of `space`.
    fn new(ctx: &'a Ctx<'a>, space: &'a Space, start: usize) -> Self {
        let bounds = space.bounds();
        let (radius0, steps) = space.scales();
        // Below this every coordinate's radius is under its finite-difference step.
        let min_scale = steps
            .iter()
            .zip(&radius0)
            .map(|(h, r)| h / r)
            .fold(f64::INFINITY, f64::min);
        Self {
            ctx,
            space,
            start,
            bounds,
            radius0,
            steps,
            min_scale,
        }
    }

    /// The linear model at `x`: every metric and its one-sided finite difference per
    /// coordinate (stepping down at an upper bound; a failed run counts as no change).
    fn sensitivities(&self, x: &[f64], cur: &Scored, out: &mut Searched) -> Linear {
        let (steps, bounds, s) = (&self.steps, &self.bounds, self.ctx.s);
        let n = x.len();
        let mut pert = Vec::with_capacity(n);
        let mut signs = Vec::with_capacity(n);
        for i in 0..n {
            let mut xp = x.to_vec();
            let h = if x[i] + steps[i] <= bounds[i].1 {
                steps[i]
            } else {
                -steps[i]
            };
            xp[i] += h;
            signs.push(h);
            pert.push(self.space.decode(&xp));
        }
        let fd = evaluate_candidates(self.ctx.system, s, self.ctx.scenarios, &pert);
        out.sims += n * self.ctx.per;
        let m0: Vec<Metrics> = cur.outs.iter().map(|o| metrics(o, s)).collect();
        let zero = Metrics {
            peak: 0.0,
            stretch: 0.0,
            speed: 0.0,
            slack: 0.0,
            short: 0.0,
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
                            short: d(b.short, a.short),
                        }
                    })
                    .collect(),
                Err(_) => vec![zero; m0.len()],
            })
            .collect();
        Linear {
            m0,
            grad,
            peak_scale: cur.max_peak.abs().max(1.0),
        }
    }

    /// Up to three trust-region tries: the step LP at the radius and its half and quarter,
    /// the distinct steps simulated, the best acceptable one taken (the radius then grows or
    /// shrinks), else the radius quartered. Returns whether a step was accepted and the
    /// improvement the model predicted; sets `out.converged` when that is below the
    /// tolerance.
    fn step(
        &self,
        lin: &Linear,
        x: &mut Vec<f64>,
        cur: &mut Scored,
        scale: &mut f64,
        out: &mut Searched,
    ) -> Result<(bool, f64)> {
        let (s, tk) = (self.ctx.s, self.ctx.tk);
        let mut accepted = false;
        let mut predicted = 0.0;
        let mut tries = 0;
        while !accepted && tries < 3 && *scale >= self.min_scale {
            tries += 1;
            let steps_tried = self.candidate_steps(lin, x, cur, *scale, out)?;
            if steps_tried.is_empty() {
                *scale /= 4.0;
                continue;
            }
            predicted = cur.j - predicted_j(lin, &steps_tried[0].0);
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
                    self.space.decode(&xt)
                })
                .collect();
            let res = evaluate_candidates(self.ctx.system, s, self.ctx.scenarios, &trial);
            out.sims += trial.len() * self.ctx.per;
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
                    *x = x.iter().zip(d).map(|(a, b)| a + b).collect();
                    *cur = sc;
                    accepted = true;
                    if *frac == 1.0 {
                        *scale = (*scale * 2.0).min(4.0);
                    } else {
                        *scale *= frac;
                    }
                }
                None => *scale /= 4.0,
            }
        }
        Ok((accepted, predicted))
    }

    /// The step LP's answers at fractions 1, ½ and ¼ of the radius at `scale`: each step
    /// that moves some coordinate by half its finite-difference step, once, with its fraction.
    fn candidate_steps(
        &self,
        lin: &Linear,
        x: &[f64],
        cur: &Scored,
        scale: f64,
        out: &mut Searched,
    ) -> Result<Vec<(Vec<f64>, f64)>> {
        let mut steps_tried: Vec<(Vec<f64>, f64)> = Vec::new();
        for frac in [1.0, 0.5, 0.25] {
            let r: Vec<f64> = self.radius0.iter().map(|r| r * scale * frac).collect();
            out.lp_solves += 1;
            if let Some(d) =
                solve_step(lin, x, &self.bounds, &r, self.ctx.s, self.ctx.tk, !cur.pass)?
            {
                if d.iter().zip(&self.steps).any(|(di, h)| di.abs() >= 0.5 * h)
                    && !steps_tried.iter().any(|(e, _)| e == &d)
                {
                    steps_tried.push((d, frac));
                }
            }
        }
        Ok(steps_tried)
    }

    /// The iteration into the history, progress and its message; cancelled between
    /// iterations.
    fn record(
        &self,
        x: &[f64],
        cur: &Scored,
        out: &mut Searched,
        accepted: bool,
        scale: f64,
        predicted: f64,
    ) -> Result<()> {
        let (ctx, start) = (self.ctx, self.start);
        let (_, thrust) = self.space.decode(x);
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
        Ok(())
    }
}
