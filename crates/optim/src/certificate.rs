//! The rigorous certificate attached to a solution: for T(t) ≥ T_min (and for the reel-in,
//! reel-speed and reel-acceleration limits when active) a lower or upper bound over the whole
//! of [0, t_k] from `tether_sim::chebyshev::certified_lower_bound` / `certified_upper_bound`
//! (grid extreme ∓ M2·h²/8 ∓ rounding).

use crate::basis::Scales;
use crate::series::{multiply, u_to_t};
use serde::{Deserialize, Serialize};
use tether_sim::chebyshev::{self, CertifiedBound};

/// Largest certificate grid (intervals in θ).
pub const MAX_CERT_INTERVALS: usize = 1 << 21;

/// The method, in words, recorded in every certificate.
pub const METHOD: &str = "uniform theta-grid bound on g(theta) = sum c_k cos(k theta): \
grid extreme -/+ M2 h^2/8 (M2 = sum k^2 |c_k|) -/+ a posteriori Clenshaw rounding bound \
(tether_sim::chebyshev::certified_lower_bound / certified_upper_bound)";

/// Which side a bound is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The quantity is ≥ `bound` everywhere; required `bound ≥ limit`.
    Lower,
    /// The quantity is ≤ `bound` everywhere; required `bound ≤ limit`.
    Upper,
}

/// One certified inequality over the whole manoeuvre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Grid intervals in θ used.
    pub intervals: usize,
    /// The curvature allowance M2·h²/8 included.
    pub curvature_allowance: f64,
    /// The rounding allowance included.
    pub rounding_allowance: f64,
}

/// The certificate of a solution's constraints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

fn check(quantity: &str, series: &[f64], side: Side, limit: f64) -> BoundCheck {
    let (lo, hi) = chebyshev::extrema(series);
    let slack = match side {
        Side::Lower => lo.value - limit,
        Side::Upper => limit - hi.value,
    };
    // Spend half the exact slack on the curvature allowance (capped).
    let intervals = if slack > 0.0 {
        chebyshev::intervals_for_allowance(series, 0.5 * slack, MAX_CERT_INTERVALS)
    } else {
        1024
    };
    let b: CertifiedBound = match side {
        Side::Lower => chebyshev::certified_lower_bound(series, intervals),
        Side::Upper => chebyshev::certified_upper_bound(series, intervals),
    };
    let margin = match side {
        Side::Lower => b.bound - limit,
        Side::Upper => limit - b.bound,
    };
    BoundCheck {
        quantity: quantity.into(),
        side,
        bound: b.bound,
        limit,
        margin,
        ok: margin >= 0.0,
        intervals: b.intervals,
        curvature_allowance: b.curvature_allowance,
        rounding_allowance: b.rounding_allowance,
    }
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
    let ts = sc.tension_series(c, thrust);
    let tension = check("tension T(t) (N)", &ts, Side::Lower, lim.min_tension_n);
    let peak = chebyshev::certified_upper_bound(&ts, tension.intervals).bound;
    let q = u_to_t(&Scales::reel_u_series(c));
    let reel_in = lim.reel_in_only.then(|| {
        check(
            "reel-in polynomial Q(x) (L̇ = −(L0ω/2) sin ωt Q)",
            &q,
            Side::Lower,
            0.0,
        )
    });
    let reel_speed = lim.max_reel_speed_mps.map(|v| {
        let qs: Vec<f64> = q.iter().map(|x| sc.rate * x).collect();
        let p = multiply(&[0.5, 0.0, -0.5], &multiply(&qs, &qs));
        check("squared reel speed L̇² (m²/s²)", &p, Side::Upper, v * v)
    });
    let acc = sc.accel_series(c);
    let reel_accel_upper = lim
        .max_reel_accel_mps2
        .map(|a| check("reel acceleration L̈ (m/s²)", &acc, Side::Upper, a));
    let reel_accel_lower = lim
        .max_reel_accel_mps2
        .map(|a| check("reel acceleration L̈ (m/s²)", &acc, Side::Lower, -a));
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
