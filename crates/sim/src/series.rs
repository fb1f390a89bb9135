//! Cosine-series length laws L(t): the paper's odd-cosine series (5) and a full cosine series,
//! with L, L̇, L̈ and jerk evaluated by the Chebyshev (Clenshaw) recurrence; and a series
//! evaluated at Dormand–Prince's stages by rotation of its phase ([`DopriPhase`]).

use crate::error::{finite, positive, Result, SimError};
use crate::integrate::{dopri_stage_inputs, DOPRI_STAGE_FRACTIONS};
use crate::spec::LawSpec;

/// L and its first three time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawEval {
    /// L (m).
    pub l: f64,
    /// L̇ (m/s).
    pub ldot: f64,
    /// L̈ (m/s²).
    pub lddot: f64,
    /// d³L/dt³ (m/s³).
    pub jerk: f64,
}

/// The error text for a feedforward spec given where a series law is needed.
const FEEDFORWARD_NEEDS_BUILD: &str =
    "a cosine-series law (odd_cosine or cosine) is needed here; an elastic_feedforward law \
     needs the system and the capture state (LengthLaw::build) and the viscoelastic model";

/// Relative tolerance on the boundary conditions (4), as a fraction of L0.
pub const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// A validated cosine-series length law on [0, t_k].
///
/// With x = cos ωt, cos kωt = T_k(x) and sin kωt = sin ωt · U_{k−1}(x), so the law and all its
/// derivatives are Chebyshev series in x: one `sin_cos` per evaluation, whatever the number of
/// terms.
///
/// ```
/// use tether_sim::{LawSpec, SeriesLaw};
/// let law = SeriesLaw::new(&LawSpec::paper_law8(), 20.0, 50.0).unwrap();
/// let e = law.eval(25.0);
/// approx::assert_relative_eq!(e.l, 10.0, max_relative = 1e-12); // L0/2 at t_k/2
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesLaw {
    spec: LawSpec,
    l0: f64,
    tk: f64,
    omega: f64,
    /// Full cosine coefficients c_k.
    c: Vec<f64>,
    /// T-series of L: L0/2 c_k.
    p0: Vec<f64>,
    /// U-series of L̇ / sin ωt: −L0/2 ω k c_k at index k−1.
    p1: Vec<f64>,
    /// T-series of L̈: −L0/2 ω² k² c_k.
    p2: Vec<f64>,
    /// U-series of jerk / sin ωt: L0/2 ω³ k³ c_k at index k−1.
    p3: Vec<f64>,
    /// The recurrence's coefficients packed per degree k = 1..K, highest first:
    /// `[p0[k], p2[k], p1[k−1], p3[k−1]]`, so [`Self::eval_cs`] runs without bounds checks.
    packed: Vec<[f64; 4]>,
}

impl SeriesLaw {
    /// Builds and validates a law for initial length `l0` (m) and duration `tk` (s). The
    /// coefficients must be finite and meet the boundary conditions (4) to
    /// [`BOUNDARY_TOLERANCE`]·L0; otherwise the error names the condition and its residual.
    /// An `elastic_feedforward` spec is rejected (field `family`): use [`LengthLaw::build`](crate::law::LengthLaw::build).
    pub fn new(spec: &LawSpec, l0: f64, tk: f64) -> Result<Self> {
        if !spec.is_series() {
            return Err(SimError::unsupported_law(
                "family",
                spec.family_name(),
                FEEDFORWARD_NEEDS_BUILD,
            ));
        }
        positive("initial_length_m", l0)?;
        positive("duration_s", tk)?;
        let coeffs = spec.coefficients();
        let min_len = match spec {
            LawSpec::Cosine { .. } => 2,
            _ => 1,
        };
        if coeffs.len() < min_len {
            return Err(SimError::InvalidLength {
                field: "coefficients".into(),
                requirement: if min_len == 1 {
                    "needs at least 1 coefficient"
                } else {
                    "needs at least 2 coefficients (c0 and c1)"
                },
                len: coeffs.len(),
            });
        }
        for (i, a) in coeffs.iter().enumerate() {
            finite(&format!("coefficients[{i}]"), *a)?;
        }
        let c = spec.full_cosine_coefficients();
        let sum: f64 = c.iter().sum();
        let alt: f64 = c
            .iter()
            .enumerate()
            .map(|(k, v)| if k % 2 == 0 { *v } else { -*v })
            .sum();
        let r0 = l0 / 2.0 * sum - l0;
        let rk = l0 / 2.0 * alt;
        let tol = BOUNDARY_TOLERANCE * l0;
        if r0.abs() > tol {
            return Err(SimError::BoundaryCondition {
                field: "coefficients".into(),
                condition: match spec {
                    LawSpec::Cosine { .. } => "L(0) = L0 (sum of c_k = 2)",
                    _ => "sum of a_(2i+1) = 1 (eq. 7), i.e. L(0) = L0",
                },
                residual: r0,
                unit: "m",
            });
        }
        if rk.abs() > tol {
            return Err(SimError::BoundaryCondition {
                field: "coefficients".into(),
                condition: "L(t_k) = 0 (alternating sum of c_k = 0)",
                residual: rk,
                unit: "m",
            });
        }
        let omega = std::f64::consts::PI / tk;
        let h = l0 / 2.0;
        let p0: Vec<f64> = c.iter().map(|v| h * v).collect();
        let kmax = c.len() - 1;
        let mut p1 = vec![0.0; kmax.max(1)];
        let mut p2 = vec![0.0; c.len()];
        let mut p3 = vec![0.0; kmax.max(1)];
        for (k, ck) in c.iter().enumerate().skip(1) {
            let kw = k as f64 * omega;
            p1[k - 1] = -h * kw * ck;
            p2[k] = -h * kw * kw * ck;
            p3[k - 1] = h * kw * kw * kw * ck;
        }
        Ok(Self {
            spec: spec.clone(),
            l0,
            tk,
            omega,
            c,
            packed: (1..p0.len())
                .rev()
                .map(|k| [p0[k], p2[k], p1[k - 1], p3[k - 1]])
                .collect(),
            p0,
            p1,
            p2,
            p3,
        })
    }

