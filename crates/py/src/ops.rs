//! The operations as Python functions: `simulate`, `solve`, `verify`, `pareto`, `schema` and
//! the dispersion of `tether-api`, each taking the input's name and its JSON document as
//! bytes. The Python half (`tether_opt/__init__.py`, `_args.py`) has checked the arguments'
//! kinds and ranges of representation (whole numbers ≥ 0 below 2⁶⁴, a finite timeout > 0);
//! the request layer checks their values.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use tether_api::{ApiError, Config, Document, Optimise, Shard, ShardResult, Silent};

use crate::convert::{document, to_python, Columns};
use crate::error::{invalid, to_py};
use crate::watch::{watched, Stop};

/// Runs `simulate` on a config or a `solve` result: the CLI's document with its
/// `trajectory` replaced by a dict of numpy columns (see [`Columns`]).
#[pyfunction]
#[pyo3(signature = (name, document))]
pub fn simulate<'py>(py: Python<'py>, name: &str, document: &[u8]) -> PyResult<Bound<'py, PyAny>> {
    let (head, columns) = py
        .detach(|| -> Result<(Value, Columns), ApiError> {
            let doc = Document::from_bytes(document)?;
            let mut r = tether_api::simulate(name, &doc)?;
            let samples = std::mem::take(&mut r.trajectory);
            let columns = Columns::of(&samples);
            drop(samples);
            Ok((crate::convert::document(&r)?, columns))
        })
        .map_err(|e| to_py(py, &e))?;
    let out = to_python(py, &head)?;
    out.set_item("trajectory", columns.into_python(py)?)?;
    Ok(out)
}

/// Runs `solve` on a config: the CLI's document. A viscoelastic solve (`min_thrust`,
/// `peak_tension` design), or any solve given a `cancel` handle or a `timeout`, is watched
/// (progress, Ctrl-C, the stop); a rigid one (milliseconds) runs directly.
#[pyfunction]
#[pyo3(signature = (name, config, progress=None, cancel=None, timeout=None))]
pub fn solve<'py>(
    py: Python<'py>,
    name: &str,
    config: &[u8],
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<Bound<'py, PyAny>>,
    timeout: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Stop::new(cancel.as_ref(), timeout);
    let cfg = Config::from_bytes(config).map_err(|e| to_py(py, &e))?;
    let doc = if stop.is_set() || matches!(cfg.optimise, Some(Optimise::Viscoelastic(_))) {
        watched(py, progress.as_ref(), &stop, |obs| {
            document(&tether_api::solve(name, &cfg, obs)?)
        })?
    } else {
        py.detach(|| document(&tether_api::solve(name, &cfg, &Silent)?))
            .map_err(|e| to_py(py, &e))?
    };
    to_python(py, &doc)
}

/// Runs `verify` on a config or a `solve` result: the CLI's report. Watched (progress,
/// Ctrl-C, the stop): a scenario check runs a simulation per scenario and tension form.
#[pyfunction]
#[pyo3(signature = (name, document, progress=None, cancel=None, timeout=None))]
pub fn verify<'py>(
    py: Python<'py>,
    name: &str,
    document: &[u8],
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<Bound<'py, PyAny>>,
    timeout: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Stop::new(cancel.as_ref(), timeout);
    let doc = watched(py, progress.as_ref(), &stop, |obs| {
        let doc = Document::from_bytes(document)?;
        crate::convert::document(&tether_api::verify(name, &doc, obs)?)
    })?;
    to_python(py, &doc)
}

/// Runs `pareto` with `points` points on a config: the CLI's document. Watched (progress,
/// Ctrl-C, the stop).
#[pyfunction]
#[pyo3(signature = (name, config, points, progress=None, cancel=None, timeout=None))]
#[allow(clippy::too_many_arguments)]
pub fn pareto<'py>(
    py: Python<'py>,
    name: &str,
    config: &[u8],
    points: u64,
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<Bound<'py, PyAny>>,
    timeout: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Stop::new(cancel.as_ref(), timeout);
    // Past usize (a 32-bit build) is past the limit too: the request layer names it.
    let n = usize::try_from(points).unwrap_or(usize::MAX);
    let cfg = Config::from_bytes(config).map_err(|e| to_py(py, &e))?;
    let doc = watched(py, progress.as_ref(), &stop, |obs| {
        document(&tether_api::pareto(name, &cfg, n, obs)?)
    })?;
    to_python(py, &doc)
}

/// The JSON Schema of a config, as a dict.
#[pyfunction]
pub fn schema(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let s = to_python(py, &tether_api::schema())?;
    Ok(s.cast_into::<PyDict>()?)
}

