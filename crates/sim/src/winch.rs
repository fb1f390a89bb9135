//! Winch limits on a commanded tether length: a second-order tracking limiter that turns a
//! smooth target L*(t) into a piecewise-quadratic L(t) with |L̇| <= v and |L̈| <= a at every t.
//!
//! The limiter is computed once, at build time, on a uniform grid of [`LIMITER_CELLS`] cells
//! over [0, t_k] (continued past t_k if needed). Over each cell the acceleration u_i is constant,
//! so L is piecewise quadratic, L̇ piecewise linear and continuous, and the limits hold exactly
//! (to rounding): |u_i| <= a by construction, and |L̇| <= v at the nodes implies it in between.
//!
//! The acceleration of cell i is chosen so that the commanded velocity at the next node reaches
//!
//! ```text
//! V_des = L̇*(t_{i+1}) − sign(e)·f(|e|),   e = L_i − L*(t_i),
//! f(x) = √((bT)² + 2bx) − bT,
//! ```
//!
//! a braking curve: f(x) ≈ √(2bx) far from the target (the speed from which a deceleration b
//! stops exactly on it) and ≈ x/T near it (a first-order approach with time constant
//! T = [`LINEAR_TIME_CONSTANT_CELLS`] cells, which keeps the discrete loop free of chattering:
//! its two poles are real and positive for T > 2.92 cells). Following the curve needs an error
//! deceleration below b, chosen to leave the target's own acceleration room inside the limit.
//! Below the target (braking there means L̈ < L̈*) b = κ·max(a + L̈*, μ·a); above it
//! b = max(min(κ·(a − L̈*), κ_f·(a_f − L̈*)), μ·κ·max(a_f, μ·a)), with κ = [`BRAKING_FRACTION`],
//! μ = [`MIN_BRAKING_FRACTION`], κ_f = [`FOLLOW_FRACTION`] and a_f the largest L̈ the bodies
//! can follow (F/m1 for the tether: it cannot push, so when a lagging reel-in catches up, only
//! the thrust can slow the closing bodies; braking harder slackens the tether and lets them
//! coast into each other). So a feasible target is reached without overshoot. Then
//! u_i = (V_des − L̇_i)/h is clipped to [−a, a] and, if L̇_{i+1} would leave [−v, v], reduced to
//! land on ±v. The rule is near time-optimal (it brakes at b, not a, and does not look ahead).
//!
//! Toward L = 0 the command never reels in faster than both the target and √(2 b_a L),
//! b_a = max(b_l, κ_f·a_f) (b_l the landing deceleration below): a lagging reel-in that
//! arrives near the end too fast could not be stopped by the thrust and would fling the bodies
//! into each other. The target's own end satisfies the bound (law (8): |l̇|² <= 2 b_l l with
//! b_l = d0 ω²/2, equality only at t_k), so it binds only on a command catching up.
//!
//! The commanded length starts at L(0) = L0. With an acceleration limit the winch's speed is
//! continuous and it was idle before capture, so L̇(0) = 0. With only a speed limit the speed
//! may jump at capture, as the unlimited law's does, and L̇(0) = clamp(L̇*(0), −v, v); the
//! acceleration bound is then derived ([`DERIVED_ACCEL_FACTOR`]). Starting an
//! acceleration-limited winch at the target's speed would be worse: a stretched or slack
//! start's target decelerates at up to 12 m/s² in the paper's cases, and a winch launched at
//! its speed but braking at 1 m/s² overshoots by metres.
//!
//! The law ends when L first reaches 0. If L(t_k) > 0 because the limits made it lag, the
//! limiter keeps reeling in past t_k along the landing curve L̇ = −min(v, √(2 b_l L)), a
//! constant-deceleration approach that reaches 0 in finite time, with
//! b_l = min(a, max(b_c, L̇(t_k)²/(2 L(t_k)))): b_c the landing deceleration given by the
//! caller, or the one that stops from the state at t_k if larger. The law's duration is that
//! time; after it L = 0 and the winch is stopped. See docs/elastic.md.