    /// The spec the law was built from.
    pub fn spec(&self) -> &LawSpec {
        &self.spec
    }

    /// Initial length L0 (m).
    pub fn initial_length(&self) -> f64 {
        self.l0
    }

    /// Duration t_k (s).
    pub fn duration(&self) -> f64 {
        self.tk
    }

    /// ω = π/t_k.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Full cosine coefficients c_k with L = L0/2 Σ c_k cos kωt.
    pub fn cosine_coefficients(&self) -> &[f64] {
        &self.c
    }

    /// Chebyshev coefficients (in x = cos ωt) of L(t).
    pub fn length_series(&self) -> &[f64] {
        &self.p0
    }

    /// Chebyshev coefficients (in x = cos ωt) of L̈(t).
    pub fn accel_series(&self) -> &[f64] {
        &self.p2
    }

    /// U-series coefficients of L̇(t)/sin ωt: L̇ = sin ωt · Σ_j p_j U_j(x).
    pub fn rate_over_sin_series(&self) -> &[f64] {
        &self.p1
    }

    /// U-series coefficients of jerk(t)/sin ωt.
    pub fn jerk_over_sin_series(&self) -> &[f64] {
        &self.p3
    }

    /// L, L̇, L̈ and jerk at time `t` (s). Outside [0, t_k] the law holds its end values
    /// (L0 before the start, 0 after the end, rates zero).
    pub fn eval(&self, t: f64) -> LawEval {
        let tc = t.clamp(0.0, self.tk);
        let (s, x) = (self.omega * tc).sin_cos();
        self.eval_cs(x, s)
    }

    /// L and L̇ only, at the instant where cos ωt = `x` and sin ωt = `s`: the two recurrences
    /// the viscoelastic right-hand side (24)–(27) needs, for the fixed-step inner loop. The
    /// returned `lddot` and `jerk` are NaN (not computed), so a caller that used them would
    /// see it at once.
    #[inline]
    pub fn eval_length_rate_cs(&self, x: f64, s: f64) -> LawEval {
        let two_x = 2.0 * x;
        let (mut a1, mut a2) = (0.0, 0.0); // L
        let (mut u1, mut u2) = (0.0, 0.0); // L̇/s
        for &[pa, _, pu, _] in &self.packed {
            let a0 = pa + two_x * a1 - a2;
            a2 = a1;
            a1 = a0;
            let u0 = pu + two_x * u1 - u2;
            u2 = u1;
            u1 = u0;
        }
        LawEval {
            l: self.p0[0] + x * a1 - a2,
            ldot: s * u1,
            lddot: f64::NAN,
            jerk: f64::NAN,
        }
    }

