//! The `tension_feedback` law built ([`FeedbackLaw`]): its open-loop reference, the reference
//! tension T_ref (the rigid closed form, eq. (10), at the system's masses when it was built),
//! the gains and the rate command (docs/feedback.md). The closed-loop run is
//! [`crate::closed_loop`]; the sensors are [`crate::sensor`].

use crate::error::{Result, SimError};
use crate::feedback_spec::{CommandForm, FeedbackOptions};
use crate::feedforward::FeedforwardLaw;
use crate::initial::InitialState;
use crate::input::Input;
use crate::noise::NoiseStream;
use crate::params::SystemParams;
use crate::series::{LawEval, SeriesLaw};
use crate::spec::{LawSpec, NESTED_FEEDBACK};

/// How many reference durations a closed-loop run may last before it ends without docking
/// ([`crate::EndReason::TimeLimit`]): the loop, not the reference, decides when L reaches the
/// floor, and a saturated or badly tuned winch may never take it there.
pub const HORIZON_FACTOR: f64 = 2.0;

/// The open-loop law a feedback law follows.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// A cosine series.
    Series(SeriesLaw),
    /// The elastic feedforward law.
    Feedforward(Box<FeedforwardLaw>),
}

/// The `tension_feedback` law: the winch's rate command
/// u(t) = L̇_ref(t) + c_k on [t_k, t_{k+1}), with the feedback part
/// c_k = k_T (T_m,k − T_ref(t_k)) + k_L (L_ref(t_k) − L_k) computed from the measurement of
/// sample k − d and held; lag compensated ([`CommandForm::LagCompensated`]) the command adds
/// τ L̈_ref(t) and takes the references at the measurement's time, so that the lagged winch
/// follows L_ref exactly while it is not saturated.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackLaw {
    reference: Reference,
    options: FeedbackOptions,
    noise: NoiseStream,
    /// M and F/m1 of the system the law was built for (T_ref of a series reference).
    reduced_mass: f64,
    thrust_accel: f64,
}

impl FeedbackLaw {
    /// Builds the law on `reference` for a system and a capture state. Errors name their
    /// input first: `law.gains.k_t`, `law.winch.time_constant_s`, …, and `law.reference.…` for
    /// the reference (built as [`crate::LengthLaw::build`] builds it).
    pub fn build(
        reference: &LawSpec,
        options: &FeedbackOptions,
        params: &SystemParams,
        initial: &InitialState,
    ) -> Result<Self> {
        params.validate().map_err(|e| e.within(Input::System))?;
        options.validate().map_err(|e| e.within(Input::Law))?;
        let reference = match reference {
            LawSpec::TensionFeedback { .. } => {
                return Err(SimError::unsupported_law(
                    Input::Law.field("reference.family"),
                    reference.family_name(),
                    NESTED_FEEDBACK,
                ))
            }
            LawSpec::ElasticFeedforward { reference: r, .. } => {
                let ff = FeedforwardLaw::with_options(
                    r.as_law_spec(),
                    &reference.feedforward_options().unwrap_or_default(),
                    params,
                    initial,
                )
                .map_err(|e| e.nested_in(Input::Law, "reference"))?;
                Reference::Feedforward(Box::new(ff))
            }
            series => Reference::Series(
                SeriesLaw::new(series, params.initial_length_m, params.duration_s)
                    .map_err(|e| e.within("reference").within(Input::Law))?,
            ),
        };
        Ok(Self {
            reference,
            options: options.clone(),
            noise: NoiseStream::new(options.seed),
            reduced_mass: params.reduced_mass(),
            thrust_accel: params.thrust_n / params.tug_mass_kg,
        })
    }

    /// The same law with its sensor noise drawn from `noise` instead of the stream of its
    /// seed. (A dispersion gives each sample a seed of its own in the law's spec instead, so
    /// that the sample's law can be printed and run again.)
    #[must_use]
    pub fn with_noise(mut self, noise: NoiseStream) -> Self {
        self.noise = noise;
        self
    }

