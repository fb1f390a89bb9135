//! The one error type of `tether-sim`: every variant names the offending field and value.

use thiserror::Error;

use crate::input::Input;
use crate::number::number;
use crate::path::FieldPath;

/// Errors from building or running a tether model. Each variant carries what a user needs to
/// fix the input: the field (a dotted path relative to the input, such as `tug_mass_kg`) and the
/// value that was rejected.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A numeric parameter is out of its allowed range or not finite.
    #[error("{field}: {requirement}, got {}", number(*value))]
    InvalidParameter {
        /// Dotted path of the parameter.
        field: FieldPath,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy, in words ("must be > 0").
        requirement: &'static str,
    },
    /// A law of a family the operation cannot take (e.g. an `elastic_feedforward` law where a
    /// cosine series is needed).
    #[error("{field}: {requirement}, got {family}")]
    UnsupportedLaw {
        /// Dotted path of the law's `family`.
        field: FieldPath,
        /// The family given.
        family: String,
        /// What is needed, in words.
        requirement: &'static str,
    },
    /// A length law does not meet a boundary condition of eq. (4).
    #[error("{field}: boundary condition {condition} fails, residual {} {unit}", number(*residual))]
    BoundaryCondition {
        /// Dotted path of the law's coefficients.
        field: FieldPath,
        /// Which condition failed, e.g. `L(0) = L0`.
        condition: &'static str,
        /// The residual of that condition.
        residual: f64,
        /// The residual's unit (`m` for L(0) = L0, `m/s` for a rate condition).
        unit: &'static str,
    },
    /// A list input has the wrong number of entries.
    #[error("{field}: {requirement}, got {len} entries")]
    InvalidLength {
        /// Dotted path of the list.
        field: FieldPath,
        /// How long it must be.
        requirement: &'static str,
        /// How long it was.
        len: usize,
    },
    /// The integration could not continue (non-finite state or a step that became too small).
    #[error("integration stopped at t = {} s: {reason}", number(*time_s))]
    IntegrationFailed {
        /// Time at which the run stopped.
        time_s: f64,
        /// Why, in words.
        reason: String,
    },
}

impl SimError {
    /// Shorthand for [`SimError::InvalidParameter`].
    pub fn invalid(field: impl Into<FieldPath>, value: f64, requirement: &'static str) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value,
            requirement,
        }
    }

    /// The path of the input the error is about (`None` for a run that failed).
    pub fn field(&self) -> Option<&FieldPath> {
        match self {
            Self::InvalidParameter { field, .. }
            | Self::BoundaryCondition { field, .. }
            | Self::InvalidLength { field, .. }
            | Self::UnsupportedLaw { field, .. } => Some(field),
            Self::IntegrationFailed { .. } => None,
        }
    }

    /// Shorthand for [`SimError::UnsupportedLaw`].
    pub fn unsupported_law(
        field: impl Into<FieldPath>,
        family: &str,
        requirement: &'static str,
    ) -> Self {
        Self::UnsupportedLaw {
            field: field.into(),
            family: family.to_string(),
            requirement,
        }
    }

    /// The input the error's field belongs to and the field relative to it
    /// (`system.tether.stiffness_n` → ([`Input::System`], `tether.stiffness_n`)); `None` for
    /// an error without a field, or with one named relative to a single input (a system
    /// validated on its own names `tug_mass_kg`).
    pub fn split(&self) -> Option<(Input, FieldPath)> {
        Input::split(self.field()?)
    }

    /// The same error with a field inside input `input` moved under `prefix` within it
    /// (`law.coefficients` → `law.reference.coefficients` for a law nested as a reference);
    /// any other error is returned as it is.
    #[must_use]
    pub fn nested_in(mut self, input: Input, prefix: &str) -> Self {
        if let Some((i, relative)) = self.split().filter(|(i, _)| *i == input) {
            if let Self::InvalidParameter { field, .. }
            | Self::BoundaryCondition { field, .. }
            | Self::InvalidLength { field, .. }
            | Self::UnsupportedLaw { field, .. } = &mut self
            {
                *field = relative.within(prefix).within(i);
            }
        }
        self
    }

    /// The same error seen from a document that holds this input at `prefix`
    /// (`tug_mass_kg` within `system` → `system.tug_mass_kg`).
    #[must_use]
    pub fn within(mut self, prefix: impl Into<FieldPath>) -> Self {
        if let Self::InvalidParameter { field, .. }
        | Self::BoundaryCondition { field, .. }
        | Self::InvalidLength { field, .. }
        | Self::UnsupportedLaw { field, .. } = &mut self
        {
            *field = std::mem::take(field).within(prefix);
        }
        self
    }
}

/// Result alias for this crate.
pub type Result<T, E = SimError> = std::result::Result<T, E>;

/// Checks that `value` is finite, naming `field` otherwise.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be finite"))
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be > 0"))
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be >= 0"))
    }
}

/// Checks that an optional value is finite and > 0 (`must be finite and > 0, got -1`).
pub(crate) fn optional_positive(field: &str, value: Option<f64>) -> Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(SimError::invalid(field, v, "must be finite and > 0"))
        }
        _ => Ok(()),
    }
}
