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

/// A trajectory as columns, named as the fields of [`Sample`] in the CLI's JSON.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// `time_s`.
    pub time_s: Vec<f64>,
    /// `tug_position_m`.
    pub tug_position_m: Vec<f64>,
    /// `debris_position_m`.
    pub debris_position_m: Vec<f64>,
    /// `tug_velocity_mps`.
    pub tug_velocity_mps: Vec<f64>,
    /// `debris_velocity_mps`.
    pub debris_velocity_mps: Vec<f64>,
    /// `length_m`.
    pub length_m: Vec<f64>,
    /// `tension_n`.
    pub tension_n: Vec<f64>,
    /// The samples that are not regular output samples (events, located tension extrema, the
    /// end), as (index, `kind` as the CLI's JSON writes it).
    pub marks: Vec<(usize, String)>,
}

impl Columns {
    /// The columns of `samples`, filled in one pass.
    pub fn of(samples: &[Sample]) -> Self {
        let n = samples.len();
        let mut c = Self {
            time_s: Vec::with_capacity(n),
            tug_position_m: Vec::with_capacity(n),
            debris_position_m: Vec::with_capacity(n),
            tug_velocity_mps: Vec::with_capacity(n),
            debris_velocity_mps: Vec::with_capacity(n),
            length_m: Vec::with_capacity(n),
            tension_n: Vec::with_capacity(n),
            marks: Vec::new(),
        };
        for (i, s) in samples.iter().enumerate() {
            if s.kind != SampleKind::Output {
                if let Ok(serde_json::Value::String(k)) = serde_json::to_value(s.kind) {
                    c.marks.push((i, k));
                }
            }
            c.time_s.push(s.time_s);
            c.tug_position_m.push(s.tug_position_m);
            c.debris_position_m.push(s.debris_position_m);
            c.tug_velocity_mps.push(s.tug_velocity_mps);
            c.debris_velocity_mps.push(s.debris_velocity_mps);
            c.length_m.push(s.length_m);
            c.tension_n.push(s.tension_n);
        }
        c
    }

    /// A dict of 1-D float64 numpy arrays, keys in the order of [`Sample`]'s fields. The
    /// vectors are handed to numpy without a copy.
    pub fn into_python(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("time_s", self.time_s.into_pyarray(py))?;
        d.set_item("tug_position_m", self.tug_position_m.into_pyarray(py))?;
        d.set_item("debris_position_m", self.debris_position_m.into_pyarray(py))?;
        d.set_item("tug_velocity_mps", self.tug_velocity_mps.into_pyarray(py))?;
        d.set_item(
            "debris_velocity_mps",
            self.debris_velocity_mps.into_pyarray(py),
        )?;
        d.set_item("length_m", self.length_m.into_pyarray(py))?;
        d.set_item("tension_n", self.tension_n.into_pyarray(py))?;
        let marks = PyDict::new(py);
        for (i, k) in self.marks {
            marks.set_item(i, k)?;
        }
        d.set_item("marks", marks)?;
        Ok(d)
    }
}
