//! The Newton (KKT) polish of the semi-infinite LP from an LP solution's active set ("local
//! reduction"; docs/optimisation.md §5): quadratic convergence where the exchange converges
//! linearly.

use crate::exact::{violators, Counters, Ctx, Deltas, Iterate, LpPoint};
use crate::lp::{GridPoint, LpLevels, LpObjective, ReelRow, Row, RowTag};
use tether_sim::chebyshev::{self, eval_t};

/// What a polish attempt gave.
pub(crate) enum Polish {
    /// A law whose exact extrema meet every constraint, at a KKT point of the semi-infinite LP.
    Done(Iterate),
    /// Converged, but these exact violators remain (they are valid cuts for the LP).
    Violators(Vec<(f64, Row)>),
    /// Did not converge (or the active set was not right).
    Failed,
}

/// Most Newton steps per polish.
const NEWTON_MAX_STEPS: usize = 20;
/// Newton stops when every residual is below this (tension rows in units of s_T = M L0ω²/2,
/// stationarity relative to the size of its terms) ...
const NEWTON_RESIDUAL: f64 = 1e-12;
/// ... or below this and no longer falling fourfold per step (the rounding floor).
/// 1e-9·s_T is 2e-8 N for Table 1, far below the 1e-6 N exchange tolerance.
const NEWTON_STALL: f64 = 1e-9;
/// Duals below this fraction of the largest dual are treated as inactive.
const ACTIVE_DUAL_REL: f64 = 1e-5;

/// The constraint families the polish models, each a row h(θ; z) = g(θ)·z + r(θ) ≥ 0 in the
/// LP's scaled variables z = [v, φ, τ'] (see [`row_derivs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Con {
    /// A = φ + S ≥ floor' (S = Σ k² c_k cos kθ, A = T/s_T, eq. (10)).
    Floor,
    /// A ≤ τ'.
    Peak,
    /// P = Σ k c_k sin kθ ≤ v_max/(L0ω/2) (L̇ = −(L0ω/2)·P).
    SpeedUp,
    /// P ≥ −v_max/(L0ω/2).
    SpeedDown,
    /// S ≤ a_max/(L0ω²/2) (L̈ = −(L0ω²/2)·S).
    AccelUp,
    /// S ≥ −a_max/(L0ω²/2).
    AccelDown,
}

impl Con {
    fn from_tag(tag: RowTag) -> Option<(usize, Self)> {
        Some(match tag {
            RowTag::Tension(j, Row::Peak) => (j, Self::Peak),
            RowTag::Tension(j, _) => (j, Self::Floor),
            RowTag::Reel(j, ReelRow::SpeedUp) => (j, Self::SpeedUp),
            RowTag::Reel(j, ReelRow::SpeedDown) => (j, Self::SpeedDown),
            RowTag::Reel(j, ReelRow::AccelUp) => (j, Self::AccelUp),
            RowTag::Reel(j, ReelRow::AccelDown) => (j, Self::AccelDown),
            _ => return None,
        })
    }

    /// Rows on the speed polynomial P (else on S).
    fn on_p(self) -> bool {
        matches!(self, Self::SpeedUp | Self::SpeedDown)
    }

    /// Whether an extremum of that kind can carry this row (a floor row sits at a minimum,
    /// an upper limit at a maximum).
    fn fits(self, kind: ExtremumKind) -> bool {
        let wants_min = matches!(self, Self::Floor | Self::SpeedDown | Self::AccelDown);
        match kind {
            ExtremumKind::Flat => true,
            ExtremumKind::Min => wants_min,
            ExtremumKind::Max => !wants_min,
        }
    }
}

/// The kind of a critical point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ExtremumKind {
    Min,
    Max,
    /// Degenerate (zero second derivative): either.
    Flat,
}

fn kind_of(curvature: f64) -> ExtremumKind {
    if curvature > 0.0 {
        ExtremumKind::Min
    } else if curvature < 0.0 {
        ExtremumKind::Max
    } else {
        ExtremumKind::Flat
    }
}

