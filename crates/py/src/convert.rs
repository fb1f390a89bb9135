//! Rust responses to Python data: a response is serialised to a `serde_json::Value` (with the
//! GIL released) exactly as the CLI serialises it, then built into dicts, lists, floats and
//! ints by `pythonize`, so a dict equals `json.loads` of the CLI's output (same keys in the
//! same order, floats bit for bit, non-finite numbers `None` as the CLI's `null`). A
//! trajectory becomes numpy columns moved from Rust vectors, without a Python loop.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde_json::Value;
use tether_api::{ApiError, Sample, SampleKind};

use crate::error::failed;

/// The JSON document of a response (what the CLI prints, as a value).
pub fn document<T: Serialize>(response: &T) -> Result<Value, ApiError> {
    serde_json::to_value(response)
        .map_err(|e| ApiError::failed(format!("could not serialise the result: {e}")))
}

/// A JSON value as Python data (dict, list, str, float, int, bool, None).
pub fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value)
        .map_err(|e| failed(py, &format!("could not convert the result: {e}")))
}

/// A trajectory as columns, named as the fields of [`Sample`] in the CLI's JSON
/// ([`Sample::COLUMNS`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// One vector per name of [`Sample::COLUMNS`], in that order.
    pub values: [Vec<f64>; Sample::COLUMNS.len()],
    /// The samples that are not regular output samples (events, located tension extrema, the
    /// end), as (index, `kind` as the CLI's JSON writes it).
    pub marks: Vec<(usize, String)>,
}

impl Columns {
    /// The columns of `samples`, filled in one pass.
    pub fn of(samples: &[Sample]) -> Self {
        let n = samples.len();
        let mut c = Self {
            values: std::array::from_fn(|_| Vec::with_capacity(n)),
            marks: Vec::new(),
        };
        for (i, s) in samples.iter().enumerate() {
            if s.kind != SampleKind::Output {
                if let Ok(serde_json::Value::String(k)) = serde_json::to_value(s.kind) {
                    c.marks.push((i, k));
                }
            }
            for (column, v) in c.values.iter_mut().zip(s.values()) {
                column.push(v);
            }
        }
        c
    }

    /// A dict of 1-D float64 numpy arrays, keys in the order of [`Sample`]'s fields. The
    /// vectors are handed to numpy without a copy.
    pub fn into_python(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for (name, column) in Sample::COLUMNS.into_iter().zip(self.values) {
            d.set_item(name, column.into_pyarray(py))?;
        }
        let marks = PyDict::new(py);
        for (i, k) in self.marks {
            marks.set_item(i, k)?;
        }
        d.set_item("marks", marks)?;
        Ok(d)
    }
}
