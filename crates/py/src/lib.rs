//! `tether_opt._core`: the compiled half of the Python package `tether_opt`, a thin shell over
//! `tether-api` (see docs/python.md).
//!
//! Each function takes the name of the input and its JSON document as bytes (the Python half,
//! `tether_opt/_input.py`, turns a dict, a path or a JSON string into them) and returns plain
//! Python data equal to what the CLI prints for the same input: `solve`, `verify`, `pareto`
//! and `schema` return the CLI's document as a dict, `simulate` the document without its
//! trajectory plus the trajectory as numpy columns. The GIL is released while Rust computes;
//! long calls report progress to an optional callable and stop on Ctrl-C, a `cancel` handle
//! set from any thread or a `timeout` ([`watch`](crate::watch)). A result dict (simulate,
//! solve, pareto) is drawn as the CLI's `--plot` draws it, and a dispersion with its figure ([`figures`](crate::figures)). Errors become
//! `tether_opt.InvalidInput` (every offending field), `tether_opt.RunFailed` and
//! `tether_opt.Cancelled` ([`error`](crate::error)).

pub mod convert;
pub mod error;
pub mod figures;
pub mod ops;
pub mod timing;
pub mod watch;

use pyo3::prelude::*;

/// The most arrays and objects nested in one another a document may have (the top-level
/// object counts): `serde_json`, the request layer's JSON reader, refuses text nested deeper
/// (its recursion limit of 128 stops at the 128th level). A test holds the two equal.
pub const MAX_DEPTH: usize = 127;

/// The extension module `tether_opt._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The bounds the Python half applies before a document reaches Rust: a file is read up
    // to the document limit and one byte more, a mapping nested no deeper than the JSON
    // reader takes.
    m.add("MAX_DOCUMENT_BYTES", tether_api::limits::MAX_DOCUMENT_BYTES)?;
    m.add("MAX_DEPTH", MAX_DEPTH)?;
    // The trajectory's columns, declared once (tether-sim's Sample::COLUMNS): the JSON keys,
    // the CSV header and the Python arrays.
    m.add("SAMPLE_COLUMNS", tether_api::Sample::COLUMNS.to_vec())?;
    m.add_function(wrap_pyfunction!(ops::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(ops::solve, m)?)?;
    m.add_function(wrap_pyfunction!(ops::verify, m)?)?;
    m.add_function(wrap_pyfunction!(ops::pareto, m)?)?;
    m.add_function(wrap_pyfunction!(ops::schema, m)?)?;
    m.add_function(wrap_pyfunction!(ops::dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(ops::dispersion_merge, m)?)?;
    m.add_function(wrap_pyfunction!(ops::dispersion_figure, m)?)?;
    m.add_function(wrap_pyfunction!(figures::plot_solve, m)?)?;
    m.add_function(wrap_pyfunction!(figures::plot_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(figures::plot_pareto, m)?)?;
    m.add_function(wrap_pyfunction!(timing::time_rust, m)?)?;
    Ok(())
}
