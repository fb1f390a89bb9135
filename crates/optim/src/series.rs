//! Chebyshev-series helpers the optimiser needs beyond `tether_sim::chebyshev`: values of
//! T_k and U_k at a point, conversion of a U-series to a T-series, and series products.

/// `[T_0(x), …, T_{n−1}(x)]` by the three-term recurrence.
pub(crate) fn t_values(x: f64, n: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(n);
    for k in 0..n {
        let val = match k {
            0 => 1.0,
            1 => x,
            _ => 2.0 * x * v[k - 1] - v[k - 2],
        };
        v.push(val);
    }
    v
}

/// `[U_0(x), …, U_{n−1}(x)]` by the three-term recurrence.
pub(crate) fn u_values(x: f64, n: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(n);
    for k in 0..n {
        let val = match k {
            0 => 1.0,
            1 => 2.0 * x,
            _ => 2.0 * x * v[k - 1] - v[k - 2],
        };
        v.push(val);
    }
    v
}

/// Chebyshev-T coefficients of `Σ_n d_n U_n(x)`.
///
/// Identity (from `sin((n+1)θ) = sin θ · (2 Σ' cos jθ)` summed over `j ≡ n (mod 2)`):
/// `U_n = 2 Σ_{j ≤ n, j ≡ n (mod 2)} T_j − [n even]·T_0`, e.g. `U_2 = T_0 + 2T_2`, `U_3 = 2T_1 + 2T_3`.
/// The result has the same length as `d`.
pub(crate) fn u_to_t(d: &[f64]) -> Vec<f64> {
    let n = d.len();
    let mut c = vec![0.0; n];
    // Suffix sums over indices of equal parity: c_j = 2 Σ_{n ≥ j, n ≡ j} d_n.
    let mut acc = [0.0_f64; 2];
    for j in (0..n).rev() {
        acc[j % 2] += d[j];
        c[j] = 2.0 * acc[j % 2];
    }
    if n > 0 {
        // Each even n contributed 2·T_0 but needs only T_0.
        c[0] -= acc[0];
    }
    c
}

/// Product of two Chebyshev-T series: `T_i T_j = (T_{i+j} + T_{|i−j|}) / 2`.
pub(crate) fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, ai) in a.iter().enumerate() {
        for (j, bj) in b.iter().enumerate() {
            let p = 0.5 * ai * bj;
            c[i + j] += p;
            c[i.abs_diff(j)] += p;
        }
    }
    c
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use tether_sim::chebyshev::{eval_t, eval_u};

    #[test]
    fn u_to_t_matches_direct_evaluation() {
        let d = [0.3, -1.2, 0.7, 2.0, -0.4, 0.05, 1.1];
        let c = u_to_t(&d);
        for i in 0..=100 {
            let x = -1.0 + 2.0 * i as f64 / 100.0;
            // Both are sums of O(1) terms of size ≤ (n+1)|d|: agreement to 1e-13 is rounding.
            assert_relative_eq!(eval_t(&c, x), eval_u(&d, x), epsilon = 1e-13);
        }
        assert_eq!(u_to_t(&[]), Vec::<f64>::new());
        assert_relative_eq!(u_to_t(&[0.0, 0.0, 1.0])[0], 1.0); // U_2 = T_0 + 2 T_2
        assert_relative_eq!(u_to_t(&[0.0, 0.0, 1.0])[2], 2.0);
    }

    #[test]
    fn product_matches_pointwise_product() {
        let a = [0.5, -0.25, 0.1, 0.3];
        let b = [1.0, 0.0, -0.5];
        let c = multiply(&a, &b);
        assert_eq!(c.len(), 6);
        for i in 0..=50 {
            let x = (std::f64::consts::PI * i as f64 / 50.0).cos();
            assert_relative_eq!(
                eval_t(&c, x),
                eval_t(&a, x) * eval_t(&b, x),
                epsilon = 1e-14
            );
        }
        let t = t_values(0.3, 5);
        let u = u_values(0.3, 5);
        assert_relative_eq!(
            t[4],
            eval_t(&[0.0, 0.0, 0.0, 0.0, 1.0], 0.3),
            epsilon = 1e-15
        );
        assert_relative_eq!(
            u[4],
            eval_u(&[0.0, 0.0, 0.0, 0.0, 1.0], 0.3),
            epsilon = 1e-15
        );
    }
}
