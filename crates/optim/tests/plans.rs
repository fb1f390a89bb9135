//! The sampling plans of a dispersion on the tether: one parameter, x1(0) uniform on
//! [23, 27] m, whose collision edge is found by bisection on `simulate`, so the exact
//! P(collision) is the uniform's tail beyond the edge. Plain Monte Carlo, scrambled Sobol and
//! Latin-hypercube plans each hold it in their interval; the plans' intervals are narrower;
//! plans shard and merge bit-exactly; their settings are checked with field paths.
#![allow(clippy::unwrap_used)]

mod support;

use tether_optim::dispersion::{
    merge_shards, run_dispersion, summarize, uniforms, DispersionSettings, IntervalKind, Method,
    Mode, Shard,
};
use tether_optim::distribution::Distribution;
use tether_optim::Silent;
use tether_sim::{InitialState, LawSpec, Param, SystemParams};

const RANGE: (f64, f64) = (23.0, 27.0);

use support::collision_edge;

fn settings(method: Method, samples: u64, seed: u64) -> DispersionSettings {
    let mut s = DispersionSettings {
        samples,
        seed,
        method,
        ..DispersionSettings::default()
    };
    s.requirements.max_docking_speed_mps = None;
    s.parameters.push(
        Param::TugPosition,
        Distribution::Uniform([RANGE.0, RANGE.1]),
    );
    s
}

#[test]
fn every_plan_holds_the_tail_beyond_the_bisected_edge() {
    let edge = collision_edge();
    let exact = (RANGE.1 - edge) / (RANGE.1 - RANGE.0);
    assert!(exact > 0.1 && exact < 0.9, "edge {edge}");
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let mut misses = 0;
    for seed in 1..=2 {
        let mut covs = Vec::new();
        for method in [Method::MonteCarlo, Method::Sobol, Method::Lhs] {
            let s = settings(method, 200, seed);
            let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent)
                .unwrap();
            let sum = summarize(&run);
            let col = sum.mode(Mode::Collision);
            assert_eq!(col.runs, 200);
            assert_eq!(col.count, sum.mode(Mode::Any).count);
            let kind = if method == Method::MonteCarlo {
                IntervalKind::ClopperPearson
            } else {
                IntervalKind::Replicates
            };
            assert_eq!(col.interval, kind, "{method:?}");
            assert!(col.ci95.lower <= col.probability && col.probability <= col.ci95.upper);
            misses += usize::from(!col.ci95.contains(exact));
            covs.push(col.cov.unwrap());
        }
        // One stratified parameter: each replicate of 20 points puts one in each 1/20 of the
        // range, so its rate errs by under 1/20 and the plans' CoV is far below the
        // binomial √((1 − p)/(p n)).
        assert!(
            covs[1] < 0.5 * covs[0] && covs[2] < 0.5 * covs[0],
            "{covs:?}"
        );
    }
    // Six 95 % intervals: two or more misses have probability 3.3 %.
    assert!(misses <= 1, "{misses} of 6 intervals missed {exact}");
}

#[test]
fn plans_shard_and_merge_bit_exactly() {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    for method in [Method::Sobol, Method::Lhs] {
        let mut s = settings(method, 30, 4);
        s.replicates = Some(3);
        let law = LawSpec::paper_law8();
        let whole = run_dispersion(&p, &law, &init, &s, Shard::WHOLE, &Silent).unwrap();
        let shards: Vec<_> = (0..4)
            .map(|k| {
                run_dispersion(&p, &law, &init, &s, Shard { index: k, count: 4 }, &Silent).unwrap()
            })
            .collect();
        assert_eq!(merge_shards(&shards).unwrap(), whole);
        assert_eq!(
            summarize(&merge_shards(&shards).unwrap()),
            summarize(&whole)
        );
    }
}

#[test]
fn a_latin_plan_fills_every_stratum_of_each_replicate() {
    let mut s = settings(Method::Lhs, 40, 2);
    s.replicates = Some(4);
    for r in 0..4u64 {
        let mut strata: Vec<usize> = (0..10)
            .map(|j| (uniforms(&s, j * 4 + r)[0] * 10.0) as usize)
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..10).collect::<Vec<_>>());
    }
}

#[test]
fn plan_settings_are_checked_with_their_paths() {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let mut s = settings(Method::MonteCarlo, 100, 1);
    s.replicates = Some(10);
    let e = s
        .validate(&p, &tether_sim::LawSpec::paper_law8(), &init)
        .unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "replicates");
    s.method = Method::Sobol;
    s.samples = 105;
    let e = s
        .validate(&p, &tether_sim::LawSpec::paper_law8(), &init)
        .unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "samples");
    s.samples = 100;
    s.replicates = Some(1);
    let e = s
        .validate(&p, &tether_sim::LawSpec::paper_law8(), &init)
        .unwrap_err();
    assert_eq!(e.field().unwrap().to_string(), "replicates");
    // JSON: an unknown method is refused when parsing.
    let bad: Result<DispersionSettings, _> = serde_json::from_str(r#"{"method": "quasi"}"#);
    assert!(bad.unwrap_err().to_string().contains("monte_carlo"));
}