use crate::error::{Result, SimError};
use crate::series::LawEval;
pub use crate::spec::WinchLimits;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Cells of the limiter's grid over [0, t_k] (cell width t_k/20 000: 2.5 ms for t_k = 50 s).
pub const LIMITER_CELLS: usize = 20_000;
/// Time constant T of the braking curve's linear part near the target, in cells.
pub const LINEAR_TIME_CONSTANT_CELLS: f64 = 4.0;
/// The braking deceleration b as a fraction of the room a − |L̈*| the target leaves.
pub const BRAKING_FRACTION: f64 = 0.9;
/// Least braking deceleration, as a fraction of the room's bound (used where the target's own
/// acceleration uses up nearly all of it).
pub const MIN_BRAKING_FRACTION: f64 = 0.2;
/// Above the target the braking uses at most this fraction of a_f − L̈*, the acceleration the
/// bodies can follow beyond the target's: with a_f = F/m1 the tether then keeps at least half
/// the reference tension, T >= T_ref/2 quasi-statically, instead of going slack.
pub const FOLLOW_FRACTION: f64 = 0.5;
/// Without an acceleration limit the limiter uses this multiple of the target's largest |L̈*|
/// (L̇ must stay continuous for the tension C ε̇ to stay bounded).
pub const DERIVED_ACCEL_FACTOR: f64 = 2.0;
/// The limited law may run past t_k by at most this many durations before the build fails.
pub const MAX_OVERRUN_DURATIONS: usize = 10;

/// What the limiter did, for the optimiser and the reports. Speeds and accelerations are those
/// of the commanded (limited) length, exact: L̇ is piecewise linear, so its extrema are at the
/// grid nodes, and L̈ is the cells' constant accelerations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WinchReport {
    /// Largest pay-out speed max(0, max L̇) (m/s).
    pub max_payout_mps: f64,
    /// When it occurs (s).
    pub max_payout_time_s: f64,
    /// Largest reel-in speed max(0, max −L̇) (m/s).
    pub max_reel_in_mps: f64,
    /// When it occurs (s).
    pub max_reel_in_time_s: f64,
    /// Largest |L̈| (m/s²).
    pub max_accel_mps2: f64,
    /// Start of the cell where it occurs (s).
    pub max_accel_time_s: f64,
    /// The speed limit applied (m/s), `null` if none.
    pub speed_limit_mps: Option<f64>,
    /// The acceleration bound applied (m/s²): the given limit, or the derived one.
    pub accel_limit_mps2: f64,
    /// Whether `accel_limit_mps2` was derived (no acceleration limit given).
    pub accel_limit_derived: bool,
    /// Whether the limiter clipped the tracking command anywhere.
    pub limiter_active: bool,
    /// Total time during which it did (s).
    pub active_time_s: f64,
    /// The intervals [start, end] (s) during which it did, merged.
    pub active_intervals: Vec<[f64; 2]>,
    /// Largest |L − L*| at the grid nodes of [0, t_k] (m); after the law ends, L = 0.
    pub max_deviation_m: f64,
    /// When it occurs (s).
    pub max_deviation_time_s: f64,
    /// Commanded length at t_k (m): 0 if the law ended before; > 0 if it lags and runs past.
    pub length_at_target_end_m: f64,
    /// When the commanded length reaches 0: the law's duration (s).
    pub end_time_s: f64,
    /// end_time − t_k (s): > 0 when the law reels in past t_k, < 0 if it ends early.
    pub overrun_s: f64,
    /// Deceleration b_l of the landing curve used past t_k (m/s²).
    pub landing_decel_mps2: f64,
    /// Number of cells of the piecewise-quadratic profile.
    pub cells: usize,
}

/// A piecewise-quadratic length profile on a uniform grid: on cell i, [i h, (i + 1) h),
/// L = L_i + V_i s + u_i s²/2 with s = t − i h. Evaluation is O(1) and allocation-free.
/// Cloning is cheap (the cells are shared).
#[derive(Debug, Clone, PartialEq)]
pub struct WinchProfile {
    h: f64,
    inv_h: f64,
    end: f64,
    /// (L_i, V_i, u_i) per cell.
    cells: Arc<Vec<[f64; 3]>>,
}

impl WinchProfile {
    /// L, L̇, L̈ (and jerk 0: it is a sum of steps at the nodes, not returned) at `t`. Before 0
    /// the start values; from the end time on, L = 0 with the winch stopped.
    #[inline]
    pub fn eval(&self, t: f64) -> LawEval {
        if t >= self.end {
            return LawEval::default();
        }
        let t = t.max(0.0);
        let last = self.cells.len() - 1;
        // t >= 0, so the cast truncates toward zero (floor); clamp guards rounding at the end.
        let i = ((t * self.inv_h) as usize).min(last);
        let s = t - i as f64 * self.h;
        let [l, v, u] = self.cells[i];
        LawEval {
            l: l + s * (v + 0.5 * u * s),
            ldot: v + u * s,
            lddot: u,
            jerk: 0.0,
        }
    }

