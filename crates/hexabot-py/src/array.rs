//! numpy at the boundary: inputs of shape (width,) or (N, width) read as f64 rows,
//! results written as numpy arrays of a given shape.
//!
//! The common inputs take a fast path: a float64 array (any strides) is read straight
//! from its buffer, a list or tuple of numbers item by item, a joint vector without a
//! heap allocation; a C-contiguous float64 batch is borrowed, not copied. Anything else
//! goes through `numpy.asarray` and gives the same values, or the same errors.

use crate::error::raise;
use numpy::ndarray::{Array, IxDyn};
use numpy::npyffi::{self, NPY_TYPES};
use numpy::{
    Element, IntoPyArray, PyArrayDescr, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyList, PyTuple};

/// Values an input holds without a heap allocation: a joint vector (at most 7 joints,
/// `model/domain.rs`) and one more.
const INLINE: usize = 8;

/// Results up to this many values are copied into a fresh array; longer ones hand their
/// `Vec` to numpy (no copy, one small owner object more).
const COPY_RESULT_MAX: usize = 4096;

/// Where an input's values live.
enum Values<'py> {
    /// Copied onto the stack: `len` values of `buf`.
    Inline { buf: [f64; INLINE], len: usize },
    /// Copied onto the heap.
    Owned(Vec<f64>),
    /// A C-contiguous, aligned float64 array, borrowed read-only through the numpy crate
    /// (which refuses while Rust code elsewhere writes it).
    Array(PyReadonlyArrayDyn<'py, f64>),
}

/// Values read from one input: one row, or `n` rows of `width` values each (row-major).
pub struct Rows<'py> {
    values: Values<'py>,
    /// `None` for a single row (shape (width,)), else the number of rows N.
    pub batch: Option<usize>,
}

/// A view of [`Rows`] that threads can share (the values, row-major, and the batch).
#[derive(Clone, Copy)]
pub struct RowsView<'a> {
    /// The values, row-major.
    pub data: &'a [f64],
    /// `None` for a single row, else the number of rows N.
    pub batch: Option<usize>,
}

impl Rows<'static> {
    /// Rows holding `data` (row-major), `batch` rows or one.
    pub fn owned(data: Vec<f64>, batch: Option<usize>) -> Self {
        Rows {
            values: Values::Owned(data),
            batch,
        }
    }
}

impl Rows<'_> {
    /// The values, row-major.
    pub fn data(&self) -> &[f64] {
        match &self.values {
            Values::Inline { buf, len } => &buf[..*len],
            Values::Owned(v) => v,
            // C-contiguous and aligned: `from_array` checked both, so this is the slice
            Values::Array(a) => a.as_slice().unwrap_or(&[]),
        }
    }

    /// The values and the batch, shareable with worker threads.
    pub fn view(&self) -> RowsView<'_> {
        RowsView {
            data: self.data(),
            batch: self.batch,
        }
    }

    /// Row `i` (the only one for a single row).
    pub fn row(&self, i: usize, width: usize) -> &[f64] {
        self.view().row(i, width)
    }

    /// Number of rows (1 for a single row).
    pub fn len(&self, width: usize) -> usize {
        self.view().len(width)
    }
}

impl<'a> RowsView<'a> {
    /// Row `i` (the only one for a single row).
    pub fn row(&self, i: usize, width: usize) -> &'a [f64] {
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
pub fn rows<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, width: usize, what: &str) -> PyResult<Rows<'py>> {
    // the common cases first: one configuration as a float64 array, any float64 array, a
    // flat list or tuple of numbers
    let mut buf = [0.0; INLINE];
    if width <= INLINE && read_one(py, obj, &mut buf[..width]) {
        return Ok(Rows {
            values: Values::Inline { buf, len: width },
            batch: None,
        });
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if is_native_f64(a) {
            return from_array(py, a, width, what);
        }
    } else if let Ok(list) = obj.cast::<PyList>() {
        if let Some(values) = numbers(list.iter(), list.len()) {
            return check_shape(py, values, &[list.len()], width, what);
        }
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        if let Some(values) = numbers(tuple.iter(), tuple.len()) {
            return check_shape(py, values, &[tuple.len()], width, what);
        }
    }
    // everything else (nested lists, integer or bool dtypes, ...) through numpy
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
    from_array(py, arr.cast::<PyUntypedArray>()?, width, what)
}

/// One configuration's `W` values when `obj` is a float64 ndarray (exactly that type, this
/// machine's byte order, any stride) of shape (W,), the common input of a one-configuration
/// call: read straight from the array's fields and buffer, nothing allocated, no reference
/// taken. `None` for every other input, which [`rows`] reads or refuses with its message.
pub fn one_row<const W: usize>(py: Python<'_>, obj: &Bound<'_, PyAny>) -> Option<[f64; W]> {
    let mut out = [0.0; W];
    read_one(py, obj, &mut out).then_some(out)
}

