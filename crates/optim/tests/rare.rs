//! Known answers of the rare-event methods on closed-form limit states in the standard-normal
//! space: a linear limit state with β = 4.75 (P = Φ(−4.75) = 1.017e-6), a two-region series
//! system (1 − (1 − Φ(−β))²), the Ishigami function's Sobol indices, and randomised-QMC
//! intervals of Sobol and Latin-hypercube plans.

use tether_optim::distribution::normal_cdf;
use tether_optim::rare::{
    design_point, importance_sampling, replicate_estimate, sobol_indices, subset_simulation,
    FormSettings, ImportanceSettings, LatinPlan, SensitivitySettings, SobolPlan, SubsetSettings,
};

const BETA: f64 = 4.75;

/// Seeds of the across-seed checks.
const SEEDS: u64 = 20;

fn linear(z: &[f64]) -> f64 {
    BETA - z[0]
}

fn series(z: &[f64]) -> f64 {
    (BETA - z[0]).min(BETA - z[1])
}

fn p_linear() -> f64 {
    normal_cdf(-BETA)
}

fn p_series() -> f64 {
    1.0 - (1.0 - normal_cdf(-BETA)).powi(2)
}

/// (mean, sample standard deviation).
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

#[test]
fn the_closed_forms_are_what_the_tests_claim() {
    assert!((p_linear() / 1.017_0e-6 - 1.0).abs() < 1e-3);
    assert!((p_series() / (2.0 * p_linear()) - 1.0).abs() < 1e-5);
}

/// Subset simulation over several seeds: each estimate within 3 reported coefficients of
/// variation of the exact P on a log scale (its levels' product is close to log-normal), the
/// mean of the estimates within 3 standard errors of the mean, and the spread of the
/// estimates between Au & Beck's CoV (which neglects the levels' correlation, and is low by
/// about a third here) and the fully correlated bound.
fn check_subset(g: fn(&[f64]) -> f64, p: f64, dims: usize) {
    let mut ratios = Vec::new();
    let mut covs = Vec::new();
    for seed in 0..SEEDS {
        let r = subset_simulation(dims, &g, &SubsetSettings::default(), seed).expect("valid");
        let (cov, bound) = (r.cov.expect("failures"), r.cov_bound.expect("failures"));
        assert!(r.reached_failure && r.runs < 15_000, "{r:?}");
        let z = (r.probability / p).ln() / cov;
        assert!(
            z.abs() < 3.0 * bound / cov,
            "seed {seed}: {} vs {p}",
            r.probability
        );
        ratios.push(r.probability / p);
        covs.push(cov);
        // Levels ≈ log₁₀(1/P) + 1 for p₀ = 0.1.
        assert!(
            (6..=8).contains(&r.levels.len()),
            "{} levels",
            r.levels.len()
        );
    }
    let (mean, sd) = mean_sd(&ratios);
    let (cov, _) = mean_sd(&covs);
    assert!(
        (mean - 1.0).abs() < 3.0 * sd / (SEEDS as f64).sqrt(),
        "mean ratio {mean}"
    );
    assert!(
        sd > 0.8 * cov && sd < 1.6 * cov,
        "spread {sd} vs reported {cov}"
    );
}

#[test]
fn subset_simulation_finds_the_linear_tail() {
    check_subset(linear, p_linear(), 2);
}

#[test]
fn subset_simulation_finds_both_regions_of_a_series_system() {
    check_subset(series, p_series(), 2);
}

/// Importance sampling over several seeds: each estimate within 3 reported standard errors,
/// no warning, and the reported standard error within 30 % of the spread across seeds.
fn check_importance(g: fn(&[f64]) -> f64, p: f64, dims: usize) {
    let mut ratios = Vec::new();
    let mut covs = Vec::new();
    for seed in 0..SEEDS {
        let r = importance_sampling(dims, &g, &ImportanceSettings::default(), seed).expect("valid");
        assert!(r.warnings.is_empty(), "seed {seed}: {:?}", r.warnings);
        assert!(
            (r.probability - p).abs() < 3.0 * r.std_error,
            "seed {seed}: {} ± {} vs {p}",
            r.probability,
            r.std_error
        );
        assert!(r.runs <= 20_000);
        ratios.push(r.probability / p);
        covs.push(r.cov.expect("failures"));
    }
    let (_, sd) = mean_sd(&ratios);
    let (cov, _) = mean_sd(&covs);
    assert!(
        sd > 0.7 * cov && sd < 1.3 * cov,
        "spread {sd} vs reported {cov}"
    );
}

#[test]
fn importance_sampling_finds_the_linear_tail() {
    check_importance(linear, p_linear(), 2);
}

#[test]
fn importance_sampling_with_two_components_finds_both_regions() {
    check_importance(series, p_series(), 2);
    // Both regions hold a component of the proposal near its design point.
    let r = importance_sampling(2, &series, &ImportanceSettings::default(), 3).expect("valid");
    for axis in 0..2 {
        assert!(r.proposal.means.iter().any(|m| m[axis] > BETA - 0.5));
    }
}

