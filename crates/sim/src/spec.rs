//! How laws are written down in a config: [`LawSpec`] (any family), [`SeriesSpec`] (the two
//! cosine-series families, the only ones a feedforward law's reference may take), and the
//! feedforward law's optional shaping and winch limits ([`FeedforwardOptions`], [`WinchLimits`]).
//! Plain data with validation; the laws built from them live in [`crate::series`],
//! [`crate::feedforward`] and [`crate::law`].

use crate::error::{optional_positive, Result, SimError};
use crate::feedback_spec::{FeedbackGains, FeedbackOptions, Sensors, WinchDrive};
use serde::{Deserialize, Serialize};
use std::ops::Deref;

/// How a law is written down in a config: the family and its coefficients.
///
/// JSON: `{"family": "odd_cosine", "coefficients": [1.0]}`,
/// `{"family": "cosine", "coefficients": [c0, c1, …, cK]}` or
/// `{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]},
/// "shaping_time_s": null, "max_reel_speed_mps": null, "max_reel_accel_mps2": null}` (the last
/// three optional).
///
/// This enum is the one shape of a law: its JSON Schema is derived from it, and it is read
/// through a private flat struct so that an error inside a law keeps its path.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(tag = "family", rename_all = "snake_case", deny_unknown_fields)]
pub enum LawSpec {
    /// The paper's series (5): L = L0/2 (1 + Σ_{i=0}^{n} a_{2i+1} cos((2i+1)ωt)), with
    /// coefficients `[a1, a3, …, a_{2n+1}]` summing to 1 (eq. (7), sum from i = 0).
    OddCosine {
        /// `[a1, a3, …]`.
        coefficients: Vec<f64>,
    },
    /// A full cosine series L = L0/2 (c0 + Σ_{k=1}^{K} c_k cos kωt) with coefficients
    /// `[c0, c1, …, cK]`, subject to L(0) = L0 (Σ c_k = 2) and L(t_k) = 0 (Σ (−1)^k c_k = 0).
    Cosine {
        /// `[c0, c1, …, cK]`.
        coefficients: Vec<f64>,
    },
    /// The elastic feedforward law ([`FeedforwardLaw`](crate::feedforward::FeedforwardLaw)): the unstretched length that makes the
    /// viscoelastic tether reproduce the rigid tension of `reference` (a cosine-series law,
    /// scaled to start at the captured separation), optionally shaped and winch-limited
    /// ([`FeedforwardOptions`]). Built with [`LengthLaw::build`](crate::law::LengthLaw::build), since it needs the system and
    /// the capture state. Construct it in code with [`LawSpec::elastic_feedforward`].
    ElasticFeedforward {
        /// The rigid reference: an `odd_cosine` or `cosine` law ([`SeriesSpec`]: another
        /// feedforward law cannot be a reference).
        reference: SeriesSpec,
        /// Shaping time τ (s) of the start transient; default `null` (the natural transient).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        shaping_time_s: Option<f64>,
        /// Largest reel speed |L̇| (m/s); default `null` (unlimited).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_reel_speed_mps: Option<f64>,
        /// Largest reel acceleration |L̈| (m/s²); default `null` (unlimited).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_reel_accel_mps2: Option<f64>,
    },
    /// A closed loop on measured tension (docs/feedback.md): the winch's rate command
    /// u = L̇_ref + τ L̈_ref + k_T (T_m − T_ref) + k_L (L_ref − L_m), the feedback part sampled
    /// and held, with the rigid tension T_ref of `reference` at the system's masses. Built with
    /// [`LengthLaw::build`](crate::law::LengthLaw::build); runs on the viscoelastic model only.
    /// Construct it in code with [`LawSpec::tension_feedback`].
    TensionFeedback {
        /// The reference law: any family but `tension_feedback`.
        reference: Box<LawSpec>,
        /// Gains, winch, sensors and the noise seed.
        #[serde(flatten)]
        options: FeedbackOptions,
    },
}

impl<'de> Deserialize<'de> for LawSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        RawLaw::deserialize(d)?
            .try_into()
            .map_err(serde::de::Error::custom)
    }
}

/// The family names of a law, as JSON writes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FamilyName {
    OddCosine,
    Cosine,
    ElasticFeedforward,
    TensionFeedback,
}

