//! The elastic feedforward length law: command the unstretched length L(t) so that the
//! viscoelastic tether reproduces the tension of a rigid reference.
//!
//! The reference is a cosine-series law l_ref(t) scaled to start at the captured separation
//! d0 = x1(0) − x2(0) (so l_ref(0) = d0, l_ref(t_k) = 0, zero end rates). Its rigid tension,
//! eq. (10), is T_ref(t) = M (F/m1 − l̈_ref(t)) = Σ_k q_k cos kωt. With the strain
//! ε = l/L − 1 of eq. (27), the taut tension EA ε + C ε̇ equals T_ref when
//!
//! ```text
//! EA ε + C ε̇ = T_ref(t),   ε(0) = ε0 = d0/L0 − 1,
//! ```
//!
//! solved in closed form: ε(t) = ε_p(t) + (ε0 − ε_p(0)) e^{−EA t / C} with the periodic part
//! ε_p(t) = q0/EA + Σ_{k≥1} q_k (EA cos kωt + C kω sin kωt) / (EA² + C² k² ω²). The commanded
//! length is L = l_ref/(1 + ε); L̇, L̈ and the jerk follow from the exact derivatives of l_ref
//! and ε (no numerical differentiation). If the bodies start on the reference (d = l_ref,
//! ḋ = 0) the viscoelastic model then follows the rigid reference exactly. See docs/elastic.md.

use crate::error::{Result, SimError};
use crate::law::{LawEval, LawSpec, SeriesLaw};
use crate::params::SystemParams;
use crate::simulate::InitialState;

/// Intervals of the uniform grid over [0, t_k] on which the strain's lower bound and the rate
/// extrema are checked.
pub const GRID_INTERVALS: usize = 4000;
/// Intervals of the extra uniform grid over the start transient [0, min(t_k, 20 C/EA)].
pub const TRANSIENT_GRID_INTERVALS: usize = 1000;
/// Length of the transient grid, in time constants C/EA.
pub const TRANSIENT_GRID_TIME_CONSTANTS: f64 = 20.0;

/// The strain of the feedforward law and its first three time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StrainEval {
    /// ε.
    pub strain: f64,
    /// ε̇ (1/s).
    pub rate: f64,
    /// ε̈ (1/s²).
    pub accel: f64,
    /// d³ε/dt³ (1/s³).
    pub jerk: f64,
}

/// Largest winch speeds and acceleration of a feedforward law over [0, t_k], found on a grid:
/// the union of [`GRID_INTERVALS`] equal intervals over [0, t_k] and
/// [`TRANSIENT_GRID_INTERVALS`] equal intervals over [0, min(t_k, 20 C/EA)] (the start
/// transient), both ends included. An extremum between grid points may be missed by
/// O(h²·|L⃛'|), h the local spacing. With C = 0 the jump at t = 0 is not a rate: see
/// [`FeedforwardLaw::length_jump`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RateExtrema {
    /// Largest pay-out speed max(0, max L̇) (m/s).
    pub max_payout_mps: f64,
    /// When it occurs (s).
    pub max_payout_time_s: f64,
    /// Largest reel-in speed max(0, max −L̇) (m/s).
    pub max_reel_in_mps: f64,
    /// When it occurs (s).
    pub max_reel_in_time_s: f64,
    /// Largest |L̈| (m/s²).
    pub max_accel_mps2: f64,
    /// When it occurs (s).
    pub max_accel_time_s: f64,
    /// Number of grid points evaluated.
    pub grid_points: usize,
}

