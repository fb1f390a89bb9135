//! The optimisation problem as a user writes it: the system, the objective, the law family, the
//! thrust (fixed or free in a range), the constraints, and the numerical settings.

use crate::error::{OptimError, Result};
use crate::validate::{at_most, count_in, non_negative, num, positive};
use serde::{Deserialize, Serialize};
use tether_sim::SystemParams;

/// What to minimise.
#[non_exhaustive]
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The peak tension max_t T(t) (epigraph variable τ).
    #[default]
    PeakTension,
    /// The work of the tension, W = (m2/m)·L0·F for every valid law (docs/model.md, erratum E6 of
    /// eqs. (21)–(23)): minimises the thrust F, then (tie-break, at that thrust) the peak.
    Work,
}

impl Objective {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::PeakTension => "peak_tension",
            Self::Work => "work",
        }
    }
}

/// The family of length laws searched.
#[non_exhaustive]
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Full cosine series L = L0/2 (c0 + Σ_{k=1}^{K} c_k cos kωt), `terms` = K + 1 coefficients.
    #[default]
    Cosine,
    /// The paper's series (5), L = L0/2 (1 + Σ a_{2i+1} cos((2i+1)ωt)), `terms` = n + 1
    /// coefficients `[a1, a3, …]`.
    OddCosine,
}

impl Family {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cosine => "cosine",
            Self::OddCosine => "odd_cosine",
        }
    }
}

/// Thrust range for a free thrust (N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThrustRange {
    /// Least allowed thrust (N), ≥ 0.
    pub min: f64,
    /// Largest allowed thrust (N), ≥ `min`.
    pub max: f64,
}

/// The thrust: JSON `100` (fixed) or `{"min": 0, "max": 500}` (free in the range).
///
/// Deserialised by hand rather than as an untagged enum, so that a bad key inside the range is
/// named (`thrust_n.foo: unknown field`) instead of "did not match any variant".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum ThrustSpec {
    /// Fixed thrust F (N), > 0.
    Fixed(f64),
    /// Free thrust in `[min, max]` (N).
    Range(ThrustRange),
}

impl Default for ThrustSpec {
    fn default() -> Self {
        Self::Range(ThrustRange {
            min: 0.0,
            max: 500.0,
        })
    }
}

impl<'de> Deserialize<'de> for ThrustSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ThrustSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a thrust in N (a number: fixed) or {\"min\": …, \"max\": …} (free)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<ThrustSpec, E> {
                Ok(ThrustSpec::Fixed(v))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<ThrustSpec, E> {
                Ok(ThrustSpec::Fixed(v as f64))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<ThrustSpec, E> {
                Ok(ThrustSpec::Fixed(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<ThrustSpec, A::Error> {
                ThrustRange::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(ThrustSpec::Range)
            }
        }
        d.deserialize_any(V)
    }
}

impl ThrustSpec {
    /// `(min, max)`; equal for a fixed thrust.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Self::Fixed(f) => (f, f),
            Self::Range(r) => (r.min, r.max),
        }
    }
}

/// Largest `terms` accepted (the colleague matrices are dense, O(terms³) per exchange round).
pub const MAX_TERMS: usize = 120;

/// The optimiser's settings. Every field has a default, so `{}` is a valid config; unknown keys
/// are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OptimiseSettings {
    /// Tether model. Only `"rigid"` (the inextensible tether of §II) is supported; any other
    /// value is rejected by [`OptimiseSettings::validate`].
    pub model: String,
    /// What to minimise (`peak_tension` or `work`); default `peak_tension`.
    pub objective: Objective,
    /// Law family (`cosine` or `odd_cosine`); default `cosine`.
    pub family: Family,
    /// Number of coefficients: `[c0..cK]` for `cosine` (≥ 2), `[a1, a3, …]` for `odd_cosine`
    /// (≥ 1); at most [`MAX_TERMS`]. Default 12.
    pub terms: usize,
    /// Thrust: a number (fixed, N) or `{"min": …, "max": …}` (free); default `{min 0, max 500}`.
    /// `system.thrust_n` is ignored: the thrust is decided here.
    pub thrust_n: ThrustSpec,
    /// Least tension T_min (N) required at every instant of [0, t_k]; ≥ 0, default 1.0.
    pub min_tension_n: f64,
    /// Reel-in only: L̇(t) ≤ 0 on the whole manoeuvre; default true.
    pub reel_in_only: bool,
    /// Optional limit on |L̇| (m/s), > 0.
    pub max_reel_speed_mps: Option<f64>,
    /// Optional limit on |L̈| (m/s²), > 0.
    pub max_reel_accel_mps2: Option<f64>,
    /// Initial number of grid points in θ = ωt (uniform in θ, so x = cos θ clusters at the
    /// ends); the exchange adds the exact violators. ≥ 8, ≤ 10000 ([`MAX_SAMPLES`]); default 32 (the
    /// exchange converges in about the same number of rounds from 16 to 64 points, and LP time
    /// grows with the number of rows).
    pub samples: usize,
    /// How far (N) the exact extrema may miss the LP's grid constraints before the exchange
    /// stops: exact min T ≥ T_min + δ − tolerance and exact max T ≤ τ + tolerance. > 0,
    /// default 1e-6.
    pub tolerance_n: f64,
}

