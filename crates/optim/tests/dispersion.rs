//! Tests of the Monte Carlo dispersion engine: a one-parameter dispersion whose failure set is
//! found by bisection on `simulate`, determinism over threads, shards and replay, merges that
//! trust no shard, and field-named errors. The exact statistics are tested in `stats.rs`.
#![allow(clippy::unwrap_used)]

mod support;

use approx::assert_relative_eq;
use tether_optim::dispersion::{
    draw, merge, merge_shards, replay, run_dispersion, scatter, summarize, DispersionSettings,
    Mode, Outcome, SampleRecord, Shard, ShardResult,
};
use tether_optim::distribution::{normal_cdf, Distribution, Normal, SampleStream};
use tether_optim::{OptimError, Silent};
use tether_sim::{
    simulate, InitialState, LawSpec, LengthLaw, Param, SimSettings, SystemParams, TensionForm,
};

fn settings(json: &str) -> DispersionSettings {
    serde_json::from_str(json).unwrap()
}

/// The example `dispersion` section of the documentation.
const EXAMPLE: &str = r#"{"samples": 64, "seed": 7, "model": "viscoelastic", "tension": "paper",
  "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]},
                 "tug_position_m": {"uniform": [20, 26]},
                 "thrust_n": {"normal": {"mean": 100, "std": 2}},
                 "stiffness_n": {"lognormal": {"median": 6000, "sigma": 0.2}}},
  "requirements": {"docking_radius_m": 0.05, "max_docking_speed_mps": 0.1,
                   "max_peak_tension_n": 2000}}"#;

fn nominal() -> (SystemParams, InitialState) {
    (SystemParams::table1(), InitialState::at_rest(20.0))
}

#[test]
fn failure_probability_of_a_bisected_threshold() {
    // Law (8) at F = 100 N, Table 1, viscoelastic, paper form: it collides when x1(0) is
    // beyond a threshold between 25 and 26 m (26 m is Fig. 4d). Find it by bisection.
    let threshold = support::collision_edge();
    let (a, b) = (23.0, 27.0);
    let exact = (b - threshold) / (b - a);
    assert!(exact > 0.1 && exact < 0.9, "threshold {threshold}");

    let mut misses = 0;
    for seed in 1..=5 {
        let mut s = DispersionSettings {
            samples: 400,
            seed,
            ..DispersionSettings::default()
        };
        s.requirements.max_docking_speed_mps = None;
        s.parameters
            .push(Param::TugPosition, Distribution::Uniform([a, b]));
        let (p, init) = nominal();
        let run =
            run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent).unwrap();
        // Every sample is classified as the bisection says (away from the threshold itself).
        for r in &run.samples {
            let x = r.values[0];
            assert!((a..=b).contains(&x));
            if (x - threshold).abs() > 1e-6 {
                let expect = if x > threshold {
                    Outcome::Collision
                } else {
                    Outcome::Docked
                };
                assert_eq!(r.outcome, expect, "sample {} at x1(0) = {x}", r.index);
            }
        }
        let sum = summarize(&run);
        let col = sum.mode(Mode::Collision);
        assert_eq!(col.count, sum.mode(Mode::Any).count);
        assert_eq!(sum.mode(Mode::Error).count, 0);
        assert_eq!(sum.mode(Mode::NoDocking).count, 0);
        assert_relative_eq!(
            col.probability,
            col.count as f64 / 400.0,
            max_relative = 1e-15
        );
        if !col.ci95.contains(exact) {
            misses += 1;
        }
        // The parameter drives every failure: its quintile failure rates run from 0 to 1.
        assert_eq!(sum.drivers, vec!["tug_position_m".to_string()]);
        let q = &sum.sensitivity[0].failure_rates;
        assert_eq!(q[0], 0.0);
        assert_eq!(q[4], 1.0);
    }
    // Each seed misses with probability <= 5 %; two or more misses of five: < 2.3 %.
    assert!(misses <= 1, "{misses} of 5 intervals missed {exact}");
}