/// The critical points of S(θ) = s(cos θ) on [0, π] for a T-series `s`, sorted by θ: both ends
/// (where dS/dθ = −sin θ·s′ vanishes identically) and the interior roots of s′, each
/// classified by the sign of d²S/dθ² (s″ sin²θ at an interior root; −s′(1) at θ = 0,
/// s′(−1) at θ = π).
fn classified_extrema(s: &[f64]) -> Vec<(f64, ExtremumKind)> {
    let d1 = chebyshev::derivative(s);
    let d2 = chebyshev::derivative(&d1);
    let mut out = vec![(0.0, kind_of(-eval_t(&d1, 1.0)))];
    for x in chebyshev::roots_in_unit_interval(&d1) {
        if x > -1.0 && x < 1.0 {
            out.push((x.acos(), kind_of(eval_t(&d2, x))));
        }
    }
    out.push((std::f64::consts::PI, kind_of(eval_t(&d1, -1.0))));
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12);
    out
}

/// The interior critical points of P(θ) = Σ k c_k sin kθ: dP/dθ = S(θ), so they are the
/// roots of the T-series `s` of S inside (−1, 1), classified by d²P/dθ² = −sin θ·s′(x).
fn classified_extrema_p(s: &[f64]) -> Vec<(f64, ExtremumKind)> {
    let d1 = chebyshev::derivative(s);
    let mut out: Vec<(f64, ExtremumKind)> = chebyshev::roots_in_unit_interval(s)
        .into_iter()
        .filter(|x| *x > -1.0 && *x < 1.0)
        .map(|x| (x.acos(), kind_of(-eval_t(&d1, x))))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12);
    out
}

/// One active constraint of the polish: a row at a critical point θ (interior, so that it
/// moves, or an end point θ = 0, π of S, where dS/dθ = 0 identically).
#[derive(Debug, Clone, Copy)]
struct Active {
    theta: f64,
    con: Con,
    interior: bool,
    lambda: f64,
}

/// cos kθ and sin kθ for k = 0..n by the angle-addition recurrence.
fn cos_sin(theta: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let (s1, c1) = theta.sin_cos();
    let mut c = Vec::with_capacity(n);
    let mut s = Vec::with_capacity(n);
    let (mut ck, mut sk) = (1.0_f64, 0.0_f64);
    for _ in 0..n {
        c.push(ck);
        s.push(sk);
        let next_c = ck * c1 - sk * s1;
        let next_s = sk * c1 + ck * s1;
        ck = next_c;
        sk = next_s;
    }
    (c, s)
}

/// A row h(θ; z) = g(θ)·z + r(θ) and its first two θ-derivatives: `g[i]`, `r[i]` for d^i/dθ^i.
struct RowDerivs {
    g: [Vec<f64>; 3],
    r: [f64; 3],
}

/// The constant levels of the rows, in the LP's scaled units.
#[derive(Debug, Clone, Copy)]
struct Levels {
    floor: f64,
    speed_cap: f64,
    accel_cap: f64,
}

/// The row of `con` at θ: h = σ·(shape(θ; v) [+ φ]) + const [+ τ'], with shape S or P written
/// through the basis (free coefficients v, boundary conditions eliminated).
fn row_derivs(ctx: &Ctx, nz: usize, theta: f64, con: Con, lev: &Levels) -> RowDerivs {
    let p = ctx.basis.len();
    let n = ctx.basis.full_len();
    let (c, s) = cos_sin(theta, n);
    let mut out = RowDerivs {
        g: [vec![0.0; nz], vec![0.0; nz], vec![0.0; nz]],
        r: [0.0; 3],
    };
    let sign = match con {
        Con::Floor | Con::SpeedDown | Con::AccelDown => 1.0,
        Con::Peak | Con::SpeedUp | Con::AccelUp => -1.0,
    };
    for (order, (g, r)) in out.g.iter_mut().zip(out.r.iter_mut()).enumerate() {
        let w: Vec<f64> = (0..n)
            .map(|k| {
                let kf = k as f64;
                if con.on_p() {
                    // P = Σ k c_k sin kθ, P′ = Σ k² c_k cos kθ, P″ = −Σ k³ c_k sin kθ.
                    match order {
                        0 => kf * s[k],
                        1 => kf * kf * c[k],
                        _ => -kf * kf * kf * s[k],
                    }
                } else {
                    // S = Σ k² c_k cos kθ, S′ = −Σ k³ c_k sin kθ, S″ = −Σ k⁴ c_k cos kθ.
                    match order {
                        0 => kf * kf * c[k],
                        1 => -kf * kf * kf * s[k],
                        _ => -kf * kf * kf * kf * c[k],
                    }
                }
            })
            .collect();
        let (b, a) = ctx.basis.row(&w);
        for (gj, aj) in g.iter_mut().zip(&a) {
            *gj = sign * aj;
        }
        *r = sign * b;
    }
    match con {
        Con::Floor => {
            out.g[0][p] = 1.0;
            out.r[0] -= lev.floor;
        }
        Con::Peak => {
            out.g[0][p] = -1.0;
            out.g[0][p + 1] = 1.0;
        }
        Con::SpeedUp | Con::SpeedDown => out.r[0] += lev.speed_cap,
        Con::AccelUp | Con::AccelDown => out.r[0] += lev.accel_cap,
    }
    out
}

