//! `tether-api` errors as Python exceptions: invalid input raises `tether_opt.InvalidInput`
//! (a `ValueError`, with `.path` and `.message`), a failed run `tether_opt.RunFailed`. The
//! exception classes live in the Python half (`tether_opt/_errors.py`) so that they pickle
//! and can be subclassed like any Python exception.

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

/// `tether_opt.InvalidInput(path, message)`.
pub fn invalid(py: Python<'_>, path: &str, message: &str) -> PyErr {
    raise(py, "InvalidInput", (path, message))
}

/// `tether_opt.RunFailed(message)`.
pub fn failed(py: Python<'_>, message: &str) -> PyErr {
    raise(py, "RunFailed", (message,))
}

/// The Python exception of an API error. A cancelled call is reported by the caller of the
/// watched run (the pending `KeyboardInterrupt` or the callback's exception); reaching here
/// with one means nothing asked for it, so it is a failed run.
pub fn to_py(py: Python<'_>, e: &ApiError) -> PyErr {
    match e.path() {
        Some(path) if e.is_invalid() => invalid(py, &path.to_string(), &e.message()),
        _ => failed(py, &e.to_string()),
    }
}
