//! The `tension_feedback` law's closed loop (docs/feedback.md): with no feedback and a winch
//! that is never saturated it reproduces the open-loop run of its reference; the energy
//! balance closes through slack/taut switches and saturation; a saturated winch keeps its
//! limits; the noise is a function of the seed alone; bad inputs are named by path.
#![allow(clippy::unwrap_used, missing_docs)]

use tether_sim::*;

fn options(k_t: f64, k_l: f64, winch: (f64, f64, f64), noise: f64, delay: u32) -> FeedbackOptions {
    FeedbackOptions {
        gains: FeedbackGains {
            k_t,
            k_l,
            schedule: Vec::new(),
        },
        winch: WinchDrive {
            max_speed_mps: winch.0,
            max_accel_mps2: winch.1,
            time_constant_s: winch.2,
        },
        sensors: Sensors {
            sample_rate_hz: 10.0,
            delay_samples: delay,
            tension_bias: 0.0,
            tension_noise_n: noise,
            range_noise_m: None,
        },
        seed: 1,
        command: CommandForm::Plain,
    }
}

/// The issue's untuned law: k_T 0.002 m/s per N, k_L 0.2 1/s, a 1 m/s, 0.5 m/s² winch with
/// τ = 0.2 s, 10 Hz, one sample of delay, σ_T = 2 N.
fn untuned() -> FeedbackOptions {
    options(0.002, 0.2, (1.0, 0.5, 0.2), 2.0, 1)
}

fn settings(integrator: Integrator) -> SimSettings {
    SimSettings {
        integrator,
        rtol: 1e-10,
        atol: 1e-12,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    }
}

fn run(spec: &LawSpec, p: &SystemParams, init: &InitialState, set: &SimSettings) -> SimResult {
    let law = LengthLaw::build(spec, p, init).unwrap();
    simulate(p, &law, init, set).unwrap()
}

/// k_T = k_L = 0 and a winch far from its limits: the lag-compensated loop reproduces the
/// reference's open-loop run, event for event within 1e-6 s, on both integrators, for a tiny
/// and for the nominal time constant (the command's τ L̈_ref term makes the lagged winch
/// follow L_ref).
#[test]
fn no_feedback_reproduces_the_open_loop_run() {
    let p = SystemParams::table1();
    for factor in [1.0, 1.15] {
        let init = InitialState::stretched(p.initial_length_m, factor);
        for integrator in [Integrator::Rk4, Integrator::Dopri5] {
            let set = settings(integrator);
            let open = run(&LawSpec::paper_law8(), &p, &init, &set);
            assert!(!open.events.is_empty());
            for tau in [1e-3, 0.2] {
                let mut o = options(0.0, 0.0, (100.0, 100.0, tau), 0.0, 0);
                o.command = CommandForm::LagCompensated;
                let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), o);
                let closed = run(&spec, &p, &init, &set);
                let kinds = |r: &SimResult| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
                assert_eq!(
                    kinds(&closed),
                    kinds(&open),
                    "{integrator:?} τ {tau} x {factor}"
                );
                for (a, b) in closed.events.iter().zip(&open.events) {
                    assert!(
                        (a.time_s - b.time_s).abs() < 1e-6,
                        "{integrator:?} τ {tau}: {:?} at {} vs {}",
                        a.kind,
                        a.time_s,
                        b.time_s
                    );
                }
                let (a, b) = (&closed.summary, &open.summary);
                assert!((a.peak_tension_n - b.peak_tension_n).abs() < 1e-4 * b.peak_tension_n);
                let c = closed.control.as_ref().unwrap();
                // The winch followed L_ref: every sample's length is the reference's.
                for s in &c.samples {
                    assert!((s.length_m - s.reference_length_m).abs() < 1e-7, "{s:?}");
                }
                assert!(open.control.is_none());
            }
        }
    }
}

