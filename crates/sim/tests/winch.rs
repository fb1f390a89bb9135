//! Shaping and winch limits of the elastic feedforward law: the limits hold exactly, the default
//! keys reproduce the plain law, closed-form and piecewise derivatives against central
//! differences, shaping against τ, docking of the paper's cases (29) a–d with reel-speed limits,
//! the landing past t_k, the stretched-start recoil, and invalid options.
#![allow(clippy::unwrap_used, missing_docs)]

use approx::{assert_abs_diff_eq, assert_relative_eq};
use tether_sim::winch::{track, WinchLimits, LIMITER_CELLS};
use tether_sim::*;

/// The paper's cases (29): x1(0) = factor·L0, x2(0) = 0, at rest.
const CASES: [(&str, f64); 4] = [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)];

fn opts(shaping: Option<f64>, speed: Option<f64>, accel: Option<f64>) -> FeedforwardOptions {
    FeedforwardOptions {
        shaping_time_s: shaping,
        max_reel_speed_mps: speed,
        max_reel_accel_mps2: accel,
    }
}

fn build(o: FeedforwardOptions, factor: f64) -> (LengthLaw, InitialState) {
    let p = SystemParams::table1();
    let init = InitialState::stretched(p.initial_length_m, factor);
    let spec = LawSpec::elastic_feedforward(LawSpec::paper_law8(), o);
    (LengthLaw::build(&spec, &p, &init).unwrap(), init)
}

fn ff(law: &LengthLaw) -> &FeedforwardLaw {
    law.as_feedforward().unwrap()
}

fn field_of(e: &SimError) -> String {
    e.field().map(ToString::to_string).unwrap_or_default()
}

fn tight() -> SimSettings {
    SimSettings {
        rtol: 1e-10,
        atol: 1e-12,
        output_step_s: 0.01,
        docking_radius_m: 0.05,
        stop_at: StopAt::Docking,
        ..SimSettings::default()
    }
}

/// Limit combinations exercised: speed only, acceleration only, both, and with shaping.
fn limit_sets() -> Vec<FeedforwardOptions> {
    vec![
        opts(None, Some(5.0), None),
        opts(None, Some(1.0), None),
        opts(None, Some(0.5), None),
        opts(None, None, Some(1.0)),
        opts(None, Some(1.0), Some(2.0)),
        opts(Some(5.0), Some(0.5), Some(0.5)),
    ]
}

