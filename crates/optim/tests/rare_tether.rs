//! Rare-event estimators on the tether: x1(0) normal (truncated far out), so the exact
//! probability of a failure whose edge in x1(0) is located is the normal's tail beyond it —
//! for collision, the bisected collision edge of law (8); for peak tension, a limit set at the
//! peak of x1(0) = mean + 3.5 σ. Every estimator holds it within its reported error, and the
//! most probable failure point is the edge itself.
#![allow(clippy::unwrap_used)]

mod support;

use tether_optim::dispersion::{
    merge_importance, run_dispersion, run_importance_shard, run_rare_event, summarize,
    DispersionSettings, ImportanceShard, IntervalKind, Method, Mode, Outcome, Shard,
};
use tether_optim::distribution::{normal_cdf, Distribution, Normal};
use tether_optim::rare::{ImportanceSettings, SubsetSettings};
use tether_optim::Silent;
use tether_sim::{simulate, InitialState, LawSpec, LengthLaw, Param, SystemParams, TensionForm};

const MEAN: f64 = 22.0;
const STD: f64 = 0.5;

use support::collision_edge;

fn settings(method: Method) -> DispersionSettings {
    let mut s = DispersionSettings {
        method,
        seed: 3,
        rare_modes: Some(vec![Mode::Collision]),
        ..DispersionSettings::default()
    };
    s.requirements.max_docking_speed_mps = None;
    s.parameters.push(
        Param::TugPosition,
        Distribution::Normal(Normal {
            mean: MEAN,
            std: STD,
            min: Some(MEAN - 7.0 * STD),
            max: Some(MEAN + 8.0 * STD),
        }),
    );
    s
}

/// The peak tension of law (8) at Table 1 from x1(0) = `x`, run as a dispersion sample runs.
fn peak_tension(s: &DispersionSettings, x: f64) -> f64 {
    let p = SystemParams::table1().with_tension(TensionForm::Paper);
    let law = LengthLaw::build(&LawSpec::paper_law8(), &p, &InitialState::at_rest(20.0)).unwrap();
    let set = s.sample_settings(p.duration_s);
    simulate(&p, &law, &InitialState::at_rest(x), &set)
        .unwrap()
        .summary
        .peak_tension_n
}

