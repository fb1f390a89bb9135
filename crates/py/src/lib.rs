//! `tether_opt._core`: the compiled half of the Python package `tether_opt`, a thin shell over
//! `tether-api` (see docs/python.md).
//!
//! Each function takes the name of the input and its JSON document as bytes (the Python half,
//! `tether_opt/_input.py`, turns a dict, a path or a JSON string into them) and returns plain
//! Python data equal to what the CLI prints for the same input: `solve`, `verify`, `pareto`
//! and `schema` return the CLI's document as a dict, `simulate` the document without its
//! trajectory plus the trajectory as numpy columns. The GIL is released while Rust computes;
//! long calls report progress to an optional callable and stop on Ctrl-C
//! ([`watch`](crate::watch)). Errors become `tether_opt.InvalidInput` and
//! `tether_opt.RunFailed` ([`error`](crate::error)).

pub mod convert;
pub mod error;
pub mod ops;
pub mod timing;
pub mod watch;

use pyo3::prelude::*;

/// The extension module `tether_opt._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(ops::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(ops::solve, m)?)?;
    m.add_function(wrap_pyfunction!(ops::verify, m)?)?;
    m.add_function(wrap_pyfunction!(ops::pareto, m)?)?;
    m.add_function(wrap_pyfunction!(ops::schema, m)?)?;
    m.add_function(wrap_pyfunction!(ops::dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(ops::dispersion_merge, m)?)?;
    m.add_function(wrap_pyfunction!(timing::time_rust, m)?)?;
    Ok(())
}