#[test]
fn default_keys_reproduce_the_unlimited_law() {
    let p = SystemParams::table1();
    let with_nulls = r#"{"family": "elastic_feedforward",
        "reference": {"family": "odd_cosine", "coefficients": [1.0]},
        "shaping_time_s": null, "max_reel_speed_mps": null, "max_reel_accel_mps2": null}"#;
    let plain = r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}}"#;
    let a: LawSpec = serde_json::from_str(with_nulls).unwrap();
    let b: LawSpec = serde_json::from_str(plain).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.feedforward_options(), Some(FeedforwardOptions::default()));
    // The plain spec serialises without the optional keys (outputs stay as they were).
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        r#"{"family":"elastic_feedforward","reference":{"family":"odd_cosine","coefficients":[1.0]}}"#
    );
    for (_, factor) in CASES {
        let init = InitialState::stretched(p.initial_length_m, factor);
        let law = LengthLaw::build(&a, &p, &init).unwrap();
        let direct = FeedforwardLaw::new(&LawSpec::paper_law8(), &p, &init).unwrap();
        assert_eq!(law, LengthLaw::Feedforward(Box::new(direct.clone())));
        let f = ff(&law);
        assert!(f.winch_report().is_none() && f.winch_profile().is_none());
        assert_eq!(f.duration(), p.duration_s);
        assert_eq!(f.rate_extrema(), f.target_rate_extrema());
        for i in 0..=100 {
            let t = p.duration_s * i as f64 / 100.0;
            assert_eq!(f.eval(t), f.target(t));
        }
    }
    // Options round-trip through JSON.
    let spec =
        LawSpec::elastic_feedforward(LawSpec::paper_law8(), opts(Some(2.0), Some(1.0), Some(0.5)));
    let text = serde_json::to_string(&spec).unwrap();
    assert!(text.contains(r#""max_reel_speed_mps":1.0"#), "{text}");
    assert_eq!(serde_json::from_str::<LawSpec>(&text).unwrap(), spec);
}

#[test]
fn limits_hold_exactly_on_a_dense_grid() {
    // The profile is piecewise quadratic: |L̇| <= v at the nodes implies it everywhere, and
    // |L̈| is the cell's constant. Checked at 400 000 points (and at every node), to rounding
    // (1e-12 relative).
    for o in limit_sets() {
        for (name, factor) in CASES {
            let (law, _) = build(o, factor);
            let f = ff(&law);
            let w = f.winch_report().unwrap();
            let end = f.duration();
            let v = o.max_reel_speed_mps.unwrap_or(f64::INFINITY);
            let a = w.accel_limit_mps2;
            if let Some(given) = o.max_reel_accel_mps2 {
                assert_eq!(a, given);
            }
            let (mut vmax, mut amax) = (0.0_f64, 0.0_f64);
            let n = 400_000;
            for i in 0..=n {
                let t = end * i as f64 / n as f64;
                let e = f.eval(t);
                vmax = vmax.max(e.ldot.abs());
                amax = amax.max(e.lddot.abs());
                assert!(e.l >= -1e-12, "case {name} {o:?}: L = {} at {t}", e.l);
            }
            let h = f.winch_profile().unwrap().cell_width();
            for (i, c) in f.winch_profile().unwrap().cells().iter().enumerate() {
                vmax = vmax.max(c[1].abs());
                // Continuity of L and L̇ across the node (i + 1) h.
                let t1 = (i + 1) as f64 * h;
                if t1 < end {
                    let left = [c[0] + h * (c[1] + 0.5 * c[2] * h), c[1] + c[2] * h];
                    let right = f.eval(t1);
                    assert_abs_diff_eq!(left[0], right.l, epsilon = 1e-12);
                    assert_abs_diff_eq!(left[1], right.ldot, epsilon = 1e-12);
                }
            }
            assert!(
                vmax <= v * (1.0 + 1e-12),
                "case {name} {o:?}: |L̇| {vmax} > {v}"
            );
            assert!(
                amax <= a * (1.0 + 1e-12),
                "case {name} {o:?}: |L̈| {amax} > {a}"
            );
            // The report's extrema are exact: the dense maxima cannot exceed them, and the
            // node maxima reach them.
            let ex = f.rate_extrema();
            assert!(vmax <= ex.max_payout_mps.max(ex.max_reel_in_mps) * (1.0 + 1e-12));
            assert_relative_eq!(
                vmax,
                ex.max_payout_mps.max(ex.max_reel_in_mps),
                max_relative = 1e-12
            );
            assert!(amax <= ex.max_accel_mps2 * (1.0 + 1e-12));
            // Starts at L0; at rest when an acceleration limit is given.
            assert_relative_eq!(f.eval(0.0).l, 20.0, max_relative = 1e-15);
            if o.max_reel_accel_mps2.is_some() {
                assert_eq!(f.eval(0.0).ldot, 0.0);
            }
            // Ends at L = 0, with the winch stopped after.
            assert_abs_diff_eq!(f.eval(end - 1e-9).l, 0.0, epsilon = 1e-8);
            assert_eq!(f.eval(end + 1.0), LawEval::default());
            assert_eq!(law.duration(), end);
            assert_eq!(w.end_time_s, end);
            assert_abs_diff_eq!(w.overrun_s, end - 50.0, epsilon = 1e-12);
        }
    }
}

#[test]
fn limited_derivatives_match_central_differences() {
    // Inside a cell L is a quadratic, so central differences with δ = h/4 are exact up to
    // rounding, ≈ 1e-16·|L|/δ ≈ 4e-12 for L ≈ 26 m and δ = 0.6 ms: tolerance 1e-9.
    for o in limit_sets() {
        for (_, factor) in CASES {
            let (law, _) = build(o, factor);
            let f = ff(&law);
            let prof = f.winch_profile().unwrap();
            let h = prof.cell_width();
            let d = h / 4.0;
            let cells = prof.cells().len();
            for k in (0..cells - 1).step_by(97) {
                let t = (k as f64 + 0.5) * h;
                let (a, e, b) = (f.eval(t - d), f.eval(t), f.eval(t + d));
                assert_abs_diff_eq!(e.ldot, (b.l - a.l) / (2.0 * d), epsilon = 1e-9);
                assert_abs_diff_eq!(e.lddot, (b.ldot - a.ldot) / (2.0 * d), epsilon = 1e-9);
                assert_eq!(e.jerk, 0.0);
            }
        }
    }
}

#[test]
fn shaped_law_is_closed_form_and_joins_the_periodic_solution() {
    // ε_c = ε_p + (ε0 − ε_p(0)) φ(t/τ): at t = 0 the capture strain with the periodic part's own
    // rate and acceleration (φ'(0) = φ''(0) = 0); from t = τ on the periodic solution, on which
    // EA ε + C ε̇ = T_ref exactly. Derivatives against central differences (h = 1e-4 s: the
    // truncation h²/6·|f'''| is below 1e-7 for τ >= 2 s) away from t = τ, where the jerk jumps.
    let p = SystemParams::table1();
    let (ea, c) = (p.tether.stiffness_n, p.tether.damping_ns);
    for tau in [2.0, 5.0, 20.0] {
        for (name, factor) in CASES {
            let (law, _) = build(opts(Some(tau), None, None), factor);
            let f = ff(&law);
            let (plain, _) = build(FeedforwardOptions::default(), factor);
            let pl = ff(&plain);
            assert_eq!(f.length_jump(), 0.0);
            assert_relative_eq!(f.eval(0.0).l, 20.0, max_relative = 1e-15);
            let s0 = f.strain(0.0);
            assert_relative_eq!(s0.strain, factor - 1.0, epsilon = 1e-14);
            // The plain law is ε_p + A e^{−λt} and the shaped one ε_p + A φ(t/τ), so at t = τ
            // their difference gives A, and at t = 0 the shaped rate and acceleration are the
            // periodic part's: ε̇_c(0) = ε̇(0) + λA, ε̈_c(0) = ε̈(0) − λ²A (φ'(0) = φ''(0) = 0).
            // (Recovering A multiplies rounding by e^{λτ}: 1.8e3 at τ = 5 s, so only τ <= 5 s.)
            if tau <= 5.0 {
                let lambda = ea / c;
                let amp = (pl.strain(tau).strain - f.strain(tau).strain) * (lambda * tau).exp();
                let p0 = pl.strain(0.0);
                assert_abs_diff_eq!(s0.rate, p0.rate + lambda * amp, epsilon = 1e-10);
                assert_abs_diff_eq!(s0.accel, p0.accel - lambda * lambda * amp, epsilon = 1e-10);
            }
            for i in 0..=400 {
                let t = p.duration_s * i as f64 / 400.0;
                let s = f.strain(t);
                if t >= tau {
                    // Exact: the residual is rounding of terms of at most ≈ 100 N.
                    let residual = ea * s.strain + c * s.rate - f.reference_tension(t);
                    assert_abs_diff_eq!(residual, 0.0, epsilon = 1e-9 * 100.0);
                }
                let h = 1e-4;
                if t > h && t < p.duration_s - h && (t - tau).abs() > 2.0 * h {
                    let (a, e, b) = (f.eval(t - h), f.eval(t), f.eval(t + h));
                    assert_abs_diff_eq!(e.ldot, (b.l - a.l) / (2.0 * h), epsilon = 1e-6);
                    assert_abs_diff_eq!(e.lddot, (b.ldot - a.ldot) / (2.0 * h), epsilon = 1e-6);
                    assert_abs_diff_eq!(e.jerk, (b.lddot - a.lddot) / (2.0 * h), epsilon = 1e-6);
                    let (sa, sb) = (f.strain(t - h), f.strain(t + h));
                    // ε''' <= (ε0 − ε_p(0))·60/τ³ ≈ 1 s⁻³ for τ = 2 s: truncation 2e-9.
                    assert_abs_diff_eq!(
                        s.rate,
                        (sb.strain - sa.strain) / (2.0 * h),
                        epsilon = 1e-8
                    );
                    assert_abs_diff_eq!(s.accel, (sb.rate - sa.rate) / (2.0 * h), epsilon = 1e-8);
                }
            }
            // C² at t = τ: L̈ is continuous there (the jerk may jump).
            let (l, r) = (f.eval(tau - 1e-9), f.eval(tau + 1e-9));
            assert_abs_diff_eq!(l.ldot, r.ldot, epsilon = 1e-9);
            assert_abs_diff_eq!(l.lddot, r.lddot, epsilon = 1e-7);
            // Past τ the shaped and the plain law differ only by the plain law's exponential
            // transient, (ε0 − ε_p(0)) e^{−EA t/C}: below 1e-12 relative after 40 time constants.
            if tau >= 20.0 {
                let t = 45.0;
                assert_relative_eq!(f.strain(t).strain, pl.strain(t).strain, epsilon = 1e-12);
            }
            assert!(f.min_strain().0 > -1.0, "case {name}");
        }
    }
}

#[test]
fn shaping_lowers_peak_speeds_monotonically_in_tau() {
    // The blend's rate is (ε0 − ε_p(0)) φ'(t/τ)/τ, so the transient's share of L̇ falls like 1/τ
    // and of L̈ like 1/τ²: the stretched starts' peak pay-out and every case's peak |L̈| drop
    // with τ (the pay-out to 0 once the reel-in of l_ref dominates).
    let taus = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0];
    for (name, factor) in CASES {
        let ex: Vec<RateExtrema> = taus
            .iter()
            .map(|&t| ff(&build(opts(Some(t), None, None), factor).0).target_rate_extrema())
            .collect();
        for w in ex.windows(2) {
            assert!(
                w[1].max_accel_mps2 < w[0].max_accel_mps2,
                "case {name}: |L̈| {} -> {}",
                w[0].max_accel_mps2,
                w[1].max_accel_mps2
            );
            if factor > 1.0 {
                assert!(
                    w[1].max_payout_mps < w[0].max_payout_mps || w[1].max_payout_mps < 1e-12,
                    "case {name}: pay-out {} -> {}",
                    w[0].max_payout_mps,
                    w[1].max_payout_mps
                );
            }
        }
        if factor > 1.0 {
            // Case d with τ = 10 s pays out under 1 m/s instead of 6.55 m/s.
            let plain = ff(&build(FeedforwardOptions::default(), factor).0).rate_extrema();
            assert!(
                ex[4].max_payout_mps < plain.max_payout_mps / 4.0,
                "case {name}"
            );
        }
    }
}

