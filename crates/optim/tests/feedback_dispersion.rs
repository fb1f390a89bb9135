//! A dispersion of a feedback law: each sample's sensor noise is the law's with the seed
//! `noise_seed(dispersion seed, index)` — a record equals a direct run of that law —
//! and the result is the same on 1 and 2 threads and across shards.
#![allow(clippy::unwrap_used)]

use tether_optim::dispersion::{draw, merge_shards, run_dispersion, DispersionSettings, Shard};
use tether_optim::distribution::noise_seed;
use tether_optim::distribution::Distribution;
use tether_optim::Silent;
use tether_sim::{simulate, InitialState, LawSpec, LengthLaw, Param, SystemParams};

fn law() -> LawSpec {
    serde_json::from_value(serde_json::json!({
        "family": "tension_feedback",
        "reference": {"family": "odd_cosine", "coefficients": [1.0]},
        "gains": {"k_t": 0.002, "k_l": 0.2},
        "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
        "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2.0},
        "seed": 1
    }))
    .unwrap()
}

fn settings() -> DispersionSettings {
    let mut s = DispersionSettings {
        samples: 24,
        seed: 11,
        ..DispersionSettings::default()
    };
    s.parameters
        .push(Param::TugPosition, Distribution::Uniform([20.0, 26.0]));
    s
}

#[test]
fn sample_noise_is_keyed_by_seed_and_index() {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let s = settings();
    let run = run_dispersion(&p, &law(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    let mut peaks = Vec::new();
    for rec in run.samples.iter().take(4) {
        let x1 = draw(&s, rec.index)[0];
        let init_i = InitialState {
            tug_position_m: x1,
            ..InitialState::at_rest(20.0)
        };
        // The sample's law is the config's with the seed noise_seed(seed, index).
        let mut spec = law();
        let LawSpec::TensionFeedback { options, .. } = &mut spec else {
            panic!("a feedback law")
        };
        options.seed = noise_seed(11, rec.index);
        let f = LengthLaw::build(&spec, &p, &init_i).unwrap();
        let direct = simulate(&p, &f, &init_i, &s.sample_settings(p.duration_s)).unwrap();
        assert_eq!(rec.peak_tension_n, Some(direct.summary.peak_tension_n));
        assert_eq!(rec.docking_time_s, direct.summary.docking.map(|d| d.time_s));
        // The law's own seed gives another noise, so another run.
        let own = LengthLaw::build(&law(), &p, &init_i).unwrap();
        let other = simulate(&p, &own, &init_i, &s.sample_settings(p.duration_s)).unwrap();
        assert_ne!(
            other.summary.final_state, direct.summary.final_state,
            "sample {}",
            rec.index
        );
        peaks.push(direct.summary.peak_tension_n);
    }
    assert_eq!(peaks.len(), 4);
}

#[test]
fn same_on_threads_and_shards() {
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let s = settings();
    let on = |threads: usize, shard: Shard| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_dispersion(&p, &law(), &init, &s, shard, &Silent).unwrap())
    };
    let one = on(1, Shard::WHOLE);
    assert_eq!(one.samples, on(2, Shard::WHOLE).samples);
    let parts: Vec<_> = (0..3)
        .map(|k| on(2, Shard { index: k, count: 3 }))
        .collect();
    assert_eq!(merge_shards(&parts).unwrap().samples, one.samples);
}

