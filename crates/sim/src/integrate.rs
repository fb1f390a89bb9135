//! Integrators: the paper's classic fixed-step RK4 and adaptive Dormand–Prince 5(4) with dense
//! output, both giving an interpolant over each step so events can be located inside it.

/// An ODE y' = f(t, y) whose right-hand side depends on time through shared inputs (for the
/// tether, the commanded length law at t), evaluated once per distinct stage time.
pub trait System<const N: usize> {
    /// How many leading components of the state [`Self::rhs`] reads (the rest, quadratures
    /// such as work integrals, only accumulate): the stage states of a step are formed for
    /// these alone, the others keep the step start's values, which the right-hand side never
    /// sees. All of them by default.
    const READS: usize = N;
    /// Time-dependent inputs at one instant.
    type Inputs: Copy;
    /// The inputs at time `t`.
    fn inputs(&self, t: f64) -> Self::Inputs;
    /// The right-hand side at `t`, with the inputs at `t` already evaluated.
    fn rhs(&self, t: f64, u: &Self::Inputs, y: &[f64; N]) -> [f64; N];
}

#[inline]
fn axpy<const N: usize, const M: usize>(
    y: &[f64; N],
    h: f64,
    terms: [(&[f64; N], f64); M],
) -> [f64; N] {
    stage_state(y, h, terms, N)
}

/// y + h·Σ cⱼ kⱼ in the first `reads` components (the others are y's): a stage's input state,
/// of which the right-hand side reads only the first [`System::READS`].
/// The terms are an array, not a slice, so that their loop is unrolled.
#[inline(always)]
fn stage_state<const N: usize, const M: usize>(
    y: &[f64; N],
    h: f64,
    terms: [(&[f64; N], f64); M],
    reads: usize,
) -> [f64; N] {
    let mut out = *y;
    for (k, c) in terms {
        let hc = h * c;
        for i in 0..reads.min(N) {
            out[i] += hc * k[i];
        }
    }
    out
}

/// An interpolant over one accepted step [t0, t0 + h].
#[derive(Debug, Clone, Copy)]
pub enum Dense<const N: usize> {
    /// Cubic Hermite from the end states and slopes (used with RK4: O(h⁴) accurate, like the
    /// step itself).
    Hermite {
        /// Step start.
        t0: f64,
        /// Step size.
        h: f64,
        /// State at t0.
        y0: [f64; N],
        /// Slope at t0.
        f0: [f64; N],
        /// State at t0 + h.
        y1: [f64; N],
        /// Slope at t0 + h.
        f1: [f64; N],
    },
    /// Dormand–Prince's fourth-order continuous extension (Hairer, Nørsett & Wanner, II.6).
    Dopri {
        /// Step start.
        t0: f64,
        /// Step size.
        h: f64,
        /// The five coefficient vectors of the continuous extension.
        r: [[f64; N]; 5],
    },
}

impl<const N: usize> Dense<N> {
    /// Step start time.
    pub fn t0(&self) -> f64 {
        match self {
            Self::Hermite { t0, .. } | Self::Dopri { t0, .. } => *t0,
        }
    }

    /// Step end time.
    pub fn t1(&self) -> f64 {
        match self {
            Self::Hermite { t0, h, .. } | Self::Dopri { t0, h, .. } => t0 + h,
        }
    }

