//! The feedback law's stability report: the linearisation against finite differences of the
//! closed-loop simulator's right-hand side, the continuous loop's stability boundary against
//! the Routh–Hurwitz conditions of its quartic, and the sampled loop against its limits.
#![allow(clippy::unwrap_used, missing_docs)]

use nalgebra::Complex;
use tether_sim::closed_loop::{cidx, Loop, CLOSED_LEN};
use tether_sim::integrate::System;
use tether_sim::*;

fn law(k_t: f64, k_l: f64, delay: u32) -> FeedbackLaw {
    let o = FeedbackOptions {
        gains: FeedbackGains {
            k_t,
            k_l,
            schedule: Vec::new(),
        },
        winch: WinchDrive {
            max_speed_mps: 1.0,
            max_accel_mps2: 0.5,
            time_constant_s: 0.2,
        },
        sensors: Sensors {
            sample_rate_hz: 10.0,
            delay_samples: delay,
            tension_bias: 0.1,
            tension_noise_n: 0.0,
            range_noise_m: None,
        },
        seed: 0,
    };
    let p = SystemParams::table1();
    let spec = LawSpec::tension_feedback(LawSpec::paper_law8(), o);
    let law = LengthLaw::build(&spec, &p, &InitialState::at_rest(20.0)).unwrap();
    law.as_feedback().unwrap().clone()
}

/// The continuous loop's Jacobian in (δr, δṙ, δL, δw) is the simulator's: central differences
/// of the closed-loop right-hand side (taut mode, the feedback applied continuously from the
/// state) at the reference, at times where the payout rate (and so q = C w / L²) is not zero.
#[test]
fn linearisation_matches_finite_differences_of_the_simulator() {
    let p = SystemParams::table1();
    let f = law(0.002, 0.2, 0);
    for t in [5.0, 12.0, 30.0] {
        let lin = linearise(&f, &p, t);
        let closed = lin.closed();
        let r = f.reference_eval(t);
        let s = 1.0 + f.reference_tension(t) / p.tether.stiffness_n;
        // State from (δr, δṙ, δL, δw) about the stretched reference: x2 = v2 = 0.
        let state = |d: [f64; 4]| {
            let mut y = [0.0; CLOSED_LEN];
            y[cidx::X1] = r.l * s + d[0];
            y[cidx::V1] = r.ldot * s + d[1];
            y[cidx::L] = r.l + d[2];
            y[cidx::W] = r.ldot + d[3];
            y
        };
        let deriv = |d: [f64; 4]| {
            let y = state(d);
            let base = Loop {
                law: &f,
                params: &p,
                correction: 0.0,
                taut: true,
            };
            let tension = base.force(&y).tension;
            let sys = Loop {
                correction: f.correction(t, t, tension * 1.1, y[cidx::L]),
                ..base
            };
            let dy = sys.rhs(t, &r, &y);
            [
                dy[cidx::X1] - dy[cidx::X2],
                dy[cidx::V1] - dy[cidx::V2],
                dy[cidx::L],
                dy[cidx::W],
            ]
        };
        let f0 = deriv([0.0; 4]);
        for j in 0..4 {
            let h = 1e-6;
            let (mut up, mut down) = ([0.0; 4], [0.0; 4]);
            up[j] = h;
            down[j] = -h;
            let (fu, fd) = (deriv(up), deriv(down));
            for i in 0..4 {
                let fdiff = (fu[i] - fd[i]) / (2.0 * h);
                let scale = closed[(i, j)].abs().max(1e-3);
                assert!(
                    (fdiff - closed[(i, j)]).abs() <= 1e-6 * scale,
                    "t {t}: A[{i}][{j}] = {} vs finite difference {fdiff}",
                    closed[(i, j)]
                );
            }
        }
        // Stretched to T_ref, the relative acceleration is the rigid reference's L̈_ref:
        // F/m1 − T_ref/μ with T_ref = μ (F/m1 − L̈_ref), eq. (10).
        assert!((f0[1] - r.lddot).abs() < 1e-9, "{} vs {}", f0[1], r.lddot);
    }
}

