//! The sampled LP of the exchange method, built for Clarabel: tension (10) bounded below by
//! T_min and above by the epigraph variable τ, reel-in, reel speed and acceleration limits, each
//! at a finite set of points x_j = cos θ_j; thrust fixed (zero cone) or bounded.

use crate::basis::{Basis, Scales};
use crate::error::{OptimError, Result};
use crate::series::{t_values, u_values};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

/// What the LP minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LpObjective {
    /// τ ≥ T(x_j) for all j.
    MinPeak,
    /// F.
    MinThrust,
}

/// The constraint levels of one LP (already tightened by the caller).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LpLevels {
    /// T(x_j) ≥ this (N).
    pub tension_floor: f64,
    /// Q(x_j) ≥ this (dimensionless) when reel-in only.
    pub reel_floor: Option<f64>,
    /// |L̇(x_j)| ≤ this (m/s).
    pub speed_cap: Option<f64>,
    /// |L̈(x_j)| ≤ this (m/s²).
    pub accel_cap: Option<f64>,
    /// F ≥ this (N).
    pub thrust_min: f64,
    /// F ≤ this (N); `Some(thrust_min)` fixes F.
    pub thrust_max: Option<f64>,
}

/// One grid point with its precomputed row weights.
#[derive(Debug, Clone)]
pub(crate) struct GridPoint {
    /// x = cos θ.
    pub x: f64,
    /// sin θ ≥ 0.
    pub sin: f64,
    /// Σ k² c_k T_k(x) = b_t + a_t·v.
    b_t: f64,
    a_t: Vec<f64>,
    /// Q(x) = Σ k c_k U_{k−1}(x) = b_q + a_q·v.
    b_q: f64,
    a_q: Vec<f64>,
    /// Whether the reel rows (reel-in, speed, acceleration) are imposed here. They are added
    /// lazily, only at points where the exchange found them violated (they are rarely
    /// active, and every row costs LP time).
    pub reel_rows: bool,
}

impl GridPoint {
    pub fn new(basis: &Basis, x: f64, reel_rows: bool) -> Self {
        let x = x.clamp(-1.0, 1.0);
        let n = basis.full_len();
        let t = t_values(x, n);
        let u = u_values(x, n);
        let wt: Vec<f64> = (0..n).map(|k| (k * k) as f64 * t[k]).collect();
        let wq: Vec<f64> = (0..n)
            .map(|k| if k == 0 { 0.0 } else { k as f64 * u[k - 1] })
            .collect();
        let (b_t, a_t) = basis.row(&wt);
        let (b_q, a_q) = basis.row(&wq);
        Self {
            x,
            sin: (1.0 - x * x).max(0.0).sqrt(),
            b_t,
            a_t,
            b_q,
            a_q,
            reel_rows,
        }
    }
}

/// The points θ_j = π j/(n−1), j = 0..n−1.
pub(crate) fn uniform_grid(basis: &Basis, n: usize) -> Vec<GridPoint> {
    let n = n.max(2);
    (0..n)
        .map(|j| {
            let th = std::f64::consts::PI * j as f64 / (n - 1) as f64;
            GridPoint::new(basis, th.cos(), false)
        })
        .collect()
}

/// The LP's answer.
#[derive(Debug, Clone)]
pub(crate) enum LpOutcome {
    /// Solved (`reduced` when Clarabel reports `AlmostSolved`).
    Solved {
        v: Vec<f64>,
        thrust: f64,
        /// τ (N) for [`LpObjective::MinPeak`], else NaN.
        tau: f64,
        reduced: bool,
    },
    /// Primal infeasible (also at reduced accuracy).
    Infeasible,
    /// Anything else, with Clarabel's status in words.
    Failed(String),
}

