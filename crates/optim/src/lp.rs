//! The sampled LP of the exchange method, built for Clarabel: tension (10) bounded below by
//! T_min and above by the epigraph variable τ, reel-in, reel speed and acceleration limits, each
//! at a finite set of points x_j = cos θ_j; thrust fixed (zero cone) or bounded.

use crate::basis::{Basis, Scales};
use crate::error::{OptimError, Result};
use crate::series::{t_values, u_values};
use crate::sparse::Triplets;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolution, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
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

/// Which constraints a grid point carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Row {
    /// T(x) ≥ T_min (+ δ).
    Floor,
    /// T(x) ≤ τ (peak objective only).
    Peak,
    /// The reel rows: reel-in, speed and acceleration limits (those that are set).
    Reel,
}

/// One grid point with its precomputed row weights and the rows it carries. Rows are added
/// one kind at a time, only where the exchange found that kind violated (or on the initial
/// grid): every row costs LP time, and a point near a tension minimum never needs the peak
/// row (its slack there is the whole tension range).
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
    /// T(x) ≥ T_min is imposed here.
    pub floor_row: bool,
    /// T(x) ≤ τ is imposed here (ignored by [`LpObjective::MinThrust`]).
    pub peak_row: bool,
    /// The reel rows (reel-in, speed, acceleration) are imposed here.
    pub reel_rows: bool,
}

impl GridPoint {
    /// A point carrying no rows yet (see [`GridPoint::add`]).
    pub fn new(basis: &Basis, x: f64) -> Self {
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
            floor_row: false,
            peak_row: false,
            reel_rows: false,
        }
    }

    /// Imposes `row` here; returns whether it is new.
    pub fn add(&mut self, row: Row) -> bool {
        let flag = match row {
            Row::Floor => &mut self.floor_row,
            Row::Peak => &mut self.peak_row,
            Row::Reel => &mut self.reel_rows,
        };
        !std::mem::replace(flag, true)
    }
}

/// The points θ_j = π j/(n−1), j = 0..n−1, each with both tension rows.
pub(crate) fn uniform_grid(basis: &Basis, n: usize) -> Vec<GridPoint> {
    let n = n.max(2);
    (0..n)
        .map(|j| {
            let th = std::f64::consts::PI * j as f64 / (n - 1) as f64;
            let mut g = GridPoint::new(basis, th.cos());
            g.floor_row = true;
            g.peak_row = true;
            g
        })
        .collect()
}

/// The individual reel rows of a grid point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ReelRow {
    /// Q(x) ≥ reel floor.
    In,
    /// sin θ·Q(x) ≤ v_max/(L0ω/2) (closing speed cap).
    SpeedUp,
    /// sin θ·Q(x) ≥ −v_max/(L0ω/2).
    SpeedDown,
    /// Σ k² c_k T_k(x) ≤ a_max/(L0ω²/2) (L̈ ≥ −a_max).
    AccelUp,
    /// Σ k² c_k T_k(x) ≥ −a_max/(L0ω²/2) (L̈ ≤ a_max).
    AccelDown,
}

/// Where an LP row comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowTag {
    /// A tension row (floor or peak) at grid point `usize`.
    Tension(usize, Row),
    /// A reel row at grid point `usize`.
    Reel(usize, ReelRow),
    /// φ ≥ thrust_min.
    ThrustMin,
    /// φ ≤ thrust_max.
    ThrustMax,
    /// φ = thrust (fixed thrust).
    ThrustFixed,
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
        /// Every row's origin and its dual (Clarabel's z, ≥ 0 except for the fixed thrust),
        /// for the Newton polish in `solve.rs`.
        duals: Vec<(RowTag, f64)>,
    },
    /// Primal infeasible (also at reduced accuracy).
    Infeasible,
    /// Anything else, with Clarabel's status in words.
    Failed(String),
}

/// Rows `A z + s = b` collected row by row (dense, n columns), converted to CSC at the end.
struct Rows {
    n: usize,
    /// Scale of each coefficient column (the LP's variable j is `v_j / col[j]`).
    col: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    tags: Vec<RowTag>,
}

impl Rows {
    fn new(n: usize, col: Vec<f64>, capacity: usize) -> Self {
        Self {
            n,
            col,
            a: Vec::with_capacity(capacity * n),
            b: Vec::with_capacity(capacity),
            tags: Vec::with_capacity(capacity),
        }
    }