/// The continuous loop's characteristic polynomial is the quartic
/// μτ s⁴ + (μ + cτ + gμc) s³ + (μk_L + κτ + c + gμκ) s² + (κ + c k_L) s + κ k_L, g = k_T (1 + bias);
/// Routh–Hurwitz: stable iff every coefficient is positive and
/// H₃ = a₃a₂a₁ − a₄a₁² − a₃²a₀ > 0. For positive gains it is stable; the boundary lies at a
/// negative tension gain, the root of H₃ (a quadratic in g) or of a₃. The eigenvalues cross
/// there.
#[test]
fn stability_boundary_is_the_routh_hurwitz_one() {
    let p = SystemParams::table1();
    let mu = p.reduced_mass();
    for (l, w, k_l, tau) in [
        (20.0, 0.0, 0.2, 0.2),
        (12.0, -0.5, 0.5, 0.05),
        (5.0, -0.3, 0.05, 1.0),
    ] {
        let (kappa, c) = (
            p.tether.stiffness_n / l - p.tether.damping_ns * w / (l * l),
            p.tether.damping_ns / l,
        );
        let coeffs = |g: f64| {
            [
                mu * tau,
                mu + c * tau + g * mu * c,
                mu * k_l + kappa * tau + c + g * mu * kappa,
                kappa + c * k_l,
                kappa * k_l,
            ]
        };
        let hurwitz = |g: f64| {
            let [a4, a3, a2, a1, a0] = coeffs(g);
            a4 > 0.0
                && a3 > 0.0
                && a2 > 0.0
                && a1 > 0.0
                && a0 > 0.0
                && a3 * a2 * a1 - a4 * a1 * a1 - a3 * a3 * a0 > 0.0
        };
        let real = |g: f64| {
            let lin = linearise_at(
                &p,
                l,
                w,
                0.0,
                LoopGains {
                    k_t: g,
                    k_l,
                    time_constant_s: tau,
                },
            );
            lin.closed()
                .complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        // Agreement on a grid of gains, both signs.
        for i in -40..=40 {
            let g = i as f64 * 2.5e-4;
            assert_eq!(
                hurwitz(g),
                real(g) < 0.0,
                "l {l}: g {g}, max Re {}",
                real(g)
            );
        }
        // The boundary: the largest g < 0 where H₃ or a₃ vanishes, in closed form.
        let [_, _, _, a1, a0] = coeffs(0.0);
        let a4 = mu * tau;
        let (p3, q3) = (mu + c * tau, mu * c); // a₃ = p3 + q3 g
        let (p2, q2) = (mu * k_l + kappa * tau + c, mu * kappa); // a₂ = p2 + q2 g
                                                                 // H₃(g) = (p3 + q3 g)(p2 + q2 g) a1 − a4 a1² − (p3 + q3 g)² a0 = A g² + B g + C.
        let qa = q3 * q2 * a1 - q3 * q3 * a0;
        let qb = (p3 * q2 + q3 * p2) * a1 - 2.0 * p3 * q3 * a0;
        let qc = p3 * p2 * a1 - a4 * a1 * a1 - p3 * p3 * a0;
        let disc = qb * qb - 4.0 * qa * qc;
        let mut roots = vec![-p3 / q3, -p2 / q2];
        if disc >= 0.0 {
            roots.push((-qb + disc.sqrt()) / (2.0 * qa));
            roots.push((-qb - disc.sqrt()) / (2.0 * qa));
        }
        let boundary = roots
            .into_iter()
            .filter(|g| *g < 0.0)
            .fold(f64::NEG_INFINITY, f64::max);
        // Bisection on the eigenvalues between an unstable gain and 0.
        let (mut lo, mut hi) = (boundary * 2.0, 0.0);
        assert!(real(lo) >= 0.0 && real(hi) < 0.0);
        for _ in 0..80 {
            let m = 0.5 * (lo + hi);
            if real(m) >= 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        assert!(
            (hi - boundary).abs() <= 1e-8 * boundary.abs(),
            "l {l}: eigenvalue boundary {hi} vs Routh–Hurwitz {boundary}"
        );
    }
}

/// The sampled loop: at a fine sample rate without delay its eigenvalues are e^{λ T_s} of the
/// continuous loop's (plus the held input's at 0); a fractional delay approaching a whole
/// sample gives that whole sample's eigenvalues.
#[test]
fn sampled_loop_has_its_limits() {
    let p = SystemParams::table1();
    let lin = linearise(&law(0.002, 0.2, 0), &p, 12.0);
    let ts = 1e-4;
    let mut continuous: Vec<Complex<f64>> = lin
        .closed()
        .complex_eigenvalues()
        .iter()
        .map(|l| (l * ts).exp())
        .collect();
    let mut sampled = sampled_eigenvalues(&lin, ts, 0.0);
    let key = |z: &Complex<f64>| (z.norm() * 1e9).round() as i64;
    sampled.sort_by_key(key);
    continuous.sort_by_key(key);
    // The extra eigenvalue of the stored (unused at zero delay) input is 0.
    assert!(sampled[0].norm() < 1e-9, "{sampled:?}");
    for (s, c) in sampled[1..].iter().zip(&continuous) {
        // Sampling at 10 kHz moves the loop's eigenvalues by O(T_s) relative to λ T_s.
        assert!((s - c).norm() < 1e-6, "{s} vs {c}");
    }
    let ts = 0.1;
    let radius = |d: f64| {
        sampled_eigenvalues(&lin, ts, d)
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    };
    for d in [1.0, 2.0, 3.0] {
        assert!((radius(d - 1e-9) - radius(d)).abs() < 1e-6, "delay {d}");
    }
}

/// The report of the untuned law (one sample of delay): where the tether is long the
/// frozen-time loops are stable with a margin; near the end (L of a few metres, k = EA/L in
/// the thousands of N/m) the loop gain k_T k outgrows the delay and the report says so. Each
/// point's margin is measured from its own delay: one more sample of delay takes one sample
/// (0.1 s) off it.
#[test]
fn the_report_shows_the_margin_shrinking_with_the_length() {
    let p = SystemParams::table1();
    let opts = StabilityOptions {
        times: 9,
        max_extra_delay_s: 1.0,
    };
    let one = stability_report(&law(0.002, 0.2, 1), &p, &opts).unwrap();
    let two = stability_report(&law(0.002, 0.2, 2), &p, &opts).unwrap();
    for (a, b) in one.points.iter().zip(&two.points) {
        assert_eq!(
            a.spectral_radius < 1.0,
            a.largest_real_part_per_s < 0.0,
            "{a:?}"
        );
        if a.length_m > 10.0 {
            assert!(
                a.spectral_radius < 1.0 && a.extra_delay_margin_s > 0.5,
                "{a:?}"
            );
        }
        if a.extra_delay_margin_s > 0.1 + 1e-5 && a.extra_delay_margin_s < 1.0 - 1e-5 {
            assert!(
                (b.extra_delay_margin_s - (a.extra_delay_margin_s - 0.1)).abs() < 1e-5,
                "{a:?} vs {b:?}"
            );
        }
    }
    let last = one.points.last().unwrap();
    assert!(
        last.length_m < 1.0 && last.spectral_radius > 1.0,
        "{last:?}"
    );
    assert!(!one.stable && one.extra_delay_margin_s == 0.0);
    assert_eq!(
        one.largest_real_part_per_s,
        one.points
            .iter()
            .map(|p| p.largest_real_part_per_s)
            .fold(f64::NEG_INFINITY, f64::max)
    );
}
