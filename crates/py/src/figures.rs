//! The figures of `tether-plot` for Python results: a result dict (the document the CLI
//! prints) is read back into its `tether-api` response and drawn by the same code as the CLI's
//! `--plot`, so the SVG is the CLI's byte for byte. No physics here: a simulate or pareto
//! document is the response itself, read back; a solve response is rebuilt by
//! [`tether_api::solve_response_of`]. (A dispersion figure needs the samples, which its
//! summary does not hold: `ops::dispersion_figure` draws it from the run.)

use pyo3::prelude::*;
use serde_json::Value;
use tether_api::{ApiError, Config, ParetoResponse, SimulateResponse};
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

/// The `simulate` figure of `results` (simulate result documents, the CLI's JSON: one per
/// run, overlaid as `tether-opt simulate A B --plot` overlays them): the SVG text.
#[pyfunction]
#[pyo3(signature = (results))]
pub fn plot_simulate(py: Python<'_>, results: Vec<Bound<'_, PyAny>>) -> PyResult<String> {
    let docs = results
        .iter()
        .enumerate()
        .map(|(k, r)| {
            pythonize::depythonize::<Value>(r).map_err(|e| {
                invalid(
                    py,
                    &format!("results[{k}]"),
                    &format!("not a JSON document: {e}"),
                )
            })
        })
        .collect::<PyResult<Vec<Value>>>()?;
    py.detach(|| -> Result<String, ApiError> {
        let runs = docs
            .into_iter()
            .enumerate()
            .map(|(k, v)| {
                tether_api::parse::typed::<SimulateResponse>(v)
                    .map_err(|e| e.within(format!("results[{k}]")))
            })
            .collect::<Result<Vec<_>, ApiError>>()?;
        let drawn: Vec<&SimulateResponse> = runs.iter().collect();
        tether_plot::simulation_svg(&drawn).map_err(plot_error)
    })
    .map_err(|e| to_py(py, &e))
}

/// The `pareto` figure of `result` (a pareto result dict): the SVG text `tether-opt pareto
/// --plot` writes.
#[pyfunction]
#[pyo3(signature = (result))]
pub fn plot_pareto(py: Python<'_>, result: &Bound<'_, PyAny>) -> PyResult<String> {
    let doc: Value = pythonize::depythonize(result)
        .map_err(|e| invalid(py, "result", &format!("not a JSON document: {e}")))?;
    py.detach(|| -> Result<String, ApiError> {
        let front: ParetoResponse =
            tether_api::parse::typed(doc).map_err(|e| e.within("result"))?;
        tether_plot::pareto_svg(&front).map_err(plot_error)
    })
    .map_err(|e| to_py(py, &e))
}

/// A figure that could not be drawn: the api's error when its runs failed, else a failed run.
pub(crate) fn plot_error(e: PlotError) -> ApiError {
    match e {
        PlotError::Runs(e) => e,
        other => ApiError::failed(format!("the figure: {other}")),
    }
}