/// A field of the law is drawn like any other: its values land in the sample's law (a slower
/// winch gives another run), and it is refused with its path where it cannot apply.
#[test]
fn the_law_fields_are_dispersed_and_checked() {
    use tether_optim::dispersion::{replay, sample_law};
    use tether_sim::LawParam;
    let (p, init) = (
        SystemParams::table1().with_thrust(100.0),
        InitialState::at_rest(20.0),
    );
    let mut s = settings();
    s.parameters
        .push(LawParam::WinchMaxSpeed, Distribution::Uniform([0.2, 0.3]));
    let run = run_dispersion(&p, &law(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    let fast = run_dispersion(&p, &law(), &init, &settings(), Shard::WHOLE, &Silent).unwrap();
    for (rec, other) in run.samples.iter().zip(&fast.samples).take(4) {
        let sample = replay(&p, &law(), &init, &s, rec.index).unwrap();
        let (sys, x0, spec) = (sample.system, sample.initial, sample.law);
        let options = spec.feedback_options().unwrap();
        assert_eq!(options.winch.max_speed_mps, rec.values[1]);
        assert_eq!(options.seed, noise_seed(11, rec.index));
        assert_eq!(spec, *sample_law(&s, &law(), rec.index, &rec.values));
        let direct = simulate(
            &sys,
            &LengthLaw::build(&spec, &sys, &x0).unwrap(),
            &x0,
            &s.sample_settings(sys.duration_s),
        )
        .unwrap();
        assert_eq!(rec.peak_tension_n, Some(direct.summary.peak_tension_n));
        // The same capture with the config's 1 m/s winch is another run.
        assert_eq!(rec.values[0], other.values[0]);
        assert_ne!(
            rec.docking_time_s, other.docking_time_s,
            "sample {}",
            rec.index
        );
    }
    let err = |s: &DispersionSettings, law: &LawSpec| {
        let e = s.validate(&p, law, &init).unwrap_err();
        (e.field().unwrap().to_string(), e.to_string())
    };
    // An open-loop law has no winch to draw.
    let (path, msg) = err(&s, &LawSpec::paper_law8());
    assert_eq!(path, "parameters.winch_max_speed_mps");
    assert!(
        msg.contains("tension_feedback") && msg.contains("odd_cosine"),
        "{msg}"
    );
    // A draw outside the field's range.
    let mut bad = settings();
    bad.parameters
        .push(LawParam::TensionBias, Distribution::Uniform([-1.5, 0.0]));
    let (path, msg) = err(&bad, &law());
    assert_eq!(path, "parameters.tension_bias");
    assert!(msg.contains("[-0.99, 0.99]"), "{msg}");
    // A gain of a law whose gains are scheduled.
    let mut scheduled = law();
    if let LawSpec::TensionFeedback { options, .. } = &mut scheduled {
        options.gains.schedule = vec![tether_sim::GainKnot {
            time_s: 10.0,
            k_t: 0.001,
            k_l: 0.1,
        }];
    }
    let mut gain = settings();
    gain.parameters
        .push(LawParam::TensionGain, Distribution::Uniform([0.0, 0.004]));
    assert!(gain.validate(&p, &law(), &init).is_ok());
    let (path, msg) = err(&gain, &scheduled);
    assert_eq!(path, "parameters.k_t");
    assert!(msg.contains("scheduled"), "{msg}");
    // RK4 needs step_s <= 2.5 τ for every τ a sample can draw.
    let mut lag = settings();
    lag.integrator.method = tether_sim::Integrator::Rk4;
    lag.integrator.step_s = 0.01;
    lag.parameters.push(
        LawParam::WinchTimeConstant,
        Distribution::Uniform([0.001, 0.2]),
    );
    let (path, msg) = err(&lag, &law());
    assert_eq!(path, "parameters.winch_time_constant_s");
    assert!(msg.contains("step_s / 2.5 = 0.004"), "{msg}");
    lag.integrator.step_s = 0.002;
    assert!(lag.validate(&p, &law(), &init).is_ok());
}

/// A sample's feedback law plans with the nominal system: its T_ref is the nominal masses',
/// so a drawn debris mass is met by the run alone. The record equals a direct run of the law
/// built on the nominal system and run on the drawn one.
#[test]
fn a_sample_law_plans_with_the_nominal_masses() {
    use tether_optim::dispersion::replay;
    let (p, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
    let mut s = settings();
    s.parameters
        .push(Param::DebrisMass, Distribution::Uniform([1400.0, 2100.0]));
    let run = run_dispersion(&p, &law(), &init, &s, Shard::WHOLE, &Silent).unwrap();
    for rec in run.samples.iter().take(3) {
        let sample = replay(&p, &law(), &init, &s, rec.index).unwrap();
        let (sys, x0, spec) = (sample.system, sample.initial, sample.law.clone());
        assert_eq!(sys.debris_mass_kg, rec.values[1]);
        assert_eq!(sample.plan.debris_mass_kg, p.debris_mass_kg);
        let direct = |planned: &SystemParams| {
            let built = LengthLaw::build(&spec, planned, &x0).unwrap();
            simulate(&sys, &built, &x0, &s.sample_settings(sys.duration_s)).unwrap()
        };
        let planned = direct(&sample.plan);
        assert_eq!(
            rec.docking_time_s,
            planned.summary.docking.map(|d| d.time_s)
        );
        assert_eq!(rec.peak_tension_n, Some(planned.summary.peak_tension_n));
        let knowing = direct(&sys);
        assert_ne!(
            knowing.summary.final_state, planned.summary.final_state,
            "sample {}",
            rec.index
        );
    }
}
