//! One trust-region step: the LP (Clarabel) on the linearised requirements and objective.

use crate::error::{OptimError, Result};
use crate::scenario::ElasticSettings;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};

use super::score::*;
use super::tuning::*;

/// LP data at the current point.
pub(super) struct Linear {
    /// Metrics at x, per scenario × form.
    pub(super) m0: Vec<Metrics>,
    /// d(metric)/dx_i, per coordinate i then scenario × form.
    pub(super) grad: Vec<Vec<Metrics>>,
    pub(super) peak_scale: f64,
}

/// Builds and solves the LP for radius `radius` (per coordinate); returns δ and the predicted
/// J at x + δ, or `None` if Clarabel fails.
pub(super) fn solve_step(
    lin: &Linear,
    x: &[f64],
    bounds: &[(f64, f64)],
    radius: &[f64],
    s: &ElasticSettings,
    tk: f64,
    restoring: bool,
) -> Result<Option<Vec<f64>>> {
    let n = x.len();
    let np = lin.m0.len();
    let ps = lin.peak_scale;
    // Requirement rows: (value g, gradient a) with g + a·δ ≤ σ.
    let mut req: Vec<(f64, Vec<f64>)> = Vec::new();
    for (j, m) in lin.m0.iter().enumerate() {
        let col = |f: &dyn Fn(&Metrics) -> f64| -> Vec<f64> {
            lin.grad.iter().map(|g| f(&g[j])).collect()
        };
        req.push((STRETCH_MARGIN - m.stretch, col(&|g| -g.stretch)));
        if let Some(v) = s.max_docking_speed_mps {
            if m.speed.is_finite() {
                req.push((
                    (m.speed - LIMIT_FRACTION * v) / v,
                    col(&|g| {
                        if g.speed.is_finite() {
                            g.speed / v
                        } else {
                            0.0
                        }
                    }),
                ));
            }
        }
        if let Some(p) = s.max_peak_tension_n {
            req.push(((m.peak - LIMIT_FRACTION * p) / p, col(&|g| g.peak / p)));
        }
        if s.settle_time_s.is_some() {
            req.push((m.slack / tk, col(&|g| g.slack / tk)));
        }
        if let Some(lim) = s.min_tension_n {
            req.push((m.short / lim, col(&|g| g.short / lim)));
        }
    }
    let nr = req.len();
    let nv = n + 1 + nr; // δ, t, σ
    let i_t = n;
    let w = if restoring { RESTORATION_WEIGHT } else { 1.0 };
    let mut q = vec![0.0; nv];
    q[i_t] = w;
    for (qi, g) in q.iter_mut().zip(&lin.grad) {
        let mean: f64 = g.iter().map(|g| g.peak).sum::<f64>() / np.max(1) as f64;
        *qi = w * MEAN_PEAK_WEIGHT * mean / ps;
    }
    for qk in q.iter_mut().skip(n + 1) {
        *qk = PENALTY;
    }
    // Dense rows, A x ≤ b.
    let mut a: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    for (j, m) in lin.m0.iter().enumerate() {
        let mut row: Vec<(usize, f64)> = (0..n).map(|i| (i, lin.grad[i][j].peak / ps)).collect();
        row.push((i_t, -1.0));
        a.push(row);
        b.push(-m.peak / ps);
    }
    for (k, (g, grad)) in req.iter().enumerate() {
        let mut row: Vec<(usize, f64)> = grad.iter().copied().enumerate().collect();
        row.push((n + 1 + k, -1.0));
        a.push(row);
        b.push(-g);
        a.push(vec![(n + 1 + k, -1.0)]);
        b.push(0.0);
    }
    for i in 0..n {
        let (lo, hi) = bounds[i];
        a.push(vec![(i, 1.0)]);
        b.push(radius[i].min(hi - x[i]).max(0.0));
        a.push(vec![(i, -1.0)]);
        b.push(radius[i].min(x[i] - lo).max(0.0));
    }
    let m = b.len();
    let mut trip = crate::sparse::Triplets::with_capacity(a.iter().map(Vec::len).sum());
    for row in a {
        // A non-finite sensitivity (a failed finite difference) carries no information.
        trip.push_row(row.into_iter().filter(|(_, v)| v.is_finite()));
    }
    let am = trip.csc(nv);
    let pm = CscMatrix::<f64>::zeros((nv, nv));
    let cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(m)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    let mut solver = DefaultSolver::new(&pm, &q, &am, &b, &cones, settings)
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    Ok(match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(sol.x[..n].to_vec()),
        _ => None,
    })
}

/// J predicted by the linear model at δ.
pub(super) fn predicted_j(lin: &Linear, d: &[f64]) -> f64 {
    let np = lin.m0.len().max(1) as f64;
    let peaks: Vec<f64> = lin
        .m0
        .iter()
        .enumerate()
        .map(|(j, m)| {
            m.peak
                + d.iter()
                    .enumerate()
                    .map(|(i, di)| di * lin.grad[i][j].peak)
                    .sum::<f64>()
        })
        .collect();
    let max = peaks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    max + MEAN_PEAK_WEIGHT * peaks.iter().sum::<f64>() / np
}