/// The elastic feedforward law for one system, capture state and rigid reference.
///
/// ```
/// use tether_sim::*;
/// let p = SystemParams::table1();
/// let init = InitialState::stretched(p.initial_length_m, 1.3); // case (29d)
/// let ff = FeedforwardLaw::new(&LawSpec::paper_law8(), &p, &init)?;
/// approx::assert_relative_eq!(ff.eval(0.0).l, 20.0, max_relative = 1e-12); // L(0) = L0
/// assert!(ff.eval(0.0).ldot > 0.0); // a stretched start pays out at first
/// # Ok::<(), SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeedforwardLaw {
    reference: SeriesLaw,
    params: SystemParams,
    /// Captured separation d0 (m).
    d0: f64,
    /// Initial strain ε0 = d0/L0 − 1.
    eps0: f64,
    /// T_ref = Σ q_k cos kωt (N).
    q: Vec<f64>,
    /// ε_p = Σ α_k cos kωt + β_k sin kωt.
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// Amplitude ε0 − ε_p(0) of the transient (0 when C = 0).
    amp: f64,
    /// Decay rate EA/C (1/s); unused when C = 0.
    lambda: f64,
    /// L(0+) − L0 (m): nonzero only when C = 0.
    jump: f64,
    extrema: RateExtrema,
    /// Smallest ε on the grid, and its time.
    min_strain: (f64, f64),
}

/// Config path of a [`SystemParams`] field (EA and C sit under `system.tether`).
pub(crate) fn system_path(e: SimError) -> SimError {
    match &e {
        SimError::InvalidParameter { field, .. }
            if field == "stiffness_n" || field == "damping_ns" =>
        {
            e.prefixed("system.tether")
        }
        _ => e.prefixed("system"),
    }
}

impl FeedforwardLaw {
    /// Builds the law from a cosine-series `reference`, the system and the capture state.
    ///
    /// Errors carry full config paths: `system.…` (any invalid parameter, or
    /// `system.tether.stiffness_n` when EA = 0), `initial_state.…` (an invalid state, including a
    /// non-positive separation x1(0) − x2(0)), `law.reference.family` (a nested feedforward),
    /// `law.reference.coefficients…` (a series that fails its own checks) and `law.reference`
    /// (a reference whose tension would need 1 + ε <= 0 somewhere on [0, t_k]).
    pub fn new(reference: &LawSpec, params: &SystemParams, initial: &InitialState) -> Result<Self> {
        params.validate().map_err(system_path)?;
        initial
            .validate()
            .map_err(|e| e.prefixed("initial_state"))?;
        if let LawSpec::ElasticFeedforward { .. } = reference {
            return Err(SimError::invalid(
                "law.reference.family",
                f64::NAN,
                "must be a cosine-series family (odd_cosine or cosine), not elastic_feedforward",
            ));
        }
        let (ea, c) = (params.stiffness_n, params.damping_ns);
        if ea <= 0.0 {
            return Err(SimError::invalid(
                "system.tether.stiffness_n",
                ea,
                "elastic_feedforward needs EA > 0",
            ));
        }
        let d0 = initial.tug_position_m - initial.debris_position_m;
        let l0 = params.initial_length_m;
        let tk = params.duration_s;
        let reference =
            SeriesLaw::new(reference, d0, tk).map_err(|e| e.prefixed("law.reference"))?;
        let omega = reference.omega();
        let m = params.reduced_mass();
        let cc = reference.cosine_coefficients();
        let mut q = Vec::with_capacity(cc.len());
        let (mut alpha, mut beta) = (Vec::with_capacity(cc.len()), Vec::with_capacity(cc.len()));
        for (k, ck) in cc.iter().enumerate() {
            let kw = k as f64 * omega;
            let qk = if k == 0 {
                m * params.thrust_n / params.tug_mass_kg
            } else {
                m * d0 / 2.0 * ck * kw * kw
            };
            let den = ea * ea + c * c * kw * kw;
            q.push(qk);
            alpha.push(qk * ea / den);
            beta.push(qk * c * kw / den);
        }
        let eps0 = d0 / l0 - 1.0;
        let eps_p0: f64 = alpha.iter().sum();
        let (amp, lambda, jump) = if c > 0.0 {
            (eps0 - eps_p0, ea / c, 0.0)
        } else {
            (0.0, f64::INFINITY, d0 / (1.0 + eps_p0) - l0)
        };
        let mut law = Self {
            reference,
            params: *params,
            d0,
            eps0,
            q,
            alpha,
            beta,
            amp,
            lambda,
            jump,
            extrema: RateExtrema {
                max_payout_mps: 0.0,
                max_payout_time_s: 0.0,
                max_reel_in_mps: 0.0,
                max_reel_in_time_s: 0.0,
                max_accel_mps2: 0.0,
                max_accel_time_s: 0.0,
                grid_points: 0,
            },
            min_strain: (f64::INFINITY, 0.0),
        };
        law.scan_grid()?;
        Ok(law)
    }