/// A law as read: one flat object whose `family` says which keys it may have. Read through
/// a plain struct (not serde's internally tagged enum, which buffers the object) so that an
/// error inside it keeps its path (`law.coefficients[0]`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLaw {
    family: FamilyName,
    #[serde(default)]
    coefficients: Option<Vec<f64>>,
    #[serde(default)]
    reference: Option<Box<LawSpec>>,
    #[serde(default)]
    shaping_time_s: Option<f64>,
    #[serde(default)]
    max_reel_speed_mps: Option<f64>,
    #[serde(default)]
    max_reel_accel_mps2: Option<f64>,
    #[serde(default)]
    gains: Option<FeedbackGains>,
    #[serde(default)]
    winch: Option<WinchDrive>,
    #[serde(default)]
    sensors: Option<Sensors>,
    #[serde(default)]
    seed: Option<u64>,
}

impl RawLaw {
    /// The keys given that only a `tension_feedback` law has.
    fn feedback_keys(&self) -> [(&'static str, bool); 4] {
        [
            ("gains", self.gains.is_some()),
            ("winch", self.winch.is_some()),
            ("sensors", self.sensors.is_some()),
            ("seed", self.seed.is_some()),
        ]
    }
}

impl TryFrom<RawLaw> for LawSpec {
    type Error = String;

    fn try_from(r: RawLaw) -> std::result::Result<Self, String> {
        let feedforward_keys = [
            ("shaping_time_s", r.shaping_time_s.is_some()),
            ("max_reel_speed_mps", r.max_reel_speed_mps.is_some()),
            ("max_reel_accel_mps2", r.max_reel_accel_mps2.is_some()),
        ];
        let feedback_keys = r.feedback_keys();
        let series = |coefficients: Option<Vec<f64>>, name: &str| {
            let reference = [("reference", r.reference.is_some())];
            let mut extra = reference
                .iter()
                .chain(&feedforward_keys)
                .chain(&feedback_keys);
            if let Some((key, _)) = extra.find(|(_, given)| *given) {
                return Err(format!(
                    "unknown field `{key}`: a {name} law has only `coefficients`"
                ));
            }
            coefficients.ok_or_else(|| "missing field `coefficients`".to_string())
        };
        match r.family {
            FamilyName::OddCosine => Ok(Self::OddCosine {
                coefficients: series(r.coefficients.clone(), "odd_cosine")?,
            }),
            FamilyName::Cosine => Ok(Self::Cosine {
                coefficients: series(r.coefficients.clone(), "cosine")?,
            }),
            FamilyName::ElasticFeedforward => {
                if r.coefficients.is_some() {
                    return Err(
                        "unknown field `coefficients`: an elastic_feedforward law takes \
                                its coefficients in `reference`"
                            .into(),
                    );
                }
                if let Some((key, _)) = feedback_keys.iter().find(|(_, given)| *given) {
                    return Err(format!(
                        "unknown field `{key}`: only a tension_feedback law has it"
                    ));
                }
                let reference = r
                    .reference
                    .ok_or_else(|| "missing field `reference`".to_string())?;
                Ok(Self::ElasticFeedforward {
                    reference: SeriesSpec::new(*reference)
                        .map_err(|e| e.within("reference").to_string())?,
                    shaping_time_s: r.shaping_time_s,
                    max_reel_speed_mps: r.max_reel_speed_mps,
                    max_reel_accel_mps2: r.max_reel_accel_mps2,
                })
            }
            FamilyName::TensionFeedback => {
                let own = [("coefficients", r.coefficients.is_some())];
                if let Some((key, _)) = own.iter().chain(&feedforward_keys).find(|(_, g)| *g) {
                    return Err(format!(
                        "unknown field `{key}`: a tension_feedback law has `reference`, \
                         `gains`, `winch`, `sensors` and `seed`"
                    ));
                }
                let missing = |key: &str| format!("missing field `{key}`");
                let reference = r.reference.ok_or_else(|| missing("reference"))?;
                if matches!(*reference, Self::TensionFeedback { .. }) {
                    return Err(format!(
                        "reference.family: {NESTED_FEEDBACK}, got tension_feedback"
                    ));
                }
                Ok(Self::TensionFeedback {
                    reference,
                    options: FeedbackOptions {
                        gains: r.gains.ok_or_else(|| missing("gains"))?,
                        winch: r.winch.ok_or_else(|| missing("winch"))?,
                        sensors: r.sensors.ok_or_else(|| missing("sensors"))?,
                        seed: r.seed.unwrap_or_default(),
                    },
                })
            }
        }
    }
}

/// The requirement on a feedback law's reference.
pub(crate) const NESTED_FEEDBACK: &str =
    "a tension_feedback law's reference must be an open-loop law (odd_cosine, cosine or \
     elastic_feedforward)";

impl LawSpec {
    /// The paper's law (8), L = L0/2 (1 + cos ωt).
    pub fn paper_law8() -> Self {
        Self::OddCosine {
            coefficients: vec![1.0],
        }
    }