/// [`one_row`] into `out` (its length is the width): true when `obj` was read.
fn read_one(py: Python<'_>, obj: &Bound<'_, PyAny>, out: &mut [f64]) -> bool {
    let p = obj.as_ptr();
    // SAFETY: `p` is alive while the GIL is held (`py`); its fields are read as numpy's
    // `PyArrayObject` only once its type is exactly numpy's ndarray, its descriptor's
    // only through its pointer, and its data only at the offsets `i * stride` of the
    // elements of its one axis, with `read_unaligned` (numpy allows unaligned arrays)
    unsafe {
        if npyffi::PyArray_CheckExact(py, p) == 0 {
            return false;
        }
        let a = &(*p.cast::<npyffi::PyArrayObject>()).fields;
        if a.nd != 1 || *a.dimensions != out.len() as npyffi::npy_intp {
            return false;
        }
        let d = &(*a.descr).fields;
        if d.type_num != NPY_TYPES::NPY_DOUBLE as std::ffi::c_int || !matches!(d.byteorder as u8, b'=' | NATIVE) {
            return false;
        }
        let (base, stride) = (a.data as *const u8, *a.strides);
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = base.offset(i as isize * stride).cast::<f64>().read_unaligned();
        }
    }
    true
}

/// This machine's byte-order character in a numpy descriptor.
const NATIVE: u8 = npyffi::NPY_BYTEORDER_CHAR::NPY_NATBYTE as u8;

/// Is `a` a float64 array in this machine's byte order?
fn is_native_f64(a: &Bound<'_, PyUntypedArray>) -> bool {
    let dtype = a.dtype();
    dtype.num() == NPY_TYPES::NPY_DOUBLE as std::ffi::c_int && dtype.is_native_byteorder() != Some(false)
}

/// The numbers of a list's or tuple's items, or `None` when one is not a real number
/// (the general path then reads it, or names the problem).
fn numbers<'py>(items: impl Iterator<Item = Bound<'py, PyAny>>, len: usize) -> Option<Values<'py>> {
    if len <= INLINE {
        let mut buf = [0.0; INLINE];
        for (slot, item) in buf.iter_mut().zip(items) {
            *slot = item.extract::<f64>().ok()?;
        }
        Some(Values::Inline { buf, len })
    } else {
        let v: Option<Vec<f64>> = items.map(|item| item.extract::<f64>().ok()).collect();
        v.map(Values::Owned)
    }
}

/// The values of a native float64 array `a` of shape (width,) or (N, width): a
/// C-contiguous batch borrowed, anything else copied through its strides.
fn from_array<'py>(py: Python<'py>, a: &Bound<'py, PyUntypedArray>, width: usize, what: &str) -> PyResult<Rows<'py>> {
    let shape = a.shape();
    let batch = match shape {
        [n] if *n == width => None,
        [n, w] if *w == width => Some(*n),
        _ => return Err(shape_error(py, shape, width, what)),
    };
    let count = batch.unwrap_or(1) * width;
    if count > INLINE && a.is_c_contiguous() && a.is_aligned() {
        let borrowed = a.cast::<PyArrayDyn<f64>>()?.try_readonly()?;
        return Ok(Rows {
            values: Values::Array(borrowed),
            batch,
        });
    }
    let strides = a.strides();
    let (row_stride, column_stride) = match strides {
        [s] => (0, *s),
        [r, c] => (*r, *c),
        _ => (0, 0), // unreachable: the shape has one or two axes
    };
    // SAFETY: `a` is alive while this runs (the GIL is held), and every offset below is
    // that of an element inside its shape, by numpy's strides; `read_unaligned` allows an
    // array that is not aligned. The values are copied at once, under the GIL, as
    // numpy's own functions read their inputs.
    let base = unsafe { (*a.as_array_ptr()).fields.data } as *const u8;
    let at = |i: usize, j: usize| -> f64 {
        let offset = i as isize * row_stride + j as isize * column_stride;
        unsafe { base.offset(offset).cast::<f64>().read_unaligned() }
    };
    let rows = batch.unwrap_or(1);
    let values = if count <= INLINE {
        let mut buf = [0.0; INLINE];
        for i in 0..rows {
            for j in 0..width {
                buf[i * width + j] = at(i, j);
            }
        }
        Values::Inline { buf, len: count }
    } else {
        let mut v = Vec::with_capacity(count);
        for i in 0..rows {
            v.extend((0..width).map(|j| at(i, j)));
        }
        Values::Owned(v)
    };
    Ok(Rows { values, batch })
}