impl Default for OptimiseSettings {
    fn default() -> Self {
        Self {
            model: "rigid".into(),
            objective: Objective::default(),
            family: Family::default(),
            terms: 12,
            thrust_n: ThrustSpec::default(),
            min_tension_n: 1.0,
            reel_in_only: true,
            max_reel_speed_mps: None,
            max_reel_accel_mps2: None,
            samples: 32,
            tolerance_n: 1e-6,
        }
    }
}

/// Largest `samples` accepted: the initial grid's rows are dense in the coefficients, and the
/// exchange converges from 16–64 points anyway (docs/optimisation.md).
pub const MAX_SAMPLES: usize = 10_000;

/// Largest `samples × terms` accepted: the LP's dense constraint matrix holds about
/// 2·samples·(terms + 2) entries (plus Clarabel's factorisation of them), so this caps its
/// memory at a few hundred MB (120 terms with 1000 samples, 12 terms with 10000).
pub const MAX_LP_SIZE: usize = 120_000;

/// Largest reel-speed limit accepted (m/s): far beyond any winch, and small enough that
/// the certificate's L̇² = v² products stay finite.
pub const MAX_REEL_SPEED_MPS: f64 = 1e4;

/// Largest reel-acceleration limit accepted (m/s²), for the same reasons.
pub const MAX_REEL_ACCEL_MPS2: f64 = 1e4;

/// Largest thrust or tension accepted (N): far beyond any tug, and small enough that the
/// tension series and their certified bounds stay finite.
pub const MAX_FORCE_N: f64 = 1e9;

impl OptimiseSettings {
    /// Checks every field; the error names it relative to these settings (`terms`).
    ///
    /// ```
    /// let mut s = tether_optim::OptimiseSettings::default();
    /// s.terms = 0;
    /// assert_eq!(s.validate().unwrap_err().to_string(),
    ///            "terms: must be >= 2 for family cosine, got 0");
    /// ```
    pub fn validate(&self) -> Result<()> {
        if self.model != "rigid" {
            return Err(OptimError::invalid(
                "model",
                format!("{:?}", self.model),
                "must be \"rigid\" (the only model the optimiser supports so far)",
            ));
        }
        let least = match self.family {
            Family::Cosine => 2,
            Family::OddCosine => 1,
        };
        if self.terms < least {
            return Err(OptimError::invalid(
                "terms",
                self.terms,
                format!("must be >= {least} for family {}", self.family.name()),
            ));
        }
        if self.terms > MAX_TERMS {
            return Err(OptimError::invalid(
                "terms",
                self.terms,
                format!("must be <= {MAX_TERMS}"),
            ));
        }
        self.thrust_n.validate()?;
        non_negative("min_tension_n", self.min_tension_n, "N")?;
        at_most(
            "min_tension_n",
            self.min_tension_n,
            MAX_FORCE_N,
            "N",
            "MAX_FORCE_N",
        )?;
        if let Some(v) = self.max_reel_speed_mps {
            positive("max_reel_speed_mps", v, "m/s")?;
            at_most(
                "max_reel_speed_mps",
                v,
                MAX_REEL_SPEED_MPS,
                "m/s",
                "beyond any winch; omit the key for no limit",
            )?;
        }
        if let Some(a) = self.max_reel_accel_mps2 {
            positive("max_reel_accel_mps2", a, "m/s²")?;
            at_most(
                "max_reel_accel_mps2",
                a,
                MAX_REEL_ACCEL_MPS2,
                "m/s²",
                "beyond any winch; omit the key for no limit",
            )?;
        }
        count_in("samples", self.samples, 8, MAX_SAMPLES)?;
        if self.samples * self.terms > MAX_LP_SIZE {
            return Err(OptimError::invalid(
                "samples",
                self.samples,
                format!(
                    "must be <= {} with {} terms (samples × terms <= {MAX_LP_SIZE}: the LP is \
                     dense, and the exchange adds the points it needs)",
                    MAX_LP_SIZE / self.terms,
                    self.terms
                ),
            ));
        }
        positive("tolerance_n", self.tolerance_n, "N")?;
        Ok(())
    }
}