/// Largest Newton step in any θ (rad): a longer step means the start was too far off.
const MAX_THETA_STEP: f64 = 0.3;

/// The Newton step: LU with partial pivoting, or, when that fails or moves some θ (the
/// unknowns from `theta_start` on) by more than [`MAX_THETA_STEP`], the minimum-norm step from
/// the SVD with singular values below 1e-12 of the largest dropped. The SVD handles a
/// singular Jacobian of non-unique multipliers: the odd-cosine family's symmetric
/// T(π − θ) = 2 T̄ − T(θ) pairs every peak with a floor, and only the sums of the pairs'
/// multipliers are determined. `None` (give up) if that step still moves some θ too far:
/// shortening such steps was tried and mostly led to a wrong KKT point.
fn newton_step(
    jac: nalgebra::DMatrix<f64>,
    rhs: nalgebra::DVector<f64>,
    theta_start: usize,
) -> Option<nalgebra::DVector<f64>> {
    let tame = |s: &nalgebra::DVector<f64>| {
        s.iter().all(|v| v.is_finite())
            && s.iter()
                .skip(theta_start)
                .all(|v| v.abs() <= MAX_THETA_STEP)
    };
    if let Some(s) = jac.clone().lu().solve(&rhs) {
        if tame(&s) {
            return Some(s);
        }
    }
    let svd = jac.svd(true, true);
    let cut = 1e-12 * svd.singular_values.max();
    let s = svd.solve(&rhs, cut).ok()?;
    tame(&s).then_some(s)
}

/// `g·z + r`.
fn row_value(g: &[f64], r: f64, z: &[f64]) -> f64 {
    g.iter().zip(z).map(|(a, b)| a * b).sum::<f64>() + r
}

/// Newton's method on the KKT system of the semi-infinite LP ("local reduction"), from the
/// active set the LP's duals show: unknowns z, the multipliers λ of the active rows and
/// thrust bounds, and the positions θ of the interior active extrema; equations
/// Σ λ_a g_a(θ_a) + Σ μ_t g_t = c (stationarity), h_a(θ_a; z) = 0 (active),
/// ∂h_a/∂θ(θ_a; z) = 0 (the active points are extrema), and the active thrust bounds. It
/// converges quadratically, where the exchange converges linearly (each round only halves the
/// gap the LP can exploit around an extremum).
///
/// A converged point with every λ > 0 is a KKT point of the convex semi-infinite LP and so
/// minimises it: for any z meeting all constraints, c·z = Σ λ_a g_a·z + Σ μ_t g_t·z ≥
/// −Σ λ_a r_a − Σ μ_t r_t = c·z_N. It is accepted only if its exact extrema then meet every
/// constraint (the same check as the exchange's); otherwise the exchange goes on, with the
/// new violators as extra cuts.
pub(crate) fn polish(
    ctx: &Ctx,
    grid: &[GridPoint],
    objective: LpObjective,
    lv: &LpLevels,
    d: &Deltas,
    start: &LpPoint,
    k: &mut Counters,
) -> Polish {
    // The active set from the LP's duals, and the layout of the unknowns.
    let Some(kkt) = Kkt::from_start(ctx, grid, objective, lv, start) else {
        return Polish::Failed;
    };
    // Newton from the LP solution to a KKT point.
    let mut u = kkt.initial_unknowns(start);
    if !kkt.newton(ctx, &mut u, k) {
        return Polish::Failed;
    }
    // The law at that point, if its multipliers and thrust are admissible.
    let Some((v, thrust, tau)) = kkt.law(lv, &u) else {
        return Polish::Failed;
    };
    // Accepted only if its exact extrema meet every constraint.
    let c = ctx.basis.full(&v);
    let viol = violators(ctx, lv, &c, thrust, tau, d);
    if viol.is_empty() {
        Polish::Done(Iterate {
            v,
            thrust,
            reduced: false,
        })
    } else {
        Polish::Violators(viol)
    }
}

