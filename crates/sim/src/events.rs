//! Events of a run (collision, slack, taut, docking, length floor) and their location inside a
//! step: a conservative test on each step's interpolant, sub-sampling where a crossing is
//! possible, then the Illinois method to 1e-10 s.

use serde::{Deserialize, Serialize};

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The separation x1 − x2 reached zero (condition (15) violated).
    Collision,
    /// The tether went from taut to slack (|x1 − x2| fell to L).
    Slack,
    /// The tether went from slack to taut (|x1 − x2| rose past L).
    Taut,
    /// The bodies docked: separation and commanded length both within the docking radius.
    Docking,
    /// The commanded length fell to the length floor before docking; the run ends there.
    LengthFloor,
}

/// One located event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// When (s), located to better than 1e-9 s on the step's interpolant.
    pub time_s: f64,
    /// Separation x1 − x2 at that time (m).
    pub separation_m: f64,
    /// Relative speed |ẋ1 − ẋ2| at that time (m/s).
    pub relative_speed_mps: f64,
    /// Commanded length L at that time (m).
    pub length_m: f64,
}

/// Time tolerance of event location (s).
///
/// Throughout, an event function value g >= 0 counts as the non-negative side, so a run that
/// starts exactly on a boundary (a tether exactly at its length) records no event at t = 0.
pub const TIME_TOLERANCE: f64 = 1e-10;

/// Finds a root of `g` in [a, b] where g(a) = ga and g(b) = gb have opposite signs (or one is
/// zero), by the Illinois variant of regula falsi, to [`TIME_TOLERANCE`].
pub fn illinois(
    mut g: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
) -> f64 {
    if ga == 0.0 {
        return a;
    }
    if gb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= TIME_TOLERANCE {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !c.is_finite() || c <= a.min(b) || c >= a.max(b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc == 0.0 {
            return c;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
        // Guarantee interval shrinkage even when regula falsi stalls on one side.
        if (b - a).abs() > TIME_TOLERANCE {
            let m = 0.5 * (a + b);
            let gm = g(m);
            if gm == 0.0 {
                return m;
            }
            if (gm > 0.0) == (gb > 0.0) {
                b = m;
                gb = gm;
            } else {
                a = m;
                ga = gm;
            }
        }
    }
    if ga.abs() < gb.abs() {
        a
    } else {
        b
    }
}

/// Could `g` cross zero inside a step whose ends have values `g0`, `g1` and slopes `s0`, `s1`?
///
/// A cubic Hermite interpolant departs from its chord by at most (4/27)·h·(|s0| + |s1|); the
/// test uses the larger factor 1/2 to cover the quartic Dormand–Prince extension and
/// non-polynomial parts of the event functions. A `false` answer means no sub-sampling is needed.
#[inline]
pub fn may_cross(g0: f64, g1: f64, s0: f64, s1: f64, h: f64) -> bool {
    if (g0 >= 0.0) != (g1 >= 0.0) {
        return true;
    }
    g0.abs().min(g1.abs()) <= 0.5 * h * (s0.abs() + s1.abs())
}

/// All sign changes of `g` over [t0, t1], sampled at `n` equal sub-intervals and refined with
/// [`illinois`]. Returns (time, side before the crossing: true = non-negative before).
pub fn crossings(
    mut g: impl FnMut(f64) -> f64,
    t0: f64,
    t1: f64,
    g0: f64,
    g1: f64,
    n: usize,
) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    let mut ta = t0;
    let mut ga = g0;
    for j in 1..=n {
        let tb = if j == n {
            t1
        } else {
            t0 + (t1 - t0) * j as f64 / n as f64
        };
        let gb = if j == n { g1 } else { g(tb) };
        if (ga >= 0.0) != (gb >= 0.0) {
            let r = illinois(&mut g, ta, tb, ga, gb);
            out.push((r, ga >= 0.0));
        }
        ta = tb;
        ga = gb;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn illinois_finds_roots_to_tolerance() {
        let r = illinois(|t| t * t - 2.0, 0.0, 2.0, -2.0, 2.0);
        assert_abs_diff_eq!(r, 2f64.sqrt(), epsilon = 1e-9);
        let r = illinois(|t| (t - 0.3).powi(3), 0.0, 1.0, -0.027, 0.343);
        assert_abs_diff_eq!(r, 0.3, epsilon = 1e-9);
    }

    #[test]
    fn a_dip_between_positive_ends_is_found() {
        // A parabola positive at both ends of a long step with a dip below zero inside: a
        // step-end sign test misses both roots; the slope test flags it, sub-sampling finds them.
        let g = |t: f64| (t - 5.0).powi(2) - 1.0;
        assert!(may_cross(24.0, 24.0, -10.0, 10.0, 10.0));
        let c = crossings(g, 0.0, 10.0, 24.0, 24.0, 16);
        assert_eq!(c.len(), 2);
        assert_abs_diff_eq!(c[0].0, 4.0, epsilon = 1e-9);
        assert!(c[0].1);
        assert_abs_diff_eq!(c[1].0, 6.0, epsilon = 1e-9);
        assert!(!c[1].1);
    }

    #[test]
    fn far_from_zero_needs_no_sampling() {
        assert!(!may_cross(10.0, 10.5, 0.1, 0.1, 1.0));
    }
}
