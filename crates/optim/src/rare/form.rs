//! The most probable failure point (FORM's design point): the point z* of g(z) = 0 nearest
//! the origin of the standard-normal space, β = ±‖z*‖ (negative when the origin fails) and
//! Φ(−β), exact for a linear g. Found by the improved Hasofer–Lind–Rackwitz–Fiessler
//! iteration (Zhang & Der Kiureghian's merit-function line search) with central-difference
//! gradients, from the origin or from a failing sample (the nearest one a subset simulation
//! or importance sampling met).

use crate::distribution::normal_cdf;
use crate::error::{OptimError, Result};
use serde::{Deserialize, Serialize};

/// Most HL-RF iterations.
pub const MAX_FORM_ITERATIONS: u32 = 200;

/// The settings of the design-point search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FormSettings {
    /// Central-difference step in z. Default 1e-4.
    pub step: f64,
    /// Most iterations (1 to 200). Default 100.
    pub max_iterations: u32,
    /// Convergence: |g(z)| ≤ tol · (|g(0)| + 1) and z parallel to ∇g within tol. Default 1e-6.
    pub tolerance: f64,
}

impl Default for FormSettings {
    fn default() -> Self {
        Self {
            step: 1e-4,
            max_iterations: 100,
            tolerance: 1e-6,
        }
    }
}

impl FormSettings {
    /// Checks the ranges; errors name the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.step > 0.0 && self.step <= 0.1) {
            return Err(OptimError::invalid(
                "step",
                self.step,
                "must be in (0, 0.1]",
            ));
        }
        if self.max_iterations == 0 || self.max_iterations > MAX_FORM_ITERATIONS {
            return Err(OptimError::invalid(
                "max_iterations",
                self.max_iterations,
                format!("must be in [1, {MAX_FORM_ITERATIONS}]"),
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(OptimError::invalid(
                "tolerance",
                self.tolerance,
                "must be in (0, 1)",
            ));
        }
        Ok(())
    }
}

/// The design point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignPoint {
    /// z*, in the standard-normal space.
    pub z: Vec<f64>,
    /// The reliability index β = ‖z*‖, negative when g(0) ≤ 0.
    pub beta: f64,
    /// FORM's probability Φ(−β).
    pub probability: f64,
    /// g at z* (near 0 when converged).
    pub margin: f64,
    /// The unit direction cosines α = −∇g/‖∇g‖ at z*: how much each parameter drives the
    /// failure (their squares sum to 1).
    pub alpha: Vec<f64>,
    /// Whether the iteration met its tolerance.
    pub converged: bool,
    /// Iterations taken.
    pub iterations: u32,
    /// How many times g was evaluated.
    pub runs: u64,
}