/// The active thrust rows (fixed, min or max) with their LP duals.
type ThrustRows = Vec<(RowTag, f64)>;

/// The KKT system of one polish: the active rows and thrust bounds, and where each unknown
/// sits in u = [z | λ | μ | θ_interior] (z = [v, φ, τ']).
struct Kkt {
    /// Free coefficients (the length of v).
    p: usize,
    /// Length of z: v, φ and, for the peak objective, τ'.
    nz: usize,
    /// Whether z carries τ' (the peak objective).
    with_tau: bool,
    /// The tension scale s_T (N).
    st: f64,
    /// φ per newton of thrust.
    phi_per_n: f64,
    /// Thrust bounds as the LP has them.
    thrust_min: f64,
    thrust_max: Option<f64>,
    /// The rows' constant levels, scaled.
    lev: Levels,
    /// The active rows, sorted by θ.
    active: Vec<Active>,
    /// The active thrust rows with their LP duals.
    thrust_rows: ThrustRows,
    /// Indices into `active` of the interior rows (whose θ is an unknown).
    interior: Vec<usize>,
}

impl Kkt {
    /// The active set the LP's duals show, each row moved to the nearest critical point of
    /// its kind; `None` when there is no positive dual, a row has no fitting critical point,
    /// or an active row is one the polish does not model.
    fn from_start(
        ctx: &Ctx,
        grid: &[GridPoint],
        objective: LpObjective,
        lv: &LpLevels,
        start: &LpPoint,
    ) -> Option<Self> {
        let p = ctx.basis.len();
        let with_tau = objective == LpObjective::MinPeak;
        let nz = p + 1 + usize::from(with_tau);
        let st = ctx.sc.tension;
        let phi_per_n = ctx.sc.m / (ctx.sc.m1 * st);
        let lev = Levels {
            floor: lv.tension_floor / st,
            speed_cap: lv.speed_cap.map_or(f64::INFINITY, |v| v / ctx.sc.rate),
            accel_cap: lv.accel_cap.map_or(f64::INFINITY, |a| a / ctx.sc.accel),
        };
        let max_dual = start
            .duals
            .iter()
            .filter(|(t, _)| *t != RowTag::ThrustFixed)
            .fold(0.0_f64, |m, (_, y)| m.max(*y));
        if max_dual.is_nan() || max_dual <= 0.0 {
            return None;
        }
        let (active, thrust_rows) = active_rows(ctx, grid, lv, start, ACTIVE_DUAL_REL * max_dual)?;
        let interior: Vec<usize> = (0..active.len()).filter(|&a| active[a].interior).collect();
        Some(Self {
            p,
            nz,
            with_tau,
            st,
            phi_per_n,
            thrust_min: lv.thrust_min,
            thrust_max: lv.thrust_max,
            lev,
            active,
            thrust_rows,
            interior,
        })
    }

    /// Number of active rows.
    fn na(&self) -> usize {
        self.active.len()
    }

    /// Index in u of the first interior θ (after z, λ and μ).
    fn theta_start(&self) -> usize {
        self.nz + self.na() + self.thrust_rows.len()
    }

    /// Number of unknowns.
    fn len(&self) -> usize {
        self.theta_start() + self.interior.len()
    }

    /// The unknowns at the LP solution: z, the duals grouped by extremum, the thrust duals and
    /// the positions of the interior extrema.
    fn initial_unknowns(&self, start: &LpPoint) -> Vec<f64> {
        let (p, nz, na, nt) = (self.p, self.nz, self.na(), self.thrust_rows.len());
        let mut u = vec![0.0; self.len()];
        u[..p].copy_from_slice(&start.v);
        u[p] = start.thrust * self.phi_per_n;
        if self.with_tau {
            u[p + 1] = start.tau / self.st;
        }
        for (a, act) in self.active.iter().enumerate() {
            u[nz + a] = act.lambda;
        }
        for (t, &(_, y)) in self.thrust_rows.iter().enumerate() {
            u[nz + na + t] = y;
        }
        for (i, &a) in self.interior.iter().enumerate() {
            u[nz + na + nt + i] = self.active[a].theta;
        }
        u
    }

