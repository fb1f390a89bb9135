//! A private benchmark hook, `_core._time_rust`: times the request layer's call that a Python
//! function wraps, in Rust and in the same process, so `crates/py/bench/bench.py` can set the
//! Python call's time against it under the same machine load (docs/performance.md).

use std::time::Instant;

use pyo3::prelude::*;
use tether_api::{Config, Document, Silent};

use crate::convert::{document as document_of, to_python};
use crate::error::{invalid, to_py};

/// Seconds taken by each of `repeat` calls of `tether_api::<op>` on `document`, the GIL
/// released. `op` is `"solve"` (the rigid or viscoelastic solve; the config parsed once) or
/// `"simulate"` (parsed each time); the response is built and dropped, not converted.
/// `"parse"` times `Config::from_bytes` alone, and `"convert"` the conversion of one `solve`
/// response to Python data (to a JSON value, then to Python objects, the GIL held).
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
        "parse" => Ok((0..repeat)
            .map(|_| {
                let t = Instant::now();
                let r = Config::from_bytes(document);
                let s = t.elapsed().as_secs_f64();
                drop(std::hint::black_box(r));
                s
            })
            .collect()),
        "convert" => {
            let cfg = Config::from_bytes(document).map_err(|e| to_py(py, &e))?;
            let r = tether_api::solve("default", &cfg, &Silent).map_err(|e| to_py(py, &e))?;
            let mut out = Vec::with_capacity(repeat);
            for _ in 0..repeat {
                let t = Instant::now();
                let v = document_of(&r).map_err(|e| to_py(py, &e))?;
                let obj = to_python(py, &v)?;
                out.push(t.elapsed().as_secs_f64());
                drop(obj);
            }
            Ok(out)
        }
        other => Err(invalid(
            py,
            "op",
            &format!("must be \"solve\", \"simulate\", \"parse\" or \"convert\", got {other:?}"),
        )),
    }
}