/// The family's plain command (no lag compensation) with k_T = k_L = 0 and an unsaturated
/// winch: the winch trails L_ref by about τ·L̇_ref, so the run approaches the open-loop one
/// as τ → 0 at first order — the events' error shrinks about tenfold with τ.
#[test]
fn plain_command_converges_to_the_open_loop_run_as_the_lag_vanishes() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.15);
    let set = settings(Integrator::Dopri5);
    let open = run(&LawSpec::paper_law8(), &p, &init, &set);
    let error = |tau: f64| {
        let spec = LawSpec::tension_feedback(
            LawSpec::paper_law8(),
            options(0.0, 0.0, (100.0, 100.0, tau), 0.0, 0),
        );
        let closed = run(&spec, &p, &init, &set);
        let kinds = |r: &SimResult| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
        assert_eq!(kinds(&closed), kinds(&open), "τ {tau}");
        closed
            .events
            .iter()
            .zip(&open.events)
            .map(|(a, b)| (a.time_s - b.time_s).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (error(1e-2), error(1e-3));
    assert!(
        coarse > 0.0,
        "a lagged plain command must differ from the open loop"
    );
    let ratio = coarse / fine;
    assert!(
        (5.0..20.0).contains(&ratio),
        "first order in τ: {coarse} / {fine} = {ratio}"
    );
}

/// The energy balance: thrust work = ΔKE + ΔU + damping + winch + clamp, closed to the
/// integrator's tolerance, through slack/taut switches and a saturated winch, in both tension
/// forms (the clamp term nonzero only for no_compression).
#[test]
fn energy_closes_through_switches_and_saturation() {
    for form in [TensionForm::Paper, TensionForm::NoCompression] {
        let mut p = SystemParams::table1();
        p.tether.tension = form;
        let init = InitialState::stretched(p.initial_length_m, 1.3);
        let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), untuned());
        for (integrator, tol) in [(Integrator::Dopri5, 1e-7), (Integrator::Rk4, 1e-7)] {
            let r = run(&spec, &p, &init, &settings(integrator));
            let c = r.control.as_ref().unwrap();
            let e = c.energy;
            assert!(
                !r.summary.slack_intervals.is_empty(),
                "{form:?}: no slack phase"
            );
            // The command asked for more than the winch gives (1800 N at the start).
            assert!(
                c.max_winch_accel_mps2 >= 0.5 * (1.0 - 1e-12),
                "{form:?}: never saturated"
            );
            assert!(c.samples.iter().any(|s| s.command_mps > 1.0), "{form:?}");
            let scale = e.thrust_work_j.abs()
                + e.kinetic_change_j.abs()
                + e.elastic_change_j.abs()
                + e.damping_j.abs()
                + e.winch_absorbed_j.abs()
                + e.clamp_j.abs();
            assert!(
                e.residual_j.abs() <= tol * scale,
                "{form:?} {integrator:?}: residual {} of {scale} ({e:?})",
                e.residual_j
            );
            // The winch took energy out (paying out under tension), and only no_compression
            // clamps.
            assert!(e.winch_absorbed_j > 0.0, "{e:?}");
            match form {
                TensionForm::Paper => assert_eq!(e.clamp_j, 0.0),
                _ => assert!(e.clamp_j != 0.0, "{e:?}"),
            }
        }
    }
}

/// A saturated winch keeps its limits: |w| <= v_max and |ẇ| <= a_max at every step end, and
/// between consecutive controller samples the recorded L and w change by no more than the
/// limits allow.
#[test]
fn a_saturated_winch_keeps_its_limits() {
    let p = SystemParams::table1();
    for (v, a) in [(1.0, 0.5), (0.5, 0.2), (2.0, 2.0)] {
        let init = InitialState::stretched(p.initial_length_m, 1.3);
        let mut o = untuned();
        o.winch.max_speed_mps = v;
        o.winch.max_accel_mps2 = a;
        let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), o);
        let r = run(&spec, &p, &init, &settings(Integrator::Dopri5));
        let c = r.control.unwrap();
        assert!(
            c.max_payout_rate_mps <= v * (1.0 + 1e-9),
            "{v}: {}",
            c.max_payout_rate_mps
        );
        // The acceleration limit is reached in every case, the speed limit in the slow one.
        assert!(
            c.max_winch_accel_mps2 >= a * (1.0 - 1e-12),
            "{a}: never saturated"
        );
        if v == 0.5 {
            assert!(
                c.max_payout_rate_mps >= v * (1.0 - 1e-9),
                "{v}: never at its speed"
            );
        }
        assert!(
            c.max_winch_accel_mps2 <= a * (1.0 + 1e-12),
            "{a}: {}",
            c.max_winch_accel_mps2
        );
        assert!(
            c.samples.iter().any(|s| s.command_mps.abs() > v),
            "no command beyond the limit"
        );
        for pair in c.samples.windows(2) {
            let dt = pair[1].time_s - pair[0].time_s;
            let dw = (pair[1].payout_rate_mps - pair[0].payout_rate_mps).abs();
            let dl = (pair[1].length_m - pair[0].length_m).abs();
            assert!(dw <= a * dt * (1.0 + 1e-9), "{pair:?}");
            assert!(dl <= v * dt * (1.0 + 1e-9), "{pair:?}");
        }
    }
}