#[test]
fn paper_cases_dock_with_reel_speed_limits() {
    // Table 1, F = 100 N, reference law (8), 5 cm docking radius: with reel-speed limits of 5,
    // 2 and 1 m/s (acceleration limited only by the derived bound) every case docks without
    // collision under both tension forms, at under 0.1 m/s.
    let p = SystemParams::table1();
    for v in [5.0, 2.0, 1.0] {
        for (name, factor) in CASES {
            let (law, init) = build(opts(None, Some(v), None), factor);
            let w = ff(&law).winch_report().unwrap().clone();
            assert!(
                w.max_payout_mps <= v * (1.0 + 1e-12) && w.max_reel_in_mps <= v * (1.0 + 1e-12)
            );
            for form in [TensionForm::Paper, TensionForm::NoCompression] {
                let r = simulate(&p.with_tension(form), &law, &init, &tight()).unwrap();
                let s = &r.summary;
                assert!(
                    !s.collided,
                    "case {name} v = {v} {form:?}: collided at {:?}",
                    s.first_collision_s
                );
                assert_eq!(s.end_reason, EndReason::Docking, "case {name} v = {v}");
                let dock = s.docking.unwrap();
                assert!(
                    dock.relative_speed_mps < 0.1,
                    "case {name} v = {v} {form:?}: docking at {}",
                    dock.relative_speed_mps
                );
            }
        }
    }
}

