//! The known answer of the two-parameter collision benchmark of docs/performance.md: P(collision)
//! of a dispersion with two parameters, from its located edge curve instead of sampling.
//!
//! In the standard-normal space of the draws (parameter k takes its inverse CDF at Φ(z_k), as
//! subset simulation and importance sampling see it), for each z₂ on a grid the edge z₁*(z₂) is
//! bisected on the dispersion sample's own run (it collides exactly for z₁ > z₁*, checked on a
//! coarse grid first), and P = ∫ φ(z₂) Φ(−z₁*(z₂)) dz₂ by Simpson's rule, on two grids to show
//! its convergence. Law (8) at Table 1 (the config's `law` and the default system), the
//! config's `dispersion` section with its two parameters in order.
//!
//! cargo run --profile wheel-test -p tether-optim --example collision_edge_2d -- configs/rare-collision-2d.json

use rayon::prelude::*;
use std::time::Instant;
use tether_optim::dispersion::{
    run_dispersion, values_at, DispersionSettings, Method, Outcome, Shard,
};
use tether_optim::distribution::{normal_cdf, Distribution};
use tether_optim::Silent;
use tether_sim::{InitialState, LawSpec, SystemParams};

/// The z₂ range integrated: φ(z₂) Φ(−z₁*) is below 1e-15 of the total outside it (printed).
const Z2_RANGE: (f64, f64) = (-4.0, 9.0);
/// The z₁ bracket of the bisection (the stream's uniforms reach about ±8.3).
const Z1_RANGE: (f64, f64) = (-8.0, 8.0);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "configs/rare-collision-2d.json".into());
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path)?)?;
    let mut s: DispersionSettings = serde_json::from_value(doc["dispersion"].clone())?;
    s.method = Method::MonteCarlo;
    s.samples = 1;
    s.importance = None;
    s.subset = None;
    if s.parameters.len() != 2 {
        return Err("the edge curve needs exactly two parameters".into());
    }
    let (p, init, law) = (
        SystemParams::table1(),
        InitialState::at_rest(20.0),
        LawSpec::paper_law8(),
    );
    let collides = |z: [f64; 2]| -> bool {
        let mut one = s.clone();
        for ((_, d), v) in one.parameters.0.iter_mut().zip(values_at(&s, &z)) {
            *d = Distribution::Values(vec![v]);
        }
        let run = run_dispersion(&p, &law, &init, &one, Shard::WHOLE, &Silent)
            .unwrap_or_else(|e| panic!("{e}"));
        run.samples[0].outcome == Outcome::Collision
    };
    let t = Instant::now();
    // At most one edge in z₁ for each z₂: on a 0.25 grid of z₁ the collisions are a tail
    // (empty where the edge lies beyond the bracket: the bisection then ends at its top).
    let coarse: Vec<f64> = (0..=26).map(|k| Z2_RANGE.0 + 0.5 * f64::from(k)).collect();
    let not_a_tail: Vec<f64> = coarse
        .par_iter()
        .copied()
        .filter(|&z2| {
            let hits: Vec<bool> = (0..=64)
                .map(|k| collides([Z1_RANGE.0 + 0.25 * f64::from(k), z2]))
                .collect();
            hits[0] || hits.windows(2).any(|w| w[0] && !w[1])
        })
        .collect();
    println!(
        "collisions a tail in z1 at each of {} z2 values: {} (not at {not_a_tail:?})",
        coarse.len(),
        not_a_tail.is_empty()
    );
    if !not_a_tail.is_empty() {
        return Err("the collision set is not a tail in z1 everywhere".into());
    }
    let edge = |z2: f64| -> f64 {
        let (mut lo, mut hi) = Z1_RANGE;
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if collides([mid, z2]) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let n = 520; // Simpson intervals of 0.025 over Z2_RANGE
    let h = (Z2_RANGE.1 - Z2_RANGE.0) / f64::from(n);
    let points: Vec<(f64, f64)> = (0..=n)
        .into_par_iter()
        .map(|k| {
            let z2 = Z2_RANGE.0 + h * f64::from(k);
            (z2, edge(z2))
        })
        .collect();
    let density = |(z2, z1): (f64, f64)| {
        (-0.5 * z2 * z2).exp() / (2.0 * std::f64::consts::PI).sqrt() * normal_cdf(-z1)
    };
    let simpson = |stride: usize| -> f64 {
        let pts: Vec<(f64, f64)> = points.iter().copied().step_by(stride).collect();
        let hh = h * stride as f64;
        let m = pts.len() - 1;
        let inner: f64 = (1..m)
            .map(|i| density(pts[i]) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        hh / 3.0 * (density(pts[0]) + inner + density(pts[m]))
    };
    let (fine, coarse_p) = (simpson(1), simpson(2));
    let best = points
        .iter()
        .copied()
        .min_by(|a, b| (a.0.hypot(a.1)).total_cmp(&b.0.hypot(b.1)))
        .unwrap_or((0.0, 0.0));
    println!(
        "P(collision) = {fine:.4e} (Simpson, h = {h}; h = {}: {coarse_p:.4e}); ends of the \
         range: {:.1e}, {:.1e} of it",
        2.0 * h,
        density(points[0]) / fine,
        density(points[n as usize]) / fine
    );
    println!(
        "nearest edge point to the origin: z = ({:.4}, {:.4}), beta {:.4}, values {:?}",
        best.1,
        best.0,
        best.0.hypot(best.1),
        values_at(&s, &[best.1, best.0])
    );
    println!(
        "{} edge points, {:.1} s",
        points.len(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
