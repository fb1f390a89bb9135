//! The one error type of `tether-optim`: invalid settings (naming the field and value), wrapped
//! simulation errors, and solver failures. An infeasible problem is *not* an error: it is a
//! [`crate::Solution`] with status `infeasible`.

use tether_sim::FieldPath;
use thiserror::Error;

/// Errors from setting up or running an optimisation.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimError {
    /// A setting is out of its allowed range.
    #[error("{field}: {requirement}, got {value}")]
    InvalidSetting {
        /// Path of the setting, e.g. `terms`.
        field: FieldPath,
        /// The rejected value, as written.
        value: String,
        /// What the value must satisfy.
        requirement: String,
    },
    /// The system parameters or a law were rejected by `tether-sim`.
    #[error(transparent)]
    Sim(#[from] tether_sim::SimError),
    /// The LP solver could not be set up (this is a bug, not a property of the problem).
    #[error("LP solver failure: {0}")]
    Solver(String),
    /// The caller's [`crate::Observer`] asked the computation to stop.
    #[error("cancelled")]
    Cancelled,
}

impl OptimError {
    /// Shorthand for [`OptimError::InvalidSetting`].
    pub fn invalid(
        field: impl Into<FieldPath>,
        value: impl std::fmt::Display,
        requirement: impl Into<String>,
    ) -> Self {
        Self::InvalidSetting {
            field: field.into(),
            value: value.to_string(),
            requirement: requirement.into(),
        }
    }
}

impl OptimError {
    /// The field the error is about, relative to the input of the call that reported it
    /// (`None` for solver failures and cancellation, and for simulation errors without one).
    pub fn field(&self) -> Option<&FieldPath> {
        match self {
            Self::InvalidSetting { field, .. } => Some(field),
            Self::Sim(e) => e.field(),
            _ => None,
        }
    }

    /// The same error seen from a document that holds the call's input at `prefix`
    /// (`terms` within `optimise` → `optimise.terms`); errors without a field are unchanged.
    #[must_use]
    pub fn within(self, prefix: impl Into<FieldPath>) -> Self {
        match self {
            Self::InvalidSetting {
                field,
                value,
                requirement,
            } => Self::InvalidSetting {
                field: field.within(prefix),
                value,
                requirement,
            },
            Self::Sim(e) => Self::Sim(e.within(prefix)),
            other => other,
        }
    }
}

/// Which input of a call an error's field belongs to: the calls of this crate take a system,
/// settings (a problem's `settings`, or requirements), a law, an initial state, a box of
/// masses or an uncertainty, and name their fields from there (`settings.terms`). A caller
/// maps the input to the place it holds it (a config section) with [`OptimError::split`].
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// `system.…`: the two-body system.
    System,
    /// `settings.…`: the optimiser's settings.
    Settings,
    /// `requirements.…`: what `verify` requires.
    Requirements,
    /// `law.…`: the law passed to the call.
    Law,
    /// `initial_state.…`: the capture state.
    InitialState,
    /// `mass_box.…`: a robust solve's box of masses.
    MassBox,
    /// `uncertainty.…`: a robust solve's dispersed parameters.
    Uncertainty,
}

impl Input {
    /// Every input, with the key its fields are named under.
    pub const ALL: [(Input, &'static str); 7] = [
        (Input::System, tether_sim::Input::System.key()),
        (Input::Settings, "settings"),
        (Input::Requirements, "requirements"),
        (Input::Law, tether_sim::Input::Law.key()),
        (Input::InitialState, tether_sim::Input::InitialState.key()),
        (Input::MassBox, "mass_box"),
        (Input::Uncertainty, "uncertainty"),
    ];

    /// The key this input's fields are named under.
    pub fn key(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(i, _)| *i == self)
            .map_or("", |(_, k)| k)
    }
}

impl OptimError {
    /// The input the error's field belongs to and the field relative to it (`settings.terms`
    /// → (`Settings`, `terms`)); `None` for an error without a field, or with one that names
    /// no input (a setting validated on its own).
    ///
    /// ```
    /// use tether_optim::{Input, Problem};
    /// let mut p = Problem::table1();
    /// p.settings.terms = 0;
    /// let (input, field) = p.validate().unwrap_err().split().unwrap();
    /// assert_eq!((input, field.to_string().as_str()), (Input::Settings, "terms"));
    /// ```
    pub fn split(&self) -> Option<(Input, FieldPath)> {
        let field = self.field()?;
        let (first, rest) = field.segments().split_first()?;
        let tether_sim::Segment::Key(key) = first else {
            return None;
        };
        let (input, _) = Input::ALL.iter().find(|(_, k)| k == key)?;
        let mut relative = FieldPath::root();
        for s in rest {
            relative = match s {
                tether_sim::Segment::Key(k) => relative.key(k),
                tether_sim::Segment::Index(i) => relative.index(*i),
            };
        }
        Some((*input, relative))
    }
}

/// Result alias for this crate.
pub type Result<T, E = OptimError> = std::result::Result<T, E>;