    /// The elastic feedforward law on `reference` with `options` (shaping and winch limits;
    /// `FeedforwardOptions::default()` for the plain law). `reference` is a [`SeriesSpec`] or
    /// anything that converts into one (a `LawSpec` contributes its series shape: see
    /// [`SeriesSpec::series_of`]).
    pub fn elastic_feedforward(
        reference: impl Into<SeriesSpec>,
        options: FeedforwardOptions,
    ) -> Self {
        Self::ElasticFeedforward {
            reference: reference.into(),
            shaping_time_s: options.shaping_time_s,
            max_reel_speed_mps: options.max_reel_speed_mps,
            max_reel_accel_mps2: options.max_reel_accel_mps2,
        }
    }

    /// The `tension_feedback` law on `reference` (an open-loop law) with `options`.
    pub fn tension_feedback(reference: LawSpec, options: FeedbackOptions) -> Self {
        Self::TensionFeedback {
            reference: Box::new(reference),
            options,
        }
    }

    /// The gains, winch, sensors and seed of a `tension_feedback` spec (`None` otherwise).
    pub fn feedback_options(&self) -> Option<&FeedbackOptions> {
        match self {
            Self::TensionFeedback { options, .. } => Some(options),
            _ => None,
        }
    }

    /// The shaping and winch limits of an `elastic_feedforward` spec (`None` for the series
    /// families).
    pub fn feedforward_options(&self) -> Option<FeedforwardOptions> {
        match self {
            Self::ElasticFeedforward {
                shaping_time_s,
                max_reel_speed_mps,
                max_reel_accel_mps2,
                ..
            } => Some(FeedforwardOptions {
                shaping_time_s: *shaping_time_s,
                max_reel_speed_mps: *max_reel_speed_mps,
                max_reel_accel_mps2: *max_reel_accel_mps2,
            }),
            _ => None,
        }
    }

    /// The coefficients as written; for `elastic_feedforward`, those of its reference (the
    /// shape of the rigid reference, not of the commanded length).
    pub fn coefficients(&self) -> &[f64] {
        match self {
            Self::OddCosine { coefficients } | Self::Cosine { coefficients } => coefficients,
            Self::ElasticFeedforward { reference, .. } => reference.coefficients(),
            Self::TensionFeedback { reference, .. } => reference.coefficients(),
        }
    }

    /// The family's config name.
    pub fn family_name(&self) -> &'static str {
        match self {
            Self::OddCosine { .. } => "odd_cosine",
            Self::Cosine { .. } => "cosine",
            Self::ElasticFeedforward { .. } => "elastic_feedforward",
            Self::TensionFeedback { .. } => "tension_feedback",
        }
    }

    /// Whether this is a cosine-series family (`odd_cosine` or `cosine`), which
    /// [`SeriesLaw::new`](crate::series::SeriesLaw::new) and [`LengthLaw::from_spec`](crate::law::LengthLaw::from_spec) accept.
    pub fn is_series(&self) -> bool {
        matches!(self, Self::OddCosine { .. } | Self::Cosine { .. })
    }

    /// Full cosine coefficients c_k (k = 0..K) with L = L0/2 Σ c_k cos kωt, before validation.
    /// For `elastic_feedforward`, those of its reference (whose L0 is the captured separation).
    pub fn full_cosine_coefficients(&self) -> Vec<f64> {
        match self {
            Self::ElasticFeedforward { reference, .. } => reference.full_cosine_coefficients(),
            Self::TensionFeedback { reference, .. } => reference.full_cosine_coefficients(),
            Self::OddCosine { coefficients } => {
                let n = coefficients.len();
                let mut c = vec![0.0; 2 * n.max(1)];
                c[0] = 1.0;
                for (i, a) in coefficients.iter().enumerate() {
                    c[2 * i + 1] = *a;
                }
                c
            }
            Self::Cosine { coefficients } => coefficients.clone(),
        }
    }
}