/// A winch cannot start above its speed limit: an elastic feedforward reference starts by
/// paying out fast enough for the damper to cancel a stretched capture's tension, and the
/// closed loop starts its winch at that rate clamped to ±v_max.
#[test]
fn the_winch_starts_within_its_speed_limit() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let ff = LawSpec::elastic_feedforward(LawSpec::paper_law8(), FeedforwardOptions::default());
    let start_rate = LengthLaw::build(&ff, &p, &init).unwrap().eval(0.0).ldot;
    let v = 1.0;
    assert!(
        start_rate > 2.0 * v,
        "the reference starts at {start_rate} m/s"
    );
    let spec = LawSpec::tension_feedback(ff, untuned());
    let r = run(&spec, &p, &init, &settings(Integrator::Dopri5));
    let c = r.control.unwrap();
    assert_eq!(c.samples[0].payout_rate_mps, v);
    assert!(
        c.max_payout_rate_mps <= v * (1.0 + 1e-9),
        "{}",
        c.max_payout_rate_mps
    );
}

/// The noise is a function of (seed, sample) alone: the same seed gives the same noise and the
/// same result (also on two threads at once), another seed other noise; each measured tension
/// is T (1 + bias) + σ_T n_k with n_k draw 2k of the seed's stream.
#[test]
fn noise_is_reproducible_from_the_seed() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.15);
    let mut o = untuned();
    o.sensors.tension_bias = 0.05;
    o.sensors.range_noise_m = Some(0.01);
    let spec = |seed: u64| {
        let mut o = o.clone();
        o.seed = seed;
        LawSpec::tension_feedback(LawSpec::paper_law8(), o)
    };
    let set = settings(Integrator::Rk4);
    let a = run(&spec(7), &p, &init, &set);
    let b = run(&spec(7), &p, &init, &set);
    assert_eq!(a, b);
    let (t1, t2) = std::thread::scope(|s| {
        let h1 = s.spawn(|| run(&spec(7), &p, &init, &set));
        let h2 = s.spawn(|| run(&spec(7), &p, &init, &set));
        (h1.join().unwrap(), h2.join().unwrap())
    });
    assert_eq!(t1, a);
    assert_eq!(t2, a);
    let other = run(&spec(8), &p, &init, &set);
    assert_ne!(other.control, a.control);
    let stream = NoiseStream::new(7);
    for (k, s) in a.control.as_ref().unwrap().samples.iter().enumerate() {
        let expect = s.tension_n * 1.05 + 2.0 * stream.normal(2 * k as u64);
        assert!(
            (s.measured_tension_n - expect).abs() <= 1e-12 * expect.abs().max(1.0),
            "{s:?}"
        );
        let range = s.measured_range_m.unwrap();
        assert!(range.is_finite());
    }
    // A law given a dispersion sample's stream draws from it instead.
    let law = LengthLaw::build(&spec(7), &p, &init).unwrap();
    let LengthLaw::Feedback(f) = law else {
        panic!("a feedback law")
    };
    let moved = LengthLaw::Feedback(Box::new((*f).with_noise(NoiseStream::for_sample(7, 3))));
    let c = simulate(&p, &moved, &init, &set).unwrap();
    assert_ne!(c.control, a.control);
}

/// The delay: with d samples of delay the correction applied at sample k is the one computed
/// from sample k − d (none before sample d).
#[test]
fn delay_shifts_the_correction_by_whole_samples() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.15);
    let set = settings(Integrator::Rk4);
    for d in [0u32, 1, 3] {
        let o = options(0.002, 0.2, (10.0, 10.0, 0.2), 0.0, d);
        let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), o);
        let law = LengthLaw::build(&spec, &p, &init).unwrap();
        let f = law.as_feedback().unwrap().clone();
        let r = simulate(&p, &law, &init, &set).unwrap();
        let s = &r.control.unwrap().samples;
        for k in 0..12 {
            let ff = s[k].command_mps;
            let r_k = f.reference_eval(s[k].time_s);
            let expect = if k < d as usize {
                0.0
            } else {
                let m = &s[k - d as usize];
                f.correction(s[k].time_s, m.time_s, m.measured_tension_n, m.length_m)
            };
            assert!(
                (ff - f.feedforward(&r_k) - expect).abs() < 1e-12,
                "d {d} k {k}"
            );
        }
    }
}