    /// Evaluates the grid: the strain's lower bound (rejecting 1 + ε <= 0) and the rate
    /// extrema.
    fn scan_grid(&mut self) -> Result<()> {
        let tk = self.params.duration_s;
        let mut times: Vec<f64> = (0..=GRID_INTERVALS)
            .map(|i| tk * i as f64 / GRID_INTERVALS as f64)
            .collect();
        if self.params.damping_ns > 0.0 {
            let span = tk.min(TRANSIENT_GRID_TIME_CONSTANTS / self.lambda);
            times.extend(
                (1..TRANSIENT_GRID_INTERVALS)
                    .map(|i| span * i as f64 / TRANSIENT_GRID_INTERVALS as f64),
            );
        }
        let mut ex = self.extrema;
        ex.grid_points = times.len();
        let mut min_strain = (f64::INFINITY, 0.0);
        for &t in &times {
            let s = self.strain(t);
            if !s.strain.is_finite() || !s.rate.is_finite() {
                return Err(SimError::invalid(
                    "system.tether.damping_ns",
                    self.params.damping_ns,
                    "gives a non-finite strain rate in elastic_feedforward (C/EA too small)",
                ));
            }
            if s.strain < min_strain.0 {
                min_strain = (s.strain, t);
            }
        }
        if min_strain.0 <= -1.0 {
            return Err(SimError::invalid(
                "law.reference",
                min_strain.0,
                "needs a planned strain ε > −1 on [0, t_k] for L = l/(1 + ε) (T_ref/EA is too negative), smallest ε",
            ));
        }
        self.min_strain = min_strain;
        for &t in &times {
            let e = self.eval(t);
            if !(e.ldot.is_finite() && e.lddot.is_finite()) {
                return Err(SimError::invalid(
                    "system.tether.damping_ns",
                    self.params.damping_ns,
                    "gives non-finite winch rates in elastic_feedforward (C/EA too small)",
                ));
            }
            if e.ldot > ex.max_payout_mps {
                ex.max_payout_mps = e.ldot;
                ex.max_payout_time_s = t;
            }
            if -e.ldot > ex.max_reel_in_mps {
                ex.max_reel_in_mps = -e.ldot;
                ex.max_reel_in_time_s = t;
            }
            if e.lddot.abs() > ex.max_accel_mps2 {
                ex.max_accel_mps2 = e.lddot.abs();
                ex.max_accel_time_s = t;
            }
        }
        self.extrema = ex;
        Ok(())
    }

    /// The rigid reference l_ref(t): the reference spec scaled to start at d0.
    pub fn reference(&self) -> &SeriesLaw {
        &self.reference
    }

    /// The system the law was built for.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }

    /// Captured separation d0 = x1(0) − x2(0) (m).
    pub fn captured_separation(&self) -> f64 {
        self.d0
    }

    /// Initial strain ε0 = d0/L0 − 1 (positive: stretched start; negative: slack start).
    pub fn initial_strain(&self) -> f64 {
        self.eps0
    }

    /// Duration t_k (s).
    pub fn duration(&self) -> f64 {
        self.params.duration_s
    }

    /// Coefficients q_k of the reference tension T_ref(t) = Σ q_k cos kωt (N).
    pub fn tension_coefficients(&self) -> &[f64] {
        &self.q
    }

