//! A dispersion of a feedback law: each sample's sensor noise is the stream keyed by (the
//! dispersion's seed, the sample's index) — a record equals a direct run with that stream —
//! and the result is the same on 1 and 2 threads and across shards.
#![allow(clippy::unwrap_used)]

use tether_optim::dispersion::{draw, merge_shards, run_dispersion, DispersionSettings, Shard};
use tether_optim::distribution::Distribution;
use tether_optim::Silent;
use tether_sim::{simulate, InitialState, LawSpec, LengthLaw, NoiseStream, Param, SystemParams};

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
        let built = LengthLaw::build(&law(), &p, &init_i).unwrap();
        let LengthLaw::Feedback(f) = built else {
            panic!("a feedback law")
        };
        let f = LengthLaw::Feedback(Box::new(
            f.with_noise(NoiseStream::for_sample(11, rec.index)),
        ));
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
