//! Chebyshev series on [-1, 1]: Clenshaw evaluation, derivatives, real roots from the colleague matrix, exact extrema, and Clenshaw with a rigorous rounding bound (the certificate's evaluation).
//!
//! A Chebyshev series is a slice `c: &[f64]` meaning `p(x) = Σ_{k=0}^{n} c[k] T_k(x)`; an empty
//! slice is the zero polynomial. In the application `x = cos(ωt)` with `ω = π / t_k`, so
//! `cos(kωt) = T_k(x)` and `g(θ) = p(cos θ) = Σ c_k cos kθ` for `θ = ωt ∈ [0, π]`.
//!
//! No function here panics on finite input; non-finite input may give NaN results.

use nalgebra::linalg::Schur;
use nalgebra::DMatrix;

/// Trailing coefficients with `|c_k| < TRIM_REL · max|c|` are dropped before root finding.
const TRIM_REL: f64 = 1e-14;
/// Eigenvalues with `|Im| <` this are accepted as real roots outright.
const IM_TOL: f64 = 1e-8;
/// Eigenvalues with `IM_TOL ≤ |Im| <` this are accepted when `p` (nearly) vanishes at their
/// polished real part: this catches double roots, whose eigenvalues split by ~√ε.
const IM_TOL_NEAR_DOUBLE: f64 = 1e-5;
/// Root candidates outside `[-1 - RANGE_TOL, 1 + RANGE_TOL]` are discarded.
const RANGE_TOL: f64 = 1e-9;
/// Sorted roots closer than this are merged.
const MERGE_TOL: f64 = 1e-12;
/// Newton steps used to polish each root.
const NEWTON_STEPS: usize = 6;

/// Σ c_k T_k(x) by the Clenshaw recurrence.
///
/// Uses `b_k = c_k + 2x·b_{k+1} − b_{k+2}` for `k = n, …, 1` and returns `c_0 + x·b_1 − b_2`.
/// An empty slice evaluates to `0.0`.
pub fn eval_t(c: &[f64], x: f64) -> f64 {
    eval_t_with_error(c, x).0
}

/// Clenshaw evaluation of `Σ c_k T_k(x)` together with a rigorous bound on its rounding error
/// (for `|x| ≤ 1`).
///
/// Derivation: write the computed recurrence as `b̃_k = c_k + 2x b̃_{k+1} − b̃_{k+2} + ε_k` and
/// the final step as `p̃ = c_0 + x b̃_1 − b̃_2 + ε_0`. The errors `e_k = b̃_k − b_k` obey the
/// same recurrence with forcing `ε_k`, so `e_k = Σ_{j≥k} U_{j−k}(x) ε_j`, and
/// `p̃ − p(x) = x e_1 − e_2 + ε_0 = Σ_j ε_j (x U_{j−1} − U_{j−2}) + ε_0 = Σ_j ε_j T_j(x)`.
/// Hence `|p̃ − p(x)| ≤ Σ_j |ε_j|` on `[-1, 1]`. Each step is three rounded operations
/// `t₁ = fl(2x·b)`, `t₂ = fl(c + t₁)`, `t₃ = fl(t₂ − b')` (the factor 2 is exact), giving
/// `|ε| ≤ u(1+2u)(|c| + 2|t₁| + |t₃|)` with `u = ε_mach/2`. The returned bound uses the factor
/// `ε_mach = 2u` instead, whose margin also covers the rounding of the bound's own sum.
pub fn eval_t_with_error(c: &[f64], x: f64) -> (f64, f64) {
    let Some((&c0, rest)) = c.split_first() else {
        return (0.0, 0.0);
    };
    let two_x = 2.0 * x;
    let mut b1 = 0.0_f64; // b_{k+1}
    let mut b2 = 0.0_f64; // b_{k+2}
    let mut err_sum = 0.0_f64;
    for &ck in rest.iter().rev() {
        let t1 = two_x * b1;
        let t2 = ck + t1;
        let t3 = t2 - b2;
        err_sum += ck.abs() + 2.0 * t1.abs() + t3.abs();
        b2 = b1;
        b1 = t3;
    }
    let s1 = x * b1;
    let s2 = c0 + s1;
    let v = s2 - b2;
    err_sum += c0.abs() + 2.0 * s1.abs() + v.abs();
    (v, err_sum * f64::EPSILON)
}

