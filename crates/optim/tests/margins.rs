//! The margins of a dispersion sample (docs/dispersion.md, "Margins"): g ≤ 0 exactly where the
//! record fails in that mode, on the documentation's example dispersion; both collision
//! margins continuous across the collision edge of a one-parameter case whose edge is bisected
//! on `simulate`, the clearance varying short of it; and a merge that refuses a margin
//! disagreeing with its record.
#![allow(clippy::unwrap_used)]

use tether_optim::dispersion::{
    merge_shards, run_dispersion, DispersionSettings, Mode, Outcome, Shard,
};
use tether_optim::distribution::Distribution;
use tether_optim::Silent;
use tether_sim::{
    simulate, InitialState, LawSpec, LengthLaw, Param, SimSettings, StopAt, SystemParams,
    TensionForm,
};

/// The example `dispersion` section of the documentation, with limits some samples exceed.
const EXAMPLE: &str = r#"{"samples": 300, "seed": 3, "model": "viscoelastic", "tension": "paper",
  "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]},
                 "tug_position_m": {"uniform": [20, 26]},
                 "thrust_n": {"normal": {"mean": 100, "std": 2}},
                 "stiffness_n": {"lognormal": {"median": 6000, "sigma": 0.2}}},
  "requirements": {"docking_radius_m": 0.05, "max_docking_speed_mps": 0.06,
                   "max_peak_tension_n": 400}}"#;

fn nominal() -> (SystemParams, InitialState) {
    (SystemParams::table1(), InitialState::at_rest(20.0))
}

#[test]
fn a_margin_is_at_most_zero_exactly_where_its_mode_fails() {
    let s: DispersionSettings = serde_json::from_str(EXAMPLE).unwrap();
    let (p, init) = nominal();
    let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    let req = &s.requirements;
    let mut failing = [0usize; 4];
    for r in &run.samples {
        assert_eq!(r.margin_disagreement(req), None, "sample {}", r.index);
        let g = r.margins.unwrap();
        for (k, mode) in Mode::ALL[..4].iter().enumerate() {
            match g.of(*mode) {
                Some(v) => {
                    assert!(v.is_finite());
                    assert_eq!(
                        v <= 0.0,
                        r.fails(*mode, req),
                        "sample {} {mode:?}: {v}",
                        r.index
                    );
                    failing[k] += usize::from(v <= 0.0);
                }
                None => assert!(!r.fails(*mode, req)),
            }
        }
        // The clearance is the least separation over part of the run: never below the whole
        // run's; for a collision the two are one number.
        assert!(
            g.collision_clearance_m >= g.collision_m,
            "sample {}",
            r.index
        );
        if r.outcome == Outcome::Collision {
            assert_eq!(g.collision_clearance_m, g.collision_m);
        }
        // Each margin is the number it is made of, against the record's own numbers.
        if let (Some(v), Some(lim)) = (r.docking_speed_mps, req.max_docking_speed_mps) {
            assert_eq!(g.docking_speed_mps, Some(lim - v));
        }
        if let (Some(v), Some(lim)) = (r.peak_tension_n, req.max_peak_tension_n) {
            assert_eq!(g.peak_tension_n, Some(lim - v));
        }
        match r.outcome {
            Outcome::Docked => {
                // Docked within the radius: the least separation is at most the radius.
                assert!(g.collision_m > 0.0 && g.collision_m <= req.docking_radius_m + 1e-12);
                assert!(g.no_docking_m.unwrap() > 0.0);
            }
            Outcome::Collision => assert!(g.collision_m <= 0.0 && g.no_docking_m.is_none()),
            Outcome::NoDocking => assert!(g.no_docking_m.unwrap() <= 0.0),
            Outcome::Error => unreachable!("no sample of this dispersion fails to run"),
        }
    }
    // The limits are set so that the sample shows both sides of each of the three modes.
    for (k, n) in failing.iter().enumerate() {
        if k != 1 {
            assert!(*n > 0 && *n < run.samples.len(), "mode {k}: {n} failing");
        }
    }
}

