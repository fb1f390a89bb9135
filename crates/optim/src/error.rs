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

/// Result alias for this crate.
pub type Result<T, E = OptimError> = std::result::Result<T, E>;
