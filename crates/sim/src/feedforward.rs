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
//! ḋ = 0) the viscoelastic model then follows the rigid reference exactly.
//!
//! Two optional modifications ([`FeedforwardOptions`]):
//! - **Shaping** (`shaping_time_s` τ): the natural transient e^{−EA t/C} is replaced by a
//!   chosen blend, ε_c(t) = ε_p(t) + (ε0 − ε_p(0))·φ(t/τ), with the quintic smoothstep
//!   φ(s) = 1 − s³(10 − 15 s + 6 s²) for s < 1 and φ = 0 for s >= 1 (φ(0) = 1,
//!   φ'(0) = φ''(0) = 0 = φ'(1) = φ''(1): C² at both ends). So the strain leaves the capture
//!   strain with the periodic solution's own rate and acceleration, and joins the periodic
//!   solution exactly at t = τ. The winch's transient speed falls like 1/τ; the price is that
//!   during [0, τ] the tension EA ε_c + C ε̇_c differs from T_ref by
//!   (ε0 − ε_p(0))(EA φ + C φ'/τ). L, L̇, L̈ and the jerk stay in closed form.
//! - **Winch limits** (`max_reel_speed_mps`, `max_reel_accel_mps2`): the commanded length is
//!   the (shaped) feedforward length passed through the tracking limiter of [`crate::winch`],
//!   which respects the limits exactly and may run past t_k (then [`FeedforwardLaw::duration`]
//!   is when L reaches 0).
//!
//! See docs/elastic.md.

use crate::error::{Result, SimError};
use crate::initial::InitialState;
use crate::input::Input;
use crate::params::SystemParams;
use crate::series::{LawEval, SeriesLaw};
pub use crate::spec::FeedforwardOptions;
use crate::spec::LawSpec;
use crate::winch::{track, WinchProfile, WinchReport};

/// Intervals of the uniform grid over [0, t_k] on which the strain's lower bound and the rate
/// extrema are checked.
pub const GRID_INTERVALS: usize = 4000;
/// Intervals of the extra uniform grid over the start transient [0, min(t_k, 20 C/EA)].
pub const TRANSIENT_GRID_INTERVALS: usize = 1000;
/// Length of the transient grid, in time constants C/EA.
pub const TRANSIENT_GRID_TIME_CONSTANTS: f64 = 20.0;

/// The quintic smoothstep blend φ(s) = 1 − s³(10 − 15 s + 6 s²) on [0, 1) and its first three
/// derivatives in s; (0, 0, 0, 0) for s >= 1.
#[inline]
fn blend(s: f64) -> [f64; 4] {
    if s >= 1.0 {
        return [0.0; 4];
    }
    let s = s.max(0.0);
    let r = 1.0 - s;
    [
        1.0 - s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
        -30.0 * s * s * r * r,
        -60.0 * s * r * (1.0 - 2.0 * s),
        -60.0 * (1.0 - 6.0 * s + 6.0 * s * s),
    ]
}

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

/// Largest winch speeds and acceleration of a feedforward law. For the unlimited law (and for
/// the target of a limited one) they are found on a grid: the union of [`GRID_INTERVALS`]
/// equal intervals over [0, t_k] and [`TRANSIENT_GRID_INTERVALS`] equal intervals over the
/// start transient [0, min(t_k, 20 C/EA)] (or [0, min(t_k, τ)] when shaped), both ends
/// included; an extremum between grid points may be missed by O(h²·|L⃛'|), h the local spacing.
/// With C = 0 (unshaped) the jump at t = 0 is not a rate: see [`FeedforwardLaw::length_jump`].
/// For a winch-limited law they are exact (see [`WinchReport`]), and `grid_points` counts the
/// profile's nodes.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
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
    /// Amplitude ε0 − ε_p(0) of the transient (0 when C = 0 and unshaped).
    amp: f64,
    /// The shaping and limits it was built with.
    options: FeedforwardOptions,
    /// Decay rate EA/C (1/s); unused when C = 0.
    lambda: f64,
    /// L(0+) − L0 (m): nonzero only when C = 0 (unshaped, unlimited).
    jump: f64,
    /// Rate extrema of the target (the shaped feedforward length), from the grid.
    extrema: RateExtrema,
    /// The winch-limited profile and its report, when limits are set.
    winch: Option<(WinchProfile, WinchReport)>,
    /// Smallest ε on the grid, and its time.
    min_strain: (f64, f64),
}