#[test]
fn same_result_for_any_thread_count_and_sharding() {
    let s = settings(EXAMPLE);
    let (p, init) = nominal();
    let law = LawSpec::paper_law8();
    let run_on = |threads: usize, shard: Shard| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_dispersion(&p, &law, &init, &s, shard, &Silent).unwrap())
    };
    let one = run_on(1, Shard::WHOLE);
    let two = run_on(2, Shard::WHOLE);
    assert_eq!(one, two);
    assert_eq!(one.samples.len(), 64);
    assert!(one.samples.iter().zip(0u64..).all(|(r, i)| r.index == i));
    // The failures are a mix (the range of x1(0) straddles the collision threshold).
    let single = summarize(&one);
    let any = single.mode(Mode::Any);
    assert!(any.count > 0 && any.count < 64, "{any:?}");

    // Four shards, each through JSON, merged in a shuffled order.
    let shards: Vec<ShardResult> = [2, 0, 3, 1]
        .into_iter()
        .map(|k| {
            let r = run_on(2, Shard { index: k, count: 4 });
            assert!(r.samples.iter().all(|x| x.index % 4 == k));
            serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap()
        })
        .collect();
    assert_eq!(merge_shards(&shards).unwrap(), one);
    let merged = merge(&shards).unwrap();
    assert_eq!(merged, single);
    // Bit for bit, also as written out.
    assert_eq!(
        serde_json::to_string(&merged).unwrap(),
        serde_json::to_string(&single).unwrap()
    );

    // A missing, a repeated and a foreign shard are refused, naming the shard.
    let e = merge(&shards[..3]).unwrap_err();
    assert!(e.to_string().starts_with("shards: "), "{e}");
    let dup = vec![
        shards[0].clone(),
        shards[0].clone(),
        shards[2].clone(),
        shards[3].clone(),
    ];
    assert!(merge(&dup)
        .unwrap_err()
        .to_string()
        .contains("shards[1].shard"));
    let mut foreign = shards.clone();
    foreign[2].settings.seed = 8;
    let e = merge(&foreign).unwrap_err();
    assert!(e.to_string().starts_with("shards[2].settings"), "{e}");

    // A shard with no samples summarises to nothing known.
    let mut few = s.clone();
    few.samples = 4;
    let empty = run_dispersion(&p, &law, &init, &few, "5/8".parse().unwrap(), &Silent).unwrap();
    assert!(empty.samples.is_empty());
    let any = summarize(&empty).mode(Mode::Any);
    assert_eq!((any.count, any.ci95.lower, any.ci95.upper), (0, 0.0, 1.0));
}

#[test]
fn replay_reproduces_a_sample_of_the_full_run() {
    let s = settings(EXAMPLE);
    let (p, init) = nominal();
    let law = LawSpec::paper_law8();
    let run = run_dispersion(&p, &law, &init, &s, Shard::WHOLE, &Silent).unwrap();
    for i in [0u64, 17, 63] {
        let rec = &run.samples[i as usize];
        assert_eq!(draw(&s, i), rec.values);
        let sample = replay(&p, &law, &init, &s, i).unwrap();
        let (sys, x0) = (sample.system, sample.initial);
        assert_eq!(sample.law, law, "an open-loop law is replayed as it is");
        assert_eq!(sample.plan, p.plan_for(&sys));
        // The drawn values landed in the right fields, in the order of `parameters`.
        assert_eq!(sys.debris_mass_kg, rec.values[0]);
        assert_eq!(x0.tug_position_m, rec.values[1]);
        assert_eq!(sys.thrust_n, rec.values[2]);
        assert_eq!(sys.tether.stiffness_n, rec.values[3]);
        assert_eq!(sys.tug_mass_kg, p.tug_mass_kg);
        // Simulating it alone gives the same scalars.
        let l = LengthLaw::build(&law, &sys, &x0).unwrap();
        let r = simulate(
            &sys.with_tension(TensionForm::Paper),
            &l,
            &x0,
            &SimSettings::default(),
        )
        .unwrap();
        assert_relative_eq!(
            r.summary.peak_tension_n,
            rec.peak_tension_n.unwrap(),
            max_relative = 1e-12
        );
        assert_eq!(r.summary.collided, rec.outcome == Outcome::Collision);
    }
    assert!(replay(&p, &law, &init, &s, 64).is_err());
    // The scatter points carry the same values and outcomes.
    let pts = scatter(&run, "tug_position_m", "debris_mass_kg").unwrap();
    assert_eq!(pts.len(), 64);
    assert_eq!(pts[17].x, run.samples[17].values[1]);
    assert_eq!(pts[17].y, run.samples[17].values[0]);
    assert!(scatter(&run, "tug_position_m", "nope").is_err());
    // Peak tension limit 2000 N: the summary's worst samples are failures first.
    let sum = summarize(&run);
    assert_eq!(sum.worst.len(), 10);
    let failing = sum.mode(Mode::Any).count as usize;
    assert!(sum
        .worst
        .iter()
        .take(failing.min(10))
        .all(|w| !w.failures.is_empty()));
}

