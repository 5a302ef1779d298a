//! Engine errors to the Python exception classes of `ocqs.errors`, and engine arrays to numpy.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use ocqs_core::Error;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A row-major `rows × cols` engine array as a numpy matrix; a length mismatch (an engine bug)
/// is a Python `ValueError`, never a panic across the FFI.
pub fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let len = data.len();
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|_| PyValueError::new_err(format!("{len} values for a {rows} × {cols} array")))
}

/// Raise `ocqs.errors.TaskError` / `InfeasibleError` / `MemoryBudgetError` with the location as
/// attributes; an interruption is Python's own `KeyboardInterrupt`.
pub fn to_pyerr(py: Python<'_>, e: Error) -> PyErr {
    let class = match &e {
        Error::Task { .. } => "TaskError",
        Error::Infeasible { .. } => "InfeasibleError",
        Error::Memory { .. } => "MemoryBudgetError",
        Error::Interrupted => return PyKeyboardInterrupt::new_err("interrupted"),
    };
    let at = e.location().clone();
    let build = || -> PyResult<PyErr> {
        let cls = py.import("ocqs.errors")?.getattr(class)?;
        let kw = PyDict::new(py);
        kw.set_item("field", at.field.clone())?;
        kw.set_item("joint", at.joint)?;
        kw.set_item("via_point", at.via_point)?;
        let obj = cls.call((e.to_string(),), Some(&kw))?;
        Ok(PyErr::from_value(obj))
    };
    build().unwrap_or_else(|err| err)
}

/// `Result<T, Error>` to `PyResult<T>`.
pub trait IntoPy<T> {
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, Error> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| to_pyerr(py, e))
    }
}