    /// Time at which L reaches 0 (s).
    pub fn end_time(&self) -> f64 {
        self.end
    }

    /// Cell width h (s).
    pub fn cell_width(&self) -> f64 {
        self.h
    }

    /// The cells (L_i, L̇_i, L̈_i), cell i starting at i·h.
    pub fn cells(&self) -> &[[f64; 3]] {
        &self.cells
    }
}

/// f(x) = √((bT)² + 2bx) − bT, written without cancellation.
#[inline]
fn braking_speed(x: f64, b: f64, tau: f64) -> f64 {
    let bt = b * tau;
    2.0 * b * x / ((bt * bt + 2.0 * b * x).sqrt() + bt)
}

/// First s in (0, h] with l + v s + u s²/2 = 0, given l > 0 and a root in the cell.
fn first_root(l: f64, v: f64, u: f64, h: f64) -> f64 {
    let disc = (v * v - 2.0 * u * l).max(0.0);
    let den = -v + disc.sqrt();
    let s = if den > 0.0 { 2.0 * l / den } else { h };
    s.clamp(0.0, h)
}

/// Builds the limited profile tracking `target` (L*, L̇*, L̈* at t; only t in [0, t_k] is asked)
/// from L(0) = `l0` (at rest with an acceleration limit, else at L̇*(0) clipped to ±v), with `limits` (at least one set), for duration `tk`, landing past
/// t_k with deceleration min(a, `landing_decel`). See the module documentation for the rule.
///
/// Errors name the limit (`max_reel_speed_mps` or `max_reel_accel_mps2`, relative) when it is
/// invalid, or too small for the law to reach L = 0 within [`MAX_OVERRUN_DURATIONS`] durations
/// past t_k; and `landing_decel` if it is not finite and > 0.
///
/// ```
/// use tether_sim::winch::{track, WinchLimits};
/// use tether_sim::LawEval;
/// // Track L* = 10 (1 + cos(πt/10)) m over 10 s with |L̇| <= 2 m/s and |L̈| <= 1 m/s².
/// let w = std::f64::consts::PI / 10.0;
/// let target = |t: f64| LawEval {
///     l: 10.0 * (1.0 + (w * t).cos()),
///     ldot: -10.0 * w * (w * t).sin(),
///     lddot: -10.0 * w * w * (w * t).cos(),
///     jerk: 0.0,
/// };
/// let lim = WinchLimits { max_reel_speed_mps: Some(2.0), max_reel_accel_mps2: Some(1.0) };
/// let (profile, report) = track(target, 20.0, 10.0, &lim, 10.0 * w * w, f64::INFINITY)?;
/// assert!(report.limiter_active && report.max_reel_in_mps <= 2.0 + 1e-12);
/// assert!(report.end_time_s > 10.0); // reel-in at 2 m/s lags the target's 3.1 m/s peak
/// approx::assert_abs_diff_eq!(profile.eval(report.end_time_s).l, 0.0);
/// # Ok::<(), tether_sim::SimError>(())
/// ```
pub fn track<F: Fn(f64) -> LawEval>(
    target: F,
    l0: f64,
    tk: f64,
    limits: &WinchLimits,
    landing_decel: f64,
    follow_accel: f64,
) -> Result<(WinchProfile, WinchReport)> {
    check_track_inputs(limits, l0, tk, landing_decel, follow_accel)?;
    let n = LIMITER_CELLS;
    let h = tk / n as f64;
    let inv_h = 1.0 / h;
    let targets = sampled_targets(target, n, h)?;
    let mut lim = Limiter::new(&targets, limits, l0, tk, landing_decel, follow_accel);
    let run = lim.run(l0, limits)?;
    let end = run.end;
    let profile = WinchProfile {
        h,
        inv_h,
        end,
        cells: Arc::new(run.cells),
    };
    let rep = report(&profile, &targets, &lim, limits, run.active, tk);
    Ok((profile, rep))
}