    /// Where component `i`'s slope is stationary strictly inside the step (its second
    /// derivative on the interpolant vanishes), with the slope there: at most two points,
    /// from the interpolant's polynomial in closed form (linear for the cubic Hermite,
    /// quadratic for the quartic Dormand–Prince extension). Returns the points and their count.
    pub fn stationary_slopes(&self, i: usize) -> ([(f64, f64); 2], usize) {
        // The component as a polynomial in s = (t − t0)/h: y = Σ a_k s^k, k = 0..4.
        let (t0, h, a) = match self {
            Self::Hermite {
                t0,
                h,
                y0,
                f0,
                y1,
                f1,
            } => {
                let (p0, p1, d0, d1) = (y0[i], y1[i], h * f0[i], h * f1[i]);
                (
                    *t0,
                    *h,
                    [
                        p0,
                        d0,
                        -3.0 * p0 - 2.0 * d0 + 3.0 * p1 - d1,
                        2.0 * p0 + d0 - 2.0 * p1 + d1,
                        0.0,
                    ],
                )
            }
            Self::Dopri { t0, h, r } => {
                // r0 + s(r1 + (1−s)(r2 + s(r3 + (1−s) r4))) expanded in powers of s.
                let (r0, r1, r2, r3, r4) = (r[0][i], r[1][i], r[2][i], r[3][i], r[4][i]);
                (*t0, *h, [r0, r1 + r2, r3 + r4 - r2, -r3 - 2.0 * r4, r4])
            }
        };
        // y'' ∝ 2 a2 + 6 a3 s + 12 a4 s² = 0.
        let (qa, qb, qc) = (12.0 * a[4], 6.0 * a[3], 2.0 * a[2]);
        let mut roots = [f64::NAN; 2];
        if qa == 0.0 {
            if qb != 0.0 {
                roots[0] = -qc / qb;
            }
        } else {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                // The stable pair: q = −(b + sign(b)·√disc)/2, roots q/a and c/q.
                let q = -0.5 * (qb + disc.sqrt().copysign(qb));
                roots = [q / qa, if q != 0.0 { qc / q } else { f64::NAN }];
            }
        }
        let mut out = [(0.0, 0.0); 2];
        let mut n = 0;
        for sr in roots {
            if sr > 0.0 && sr < 1.0 {
                let slope = (a[1] + sr * (2.0 * a[2] + sr * (3.0 * a[3] + sr * 4.0 * a[4]))) / h;
                out[n] = (t0 + sr * h, slope);
                n += 1;
            }
        }
        (out, n)
    }

    /// The interpolated state at `t` (meant for t in [t0, t1]).
    pub fn eval(&self, t: f64) -> [f64; N] {
        match self {
            Self::Hermite {
                t0,
                h,
                y0,
                f0,
                y1,
                f1,
            } => {
                let s = (t - t0) / h;
                let s2 = s * s;
                let s3 = s2 * s;
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let mut out = [0.0; N];
                for i in 0..N {
                    out[i] = h00 * y0[i] + h * h10 * f0[i] + h01 * y1[i] + h * h11 * f1[i];
                }
                out
            }
            Self::Dopri { t0, h, r } => {
                let th = (t - t0) / h;
                let th1 = 1.0 - th;
                let mut out = [0.0; N];
                for i in 0..N {
                    out[i] =
                        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
                }
                out
            }
        }
    }
}

/// One classic RK4 step from (t, y) with slope `f0` = f(t, y); returns the new state, the slope
/// and inputs at t + h (to be reused as the next step's first stage).
pub fn rk4_step<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], S::Inputs) {
    let uh = sys.inputs(t + 0.5 * h);
    let u1 = sys.inputs(t + h);
    let (y1, f1) = rk4_step_with(sys, t, y, f0, h, &uh, &u1);
    (y1, f1, u1)
}