#[test]
fn bad_inputs_are_named_by_path() {
    let p = SystemParams::table1();
    let init = InitialState::at_rest(20.0);
    let field = |e: SimError| e.field().unwrap().to_string();
    let mut o = untuned();
    o.gains.k_t = -1.0;
    let e = LengthLaw::build(
        &LawSpec::tension_feedback(LawSpec::paper_law8(), o),
        &p,
        &init,
    );
    assert_eq!(field(e.unwrap_err()), "law.gains.k_t");
    let mut o = untuned();
    o.winch.time_constant_s = 1e-6;
    let e = LengthLaw::build(
        &LawSpec::tension_feedback(LawSpec::paper_law8(), o),
        &p,
        &init,
    );
    assert_eq!(field(e.unwrap_err()), "law.winch.time_constant_s");
    let bad_ref = LawSpec::OddCosine {
        coefficients: vec![0.5],
    };
    let e = LengthLaw::build(&LawSpec::tension_feedback(bad_ref, untuned()), &p, &init);
    assert!(field(e.unwrap_err()).starts_with("law.reference.coefficients"));
    // A feedback reference and a feedforward reference's own errors.
    let nested = LawSpec::tension_feedback(
        LawSpec::tension_feedback(LawSpec::paper_law8(), untuned()),
        untuned(),
    );
    let e = LengthLaw::build(&nested, &p, &init).unwrap_err();
    assert_eq!(field(e), "law.reference.family");
    let ff = LawSpec::elastic_feedforward(
        LawSpec::paper_law8(),
        FeedforwardOptions {
            shaping_time_s: Some(-1.0),
            ..Default::default()
        },
    );
    let e = LengthLaw::build(&LawSpec::tension_feedback(ff, untuned()), &p, &init).unwrap_err();
    assert_eq!(field(e), "law.reference.shaping_time_s");
    // The rigid model cannot run a feedback law; RK4 needs steps within the lag's limit.
    let law = LengthLaw::build(
        &LawSpec::tension_feedback(LawSpec::paper_law8(), untuned()),
        &p,
        &init,
    )
    .unwrap();
    let rigid = SimSettings {
        model: Model::Rigid,
        ..SimSettings::default()
    };
    assert_eq!(
        field(simulate(&p, &law, &init, &rigid).unwrap_err()),
        "law.family"
    );
    let coarse = SimSettings {
        integrator: Integrator::Rk4,
        step_s: 0.6,
        ..SimSettings::default()
    };
    assert_eq!(
        field(simulate(&p, &law, &init, &coarse).unwrap_err()),
        "simulation.step_s"
    );
}

/// The JSON form: the issue's config reads, writes back the same, and unknown or misplaced
/// keys are refused.
#[test]
fn the_spec_reads_and_writes_as_documented() {
    let text = r#"{"family":"tension_feedback","reference":{"family":"odd_cosine","coefficients":[1.0]},"gains":{"k_t":0.002,"k_l":0.2},"winch":{"max_speed_mps":1.0,"max_accel_mps2":0.5,"time_constant_s":0.2},"sensors":{"sample_rate_hz":10.0,"delay_samples":1,"tension_bias":0.0,"tension_noise_n":2.0},"seed":3}"#;
    let spec: LawSpec = serde_json::from_str(text).unwrap();
    assert_eq!(spec.family_name(), "tension_feedback");
    assert_eq!(spec.feedback_options().unwrap().seed, 3);
    assert_eq!(serde_json::to_string(&spec).unwrap(), text);
    let extra = text.replace("\"seed\":3", "\"seed\":3,\"coefficients\":[1.0]");
    assert!(serde_json::from_str::<LawSpec>(&extra).is_err());
    let misplaced = r#"{"family":"odd_cosine","coefficients":[1.0],"gains":{"k_t":0.0,"k_l":0.0}}"#;
    let e = serde_json::from_str::<LawSpec>(misplaced)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `gains`"), "{e}");
    let unknown = text.replace("\"k_l\":0.2", "\"k_l\":0.2,\"k_d\":1.0");
    assert!(serde_json::from_str::<LawSpec>(&unknown).is_err());
}

/// The two integrators agree on a feedback run with noise, delay and saturation: the same
/// events (kinds, times within 1e-4 s), the same docking, the same controller record within
/// 1e-5 (the measurements, hence the commands, are drawn from the same stream).
#[test]
fn rk4_and_dormand_prince_agree_on_a_feedback_run() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, 1.3);
    let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), untuned());
    let a = run(&spec, &p, &init, &settings(Integrator::Rk4));
    let b = run(&spec, &p, &init, &settings(Integrator::Dopri5));
    let kinds = |r: &SimResult| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&a), kinds(&b));
    for (x, y) in a.events.iter().zip(&b.events) {
        assert!((x.time_s - y.time_s).abs() < 1e-4, "{x:?} vs {y:?}");
    }
    let (ca, cb) = (a.control.unwrap(), b.control.unwrap());
    assert_eq!(ca.samples.len(), cb.samples.len());
    for (x, y) in ca.samples.iter().zip(&cb.samples) {
        assert!((x.time_s - y.time_s).abs() < 1e-9);
        assert!((x.length_m - y.length_m).abs() < 1e-5, "{x:?} vs {y:?}");
        assert!(
            (x.payout_rate_mps - y.payout_rate_mps).abs() < 1e-5,
            "{x:?} vs {y:?}"
        );
        assert!((x.tension_n - y.tension_n).abs() < 1e-5 * x.tension_n.abs().max(100.0));
    }
}
