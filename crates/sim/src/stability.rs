//! The stability report of a feedback law (docs/feedback.md): the taut mode linearised about
//! the reference at frozen times, stretched to its reference tension (ε₀ = T_ref/EA, ε̇ = 0),
//! x = (δr, δṙ, δL, δw) with δT = (k − q)(δr − (1 + ε₀) δL) + c (δṙ − (1 + ε₀) δw), k = EA/L,
//! c = C/L, q = C w/L², δr̈ = −δT/μ, and the winch
//! δẇ = (δu − δw)/τ under δu = k_T (1 + bias) δT − k_L δL. The sampled loop is discretised
//! exactly (zero-order hold over the sample period, the delay as whole samples plus a
//! fraction by the modified z-transform), so its eigenvalues are those of the sampled system,
//! not of a Padé approximation. Frozen-time margins are a report, not a proof: the loop is
//! time-varying and saturates.

use crate::error::{Result, SimError};
use crate::feedback::FeedbackLaw;
use crate::input::Input;
use crate::params::SystemParams;
use nalgebra::{Complex, DMatrix, Matrix4, RowVector4, Vector4};
use serde::{Deserialize, Serialize};

/// Most whole samples of delay (given plus the extra searched) the report's augmented state
/// holds: its size is 5 + delay.
pub const MAX_REPORT_DELAY_SAMPLES: usize = 200;

/// The linearised taut mode at one frozen time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearisation {
    /// ẋ = A x + B δu for x = (δr, δṙ, δL, δw): the plant and the winch's lag.
    pub a: Matrix4<f64>,
    /// The input column (δu enters δẇ as 1/τ).
    pub b: Vector4<f64>,
    /// The feedback δu = K x.
    pub k: RowVector4<f64>,
}

impl Linearisation {
    /// The continuous closed loop A + B K (no sampling, no delay).
    pub fn closed(&self) -> Matrix4<f64> {
        self.a + self.b * self.k
    }
}

/// How the report is made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct StabilityOptions {
    /// Frozen times: this many, equally spaced inside (0, t_k) (default 49).
    pub times: usize,
    /// Largest extra delay searched (s, default 2).
    pub max_extra_delay_s: f64,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            times: 49,
            max_extra_delay_s: 2.0,
        }
    }
}

/// The sampled loop at one frozen time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FrozenPoint {
    /// The frozen time (s).
    pub time_s: f64,
    /// L_ref there (m).
    pub length_m: f64,
    /// Largest |z| of the sampled loop's eigenvalues (< 1: stable).
    pub spectral_radius: f64,
    /// Least damping ratio −Re λ / |λ| of the equivalent continuous eigenvalues λ = ln z / T_s.
    pub least_damping_ratio: f64,
    /// Largest Re λ (1/s).
    pub largest_real_part_per_s: f64,
    /// Largest extra delay (s) the sampled loop takes before an eigenvalue leaves the unit
    /// circle (0 if it is unstable already; `max_extra_delay_s` if none does within it).
    pub extra_delay_margin_s: f64,
}

/// The stability report over the manoeuvre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StabilityReport {
    /// How the numbers were made, in words.
    pub method: String,
    /// Every frozen time.
    pub points: Vec<FrozenPoint>,
    /// Whether every frozen-time sampled loop is stable.
    pub stable: bool,
    /// The least damping ratio over the points.
    pub least_damping_ratio: f64,
    /// The largest real part over the points (1/s).
    pub largest_real_part_per_s: f64,
    /// The largest extra delay (s) that keeps every frozen-time loop stable.
    pub extra_delay_margin_s: f64,
}

/// The taut mode of `law` on `params` linearised at time `t` about the reference (L = L_ref,
/// w = L̇_ref) stretched to its tension (r = L (1 + ε₀), ṙ = w (1 + ε₀), ε₀ = T_ref/EA), with
/// the gains at `t`.
pub fn linearise(law: &FeedbackLaw, params: &SystemParams, t: f64) -> Linearisation {
    let r = law.reference_eval(t);
    let o = law.options();
    let (k_t, k_l) = o.gains.at(t);
    let ea = params.tether.stiffness_n;
    let strain = if ea > 0.0 {
        law.reference_tension(t) / ea
    } else {
        0.0
    };
    linearise_at(
        params,
        r.l,
        r.ldot,
        strain,
        LoopGains {
            k_t: k_t * (1.0 + o.sensors.tension_bias),
            k_l,
            time_constant_s: o.winch.time_constant_s,
        },
    )
}

