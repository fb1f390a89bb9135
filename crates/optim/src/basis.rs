//! The affine map from the LP's free coefficients to a law's full cosine coefficients, with the
//! boundary conditions (4) eliminated exactly, and the per-system scales of the LP rows.

use crate::problem::Family;
use tether_sim::{LawSpec, SystemParams};

/// Relative size (to the largest free coefficient) below which the free even coefficients
/// c_2, c_4, … of a cosine law are the zeros the reflection symmetry makes them (see
/// [`Basis::snap_symmetric`]); the LP returns such zeros as rounding noise of order 1e-18.
pub(crate) const SYMMETRY_ZERO_REL: f64 = 1e-12;

/// Full cosine coefficients `c = base + Σ_j v_j·cols[j]` (L = L0/2 Σ c_k cos kωt).
///
/// * `cosine`, coefficients `[c0..cK]`: the free variables are `c2..cK`; L(0) = L0 and
///   L(t_k) = 0 (Σ c_k = 2, Σ (−1)^k c_k = 0) give `c0 = 1 − Σ_{even k≥2} c_k` and
///   `c1 = 1 − Σ_{odd k≥3} c_k`.
/// * `odd_cosine`, `[a1, a3, …]`: `c0 = 1`, free `a3, a5, …`, and eq. (7) gives
///   `a1 = 1 − Σ_{i≥1} a_{2i+1}`.
///
/// Every v therefore meets the boundary conditions to rounding.
#[derive(Debug, Clone)]
pub(crate) struct Basis {
    pub family: Family,
    /// c at v = 0.
    pub base: Vec<f64>,
    /// Index k of the coefficient each free variable sets directly.
    pub free_k: Vec<usize>,
}

impl Basis {
    pub fn new(family: Family, terms: usize) -> Self {
        match family {
            Family::Cosine => {
                let mut base = vec![0.0; terms.max(2)];
                base[0] = 1.0;
                base[1] = 1.0;
                Self {
                    family,
                    base,
                    free_k: (2..terms).collect(),
                }
            }
            Family::OddCosine => {
                let mut base = vec![0.0; 2 * terms.max(1)];
                base[0] = 1.0;
                base[1] = 1.0;
                Self {
                    family,
                    base,
                    free_k: (1..terms).map(|i| 2 * i + 1).collect(),
                }
            }
        }
    }

    /// Number of free variables.
    pub fn len(&self) -> usize {
        self.free_k.len()
    }

    /// Number of full cosine coefficients (K + 1).
    pub fn full_len(&self) -> usize {
        self.base.len()
    }

    /// The coefficient that absorbs free variable j (c0 or c1 for cosine, c1 = a1 for odd).
    fn partner(&self, k: usize) -> usize {
        match self.family {
            Family::Cosine => k % 2,
            Family::OddCosine => 1,
        }
    }

    /// `(Σ_k w_k base_k, [Σ_k w_k col_j,k]_j)` for a row of weights `w` over the full
    /// coefficients.
    pub fn row(&self, w: &[f64]) -> (f64, Vec<f64>) {
        let b: f64 = w.iter().zip(&self.base).map(|(a, b)| a * b).sum();
        let a = self
            .free_k
            .iter()
            .map(|&k| w[k] - w[self.partner(k)])
            .collect();
        (b, a)
    }

    /// Full cosine coefficients for free variables `v`.
    pub fn full(&self, v: &[f64]) -> Vec<f64> {
        let mut c = self.base.clone();
        // Accumulate the partners' corrections separately so that the sums are formed once.
        for (&k, &x) in self.free_k.iter().zip(v) {
            c[k] = x;
        }
        for (&k, &x) in self.free_k.iter().zip(v).rev() {
            let p = self.partner(k);
            c[p] -= x;
        }
        c
    }

    /// Sets the free even coefficients of a cosine law to exactly zero when every one of them is
    /// below [`SYMMETRY_ZERO_REL`] of the largest free coefficient; returns whether it did.
    ///
    /// The reflection L(t) ↦ L0 − L(t_k − t) (c_k ↦ (−1)^(k+1) c_k for k ≥ 1) maps a law meeting
    /// the boundary conditions (4) to another, with the same reel speed and acceleration
    /// magnitudes and the mirrored tension 2T̄ − T(t_k − t), whose range has the same width; so
    /// problems with that symmetry have a symmetric optimal set, centred on c_2 = c_4 = … = 0.
    /// The caller certifies the snapped law, so nothing unchecked is reported. The odd-cosine
    /// family has no free even coefficient.
    pub fn snap_symmetric(&self, v: &mut [f64]) -> bool {
        if self.family != Family::Cosine {
            return false;
        }
        let largest = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let even = |k: usize| k % 2 == 0;
        let tiny = self
            .free_k
            .iter()
            .zip(v.iter())
            .all(|(&k, x)| !even(k) || x.abs() <= SYMMETRY_ZERO_REL * largest);
        let any = self.free_k.iter().any(|&k| even(k));
        if !(tiny && any && largest > 0.0) {
            return false;
        }
        for (&k, x) in self.free_k.iter().zip(v.iter_mut()) {
            if even(k) {
                *x = 0.0;
            }
        }
        true
    }

