//! `tether-api` errors as Python exceptions: invalid input raises `tether_opt.InvalidInput`
//! (a `ValueError`, with `.errors`, every offending field, and `.path` / `.message`, the
//! first), a failed run `tether_opt.RunFailed`, a call stopped by its `cancel` handle or its
//! `timeout` `tether_opt.Cancelled` / `tether_opt.TimedOut`. The exception classes live in
//! the Python half (`tether_opt/_errors.py`) so that they pickle and can be subclassed like
//! any Python exception.

use pyo3::prelude::*;
use tether_api::ApiError;

/// The module holding the exception classes.
const ERRORS_MODULE: &str = "tether_opt._errors";

/// An instance of the exception class `class` of `tether_opt._errors`, built from `args`.
fn raise<'py>(py: Python<'py>, class: &str, args: impl pyo3::call::PyCallArgs<'py>) -> PyErr {
    let built = py
        .import(ERRORS_MODULE)
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args));
    match built {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// `tether_opt.InvalidInput(path, message)`: one offending field.
pub fn invalid(py: Python<'_>, path: &str, message: &str) -> PyErr {
    raise(py, "InvalidInput", (path, message))
}

/// `tether_opt.RunFailed(message)`.
pub fn failed(py: Python<'_>, message: &str) -> PyErr {
    raise(py, "RunFailed", (message,))
}

/// `tether_opt.Cancelled(message)`, or `tether_opt.TimedOut(message)` when the call's
/// timeout stopped it.
pub fn cancelled(py: Python<'_>, timed_out: bool, message: &str) -> PyErr {
    let class = if timed_out { "TimedOut" } else { "Cancelled" };
    raise(py, class, (message,))
}

/// The Python exception of an API error: invalid input lists every issue
/// ([`ApiError::issues`]), the first giving `.path` and `.message`. A cancelled call is
/// reported by the caller of the watched run (the pending `KeyboardInterrupt`, the callback's
/// exception, or [`cancelled`]); reaching here with one means nothing asked for it, so it is
/// a failed run.
pub fn to_py(py: Python<'_>, e: &ApiError) -> PyErr {
    let issues: Vec<(String, String)> = e
        .issues()
        .into_iter()
        .map(|i| (i.path.to_string(), i.message))
        .collect();
    match (e.path(), issues.first()) {
        (Some(_), Some((path, message))) => {
            let (path, message) = (path.clone(), message.clone());
            raise(py, "InvalidInput", (path, message, issues))
        }
        (Some(path), None) => invalid(py, &path.to_string(), &e.message()),
        (None, _) => failed(py, &e.to_string()),
    }
}