/// Runs the config's Monte Carlo dispersion: the summary document of `tether-opt dispersion`
/// for a whole run, or with `shard = (k, n)` that shard's records (the document
/// `--shard K/N --out` writes; [`dispersion_merge`] of all of them gives the whole run's
/// summary). Watched (progress, Ctrl-C, the stop).
#[pyfunction]
#[pyo3(signature = (config, shard=None, samples=None, seed=None, progress=None, cancel=None, timeout=None, method=None))]
#[allow(clippy::too_many_arguments)]
pub fn dispersion<'py>(
    py: Python<'py>,
    config: &[u8],
    shard: Option<(u64, u64)>,
    samples: Option<u64>,
    seed: Option<u64>,
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<Bound<'py, PyAny>>,
    timeout: Option<f64>,
    method: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Stop::new(cancel.as_ref(), timeout);
    let method = method_of(py, method)?;
    let cfg = Config::from_bytes(config).map_err(|e| to_py(py, &e))?;
    let shard = match shard {
        None => None,
        Some((index, count)) => {
            let s = Shard { index, count };
            s.validate().map_err(|_| {
                invalid(
                    py,
                    "shard",
                    &format!("must be (k, n) with 0 <= k < n, got ({index}, {count})"),
                )
            })?;
            Some(s)
        }
    };
    let opts = tether_api::DispersionOptions {
        samples,
        seed,
        shard,
        method,
    };
    let whole = shard.is_none_or(|s| s.count == 1);
    let doc = watched(py, progress.as_ref(), &stop, |obs| {
        if tether_api::is_rare_event(&cfg, &opts) {
            return document(&tether_api::dispersion_rare(&cfg, &opts, obs)?);
        }
        let run = tether_api::dispersion_run(&cfg, &opts, obs)?;
        if whole {
            document(&tether_api::dispersion_whole_summary(
                &cfg, &opts, &run, obs,
            )?)
        } else {
            document(&run)
        }
    })?;
    to_python(py, &doc)
}

/// The `method` argument read by its name (an `InvalidInput` at `method` otherwise).
fn method_of(py: Python<'_>, method: Option<&str>) -> PyResult<Option<tether_api::Method>> {
    method
        .map(tether_api::method_named)
        .transpose()
        .map_err(|e| to_py(py, &e))
}

/// Runs the config's whole dispersion (as [`dispersion`] without a shard) and draws its
/// figure: the summary document and the SVG text `tether-opt dispersion --plot` writes.
#[pyfunction]
#[pyo3(signature = (config, samples=None, seed=None, progress=None, cancel=None, timeout=None, method=None))]
#[allow(clippy::too_many_arguments)]
pub fn dispersion_figure<'py>(
    py: Python<'py>,
    config: &[u8],
    samples: Option<u64>,
    seed: Option<u64>,
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<Bound<'py, PyAny>>,
    timeout: Option<f64>,
    method: Option<&str>,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let stop = Stop::new(cancel.as_ref(), timeout);
    let method = method_of(py, method)?;
    let cfg = Config::from_bytes(config).map_err(|e| to_py(py, &e))?;
    let opts = tether_api::DispersionOptions {
        samples,
        seed,
        shard: None,
        method,
    };
    if tether_api::is_rare_event(&cfg, &opts) {
        return Err(invalid(
            py,
            "plot",
            "goes with a run of samples (method monte_carlo, sobol or lhs), not with a \
             rare-event method",
        ));
    }
    let (doc, svg) = watched(py, progress.as_ref(), &stop, |obs| {
        let run = tether_api::dispersion_run(&cfg, &opts, obs)?;
        let summary = tether_api::dispersion_whole_summary(&cfg, &opts, &run, obs)?;
        let svg =
            tether_plot::dispersion_svg(&run, &summary).map_err(crate::figures::plot_error)?;
        Ok((document(&summary)?, svg))
    })?;
    Ok((to_python(py, &doc)?, svg))
}

/// Merges shard documents (JSON bytes each) into the summary of a single run.
#[pyfunction]
#[pyo3(signature = (shards))]
pub fn dispersion_merge<'py>(py: Python<'py>, shards: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyAny>> {
    let doc = py
        .detach(|| -> Result<Value, ApiError> {
            let mut parsed = Vec::with_capacity(shards.len());
            for (k, bytes) in shards.iter().enumerate() {
                let v = tether_api::parse::document(bytes)
                    .map_err(|e| e.within(format!("shards[{k}]")))?;
                let s: ShardResult =
                    tether_api::parse::typed(v).map_err(|e| e.within(format!("shards[{k}]")))?;
                parsed.push(s);
            }
            let run = tether_api::dispersion_merge(&parsed)?;
            document(&tether_api::dispersion_summary(&run))
        })
        .map_err(|e| to_py(py, &e))?;
    to_python(py, &doc)
}