#[test]
fn inactive_limiter_tracks_the_reference_tension() {
    // Case a: the target needs at most 0.62 m/s and 0.66 m/s², so a 5 m/s limit never binds;
    // the commanded length is then the target's piecewise-quadratic tracking on 2.5 ms cells,
    // within 1e-7 m, and the tension follows T_ref to 1e-5 relative (measured 1.1e-6: the
    // cells' rate error times C/L).
    let p = SystemParams::table1();
    let (law, init) = build(opts(None, Some(5.0), None), 1.0);
    let f = ff(&law);
    let w = f.winch_report().unwrap();
    assert!(!w.limiter_active && w.active_time_s == 0.0 && w.active_intervals.is_empty());
    assert!(w.max_deviation_m < 1e-7, "{}", w.max_deviation_m);
    let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &tight()).unwrap();
    let td = r.summary.docking.unwrap().time_s;
    let tmax = (0..=1000)
        .map(|i| f.reference_tension(50.0 * i as f64 / 1000.0))
        .fold(0.0, f64::max);
    let dt = r
        .trajectory
        .iter()
        .filter(|s| s.time_s < td - 0.5)
        .map(|s| (s.tension_n - f.reference_tension(s.time_s)).abs())
        .fold(0.0, f64::max);
    assert!(dt / tmax < 1e-5, "{:e}", dt / tmax);
}