#[test]
fn subset_and_importance_hold_the_tail_beyond_a_located_tension_edge() {
    // The peak-tension margin: with the limit set to the peak at
    // x* = mean + 3.5 σ, and the peak increasing in x1(0) (checked on a grid), the exact
    // P(peak > limit) is the normal's tail beyond x*, Φ(−3.5) = 2.3e-4.
    let beta = 3.5;
    let edge = MEAN + beta * STD;
    let mut s = settings(Method::Subset);
    let limit = peak_tension(&s, edge);
    let grid: Vec<f64> = (0..=20)
        .map(|k| peak_tension(&s, MEAN + 0.2 * k as f64))
        .collect();
    assert!(grid.windows(2).all(|w| w[1] > w[0]), "{grid:?}");
    assert!(collision_edge() > edge + 2.0 * STD);
    let exact = (normal_cdf(-beta) - normal_cdf(-8.0)) / (normal_cdf(8.0) - normal_cdf(-7.0));
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let law = LawSpec::paper_law8();
    s.requirements.max_peak_tension_n = Some(limit);
    s.rare_modes = Some(vec![Mode::PeakTension]);

    s.subset = Some(SubsetSettings {
        samples_per_level: 500,
        ..SubsetSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s, &Silent).unwrap();
    let m = &r.modes[0];
    assert_eq!(
        (m.stats.mode, m.stats.interval, m.errors),
        (Mode::PeakTension, IntervalKind::Subset, 0)
    );
    let cov = m.stats.cov.unwrap_or_else(|| panic!("{:?}", m.subset));
    assert!(
        (m.stats.probability / exact).ln().abs() < 3.0 * cov,
        "subset {} (cov {cov}) vs {exact}",
        m.stats.probability
    );
    // The design point is the edge: β and x1(0) there.
    let mpp = m.most_probable_failure.as_ref().unwrap();
    assert!((mpp.design.beta - beta).abs() < 1e-3, "{:?}", mpp.design);
    assert!((mpp.values[0] - edge).abs() < 1e-3 * STD);

    let mut s2 = s.clone();
    s2.method = Method::Importance;
    s2.subset = None;
    s2.importance = Some(ImportanceSettings {
        stage_samples: 300,
        samples: 1000,
        components: 1,
        ..ImportanceSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s2, &Silent).unwrap();
    let m = &r.modes[0];
    let imp = m.importance.as_ref().unwrap();
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    assert!(
        (m.stats.probability - exact).abs() < 3.0 * imp.std_error,
        "importance {} ± {} vs {exact}",
        m.stats.probability,
        imp.std_error
    );
    // FORM on a one-parameter limit state is exact: Φ(−β) is the tail itself.
    let mpp = m.most_probable_failure.as_ref().unwrap();
    assert!((mpp.design.probability / exact - 1.0).abs() < 1e-2);
}

/// Settings drawing x1(0) from N(`mean`, `std`²) truncated to [mean − 4σ, mean + 8σ], for the
/// collision mode only, and that normal's exact tail beyond `edge`.
fn collision_case(method: Method, mean: f64, std: f64, edge: f64) -> (DispersionSettings, f64) {
    let (lo, hi) = (-4.0, 8.0);
    let mut s = DispersionSettings {
        method,
        seed: 5,
        rare_modes: Some(vec![Mode::Collision]),
        ..DispersionSettings::default()
    };
    s.requirements.max_docking_speed_mps = None;
    s.parameters.push(
        Param::TugPosition,
        Distribution::Normal(Normal {
            mean,
            std,
            min: Some(mean + lo * std),
            max: Some(mean + hi * std),
        }),
    );
    let z = (edge - mean) / std;
    let exact = (normal_cdf(hi) - normal_cdf(z)) / (normal_cdf(hi) - normal_cdf(lo));
    (s, exact)
}

/// One sample of law (8) at Table 1 from x1(0) = `x`, run as a dispersion sample runs: its
/// outcome and its collision margin (the limit state of the mode).
fn collision_margin(x: f64) -> (Outcome, f64) {
    let mut s = DispersionSettings {
        samples: 1,
        ..DispersionSettings::default()
    };
    s.parameters
        .push(Param::TugPosition, Distribution::Values(vec![x]));
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    let r = &run.samples[0];
    (r.outcome, r.margins.unwrap().of(Mode::Collision).unwrap())
}

/// Over `[lo, hi]` (a grid of 25 points and the edge ± 1e-6 m) a sample collides exactly
/// beyond the located edge, and its collision margin falls with x1(0) on the safe side: the
/// edge is the one edge of the support, and the margin is informative short of it.
fn check_one_edge(lo: f64, hi: f64, edge: f64) {
    let mut xs: Vec<f64> = (0..=24)
        .map(|k| lo + (hi - lo) * f64::from(k) / 24.0)
        .collect();
    xs.extend([edge - 1e-6, edge + 1e-6]);
    xs.sort_by(f64::total_cmp);
    let runs: Vec<(f64, Outcome, f64)> = xs
        .iter()
        .map(|&x| {
            let (o, g) = collision_margin(x);
            (x, o, g)
        })
        .collect();
    for (x, o, g) in &runs {
        assert_eq!(*o == Outcome::Collision, *x > edge, "x1(0) = {x}: {o:?}");
        assert_eq!(*g <= 0.0, *x > edge, "x1(0) = {x}: {g}");
    }
    // Short of the edge the margin varies: distinct values on every grid point above 21.5 m
    // (a slack dip forms from there on), falling towards the edge.
    let safe: Vec<f64> = runs
        .iter()
        .filter(|(x, _, _)| *x > 21.5 && *x < edge)
        .map(|r| r.2)
        .collect();
    assert!(safe.len() >= 5, "{safe:?}");
    assert!(safe.windows(2).all(|w| w[1] < w[0]), "{safe:?}");
}

#[test]
fn every_estimator_holds_the_collision_tail_beyond_the_located_edge() {
    // x1(0) ~ N(24.6, 0.4²): the edge (about 25.22 m) is 1.55 σ out, P ≈ 0.06, within reach
    // of every method. The plans count collisions; subset simulation, importance sampling and
    // the design point need the collision margin to vary on the safe side.
    let edge = collision_edge();
    let (mean, std) = (24.6, 0.4);
    check_one_edge(mean - 4.0 * std, mean + 8.0 * std, edge);
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let law = LawSpec::paper_law8();
    for method in [Method::MonteCarlo, Method::Sobol, Method::Lhs] {
        let (mut s, exact) = collision_case(method, mean, std, edge);
        s.samples = 400;
        let run = run_dispersion(&p, &law, &init, &s, Shard::WHOLE, &Silent).unwrap();
        let col = summarize(&run).mode(Mode::Collision);
        assert!(
            col.ci95.contains(exact),
            "{method:?}: {} {:?} vs {exact}",
            col.probability,
            col.ci95
        );
    }
    let (mut s, exact) = collision_case(Method::Subset, mean, std, edge);
    s.subset = Some(SubsetSettings {
        samples_per_level: 300,
        ..SubsetSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s, &Silent).unwrap();
    let m = &r.modes[0];
    let sub = m.subset.as_ref().unwrap();
    assert!(sub.reached_failure, "{sub:?}");
    let cov = m.stats.cov.unwrap();
    assert!(
        (m.stats.probability / exact).ln().abs() < 3.0 * cov,
        "subset {} (cov {cov}) vs {exact}",
        m.stats.probability
    );
    // The design point is the edge: β = (edge − mean)/σ and x1(0) = edge.
    let mpp = m.most_probable_failure.as_ref().unwrap();
    let beta = (edge - mean) / std;
    assert!(
        (mpp.design.beta - beta).abs() < 1e-3,
        "{:?} vs {beta}",
        mpp.design
    );
    assert!(
        (mpp.values[0] - edge).abs() < 1e-3 * std,
        "{:?}",
        mpp.values
    );

    s.method = Method::Importance;
    s.subset = None;
    s.importance = Some(ImportanceSettings {
        stage_samples: 200,
        samples: 500,
        components: 1,
        ..ImportanceSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s, &Silent).unwrap();
    let m = &r.modes[0];
    let imp = m.importance.as_ref().unwrap();
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    assert!(
        (m.stats.probability - exact).abs() < 3.0 * imp.std_error,
        "importance {} ± {} vs {exact}",
        m.stats.probability,
        imp.std_error
    );
}

#[test]
fn subset_and_importance_hold_a_rare_collision_tail_on_the_collision_margin() {
    // x1(0) ~ N(22, 0.9²): the edge is 3.58 σ out, P ≈ 1.7e-4. The collision margin (the
    // clearance before the final approach) falls from about 19 m towards the edge, so the
    // levels and stages form on it where the least separation stays at the docking radius.
    let edge = collision_edge();
    let (mean, std) = (22.0, 0.9);
    check_one_edge(mean - 4.0 * std, mean + 8.0 * std, edge);
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let law = LawSpec::paper_law8();
    let (mut s, exact) = collision_case(Method::Subset, mean, std, edge);
    assert!(exact > 1e-4 && exact < 3e-4, "{exact}");
    s.subset = Some(SubsetSettings {
        samples_per_level: 500,
        ..SubsetSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s, &Silent).unwrap();
    let m = &r.modes[0];
    assert_eq!(
        (m.stats.mode, m.stats.interval, m.errors),
        (Mode::Collision, IntervalKind::Subset, 0)
    );
    let sub = m.subset.as_ref().unwrap();
    assert!(sub.reached_failure && sub.levels.len() >= 4, "{sub:?}");
    let cov = m.stats.cov.unwrap();
    assert!(
        (m.stats.probability / exact).ln().abs() < 3.0 * cov,
        "subset {} (cov {cov}) vs {exact}",
        m.stats.probability
    );
    // FORM on a one-parameter limit state is exact: Φ(−β) is the (untruncated) tail.
    let mpp = m.most_probable_failure.as_ref().unwrap();
    assert!(
        (mpp.values[0] - edge).abs() < 1e-3 * std,
        "{:?}",
        mpp.values
    );
    assert!((mpp.design.probability / exact - 1.0).abs() < 1e-2);

    s.method = Method::Importance;
    s.subset = None;
    s.importance = Some(ImportanceSettings {
        stage_samples: 300,
        samples: 1000,
        components: 1,
        ..ImportanceSettings::default()
    });
    let r = run_rare_event(&p, &law, &init, &s, &Silent).unwrap();
    let m = &r.modes[0];
    let imp = m.importance.as_ref().unwrap();
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    assert!(
        (m.stats.probability - exact).abs() < 3.0 * imp.std_error,
        "importance {} ± {} vs {exact}",
        m.stats.probability,
        imp.std_error
    );
}

#[test]
fn rare_event_methods_refuse_shards_and_plans_of_values() {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let s = settings(Method::Subset);
    let e = run_dispersion(
        &p,
        &LawSpec::paper_law8(),
        &init,
        &s,
        Shard { index: 0, count: 2 },
        &Silent,
    )
    .unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "method");
    assert!(e.to_string().contains("does not shard"), "{e}");
    let mut s = settings(Method::Importance);
    s.subset = Some(SubsetSettings::default());
    assert_eq!(
        s.validate(&p, &LawSpec::paper_law8(), &init)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string(),
        "subset"
    );
    let mut s = settings(Method::Subset);
    s.subset = Some(SubsetSettings {
        p0: 0.7,
        ..SubsetSettings::default()
    });
    assert_eq!(
        s.validate(&p, &LawSpec::paper_law8(), &init)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string(),
        "subset.p0"
    );
    let mut s = settings(Method::Subset);
    s.rare_modes = Some(vec![Mode::DockingSpeed]);
    assert_eq!(
        s.validate(&p, &LawSpec::paper_law8(), &init)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string(),
        "rare_modes[0]"
    );
}

#[test]
fn importance_shards_merge_to_the_whole_run_bit_for_bit_on_any_threads() {
    // The tension edge of the test above: the adaptation reaches the failure set, so the
    // final samples carry weights of every size, and a merge must sum them exactly.
    let beta = 3.5;
    let mut s = settings(Method::Importance);
    s.requirements.max_peak_tension_n = Some(peak_tension(&s, MEAN + beta * STD));
    s.rare_modes = Some(vec![Mode::PeakTension]);
    s.importance = Some(ImportanceSettings {
        stage_samples: 100,
        samples: 301,
        components: 1,
        ..ImportanceSettings::default()
    });
    let (p, init, law) = (
        SystemParams::table1(),
        InitialState::at_rest(20.0),
        LawSpec::paper_law8(),
    );
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let whole = pool(1).install(|| run_rare_event(&p, &law, &init, &s, &Silent).unwrap());
    let text = serde_json::to_string(&whole).unwrap();
    let m = &whole.modes[0];
    assert!(m.stats.count >= 30, "{:?}", m.importance);
    assert_eq!(
        m.stats.runs,
        m.importance.as_ref().unwrap().stages.len() as u64 * 100 + 301
    );
    for threads in [1, 2] {
        let mut shards: Vec<ImportanceShard> = (0..3)
            .map(|k| {
                let sh = pool(threads).install(|| {
                    run_importance_shard(&p, &law, &init, &s, Shard { index: k, count: 3 }, &Silent)
                        .unwrap()
                });
                // Every shard goes through JSON, as a shard file does.
                serde_json::from_str(&serde_json::to_string(&sh).unwrap()).unwrap()
            })
            .collect();
        assert_eq!(
            shards
                .iter()
                .map(|sh| sh.modes[0].margins.len())
                .sum::<usize>(),
            301
        );
        shards.rotate_left(1);
        let merged = merge_importance(&shards).unwrap();
        assert_eq!(
            serde_json::to_string(&merged).unwrap(),
            text,
            "{threads} threads"
        );

        let mut other = shards.clone();
        other[1].modes[0].adaptation.proposal.means[0][0] += 1e-9;
        let e = merge_importance(&other).unwrap_err();
        assert_eq!(
            e.field().unwrap().to_string(),
            "shards[1].modes[0].adaptation",
            "{e}"
        );
        let mut short = shards.clone();
        short[2].modes[0].margins.pop();
        let e = merge_importance(&short).unwrap_err();
        assert_eq!(e.field().unwrap().to_string(), "shards[2].modes[0].margins");
        let e = merge_importance(&shards[..2]).unwrap_err();
        assert_eq!(e.field().unwrap().to_string(), "shards");
    }
    let whole2 = pool(2).install(|| run_rare_event(&p, &law, &init, &s, &Silent).unwrap());
    assert_eq!(serde_json::to_string(&whole2).unwrap(), text);
    // Subset simulation has no shards.
    let e = run_importance_shard(
        &p,
        &law,
        &init,
        &settings(Method::Subset),
        Shard::WHOLE,
        &Silent,
    )
    .unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "method");
    assert!(e.to_string().contains("does not shard"), "{e}");
}
