//! numpy at the boundary: inputs of shape (width,) or (N, width) read as f64 rows,
//! results written as numpy arrays of a given shape.

use crate::error::raise;
use numpy::ndarray::{Array, IxDyn};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// Values read from one input: one row, or `n` rows of `width` values each (row-major).
pub struct Rows {
    /// The values, row-major.
    pub data: Vec<f64>,
    /// `None` for a single row (shape (width,)), else the number of rows N.
    pub batch: Option<usize>,
}

impl Rows {
    /// Row `i` (the only one for a single row).
    pub fn row(&self, i: usize, width: usize) -> &[f64] {
        &self.data[i * width..(i + 1) * width]
    }

    /// Number of rows (1 for a single row).
    pub fn len(&self, width: usize) -> usize {
        self.data.len().checked_div(width).unwrap_or(0)
    }
}

/// Read `obj` (a list, tuple or array of real numbers) as rows of `width` values: shape
/// (width,) or (N, width). `what` names the input in messages (`q`, `target`, ...).
/// Wrong shapes, non-real dtypes and ragged lists raise `BadInput`; finiteness is the
/// library's check, which names the joint.
pub fn rows(py: Python<'_>, obj: &Bound<'_, PyAny>, width: usize, what: &str) -> PyResult<Rows> {
    // the common cases first: a float64 array, a flat list or tuple of numbers
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        return from_array(py, &a, width, what);
    }
    if (obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>()) && !obj.is_instance_of::<PyUntypedArray>() {
        if let Ok(v) = obj.extract::<Vec<f64>>() {
            return check_shape(py, v, &[obj.len()?], width, what);
        }
    }
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        let message = format!("{what}: cannot be read as an array of numbers ({e})");
        raise(py, "BadInput", message, |d| d.set_item("input", what))
    })?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        let name: String = dtype.getattr("name")?.extract()?;
        let message = format!("{what}: dtype {name} is not a real number type (expected float64, or an integer type)");
        return Err(raise(py, "BadInput", message, |d| {
            d.set_item("input", what)?;
            d.set_item("dtype", name)
        }));
    }
    let arr = arr.call_method1("astype", ("float64",))?;
    let a = arr.extract::<PyReadonlyArrayDyn<'_, f64>>()?;
    from_array(py, &a, width, what)
}

fn from_array(py: Python<'_>, a: &PyReadonlyArrayDyn<'_, f64>, width: usize, what: &str) -> PyResult<Rows> {
    let shape = a.shape().to_vec();
    let data = match a.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => a.as_array().iter().copied().collect(), // not contiguous: row-major order
    };
    check_shape(py, data, &shape, width, what)
}

fn check_shape(py: Python<'_>, data: Vec<f64>, shape: &[usize], width: usize, what: &str) -> PyResult<Rows> {
    match shape {
        [n] if *n == width => Ok(Rows { data, batch: None }),
        [n, w] if *w == width => Ok(Rows { data, batch: Some(*n) }),
        _ => {
            let message = format!(
                "{what}: shape {} does not fit: expected ({width},) for one or (N, {width}) for a batch",
                shape_text(shape)
            );
            Err(raise(py, "BadInput", message, |d| {
                d.set_item("input", what)?;
                d.set_item("shape", PyTuple::new(py, shape)?)?;
                d.set_item("expected", width)
            }))
        }
    }
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// A float64 array of `shape` holding `data` (row-major; `data.len()` is the product).
pub fn array<'py>(py: Python<'py>, shape: &[usize], data: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    if let [_] = shape {
        return Ok(PyArray1::from_vec(py, data).into_any());
    }
    let a = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A bool array of `shape` holding `data` (row-major).
pub fn bool_array<'py>(py: Python<'py>, shape: &[usize], data: Vec<bool>) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// The shape of `per_row` results for `rows`: `per_row` alone for a single row, else
/// (N, *per_row).
pub fn out_shape(rows: &Rows, per_row: &[usize]) -> Vec<usize> {
    match rows.batch {
        None => per_row.to_vec(),
        Some(n) => std::iter::once(n).chain(per_row.iter().copied()).collect(),
    }
}