impl FeedforwardLaw {
    /// Builds the plain law (no shaping, no limits) from a cosine-series `reference`, the system
    /// and the capture state: [`Self::with_options`] with the default options.
    pub fn new(reference: &LawSpec, params: &SystemParams, initial: &InitialState) -> Result<Self> {
        Self::with_options(reference, &FeedforwardOptions::default(), params, initial)
    }

    /// Builds the law from a cosine-series `reference`, its shaping and winch limits, the
    /// system and the capture state.
    ///
    /// Errors name their input first ([`Input`]): `system.…` (any invalid parameter, or
    /// `system.tether.stiffness_n` when EA = 0), `initial_state.…` (an invalid state, including a
    /// non-positive separation x1(0) − x2(0)), `law.shaping_time_s`, `law.max_reel_speed_mps`,
    /// `law.max_reel_accel_mps2` (not finite and > 0, or a limit too small to reel in within 10
    /// durations), `law.reference.family` (a nested feedforward), `law.reference.coefficients…`
    /// (a series that fails its own checks) and `law.reference` (a reference whose tension
    /// would need 1 + ε <= 0 somewhere on [0, t_k]).
    ///
    /// ```
    /// use tether_sim::*;
    /// let p = SystemParams::table1();
    /// let init = InitialState::stretched(p.initial_length_m, 1.3); // case (29d)
    /// let opts = FeedforwardOptions { max_reel_speed_mps: Some(1.0), ..Default::default() };
    /// let ff = FeedforwardLaw::with_options(&LawSpec::paper_law8(), &opts, &p, &init)?;
    /// let w = ff.winch_report().unwrap();
    /// assert!(w.limiter_active && w.max_payout_mps <= 1.0 + 1e-12);
    /// assert!(ff.target_rate_extrema().max_payout_mps > 6.0); // the unlimited law's 6.55 m/s
    /// # Ok::<(), SimError>(())
    /// ```
    pub fn with_options(
        reference: &LawSpec,
        options: &FeedforwardOptions,
        params: &SystemParams,
        initial: &InitialState,
    ) -> Result<Self> {
        params.validate().map_err(|e| e.within(Input::System))?;
        options.validate().map_err(|e| e.within(Input::Law))?;
        initial
            .validate()
            .map_err(|e| e.within(Input::InitialState))?;
        if let LawSpec::ElasticFeedforward { .. } = reference {
            return Err(SimError::unsupported_law(
                Input::Law.field("reference.family"),
                reference.family_name(),
                "must be a cosine-series family (odd_cosine or cosine)",
            ));
        }
        let (ea, c) = (params.tether.stiffness_n, params.tether.damping_ns);
        if ea <= 0.0 {
            return Err(SimError::invalid(
                Input::System.field("tether.stiffness_n"),
                ea,
                "elastic_feedforward needs EA > 0",
            ));
        }
        let d0 = initial.tug_position_m - initial.debris_position_m;
        let l0 = params.initial_length_m;
        let tk = params.duration_s;
        let reference = SeriesLaw::new(reference, d0, tk)
            .map_err(|e| e.within(Input::Law.field("reference")))?;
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
        let (amp, lambda, jump) = if options.shaping_time_s.is_some() {
            (
                eps0 - eps_p0,
                if c > 0.0 { ea / c } else { f64::INFINITY },
                0.0,
            )
        } else if c > 0.0 {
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
            options: *options,
            lambda,
            jump,
            winch: None,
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
        let limits = options.limits();
        if limits.is_limited() {
            // Past t_k the limited law lands like the target does: with the target's final
            // deceleration L̈*(t_k) = l̈_ref(t_k)/(1 + ε(t_k)), or, if that is not positive,
            // with law (8)'s, d0 ω²/2/(1 + ε(t_k)).
            let end = law.target(tk);
            let law8 = d0 * omega * omega / 2.0 / (1.0 + law.strain(tk).strain);
            let landing = if end.lddot > 0.0 { end.lddot } else { law8 };
            // With a slack tether only the thrust decelerates closing bodies: F/m1.
            let follow = params.thrust_n / params.tug_mass_kg;
            let limited = track(|t| law.target(t), l0, tk, &limits, landing, follow)
                .map_err(|e| e.within(Input::Law))?;
            law.winch = Some(limited);
        }
        Ok(law)
    }

    /// Evaluates the grid: the strain's lower bound (rejecting 1 + ε <= 0) and the rate
    /// extrema.
    fn scan_grid(&mut self) -> Result<()> {
        let tk = self.params.duration_s;
        let mut times: Vec<f64> = (0..=GRID_INTERVALS)
            .map(|i| tk * i as f64 / GRID_INTERVALS as f64)
            .collect();
        let transient = match self.options.shaping_time_s {
            Some(tau) => Some(tau),
            None if self.params.tether.damping_ns > 0.0 => {
                Some(TRANSIENT_GRID_TIME_CONSTANTS / self.lambda)
            }
            None => None,
        };
        if let Some(len) = transient {
            let span = tk.min(len);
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
            // A non-finite strain is EA too small for the planned tension (its α = q·EA/(EA² +
            // C²k²ω²) overflows); a finite strain with a non-finite rate is C too small for EA
            // (the transient's rate EA/C overflows).
            if !s.strain.is_finite() {
                return Err(SimError::invalid(
                    Input::System.field("tether.stiffness_n"),
                    self.params.tether.stiffness_n,
                    "gives a non-finite strain in elastic_feedforward (EA too small for the planned tension)",
                ));
            }
            if !s.rate.is_finite() {
                return Err(SimError::invalid(
                    Input::System.field("tether.damping_ns"),
                    self.params.tether.damping_ns,
                    "gives a non-finite strain rate in elastic_feedforward (C/EA too small)",
                ));
            }
            if s.strain < min_strain.0 {
                min_strain = (s.strain, t);
            }
        }
        if min_strain.0 <= -1.0 {
            return Err(SimError::invalid(
                Input::Law.field("reference"),
                min_strain.0,
                "needs a planned strain ε > −1 on [0, t_k] for L = l/(1 + ε) (T_ref/EA is too negative), smallest ε",
            ));
        }
        self.min_strain = min_strain;
        for &t in &times {
            let e = self.target(t);
            if !(e.ldot.is_finite() && e.lddot.is_finite()) {
                return Err(SimError::invalid(
                    Input::System.field("tether.damping_ns"),
                    self.params.tether.damping_ns,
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

    /// Duration of the commanded law (s): t_k, or for a winch-limited law the time its length
    /// reaches 0 (after t_k when the limits made it lag; see [`WinchReport::end_time_s`]).
    pub fn duration(&self) -> f64 {
        match &self.winch {
            Some((p, _)) => p.end_time(),
            None => self.params.duration_s,
        }
    }

    /// The reference's duration t_k (s), where the target length reaches 0.
    pub fn target_duration(&self) -> f64 {
        self.params.duration_s
    }

    /// The shaping and winch limits the law was built with.
    pub fn options(&self) -> &FeedforwardOptions {
        &self.options
    }

    /// What the winch limiter did (exact speeds and acceleration of the commanded length,
    /// active intervals, deviation from the target, overrun past t_k); `None` without limits.
    pub fn winch_report(&self) -> Option<&WinchReport> {
        self.winch.as_ref().map(|(_, r)| r)
    }

    /// The winch-limited profile, if limits are set.
    pub fn winch_profile(&self) -> Option<&WinchProfile> {
        self.winch.as_ref().map(|(p, _)| p)
    }

    /// Coefficients q_k of the reference tension T_ref(t) = Σ q_k cos kωt (N).
    pub fn tension_coefficients(&self) -> &[f64] {
        &self.q
    }

    /// The rigid reference tension T_ref(t) = M (F/m1 − l̈_ref(t)), eq. (10), at `t` (clamped to
    /// [0, t_k]).
    pub fn reference_tension(&self, t: f64) -> f64 {
        let th = self.reference.omega() * t.clamp(0.0, self.params.duration_s);
        let (s1, c1) = th.sin_cos();
        let (mut ck, mut sk) = (1.0, 0.0);
        let mut acc = 0.0;
        for qk in &self.q {
            acc += qk * ck;
            (ck, sk) = (ck * c1 - sk * s1, sk * c1 + ck * s1);
        }
        acc
    }

    /// The planned strain ε(t) (ε_c when shaped) and its derivatives, in closed form, at `t`
    /// (clamped to [0, t_k]). With C = 0 and no shaping, ε = T_ref/EA for every t >= 0 (the
    /// right limit at t = 0; the capture strain ε0 holds only before the jump).
    pub fn strain(&self, t: f64) -> StrainEval {
        let t = t.clamp(0.0, self.params.duration_s);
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
        if let Some(tau) = self.options.shaping_time_s {
            let [p, p1, p2, p3] = blend(t / tau);
            out.strain += self.amp * p;
            out.rate += self.amp * p1 / tau;
            out.accel += self.amp * p2 / (tau * tau);
            out.jerk += self.amp * p3 / (tau * tau * tau);
        } else if self.amp != 0.0 {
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

    /// L(0+) − L0 (m) of the commanded law: with C = 0 (and no shaping) the strain jumps from ε0
    /// to T_ref(0)/EA at capture, so the winch must pay out (> 0) or reel in (< 0) this much
    /// instantly. Zero when C > 0, when shaped, and when winch-limited (the limiter starts at
    /// L0).
    pub fn length_jump(&self) -> f64 {
        if self.winch.is_some() {
            0.0
        } else {
            self.jump
        }
    }

    /// Largest pay-out and reel-in speeds and |L̈| of the commanded law: exact for a
    /// winch-limited law, otherwise those of [`Self::target_rate_extrema`].
    pub fn rate_extrema(&self) -> RateExtrema {
        match &self.winch {
            Some((_, w)) => RateExtrema {
                max_payout_mps: w.max_payout_mps,
                max_payout_time_s: w.max_payout_time_s,
                max_reel_in_mps: w.max_reel_in_mps,
                max_reel_in_time_s: w.max_reel_in_time_s,
                max_accel_mps2: w.max_accel_mps2,
                max_accel_time_s: w.max_accel_time_s,
                grid_points: w.cells + 1,
            },
            None => self.extrema,
        }
    }

    /// Largest pay-out and reel-in speeds and |L̈| of the target (the shaped feedforward
    /// length, before any limiter) over [0, t_k], from the grid described at [`RateExtrema`].
    pub fn target_rate_extrema(&self) -> RateExtrema {
        self.extrema
    }

    /// The commanded length L and its first three derivatives at `t`: the target
    /// ([`Self::target`]) or, with winch limits, the limited profile (piecewise quadratic: its
    /// jerk is 0 between the grid nodes). Before 0 the start values; after [`Self::duration`]
    /// the end values (L = 0, winch stopped).
    #[inline]
    pub fn eval(&self, t: f64) -> LawEval {
        match &self.winch {
            Some((p, _)) => p.eval(t),
            None => self.target(t),
        }
    }

    /// The (shaped) feedforward length L* = l_ref/(1 + ε) and its first three derivatives at
    /// `t` (clamped to [0, t_k], as for the series laws), in closed form. For C > 0 or with
    /// shaping, L*(0) = L0 exactly; for C = 0 unshaped, L*(0) is the value after the jump,
    /// L0 + [`Self::length_jump`].
    pub fn target(&self, t: f64) -> LawEval {
        let tc = t.clamp(0.0, self.params.duration_s);
        let r = self.reference.eval(tc);
        let e = self.strain(tc);
        // g = 1/(1 + ε) and its derivatives.
        let g = 1.0 / (1.0 + e.strain);
        let g2 = g * g;
        let g1 = -e.rate * g2;
        let gdd = -e.accel * g2 + 2.0 * e.rate * e.rate * g2 * g;
        let gddd = -e.jerk * g2 + 6.0 * e.rate * e.accel * g2 * g
            - 6.0 * e.rate * e.rate * e.rate * g2 * g2;
        let l = if tc == 0.0 && self.jump == 0.0 {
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