fn check_shape<'py>(
    py: Python<'py>,
    values: Values<'py>,
    shape: &[usize],
    width: usize,
    what: &str,
) -> PyResult<Rows<'py>> {
    match shape {
        [n] if *n == width => Ok(Rows { values, batch: None }),
        [n, w] if *w == width => Ok(Rows {
            values,
            batch: Some(*n),
        }),
        _ => Err(shape_error(py, shape, width, what)),
    }
}

fn shape_error(py: Python<'_>, shape: &[usize], width: usize, what: &str) -> PyErr {
    let message = format!(
        "{what}: shape {} does not fit: expected ({width},) for one or (N, {width}) for a batch",
        shape_text(shape)
    );
    raise(py, "BadInput", message, |d| {
        d.set_item("input", what)?;
        d.set_item("shape", PyTuple::new(py, shape)?)?;
        d.set_item("expected", width)
    })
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

/// A float64 array of `shape` holding a copy of `data` (row-major; `data.len()` is the
/// product of `shape`): one array allocation, nothing else.
pub fn array_from_slice<'py>(py: Python<'py>, shape: &[usize], data: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    if shape.iter().product::<usize>() != data.len() || shape.len() > MAX_AXES {
        return Err(internal_shape_error(shape, data.len()));
    }
    let mut dims = [0 as npyffi::npy_intp; MAX_AXES];
    for (d, &n) in dims.iter_mut().zip(shape) {
        *d = n as npyffi::npy_intp;
    }
    // the float64 descriptor, looked up once (numpy's built-in descriptors live as long
    // as numpy)
    static FLOAT64: PyOnceLock<Py<PyArrayDescr>> = PyOnceLock::new();
    let descr = FLOAT64.get_or_init(py, || f64::get_dtype(py).unbind());
    // SAFETY: the numpy C API as `PyArray::new` calls it, with a descriptor reference of
    // our own for it to take (it steals one); a fresh C-contiguous array of `data.len()`
    // float64 elements (or a MemoryError) that nothing else sees yet, every element
    // written through its data pointer before it is returned.
    unsafe {
        pyo3::ffi::Py_INCREF(descr.as_ptr());
        let ptr = npyffi::PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type),
            descr.as_ptr().cast(),
            shape.len() as std::ffi::c_int,
            dims.as_mut_ptr(),
            std::ptr::null_mut(), // C-contiguous strides
            std::ptr::null_mut(), // numpy allocates the data
            0,
            std::ptr::null_mut(),
        );
        let a = Bound::from_owned_ptr_or_err(py, ptr)?;
        let values = (*ptr.cast::<npyffi::PyArrayObject>()).fields.data.cast::<f64>();
        std::ptr::copy_nonoverlapping(data.as_ptr(), values, data.len());
        Ok(a)
    }
}

/// Axes of the largest result ((N, F, 4, 4) frames).
const MAX_AXES: usize = 4;

/// A float64 array of `shape` holding `data` (row-major; `data.len()` is the product).
pub fn array<'py>(py: Python<'py>, shape: &[usize], data: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    if data.len() <= COPY_RESULT_MAX {
        return array_from_slice(py, shape, &data);
    }
    let len = data.len();
    let a = Array::from_shape_vec(IxDyn(shape), data).map_err(|_| internal_shape_error(shape, len))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A zero-filled float64 array of `shape` for a batch's results to be written into
/// ([`values_mut`]); numpy's calloc leaves the zeroing of a large one to the first write.
pub fn zeros<'py>(py: Python<'py>, shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    PyArrayDyn::<f64>::zeros(py, IxDyn(shape), false)
}

/// The values of an array made by [`zeros`], to fill (row-major).
///
/// # Safety
/// `a` must come from [`zeros`] and be seen by nothing else while the slice lives.
#[allow(clippy::mut_from_ref)] // numpy's `as_slice_mut` has this shape: exclusivity is the caller's promise
pub unsafe fn values_mut<'a>(a: &'a Bound<'_, PyArrayDyn<f64>>) -> &'a mut [f64] {
    // SAFETY: a fresh C-contiguous array, by the caller's promise not shared
    unsafe { a.as_slice_mut().unwrap_or_default() }
}

fn internal_shape_error(shape: &[usize], len: usize) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {len} values for shape {shape:?}"))
}

/// A bool array of `shape` holding `data` (row-major).
pub fn bool_array<'py>(py: Python<'py>, shape: &[usize], data: Vec<bool>) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// The shape of `per_row` results for `rows`: `per_row` alone for a single row, else
/// (N, *per_row).
pub fn out_shape(rows: &Rows<'_>, per_row: &[usize]) -> Vec<usize> {
    match rows.batch {
        None => per_row.to_vec(),
        Some(n) => std::iter::once(n).chain(per_row.iter().copied()).collect(),
    }
}
