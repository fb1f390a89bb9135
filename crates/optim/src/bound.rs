//! The physical limit: the least peak tension any smooth length law with zero end rates can
//! have (triangular closing-speed profile), for a fixed thrust or a thrust free in a range, and
//! the symmetric-phase limit of the paper's odd-cosine family (5). Derivation in
//! docs/optimisation.md.

use serde::{Deserialize, Serialize};
use tether_sim::SystemParams;

/// A lower bound on max_t T(t) and the thrust at which it is attained.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PeakBound {
    /// The bound (N).
    pub peak_tension_n: f64,
    /// The thrust it applies to (N): the given one, or the best in the allowed range.
    pub thrust_n: f64,
}

/// Braking acceleration a2 = F/m1 − T_min/M and c = 2 L0/t_k².
fn a2_and_c(p: &SystemParams, thrust_n: f64, min_tension_n: f64) -> (f64, f64) {
    let a2 = thrust_n / p.tug_mass_kg - min_tension_n / p.reduced_mass();
    let c = 2.0 * p.initial_length_m / (p.duration_s * p.duration_s);
    (a2, c)
}

/// Least possible peak tension at thrust F over all laws with l(0) = L0, l(t_k) = 0, zero end
/// rates and T ≥ T_min, from eq. (3) written as l̈ = F/m1 − T/M: T ≥ T_min caps the braking
/// acceleration at a2 = F/m1 − T_min/M, a peak T_max caps the closing acceleration at
/// A = T_max/M − F/m1, and the farthest a bang-bang (triangular speed) profile gets in t_k is
/// A·a2·t_k²/(2(A + a2)). Setting it to L0: A = 2 L0 a2/(a2 t_k² − 2 L0), T_lb = M(F/m1 + A).
///
/// `None` when a2·t_k² ≤ 2 L0: no law at all meets T ≥ T_min with this thrust.
///
/// ```
/// let p = tether_sim::SystemParams::table1();
/// let b = tether_optim::peak_lower_bound_fixed(&p, 100.0, 0.0).unwrap();
/// approx::assert_relative_eq!(b.peak_tension_n, 79.03, max_relative = 1e-4);
/// ```
pub fn peak_lower_bound_fixed(
    p: &SystemParams,
    thrust_n: f64,
    min_tension_n: f64,
) -> Option<PeakBound> {
    let (a2, c) = a2_and_c(p, thrust_n, min_tension_n);
    let den = a2 * p.duration_s * p.duration_s - 2.0 * p.initial_length_m;
    if !(a2 > 0.0 && den > 0.0) {
        return None;
    }
    let a = 2.0 * p.initial_length_m * a2 / den;
    let _ = c;
    Some(PeakBound {
        peak_tension_n: p.reduced_mass() * (thrust_n / p.tug_mass_kg + a),
        thrust_n,
    })
}

/// The least thrust with which any law can keep T ≥ T_min: F > m1 (T_min/M + 2 L0/t_k²)
/// (braking alone must stop the closing within t_k).
pub fn least_thrust_any_law(p: &SystemParams, min_tension_n: f64) -> f64 {
    let c = 2.0 * p.initial_length_m / (p.duration_s * p.duration_s);
    p.tug_mass_kg * (min_tension_n / p.reduced_mass() + c)
}

/// The bound of [`peak_lower_bound_fixed`] minimised over F in `[min, max]`. With u = a2,
/// c = 2L0/t_k², τ = T_min/M: T_lb/M = u + τ + c·u/(u − c), convex for u > c with its minimum
/// at u = 2c, so the best thrust is F = m1(2c + τ) clamped to the range, where
/// T_lb = 4cM + T_min.
///
/// ```
/// let p = tether_sim::SystemParams::table1();
/// let b = tether_optim::peak_lower_bound_range(&p, 0.0, 500.0, 0.0).unwrap();
/// approx::assert_relative_eq!(b.peak_tension_n, 33.61, max_relative = 1e-3);
/// approx::assert_relative_eq!(b.thrust_n, 24.19, max_relative = 1e-3);
/// ```
pub fn peak_lower_bound_range(
    p: &SystemParams,
    min_thrust_n: f64,
    max_thrust_n: f64,
    min_tension_n: f64,
) -> Option<PeakBound> {
    let c = 2.0 * p.initial_length_m / (p.duration_s * p.duration_s);
    let best = p.tug_mass_kg * (2.0 * c + min_tension_n / p.reduced_mass());
    peak_lower_bound_fixed(p, best.clamp(min_thrust_n, max_thrust_n), min_tension_n)
}

/// The limit of the odd-cosine family (5) at thrust F: its L̈ is antisymmetric about t_k/2, so
/// closing and braking take equal times and equal accelerations B; covering L0 needs
/// B = 4 L0/t_k², hence max T ≥ M(F/m1 + 4 L0/t_k²). `None` if braking at B would need
/// T < T_min (F/m1 − T_min/M < B).
pub fn odd_cosine_peak_limit(
    p: &SystemParams,
    thrust_n: f64,
    min_tension_n: f64,
) -> Option<PeakBound> {
    let b = 4.0 * p.initial_length_m / (p.duration_s * p.duration_s);
    let (a2, _) = a2_and_c(p, thrust_n, min_tension_n);
    if a2 < b {
        return None;
    }
    Some(PeakBound {
        peak_tension_n: p.reduced_mass() * (thrust_n / p.tug_mass_kg + b),
        thrust_n,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn bound_is_minimum_over_thrust() {
        let p = SystemParams::table1();
        let best = peak_lower_bound_range(&p, 0.0, 1e4, 1.0).unwrap();
        // Scan F: no thrust gives a lower bound than the closed-form optimum.
        for i in 1..2000 {
            let f = best.thrust_n * (0.6 + 0.001 * i as f64);
            if let Some(b) = peak_lower_bound_fixed(&p, f, 1.0) {
                assert!(b.peak_tension_n >= best.peak_tension_n - 1e-12);
            }
        }
        let c = 2.0 * 20.0 / 2500.0;
        assert_relative_eq!(
            best.peak_tension_n,
            4.0 * c * p.reduced_mass() + 1.0,
            max_relative = 1e-14
        );
        assert!(peak_lower_bound_fixed(&p, least_thrust_any_law(&p, 1.0), 1.0).is_none());
        // Clamping: a range above the optimum gives the bound at its minimum.
        let b = peak_lower_bound_range(&p, 50.0, 60.0, 1.0).unwrap();
        assert_relative_eq!(b.thrust_n, 50.0);
        let o = odd_cosine_peak_limit(&p, 100.0, 0.0).unwrap();
        assert_relative_eq!(o.peak_tension_n, 86.27, max_relative = 1e-4);
    }
}