    /// The law at the instant where cos ωt = `x` and sin ωt = `s` (the caller supplies both,
    /// so a fixed-step integrator can advance them by rotation instead of calling `sin_cos`).
    #[inline]
    pub fn eval_cs(&self, x: f64, s: f64) -> LawEval {
        // Fused Clenshaw recurrences: two T-series (L, L̈) and two U-series (L̇/s, jerk/s).
        let two_x = 2.0 * x;
        let (mut a1, mut a2) = (0.0, 0.0); // L
        let (mut b1, mut b2) = (0.0, 0.0); // L̈
        let (mut u1, mut u2) = (0.0, 0.0); // L̇/s
        let (mut v1, mut v2) = (0.0, 0.0); // jerk/s
        for &[pa, pb, pu, pv] in &self.packed {
            let a0 = pa + two_x * a1 - a2;
            a2 = a1;
            a1 = a0;
            let b0 = pb + two_x * b1 - b2;
            b2 = b1;
            b1 = b0;
            let u0 = pu + two_x * u1 - u2;
            u2 = u1;
            u1 = u0;
            let v0 = pv + two_x * v1 - v2;
            v2 = v1;
            v1 = v0;
        }
        let (c0, c2) = (self.p0[0], self.p2[0]);
        LawEval {
            l: c0 + x * a1 - a2,
            lddot: c2 + x * b1 - b2,
            ldot: s * u1,
            jerk: s * v1,
        }
    }
}

/// Dormand–Prince's stage inputs at t + cᵢ h ([`DOPRI_STAGE_FRACTIONS`]) in the open-loop
/// run. For a cosine series
/// the phase (cos ωt, sin ωt) at a step's start is the end phase of the step before (kept from
/// its last attempt, the accepted one), re-synchronised exactly every [`Self::RESYNC`] steps,
/// and each stage rotates it through ω cᵢ h, whose cos and sin are short Taylor series (the
/// angle of a step is at most ω·t_k/100 ≈ 0.03 by default; above [`Self::MAX_ANGLE`] they are
/// computed directly). Only L and L̇ are evaluated (L̈ and the jerk are NaN): all the
/// open-loop right-hand side reads.
pub(crate) struct DopriPhase<'a> {
    series: Option<&'a SeriesLaw>,
    tk: f64,
    omega: f64,
    /// The phase at `t`.
    t: f64,
    c: f64,
    s: f64,
    /// The phase at the end of the last attempt.
    end: (f64, f64, f64),
    count: u32,
}

impl<'a> DopriPhase<'a> {
    const RESYNC: u32 = 64;
    /// Largest rotation angle of the Taylor series (error below 1e-18 up to it).
    const MAX_ANGLE: f64 = 0.1;

    /// The phase of `series` (none: every input from the fallback of [`Self::inputs`]), which
    /// is rotated only over steps that end by `tk` (its duration).
    pub(crate) fn new(series: Option<&'a SeriesLaw>, tk: f64) -> Self {
        Self {
            series,
            tk,
            omega: series.map_or(0.0, |s| s.omega()),
            t: f64::NAN,
            c: 1.0,
            s: 0.0,
            end: (f64::NAN, 1.0, 0.0),
            count: 0,
        }
    }