/// Builds and solves the LP. Variables `[v (free coefficients), φ, τ']` with φ = F·M/(m1·s_T)
/// and τ' = τ/s_T, s_T = M L0 ω²/2, so that every tension row is O(1).
pub(crate) fn solve_lp(
    basis: &Basis,
    sc: &Scales,
    points: &[GridPoint],
    objective: LpObjective,
    lv: &LpLevels,
) -> Result<LpOutcome> {
    let p = basis.len();
    let i_phi = p;
    let with_tau = objective == LpObjective::MinPeak;
    let n = p + 1 + usize::from(with_tau);
    let i_tau = p + 1;
    let st = sc.tension;
    let phi_per_n = sc.m / (sc.m1 * st);

    // Rows as (dense coefficients, rhs): A z + s = b, s in the cone.
    let mut zero_rows: Vec<(Vec<f64>, f64)> = Vec::new();
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    let row = |a: &[f64], scale: f64, extra: &[(usize, f64)]| {
        let mut r = vec![0.0; n];
        for (j, v) in a.iter().enumerate() {
            r[j] = scale * v;
        }
        for &(j, v) in extra {
            r[j] += v;
        }
        r
    };
    match lv.thrust_max {
        Some(hi) if hi == lv.thrust_min => {
            zero_rows.push((row(&[], 0.0, &[(i_phi, 1.0)]), hi * phi_per_n));
        }
        hi => {
            rows.push((row(&[], 0.0, &[(i_phi, -1.0)]), -lv.thrust_min * phi_per_n));
            if let Some(hi) = hi {
                rows.push((row(&[], 0.0, &[(i_phi, 1.0)]), hi * phi_per_n));
            }
        }
    }
    let floor = lv.tension_floor / st;
    for g in points {
        // −(φ + b_t + a_t v) ≤ −floor
        rows.push((row(&g.a_t, -1.0, &[(i_phi, -1.0)]), g.b_t - floor));
        if with_tau {
            // φ + b_t + a_t v − τ' ≤ 0
            rows.push((row(&g.a_t, 1.0, &[(i_phi, 1.0), (i_tau, -1.0)]), -g.b_t));
        }
        if !g.reel_rows {
            continue;
        }
        if let Some(qf) = lv.reel_floor {
            rows.push((row(&g.a_q, -1.0, &[]), g.b_q - qf));
        }
        if let Some(vc) = lv.speed_cap {
            // |rate·sin·(b_q + a_q v)| ≤ vc
            let cap = vc / sc.rate;
            if g.sin > 0.0 {
                rows.push((row(&g.a_q, g.sin, &[]), cap - g.sin * g.b_q));
                rows.push((row(&g.a_q, -g.sin, &[]), cap + g.sin * g.b_q));
            }
        }
        if let Some(ac) = lv.accel_cap {
            // |accel·(b_t + a_t v)| ≤ ac
            let cap = ac / sc.accel;
            rows.push((row(&g.a_t, 1.0, &[]), cap - g.b_t));
            rows.push((row(&g.a_t, -1.0, &[]), cap + g.b_t));
        }
    }
    let m0 = zero_rows.len();
    let m = m0 + rows.len();
    let all: Vec<&(Vec<f64>, f64)> = zero_rows.iter().chain(rows.iter()).collect();
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for (i, (r, _)) in all.iter().enumerate() {
            if r[j] != 0.0 {
                rowval.push(i);
                nzval.push(r[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let b: Vec<f64> = all.iter().map(|(_, v)| *v).collect();
    let mut q = vec![0.0; n];
    match objective {
        LpObjective::MinPeak => q[i_tau] = 1.0,
        LpObjective::MinThrust => q[i_phi] = 1.0,
    }
    let pm = CscMatrix::<f64>::zeros((n, n));
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if m0 > 0 {
        cones.push(ZeroConeT(m0));
    }
    cones.push(NonnegativeConeT(m - m0));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    let mut solver = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings)
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    Ok(match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => LpOutcome::Solved {
            v: sol.x[..p].to_vec(),
            thrust: sol.x[i_phi] / phi_per_n,
            tau: if with_tau {
                sol.x[i_tau] * st
            } else {
                f64::NAN
            },
            reduced: sol.status == SolverStatus::AlmostSolved,
        },
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            LpOutcome::Infeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => LpOutcome::Failed(
            "the LP reported an unbounded objective (dual infeasible); this is a bug".into(),
        ),
        other => LpOutcome::Failed(format!(
            "the LP solver stopped with status {other:?} after {} iterations",
            sol.iterations
        )),
    })
}