/// g and its central-difference gradient at z (2d + 1 evaluations).
fn value_and_gradient<G: Fn(&[f64]) -> f64>(g: &G, z: &[f64], h: f64) -> (f64, Vec<f64>) {
    let g0 = g(z);
    let mut x = z.to_vec();
    let grad = (0..z.len())
        .map(|k| {
            x[k] = z[k] + h;
            let up = g(&x);
            x[k] = z[k] - h;
            let dn = g(&x);
            x[k] = z[k];
            (up - dn) / (2.0 * h)
        })
        .collect();
    (g0, grad)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The design point of g from `start` (the origin if `None`), in `dims` dimensions.
///
/// Each iteration moves to the HL-RF point d = ((∇g·z − g)/‖∇g‖²) ∇g of the linearised
/// limit state, along the direction from z with a step halved until the merit
/// ½‖z‖² + c |g| decreases (c = 2 ‖z‖/‖∇g‖ + 10, Zhang & Der Kiureghian). A zero gradient
/// (g flat at z, as a pass/fail margin is) ends the search unconverged.
///
/// Errors: invalid settings.
pub fn design_point<G: Fn(&[f64]) -> f64>(
    dims: usize,
    g: &G,
    start: Option<&[f64]>,
    s: &FormSettings,
) -> Result<DesignPoint> {
    s.validate()?;
    let mut z = start.map_or_else(|| vec![0.0; dims], <[f64]>::to_vec);
    let mut runs = 0u64;
    let g_origin = g(&vec![0.0; dims]);
    runs += 1;
    let scale = g_origin.abs() + 1.0;
    let (mut gz, mut grad) = value_and_gradient(g, &z, s.step);
    runs += 2 * dims as u64 + 1;
    let mut converged = false;
    let mut iterations = 0;
    for it in 1..=s.max_iterations {
        iterations = it;
        let gn2 = dot(&grad, &grad);
        if gn2 == 0.0 || !gn2.is_finite() {
            break;
        }
        let gn = gn2.sqrt();
        // Converged: on g = 0 and z anti-parallel to the gradient (z = −‖z‖ ∇g/‖∇g‖ when the
        // failure side is g < 0).
        let zn = dot(&z, &z).sqrt();
        let along = dot(&z, &grad) / gn;
        let perp = (zn * zn - along * along).max(0.0).sqrt();
        if gz.abs() <= s.tolerance * scale && perp <= s.tolerance * zn.max(1.0) {
            converged = true;
            break;
        }
        let lam = (dot(&grad, &z) - gz) / gn2;
        let target: Vec<f64> = grad.iter().map(|x| lam * x).collect();
        let dir: Vec<f64> = target.iter().zip(&z).map(|(t, x)| t - x).collect();
        let c = 2.0 * zn / gn + 10.0;
        let merit = |z: &[f64], gz: f64| 0.5 * dot(z, z) + c * gz.abs();
        let m0 = merit(&z, gz);
        let mut step = 1.0;
        let mut next = None;
        for _ in 0..30 {
            let cand: Vec<f64> = z.iter().zip(&dir).map(|(x, d)| x + step * d).collect();
            let gc = g(&cand);
            runs += 1;
            if gc.is_finite() && merit(&cand, gc) < m0 {
                next = Some(cand);
                break;
            }
            step *= 0.5;
        }
        let Some(cand) = next else { break };
        z = cand;
        (gz, grad) = value_and_gradient(g, &z, s.step);
        runs += 2 * dims as u64 + 1;
    }
    let norm = dot(&z, &z).sqrt();
    let beta = if g_origin <= 0.0 { -norm } else { norm };
    let gn = dot(&grad, &grad).sqrt();
    let alpha = if gn > 0.0 {
        grad.iter().map(|x| -x / gn).collect()
    } else {
        vec![0.0; dims]
    };
    Ok(DesignPoint {
        z,
        beta,
        probability: normal_cdf(-beta),
        margin: gz,
        alpha,
        converged,
        iterations,
        runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_limit_state_gives_its_exact_beta() {
        // g = 4.75 − a·z/‖a‖ in five dimensions: z* = 4.75 a/‖a‖, P = Φ(−4.75) = 1.017e-6.
        let a = [1.0, -2.0, 0.5, 3.0, 0.0];
        let na = dot(&a, &a).sqrt();
        let g = |z: &[f64]| 4.75 - dot(&a, z) / na;
        let d = design_point(5, &g, None, &FormSettings::default()).expect("valid");
        assert!(d.converged);
        assert!((d.beta - 4.75).abs() < 1e-8, "{}", d.beta);
        for ((z, alpha), a) in d.z.iter().zip(&d.alpha).zip(a) {
            assert!((z - 4.75 * a / na).abs() < 1e-7);
            assert!((alpha - a / na).abs() < 1e-7);
        }
        assert!(
            (d.probability / 1.017_1e-6 - 1.0).abs() < 1e-3,
            "{}",
            d.probability
        );
    }

    #[test]
    fn curved_limit_state_finds_the_nearest_point() {
        // g = 5 − z1 − z2 + 0.05 (z1 − z2)²: on g = 0, z1 + z2 = 5 + 0.05 (z1 − z2)²,
        // nearest the origin at z1 = z2 = 2.5, β = 2.5 √2 (curvature × β = 0.5: HL-RF's
        // plain step would still converge, the line search must not get in its way).
        let g = |z: &[f64]| 5.0 - z[0] - z[1] + 0.05 * (z[0] - z[1]).powi(2);
        let d = design_point(2, &g, Some(&[4.0, 0.5]), &FormSettings::default()).expect("valid");
        assert!(d.converged, "{d:?}");
        assert!((d.beta - 2.5 * 2f64.sqrt()).abs() < 1e-6);
        assert!((d.z[0] - 2.5).abs() < 1e-5 && (d.z[1] - 2.5).abs() < 1e-5);
    }

    #[test]
    fn a_failing_origin_gives_a_negative_beta() {
        let g = |z: &[f64]| z[0] - 1.0;
        let d = design_point(1, &g, None, &FormSettings::default()).expect("valid");
        assert!((d.beta + 1.0).abs() < 1e-8 && (d.probability - normal_cdf(1.0)).abs() < 1e-9);
    }
}
