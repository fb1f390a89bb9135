//! The reference bare loop of the simulation benchmarks (docs/performance.md, "Simulation"):
//! shared by `benches/simulate.rs` and `examples/fig4d_rk4.rs` (which counts its instructions).

use tether_sim::SystemParams;

/// The bare loop: classic RK4 at a fixed step `h` of eqs. (24)–(28) (paper tension form) under
/// law (8), L = L0/2 (1 + cos ωt), evaluated directly at each stage time; `n` steps from the
/// Fig. 4d start. No events, no extremes, no work quadratures. Returns the final state.
pub fn bare_rk4(p: &SystemParams, x1_0: f64, h: f64, n: u64) -> [f64; 4] {
    let (m1, m2) = (p.tug_mass_kg, p.debris_mass_kg);
    let (ea, c, f) = (p.tether.stiffness_n, p.tether.damping_ns, p.thrust_n);
    let half_l0 = 0.5 * p.initial_length_m;
    let w = std::f64::consts::PI / p.duration_s;
    let law = |t: f64| {
        let (s, co) = (w * t).sin_cos();
        (half_l0 * (1.0 + co), -half_l0 * w * s)
    };
    let rhs = |y: &[f64; 4], (l, ldot): (f64, f64)| -> [f64; 4] {
        let d = y[0] - y[1];
        let ad = d.abs();
        let strain = ad / l - 1.0;
        let dd = d.signum() * (y[2] - y[3]);
        let rate = (dd - ldot * (1.0 + strain)) / l;
        let tension = if ad > l { ea * strain + c * rate } else { 0.0 };
        let pull = if d >= 0.0 { tension } else { -tension };
        [y[2], y[3], (f - pull) / m1, pull / m2]
    };
    let add = |y: &[f64; 4], k: &[f64; 4], a: f64| -> [f64; 4] {
        [
            y[0] + a * k[0],
            y[1] + a * k[1],
            y[2] + a * k[2],
            y[3] + a * k[3],
        ]
    };
    let mut y = [x1_0, 0.0, 0.0, 0.0];
    let mut t = 0.0;
    let mut u0 = law(0.0);
    for i in 1..=n {
        let (uh, u1) = (law(t + 0.5 * h), law(t + h));
        let k1 = rhs(&y, u0);
        let k2 = rhs(&add(&y, &k1, 0.5 * h), uh);
        let k3 = rhs(&add(&y, &k2, 0.5 * h), uh);
        let k4 = rhs(&add(&y, &k3, h), u1);
        for j in 0..4 {
            y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        t = i as f64 * h;
        u0 = u1;
    }
    y
}
