//! Any length law the models accept ([`LengthLaw`]): a cosine series ([`crate::series`]) or the
//! elastic feedforward law built on a series reference ([`crate::feedforward`]). The spec types
//! and the series law are re-exported here under their historical paths.

use crate::error::Result;
use crate::feedback::FeedbackLaw;
use crate::feedforward::FeedforwardLaw;
use crate::initial::InitialState;
use crate::input::Input;
use crate::params::SystemParams;
pub use crate::series::{LawEval, SeriesLaw, BOUNDARY_TOLERANCE};
pub use crate::spec::{LawSpec, SeriesSpec};

/// Any length law the models accept.
// The series law is kept inline (no indirection on the integrators' hot path); the larger,
// rarer feedforward law is boxed. The series variant outgrew clippy's threshold only because
// its stored `LawSpec` gained the feedforward options.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum LengthLaw {
    /// A cosine series ([`SeriesLaw`]).
    Series(SeriesLaw),
    /// The elastic feedforward law ([`FeedforwardLaw`]).
    Feedforward(Box<FeedforwardLaw>),
    /// A closed loop on measured tension ([`FeedbackLaw`]): run by its own driver, its
    /// [`eval`](Self::eval) is the reference's.
    Feedback(Box<FeedbackLaw>),
}

impl LengthLaw {
    /// Builds a cosine-series law for initial length `l0` and duration `tk`. Errors name fields
    /// relative to the law (`coefficients`, …). An `elastic_feedforward` spec is an error
    /// (field `family`): it needs the system and the capture state, so use [`Self::build`].
    pub fn from_spec(spec: &LawSpec, l0: f64, tk: f64) -> Result<Self> {
        Ok(Self::Series(SeriesLaw::new(spec, l0, tk)?))
    }

    /// Builds the law of any family for a system and a capture state. The series families
    /// use `params.initial_length_m` and `params.duration_s` (as [`Self::from_spec`]; the
    /// initial state is not looked at); `elastic_feedforward` builds a [`FeedforwardLaw`].
    ///
    /// Errors name their input first ([`Input`]): `system.…`, `initial_state.…`, and `law.…`
    /// (e.g. `law.coefficients`, `law.reference.family`); a caller that holds an input
    /// elsewhere places it with [`SimError::split`](crate::SimError::split).
    ///
    /// ```
    /// use tether_sim::*;
    /// let spec: LawSpec = serde_json::from_str(
    ///     r#"{"family": "elastic_feedforward", "reference": {"family": "odd_cosine", "coefficients": [1.0]}}"#,
    /// ).unwrap();
    /// let p = SystemParams::table1();
    /// let law = LengthLaw::build(&spec, &p, &InitialState::stretched(20.0, 1.15))?;
    /// assert!(law.as_series().is_none() && law.as_feedforward().is_some());
    /// # Ok::<(), SimError>(())
    /// ```
    pub fn build(spec: &LawSpec, params: &SystemParams, initial: &InitialState) -> Result<Self> {
        match spec {
            LawSpec::TensionFeedback { reference, options } => Ok(Self::Feedback(Box::new(
                FeedbackLaw::build(reference, options, params, initial)?,
            ))),
            LawSpec::ElasticFeedforward { reference, .. } => {
                let options = spec.feedforward_options().unwrap_or_default();
                Ok(Self::Feedforward(Box::new(FeedforwardLaw::with_options(
                    reference.as_law_spec(),
                    &options,
                    params,
                    initial,
                )?)))
            }
            _ => {
                params.validate().map_err(|e| e.within(Input::System))?;
                Self::from_spec(spec, params.initial_length_m, params.duration_s)
                    .map_err(|e| e.within(Input::Law))
            }
        }
    }

    /// L, L̇, L̈ and jerk at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> LawEval {
        match self {
            Self::Series(s) => s.eval(t),
            Self::Feedforward(f) => f.eval(t),
            Self::Feedback(f) => f.reference_eval(t),
        }
    }

    /// Duration (s) at which the law reaches zero length: t_k, or for a winch-limited
    /// feedforward law the time its lagging length reaches 0 (possibly after t_k); for a
    /// feedback law the longest its run may last ([`FeedbackLaw::horizon`]).
    pub fn duration(&self) -> f64 {
        match self {
            Self::Series(s) => s.duration(),
            Self::Feedforward(f) => f.duration(),
            Self::Feedback(f) => f.horizon(),
        }
    }

    /// The series law, if this is one (`None` for the feedforward law, whose length is not a
    /// cosine series).
    pub fn as_series(&self) -> Option<&SeriesLaw> {
        match self {
            Self::Series(s) => Some(s),
            Self::Feedforward(_) | Self::Feedback(_) => None,
        }
    }

    /// The feedforward law, if this is one.
    pub fn as_feedforward(&self) -> Option<&FeedforwardLaw> {
        match self {
            Self::Feedforward(f) => Some(f),
            Self::Series(_) | Self::Feedback(_) => None,
        }
    }

    /// The feedback law, if this is one.
    pub fn as_feedback(&self) -> Option<&FeedbackLaw> {
        match self {
            Self::Feedback(f) => Some(f),
            Self::Series(_) | Self::Feedforward(_) => None,
        }
    }
}
