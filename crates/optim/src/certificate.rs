//! The rigorous certificate attached to a solution: for T(t) ≥ T_min (and for the reel-in,
//! reel-speed and reel-acceleration limits when active) a lower or upper bound over the whole
//! of [0, t_k], from the coefficient sum when that already suffices, else from an adaptive
//! dyadic subdivision of θ = ωt ∈ [0, π] (cell extreme ∓ K·h²/8 ∓ rounding, K a global or
//! local bound on the second derivative, cells halved only where the bound is not yet good
//! enough). Soundness argument: docs/optimisation.md, "The certificate".

use crate::basis::Scales;
use crate::series::{multiply, u_to_t};
use serde::{Deserialize, Serialize};
use tether_sim::chebyshev::{self, Extremum};

/// Finest subdivision: cells of width π/2^21 (the finest uniform grid the former certificate
/// used); a cell that still fails there fails the check.
pub const MAX_CERT_INTERVALS: usize = 1 << 21;
/// The subdivision starts from 2^4 = 16 equal cells.
const START_LEVEL: u32 = 4;
/// Deepest level (2^21 cells across [0, π]).
const MAX_LEVEL: u32 = 21;
/// Bound on |fl(cos(θ̃_j)) − cos θ_j| for the nodes θ_j = π j/2^L, in units of f64::EPSILON
/// (derivation in [`node_value`]).
const COS_NODE_ERR_EPS: f64 = 8.0;

/// The method, in words, recorded in every certificate.
pub const METHOD: &str = "bound on g(theta) = sum c_k cos(k theta) over [0, pi]: first \
c_0 -/+ sum_{k>=1} |c_k| (|T_k| <= 1); if that is not enough, adaptive dyadic cells \
[pi j/2^L, pi (j+1)/2^L], each bounded by min (max) of its end values -/+ K h^2/8, \
K = min(sum k^2 |c_k|, max |g''(ends)| + (h/2) sum k^3 |c_k|) >= max |g''| on the cell, \
-/+ the a posteriori Clenshaw rounding bound and the node error 8 eps sum k^2 |c_k|; a cell \
is halved until its bound clears the target (half the exact slack) or its width reaches \
pi/2^21; the rounding in forming the series' coefficients is included";

/// Which side a bound is on.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The quantity is ≥ `bound` everywhere; required `bound ≥ limit`.
    Lower,
    /// The quantity is ≤ `bound` everywhere; required `bound ≤ limit`.
    Upper,
}

/// One certified inequality over the whole manoeuvre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BoundCheck {
    /// What is bounded, with units.
    pub quantity: String,
    /// Lower or upper bound.
    pub side: Side,
    /// The certified bound.
    pub bound: f64,
    /// The requirement it is compared with.
    pub limit: f64,
    /// How far the bound is on the safe side of the limit (≥ 0 when `ok`).
    pub margin: f64,
    /// `margin ≥ 0`.
    pub ok: bool,
    /// Cells in θ of the final subdivision (0 when the coefficient sum sufficed).
    pub intervals: usize,
    /// The curvature allowance M2·h²/8 of the cell that sets the bound.
    pub curvature_allowance: f64,
    /// The largest rounding allowance (evaluation + node error) included in any cell, plus
    /// the bound on the rounding in forming the series' coefficients.
    pub rounding_allowance: f64,
}

/// The certificate of a solution's constraints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Certificate {
    /// How the bounds were computed.
    pub method: String,
    /// Every check passed.
    pub certified: bool,
    /// T(t) ≥ T_min on [0, t_k].
    pub tension: BoundCheck,
    /// A certified upper bound on the peak tension (N), ≥ the reported peak.
    pub peak_upper_bound_n: f64,
    /// Reel-in: Q(x) = Σ k c_k U_{k−1}(x) ≥ 0 on [−1, 1] (⇔ L̇ ≤ 0), certified on the
    /// T-series of Q (converted from its U-series).
    pub reel_in: Option<BoundCheck>,
    /// L̇² = (1 − x²)(L0ω/2)² Q(x)² ≤ v_max², certified on that T-series.
    pub reel_speed: Option<BoundCheck>,
    /// L̈ ≤ a_max.
    pub reel_accel_upper: Option<BoundCheck>,
    /// L̈ ≥ −a_max.
    pub reel_accel_lower: Option<BoundCheck>,
    /// The tightening δ of T_min the LP used (N).
    pub tightening_n: f64,
}

