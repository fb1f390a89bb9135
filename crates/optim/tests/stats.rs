//! Known answers for the exact statistics of a dispersion and a scenario design, each against
//! an independent computation: Clopper–Pearson intervals against the binomial tails summed term
//! by term, the incomplete Beta function against closed forms, the scenario approach's sample
//! sizes, nearest-rank quantiles and the inverse CDFs of the distributions a dispersion draws.
#![allow(clippy::unwrap_used)]

use approx::assert_relative_eq;
use tether_optim::distribution::{normal_cdf, normal_quantile, Distribution, Normal, SampleStream};
use tether_optim::stats::{
    beta_quantile, campi_garatti_bound, clopper_pearson, clopper_pearson_upper, nearest_rank,
    regularized_beta, scenario_min_samples, scenario_sample_size,
};

/// P(X <= k) for X ~ Binomial(n, p), summed term by term with the ratio of successive terms
/// (independent of the Beta-function code under test).
fn binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
    let mut term = (1.0 - p).powf(n as f64); // P(X = 0)
    let mut sum = term;
    for i in 1..=k {
        term *= (n - i + 1) as f64 / i as f64 * p / (1.0 - p);
        sum += term;
    }
    sum
}

#[test]
fn clopper_pearson_known_values() {
    // k = 0, n = 1000, 95 %: upper 0.003682 (closed form 1 − 0.025^(1/n)).
    let ci = clopper_pearson(0, 1000, 0.95).unwrap();
    assert_eq!(ci.lower, 0.0);
    assert_relative_eq!(ci.upper, 0.003682, epsilon = 5e-7);
    assert_relative_eq!(ci.upper, 1.0 - 0.025f64.powf(1e-3), max_relative = 1e-14);
    // One-sided at 95 %: 1 − 0.05^(1/n) = 0.002991.
    let up = clopper_pearson_upper(0, 1000, 0.95).unwrap();
    assert_relative_eq!(up, 0.002991, epsilon = 5e-7);
    // k = n mirrors k = 0.
    let full = clopper_pearson(1000, 1000, 0.95).unwrap();
    assert_relative_eq!(full.lower, 1.0 - ci.upper, max_relative = 1e-12);
    assert_eq!(full.upper, 1.0);
}

#[test]
fn clopper_pearson_mid_value_solves_the_binomial_tails() {
    // k = 5 of n = 100: the upper end p_U has P(X <= 5 | p_U) = 2.5 %, the lower end p_L has
    // P(X >= 5 | p_L) = 2.5 %, with the binomial summed directly.
    let (k, n) = (5, 100);
    let ci = clopper_pearson(k, n, 0.95).unwrap();
    assert_relative_eq!(binomial_cdf(k, n, ci.upper), 0.025, max_relative = 1e-9);
    assert_relative_eq!(
        1.0 - binomial_cdf(k - 1, n, ci.lower),
        0.025,
        max_relative = 1e-9
    );
    // The published values (e.g. R's binom.test(5, 100)): [0.01643, 0.11284].
    assert_relative_eq!(ci.lower, 0.01643, epsilon = 1e-5);
    assert_relative_eq!(ci.upper, 0.11284, epsilon = 1e-5);
    // Symmetry: the interval of n − k failures is the mirror image.
    let mirror = clopper_pearson(n - k, n, 0.95).unwrap();
    assert_relative_eq!(mirror.lower, 1.0 - ci.upper, max_relative = 1e-11);
    assert_relative_eq!(mirror.upper, 1.0 - ci.lower, max_relative = 1e-11);
    // At the sample limit the interval still solves its tails (ln Γ of 10⁷ limits the
    // accuracy to about 1e-9 relative).
    let big = clopper_pearson(5, 10_000_000, 0.95).unwrap();
    assert_relative_eq!(
        binomial_cdf(5, 10_000_000, big.upper),
        0.025,
        max_relative = 1e-6
    );
    assert_relative_eq!(
        1.0 - binomial_cdf(4, 10_000_000, big.lower),
        0.025,
        max_relative = 1e-6
    );
    // A one-sided 99 % bound at larger n, again against the direct sum.
    let u = clopper_pearson_upper(37, 2000, 0.99).unwrap();
    assert_relative_eq!(binomial_cdf(37, 2000, u), 0.01, max_relative = 1e-8);
}

#[test]
fn incomplete_beta_matches_closed_forms() {
    // I_x(1, b) = 1 − (1 − x)^b and I_x(a, 1) = x^a.
    for &x in &[1e-6, 0.01, 0.3, 0.5, 0.77, 0.999] {
        assert_relative_eq!(
            regularized_beta(x, 1.0, 7.5),
            1.0 - (1.0 - x).powf(7.5),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            regularized_beta(x, 3.25, 1.0),
            x.powf(3.25),
            max_relative = 1e-12
        );
    }
    // The quantile inverts it.
    let x = beta_quantile(0.3, 12.0, 40.0);
    assert_relative_eq!(regularized_beta(x, 12.0, 40.0), 0.3, max_relative = 1e-11);
    assert!(clopper_pearson(6, 5, 0.95).is_err());
    assert!(clopper_pearson(1, 5, 1.5).is_err());
}