/// A cosine-series spec: a [`LawSpec`] of family `odd_cosine` or `cosine`, never
/// `elastic_feedforward` (checked when it is made). The reference of a feedforward law.
///
/// JSON: the same as the series families of [`LawSpec`]; any other family is rejected with an
/// error naming `reference.family` (so `law.reference.family` in a config).
///
/// ```
/// use tether_sim::{LawSpec, SeriesSpec};
/// let s = SeriesSpec::new(LawSpec::paper_law8())?;
/// assert_eq!(s.family_name(), "odd_cosine"); // reads through to the LawSpec
/// let nested = LawSpec::elastic_feedforward(s.clone(), Default::default());
/// let e = SeriesSpec::new(nested).unwrap_err();
/// assert_eq!(e.field().map(|f| f.to_string()).as_deref(), Some("family"));
/// # Ok::<(), tether_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct SeriesSpec(Box<LawSpec>);

/// The error text for a feedforward law where a series spec is needed.
const SERIES_FAMILY_NEEDED: &str =
    "must be a cosine-series family (odd_cosine or cosine); a feedforward law's reference \
     cannot itself be elastic_feedforward";

impl SeriesSpec {
    /// The series spec `spec`, or [`SimError::UnsupportedLaw`] naming `family` if it is an
    /// `elastic_feedforward` law.
    pub fn new(spec: LawSpec) -> Result<Self> {
        if spec.is_series() {
            Ok(Self(Box::new(spec)))
        } else {
            Err(SimError::unsupported_law(
                "family",
                spec.family_name(),
                SERIES_FAMILY_NEEDED,
            ))
        }
    }

    /// The paper's law (8) as a series spec.
    pub fn paper_law8() -> Self {
        Self(Box::new(LawSpec::paper_law8()))
    }

    /// The series shape `spec` carries: itself if it is a series family, its reference if it
    /// is a feedforward law (whose shaping and limits are then dropped). Never fails, so a
    /// nested feedforward law cannot be formed.
    pub fn series_of(spec: LawSpec) -> Self {
        match spec {
            LawSpec::ElasticFeedforward { reference, .. } => reference,
            LawSpec::TensionFeedback { reference, .. } => Self::series_of(*reference),
            other => Self(Box::new(other)),
        }
    }

    /// The spec as a [`LawSpec`].
    pub fn as_law_spec(&self) -> &LawSpec {
        &self.0
    }

    /// The spec as an owned [`LawSpec`].
    pub fn into_law_spec(self) -> LawSpec {
        *self.0
    }
}

impl Deref for SeriesSpec {
    type Target = LawSpec;
    fn deref(&self) -> &LawSpec {
        &self.0
    }
}

impl AsRef<LawSpec> for SeriesSpec {
    fn as_ref(&self) -> &LawSpec {
        &self.0
    }
}

impl From<LawSpec> for SeriesSpec {
    /// [`SeriesSpec::series_of`].
    fn from(spec: LawSpec) -> Self {
        Self::series_of(spec)
    }
}

impl From<SeriesSpec> for LawSpec {
    fn from(spec: SeriesSpec) -> Self {
        spec.into_law_spec()
    }
}

impl<'de> Deserialize<'de> for SeriesSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        // A series spec is read as a feedforward law's `reference`; serde's own path stops at
        // the enclosing (internally tagged) law, so the message names the field from there.
        let spec = LawSpec::deserialize(d)?;
        Self::new(spec).map_err(|e| serde::de::Error::custom(e.within("reference")))
    }
}