#[test]
fn limiter_settles_onto_a_feasible_target_without_overshoot() {
    // A target 10 (1 + cos(πt/20)) m (at most 1.57 m/s and 0.25 m/s²) from starts 1–2 m off
    // it: the limits are feasible for the target but not for the initial error, so the limiter
    // clips at first; after the last clipped cell the error keeps its sign and shrinks.
    let w = std::f64::consts::PI / 20.0;
    let target = |t: f64| LawEval {
        l: 10.0 * (1.0 + (w * t).cos()),
        ldot: -10.0 * w * (w * t).sin(),
        lddot: -10.0 * w * w * (w * t).cos(),
        jerk: 10.0 * w * w * w * (w * t).sin(),
    };
    for (l0, v, a) in [(22.0, 2.0, 0.5), (18.0, 2.0, 0.5), (21.0, 2.0, 1.0)] {
        let lim = WinchLimits {
            max_reel_speed_mps: Some(v),
            max_reel_accel_mps2: Some(a),
        };
        let (prof, rep) = track(target, l0, 20.0, &lim, 10.0 * w * w, f64::INFINITY).unwrap();
        assert!(rep.limiter_active);
        let t_last = rep.active_intervals.last().unwrap()[1];
        assert!(t_last < 20.0);
        let h = prof.cell_width();
        let mut prev: Option<f64> = None;
        for (i, c) in prof.cells().iter().enumerate() {
            let t = i as f64 * h;
            if t < t_last || t > 20.0 {
                continue;
            }
            let e = c[0] - target(t).l;
            if let Some(pe) = prev {
                // Monotone to rounding and the target's O(h³) trapezoid drift (1e-9 m).
                assert!(
                    e.abs() <= pe.abs() + 1e-9,
                    "l0 {l0}: |e| grows at {t}: {pe} -> {e}"
                );
                if pe.abs() > 1e-6 {
                    assert_eq!(e.signum(), pe.signum(), "l0 {l0}: overshoot at {t}");
                }
            }
            prev = Some(e);
        }
        // Settled: the error at the end is negligible.
        assert!(prev.unwrap().abs() < 1e-6, "l0 {l0}: {prev:?}");
        assert_eq!(rep.cells, prof.cells().len());
        assert!(rep.cells >= LIMITER_CELLS);
    }
}

#[test]
fn lagging_law_lands_past_tk() {
    // At 0.5 m/s the reel-in of cases c and d lags (their targets need 0.71 and 0.80 m/s), so
    // L(t_k) > 0: the law keeps reeling in past t_k and lands along L̇ = −min(v, √(2 b_l L))
    // with b_l = max(L̈*(t_k), L̇(t_k)²/(2 L(t_k))): the reference's own end deceleration
    // d0 ω²/2/(1 + ε), or the one that stops from the state at t_k if that is larger. Its
    // duration is when L reaches 0. Simulation runs on to docking after t_k.
    let p = SystemParams::table1();
    for factor in [1.15, 1.3] {
        let (law, init) = build(opts(None, Some(0.5), None), factor);
        let f = ff(&law);
        let w = f.winch_report().unwrap();
        assert!(
            w.length_at_target_end_m > 0.5,
            "{}",
            w.length_at_target_end_m
        );
        assert!(w.end_time_s > 50.0 && w.overrun_s > 1.0);
        assert_relative_eq!(
            f.eval(50.0).l,
            w.length_at_target_end_m,
            max_relative = 1e-12
        );
        let target_end = f.target(50.0).lddot;
        let at_tk = f.eval(50.0);
        let stop = at_tk.ldot * at_tk.ldot / (2.0 * at_tk.l);
        assert_relative_eq!(
            w.landing_decel_mps2,
            target_end.max(stop),
            max_relative = 1e-12
        );
        let d0 = factor * 20.0;
        let omega = std::f64::consts::PI / 50.0;
        assert_relative_eq!(
            target_end,
            d0 * omega * omega / 2.0 / (1.0 + f.strain(50.0).strain),
            max_relative = 1e-9
        );
        // On the landing curve: reeling in, no faster than the curve allows (to one cell's
        // lag of the discrete rule: b_l·h).
        let h = f.winch_profile().unwrap().cell_width();
        for i in 0..=2000 {
            let t = 50.0 + (w.end_time_s - 50.0) * i as f64 / 2000.0;
            let e = f.eval(t);
            assert!(e.ldot <= 1e-12, "reels out at {t}");
            let curve = (2.0 * w.landing_decel_mps2 * e.l.max(0.0)).sqrt().min(0.5);
            assert!(-e.ldot <= curve + 2.0 * w.landing_decel_mps2 * h + 1e-12);
        }
        assert_abs_diff_eq!(f.eval(w.end_time_s).l, 0.0);
        let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &tight()).unwrap();
        let dock = r.summary.docking.unwrap();
        assert!(dock.time_s > 50.0 && dock.time_s < w.end_time_s);
        assert!(dock.relative_speed_mps < 0.1, "{}", dock.relative_speed_mps);
    }
}