    /// Appends the row `scale·a` (over the first `a.len()` columns) plus `extra` entries.
    fn push(&mut self, tag: RowTag, a: &[f64], scale: f64, extra: &[(usize, f64)], rhs: f64) {
        self.tags.push(tag);
        let start = self.a.len();
        self.a.resize(start + self.n, 0.0);
        let r = &mut self.a[start..];
        for ((dst, v), c) in r.iter_mut().zip(a).zip(&self.col) {
            *dst = scale * v * c;
        }
        for &(j, v) in extra {
            r[j] += v;
        }
        self.b.push(rhs);
    }

    fn len(&self) -> usize {
        self.b.len()
    }

    fn csc(&self) -> CscMatrix<f64> {
        let mut t = Triplets::with_capacity(self.a.len());
        for row in self.a.chunks(self.n.max(1)) {
            t.push_row(row.iter().copied().enumerate());
        }
        t.csc(self.n)
    }
}

/// Builds and solves the LP. Variables `[v (free coefficients), φ, τ']` with φ = F·M/(m1·s_T)
/// and τ' = τ/s_T, s_T = M L0 ω²/2, so that every tension row is O(1).
///
/// Clarabel runs with its default tolerances (1e-8 on the scaled rows, i.e. about 1e-8·s_T
/// ≈ 2e-7 N for Table 1, below the exchange tolerance of 1e-6 N) and without output.
pub(crate) fn solve_lp(
    basis: &Basis,
    sc: &Scales,
    points: &[GridPoint],
    objective: LpObjective,
    lv: &LpLevels,
) -> Result<LpOutcome> {
    let lay = Layout::new(basis, sc, objective);
    // Column scaling: coefficient k enters the tension rows with weight k², so the LP works
    // in w_j = k_j² v_j, which keeps every column O(1) for many terms.
    let col: Vec<f64> = basis.free_k.iter().map(|&k| 1.0 / (k * k) as f64).collect();
    let mut zero = Rows::new(lay.n, col.clone(), 1);
    let mut rows = Rows::new(lay.n, col.clone(), 2 * points.len() + 2);
    lay.thrust_rows(lv, &mut zero, &mut rows);
    for (j, g) in points.iter().enumerate() {
        lay.point_rows(j, g, sc, lv, &mut rows);
    }
    // The zero-cone rows (a fixed thrust) first, then the inequalities.
    let m0 = zero.len();
    let mut all = zero;
    all.a.extend_from_slice(&rows.a);
    all.b.extend_from_slice(&rows.b);
    all.tags.extend_from_slice(&rows.tags);
    let mut solver = lay.solver(objective, &all, m0)?;
    solver.solve();
    Ok(lay.outcome(&solver.solution, &col, &all.tags))
}

/// Where each LP variable sits, and the scales between them and physical units.
struct Layout {
    /// Free coefficients (the length of v).
    p: usize,
    /// Index of φ.
    i_phi: usize,
    /// Index of τ' (present for the peak objective).
    i_tau: usize,
    /// Whether the LP carries τ'.
    with_tau: bool,
    /// Number of variables.
    n: usize,
    /// The tension scale s_T (N).
    st: f64,
    /// φ per newton of thrust.
    phi_per_n: f64,
}

impl Layout {
    /// The variables `[v, φ, τ']` of `basis` for `objective`.
    fn new(basis: &Basis, sc: &Scales, objective: LpObjective) -> Self {
        let p = basis.len();
        let with_tau = objective == LpObjective::MinPeak;
        let st = sc.tension;
        Self {
            p,
            i_phi: p,
            i_tau: p + 1,
            with_tau,
            n: p + 1 + usize::from(with_tau),
            st,
            phi_per_n: sc.m / (sc.m1 * st),
        }
    }