    /// The law as a [`LawSpec`] in its family's own coefficients.
    pub fn spec(&self, v: &[f64]) -> LawSpec {
        let c = self.full(v);
        match self.family {
            Family::Cosine => LawSpec::Cosine { coefficients: c },
            Family::OddCosine => LawSpec::OddCosine {
                coefficients: c.iter().skip(1).step_by(2).copied().collect(),
            },
        }
    }
}

/// Physical scales and the polynomials of one law for one system.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scales {
    /// Reduced mass M.
    pub m: f64,
    /// Tug mass m1.
    pub m1: f64,
    /// ω = π/t_k.
    pub omega: f64,
    /// L0/2·ω (m/s per unit of Σ k c_k sin kθ): L̇ = −rate·Σ k c_k sin kωt.
    pub rate: f64,
    /// L0/2·ω² (m/s² per unit): L̈ = −accel·Σ k² c_k cos kωt.
    pub accel: f64,
    /// M·L0/2·ω² (N per unit): T = M F/m1 + tension·Σ k² c_k cos kωt (eq. (10)).
    pub tension: f64,
}

impl Scales {
    pub fn new(p: &SystemParams) -> Self {
        let omega = p.omega();
        let h = p.initial_length_m / 2.0;
        let m = p.reduced_mass();
        Self {
            m,
            m1: p.tug_mass_kg,
            omega,
            rate: h * omega,
            accel: h * omega * omega,
            tension: m * h * omega * omega,
        }
    }

    /// Chebyshev coefficients (x = cos ωt) of T(t) = M (F/m1 − L̈), eq. (10).
    pub fn tension_series(&self, c: &[f64], thrust: f64) -> Vec<f64> {
        let mut t: Vec<f64> = c
            .iter()
            .enumerate()
            .map(|(k, ck)| self.tension * (k * k) as f64 * ck)
            .collect();
        t[0] += self.m * thrust / self.m1;
        t
    }

    /// Chebyshev coefficients of L̈(t).
    pub fn accel_series(&self, c: &[f64]) -> Vec<f64> {
        c.iter()
            .enumerate()
            .map(|(k, ck)| -self.accel * (k * k) as f64 * ck)
            .collect()
    }

    /// U-series of the reel-in polynomial Q(x) = Σ_k k c_k U_{k−1}(x), with
    /// L̇ = −(L0ω/2)·sin ωt·Q(cos ωt): reel-in (L̇ ≤ 0) ⇔ Q ≥ 0 on [−1, 1].
    pub fn reel_u_series(c: &[f64]) -> Vec<f64> {
        c.iter()
            .enumerate()
            .skip(1)
            .map(|(k, ck)| k as f64 * ck)
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use tether_sim::SeriesLaw;

    #[test]
    fn eliminated_coefficients_meet_boundary_conditions() {
        for (family, terms) in [
            (Family::Cosine, 7),
            (Family::OddCosine, 4),
            (Family::Cosine, 2),
        ] {
            let b = Basis::new(family, terms);
            let v: Vec<f64> = (0..b.len()).map(|j| 0.1 * (j as f64 + 1.0).sin()).collect();
            // SeriesLaw::new checks the boundary conditions to 1e-9·L0.
            let law = SeriesLaw::new(&b.spec(&v), 20.0, 50.0).unwrap();
            assert_relative_eq!(law.eval(0.0).l, 20.0, epsilon = 1e-12);
            // Row weights reproduce the affine map: w·c = b + a·v.
            let w: Vec<f64> = (0..b.full_len()).map(|k| (k as f64 * 0.7).cos()).collect();
            let (b0, a) = b.row(&w);
            let lhs: f64 = w.iter().zip(b.full(&v)).map(|(x, y)| x * y).sum();
            let rhs = b0 + a.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>();
            assert_relative_eq!(lhs, rhs, epsilon = 1e-14);
        }
    }

    #[test]
    fn series_match_sim() {
        let p = SystemParams::table1();
        let b = Basis::new(Family::Cosine, 6);
        let v = [0.05, -0.02, 0.01, 0.003];
        let law = SeriesLaw::new(&b.spec(&v), 20.0, 50.0).unwrap();
        let s = Scales::new(&p);
        let c = b.full(&v);
        let rigid = tether_sim::Rigid::new(&p, &law).unwrap();
        let ts = s.tension_series(&c, p.thrust_n);
        for (a, b) in ts.iter().zip(rigid.tension_series()) {
            assert_relative_eq!(*a, *b, max_relative = 1e-13);
        }
        let q = Scales::reel_u_series(&c);
        for (a, b) in q.iter().zip(law.rate_over_sin_series()) {
            assert_relative_eq!(-s.rate * a, *b, max_relative = 1e-13);
        }
    }
}