fn error_of(json: &str) -> String {
    let (p, init) = nominal();
    settings(json)
        .validate(&p, &LawSpec::paper_law8(), &init)
        .unwrap_err()
        .to_string()
}

#[test]
fn invalid_distributions_are_named() {
    let e = error_of(r#"{"parameters": {"thrust_n": {"normal": {"mean": 100, "std": -1}}}}"#);
    assert_eq!(e, "parameters.thrust_n.normal.std: must be > 0, got -1");
    let e = error_of(
        r#"{"parameters": {"thrust_n": {"normal": {"mean": 100, "std": 2, "min": 110, "max": 90}}}}"#,
    );
    assert!(
        e.starts_with("parameters.thrust_n.normal.min: must be < max"),
        "{e}"
    );
    // An unknown name is refused when parsing, with the list of names.
    let e = serde_json::from_str::<DispersionSettings>(
        r#"{"parameters": {"thrust": {"uniform": [90, 110]}}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown parameter `thrust`"), "{e}");
    assert!(
        e.contains("tug_mass_kg") && e.contains("debris_velocity_mps"),
        "{e}"
    );
    let e =
        error_of(r#"{"parameters": {"stiffness_n": {"lognormal": {"median": 0, "sigma": 0.2}}}}"#);
    assert_eq!(
        e,
        "parameters.stiffness_n.lognormal.median: must be > 0, got 0"
    );
    let e = error_of(r#"{"parameters": {"debris_mass_kg": {"uniform": [-1, 5]}}}"#);
    assert!(
        e.starts_with("parameters.debris_mass_kg: every draw must be > 0"),
        "{e}"
    );
    let e =
        error_of(r#"{"parameters": {"debris_mass_kg": {"normal": {"mean": 1700, "std": 50}}}}"#);
    assert!(
        e.starts_with("parameters.debris_mass_kg: every draw must be > 0"),
        "{e}"
    );
    // Truncated above zero, the same normal is allowed.
    let (p, init) = nominal();
    settings(
        r#"{"parameters": {"debris_mass_kg": {"normal": {"mean": 1700, "std": 50, "min": 1}}}}"#,
    )
    .validate(&p, &LawSpec::paper_law8(), &init)
    .unwrap();
    let e = error_of(r#"{"parameters": {"thrust_n": {"uniform": [110, 90]}}}"#);
    assert!(
        e.starts_with("parameters.thrust_n.uniform: must be [a, b] with a < b"),
        "{e}"
    );
    let e = error_of(r#"{"parameters": {"thrust_n": {"values": []}}}"#);
    assert!(
        e.starts_with("parameters.thrust_n.values: must not be empty"),
        "{e}"
    );
    let e = error_of(r#"{"parameters": {"debris_position_m": {"uniform": [-1, 21]}}}"#);
    assert!(
        e.starts_with("parameters.debris_position_m: every tug position"),
        "{e}"
    );
    // A lognormal tug position stays above a debris at 0.
    settings(r#"{"parameters": {"tug_position_m": {"lognormal": {"median": 20, "sigma": 0.1}}}}"#)
        .validate(&p, &LawSpec::paper_law8(), &init)
        .unwrap();
    let e = error_of(r#"{"samples": 0}"#);
    assert!(e.starts_with("samples: "), "{e}");
    let e = error_of(r#"{"integrator": {"rtol": -1}}"#);
    assert!(e.starts_with("integrator.rtol: "), "{e}");
    // Unknown keys and repeated parameters are refused when parsing.
    assert!(serde_json::from_str::<DispersionSettings>(r#"{"sample": 3}"#).is_err());
    assert!(serde_json::from_str::<DispersionSettings>(
        r#"{"parameters": {"thrust_n": {"uniform": [1, 2]}, "thrust_n": {"uniform": [1, 2]}}}"#
    )
    .is_err());
    assert!(serde_json::from_str::<DispersionSettings>(
        r#"{"parameters": {"thrust_n": {"normal": {"mean": 1, "std": 2, "sd": 1}}}}"#
    )
    .is_err());
    // run_dispersion validates too, and a bad shard is refused.
    let (p, init) = nominal();
    let bad = settings(r#"{"parameters": {"thrust_n": {"normal": {"mean": 100, "std": -1}}}}"#);
    let r = run_dispersion(
        &p,
        &LawSpec::paper_law8(),
        &init,
        &bad,
        Shard::WHOLE,
        &Silent,
    );
    assert!(matches!(r, Err(OptimError::InvalidSetting { .. })));
    assert!("4/4".parse::<Shard>().is_err());
    assert_eq!(
        "3/4".parse::<Shard>().unwrap(),
        Shard { index: 3, count: 4 }
    );
}

#[test]
fn settings_round_trip_and_keep_the_parameter_order() {
    let s = settings(EXAMPLE);
    assert_eq!(
        s.parameters.names(),
        [
            "debris_mass_kg",
            "tug_position_m",
            "thrust_n",
            "stiffness_n"
        ]
    );
    let back: DispersionSettings =
        serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);
    let d = DispersionSettings::default();
    assert_eq!((d.samples, d.seed, d.worst), (1000, 1, 10));
    assert_eq!(d.requirements.max_docking_speed_mps, Some(0.1));
    assert_eq!(d.requirements.max_peak_tension_n, None);
}

#[test]
fn cancellation_stops_the_run() {
    let tracker = tether_optim::Tracker::new();
    tracker.cancel();
    let (p, init) = nominal();
    let r = run_dispersion(
        &p,
        &LawSpec::paper_law8(),
        &init,
        &settings(EXAMPLE),
        Shard::WHOLE,
        &tracker,
    );
    assert_eq!(r.unwrap_err(), OptimError::Cancelled);
}

/// The path and the message of a settings error.
fn refused(json: &str) -> (String, String) {
    let (p, init) = nominal();
    let e = settings(json)
        .validate(&p, &LawSpec::paper_law8(), &init)
        .unwrap_err();
    (
        e.field().map(ToString::to_string).unwrap_or_default(),
        e.to_string(),
    )
}

#[test]
fn draws_outside_the_registry_ranges_are_refused_before_any_sample() {
    // Each of these ran (or ran every sample into an error) before its support was checked.
    for (json, path) in [
        (
            r#"{"parameters": {"debris_mass_kg": {"uniform": [1e-9, 1e-8]}}}"#,
            "parameters.debris_mass_kg",
        ),
        (
            r#"{"parameters": {"thrust_n": {"values": [1e8]}}}"#,
            "parameters.thrust_n",
        ),
        (
            r#"{"parameters": {"tug_velocity_mps": {"lognormal": {"median": 1, "sigma": 700}}}}"#,
            "parameters.tug_velocity_mps",
        ),
        (
            r#"{"parameters": {"tug_mass_kg": {"lognormal": {"median": 756, "sigma": 50}}}}"#,
            "parameters.tug_mass_kg",
        ),
        (
            r#"{"parameters": {"damping_ns": {"uniform": [0, 1e12]}}}"#,
            "parameters.damping_ns",
        ),
        (
            r#"{"requirements": {"docking_radius_m": 20}}"#,
            "requirements.docking_radius_m",
        ),
        (
            r#"{"parameters": {"initial_length_m": {"uniform": [0.01, 30]}}}"#,
            "requirements.docking_radius_m",
        ),
        (r#"{"integrator": {"step_s": 1e-300}}"#, "integrator.step_s"),
        (
            r#"{"integrator": {"max_step_s": 1e-12}}"#,
            "integrator.max_step_s",
        ),
        (
            r#"{"model": "rigid", "parameters": {"tug_position_m": {"uniform": [20, 21]}}}"#,
            "parameters.tug_position_m",
        ),
    ] {
        let (got, message) = refused(json);
        assert_eq!(got, path, "{json}: {message}");
    }
    // The message states the registry range.
    let (_, m) = refused(r#"{"parameters": {"thrust_n": {"values": [1e8]}}}"#);
    assert!(m.contains("must be in [-10000000, 10000000]"), "{m}");
}

#[test]
fn reachable_draws_are_the_inverse_cdf_at_the_extreme_uniforms() {
    use tether_optim::distribution::{U_MAX, U_MIN};
    let d = Distribution::Normal(Normal {
        mean: 100.0,
        std: 2.0,
        min: None,
        max: None,
    });
    let (lo, hi) = d.reachable();
    // Φ((x − μ)/σ) at the ends gives back the extreme uniform numbers.
    assert_relative_eq!(normal_cdf((lo - 100.0) / 2.0), U_MIN, max_relative = 1e-6);
    assert_relative_eq!(
        1.0 - normal_cdf((hi - 100.0) / 2.0),
        1.0 - U_MAX,
        max_relative = 1e-6
    );
    // No stream ever gives a number outside [U_MIN, U_MAX].
    for i in 0..2000 {
        let mut st = SampleStream::new(3, i);
        for _ in 0..4 {
            let u = st.uniform();
            assert!((U_MIN..=U_MAX).contains(&u));
        }
    }
    // An untruncated normal thrust stays within ±1e7 N: accepted, as before.
    let (p, init) = nominal();
    settings(EXAMPLE)
        .validate(&p, &LawSpec::paper_law8(), &init)
        .unwrap();
}

#[test]
fn a_one_sample_summary_has_no_null() {
    let (p, init) = nominal();
    let mut s = settings(EXAMPLE);
    s.samples = 1;
    let run = run_dispersion(&p, &LawSpec::paper_law8(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    let text = serde_json::to_string(&summarize(&run)).unwrap();
    assert!(!text.contains("null"), "{text}");
    let sens = &summarize(&run).sensitivity[0];
    assert_eq!(sens.counts, vec![1]);
    assert_eq!(sens.ranges, vec![[run.samples[0].values[0]; 2]]);
}

#[test]
fn merge_refuses_edited_records_naming_the_field() {
    let (p, init) = nominal();
    let mut s = settings(EXAMPLE);
    s.samples = 8;
    let law = LawSpec::paper_law8();
    let shards: Vec<_> = (0..2)
        .map(|k| {
            run_dispersion(&p, &law, &init, &s, Shard { index: k, count: 2 }, &Silent).unwrap()
        })
        .collect();
    let whole = run_dispersion(&p, &law, &init, &s, Shard::WHOLE, &Silent).unwrap();
    assert_eq!(merge_shards(&shards).unwrap(), whole);
    let docked = shards[1]
        .samples
        .iter()
        .position(|r| r.outcome == Outcome::Docked)
        .expect("a docked sample");
    let collided = shards[1]
        .samples
        .iter()
        .position(|r| r.outcome == Outcome::Collision)
        .expect("a collision");
    type Edit = Box<dyn Fn(&mut Vec<SampleRecord>)>;
    let cases: Vec<(Edit, String)> = vec![
        (
            Box::new(|v| v[0].values[0] += 1e-9),
            "shards[1].samples[0].values[0]".into(),
        ),
        (
            Box::new(move |v| v[docked].peak_tension_n = None),
            format!("shards[1].samples[{docked}].peak_tension_n"),
        ),
        (
            Box::new(move |v| v[docked].docking_speed_mps = Some(-0.01)),
            format!("shards[1].samples[{docked}].docking_speed_mps"),
        ),
        (
            Box::new(move |v| v[collided].collision_time_s = None),
            format!("shards[1].samples[{collided}].collision_time_s"),
        ),
        (
            Box::new(move |v| v[docked].peak_tension_n = Some(-5.0)),
            format!("shards[1].samples[{docked}].peak_tension_n"),
        ),
        (
            Box::new(|v| {
                v[0].outcome = Outcome::Error;
                v[0].error = None;
            }),
            "shards[1].samples[0].error".into(),
        ),
        (
            Box::new(|v| v[0].index = 2),
            "shards[1].samples[0].index".into(),
        ),
        // A record removed (sample 3 of 1, 3, 5, 7) or given twice: the shard's samples.
        (
            Box::new(|v| {
                v.remove(1);
            }),
            "shards[1].samples".into(),
        ),
        (
            Box::new(|v| {
                v.pop();
            }),
            "shards[1].samples".into(),
        ),
        (
            Box::new(|v| {
                let again = v[2].clone();
                v.push(again);
            }),
            "shards[1].samples".into(),
        ),
    ];
    for (edit, path) in cases {
        let mut bad = shards.clone();
        edit(&mut bad[1].samples);
        let e = merge_shards(&bad).unwrap_err();
        assert_eq!(e.field().unwrap().to_string(), path, "{e}");
    }
    let mut short = shards.clone();
    short[1].samples.remove(1);
    let e = merge_shards(&short).unwrap_err().to_string();
    // As docs/dispersion.md quotes it.
    assert_eq!(
        e,
        "shards[1].samples: must hold all 4 samples of shard 1/2 below samples (8), got 3 \
         records, sample 3 missing"
    );
    let mut end = shards.clone();
    end[1].samples.pop();
    let e = merge_shards(&end).unwrap_err().to_string();
    assert!(e.contains("sample 7 missing"), "{e}");
    let mut twice = shards;
    let again = twice[1].samples[2].clone();
    twice[1].samples.push(again);
    let e = merge_shards(&twice).unwrap_err().to_string();
    assert!(e.contains("sample 5 twice"), "{e}");
}

#[test]
fn a_rigid_dispersion_of_a_state_the_rigid_model_cannot_take_is_refused() {
    let (p, _) = nominal();
    let stretched = InitialState::stretched(20.0, 1.3);
    let s = settings(r#"{"samples": 4, "model": "rigid"}"#);
    let e = run_dispersion(
        &p,
        &LawSpec::paper_law8(),
        &stretched,
        &s,
        Shard::WHOLE,
        &Silent,
    )
    .unwrap_err();
    assert_eq!(
        e.field().unwrap().to_string(),
        "initial_state.tug_position_m",
        "{e}"
    );
    // At rest with x1 − x2 = L0 it runs, every sample docking.
    let run = run_dispersion(
        &p,
        &LawSpec::paper_law8(),
        &InitialState::at_rest(20.0),
        &s,
        Shard::WHOLE,
        &Silent,
    )
    .unwrap();
    assert!(run.samples.iter().all(|r| r.outcome != Outcome::Error));
}

#[test]
fn merge_refuses_shards_whose_settings_a_run_would_refuse() {
    // The draws are recomputed from the shards' settings, so an edited distribution (here a
    // uniform range upside down) must be an error naming it, not a draw from it.
    let (p, init) = nominal();
    let mut s = settings(EXAMPLE);
    s.samples = 4;
    let law = LawSpec::paper_law8();
    let mut shards: Vec<_> = (0..2)
        .map(|k| {
            run_dispersion(&p, &law, &init, &s, Shard { index: k, count: 2 }, &Silent).unwrap()
        })
        .collect();
    let mut edited = settings(&EXAMPLE.replace("[1500, 2000]", "[1500, -0.0]"));
    edited.samples = 4;
    assert!(
        edited.validate(&p, &LawSpec::paper_law8(), &init).is_err(),
        "a run refuses it"
    );
    for sh in &mut shards {
        sh.settings = edited.clone();
    }
    let e = merge_shards(&shards).unwrap_err();
    let field = e.field().unwrap().to_string();
    assert!(
        field.starts_with("shards[0].settings.parameters.debris_mass_kg"),
        "{field}: {e}"
    );
    let mut bad_state = shards.clone();
    for sh in &mut bad_state {
        sh.settings = s.clone();
        sh.initial.tug_velocity_mps = f64::NAN;
    }
    let e = merge_shards(&bad_state).unwrap_err();
    assert_eq!(
        e.field().unwrap().to_string(),
        "shards[0].initial.tug_velocity_mps",
        "{e}"
    );
}
