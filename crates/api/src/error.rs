//! The one error type of `tether-api`: invalid input (with the JSON path of the bad value), a
//! run that could not complete, or a cancelled call.

use tether_optim::OptimError;
use tether_sim::{number, FieldPath, SimError};
use thiserror::Error;

/// Why a request produced no response. An infeasible or unconverged optimisation is *not* an
/// error: it is a response whose `status` says so.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ApiError {
    /// The input is malformed or a value is out of range. `path` is the JSON path of the bad
    /// value in the request document (`system.tug_mass_kg`; empty: the document itself).
    #[error("{}", listed(path, message, more))]
    Invalid {
        /// Where.
        path: FieldPath,
        /// What is wrong, in words, with the value given.
        message: String,
        /// Every other offending field of the same document, in document order (the first is
        /// `path`); see [`ApiError::issues`].
        more: Vec<FieldIssue>,
    },
    /// The input was valid but the run could not complete (an integration that failed, a
    /// solver failure).
    #[error("{message}")]
    Failed {
        /// Why, in words.
        message: String,
    },
    /// The caller's observer asked the computation to stop.
    #[error("cancelled")]
    Cancelled,
}

fn join(path: &FieldPath, message: &str) -> String {
    if path.is_root() {
        message.to_string()
    } else {
        format!("{path}: {message}")
    }
}

/// The first issue, then every other one on a line of its own.
fn listed(path: &FieldPath, message: &str, more: &[FieldIssue]) -> String {
    let mut out = join(path, message);
    for i in more {
        out.push('\n');
        out.push_str(&join(&i.path, &i.message));
    }
    out
}

impl ApiError {
    /// Invalid input at `path`.
    pub fn invalid(path: impl Into<FieldPath>, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.into(),
            message: message.into(),
            more: Vec::new(),
        }
    }

    /// Invalid input at every one of `issues` (document order; `None` when there are none).
    pub fn invalid_all(issues: Vec<FieldIssue>) -> Option<Self> {
        let mut issues = issues.into_iter();
        let first = issues.next()?;
        Some(Self::Invalid {
            path: first.path,
            message: first.message,
            more: issues.collect(),
        })
    }

    /// This error with `others` listed after its own issues, leaving out those at a path on the
    /// way to or below one already listed (the same fault seen twice).
    #[must_use]
    pub fn with_issues(self, others: Vec<FieldIssue>) -> Self {
        let mut all = self.issues();
        if all.is_empty() {
            return self;
        }
        for o in others {
            let overlaps = all
                .iter()
                .any(|i| i.path.starts_with(&o.path) || o.path.starts_with(&i.path));
            if !overlaps {
                all.push(o);
            }
        }
        Self::invalid_all(all).unwrap_or(self)
    }

    /// A failed run.
    pub fn failed(message: impl Into<String>) -> Self {
        Self::Failed {
            message: message.into(),
        }
    }

    /// The same error with its path seen from a document holding this input at `prefix`.
    #[must_use]
    pub fn within(self, prefix: impl Into<FieldPath>) -> Self {
        match self {
            Self::Invalid {
                path,
                message,
                more,
            } => {
                let prefix = prefix.into();
                Self::Invalid {
                    path: path.within(prefix.clone()),
                    message,
                    more: more
                        .into_iter()
                        .map(|i| FieldIssue {
                            path: i.path.within(prefix.clone()),
                            message: i.message,
                        })
                        .collect(),
                }
            }
            other => other,
        }
    }

    /// The JSON path of an invalid input (`None` for a failed or cancelled run).
    pub fn path(&self) -> Option<&FieldPath> {
        match self {
            Self::Invalid { path, .. } => Some(path),
            _ => None,
        }
    }

    /// The message without the path.
    pub fn message(&self) -> String {
        match self {
            Self::Invalid { message, .. } | Self::Failed { message } => message.clone(),
            Self::Cancelled => "cancelled".into(),
        }
    }

    /// Whether this is invalid input (exit 2, HTTP 422, `InvalidInput` in Python).
    pub fn is_invalid(&self) -> bool {
        matches!(self, Self::Invalid { .. })
    }

    /// Every offending field of invalid input, in document order (empty for a failed or
    /// cancelled run). Front ends list them all: the CLI one line each, problem+json in
    /// `errors`, Python in `InvalidInput.errors`.
    pub fn issues(&self) -> Vec<FieldIssue> {
        match self {
            Self::Invalid {
                path,
                message,
                more,
            } => std::iter::once(FieldIssue {
                path: path.clone(),
                message: message.clone(),
            })
            .chain(more.iter().cloned())
            .collect(),
            _ => Vec::new(),
        }
    }
}

/// One offending field of an invalid request: where, and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldIssue {
    /// The JSON path of the bad value (empty: the document itself).
    pub path: FieldPath,
    /// What is wrong, in words, with the value given.
    pub message: String,
}

/// A value written as text (an optimiser setting's `value`): reformatted by [`number`] when it
/// is a number, else as it is.
fn value_text(v: &str) -> String {
    match v.parse::<f64>() {
        Ok(x) if v.contains(['.', 'e', 'E']) || v.len() > 15 => number(x),
        _ => v.to_string(),
    }
}

impl From<SimError> for ApiError {
    fn from(e: SimError) -> Self {
        if let SimError::InvalidParameter {
            field,
            value,
            requirement,
        } = &e
        {
            return Self::invalid(
                field.clone(),
                format!("{requirement}, got {}", number(*value)),
            );
        }
        if let SimError::IntegrationFailed { time_s, reason } = &e {
            return Self::failed(format!(
                "integration stopped at t = {} s: {reason}",
                number(*time_s)
            ));
        }
        match e.field() {
            Some(path) => {
                let path = path.clone();
                let full = e.to_string();
                let prefix = format!("{path}: ");
                let message = full.strip_prefix(&prefix).unwrap_or(&full).to_string();
                Self::invalid(path, message)
            }
            None => Self::failed(e.to_string()),
        }
    }
}

impl From<OptimError> for ApiError {
    fn from(e: OptimError) -> Self {
        match e {
            OptimError::InvalidSetting {
                field,
                value,
                requirement,
            } => Self::invalid(field, format!("{requirement}, got {}", value_text(&value))),
            OptimError::Sim(s) => s.into(),
            OptimError::Cancelled => Self::Cancelled,
            other => Self::failed(other.to_string()),
        }
    }
}

/// Result alias for this crate.
pub type Result<T, E = ApiError> = std::result::Result<T, E>;