impl Certificate {
    /// The failing checks' largest deficits, as `(tension, reel, speed, accel)` (0 if passed).
    pub(crate) fn deficits(&self) -> [f64; 4] {
        let d = |c: &Option<BoundCheck>| c.as_ref().map_or(0.0, |c| (-c.margin).max(0.0));
        [
            (-self.tension.margin).max(0.0),
            d(&self.reel_in),
            d(&self.reel_speed),
            d(&self.reel_accel_upper).max(d(&self.reel_accel_lower)),
        ]
    }
}

/// `(value, error bound)` of g at the node θ_j = π j/2^level.
///
/// Node error: θ̃ = fl(π̂·j)·2^−level (the scaling is exact) differs from π j/2^level by at
/// most (u + u/2)·π ≤ 4.8u (π̂ = `std::f64::consts::PI` is within u/2 relative of π);
/// `f64::cos` is within 1 ulp ≤ 2u on [−1, 1] and cos is 1-Lipschitz, so
/// |x̃ − cos θ_j| ≤ 6.8u < 8ε. Both lie in [−1, 1], where |p′| ≤ Σ k²|c_k| = M2 (Markov,
/// |T_k′| ≤ k²), giving 8ε·M2; the Clenshaw bound covers the evaluation at x̃.
fn node_value(c: &[f64], m2: f64, j: u64, level: u32) -> (f64, f64) {
    let theta = std::f64::consts::PI * j as f64 / (1u64 << level) as f64;
    let (v, e) = tether_sim::chebyshev::eval_t_with_error(c, theta.cos());
    (
        v,
        (e + COS_NODE_ERR_EPS * f64::EPSILON * m2) * (1.0 + 1e-10),
    )
}

/// `M2 = Σ k² |c_k|`: a bound on |g″(θ)| and (Markov) on max |p′(x)| over [−1, 1].
fn m2(c: &[f64]) -> f64 {
    c.iter()
        .enumerate()
        .map(|(k, v)| (k as f64) * (k as f64) * v.abs())
        .sum()
}

/// A certified lower bound of `s·g` over θ ∈ [0, π] (s = ±1), returned as a bound on g.
#[derive(Debug, Clone, Copy)]
struct Adaptive {
    /// The bound on g (lower for s = +1, upper for s = −1).
    bound: f64,
    /// Cells in the final subdivision.
    cells: usize,
    /// Curvature allowance of the cell that sets the bound.
    curvature: f64,
    /// Largest rounding allowance over the nodes.
    rounding: f64,
}

/// Guards the rounding of a final subtraction (and a subnormal result).
fn guard_down(v: f64) -> f64 {
    v - 2.0 * f64::EPSILON * v.abs() - f64::MIN_POSITIVE
}

/// The crude bound c0 ∓ Σ_{k≥1} |c_k| (|T_k| ≤ 1 on [−1, 1]) on `s·g`, guarded for the
/// rounding of the sum ((n + 2)ε Σ|c_k|).
fn crude(c: &[f64], sign: f64) -> f64 {
    let Some((&c0, rest)) = c.split_first() else {
        return 0.0;
    };
    let r: f64 = rest.iter().map(|v| v.abs()).sum();
    let total = c0.abs() + r;
    guard_down(sign * c0 - r - (c.len() as f64 + 2.0) * f64::EPSILON * total)
}

/// `Σ k^power |c_k|`.
fn moment(c: &[f64], power: i32) -> f64 {
    c.iter()
        .enumerate()
        .map(|(k, v)| (k as f64).powi(power) * v.abs())
        .sum()
}