    /// cos and sin of a small angle `a` (|a| <= MAX_ANGLE): Taylor to a⁹ and a¹⁰.
    #[inline(always)]
    fn small_cos_sin(a: f64) -> (f64, f64) {
        let a2 = a * a;
        let s = a
            * (1.0
                + a2 * (-1.0 / 6.0
                    + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0 + a2 * (1.0 / 362_880.0)))));
        let c = 1.0
            + a2 * (-0.5
                + a2 * (1.0 / 24.0
                    + a2 * (-1.0 / 720.0 + a2 * (1.0 / 40_320.0 - a2 * (1.0 / 3_628_800.0)))));
        (c, s)
    }

    /// The inputs at the stage times of a step of size `h` from `t`; `fallback(t)` gives them
    /// where rotation does not apply (no series, a step past `tk` or too long).
    #[inline(always)]
    pub(crate) fn inputs(
        &mut self,
        t: f64,
        h: f64,
        fallback: impl Fn(f64) -> LawEval,
    ) -> [LawEval; 5] {
        let Some(series) = self
            .series
            .filter(|_| t + h <= self.tk && self.omega * h <= Self::MAX_ANGLE)
        else {
            return dopri_stage_inputs(fallback, t, h);
        };
        if t == self.end.0 && t != self.t {
            // The step before was accepted: its end phase is this step's start.
            (self.t, self.c, self.s) = self.end;
            self.count += 1;
        }
        if t != self.t || self.count >= Self::RESYNC {
            let (s, c) = (self.omega * t).sin_cos();
            (self.t, self.c, self.s, self.count) = (t, c, s, 0);
        }
        let (c0, s0) = (self.c, self.s);
        let omega = self.omega;
        // The phase at each stage, written out (see `dopri_stage_inputs`).
        let at = |frac: f64| {
            let (cr, sr) = Self::small_cos_sin(omega * frac * h);
            (c0 * cr - s0 * sr, s0 * cr + c0 * sr)
        };
        let f = DOPRI_STAGE_FRACTIONS;
        let p = [at(f[0]), at(f[1]), at(f[2]), at(f[3]), at(f[4])];
        self.end = (t + h, p[4].0, p[4].1);
        let eval = |(x, s): (f64, f64)| series.eval_length_rate_cs(x, s);
        [eval(p[0]), eval(p[1]), eval(p[2]), eval(p[3]), eval(p[4])]
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn direct(c: &[f64], l0: f64, w: f64, t: f64) -> LawEval {
        let h = l0 / 2.0;
        let mut e = LawEval::default();
        for (k, ck) in c.iter().enumerate() {
            let kw = k as f64 * w;
            e.l += h * ck * (kw * t).cos();
            e.ldot -= h * ck * kw * (kw * t).sin();
            e.lddot -= h * ck * kw * kw * (kw * t).cos();
            e.jerk += h * ck * kw * kw * kw * (kw * t).sin();
        }
        e
    }

    #[test]
    fn clenshaw_matches_direct_sum() {
        // A 9-term cosine law meeting both boundary conditions: pick c1..c8, solve c0 and a
        // correction from the two linear conditions.
        let mut c = vec![0.0, 0.7, 0.1, 0.25, -0.05, 0.08, 0.02, -0.03, 0.01];
        let even: f64 = c.iter().step_by(2).skip(1).sum();
        let odd: f64 = c.iter().skip(1).step_by(2).sum();
        // sum = c0 + even + odd = 2 ; alt = c0 + even - odd = 0  => odd = 1, c0 = 1 - even
        c[1] += 1.0 - odd;
        c[0] = 1.0 - even;
        let law = SeriesLaw::new(
            &LawSpec::Cosine {
                coefficients: c.clone(),
            },
            20.0,
            50.0,
        )
        .unwrap();
        for i in 0..=200 {
            let t = 50.0 * i as f64 / 200.0;
            let a = law.eval(t);
            let b = direct(&c, 20.0, law.omega(), t);
            // Clenshaw and the direct sum agree to rounding (a few ulps of the term sizes).
            assert_relative_eq!(a.l, b.l, epsilon = 1e-12);
            assert_relative_eq!(a.ldot, b.ldot, epsilon = 1e-12);
            assert_relative_eq!(a.lddot, b.lddot, epsilon = 1e-12);
            assert_relative_eq!(a.jerk, b.jerk, epsilon = 1e-12);
        }
        assert_relative_eq!(law.eval(0.0).l, 20.0, epsilon = 1e-12);
        assert_relative_eq!(law.eval(50.0).l, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn odd_cosine_maps_to_full_series() {
        let spec = LawSpec::OddCosine {
            coefficients: vec![0.5, 0.25, 0.25],
        };
        assert_eq!(spec.full_cosine_coefficients().len(), 6);
        let law = SeriesLaw::new(&spec, 20.0, 50.0).unwrap();
        let w = law.omega();
        for t in [0.0, 3.0, 17.5, 25.0, 49.0, 50.0] {
            let direct_l = 10.0
                * (1.0
                    + 0.5 * (w * t).cos()
                    + 0.25 * (3.0 * w * t).cos()
                    + 0.25 * (5.0 * w * t).cos());
            assert_relative_eq!(law.eval(t).l, direct_l, epsilon = 1e-12);
        }
    }

    #[test]
    fn boundary_violations_name_the_residual() {
        let e = SeriesLaw::new(
            &LawSpec::OddCosine {
                coefficients: vec![0.6, 0.3],
            },
            20.0,
            50.0,
        )
        .unwrap_err();
        match e {
            SimError::BoundaryCondition { residual, .. } => {
                assert_relative_eq!(residual, -1.0, epsilon = 1e-12)
            }
            other => panic!("unexpected {other:?}"),
        }
        let e = SeriesLaw::new(
            &LawSpec::Cosine {
                coefficients: vec![2.0, 0.0],
            },
            20.0,
            50.0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("L(t_k) = 0"), "{e}");
        let e = SeriesLaw::new(
            &LawSpec::Cosine {
                coefficients: vec![2.0],
            },
            20.0,
            50.0,
        )
        .unwrap_err();
        assert!(matches!(e, SimError::InvalidLength { len: 1, .. }));
        let e = SeriesLaw::new(
            &LawSpec::OddCosine {
                coefficients: vec![f64::NAN],
            },
            20.0,
            50.0,
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("coefficients[0]: must be finite"),
            "{e}"
        );
    }

    #[test]
    fn spec_json_rejects_unknown_keys() {
        let ok: LawSpec =
            serde_json::from_str(r#"{"family":"cosine","coefficients":[1,1]}"#).unwrap();
        assert_eq!(ok.family_name(), "cosine");
        assert!(serde_json::from_str::<LawSpec>(
            r#"{"family":"cosine","coefficients":[1,1],"extra":1}"#
        )
        .is_err());
    }
}