/// The inputs' errors: the limits, the duration and initial length (> 0), a NaN follow
/// acceleration, a landing deceleration that is not finite and > 0.
fn check_track_inputs(
    limits: &WinchLimits,
    l0: f64,
    tk: f64,
    landing_decel: f64,
    follow_accel: f64,
) -> Result<()> {
    limits.validate()?;
    crate::error::positive("duration_s", tk)?;
    crate::error::positive("initial_length_m", l0)?;
    if follow_accel.is_nan() {
        return Err(SimError::invalid(
            "follow_accel",
            follow_accel,
            "must not be NaN",
        ));
    }
    if !(landing_decel.is_finite() && landing_decel > 0.0) {
        return Err(SimError::invalid(
            "landing_decel",
            landing_decel,
            "must be finite and > 0",
        ));
    }
    Ok(())
}

/// The target at the `n + 1` nodes i·h; an error at the first node where it is not finite.
fn sampled_targets<F: Fn(f64) -> LawEval>(target: F, n: usize, h: f64) -> Result<Vec<LawEval>> {
    let targets: Vec<LawEval> = (0..=n).map(|i| target(i as f64 * h)).collect();
    if let Some((i, _)) = targets
        .iter()
        .enumerate()
        .find(|(_, e)| !(e.l.is_finite() && e.ldot.is_finite() && e.lddot.is_finite()))
    {
        return Err(SimError::IntegrationFailed {
            time_s: i as f64 * h,
            reason: "the winch limiter's target is not finite".into(),
        });
    }
    Ok(targets)
}

/// The cells the limiter laid down: (L_i, L̇_i, L̈_i), the intervals where a limit clipped,
/// and the time L reaches 0.
struct Run {
    cells: Vec<[f64; 3]>,
    active: Vec<[f64; 2]>,
    end: f64,
}

/// The limiter's rule and authority over one target (module documentation): the limits in
/// force, the braking and approach bounds, and the landing deceleration (raised at t_k if the
/// law arrives too fast).
struct Limiter<'a> {
    /// The target at the nodes.
    targets: &'a [LawEval],
    /// t_k (s).
    tk: f64,
    /// Cells over [0, t_k].
    n: usize,
    /// Cell width (s) and its inverse.
    h: f64,
    inv_h: f64,
    /// Time constant T of the braking curve's linear part (s).
    tau: f64,
    /// |L̇| limit (m/s; infinite if none).
    vmax: f64,
    /// |L̈| limit (m/s²), given or derived.
    amax: f64,
    /// Whether `amax` was derived from the target.
    derived: bool,
    /// The bodies' follow acceleration, within the limit (m/s²).
    follow: f64,
    /// The approach bound b_a (m/s²).
    approach: f64,
    /// The landing deceleration past t_k (m/s²).
    landing: f64,
}

impl<'a> Limiter<'a> {
    /// The authority for `targets` under `limits`: the acceleration limit (given, or derived
    /// from the target's largest |L̈*|), the follow and approach bounds.
    fn new(
        targets: &'a [LawEval],
        limits: &WinchLimits,
        l0: f64,
        tk: f64,
        landing_decel: f64,
        follow_accel: f64,
    ) -> Self {
        let n = targets.len() - 1;
        let h = tk / n as f64;
        let vmax = limits.max_reel_speed_mps.unwrap_or(f64::INFINITY);
        let (amax, derived) = match limits.max_reel_accel_mps2 {
            Some(a) => (a, false),
            None => {
                let peak = targets.iter().map(|e| e.lddot.abs()).fold(0.0, f64::max);
                // A target with no acceleration at all still needs some authority to recover.
                let floor = if vmax.is_finite() {
                    vmax / tk
                } else {
                    l0 / (tk * tk)
                };
                ((DERIVED_ACCEL_FACTOR * peak).max(floor), true)
            }
        };
        let landing = landing_decel.min(amax);
        // A non-positive follow acceleration (no thrust) leaves no physical room: the floor
        // below applies.
        let follow = if follow_accel > 0.0 {
            follow_accel.min(amax)
        } else {
            0.0
        };
        // The approach bound b_a = max(b_l, κ_f·a_f): the target's own landing satisfies
        // |L̇*| <= √(2 b_l L*) (law (8) does, with equality only at t_k), so it does not bind
        // there.
        let approach = landing.max(FOLLOW_FRACTION * follow);
        Self {
            targets,
            tk,
            n,
            h,
            inv_h: 1.0 / h,
            tau: LINEAR_TIME_CONSTANT_CELLS * h,
            vmax,
            amax,
            derived,
            follow,
            approach,
            landing,
        }
    }