#[test]
fn slow_winch_on_a_stretched_start_lets_the_tether_fling_the_bodies_together() {
    // Case d stores EA·ε0 = 1800 N at capture. The plain law cancels it at once by paying out at
    // 6.55 m/s (C ε̇ = −EA ε0 + T_ref); a winch limited to v leaves T(0) = EA ε0 − C v (1 + ε0)/L0
    // exactly, and the recoil throws the bodies together. Once the tether is slack only the
    // thrust decelerates them, at F/m1, so closing at speed u from separation d they must
    // collide if u² > 2 (F/m1) d. At 0.5 m/s under no_compression that is what happens.
    let p = SystemParams::table1();
    for v in [1.0, 0.5] {
        let (law, init) = build(opts(None, Some(v), None), 1.3);
        let r = simulate(
            &p.with_tension(TensionForm::NoCompression),
            &law,
            &init,
            &tight(),
        )
        .unwrap();
        let t0 = r.trajectory[0].tension_n;
        let closed = p.tether.stiffness_n * 0.3 - p.tether.damping_ns * v * 1.3 / 20.0;
        assert_relative_eq!(t0, closed, max_relative = 1e-12);
        let slack = r
            .events
            .iter()
            .find(|e| e.kind == EventKind::Slack)
            .unwrap();
        let reach = slack.relative_speed_mps.powi(2) / (2.0 * p.thrust_n / p.tug_mass_kg);
        if v == 0.5 {
            assert!(
                reach > slack.separation_m,
                "{reach} vs {}",
                slack.separation_m
            );
            // Slack from then on, d̈ = F/m1 exactly: d = d_s − u τ + (F/m1) τ²/2 reaches 0 at
            // τ = (u − √(u² − 2 (F/m1) d_s))/(F/m1), with closing speed √(u² − 2 (F/m1) d_s).
            let (u, ds, g) = (
                slack.relative_speed_mps,
                slack.separation_m,
                p.thrust_n / p.tug_mass_kg,
            );
            let root = (u * u - 2.0 * g * ds).sqrt();
            let hit = r
                .events
                .iter()
                .find(|e| e.kind == EventKind::Collision)
                .unwrap();
            assert!(r
                .events
                .iter()
                .all(|e| e.kind != EventKind::Taut || e.time_s > hit.time_s));
            // Dormand–Prince at rtol 1e-10 over 13 s of coasting: 1e-6 s and 1e-6 m/s.
            assert_abs_diff_eq!(hit.time_s, slack.time_s + (u - root) / g, epsilon = 1e-6);
            assert_abs_diff_eq!(hit.relative_speed_mps, root, epsilon = 1e-6);
        } else {
            assert!(!r.summary.collided);
        }
    }
}

