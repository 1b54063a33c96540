//! NumPy in and out: any array-like as a float64 array (with a clear error when it is not one),
//! a trajectory as a dict of named 1-D columns.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::Trajectory;

use crate::errors::{bad_input, reason};

/// `obj` as a C-contiguous float64 NumPy array (`numpy.ascontiguousarray(obj, dtype=float64)`):
/// an error naming `what` if it is not made of numbers.
pub fn float_array<'py>(what: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let converted = np
        .getattr("ascontiguousarray")?
        .call1((obj, np.getattr("float64")?))
        .map_err(|e| bad_input(format!("{what}: expected an array of numbers ({})", reason(py, &e))))?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|e| bad_input(format!("{what}: expected an array of numbers ({e})")))
}

/// `obj` as rows of a 2-D float array with `columns` columns (any number when `None`): the
/// rows, or an error naming `what` and the shape found.
pub fn rows_of(what: &str, obj: &Bound<'_, PyAny>, columns: Option<usize>) -> PyResult<Vec<Vec<f64>>> {
    let array = float_array(what, obj)?;
    let readonly = array.readonly();
    let view = readonly.as_array();
    let shape = view.shape().to_vec();
    let fits = shape.len() == 2 && columns.is_none_or(|c| shape[1] == c);
    if !fits {
        let expected = match columns {
            Some(c) => format!("a 2-D array of shape (n, {c})"),
            None => "a 2-D array (rows x columns)".to_string(),
        };
        return Err(bad_input(format!("{what}: expected {expected}, got shape {shape:?}")));
    }
    Ok(view.outer_iter().map(|row| row.iter().copied().collect()).collect())
}

/// A trajectory as ``{"t": times, name: column, ...}`` of 1-D float arrays, state order.
pub fn trajectory_dict<'py>(py: Python<'py>, trajectory: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_slice(py, trajectory.times()))?;
    for (i, name) in trajectory.names().iter().enumerate() {
        d.set_item(*name, PyArray1::from_vec(py, trajectory.column(i)))?;
    }
    Ok(d)
}

/// A JSON object (the library's, as the command line prints it) as a Python dict, by Python's
/// own `json.loads` of its text: the same keys and, numbers being printed in shortest
/// round-trip form, the same values bit for bit.
pub fn json_dict<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyDict>> {
    Ok(py
        .import("json")?
        .getattr("loads")?
        .call1((value.to_string(),))?
        .cast_into::<PyDict>()?)
}