    /// Cell by cell from L(0) = `l0` until L reaches 0; an error naming the limit when that
    /// takes more than [`MAX_OVERRUN_DURATIONS`] durations past t_k.
    fn run(&mut self, l0: f64, limits: &WinchLimits) -> Result<Run> {
        let (n, h) = (self.n, self.h);
        let max_cells = n * (MAX_OVERRUN_DURATIONS + 1);
        let mut cells: Vec<[f64; 3]> = Vec::with_capacity(n + 16);
        let mut active: Vec<[f64; 2]> = Vec::new();
        // With an acceleration limit the winch's speed is continuous and it was idle before
        // capture: start from rest. With only a speed limit, start at the target's speed
        // clipped to it (the speed may jump at capture, as the unlimited law's does).
        let v0 = if self.derived {
            self.targets[0].ldot.clamp(-self.vmax, self.vmax)
        } else {
            0.0
        };
        let (mut l, mut v) = (l0, v0);
        let mut end = None;
        let mut i = 0usize;
        while end.is_none() {
            if i >= max_cells {
                return Err(self.too_small(limits));
            }
            let v_des = self.desired_speed(i, l, v);
            let (u, v_next, clipped) = self.limited_step(v, v_des);
            let t0 = i as f64 * h;
            let l_next = l + h * (v + 0.5 * u * h);
            cells.push([l, v, u]);
            let t1 = if l_next <= 0.0 {
                let s = first_root(l, v, u, h);
                end = Some(t0 + s);
                t0 + s
            } else {
                t0 + h
            };
            if clipped {
                match active.last_mut() {
                    Some(last) if last[1] >= t0 - 0.5 * h => last[1] = t1,
                    _ => active.push([t0, t1]),
                }
            }
            l = l_next;
            v = v_next;
            i += 1;
        }
        Ok(Run {
            cells,
            active,
            end: end.unwrap_or(self.tk),
        })
    }

    /// The error when the limits do not let L reach 0 in time: names the speed limit if set,
    /// else the acceleration limit.
    fn too_small(&self, limits: &WinchLimits) -> SimError {
        match limits.max_reel_speed_mps {
            Some(s) => SimError::invalid(
                "max_reel_speed_mps",
                s,
                "is too small: the limited law does not reel in to L = 0 within 10 durations past t_k",
            ),
            None => SimError::invalid(
                "max_reel_accel_mps2",
                self.amax,
                "is too small: the limited law does not reel in to L = 0 within 10 durations past t_k",
            ),
        }
    }

    /// The speed wanted at the end of cell `i` from (L, L̇) = (`l`, `v`): up to t_k the
    /// target's, corrected along the braking curve of the error; past t_k the landing curve
    /// (raising the landing deceleration at t_k if the law arrives faster than it allows).
    fn desired_speed(&mut self, i: usize, l: f64, v: f64) -> f64 {
        let (amax, follow) = (self.amax, self.follow);
        if i < self.n {
            let (now, next) = (&self.targets[i], &self.targets[i + 1]);
            let e = l - now.l;
            // Room for the error's braking inside the limits: above the target (e > 0) the
            // error brakes with L̈ > L̈*, which the bodies follow only up to `follow_accel`;
            // below it, with L̈ < L̈*, down to −a.
            let b = if e > 0.0 {
                let top = now.lddot.max(next.lddot);
                let room = (BRAKING_FRACTION * (amax - top)).min(FOLLOW_FRACTION * (follow - top));
                room.max(
                    MIN_BRAKING_FRACTION
                        * BRAKING_FRACTION
                        * follow.max(MIN_BRAKING_FRACTION * amax),
                )
            } else {
                let room = BRAKING_FRACTION * (amax + now.lddot.min(next.lddot));
                room.max(MIN_BRAKING_FRACTION * BRAKING_FRACTION * amax)
            };
            // Never reel in faster than both the target and the speed from which the bodies
            // could still be stopped short of L = 0.
            let cap = (2.0 * self.approach * l.max(0.0)).sqrt().max(-next.ldot);
            (next.ldot - e.signum() * braking_speed(e.abs(), b, self.tau)).max(-cap)
        } else {
            if i == self.n {
                // Arriving faster than the landing curve allows (a lag caught up from above
                // brakes with more than b_l): land with the deceleration that stops from here.
                if v < 0.0 && l > 0.0 {
                    self.landing = self.landing.max(v * v / (2.0 * l)).min(amax);
                }
            }
            -(2.0 * self.landing * l.max(0.0)).sqrt()
        }
    }

