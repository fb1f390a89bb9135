//! One CMA-ES run in unit-cube coordinates (Hansen, "The CMA Evolution Strategy: A Tutorial",
//! 2016, the default parameters of its Table 1): sample a generation, then update the mean,
//! the evolution paths, the covariance and the step size from the ranked candidates.

use crate::distribution::{normal_quantile, SampleStream};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The strategy's constants for dimension n and population λ.
#[derive(Debug, Clone)]
pub(super) struct Params {
    pub n: usize,
    pub lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Params {
    pub fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// The state of a run: mean, step size, covariance (with its eigen-decomposition), paths.
#[derive(Debug, Clone)]
pub(super) struct State {
    pub p: Params,
    pub mean: DVector<f64>,
    pub sigma: f64,
    cov: DMatrix<f64>,
    basis: DMatrix<f64>,
    scales: DVector<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: u32,
    stream: SampleStream,
}

impl State {
    pub fn new(p: Params, mean: Vec<f64>, sigma: f64, stream: SampleStream) -> Self {
        let n = p.n;
        Self {
            p,
            mean: DVector::from_vec(mean),
            sigma,
            cov: DMatrix::identity(n, n),
            basis: DMatrix::identity(n, n),
            scales: DVector::from_element(n, 1.0),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            stream,
        }
    }

    /// λ candidates m + σ B D z, z standard normal (inverse CDF of the run's stream).
    pub fn sample(&mut self) -> Vec<Vec<f64>> {
        (0..self.p.lambda)
            .map(|_| {
                let z = DVector::from_fn(self.p.n, |_, _| normal_quantile(self.stream.uniform()));
                let y = &self.basis * z.component_mul(&self.scales);
                (&self.mean + self.sigma * y).iter().copied().collect()
            })
            .collect()
    }

    /// The largest standard deviation of the sampling distribution along a coordinate.
    pub fn spread(&self) -> f64 {
        self.sigma
            * self
                .cov
                .diagonal()
                .iter()
                .fold(0.0_f64, |a, &c| a.max(c.sqrt()))
    }

    /// Updates from the generation's points (repaired onto the unit cube), best first.
    pub fn update(&mut self, ranked: &[Vec<f64>]) {
        let p = &self.p;
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = ranked
            .iter()
            .take(p.weights.len())
            .map(|x| (DVector::from_column_slice(x) - &old) / self.sigma)
            .collect();
        let y_w = ys
            .iter()
            .zip(&p.weights)
            .fold(DVector::zeros(p.n), |acc, (y, w)| acc + y * *w);
        self.mean = &old + self.sigma * &y_w;
        self.generation += 1;
        self.update_paths(&y_w);
        self.update_covariance(&ys);
        self.update_sigma();
        self.decompose();
    }

    fn update_paths(&mut self, y_w: &DVector<f64>) {
        let p = &self.p;
        let inv_sqrt = &self.basis
            * DMatrix::from_diagonal(&self.scales.map(|d| 1.0 / d))
            * self.basis.transpose();
        self.p_sigma = (1.0 - p.c_sigma) * &self.p_sigma
            + (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt() * inv_sqrt * y_w;
        let h = self.h_sigma();
        self.p_c = (1.0 - p.c_c) * &self.p_c + h * (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt() * y_w;
    }

    /// Heaviside h_σ: stalls the rank-one update while ‖p_σ‖ is large.
    fn h_sigma(&self) -> f64 {
        let p = &self.p;
        let norm = self.p_sigma.norm();
        let k = 1.0 - (1.0 - p.c_sigma).powi(2 * self.generation as i32);
        if norm / k.sqrt() < (1.4 + 2.0 / (p.n as f64 + 1.0)) * p.chi_n {
            1.0
        } else {
            0.0
        }
    }

    fn update_covariance(&mut self, ys: &[DVector<f64>]) {
        let p = &self.p;
        let h = self.h_sigma();
        let rank_one =
            &self.p_c * self.p_c.transpose() + (1.0 - h) * p.c_c * (2.0 - p.c_c) * &self.cov;
        let rank_mu = ys
            .iter()
            .zip(&p.weights)
            .fold(DMatrix::zeros(p.n, p.n), |acc, (y, w)| {
                acc + *w * y * y.transpose()
            });
        self.cov = (1.0 - p.c_1 - p.c_mu) * &self.cov + p.c_1 * rank_one + p.c_mu * rank_mu;
        // Symmetric by construction; rounding is removed so the decomposition stays real.
        self.cov = 0.5 * (&self.cov + self.cov.transpose());
    }

    fn update_sigma(&mut self) {
        let p = &self.p;
        let r = (p.c_sigma / p.d_sigma) * (self.p_sigma.norm() / p.chi_n - 1.0);
        // A step grows at most e-fold a generation (a guard, as in Hansen's pycma).
        self.sigma *= r.min(1.0).exp();
    }

    fn decompose(&mut self) {
        let e = SymmetricEigen::new(self.cov.clone());
        self.basis = e.eigenvectors;
        // Eigenvalues are floored at a tiny multiple of the largest so D⁻¹ stays finite.
        let top = e
            .eigenvalues
            .iter()
            .fold(f64::MIN_POSITIVE, |a, &v| a.max(v));
        self.scales = e.eigenvalues.map(|v| v.max(top * 1e-20).sqrt());
    }
}