#[test]
fn the_collision_margin_is_continuous_across_the_collision_edge() {
    // Law (8) at F = 100 N, Table 1, viscoelastic, paper form: it collides when x1(0) is
    // beyond an edge between 25 and 27 m. Bisect the edge on `simulate` alone.
    let (p, _) = nominal();
    let p = p.with_tension(TensionForm::Paper);
    let law = LengthLaw::build(&LawSpec::paper_law8(), &p, &InitialState::at_rest(20.0)).unwrap();
    let set = SimSettings {
        stop_at: StopAt::Collision,
        ..SimSettings::default()
    };
    let collides = |x: f64| {
        simulate(&p, &law, &InitialState::at_rest(x), &set)
            .unwrap()
            .summary
            .collided
    };
    let (mut lo, mut hi) = (20.0, 27.0);
    while hi - lo > 1e-10 {
        let mid = 0.5 * (lo + hi);
        if collides(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let edge = 0.5 * (lo + hi);
    // The margins of one-sample dispersions at x1(0) = edge ± δ.
    let margin = |x: f64| {
        let mut s = DispersionSettings {
            samples: 1,
            ..DispersionSettings::default()
        };
        s.parameters
            .push(Param::TugPosition, Distribution::Values(vec![x]));
        let run = run_dispersion(
            &p,
            &LawSpec::paper_law8(),
            &nominal().1,
            &s,
            Shard::WHOLE,
            &Silent,
        )
        .unwrap();
        let r = &run.samples[0];
        let g = r.margins.unwrap();
        assert_eq!(g.of(Mode::Collision), Some(g.collision_clearance_m));
        (r.outcome, g.collision_m, g.collision_clearance_m)
    };
    // The edge is where the slack dip near t = 20 s (the stretched tether has thrown the bodies
    // together and the thrust turns them round) just reaches zero; further below it the bodies
    // dock with the separation at the radius, the most a docked sample's least separation can
    // be.
    let (docked, g, clearance) = margin(edge - 0.1);
    assert_eq!(docked, Outcome::Docked);
    assert!((g - 0.05).abs() < 1e-9, "{g}");
    // The clearance there is the slack dip the thrust turns the bodies round from, short of
    // contact by about 0.1 m of x1(0) times the slope the margins below show (about 8).
    assert!(clearance > 0.3 && clearance < 3.0, "{clearance}");
    let mut last = f64::INFINITY;
    let mut last_clearance = f64::INFINITY;
    for delta in [1e-3, 1e-4, 1e-5] {
        let (below, g_below, c_below) = margin(edge - delta);
        let (above, g_above, c_above) = margin(edge + delta);
        assert_eq!(below, Outcome::Docked);
        assert_eq!(above, Outcome::Collision);
        assert!(
            g_below > 0.0 && g_above < 0.0,
            "δ = {delta}: {g_below}, {g_above}"
        );
        // A smooth function of x1(0) through zero at the edge: linear on both sides alike,
        // so the two sides nearly cancel and each shrinks with δ.
        assert!(
            (g_below + g_above).abs() <= 0.1 * g_below.abs(),
            "δ = {delta}: {g_below}, {g_above}"
        );
        assert!(g_below < 0.2 * last, "δ = {delta}: {g_below} after {last}");
        last = g_below;
        // The clearance near the edge is the same dip: equal to the least separation on both
        // sides, so continuous through zero alike.
        assert_eq!((c_below, c_above), (g_below, g_above), "δ = {delta}");
        assert!(c_below < last_clearance);
        last_clearance = c_below;
    }
    // Short of the edge the clearance falls with x1(0) where the least separation is the
    // docking radius throughout (a slack dip forms from about 21.5 m on).
    let short: Vec<(f64, f64)> = [22.0, 23.0, 24.0, 25.0, edge - 0.1]
        .iter()
        .map(|&x| {
            let (o, g, c) = margin(x);
            assert_eq!(o, Outcome::Docked);
            (g, c)
        })
        .collect();
    assert!(
        short.iter().all(|(g, _)| (g - 0.05).abs() < 1e-9),
        "{short:?}"
    );
    assert!(short.windows(2).all(|w| w[1].1 < w[0].1), "{short:?}");
}

#[test]
fn merge_refuses_a_margin_that_disagrees_with_its_record() {
    let (p, init) = nominal();
    let mut s: DispersionSettings = serde_json::from_str(EXAMPLE).unwrap();
    s.samples = 16;
    let law = LawSpec::paper_law8();
    let shards: Vec<_> = (0..2)
        .map(|k| {
            run_dispersion(&p, &law, &init, &s, Shard { index: k, count: 2 }, &Silent).unwrap()
        })
        .collect();
    let docked = shards[1]
        .samples
        .iter()
        .position(|r| r.outcome == Outcome::Docked)
        .expect("a docked sample");
    let mut bad = shards.clone();
    if let Some(g) = bad[1].samples[docked].margins.as_mut() {
        g.collision_m = -1.0;
    }
    let e = merge_shards(&bad).unwrap_err();
    assert_eq!(
        e.field().unwrap().to_string(),
        format!("shards[1].samples[{docked}].margins.collision_m"),
        "{e}"
    );
    let mut bad = shards.clone();
    if let Some(g) = bad[1].samples[docked].margins.as_mut() {
        g.collision_clearance_m = -1.0;
    }
    let e = merge_shards(&bad).unwrap_err();
    assert_eq!(
        e.field().unwrap().to_string(),
        format!("shards[1].samples[{docked}].margins.collision_clearance_m"),
        "{e}"
    );
    let mut bad = shards.clone();
    bad[1].samples[docked].margins = None;
    let e = merge_shards(&bad).unwrap_err();
    assert_eq!(
        e.field().unwrap().to_string(),
        format!("shards[1].samples[{docked}].margins"),
        "{e}"
    );
}