/// The loop's constants in the linearisation: the effective tension gain k_T (1 + bias), k_L
/// and the winch's τ (any sign of the gains: a stability boundary may lie at negative ones).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopGains {
    /// k_T (1 + bias) (m/s per N).
    pub k_t: f64,
    /// k_L (1/s).
    pub k_l: f64,
    /// τ (s).
    pub time_constant_s: f64,
}

/// The taut mode of `params` linearised at length `l`, payout rate `w` and strain `strain`
/// (held: ε̇ = 0) with `gains`.
pub fn linearise_at(
    params: &SystemParams,
    l: f64,
    w: f64,
    strain: f64,
    gains: LoopGains,
) -> Linearisation {
    let (ea, cd) = (params.tether.stiffness_n, params.tether.damping_ns);
    let l = l.max(1e-12);
    let (k, c, q) = (ea / l, cd / l, cd * w / (l * l));
    let kappa = k - q;
    let mu = params.reduced_mass();
    let (g, k_l, tau) = (gains.k_t, gains.k_l, gains.time_constant_s);
    let s = 1.0 + strain;
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -kappa / mu, -c / mu, kappa * s / mu, c * s / mu,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, 0.0, -1.0 / tau,
    );
    Linearisation {
        a,
        b: Vector4::new(0.0, 0.0, 0.0, 1.0 / tau),
        k: RowVector4::new(g * kappa, g * c, -g * kappa * s - k_l, -g * c * s),
    }
}

/// The sampled loop's eigenvalues for linearisation `lin`, period `ts` and a delay of
/// `delay_samples` (whole and fractional) samples.
pub fn sampled_eigenvalues(lin: &Linearisation, ts: f64, delay_samples: f64) -> Vec<Complex<f64>> {
    eigenvalues(&sampled_loop(lin, ts, delay_samples))
}

/// Φ(h) = e^{A h} and Γ(h) = ∫₀ʰ e^{A σ} dσ B (Van Loan's block exponential).
fn zoh(lin: &Linearisation, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut m = DMatrix::<f64>::zeros(5, 5);
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = lin.a[(i, j)] * h;
        }
        m[(i, 4)] = lin.b[i] * h;
    }
    let e = m.exp();
    (
        e.view((0, 0), (4, 4)).into_owned(),
        e.view((0, 4), (4, 1)).into_owned(),
    )
}

/// The sampled loop's transition matrix with a total delay of `delay` samples (whole and
/// fractional) over period `ts`: state (x_k, u_{k−1}, …, u_{k−n−1}), n = ⌊delay⌋.
fn sampled_loop(lin: &Linearisation, ts: f64, delay: f64) -> DMatrix<f64> {
    let n = delay.floor() as usize;
    let theta = delay - n as f64;
    let (phi, _) = zoh(lin, ts);
    let (phi_rest, g_late) = zoh(lin, (1.0 - theta) * ts);
    let (_, g_early) = zoh(lin, theta * ts);
    // The input held over the first θ T_s of the interval is u_{k−n−1}, then u_{k−n}.
    let g1 = &phi_rest * &g_early;
    let g0 = g_late;
    let dim = 5 + n;
    let mut m = DMatrix::<f64>::zeros(dim, dim);
    let k = lin.k;
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = phi[(i, j)];
        }
        // u_{k−n−1} is the last stored input.
        m[(i, 4 + n)] += g1[(i, 0)];
        if n == 0 {
            for j in 0..4 {
                m[(i, j)] += g0[(i, 0)] * k[j];
            }
        } else {
            m[(i, 4 + n - 1)] += g0[(i, 0)];
        }
    }
    // u_k = K x_k becomes the first stored input; the others shift.
    for j in 0..4 {
        m[(4, j)] = k[j];
    }
    for s in 1..=n {
        m[(4 + s, 4 + s - 1)] = 1.0;
    }
    m
}

/// Eigenvalues of a square matrix.
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    m.clone().complex_eigenvalues().iter().copied().collect()
}