#[test]
fn one_component_misses_the_second_region_and_its_weights_do_not_show_it() {
    // The failure mode docs/dispersion.md warns of: a single Gaussian settles in one region
    // and estimates about half the probability, with healthy-looking weights.
    let s = ImportanceSettings {
        components: 1,
        ..ImportanceSettings::default()
    };
    let r = importance_sampling(2, &series, &s, 1).expect("valid");
    let ratio = r.probability / p_series();
    assert!((ratio - 0.5).abs() < 0.1, "{ratio}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn the_nearest_failures_lead_form_to_the_design_point() {
    let r = subset_simulation(3, &linear, &SubsetSettings::default(), 2).expect("valid");
    let start = r.nearest_failure.expect("failures");
    let d = design_point(3, &linear, Some(&start), &FormSettings::default()).expect("valid");
    assert!(d.converged && (d.beta - BETA).abs() < 1e-6);
    assert!((d.probability / p_linear() - 1.0).abs() < 1e-6);
}

#[test]
fn ishigami_indices_lie_in_their_bootstrap_intervals() {
    use std::f64::consts::PI;
    let f = |u: &[f64]| {
        let x: Vec<f64> = u.iter().map(|v| PI * (2.0 * v - 1.0)).collect();
        vec![x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()]
    };
    // Closed forms (a = 7, b = 0.1): V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½.
    let (a, b) = (7.0, 0.1);
    let pi4 = PI.powi(4);
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    let first = [v1 / v, v2 / v, 0.0];
    let total = [(v1 + v13) / v, v2 / v, v13 / v];
    for (k, w) in [0.3139, 0.4424, 0.0].iter().enumerate() {
        assert!((first[k] - w).abs() < 1e-4);
    }
    for (k, w) in [0.5576, 0.4424, 0.2437].iter().enumerate() {
        assert!((total[k] - w).abs() < 1e-4);
    }
    // The 95 % intervals hold the exact indices about 95 % of the time: over 20 seeds and 6
    // indices, at least 88 % (114 of 120 expected, standard deviation 2.4, the bound 3.5
    // below), and every estimate is within 0.1 of its exact value.
    let s = SensitivitySettings {
        samples: 4000,
        bootstrap: 200,
        ..SensitivitySettings::default()
    };
    let mut held = 0;
    let seeds = 20;
    for seed in 0..seeds {
        let r = &sobol_indices(3, 1, &f, &s, seed).expect("valid")[0];
        assert!(
            (r.variance / v - 1.0).abs() < 0.1,
            "V {} vs {v}",
            r.variance
        );
        for k in 0..3 {
            for (est, exact) in [(r.first[k], first[k]), (r.total[k], total[k])] {
                assert!(
                    (est.value - exact).abs() < 0.1,
                    "seed {seed}: {est:?} vs {exact}"
                );
                assert!(est.interval.lower <= est.value && est.value <= est.interval.upper);
                held += usize::from(est.interval.contains(exact));
            }
        }
    }
    assert!(
        held as f64 >= 0.88 * (6 * seeds) as f64,
        "{held} of {}",
        6 * seeds
    );
}

#[test]
fn randomised_plans_give_intervals_that_hold_the_answer() {
    // P(z1 + z2 + z3 > 3√3) = Φ(−3) = 1.35e-3 by 16 scrambles of 4096 Sobol points, and the
    // mean of a smooth function by 16 Latin hypercubes of 1000 points.
    let p = normal_cdf(-3.0);
    let zq = tether_optim::distribution::normal_quantile;
    let sobol: Vec<f64> = (0..16)
        .map(|r| {
            let plan = SobolPlan::scrambled(3, 5, r);
            let n = 1u64 << 12;
            (0..n)
                .filter(|&i| plan.point(i).iter().map(|u| zq(*u)).sum::<f64>() > 3.0 * 3f64.sqrt())
                .count() as f64
                / n as f64
        })
        .collect();
    let e = replicate_estimate(&sobol, 0.99).expect("16 replicates");
    assert!(e.interval.contains(p), "{e:?} vs {p}");
    let latin: Vec<f64> = (0..16)
        .map(|r| {
            let plan = LatinPlan::new(1000, 2, 8, r);
            (0..1000)
                .map(|i| {
                    let u = plan.point(i);
                    u[0] * u[0] + u[1]
                })
                .sum::<f64>()
                / 1000.0
        })
        .collect();
    let e = replicate_estimate(&latin, 0.99).expect("16 replicates");
    // ∫∫ (x² + y) = 1/3 + 1/2; a Latin hypercube removes the additive part's variance, so
    // its standard error is far below plain Monte Carlo's √(Var/n) = √(4/45 + 1/12)/√1000.
    assert!(e.interval.contains(5.0 / 6.0), "{e:?}");
    let spread = e.std_error * 16f64.sqrt();
    assert!(
        spread < 0.1 * ((4.0 / 45.0 + 1.0 / 12.0) / 1000.0f64).sqrt(),
        "{spread}"
    );
}

#[test]
fn every_method_is_the_same_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let s = subset_simulation(2, &series, &SubsetSettings::default(), 9).expect("valid");
            let i =
                importance_sampling(2, &series, &ImportanceSettings::default(), 9).expect("valid");
            let f = |u: &[f64]| vec![u[0] * u[1], u[0]];
            let small = SensitivitySettings {
                samples: 200,
                bootstrap: 50,
                ..SensitivitySettings::default()
            };
            let v = sobol_indices(2, 2, &f, &small, 9).expect("valid");
            (s, i, v)
        })
    };
    assert_eq!(run(1), run(2));
}