/// A series spec's schema is [`LawSpec`]'s without the `elastic_feedforward` family (derived,
/// so the two cannot drift apart).
impl schemars::JsonSchema for SeriesSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "SeriesSpec".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let mut schema = LawSpec::json_schema(generator);
        if let Some(families) = schema.get_mut("oneOf").and_then(|v| v.as_array_mut()) {
            families.retain(|f| {
                let family = f
                    .pointer("/properties/family/const")
                    .and_then(|v| v.as_str());
                !matches!(family, Some("elastic_feedforward" | "tension_feedback"))
            });
        }
        if let Some(m) = schema.as_object_mut() {
            m.insert(
                "description".into(),
                "A cosine-series law (`odd_cosine` or `cosine`): the reference of a feedforward \
                 law."
                    .into(),
            );
        }
        schema
    }
}

/// The optional shaping and winch limits of an elastic feedforward law: the keys of
/// `{"family": "elastic_feedforward", …}` beside `reference`. All `null` (the default) gives the
/// plain feedforward law.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FeedforwardOptions {
    /// Duration τ (s) of the smooth transition from the capture strain to the periodic
    /// solution, replacing the natural transient e^{−EA t/C}; default `null` (natural).
    pub shaping_time_s: Option<f64>,
    /// Largest reel speed |L̇| (m/s); default `null` (unlimited).
    pub max_reel_speed_mps: Option<f64>,
    /// Largest reel acceleration |L̈| (m/s²); default `null` (unlimited).
    pub max_reel_accel_mps2: Option<f64>,
}

impl FeedforwardOptions {
    /// Checks each option (finite and > 0 when given), naming it relative to the law
    /// (`shaping_time_s`, `max_reel_speed_mps`, `max_reel_accel_mps2`).
    pub fn validate(&self) -> Result<()> {
        optional_positive("shaping_time_s", self.shaping_time_s)?;
        self.limits().validate()
    }

    /// The winch limits.
    pub fn limits(&self) -> WinchLimits {
        WinchLimits {
            max_reel_speed_mps: self.max_reel_speed_mps,
            max_reel_accel_mps2: self.max_reel_accel_mps2,
        }
    }
}

/// Optional limits of the winch that sets the unstretched length. `None` means unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct WinchLimits {
    /// Largest reel speed |L̇| (m/s), pay-out and reel-in alike; default `null` (unlimited).
    pub max_reel_speed_mps: Option<f64>,
    /// Largest reel acceleration |L̈| (m/s²); default `null` (unlimited: the limiter then uses
    /// [`crate::winch::DERIVED_ACCEL_FACTOR`] times the target's largest |L̈*|).
    pub max_reel_accel_mps2: Option<f64>,
}

impl WinchLimits {
    /// Checks both limits (finite and > 0 when given), naming the field
    /// (`max_reel_speed_mps`, `max_reel_accel_mps2`).
    pub fn validate(&self) -> Result<()> {
        optional_positive("max_reel_speed_mps", self.max_reel_speed_mps)?;
        optional_positive("max_reel_accel_mps2", self.max_reel_accel_mps2)
    }

    /// Whether any limit is set.
    pub fn is_limited(&self) -> bool {
        self.max_reel_speed_mps.is_some() || self.max_reel_accel_mps2.is_some()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn series_spec_schema_has_only_the_series_families() {
        let schema = serde_json::to_string(&schemars::schema_for!(SeriesSpec)).unwrap();
        assert!(
            schema.contains("odd_cosine") && schema.contains("\"cosine\""),
            "{schema}"
        );
        assert!(!schema.contains("elastic_feedforward"), "{schema}");
        // The reference inside a feedforward law's schema is the series spec.
        let law = serde_json::to_string(&schemars::schema_for!(LawSpec)).unwrap();
        assert!(law.contains("SeriesSpec"), "{law}");
    }

    #[test]
    fn series_spec_json_is_the_law_spec_json() {
        let text = r#"{"family":"cosine","coefficients":[1.0,1.0]}"#;
        let s: SeriesSpec = serde_json::from_str(text).unwrap();
        assert_eq!(serde_json::to_string(&s).unwrap(), text);
        assert_eq!(s.family_name(), "cosine");
        let ff = LawSpec::elastic_feedforward(s, FeedforwardOptions::default());
        let back: LawSpec = serde_json::from_str(&serde_json::to_string(&ff).unwrap()).unwrap();
        assert_eq!(back, ff);
        // A feedforward law given where a series is taken contributes its series shape.
        assert_eq!(
            SeriesSpec::series_of(ff).as_law_spec().family_name(),
            "cosine"
        );
    }
}