#[test]
fn zero_damping_limited_law_starts_at_l0_without_a_jump() {
    // With C = 0 the plain law jumps at capture (length_jump ≠ 0); the limited law starts at L0
    // and reaches the jumped target within the limits instead, and still docks.
    let p = SystemParams {
        tether: tether_sim::Tether {
            damping_ns: 0.0,
            ..tether_sim::Tether::default()
        },
        ..SystemParams::table1()
    };
    for factor in [0.85, 1.3] {
        let init = InitialState::stretched(p.initial_length_m, factor);
        let spec =
            LawSpec::elastic_feedforward(LawSpec::paper_law8(), opts(None, Some(2.0), Some(2.0)));
        let law = LengthLaw::build(&spec, &p, &init).unwrap();
        let f = ff(&law);
        let plain = FeedforwardLaw::new(&LawSpec::paper_law8(), &p, &init).unwrap();
        assert!(plain.length_jump().abs() > 1.0);
        assert_eq!(f.length_jump(), 0.0);
        assert_relative_eq!(f.eval(0.0).l, 20.0, max_relative = 1e-15);
        assert_eq!(f.eval(0.0).ldot, 0.0);
        let w = f.winch_report().unwrap();
        assert!(
            w.max_payout_mps <= 2.0 * (1.0 + 1e-12) && w.max_reel_in_mps <= 2.0 * (1.0 + 1e-12)
        );
        assert!(w.max_accel_mps2 <= 2.0 * (1.0 + 1e-12));
        let r = simulate(&p.with_tension(TensionForm::Paper), &law, &init, &tight()).unwrap();
        assert_eq!(r.summary.end_reason, EndReason::Docking, "factor {factor}");
    }
}

#[test]
fn invalid_options_name_the_field() {
    let p = SystemParams::table1();
    let init = InitialState::stretched(20.0, 1.3);
    for key in [
        "shaping_time_s",
        "max_reel_speed_mps",
        "max_reel_accel_mps2",
    ] {
        for bad in ["-1", "0", "1e400"] {
            let text = format!(
                r#"{{"family": "elastic_feedforward", "reference": {{"family": "odd_cosine", "coefficients": [1.0]}}, "{key}": {bad}}}"#
            );
            let Ok(spec) = serde_json::from_str::<LawSpec>(&text) else {
                // 1e400 is not a valid f64 for serde_json: rejected at parse time.
                assert_eq!(bad, "1e400");
                continue;
            };
            let e = LengthLaw::build(&spec, &p, &init).unwrap_err();
            assert_eq!(field_of(&e), format!("law.{key}"));
            if bad == "-1" {
                assert_eq!(
                    e.to_string(),
                    format!("law.{key}: must be finite and > 0, got -1")
                );
            }
        }
        let nan = FeedforwardOptions {
            shaping_time_s: (key == "shaping_time_s").then_some(f64::NAN),
            max_reel_speed_mps: (key == "max_reel_speed_mps").then_some(f64::INFINITY),
            max_reel_accel_mps2: (key == "max_reel_accel_mps2").then_some(f64::NAN),
        };
        let e = FeedforwardLaw::with_options(&LawSpec::paper_law8(), &nan, &p, &init).unwrap_err();
        assert_eq!(field_of(&e), format!("law.{key}"));
    }
    // Unknown keys and misspellings are rejected.
    for bad in [
        r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}, "max_reel_speed": 1}"#,
        r#"{"family": "odd_cosine", "coefficients": [1.0], "max_reel_speed_mps": 1}"#,
    ] {
        assert!(serde_json::from_str::<LawSpec>(bad).is_err(), "{bad}");
    }
    // A speed limit too small to reel the tether in within 10 durations past t_k.
    let e = LengthLaw::build(
        &LawSpec::elastic_feedforward(LawSpec::paper_law8(), opts(None, Some(0.01), None)),
        &p,
        &init,
    )
    .unwrap_err();
    assert_eq!(field_of(&e), "law.max_reel_speed_mps");
    assert!(e.to_string().contains("too small"), "{e}");
    // The generic limiter names its own inputs.
    let t = |_t: f64| LawEval::default();
    let lim = WinchLimits {
        max_reel_speed_mps: Some(-2.0),
        max_reel_accel_mps2: None,
    };
    let e = track(t, 1.0, 1.0, &lim, 1.0, 1.0).unwrap_err();
    assert_eq!(field_of(&e), "max_reel_speed_mps");
    let ok = WinchLimits {
        max_reel_speed_mps: Some(1.0),
        max_reel_accel_mps2: None,
    };
    assert_eq!(
        field_of(&track(t, 1.0, 1.0, &ok, 0.0, 1.0).unwrap_err()),
        "landing_decel"
    );
}