/// The adaptive subdivision on `s·g`: cells are accepted once their bound is ≥ `target`
/// (in units of s·g), halved otherwise, down to width π/2^MAX_LEVEL.
///
/// On a cell [θa, θb] of width h, g ≥ (its linear interpolant) − K h²/8 ≥ min(g(θa), g(θb)) −
/// K h²/8 for any K ≥ max_cell |g″|. Two such K are used, the smaller one counting:
/// the global M2 = Σ k²|c_k|, and the local max(|g″(θa)|, |g″(θb)|) + M3·h/2 with
/// M3 = Σ k³|c_k| ≥ |g‴| (every point of the cell is within h/2 of an end). The local one is
/// far smaller where T is flat (a long peak plateau, or a shallow minimum), which is where a
/// uniform grid needs the most points. Every end value (of g and of g″ = −Σ k² c_k cos kθ)
/// is taken at its computed value minus (plus) its rounding bound. The cells always
/// partition [0, π], so the least cell bound bounds g everywhere.
fn adaptive(c: &[f64], sign: f64, target: f64) -> Adaptive {
    let m2 = m2(c);
    let m3 = moment(c, 3);
    let m4 = moment(c, 4);
    let n = c.len();
    let sc: Vec<f64> = c.iter().map(|v| sign * v).collect();
    let d2: Vec<f64> = c
        .iter()
        .enumerate()
        .map(|(k, v)| -((k * k) as f64) * v)
        .collect();
    let mut rounding = 0.0_f64;
    // (lower bound of s·g, upper bound of |g″|) at a node.
    // The coefficients of g″ are rounded products k²·c_k: each off by at most ε relative,
    // hence g″ by at most ε·M2 (inflated for the sum's own rounding).
    let d2_coeff_err = 2.0 * f64::EPSILON * m2;
    let mut eval = |j: u64, level: u32| {
        let (v, e) = node_value(&sc, m2, j, level);
        let (w, e2) = node_value(&d2, m4, j, level);
        rounding = rounding.max(e);
        (v - e, w.abs() + e2 + d2_coeff_err)
    };
    let n0 = 1u64 << START_LEVEL;
    let first: Vec<(f64, f64)> = (0..=n0).map(|j| eval(j, START_LEVEL)).collect();
    // Stack of cells (left index j at `level`, node data at both ends).
    type Node = (f64, f64);
    let mut stack: Vec<(u64, u32, Node, Node)> = (0..n0 as usize)
        .rev()
        .map(|j| (j as u64, START_LEVEL, first[j], first[j + 1]))
        .collect();
    let inflate = 1.0 + (n as f64 + 16.0) * f64::EPSILON;
    let mut best = f64::INFINITY;
    let mut best_curv = 0.0;
    let mut cells = 0usize;
    while let Some((j, level, a, b)) = stack.pop() {
        let h = std::f64::consts::PI / (1u64 << level) as f64;
        let k = m2.min(a.1.max(b.1) + 0.5 * m3 * h);
        let curv = k * h * h / 8.0 * inflate;
        let lb = a.0.min(b.0) - curv;
        if lb >= target || level >= MAX_LEVEL || !lb.is_finite() {
            cells += 1;
            // A NaN cell (non-finite coefficients) makes the whole bound NaN: no check passes.
            if lb.is_nan() || lb < best || cells == 1 {
                best = lb;
                best_curv = curv;
            }
            if best.is_nan() {
                break;
            }
            continue;
        }
        let m = eval(2 * j + 1, level + 1);
        stack.push((2 * j + 1, level + 1, m, b));
        stack.push((2 * j, level + 1, a, m));
    }
    Adaptive {
        bound: sign * guard_down(best),
        cells,
        curvature: best_curv,
        rounding,
    }
}

/// A bound on |p̃(x) − p(x)| on [−1, 1] between a series p̃ formed in floating point and the
/// exact p of its inputs, when forming each coefficient took sums and products of terms whose
/// absolute values sum to at most `abs_sum` overall, with at most n + 4 rounded operations on
/// any path (n = `len`): (n + 4)²·ε·abs_sum (each coefficient's error is at most
/// (n + 4)·ε times the absolute sum of its terms, and |T_k| ≤ 1; the square covers a term
/// entering up to n + 4 coefficients).
fn formation_error(abs_sum: f64, len: usize) -> f64 {
    let n = len as f64 + 4.0;
    n * n * f64::EPSILON * abs_sum
}