/// [`rk4_step`] with the inputs at t + h/2 (`uh`) and t + h (`u1`) supplied by the caller, who
/// may compute them more cheaply than [`System::inputs`] (for instance by rotating cos ωt).
#[inline(always)]
pub fn rk4_step_with<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
    uh: &S::Inputs,
    u1: &S::Inputs,
) -> ([f64; N], [f64; N]) {
    let th = t + 0.5 * h;
    let t1 = t + h;
    let hh = 0.5 * h;
    let stage = |k: &[f64; N], c: f64| -> [f64; N] {
        let mut out = *y;
        for (o, ki) in out.iter_mut().zip(k).take(S::READS) {
            *o += c * ki;
        }
        out
    };
    let k2 = sys.rhs(th, uh, &stage(f0, hh));
    let k3 = sys.rhs(th, uh, &stage(&k2, hh));
    let k4 = sys.rhs(t1, u1, &stage(&k3, h));
    let mut y1 = *y;
    let h6 = h / 6.0;
    for i in 0..N {
        y1[i] += h6 * (f0[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    let f1 = sys.rhs(t1, u1, &y1);
    (y1, f1)
}

/// Settings of the adaptive Dormand–Prince 5(4) integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopriSettings {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// Largest step allowed (s).
    pub max_step: f64,
    /// Smallest step before the run is declared failed (s).
    pub min_step: f64,
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The outcome of one attempted Dormand–Prince step.
#[derive(Debug, Clone, Copy)]
pub struct DopriAttempt<const N: usize, U> {
    /// The proposed new state (fifth order).
    pub y1: [f64; N],
    /// Slope at the new state (FSAL: the next step's first stage).
    pub f1: [f64; N],
    /// Inputs at t + h.
    pub u1: U,
    /// Scaled RMS error estimate; the step is accepted when it is <= 1.
    pub err: f64,
    /// The continuous extension over the step.
    pub dense: Dense<N>,
}

/// The fractions of a step at which Dormand–Prince evaluates the inputs after its first stage:
/// c2, c3, c4, c5 and the step's end (stages 6 and 7 share it).
pub const DOPRI_STAGE_FRACTIONS: [f64; 5] = [C2, C3, C4, C5, 1.0];

/// `input` at Dormand–Prince's stage times after the first of a step of size `h` from `t`
/// (t + cᵢ h for [`DOPRI_STAGE_FRACTIONS`], the last exactly t + h), in order: written out
/// rather than mapped over the fractions, since `array::map` of a closure is not unrolled in
/// the inner loop.
#[inline(always)]
pub fn dopri_stage_inputs<U>(mut input: impl FnMut(f64) -> U, t: f64, h: f64) -> [U; 5] {
    let c = DOPRI_STAGE_FRACTIONS;
    [
        input(t + c[0] * h),
        input(t + c[1] * h),
        input(t + c[2] * h),
        input(t + c[3] * h),
        input(t + h),
    ]
}

/// Attempts one Dormand–Prince 5(4) step of size `h` from (t, y) with slope `k1`.
pub fn dopri_step<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
    set: &DopriSettings,
) -> DopriAttempt<N, S::Inputs> {
    let u = dopri_stage_inputs(|tt| sys.inputs(tt), t, h);
    dopri_step_with(sys, t, y, k1, h, set, &u)
}

/// [`dopri_step`] with the inputs at t + cᵢ h ([`DOPRI_STAGE_FRACTIONS`]) supplied by the
/// caller, who may compute them more cheaply than [`System::inputs`] (by rotating cos ωt).
#[inline(always)]
pub fn dopri_step_with<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
    set: &DopriSettings,
    u: &[S::Inputs; 5],
) -> DopriAttempt<N, S::Inputs> {
    let k2 = sys.rhs(t + C2 * h, &u[0], &stage_state(y, h, [(k1, A21)], S::READS));
    let k3 = sys.rhs(
        t + C3 * h,
        &u[1],
        &stage_state(y, h, [(k1, A31), (&k2, A32)], S::READS),
    );
    let k4 = sys.rhs(
        t + C4 * h,
        &u[2],
        &stage_state(y, h, [(k1, A41), (&k2, A42), (&k3, A43)], S::READS),
    );
    let k5 = sys.rhs(
        t + C5 * h,
        &u[3],
        &stage_state(
            y,
            h,
            [(k1, A51), (&k2, A52), (&k3, A53), (&k4, A54)],
            S::READS,
        ),
    );
    let t1 = t + h;
    let u1 = u[4];
    let k6 = sys.rhs(
        t1,
        &u1,
        &stage_state(
            y,
            h,
            [(k1, A61), (&k2, A62), (&k3, A63), (&k4, A64), (&k5, A65)],
            S::READS,
        ),
    );
    let y1 = axpy(
        y,
        h,
        [(k1, A71), (&k3, A73), (&k4, A74), (&k5, A75), (&k6, A76)],
    );
    let k7 = sys.rhs(t1, &u1, &y1);
    let mut acc = 0.0;
    for i in 0..N {
        let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        let sc = set.atol + set.rtol * y[i].abs().max(y1[i].abs());
        acc += (e / sc) * (e / sc);
    }
    let err = (acc / N as f64).sqrt();
    let mut r = [[0.0; N]; 5];
    for i in 0..N {
        let dy = y1[i] - y[i];
        let bspl = h * k1[i] - dy;
        r[0][i] = y[i];
        r[1][i] = dy;
        r[2][i] = bspl;
        r[3][i] = dy - h * k7[i] - bspl;
        r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
    DopriAttempt {
        y1,
        f1: k7,
        u1,
        err: if err.is_finite() { err } else { f64::INFINITY },
        dense: Dense::Dopri { t0: t, h, r },
    }
}

/// The step-size factor after a step with scaled error `err` (safety 0.9, exponent 1/5,
/// clamped to [0.2, 5]). err^(−1/5) is computed without `powf`: outside [0.9⁵/5⁵, 0.9⁵/0.2⁵]
/// the clamp decides; inside, a first guess from the exponent bits (within 7 %) is refined by
/// three Newton steps on y⁵·err = 1, to within 1e-5 of `powf` (a test checks it): the factor is
/// a heuristic with a safety factor of 0.9, and its last digits only move the next step.
pub fn dopri_factor(err: f64) -> f64 {
    // 0.9·err^(−1/5) >= 5 ⇔ err <= (0.9/5)^5, and <= 0.2 ⇔ err >= (0.9/0.2)^5.
    const LO: f64 = 1.889_568e-4; // (0.18)^5
    const HI: f64 = 1845.28125; // (4.5)^5
    if err.is_nan() || err <= LO {
        return 5.0;
    }
    if err >= HI {
        return 0.2;
    }
    // x^(−1/5) from the bits: log2 y ≈ −(log2 x)/5, and the bits are about 2^52·(log2 + 1023).
    const ONE: f64 = (1023u64 << 52) as f64;
    let mut y = f64::from_bits((1.2 * ONE - 0.2 * err.to_bits() as f64) as u64);
    for _ in 0..3 {
        let y2 = y * y;
        y *= 1.2 - 0.2 * err * y2 * y2 * y;
    }
    (0.9 * y).clamp(0.2, 5.0)
}

/// A first step size by the standard heuristic (Hairer, Nørsett & Wanner, II.4).
pub fn initial_step<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    set: &DopriSettings,
) -> f64 {
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..N {
        let sc = set.atol + set.rtol * y[i].abs();
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(set.max_step);
    let y1 = axpy(y, h0, [(f0, 1.0)]);
    let u = sys.inputs(t + h0);
    let f1 = sys.rhs(t + h0, &u, &y1);
    let mut d2 = 0.0;
    for i in 0..N {
        let sc = set.atol + set.rtol * y[i].abs();
        d2 += ((f1[i] - f0[i]) / sc).powi(2);
    }
    let d2 = (d2 / N as f64).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(set.max_step).max(set.min_step)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Harmonic oscillator y'' = −y.
    struct Osc;
    impl System<2> for Osc {
        type Inputs = ();
        fn inputs(&self, _t: f64) {}
        fn rhs(&self, _t: f64, _u: &(), y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let run = |h: f64| {
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            let mut f = Osc.rhs(0.0, &(), &y);
            let n = (1.0 / h).round() as usize;
            for _ in 0..n {
                let (y1, f1, _) = rk4_step(&Osc, t, &y, &f, h);
                y = y1;
                f = f1;
                t += h;
            }
            (y[0] - 1f64.cos()).abs()
        };
        let ratio = run(0.02) / run(0.01);
        // Halving h divides a fourth-order global error by 2⁴ = 16 (within 10 %).
        assert_relative_eq!(ratio, 16.0, max_relative = 0.1);
    }

    #[test]
    fn dopri_meets_tolerance_and_dense_output_is_accurate() {
        let set = DopriSettings {
            rtol: 1e-10,
            atol: 1e-12,
            max_step: 1.0,
            min_step: 1e-12,
        };
        let (mut t, mut y) = (0.0, [1.0, 0.0]);
        let mut f = Osc.rhs(0.0, &(), &y);
        let mut h = initial_step(&Osc, t, &y, &f, &set);
        let mut worst_dense: f64 = 0.0;
        while t < 10.0 {
            h = h.min(10.0 - t);
            let a = dopri_step(&Osc, t, &y, &f, h, &set);
            if a.err <= 1.0 {
                for j in 1..10 {
                    let tm = t + h * j as f64 / 10.0;
                    worst_dense = worst_dense.max((a.dense.eval(tm)[0] - tm.cos()).abs());
                }
                t += h;
                y = a.y1;
                f = a.f1;
            }
            h *= dopri_factor(a.err);
        }
        // Global error of a 1e-10-tolerance run over 10 s: well under 1e-8.
        assert!((y[0] - 10f64.cos()).abs() < 1e-8, "{}", y[0] - 10f64.cos());
        // The continuous extension is fourth order: its error is a little above the step's.
        assert!(worst_dense < 1e-8, "{worst_dense}");
    }

    #[test]
    fn step_factor_matches_powf() {
        let mut err: f64 = 1e-6;
        while err < 1e5 {
            let want = if err <= 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            assert_relative_eq!(dopri_factor(err), want, max_relative = 1e-5);
            err *= 1.013;
        }
        assert_eq!(dopri_factor(0.0), 5.0);
        assert_eq!(dopri_factor(f64::INFINITY), 0.2);
    }

    #[test]
    fn stationary_slopes_are_the_inflections_of_the_interpolant() {
        // y = t⁴ − 2t³ on [0, 2] as a Dormand–Prince extension (it holds any quartic):
        // y'' = 12t² − 12t vanishes at t = 1 (inside) and t = 0 (the start, left out).
        let quartic = |t: f64| t.powi(4) - 2.0 * t.powi(3);
        // Fit r0..r4 of r0 + s(r1 + (1−s)(r2 + s(r3 + (1−s) r4))) to five points.
        let h = 2.0;
        let y: Vec<f64> = (0..5).map(|k| quartic(h * k as f64 / 4.0)).collect();
        let (r0, r1) = (y[0], y[4] - y[0]);
        // At s = 1/2, 1/4, 3/4 the remaining three unknowns solve a linear system.
        let rest = |s: f64, v: f64| (v - r0 - s * r1) / (s * (1.0 - s));
        let (g1, g2, g3) = (rest(0.5, y[2]), rest(0.25, y[1]), rest(0.75, y[3]));
        // g(s) = r2 + s r3 + s(1−s) r4 at the three points.
        let m = [[1.0, 0.5, 0.25], [1.0, 0.25, 0.1875], [1.0, 0.75, 0.1875]];
        let g = [g1, g2, g3];
        let det = |a: [[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det(m);
        let col = |j: usize| {
            let mut a = m;
            for (row, gi) in a.iter_mut().zip(g) {
                row[j] = gi;
            }
            det(a) / d
        };
        let r = [[r0], [r1], [col(0)], [col(1)], [col(2)]];
        let dense: Dense<1> = Dense::Dopri { t0: 0.0, h, r };
        for t in [0.3, 1.1, 1.7] {
            assert_relative_eq!(dense.eval(t)[0], quartic(t), epsilon = 1e-12);
        }
        let (pts, n) = dense.stationary_slopes(0);
        assert_eq!(n, 1);
        assert_relative_eq!(pts[0].0, 1.0, epsilon = 1e-12);
        // y' = 4t³ − 6t² = −2 at t = 1.
        assert_relative_eq!(pts[0].1, -2.0, epsilon = 1e-12);
        // A cubic Hermite of y = t³ on [−1, 2]: y'' = 6t vanishes at t = 0, slope 0.
        let cubic: Dense<1> = Dense::Hermite {
            t0: -1.0,
            h: 3.0,
            y0: [-1.0],
            f0: [3.0],
            y1: [8.0],
            f1: [12.0],
        };
        let (pts, n) = cubic.stationary_slopes(0);
        assert_eq!(n, 1);
        assert!(pts[0].0.abs() < 1e-12 && pts[0].1.abs() < 1e-12);
    }

    #[test]
    fn hermite_reproduces_a_cubic() {
        // y = t³ has slope 3t²: cubic Hermite over [1, 2] is exact.
        let d: Dense<1> = Dense::Hermite {
            t0: 1.0,
            h: 1.0,
            y0: [1.0],
            f0: [3.0],
            y1: [8.0],
            f1: [12.0],
        };
        for t in [1.0, 1.25, 1.5, 1.9, 2.0] {
            assert_relative_eq!(d.eval(t)[0], t * t * t, epsilon = 1e-13);
        }
    }
}