    /// Thrust row h_t = g_t·φ + r_t, as Clarabel has it (b − A z).
    fn thrust_row(&self, tag: RowTag) -> (f64, f64) {
        match tag {
            RowTag::ThrustMin => (1.0, -self.thrust_min * self.phi_per_n),
            RowTag::ThrustMax => (
                -1.0,
                self.thrust_max.unwrap_or(f64::INFINITY) * self.phi_per_n,
            ),
            _ => (
                -1.0,
                self.thrust_max.unwrap_or(self.thrust_min) * self.phi_per_n,
            ),
        }
    }

    /// Newton's iteration on `u` (at most [`NEWTON_MAX_STEPS`] steps); `true` when it
    /// converged (or stalled at the rounding level) with every θ inside (0, π).
    fn newton(&self, ctx: &Ctx, u: &mut [f64], k: &mut Counters) -> bool {
        use std::f64::consts::PI;
        let theta_start = self.theta_start();
        let mut prev = f64::INFINITY;
        for _ in 0..NEWTON_MAX_STEPS {
            k.newton_steps += 1;
            let (jac, res, worst) = self.system(ctx, u);
            if !worst.is_finite() {
                return false;
            }
            // Converged, or stalled at the rounding level of the residuals.
            if worst < NEWTON_RESIDUAL || (worst < NEWTON_STALL && worst > 0.25 * prev) {
                return true;
            }
            prev = worst;
            let Some(step) = newton_step(jac, -res, theta_start) else {
                return false;
            };
            for (x, s) in u.iter_mut().zip(step.iter()) {
                *x += s;
            }
            if u[theta_start..].iter().any(|t| !(*t > 0.0 && *t < PI)) {
                return false;
            }
        }
        false
    }

    /// The Jacobian and residual of the KKT equations at `u`, and the worst residual
    /// (stationarity rows relative to the size of their terms).
    fn system(
        &self,
        ctx: &Ctx,
        u: &[f64],
    ) -> (nalgebra::DMatrix<f64>, nalgebra::DVector<f64>, f64) {
        let (p, nz, na, nt) = (self.p, self.nz, self.na(), self.thrust_rows.len());
        let n = self.len();
        let i_obj = if self.with_tau { p + 1 } else { p };
        let mut jac = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut res = nalgebra::DVector::<f64>::zeros(n);
        // Magnitudes of the stationarity sums, to judge their residuals relatively.
        let mut mag = vec![1.0; nz];
        res[i_obj] = -1.0;
        let mut ii = 0;
        for (a, act) in self.active.iter().enumerate() {
            let th = if act.interior {
                u[nz + na + nt + ii]
            } else {
                act.theta
            };
            let rd = row_derivs(ctx, nz, th, act.con, &self.lev);
            let lam = u[nz + a];
            res[nz + a] = row_value(&rd.g[0], rd.r[0], &u[..nz]);
            for i in 0..nz {
                res[i] += lam * rd.g[0][i];
                mag[i] += (lam * rd.g[0][i]).abs();
                jac[(i, nz + a)] = rd.g[0][i];
                jac[(nz + a, i)] = rd.g[0][i];
            }
            if act.interior {
                let q = nz + na + nt + ii;
                let h1 = row_value(&rd.g[1], rd.r[1], &u[..nz]);
                let h2 = row_value(&rd.g[2], rd.r[2], &u[..nz]);
                res[q] = h1;
                for i in 0..nz {
                    jac[(i, q)] = lam * rd.g[1][i];
                    jac[(q, i)] = rd.g[1][i];
                }
                jac[(nz + a, q)] = h1;
                jac[(q, q)] = h2;
                ii += 1;
            }
        }
        for (t, &(tag, _)) in self.thrust_rows.iter().enumerate() {
            let (gp, r) = self.thrust_row(tag);
            let mu = u[nz + na + t];
            res[p] += mu * gp;
            mag[p] += (mu * gp).abs();
            jac[(p, nz + na + t)] = gp;
            jac[(nz + na + t, p)] = gp;
            res[nz + na + t] = gp * u[p] + r;
        }
        let worst = res
            .iter()
            .enumerate()
            .map(|(i, r)| if i < nz { r.abs() / mag[i] } else { r.abs() })
            .fold(0.0_f64, f64::max);
        (jac, res, worst)
    }