/// Certifies `p ≥ limit` (Lower) or `p ≤ limit` (Upper) on [−1, 1] for the exact polynomial p
/// that `series` approximates to within `coef_err` (see [`formation_error`]).
///
/// `extrema` are the series' exact extrema when the caller has them already (else they are
/// computed here when needed).
fn check(
    quantity: &str,
    series: &[f64],
    side: Side,
    limit: f64,
    coef_err: f64,
    extrema: Option<(Extremum, Extremum)>,
) -> BoundCheck {
    let sign = match side {
        Side::Lower => 1.0,
        Side::Upper => -1.0,
    };
    // Certify the series against the limit moved inward by the formation error.
    let slimit = sign * limit + coef_err;
    let finish = |bound: f64, intervals: usize, curv: f64, rounding: f64| {
        // The bound on the exact polynomial.
        let bound = sign * guard_down(sign * bound - coef_err);
        let rounding = rounding + coef_err;
        let margin = match side {
            Side::Lower => bound - limit,
            Side::Upper => limit - bound,
        };
        BoundCheck {
            quantity: quantity.into(),
            side,
            bound,
            limit,
            margin,
            ok: margin >= 0.0,
            intervals,
            curvature_allowance: curv,
            rounding_allowance: rounding,
        }
    };
    let cr = crude(series, sign);
    if cr >= slimit {
        return finish(sign * cr, 0, 0.0, 0.0);
    }
    // The exact extreme (roots of the derivative) sets the target: spend half the slack on
    // the allowances, as a uniform grid sized by `intervals_for_allowance` would.
    let (lo, hi) = extrema.unwrap_or_else(|| chebyshev::extrema(series));
    let exact = match side {
        Side::Lower => lo.value,
        Side::Upper => -hi.value,
    };
    let slack = exact - slimit;
    let target = if slack > 0.0 {
        slimit + 0.5 * slack
    } else {
        // Violated: a bound close to the exact extreme, for the report.
        exact - 1e-9 * (exact.abs() + 1.0)
    };
    let a = adaptive(series, sign, target);
    finish(a.bound, a.cells, a.curvature, a.rounding)
}

/// A certified upper bound on the maximum of the exact polynomial (within `coef_err` of
/// `series`), within about `accuracy` of the maximum.
fn upper_bound(series: &[f64], hi: Extremum, accuracy: f64, coef_err: f64) -> f64 {
    let cr = -crude(series, -1.0);
    let b = if cr <= hi.value + accuracy {
        cr
    } else {
        adaptive(series, -1.0, -(hi.value + accuracy)).bound
    };
    -guard_down(-b - coef_err)
}

/// The constraints a certificate checks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub min_tension_n: f64,
    pub reel_in_only: bool,
    pub max_reel_speed_mps: Option<f64>,
    pub max_reel_accel_mps2: Option<f64>,
}