    /// The rigid reference tension T_ref(t) = M (F/m1 − l̈_ref(t)), eq. (10), at `t` (clamped to
    /// [0, t_k]).
    pub fn reference_tension(&self, t: f64) -> f64 {
        let th = self.reference.omega() * t.clamp(0.0, self.duration());
        let (s1, c1) = th.sin_cos();
        let (mut ck, mut sk) = (1.0, 0.0);
        let mut acc = 0.0;
        for qk in &self.q {
            acc += qk * ck;
            (ck, sk) = (ck * c1 - sk * s1, sk * c1 + ck * s1);
        }
        acc
    }

    /// The planned strain ε(t) and its derivatives, in closed form, at `t` (clamped to
    /// [0, t_k]). With C = 0, ε = T_ref/EA for every t >= 0 (the right limit at t = 0; the
    /// capture strain ε0 holds only before the jump).
    pub fn strain(&self, t: f64) -> StrainEval {
        let t = t.clamp(0.0, self.duration());
        let w = self.reference.omega();
        let (s1, c1) = (w * t).sin_cos();
        let (mut ck, mut sk) = (1.0, 0.0);
        let mut out = StrainEval::default();
        for (k, (a, b)) in self.alpha.iter().zip(&self.beta).enumerate() {
            let kw = k as f64 * w;
            let p = a * ck + b * sk; // α cos + β sin
            let r = b * ck - a * sk; // −α sin + β cos
            out.strain += p;
            out.rate += kw * r;
            out.accel -= kw * kw * p;
            out.jerk -= kw * kw * kw * r;
            (ck, sk) = (ck * c1 - sk * s1, sk * c1 + ck * s1);
        }
        if self.amp != 0.0 {
            let l = self.lambda;
            let e = self.amp * (-l * t).exp();
            out.strain += e;
            out.rate -= l * e;
            out.accel += l * l * e;
            out.jerk -= l * l * l * e;
        }
        out
    }

    /// Smallest planned strain on the grid of [`RateExtrema`], and its time (s).
    pub fn min_strain(&self) -> (f64, f64) {
        self.min_strain
    }

    /// L(0+) − L0 (m): with C = 0 the strain jumps from ε0 to T_ref(0)/EA at capture, so the
    /// winch must pay out (> 0) or reel in (< 0) this much instantly. Zero when C > 0.
    pub fn length_jump(&self) -> f64 {
        self.jump
    }

    /// Largest pay-out and reel-in speeds and |L̈| over [0, t_k], from the grid described at
    /// [`RateExtrema`].
    pub fn rate_extrema(&self) -> RateExtrema {
        self.extrema
    }

    /// L = l_ref/(1 + ε) and its first three derivatives at `t` (clamped to [0, t_k], as for
    /// the series laws). For C > 0, L(0) = L0 exactly; for C = 0, L(0) is the value after the
    /// jump, L0 + [`Self::length_jump`].
    pub fn eval(&self, t: f64) -> LawEval {
        let tc = t.clamp(0.0, self.duration());
        let r = self.reference.eval(tc);
        let e = self.strain(tc);
        // g = 1/(1 + ε) and its derivatives.
        let g = 1.0 / (1.0 + e.strain);
        let g2 = g * g;
        let g1 = -e.rate * g2;
        let gdd = -e.accel * g2 + 2.0 * e.rate * e.rate * g2 * g;
        let gddd = -e.jerk * g2 + 6.0 * e.rate * e.accel * g2 * g
            - 6.0 * e.rate * e.rate * e.rate * g2 * g2;
        let l = if tc == 0.0 && self.params.damping_ns > 0.0 {
            // 1 + ε0 = d0/L0 and l_ref(0) = d0 exactly: return L0 itself rather than a rounded
            // d0·L0/d0, so a start at |d| = L0 is taut at exactly its length.
            self.params.initial_length_m
        } else {
            r.l * g
        };
        LawEval {
            l,
            ldot: r.ldot * g + r.l * g1,
            lddot: r.lddot * g + 2.0 * r.ldot * g1 + r.l * gdd,
            jerk: r.jerk * g + 3.0 * r.lddot * g1 + 3.0 * r.ldot * gdd + r.l * gddd,
        }
    }
}
