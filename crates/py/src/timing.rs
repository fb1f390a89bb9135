//! A private benchmark hook, `_core._time_rust`: times the request layer's call that a Python
//! function wraps, in Rust and in the same process, so `crates/py/bench/bench.py` can set the
//! Python call's time against it under the same machine load (docs/performance.md).

use std::time::Instant;

use pyo3::prelude::*;
use tether_api::{Config, Document};
use tether_optim::Silent;

use crate::error::{invalid, to_py};

/// Seconds taken by each of `repeat` calls of `tether_api::<op>` on `document`, the GIL
/// released. `op` is `"solve"` (the rigid or viscoelastic solve) or `"simulate"`; the
/// response is built and dropped, not converted.
#[pyfunction]
#[pyo3(name = "_time_rust", signature = (op, document, repeat))]
pub fn time_rust(py: Python<'_>, op: &str, document: &[u8], repeat: usize) -> PyResult<Vec<f64>> {
    match op {
        "solve" => {
            let cfg = Config::from_bytes(document).map_err(|e| to_py(py, &e))?;
            py.detach(|| {
                (0..repeat)
                    .map(|_| {
                        let t = Instant::now();
                        let r = tether_api::solve("default", &cfg, &Silent);
                        let s = t.elapsed().as_secs_f64();
                        drop(std::hint::black_box(r));
                        Ok(s)
                    })
                    .collect::<Result<Vec<f64>, tether_api::ApiError>>()
            })
            .map_err(|e| to_py(py, &e))
        }
        "simulate" => py
            .detach(|| {
                (0..repeat)
                    .map(|_| {
                        let t = Instant::now();
                        let doc = Document::from_bytes(document)?;
                        let r = tether_api::simulate("default", &doc);
                        let s = t.elapsed().as_secs_f64();
                        drop(std::hint::black_box(r));
                        Ok(s)
                    })
                    .collect::<Result<Vec<f64>, tether_api::ApiError>>()
            })
            .map_err(|e| to_py(py, &e)),
        other => Err(invalid(
            py,
            "op",
            &format!("must be \"solve\" or \"simulate\", got {other:?}"),
        )),
    }
}
