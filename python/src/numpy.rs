//! numpy arrays in and out, through numpy's Python API (the stable ABI has no numpy C API).

use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::errors::parameter;

/// `x` as float64 data in C order, with its shape. Raises `ParameterError` for anything
/// numpy cannot read as a rectangular float array.
pub fn flat(x: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = x.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (x, np.getattr("float64")?))
        .map_err(|e| parameter(py, format!("{what}: not a float array: {e}")))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let data: Vec<f64> = arr.call_method0("ravel")?.call_method0("tolist")?.extract()?;
    let n = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    if n != Some(data.len()) {
        return Err(parameter(py, format!("{what}: shape {shape:?} does not match its {} entries", data.len())));
    }
    Ok((data, shape))
}

/// `x` as a list (`x.tolist()` for an array, `list(x)` otherwise).
pub fn tolist<'py>(x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if x.hasattr("tolist")? {
        x.call_method0("tolist")
    } else {
        Ok(PyList::new(x.py(), x.try_iter()?.collect::<PyResult<Vec<_>>>()?)?.into_any())
    }
}

/// A float64 numpy array of shape `shape` from row-major `data`.
pub fn array(py: Python<'_>, data: &[f64], shape: &[usize]) -> PyResult<Py<PyAny>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("array", (PyList::new(py, data)?, np.getattr("float64")?))?;
    Ok(arr.call_method1("reshape", (shape.to_vec(),))?.unbind())
}

/// A float64 vector.
pub fn vector(py: Python<'_>, data: &[f64]) -> PyResult<Py<PyAny>> {
    array(py, data, &[data.len()])
}

/// A nalgebra matrix as a float64 array of the same shape (rows × columns).
pub fn matrix(py: Python<'_>, m: &cirl::nalgebra::DMatrix<f64>) -> PyResult<Py<PyAny>> {
    let (r, c) = m.shape();
    let rows: Vec<f64> = (0..r).flat_map(|i| (0..c).map(move |j| (i, j))).map(|(i, j)| m[(i, j)]).collect();
    array(py, &rows, &[r, c])
}