/// Certifies the law with full cosine coefficients `c` at thrust `thrust`.
pub(crate) fn certify(
    sc: &Scales,
    c: &[f64],
    thrust: f64,
    lim: &Limits,
    tightening_n: f64,
) -> Certificate {
    let abs = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
    let ts = sc.tension_series(c, thrust);
    let ts_err = formation_error(abs(&ts), ts.len());
    let ext = chebyshev::extrema(&ts);
    let tension = check(
        "tension T(t) (N)",
        &ts,
        Side::Lower,
        lim.min_tension_n,
        ts_err,
        Some(ext),
    );
    // The peak bound to the same accuracy as the tension bound (half its slack), but at
    // least 1e-9 of the tension scale.
    let accuracy = (0.5 * tension.margin.max(0.0)).max(1e-9 * (sc.tension + ts[0].abs()));
    let peak = upper_bound(&ts, ext.1, accuracy, ts_err);
    let d = Scales::reel_u_series(c);
    let q = u_to_t(&d);
    let q_err = formation_error(abs(&d), q.len());
    let reel_in = lim.reel_in_only.then(|| {
        check(
            "reel-in polynomial Q(x) (L̇ = −(L0ω/2) sin ωt Q)",
            &q,
            Side::Lower,
            0.0,
            q_err,
            None,
        )
    });
    let reel_speed = lim.max_reel_speed_mps.map(|v| {
        let qs: Vec<f64> = q.iter().map(|x| sc.rate * x).collect();
        let p = multiply(&[0.5, 0.0, -0.5], &multiply(&qs, &qs));
        // Products of |qs| ≤ (Σ|qs| + rate·q_err) each, formed with ≤ 2n + 4 operations.
        let a = abs(&qs) + sc.rate * q_err;
        let err = 4.0 * formation_error(a * a, p.len()) + 2.0 * a * sc.rate * q_err;
        // v² rounded down, so that a pass against it is a pass against the exact v².
        let cap = v * v * (1.0 - 2.0 * f64::EPSILON);
        check(
            "squared reel speed L̇² (m²/s²)",
            &p,
            Side::Upper,
            cap,
            err,
            None,
        )
    });
    let acc = sc.accel_series(c);
    let acc_err = formation_error(abs(&acc), acc.len());
    // The extrema of L̈, computed once for both sides.
    let acc_ext = lim.max_reel_accel_mps2.map(|_| chebyshev::extrema(&acc));
    let reel_accel_upper = lim.max_reel_accel_mps2.map(|a| {
        let q = "reel acceleration L̈ (m/s²)";
        check(q, &acc, Side::Upper, a, acc_err, acc_ext)
    });
    let reel_accel_lower = lim.max_reel_accel_mps2.map(|a| {
        let q = "reel acceleration L̈ (m/s²)";
        check(q, &acc, Side::Lower, -a, acc_err, acc_ext)
    });
    let certified = tension.ok
        && [&reel_in, &reel_speed, &reel_accel_upper, &reel_accel_lower]
            .iter()
            .all(|c| c.as_ref().is_none_or(|c| c.ok));
    Certificate {
        method: METHOD.into(),
        certified,
        tension,
        peak_upper_bound_n: peak,
        reel_in,
        reel_speed,
        reel_accel_upper,
        reel_accel_lower,
        tightening_n,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use tether_sim::chebyshev::eval_t;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 60,
            ..proptest::prelude::ProptestConfig::default()
        })]

        /// The adaptive bounds are sound (below the exact minimum, above the exact maximum,
        /// and a dense sweep never leaves them) and as close as asked, for random series of
        /// 2–31 coefficients decaying like k^−decay.
        #[test]
        fn adaptive_bounds_bracket_dense_extrema(
            raw in proptest::collection::vec(-1.0..1.0f64, 2..32),
            decay in 0u32..3,
        ) {
            let c: Vec<f64> = raw
                .iter()
                .enumerate()
                .map(|(k, v)| v / (1.0 + k as f64).powi(decay as i32))
                .collect();
            let (lo, hi) = chebyshev::extrema(&c);
            for target_gap in [1e-2, 1e-5, 1e-8] {
                let a = adaptive(&c, 1.0, lo.value - target_gap);
                let b = adaptive(&c, -1.0, -(hi.value + target_gap));
                proptest::prop_assert!(a.bound <= lo.value, "{} > {}", a.bound, lo.value);
                proptest::prop_assert!(b.bound >= hi.value, "{} < {}", b.bound, hi.value);
                if a.cells < MAX_CERT_INTERVALS {
                    proptest::prop_assert!(a.bound >= lo.value - target_gap - 1e-12);
                }
                for i in 0..=2000 {
                    let v = eval_t(&c, (PI * i as f64 / 2000.0).cos());
                    proptest::prop_assert!(v >= a.bound && v <= b.bound);
                }
            }
        }
    }

    #[test]
    fn crude_bound_is_sound_and_used() {
        // 2 + 0.5 T_1 − 0.25 T_3 ≥ 1.25 everywhere; the crude bound is exact here (x = −1).
        let c = [2.0, 0.5, 0.0, -0.25];
        let b = check("q", &c, Side::Lower, 1.0, 0.0, None);
        assert!(b.ok && b.intervals == 0);
        approx::assert_relative_eq!(b.bound, 1.25, max_relative = 1e-14);
        assert!(b.bound <= chebyshev::extrema(&c).0.value);
        // Needs the subdivision: the minimum (−1.3 at x = −1) is well above the crude −1.7.
        let c = [0.2, 0.3, 1.0, 0.1, -0.5];
        let (lo, _) = chebyshev::extrema(&c);
        assert!(crude(&c, 1.0) < lo.value - 0.3);
        let b = check("q", &c, Side::Lower, lo.value - 1e-3, 0.0, None);
        assert!(b.ok && b.intervals > 0);
        assert!(b.bound <= lo.value && b.bound >= lo.value - 1e-3);
        // A violated requirement fails with a bound below the exact minimum.
        let b = check("q", &c, Side::Lower, lo.value + 1e-6, 0.0, None);
        assert!(!b.ok && b.bound <= lo.value);
        // Non-finite coefficients never pass.
        assert!(!check("q", &[f64::NAN, 0.1, 0.2], Side::Lower, -10.0, 0.0, None).ok);
        assert!(
            !check(
                "q",
                &[1.0, f64::INFINITY, 0.2],
                Side::Upper,
                10.0,
                0.0,
                None
            )
            .ok
        );
    }
}