    /// The thrust: one zero-cone row when it is fixed, else its bounds as inequalities.
    fn thrust_rows(&self, lv: &LpLevels, zero: &mut Rows, rows: &mut Rows) {
        let (i_phi, phi_per_n) = (self.i_phi, self.phi_per_n);
        match lv.thrust_max {
            Some(hi) if hi == lv.thrust_min => {
                zero.push(
                    RowTag::ThrustFixed,
                    &[],
                    0.0,
                    &[(i_phi, 1.0)],
                    hi * phi_per_n,
                );
            }
            hi => {
                rows.push(
                    RowTag::ThrustMin,
                    &[],
                    0.0,
                    &[(i_phi, -1.0)],
                    -lv.thrust_min * phi_per_n,
                );
                if let Some(hi) = hi {
                    rows.push(RowTag::ThrustMax, &[], 0.0, &[(i_phi, 1.0)], hi * phi_per_n);
                }
            }
        }
    }

    /// The rows grid point `j` carries: tension floor and peak, and (where it has reel rows)
    /// reel-in, speed and acceleration limits.
    fn point_rows(&self, j: usize, g: &GridPoint, sc: &Scales, lv: &LpLevels, rows: &mut Rows) {
        let (i_phi, i_tau) = (self.i_phi, self.i_tau);
        let floor = lv.tension_floor / self.st;
        if g.floor_row {
            // −(φ + b_t + a_t v) ≤ −floor
            rows.push(
                RowTag::Tension(j, Row::Floor),
                &g.a_t,
                -1.0,
                &[(i_phi, -1.0)],
                g.b_t - floor,
            );
        }
        if self.with_tau && g.peak_row {
            // φ + b_t + a_t v − τ' ≤ 0
            rows.push(
                RowTag::Tension(j, Row::Peak),
                &g.a_t,
                1.0,
                &[(i_phi, 1.0), (i_tau, -1.0)],
                -g.b_t,
            );
        }
        if !g.reel_rows {
            return;
        }
        if let Some(qf) = lv.reel_floor {
            rows.push(RowTag::Reel(j, ReelRow::In), &g.a_q, -1.0, &[], g.b_q - qf);
        }
        if let Some(vc) = lv.speed_cap {
            // |rate·sin·(b_q + a_q v)| ≤ vc
            let cap = vc / sc.rate;
            if g.sin > 0.0 {
                let (up, down) = (
                    RowTag::Reel(j, ReelRow::SpeedUp),
                    RowTag::Reel(j, ReelRow::SpeedDown),
                );
                rows.push(up, &g.a_q, g.sin, &[], cap - g.sin * g.b_q);
                rows.push(down, &g.a_q, -g.sin, &[], cap + g.sin * g.b_q);
            }
        }
        if let Some(ac) = lv.accel_cap {
            // |accel·(b_t + a_t v)| ≤ ac
            let cap = ac / sc.accel;
            let (up, down) = (
                RowTag::Reel(j, ReelRow::AccelUp),
                RowTag::Reel(j, ReelRow::AccelDown),
            );
            rows.push(up, &g.a_t, 1.0, &[], cap - g.b_t);
            rows.push(down, &g.a_t, -1.0, &[], cap + g.b_t);
        }
    }

    /// Clarabel set up on `all` (its first `m0` rows equalities), minimising τ' or φ, silent.
    fn solver(&self, objective: LpObjective, all: &Rows, m0: usize) -> Result<DefaultSolver<f64>> {
        let n = self.n;
        let m = all.len();
        let a = all.csc();
        let mut q = vec![0.0; n];
        match objective {
            LpObjective::MinPeak => q[self.i_tau] = 1.0,
            LpObjective::MinThrust => q[self.i_phi] = 1.0,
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
        DefaultSolver::new(&pm, &q, &a, &all.b, &cones, settings)
            .map_err(|e| OptimError::Solver(e.to_string()))
    }

    /// Clarabel's solution in physical units (coefficients unscaled by `col`), with every
    /// row's dual beside its `tags`; or why there is none.
    fn outcome(&self, sol: &DefaultSolution<f64>, col: &[f64], tags: &[RowTag]) -> LpOutcome {
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => LpOutcome::Solved {
                v: sol.x[..self.p]
                    .iter()
                    .zip(col)
                    .map(|(x, c)| x * c)
                    .collect(),
                thrust: sol.x[self.i_phi] / self.phi_per_n,
                tau: if self.with_tau {
                    sol.x[self.i_tau] * self.st
                } else {
                    f64::NAN
                },
                reduced: sol.status == SolverStatus::AlmostSolved,
                duals: tags.iter().copied().zip(sol.z.iter().copied()).collect(),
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
        }
    }
}