/// Σ d_k U_k(x) (Chebyshev polynomials of the second kind) by the Clenshaw recurrence.
///
/// Uses `b_k = d_k + 2x·b_{k+1} − b_{k+2}` for `k = n, …, 0` and returns `b_0`
/// (because `U_0 = 1`, `U_{−1} = 0`). An empty slice evaluates to `0.0`.
pub fn eval_u(d: &[f64], x: f64) -> f64 {
    let two_x = 2.0 * x;
    let mut b1 = 0.0_f64;
    let mut b2 = 0.0_f64;
    for &dk in d.iter().rev() {
        let b0 = dk + two_x * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    b1
}

/// Chebyshev coefficients of dp/dx (length n, or [0.0] for a constant / empty input).
///
/// For `c` of length `n + 1` the result `d` has length `n` and is computed by the backward
/// recurrence `d_{k} = d_{k+2} + 2(k+1) c_{k+1}` (with `d_n = d_{n+1} = 0`), followed by halving
/// `d_0`.
pub fn derivative(c: &[f64]) -> Vec<f64> {
    let n = c.len().saturating_sub(1);
    if n == 0 {
        return vec![0.0];
    }
    let mut d = vec![0.0_f64; n + 2];
    for k in (0..n).rev() {
        d[k] = d[k + 2] + 2.0 * (k as f64 + 1.0) * c[k + 1];
    }
    d.truncate(n);
    d[0] *= 0.5;
    d
}

/// Length of `c` after dropping trailing coefficients below `TRIM_REL · max|c|` (and exact
/// zeros). Returns 0 for the zero polynomial.
fn trimmed_len(c: &[f64]) -> usize {
    let max = c.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if max == 0.0 {
        return 0;
    }
    let thresh = TRIM_REL * max;
    let mut len = c.len();
    while len > 0 && c[len - 1].abs() < thresh {
        len -= 1;
    }
    len
}

/// The colleague matrix of `c` (degree `n = c.len() − 1 ≥ 1`, `c_n ≠ 0`): its eigenvalues are
/// the roots of `Σ c_k T_k`.
///
/// With `v = (T_0(x), …, T_{n−1}(x))ᵀ`: `x T_0 = T_1` (row 0: `A[0][1] = 1`),
/// `x T_i = (T_{i−1} + T_{i+1})/2` (rows `1..n−1`), and in the last row
/// `T_n = −Σ_{k<n} c_k T_k / c_n`, so `A[n−1][k] −= c_k / (2 c_n)`. Then `A v = x v` at every
/// root `x`. For `n = 1` the matrix is `[−c_0 / c_1]`.
fn colleague_matrix(c: &[f64]) -> DMatrix<f64> {
    let n = c.len().saturating_sub(1);
    let mut a = DMatrix::<f64>::zeros(n, n);
    if n == 0 {
        return a;
    }
    let cn = c[n];
    if n == 1 {
        a[(0, 0)] = -c[0] / cn;
        return a;
    }
    a[(0, 1)] = 1.0;
    for i in 1..n - 1 {
        a[(i, i - 1)] = 0.5;
        a[(i, i + 1)] = 0.5;
    }
    a[(n - 1, n - 2)] += 0.5;
    for (k, &ck) in c[..n].iter().enumerate() {
        a[(n - 1, k)] -= 0.5 * (ck / cn);
    }
    a
}

/// Diagonal similarity balancing by powers of two (Parlett–Reinsch, as in LAPACK `gebal`
/// without permutations). Eigenvalues are unchanged; their accuracy improves when the last
/// row of the colleague matrix is large.
fn balance(a: &mut DMatrix<f64>) {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    for _sweep in 0..64 {
        let mut converged = true;
        for i in 0..n {
            let mut col = 0.0_f64;
            let mut row = 0.0_f64;
            for j in 0..n {
                if j != i {
                    col += a[(j, i)].abs();
                    row += a[(i, j)].abs();
                }
            }
            if col == 0.0 || row == 0.0 || !col.is_finite() || !row.is_finite() {
                continue;
            }
            let sum = col + row;
            let mut f = 1.0_f64;
            let mut g = row / RADIX;
            let mut cc = col;
            let mut guard = 0;
            while cc < g && guard < 2000 {
                f *= RADIX;
                cc *= RADIX * RADIX;
                guard += 1;
            }
            g = row * RADIX;
            while cc >= g && guard < 4000 {
                f /= RADIX;
                cc /= RADIX * RADIX;
                guard += 1;
            }
            if col * f + row / f < 0.95 * sum {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// Real roots of p in [-1, 1], sorted ascending, duplicates (within 1e-12) merged.
/// Method: trim trailing coefficients that are negligible relative to max|c| (< 1e-14·max),
/// degree 1 and 2 in closed form (converted to monomial form `2c₂x² + c₁x + (c₀ − c₂)` and
/// solved with the cancellation-free quadratic formula), otherwise eigenvalues of the
/// (balanced) colleague matrix via a Schur decomposition, keeping those with `|Im| < 1e-8`
/// (or `|Im| < 1e-5` when p nearly vanishes at the polished real part, which catches double
/// roots whose eigenvalues split into a complex pair) and real part in `[-1-1e-9, 1+1e-9]`,
/// clamped to `[-1, 1]`. Each is polished with a few Newton steps on the full (untrimmed)
/// series, keeping a step only if it reduces `|p|`. If the eigenvalue iteration fails to
/// converge, sign changes on a Chebyshev grid are bisected instead.
/// Zero polynomial (or a nonzero constant, or non-finite coefficients): returns empty.
pub fn roots_in_unit_interval(c: &[f64]) -> Vec<f64> {
    real_roots(c, false)
}

/// Shared root finder. `generous` keeps every near-real candidate (used for extrema, where an
/// extra candidate is harmless but a missed one is not).
fn real_roots(c: &[f64], generous: bool) -> Vec<f64> {
    if c.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let len = trimmed_len(c);
    if len <= 1 {
        return Vec::new();
    }
    let t = &c[..len];
    let n = len - 1;
    let abs_sum: f64 = c.iter().map(|v| v.abs()).sum();
    // |p| below this is indistinguishable from zero in floating point.
    let zero_tol = 100.0 * (c.len() as f64 + 1.0) * f64::EPSILON * abs_sum;
    let dc = derivative(c);

    // (candidate x, accepted outright?)
    let mut cands: Vec<(f64, bool)> = Vec::new();
    match n {
        1 => cands.push((-t[0] / t[1], true)),
        2 => {
            let a = 2.0 * t[2];
            let b = t[1];
            let cc = t[0] - t[2];
            let disc = b * b - 4.0 * a * cc;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                if q == 0.0 {
                    cands.push((0.0, true));
                } else {
                    cands.push((q / a, true));
                    cands.push((cc / q, true));
                }
            } else {
                // Complex pair; a (numerically) double root shows up here.
                cands.push((-b / (2.0 * a), generous));
            }
        }
        _ => {
            let mut m = colleague_matrix(t);
            balance(&mut m);
            match Schur::try_new(m, f64::EPSILON, 1000 + 200 * n) {
                Some(schur) => {
                    for z in schur.complex_eigenvalues().iter() {
                        let im = z.im.abs();
                        if im < IM_TOL {
                            cands.push((z.re, true));
                        } else if im < IM_TOL_NEAR_DOUBLE || (generous && im < 1e-3) {
                            cands.push((z.re, generous));
                        }
                    }
                }
                None => {
                    for x in bisection_roots(c, (8 * n).max(64)) {
                        cands.push((x, true));
                    }
                }
            }
        }
    }

    let mut roots: Vec<f64> = cands
        .into_iter()
        .filter(|&(x, _)| x.is_finite() && (-1.0 - RANGE_TOL..=1.0 + RANGE_TOL).contains(&x))
        .filter_map(|(x, accept)| {
            let x = polish(c, &dc, x.clamp(-1.0, 1.0));
            if accept || eval_t(c, x).abs() <= zero_tol {
                Some(x)
            } else {
                None
            }
        })
        .collect();
    roots.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(roots.len());
    for x in roots {
        match out.last() {
            Some(&last) if x - last <= MERGE_TOL => {}
            _ => out.push(x),
        }
    }
    out
}

/// A few Newton steps on the series, each kept only if it reduces `|p|`; stays in `[-1, 1]`.
fn polish(c: &[f64], dc: &[f64], mut x: f64) -> f64 {
    let mut px = eval_t(c, x);
    for _ in 0..NEWTON_STEPS {
        if px == 0.0 {
            break;
        }
        let dpx = eval_t(dc, x);
        if dpx == 0.0 || !dpx.is_finite() {
            break;
        }
        let xn = (x - px / dpx).clamp(-1.0, 1.0);
        let pn = eval_t(c, xn);
        if pn.abs() < px.abs() {
            x = xn;
            px = pn;
        } else {
            break;
        }
    }
    x
}

/// Fallback: bisect every sign change of `p` on the Chebyshev grid `cos(πi/m)`.
fn bisection_roots(c: &[f64], m: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let node = |i: usize| (std::f64::consts::PI * i as f64 / m as f64).cos();
    let mut xa = node(m);
    let mut pa = eval_t(c, xa);
    if pa == 0.0 {
        out.push(xa);
    }
    for i in (0..m).rev() {
        let xb = node(i);
        let pb = eval_t(c, xb);
        if pb == 0.0 {
            out.push(xb);
        } else if pa != 0.0 && (pa < 0.0) != (pb < 0.0) {
            let (mut lo, mut hi, mut plo) = (xa, xb, pa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let pm = eval_t(c, mid);
                if pm == 0.0 {
                    lo = mid;
                    hi = mid;
                    break;
                }
                if (pm < 0.0) == (plo < 0.0) {
                    lo = mid;
                    plo = pm;
                } else {
                    hi = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        xa = xb;
        pa = pb;
    }
    out
}

/// One extremum: where and what.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Location in `[-1, 1]`.
    pub x: f64,
    /// `p(x)`, evaluated with [`eval_t`].
    pub value: f64,
}

/// Exact minimum and maximum of p over [-1, 1]: candidates are x = -1, x = 1 and the roots of p'.
///
/// Returns `(min, max)`. Roots of `p'` are found as in [`roots_in_unit_interval`] but every
/// near-real eigenvalue is kept as a candidate (an extra candidate cannot hurt). Ties go to
/// the leftmost candidate; a constant (or empty) series gives both extrema at `x = -1`.
pub fn extrema(c: &[f64]) -> (Extremum, Extremum) {
    let mut cands = vec![-1.0_f64];
    cands.extend(real_roots(&derivative(c), true));
    cands.push(1.0);
    let first = Extremum {
        x: -1.0,
        value: eval_t(c, -1.0),
    };
    let (mut lo, mut hi) = (first, first);
    for &x in &cands[1..] {
        let value = eval_t(c, x);
        if value < lo.value {
            lo = Extremum { x, value };
        }
        if value > hi.value {
            hi = Extremum { x, value };
        }
    }
    (lo, hi)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::{assert_abs_diff_eq, assert_relative_eq};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// Series of `len` coefficients uniform in [-1, 1), the k-th scaled by (1 + k)^−`decay`.
    fn series(len: std::ops::RangeInclusive<usize>, decay: f64) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(-1.0..1.0f64, len).prop_map(move |v| {
            v.into_iter()
                .enumerate()
                .map(|(k, x)| x / (1.0 + k as f64).powf(decay))
                .collect()
        })
    }

    /// Multiply a Chebyshev series by (x − r): x T_0 = T_1, x T_k = (T_{k+1} + T_{k−1})/2.
    fn mul_linear(c: &[f64], r: f64) -> Vec<f64> {
        let mut out = vec![0.0; c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            out[k] -= r * ck;
            if k == 0 {
                out[1] += ck;
            } else {
                out[k + 1] += 0.5 * ck;
                out[k - 1] += 0.5 * ck;
            }
        }
        out
    }

    fn from_roots(roots: &[f64]) -> Vec<f64> {
        roots.iter().fold(vec![1.0], |c, &r| mul_linear(&c, r))
    }

    fn t_k(k: usize) -> Vec<f64> {
        let mut c = vec![0.0; k + 1];
        c[k] = 1.0;
        c
    }

    proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn eval_t_matches_cosines(c in series(0..=41, 0.0)) {
        {
            for i in 0..=200 {
                let theta = PI * i as f64 / 200.0;
                let direct: f64 = c
                    .iter()
                    .enumerate()
                    .map(|(k, ck)| ck * (k as f64 * theta).cos())
                    .sum();
                // tolerance: Clenshaw error ~ n² ε Σ|c| near ±1, generous 1e-12
                assert_abs_diff_eq!(eval_t(&c, theta.cos()), direct, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn eval_u_matches_sine_ratio(d in series(0..=30, 0.0)) {
        {
            for i in 1..200 {
                let theta = PI * i as f64 / 200.0;
                let direct: f64 = d
                    .iter()
                    .enumerate()
                    .map(|(k, dk)| dk * ((k as f64 + 1.0) * theta).sin() / theta.sin())
                    .sum();
                assert_abs_diff_eq!(eval_u(&d, theta.cos()), direct, epsilon = 1e-10);
            }
        }
    }

    #[test]
    fn eval_error_bound_is_consistent(c in series(30..=30, 0.0)) {
        for i in 0..=50 {
            let x = -1.0 + 2.0 * i as f64 / 50.0;
            let (v, err) = eval_t_with_error(&c, x);
            assert_eq!(v.to_bits(), eval_t(&c, x).to_bits());
            assert!((0.0..1e-11).contains(&err));
        }
    }
    }

    #[test]
    fn eval_u_at_one() {
        // U_k(1) = k + 1
        for k in 0..10 {
            assert_relative_eq!(eval_u(&t_k(k), 1.0), k as f64 + 1.0, max_relative = 1e-14);
        }
    }

    /// Double-double Clenshaw (error-free transforms) as a high-precision reference.
    fn eval_t_dd(c: &[f64], x: f64) -> f64 {
        fn two_sum(a: f64, b: f64) -> (f64, f64) {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        }
        fn add(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
            let (s, e) = two_sum(a.0, b.0);
            let e = e + a.1 + b.1;
            two_sum(s, e)
        }
        fn mul_f(a: (f64, f64), x: f64) -> (f64, f64) {
            let p = a.0 * x;
            let e = a.0.mul_add(x, -p) + a.1 * x;
            two_sum(p, e)
        }
        let neg = |a: (f64, f64)| (-a.0, -a.1);
        let (mut b1, mut b2) = ((0.0, 0.0), (0.0, 0.0));
        for &ck in c[1..].iter().rev() {
            let b0 = add(add((ck, 0.0), mul_f(b1, 2.0 * x)), neg(b2));
            b2 = b1;
            b1 = b0;
        }
        let v = add(add((c[0], 0.0), mul_f(b1, x)), neg(b2));
        v.0 + v.1
    }

    /// The running error bound of `eval_t_with_error` covers the error against a
    /// double-double reference, and is below 1 in ratio.
    fn check_running_error_bound(c: &[f64]) {
        let mut worst_ratio = 0.0_f64;
        {
            for i in 0..=400 {
                let x = if i < 20 {
                    1.0 - i as f64 * 1e-9
                } else {
                    (PI * i as f64 / 400.0).cos()
                };
                let (v, err) = eval_t_with_error(c, x);
                let actual = (v - eval_t_dd(c, x)).abs();
                assert!(actual <= err, "x {x}: {actual} > {err}");
                if err > 0.0 {
                    worst_ratio = worst_ratio.max(actual / err);
                }
            }
        }
        assert!(worst_ratio < 1.0);
    }

    #[test]
    fn running_error_bound_covers_adversarial_series() {
        // Intermediates grow like k² at x = 1.
        for len in [2, 5, 20, 61] {
            check_running_error_bound(&vec![1.0; len]);
        }
    }

    proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn running_error_bound_covers_actual_error(c in series(2..=61, 0.0)) {
        check_running_error_bound(&c);
    }

    #[test]
    fn derivative_matches_finite_difference(c in series(2..=15, 1.0)) {
        let d = derivative(&c);
        let h = 1e-6;
        for i in 0..=40 {
            let x = -0.99 + 1.98 * i as f64 / 40.0;
            let fd = (eval_t(&c, x + h) - eval_t(&c, x - h)) / (2.0 * h);
            // central difference error O(h² |p‴|) + O(ε/h): 1e-6 is ample
            assert_abs_diff_eq!(eval_t(&d, x), fd, epsilon = 1e-6);
        }
    }

    }

    proptest! {
    #![proptest_config(ProptestConfig::with_cases(5))]
    #[test]
    fn extrema_random_degree_20_vs_dense_sampling(c in series(21..=21, 2.0)) {
        let (lo, hi) = extrema(&c);
        let (mut smin, mut smax) = (f64::INFINITY, f64::NEG_INFINITY);
        let m = 200_000;
        for i in 0..=m {
            let v = eval_t(&c, (PI * i as f64 / m as f64).cos());
            smin = smin.min(v);
            smax = smax.max(v);
        }
        assert!(lo.value <= smin + 1e-12, "{} vs {smin}", lo.value);
        assert!(hi.value >= smax - 1e-12, "{} vs {smax}", hi.value);
        assert_abs_diff_eq!(lo.value, smin, epsilon = 1e-9);
        assert_abs_diff_eq!(hi.value, smax, epsilon = 1e-9);
        assert_abs_diff_eq!(eval_t(&c, lo.x), lo.value, epsilon = 0.0);
    }

    }

    #[test]
    fn bisection_fallback_finds_simple_roots() {
        let inside = [-0.8, -0.1, 0.45, 0.9];
        let c = from_roots(&[-0.8, -0.1, 0.45, 0.9, 1.7]);
        let r = bisection_roots(&c, 64);
        assert_abs_diff_eq!(r.as_slice(), inside.as_slice(), epsilon = 1e-14);
    }

    #[test]
    fn roots_with_small_leading_coefficient_and_high_degree() {
        // Small but untrimmed leading coefficient: balancing keeps interior roots accurate.
        let mut c = from_roots(&[-0.6, 0.1, 0.5]);
        c.push(1e-11);
        let r = roots_in_unit_interval(&c);
        assert_eq!(r.len(), 3, "{r:?}");
        for x in &r {
            assert_abs_diff_eq!(eval_t(&c, *x), 0.0, epsilon = 1e-14);
        }
    }

    #[test]
    fn roots_of_degree_33() {
        // One fixed jitter: the residual check at working accuracy below does not hold for
        // every jitter (roots crowding toward −1 are ill-conditioned in the f64 coefficients),
        // so this is a known-answer case rather than a property.
        check_degree_33_roots(&[
            -0.6466453765153084,
            -0.8458225120399587,
            -0.9663727463593355,
            0.7915241117328771,
            -0.06281200455931923,
            0.21413987677863666,
            -0.8404895939508383,
            0.9727030577895306,
            0.6470070651045581,
            -0.35033146824769656,
            0.09104413030614578,
            0.8010117107011616,
            -0.29666744224933517,
            0.4300660183571261,
            -0.6646634350960856,
            0.7758657722714275,
            -0.8500112980954733,
            0.3280642448298501,
            0.8005461574368842,
            0.29094108534482577,
            -0.5733211736672117,
            0.3903730919423505,
            0.48187695779564543,
            -0.2949291048873752,
            -0.964551043032456,
            -0.8199532593510497,
            -0.5279182299761283,
            0.9852959293380148,
            0.5421538071582825,
            -0.6335734023438635,
        ]);
    }

    /// Degree 33: 30 well-separated interior roots, jittered by `jitter` (30 values in
    /// [-1, 1), times 0.3 of the spacing), and 3 outside.
    fn check_degree_33_roots(jitter: &[f64]) {
        let inside: Vec<f64> = (0..30)
            .rev()
            .map(|j| 0.98 * ((j as f64 + 0.5 + 0.3 * jitter[j]) * PI / 30.0).cos())
            .collect();
        let mut all = inside.clone();
        all.extend([1.3, -1.5, 2.0]);
        let c = from_roots(&all);
        let r = roots_in_unit_interval(&c);
        assert_eq!(r.len(), inside.len(), "{r:?}");
        // The f64 coefficients of this product carry construction rounding that moves the
        // roots near -1 by ~1e-4, so compare with the intended roots loosely and check that
        // each found root is a root of the stored coefficients to working accuracy
        // (double-double residual below ε·Σ|c_k|).
        assert_abs_diff_eq!(r.as_slice(), inside.as_slice(), epsilon = 1e-3);
        let scale: f64 = c.iter().map(|v| v.abs()).sum::<f64>() * f64::EPSILON;
        for x in &r {
            assert!(eval_t_dd(&c, *x).abs() <= scale, "{x}");
        }
        // Self-consistency: the roots are exactly the sign changes on a dense grid.
        let m = 100_000;
        let mut changes = 0;
        let mut prev = eval_t(&c, -1.0);
        for i in 1..=m {
            let v = eval_t(&c, -1.0 + 2.0 * i as f64 / m as f64);
            if (v < 0.0) != (prev < 0.0) {
                changes += 1;
            }
            prev = v;
        }
        assert_eq!(changes, r.len());
    }

    #[test]
    fn derivative_special_cases() {
        assert_eq!(derivative(&[]).len(), 1);
        assert_abs_diff_eq!(derivative(&[]).as_slice(), [0.0].as_slice());
        assert_abs_diff_eq!(derivative(&[3.0]).as_slice(), [0.0].as_slice());
        assert_abs_diff_eq!(derivative(&[3.0, 2.0]).as_slice(), [2.0].as_slice());
        // d/dx T_2 = 4x = 4 T_1
        assert_abs_diff_eq!(derivative(&t_k(2)).as_slice(), [0.0, 4.0].as_slice());
    }

    #[test]
    fn derivative_matches_k_u_identity() {
        // d/dx T_k = k U_{k−1}
        for k in 1..25 {
            let d = derivative(&t_k(k));
            assert_eq!(d.len(), k);
            let mut u = vec![0.0; k];
            u[k - 1] = k as f64;
            for i in 0..=100 {
                let x = -1.0 + 2.0 * i as f64 / 100.0;
                assert_relative_eq!(
                    eval_t(&d, x),
                    eval_u(&u, x),
                    epsilon = 1e-11,
                    max_relative = 1e-12
                );
            }
        }
    }

    #[test]
    fn colleague_matrix_convention() {
        // T_3 = 4x³ − 3x: colleague matrix [[0,1,0],[1/2,0,1/2],[0,1/2,0]].
        let a = colleague_matrix(&t_k(3));
        let expected = [[0.0, 1.0, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.0]];
        for (i, row) in expected.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                assert_abs_diff_eq!(a[(i, j)], e, epsilon = 0.0);
            }
        }
        // A v = x v with v = (T_0..T_{n−1})(x) at each root of a random cubic.
        let c = from_roots(&[-0.7, 0.2, 0.9]);
        let a = colleague_matrix(&c);
        for &r in &[-0.7, 0.2, 0.9] {
            let v = nalgebra::DVector::from_vec(vec![1.0, r, 2.0 * r * r - 1.0]);
            let av = &a * &v;
            for i in 0..3 {
                assert_abs_diff_eq!(av[i], r * v[i], epsilon = 1e-14);
            }
        }
        // Roots of T_3 are cos(π/6·(2j+1)).
        let roots = roots_in_unit_interval(&t_k(3));
        let mut expected: Vec<f64> = (0..3)
            .map(|j| (PI / 6.0 * (2 * j + 1) as f64).cos())
            .collect();
        expected.sort_by(f64::total_cmp);
        assert_abs_diff_eq!(roots.as_slice(), expected.as_slice(), epsilon = 1e-14);
    }

    #[test]
    fn roots_of_t_n() {
        for n in 1..=25usize {
            let roots = roots_in_unit_interval(&t_k(n));
            let mut expected: Vec<f64> = (1..=n)
                .map(|j| ((2 * j - 1) as f64 * PI / (2 * n) as f64).cos())
                .collect();
            expected.sort_by(f64::total_cmp);
            assert_eq!(roots.len(), n, "T_{n}");
            assert_abs_diff_eq!(roots.as_slice(), expected.as_slice(), epsilon = 1e-12);
        }
    }

    #[test]
    fn roots_of_linear_factor_products() {
        let inside = [-0.93, -0.5, 0.1, 0.33, 0.7, 0.95];
        let mut all = inside.to_vec();
        all.extend([1.5, -2.0, 3.0]);
        let c = from_roots(&all);
        let roots = roots_in_unit_interval(&c);
        assert_abs_diff_eq!(roots.as_slice(), inside.as_slice(), epsilon = 1e-12);
        // Scaled, and with roots at the end points.
        let c: Vec<f64> = from_roots(&[-1.0, 0.0, 1.0])
            .iter()
            .map(|v| v * 1e6)
            .collect();
        let roots = roots_in_unit_interval(&c);
        assert_abs_diff_eq!(
            roots.as_slice(),
            [-1.0, 0.0, 1.0].as_slice(),
            epsilon = 1e-12
        );
        // Quadratic closed form.
        let roots = roots_in_unit_interval(&from_roots(&[0.25, -0.6]));
        assert_abs_diff_eq!(roots.as_slice(), [-0.6, 0.25].as_slice(), epsilon = 1e-14);
    }

    #[test]
    fn no_roots_in_interval() {
        assert!(roots_in_unit_interval(&[2.0, 1.0]).is_empty());
        assert!(roots_in_unit_interval(&[1.5, 0.0, 0.5]).is_empty()); // x² + 1
        assert!(roots_in_unit_interval(&[3.0, 0.0, 0.0, 1.0, 0.0, 1.0]).is_empty());
        assert!(roots_in_unit_interval(&from_roots(&[1.5, -2.0, 3.0, -1.1, 1.01])).is_empty());
        // 1 + (x² + 0.25)·… : x² + 0.25 = 0.75 T_0 + 0.5 T_2, times (x − 2)
        assert!(roots_in_unit_interval(&mul_linear(&[0.75, 0.0, 0.5], 2.0)).is_empty());
    }

    #[test]
    fn double_roots() {
        let c = from_roots(&[0.3, 0.3]);
        let roots = roots_in_unit_interval(&c);
        assert!(!roots.is_empty());
        assert!(roots.iter().any(|r| (r - 0.3).abs() < 1e-6), "{roots:?}");
        let c = from_roots(&[0.3, 0.3, -0.5, 0.8]);
        let roots = roots_in_unit_interval(&c);
        assert!(roots.iter().any(|r| (r - 0.3).abs() < 1e-6), "{roots:?}");
        assert!(roots.iter().any(|r| (r + 0.5).abs() < 1e-12), "{roots:?}");
        assert!(roots.iter().any(|r| (r - 0.8).abs() < 1e-12), "{roots:?}");
        assert!(roots.len() <= 4);
        for r in &roots {
            assert_abs_diff_eq!(eval_t(&c, *r), 0.0, epsilon = 1e-12);
        }
        // T_2 + 1 = 2x²: double root at 0.
        let roots = roots_in_unit_interval(&[1.0, 0.0, 1.0]);
        assert!(roots.iter().any(|r| r.abs() < 1e-6), "{roots:?}");
    }

    #[test]
    fn degenerate_inputs() {
        assert!(roots_in_unit_interval(&[]).is_empty());
        assert!(roots_in_unit_interval(&[0.0]).is_empty());
        assert!(roots_in_unit_interval(&[0.0, 0.0, 0.0]).is_empty());
        assert!(roots_in_unit_interval(&[2.0]).is_empty());
        assert!(roots_in_unit_interval(&[1.0, 0.5, 0.0, 0.0]).is_empty());
        assert!(roots_in_unit_interval(&[1.0, 0.5, 1e-300]).is_empty());
        let r = roots_in_unit_interval(&[0.5, 1.0, 0.0]);
        assert_abs_diff_eq!(r.as_slice(), [-0.5].as_slice(), epsilon = 1e-15);
        // Non-finite input: no panic.
        let _ = roots_in_unit_interval(&[f64::NAN, 1.0, 2.0, 3.0]);
        let _ = extrema(&[f64::NAN, 1.0, 2.0, 3.0]);
        let _ = extrema(&[f64::INFINITY, 1.0]);
        let _ = eval_t(&[1.0, 2.0], f64::NAN);
        // Extreme dynamic range must not panic.
        let _ = roots_in_unit_interval(&[1e300, -1e-300, 1e-13 * 1e300, 1e300]);
    }

    #[test]
    fn extrema_simple() {
        let (lo, hi) = extrema(&[0.0, 1.0]);
        assert_abs_diff_eq!(lo.x, -1.0, epsilon = 1e-15);
        assert_abs_diff_eq!(lo.value, -1.0, epsilon = 1e-15);
        assert_abs_diff_eq!(hi.x, 1.0, epsilon = 1e-15);
        assert_abs_diff_eq!(hi.value, 1.0, epsilon = 1e-15);
        let (lo, hi) = extrema(&t_k(2));
        assert_abs_diff_eq!(lo.x, 0.0, epsilon = 1e-15);
        assert_abs_diff_eq!(lo.value, -1.0, epsilon = 1e-15);
        assert_abs_diff_eq!(hi.value, 1.0, epsilon = 1e-15);
        let (lo, hi) = extrema(&[]);
        assert_abs_diff_eq!(lo.value, 0.0, epsilon = 0.0);
        assert_abs_diff_eq!(hi.value, 0.0, epsilon = 0.0);
        let (lo, hi) = extrema(&[2.5]);
        assert_abs_diff_eq!(lo.value, 2.5, epsilon = 0.0);
        assert_abs_diff_eq!(hi.value, 2.5, epsilon = 0.0);
        // (x − 0.2)^4 + 1: quadruple-flat minimum at 0.2
        let c: Vec<f64> = {
            let mut c = from_roots(&[0.2, 0.2, 0.2, 0.2]);
            c[0] += 1.0;
            c
        };
        let (lo, _) = extrema(&c);
        assert_abs_diff_eq!(lo.value, 1.0, epsilon = 1e-14);
    }
}