impl ThrustSpec {
    /// Checks the thrust; errors name `thrust_n` or `thrust_n.min` / `thrust_n.max`.
    pub fn validate(&self) -> Result<()> {
        match *self {
            ThrustSpec::Fixed(f) => {
                positive("thrust_n", f, "N")?;
                at_most("thrust_n", f, MAX_FORCE_N, "N", "MAX_FORCE_N")
            }
            ThrustSpec::Range(r) => {
                non_negative("thrust_n.min", r.min, "N")?;
                positive("thrust_n.max", r.max, "N")?;
                at_most("thrust_n.max", r.max, MAX_FORCE_N, "N", "MAX_FORCE_N")?;
                if r.min > r.max {
                    return Err(OptimError::invalid(
                        "thrust_n.min",
                        num(r.min),
                        format!("must be <= thrust_n.max ({} N)", num(r.max)),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// A complete problem: the system (Table 1 by default) and the settings.
///
/// `system.thrust_n` is ignored: the thrust is `settings.thrust_n` (fixed or free). The tether's
/// stiffness and damping are unused by the rigid model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// The two-body system (masses, L0, t_k).
    pub system: SystemParams,
    /// What to optimise and under which constraints.
    #[serde(default)]
    pub settings: OptimiseSettings,
}

impl Problem {
    /// Table 1 with default settings.
    pub fn table1() -> Self {
        Self {
            system: SystemParams::table1(),
            settings: OptimiseSettings::default(),
        }
    }

    /// Validates the problem; errors name `system.…` or `settings.…` (the two parts of its
    /// input).
    ///
    /// ```
    /// let mut p = tether_optim::Problem::table1();
    /// p.settings.samples = 4;
    /// let e = p.validate().unwrap_err();
    /// assert_eq!(e.field().unwrap().to_string(), "settings.samples");
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.system
            .validate()
            .map_err(|e| OptimError::from(e.within("system")))?;
        self.settings.validate().map_err(|e| e.within("settings"))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn json_forms() {
        let s: OptimiseSettings = serde_json::from_str(r#"{"thrust_n": 100}"#).unwrap();
        assert_eq!(s.thrust_n, ThrustSpec::Fixed(100.0));
        let s: OptimiseSettings = serde_json::from_str(
            r#"{"thrust_n": {"min": 5, "max": 50}, "family": "odd_cosine", "objective": "work"}"#,
        )
        .unwrap();
        assert_eq!(s.thrust_n.bounds(), (5.0, 50.0));
        assert_eq!(s.family, Family::OddCosine);
        assert_eq!(s.objective, Objective::Work);
        assert!(serde_json::from_str::<OptimiseSettings>(r#"{"bogus": 1}"#).is_err());
        let s: OptimiseSettings = serde_json::from_str(r#"{"model": "viscoelastic"}"#).unwrap();
        let e = s.validate().unwrap_err().to_string();
        assert!(e.starts_with("model: must be \"rigid\""), "{e}");
        let p: Problem = serde_json::from_str(
            r#"{"system": {"tug_mass_kg": 756, "debris_mass_kg": 1720, "thrust_n": 100,
                "initial_length_m": 20, "duration_s": 50,
                "tether": {"stiffness_n": 6000, "damping_ns": 4000}}}"#,
        )
        .unwrap();
        assert_eq!(p, Problem::table1());
    }
}