    /// The law (v, thrust, τ) at a converged `u`; `None` if a multiplier of an inequality is
    /// not positive (the active set was wrong) or the thrust leaves its bounds.
    fn law(&self, lv: &LpLevels, u: &[f64]) -> Option<(Vec<f64>, f64, Option<f64>)> {
        let (p, nz, na) = (self.p, self.nz, self.na());
        // Multipliers of inequalities must be positive (else the active set was wrong).
        let positive = (0..na).all(|a| u[nz + a] > 0.0)
            && self
                .thrust_rows
                .iter()
                .enumerate()
                .all(|(t, (tag, _))| *tag == RowTag::ThrustFixed || u[nz + na + t] > 0.0);
        if !positive {
            return None;
        }
        let v = u[..p].to_vec();
        // A thrust on an active bound is that bound, bit-exact (Newton meets it to rounding).
        let on = |tag: RowTag| self.thrust_rows.iter().any(|(t, _)| *t == tag);
        let thrust = if on(RowTag::ThrustFixed) || on(RowTag::ThrustMin) {
            lv.thrust_min
        } else if let (true, Some(hi)) = (on(RowTag::ThrustMax), lv.thrust_max) {
            hi
        } else {
            u[p] / self.phi_per_n
        };
        if thrust.is_nan() || thrust < lv.thrust_min || lv.thrust_max.is_some_and(|hi| thrust > hi)
        {
            return None;
        }
        let tau = self.with_tau.then(|| u[p + 1] * self.st);
        Some((v, thrust, tau))
    }
}

/// The active rows (duals above `thr`, grouped by the critical point of their kind nearest
/// their grid point, sorted by θ) and the active thrust rows; `None` when a row has no
/// fitting critical point or an active reel-in row (not modelled) is among them.
fn active_rows(
    ctx: &Ctx,
    grid: &[GridPoint],
    lv: &LpLevels,
    start: &LpPoint,
    thr: f64,
) -> Option<(Vec<Active>, ThrustRows)> {
    use std::f64::consts::PI;
    // Critical points of S (tension, acceleration rows) and P (speed rows) of the LP solution.
    let c = ctx.basis.full(&start.v);
    let s_series: Vec<f64> = c
        .iter()
        .enumerate()
        .map(|(k, ck)| (k * k) as f64 * ck)
        .collect();
    let crit_s = classified_extrema(&s_series);
    let crit_p = if lv.speed_cap.is_some() {
        classified_extrema_p(&s_series)
    } else {
        Vec::new()
    };
    let mut active: Vec<Active> = Vec::new();
    let mut thrust_rows: ThrustRows = Vec::new();
    for &(tag, y) in &start.duals {
        if let Some((j, con)) = Con::from_tag(tag) {
            if y <= thr {
                continue;
            }
            let th = grid[j].x.clamp(-1.0, 1.0).acos();
            let crit = if con.on_p() { &crit_p } else { &crit_s };
            let &(ct, _) = crit
                .iter()
                .filter(|(_, kind)| con.fits(*kind))
                .min_by(|a, b| (a.0 - th).abs().total_cmp(&(b.0 - th).abs()))?;
            match active
                .iter_mut()
                .find(|a| a.con == con && (a.theta - ct).abs() < 1e-12)
            {
                Some(a) => a.lambda += y,
                None => active.push(Active {
                    theta: ct,
                    con,
                    interior: ct > 0.0 && ct < PI,
                    lambda: y,
                }),
            }
            continue;
        }
        match tag {
            RowTag::ThrustFixed => thrust_rows.push((tag, y)),
            RowTag::ThrustMin | RowTag::ThrustMax if y > thr => thrust_rows.push((tag, y)),
            // An active reel-in row (Q = 0 inside the manoeuvre) is not modelled.
            RowTag::Reel(_, ReelRow::In) if y > thr => return None,
            _ => {}
        }
    }
    active.sort_by(|a, b| a.theta.total_cmp(&b.theta));
    Some((active, thrust_rows))
}
