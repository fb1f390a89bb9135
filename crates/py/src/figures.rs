//! The figures of `tether-plot` for Python results: a result dict (the document the CLI
//! prints) is read back into its `tether-api` response and drawn by the same code as the CLI's
//! `--plot`, so the SVG is the CLI's byte for byte. No physics here: the response is rebuilt
//! by [`tether_api::solve_response_of`].

use pyo3::prelude::*;
use serde_json::Value;
use tether_api::{ApiError, Config};
use tether_plot::PlotError;

use crate::error::{invalid, to_py};

/// The `solve` figure of `result` (a `solve` result dict) for the config it was solved from
/// (JSON bytes): the SVG text `tether-opt solve --plot` writes. A viscoelastic result dict
/// does not hold its scenario runs, so they are simulated again to draw them.
#[pyfunction]
#[pyo3(signature = (config, result))]
pub fn plot_solve(py: Python<'_>, config: &[u8], result: &Bound<'_, PyAny>) -> PyResult<String> {
    let doc: Value = pythonize::depythonize(result)
        .map_err(|e| invalid(py, "result", &format!("not a JSON document: {e}")))?;
    py.detach(|| -> Result<String, ApiError> {
        let cfg = Config::from_bytes(config)?;
        let r = tether_api::solve_response_of(&cfg, doc)?;
        tether_plot::solve_svg(&cfg, &r).map_err(plot_error)
    })
    .map_err(|e| to_py(py, &e))
}

/// A figure that could not be drawn: the api's error when its runs failed, else a failed run.
fn plot_error(e: PlotError) -> ApiError {
    match e {
        PlotError::Runs(e) => e,
        other => ApiError::failed(format!("the figure: {other}")),
    }
}