/// (spectral radius, least damping ratio, largest real part) of the sampled loop's
/// eigenvalues, read as λ = ln z / T_s (eigenvalues at z = 0, deadbeat, count as damped).
fn measures(z: &[Complex<f64>], ts: f64) -> (f64, f64, f64) {
    let mut radius: f64 = 0.0;
    let mut zeta = f64::INFINITY;
    let mut real = f64::NEG_INFINITY;
    for zi in z {
        let r = zi.norm();
        radius = radius.max(r);
        if r < 1e-300 {
            continue;
        }
        let lambda = Complex::new(r.ln(), zi.arg()) / ts;
        real = real.max(lambda.re);
        let n = lambda.norm();
        if n > 0.0 {
            zeta = zeta.min(-lambda.re / n);
        }
    }
    (radius, zeta.min(1.0), real)
}

/// The report for `law` on `params` (the system it runs on): at each frozen time the
/// sampled loop's eigenvalues and the largest extra delay it takes.
///
/// Errors: `law.sensors.delay_samples` when the delay, plus the extra delay searched, exceeds
/// [`MAX_REPORT_DELAY_SAMPLES`].
pub fn stability_report(
    law: &FeedbackLaw,
    params: &SystemParams,
    options: &StabilityOptions,
) -> Result<StabilityReport> {
    let s = &law.options().sensors;
    let ts = s.period_s();
    let d = f64::from(s.delay_samples);
    let extra_max = (options.max_extra_delay_s / ts).max(0.0);
    if d + extra_max + 1.0 > MAX_REPORT_DELAY_SAMPLES as f64 {
        return Err(SimError::invalid(
            Input::Law.field("sensors.delay_samples"),
            d,
            "with the extra delay searched must stay within 200 samples of delay for the \
             stability report (MAX_REPORT_DELAY_SAMPLES)",
        ));
    }
    let tk = law.reference_duration();
    let n = options.times.max(1);
    let points: Vec<FrozenPoint> = (1..=n)
        .map(|j| {
            let t = tk * j as f64 / (n + 1) as f64;
            let lin = linearise(law, params, t);
            let radius_at =
                |extra: f64| measures(&eigenvalues(&sampled_loop(&lin, ts, d + extra)), ts).0;
            let (radius, zeta, real) = measures(&eigenvalues(&sampled_loop(&lin, ts, d)), ts);
            let margin = if radius >= 1.0 {
                0.0
            } else {
                delay_margin(radius_at, extra_max) * ts
            };
            FrozenPoint {
                time_s: t,
                length_m: law.reference_eval(t).l,
                spectral_radius: radius,
                least_damping_ratio: zeta,
                largest_real_part_per_s: real,
                extra_delay_margin_s: margin,
            }
        })
        .collect();
    let fold = |f: fn(&FrozenPoint) -> f64, min: bool| {
        points.iter().map(f).fold(
            if min {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            |a, b| {
                if min {
                    a.min(b)
                } else {
                    a.max(b)
                }
            },
        )
    };
    Ok(StabilityReport {
        method: "taut mode linearised about the reference at frozen times; the sampled loop \
                 discretised exactly (zero-order hold, delay as whole samples plus a fraction \
                 by the modified z-transform); margins by scanning the extra delay in quarter \
                 samples, then bisection"
            .into(),
        stable: points.iter().all(|p| p.spectral_radius < 1.0),
        least_damping_ratio: fold(|p| p.least_damping_ratio, true),
        largest_real_part_per_s: fold(|p| p.largest_real_part_per_s, false),
        extra_delay_margin_s: fold(|p| p.extra_delay_margin_s, true),
        points,
    })
}

/// The least extra delay (in samples, up to `max`) at which `radius_at` reaches 1: a scan in
/// quarter samples to the first unstable point, then bisection to 1e-6 samples.
fn delay_margin(radius_at: impl Fn(f64) -> f64, max: f64) -> f64 {
    let step = 0.25;
    let mut lo = 0.0;
    while lo < max {
        let hi = (lo + step).min(max);
        if radius_at(hi) >= 1.0 {
            let (mut a, mut b) = (lo, hi);
            while b - a > 1e-6 {
                let m = 0.5 * (a + b);
                if radius_at(m) >= 1.0 {
                    b = m;
                } else {
                    a = m;
                }
            }
            return a;
        }
        lo = hi;
    }
    max
}