    /// The gains, winch, sensors and seed.
    pub fn options(&self) -> &FeedbackOptions {
        &self.options
    }

    /// The open-loop reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The sensor noise stream.
    pub fn noise(&self) -> NoiseStream {
        self.noise
    }

    /// The reference's duration (s): L_ref reaches zero there.
    pub fn reference_duration(&self) -> f64 {
        match &self.reference {
            Reference::Series(s) => s.duration(),
            Reference::Feedforward(f) => f.duration(),
        }
    }

    /// The longest a closed-loop run may last (s): [`HORIZON_FACTOR`] reference durations.
    pub fn horizon(&self) -> f64 {
        HORIZON_FACTOR * self.reference_duration()
    }

    /// L_ref and its derivatives at `t`; after the reference's duration, its final length with
    /// zero rates.
    #[inline]
    pub fn reference_eval(&self, t: f64) -> LawEval {
        let tk = self.reference_duration();
        let at = |t: f64| match &self.reference {
            Reference::Series(s) => s.eval(t),
            Reference::Feedforward(f) => f.eval(t),
        };
        if t < tk {
            at(t)
        } else {
            LawEval {
                l: at(tk).l,
                ldot: 0.0,
                lddot: 0.0,
                jerk: 0.0,
            }
        }
    }

    /// T_ref(t) (N): the rigid tension of the reference, eq. (10), at the masses and thrust of
    /// the system the law was built for (a feedforward reference's own T_ref).
    pub fn reference_tension(&self, t: f64) -> f64 {
        self.reference_tension_at(t, &self.reference_eval(t))
    }

    /// [`Self::reference_tension`] at `t` with the reference evaluated there (`r`, from
    /// [`Self::reference_eval`]`(t)`), so a controller instant evaluates it once.
    pub(crate) fn reference_tension_at(&self, t: f64, r: &LawEval) -> f64 {
        match &self.reference {
            Reference::Series(_) => self.reduced_mass * (self.thrust_accel - r.lddot),
            Reference::Feedforward(f) => f.reference_tension(t),
        }
    }

    /// The feedforward part of the command at `t` with the reference evaluated there: L̇_ref,
    /// plus τ L̈_ref when the lag is compensated ([`CommandForm`]).
    #[inline]
    pub fn feedforward(&self, reference: &LawEval) -> f64 {
        match self.options.command {
            CommandForm::Plain => reference.ldot,
            CommandForm::LagCompensated => {
                reference.ldot + self.options.winch.time_constant_s * reference.lddot
            }
        }
    }

    /// The feedback part c_k applied from `t_k`, from a measurement taken at `measured_at`
    /// of tension `tension_n` and length `length_m`: against the references at t_k (the
    /// family's formula) or, lag compensated, at the measurement's own instant.
    pub fn correction(&self, t_k: f64, measured_at: f64, tension_n: f64, length_m: f64) -> f64 {
        self.correction_at(
            t_k,
            measured_at,
            tension_n,
            length_m,
            &self.reference_eval(t_k),
        )
    }

    /// [`Self::correction`] with the reference evaluated at t_k given (`r_k`, from
    /// [`Self::reference_eval`]`(t_k)`).
    pub(crate) fn correction_at(
        &self,
        t_k: f64,
        measured_at: f64,
        tension_n: f64,
        length_m: f64,
        r_k: &LawEval,
    ) -> f64 {
        let (k_t, k_l) = self.options.gains.at(t_k);
        let (t_ref, l_ref) = match self.options.command {
            CommandForm::Plain => (self.reference_tension_at(t_k, r_k), r_k.l),
            CommandForm::LagCompensated => {
                let r = self.reference_eval(measured_at);
                (self.reference_tension_at(measured_at, &r), r.l)
            }
        };
        k_t * (tension_n - t_ref) + k_l * (l_ref - length_m)
    }
}