#[test]
fn scenario_sample_sizes() {
    // d = 1: the bound is (1 − ε)^N, and the least N with bound <= β is ⌈ln β / ln(1 − ε)⌉.
    assert_eq!(scenario_min_samples(0.01, 1e-6, 1).unwrap(), 1375);
    assert_relative_eq!(
        campi_garatti_bound(1375, 0.01, 1).unwrap(),
        0.99f64.powi(1375),
        max_relative = 1e-12
    );
    assert!(campi_garatti_bound(1374, 0.01, 1).unwrap() > 1e-6);
    // d = 3: the bound is the binomial CDF at 2, summed independently.
    let n = scenario_min_samples(0.05, 1e-3, 3).unwrap();
    assert_relative_eq!(
        campi_garatti_bound(n, 0.05, 3).unwrap(),
        binomial_cdf(2, n, 0.05),
        max_relative = 1e-10
    );
    assert!(binomial_cdf(2, n, 0.05) <= 1e-3 && binomial_cdf(2, n - 1, 0.05) > 1e-3);
    // The sufficient size (2/ε)(ln(1/β) + d) is enough, and not below the least one.
    let suff = scenario_sample_size(0.05, 1e-3, 3).unwrap();
    assert_eq!(suff, ((2.0 / 0.05) * (1e3f64.ln() + 3.0)).ceil() as u64);
    assert!(suff >= n);
}

#[test]
fn nearest_rank_quantiles() {
    let v: Vec<f64> = (1..=10).map(f64::from).collect();
    assert_eq!(nearest_rank(&v, 0.5), Some(5.0));
    assert_eq!(nearest_rank(&v, 0.9), Some(9.0));
    assert_eq!(nearest_rank(&v, 0.91), Some(10.0));
    assert_eq!(nearest_rank(&v, 1.0), Some(10.0));
    assert_eq!(nearest_rank(&v, 0.0), Some(1.0));
    assert_eq!(nearest_rank(&[], 0.5), None);
}

#[test]
fn inverse_cdfs() {
    assert_relative_eq!(
        normal_quantile(0.975),
        1.959_963_984_540_054,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        normal_quantile(1e-10),
        -6.361_340_902_404_056,
        max_relative = 1e-12
    );
    for &p in &[1e-12, 0.01, 0.3, 0.5, 0.8, 0.999_999] {
        assert_relative_eq!(normal_cdf(normal_quantile(p)), p, max_relative = 1e-13);
    }
    // A truncated normal maps u through its own CDF: (Φ(z) − Φ(α)) / (Φ(β) − Φ(α)) = u, also
    // for a window far in the upper tail.
    for (mean, std, lo, hi) in [(100.0, 2.0, 97.0, 101.0), (0.0, 1.0, 4.0, 9.0)] {
        let d = Distribution::Normal(Normal {
            mean,
            std,
            min: Some(lo),
            max: Some(hi),
        });
        let (a, b) = ((lo - mean) / std, (hi - mean) / std);
        for &u in &[1e-9, 0.1, 0.5, 0.9, 1.0 - 1e-9] {
            let x = d.quantile(u);
            assert!((lo..=hi).contains(&x));
            // In the upper tail the survival function keeps the digits.
            let (sa, sb, sz) = (
                normal_cdf(-a),
                normal_cdf(-b),
                normal_cdf(-(x - mean) / std),
            );
            assert_relative_eq!(
                (sa - sz) / (sa - sb),
                u,
                max_relative = 1e-8,
                epsilon = 1e-12
            );
        }
    }
    let ln = Distribution::Lognormal(tether_optim::distribution::Lognormal {
        median: 6000.0,
        sigma: 0.2,
    });
    assert_relative_eq!(ln.quantile(0.5), 6000.0, max_relative = 1e-14);
    assert_relative_eq!(
        ln.quantile(0.975),
        6000.0 * (0.2 * 1.959_963_984_540_054f64).exp(),
        max_relative = 1e-13
    );
    let v = Distribution::Values(vec![1.0, 2.0, 3.0]);
    assert_eq!(
        [0.1, 0.34, 0.5, 0.99].map(|u| v.quantile(u)),
        [1.0, 2.0, 2.0, 3.0]
    );
    // The uniform numbers of a stream lie in (0, 1) and differ between streams.
    let mut a = SampleStream::new(1, 0);
    let mut b = SampleStream::new(1, 1);
    let (ua, ub) = (a.uniform(), b.uniform());
    assert!(ua > 0.0 && ua < 1.0 && ub > 0.0 && ub < 1.0);
    assert_ne!(ua.to_bits(), ub.to_bits());
}