    /// The cell's acceleration toward `v_des` from `v` within |L̈| <= a and |L̇| <= v at its
    /// end: (u, the next speed, whether a limit clipped).
    fn limited_step(&self, v: f64, v_des: f64) -> (f64, f64, bool) {
        let (h, amax, vmax) = (self.h, self.amax, self.vmax);
        let u_free = (v_des - v) * self.inv_h;
        let mut u = u_free.clamp(-amax, amax);
        let mut clipped = u != u_free;
        let mut v_next = v + u * h;
        if v_next.abs() > vmax {
            v_next = v_next.clamp(-vmax, vmax);
            u = (v_next - v) / h;
            clipped = true;
        }
        (u, v_next, clipped)
    }
}

/// The report of a profile: the limits in force, exact extrema (L̇ at the nodes and at the
/// end, L̈ per cell), the largest deviation from the target at the nodes, and the end.
fn report(
    profile: &WinchProfile,
    targets: &[LawEval],
    lim: &Limiter<'_>,
    limits: &WinchLimits,
    active: Vec<[f64; 2]>,
    tk: f64,
) -> WinchReport {
    let (h, end) = (profile.h, profile.end);
    let mut rep = WinchReport {
        max_payout_mps: 0.0,
        max_payout_time_s: 0.0,
        max_reel_in_mps: 0.0,
        max_reel_in_time_s: 0.0,
        max_accel_mps2: 0.0,
        max_accel_time_s: 0.0,
        speed_limit_mps: limits.max_reel_speed_mps,
        accel_limit_mps2: lim.amax,
        accel_limit_derived: lim.derived,
        limiter_active: !active.is_empty(),
        active_time_s: active.iter().fold(0.0, |acc, [a, b]| acc + (b - a)),
        active_intervals: active,
        max_deviation_m: 0.0,
        max_deviation_time_s: 0.0,
        length_at_target_end_m: if end > tk { profile.eval(tk).l } else { 0.0 },
        end_time_s: end,
        overrun_s: end - tk,
        landing_decel_mps2: lim.landing,
        cells: profile.cells.len(),
    };
    let last = profile.cells.len() - 1;
    for (k, c) in profile.cells.iter().enumerate() {
        let t0 = k as f64 * h;
        let t1 = if k == last { end } else { t0 + h };
        for (t, vel) in [(t0, c[1]), (t1, c[1] + c[2] * (t1 - t0))] {
            if vel > rep.max_payout_mps {
                rep.max_payout_mps = vel;
                rep.max_payout_time_s = t;
            }
            if -vel > rep.max_reel_in_mps {
                rep.max_reel_in_mps = -vel;
                rep.max_reel_in_time_s = t;
            }
        }
        if c[2].abs() > rep.max_accel_mps2 {
            rep.max_accel_mps2 = c[2].abs();
            rep.max_accel_time_s = t0;
        }
    }
    for (k, e) in targets.iter().enumerate() {
        let t = k as f64 * h;
        let dev = (profile.eval(t).l - e.l).abs();
        if dev > rep.max_deviation_m {
            rep.max_deviation_m = dev;
            rep.max_deviation_time_s = t;
        }
    }
    rep
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn first_root_solves_the_quadratic() {
        for (l, v, u) in [
            (1.0, -2.0, 0.0),
            (1.0, -2.0, 1.0),
            (1.0, -0.5, -3.0),
            (1e-9, 0.0, -1.0),
        ] {
            let s = first_root(l, v, u, 10.0);
            assert_abs_diff_eq!(l + v * s + 0.5 * u * s * s, 0.0, epsilon = 1e-12);
            assert!(s > 0.0);
        }
    }

    #[test]
    fn braking_curve_is_linear_then_square_root() {
        let (b, tau) = (2.0, 0.01);
        // Near 0 the slope is 1/T; far away f ≈ √(2bx) − bT.
        assert_abs_diff_eq!(
            braking_speed(1e-9, b, tau) / 1e-9,
            1.0 / tau,
            epsilon = 1e-3
        );
        assert_abs_diff_eq!(
            braking_speed(10.0, b, tau),
            (2.0 * b * 10.0_f64).sqrt() - b * tau,
            epsilon = 1e-4
        );
    }
}
