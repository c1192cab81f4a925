//! numpy ⇄ Rust: any array-like of real numbers in (converted to float64), C-ordered float64 arrays
//! out, and the shape checks that raise `ValueError`.

use numpy::ndarray::{Array1, ArrayView1, ArrayView2, ArrayView3, ArrayViewD, IxDyn};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
    ToPyArray,
};
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyInt, PyString};

use crate::errors::value_error;

/// An n-dimensional float64 array copied out of Python, in C order.
pub(crate) struct FloatArray {
    /// The entries in C (row-major) order.
    pub data: Vec<f64>,
    /// The numpy shape.
    pub shape: Vec<usize>,
}

/// `(2, 3)` — a numpy-style shape for messages.
pub(crate) fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// Converts any array-like of real numbers (ndarray of any real dtype and any strides, list, tuple,
/// scalar) to float64, like `numpy.asarray(obj, dtype=numpy.float64)`. Anything else (strings,
/// complex numbers, arbitrary objects) raises `TypeError` naming `what`.
pub(crate) fn float_array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<FloatArray> {
    // Fast path: already a native float64 ndarray. Copied out while holding the GIL (no borrow
    // tracking needed for a copy).
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(FloatArray { shape: array.shape().to_vec(), data: copy_c_order(array)? });
    }
    let not_numeric = |detail: String| PyTypeError::new_err(format!("{what} must be an array of real numbers, {detail}"));
    if obj.is_none() || obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(not_numeric(format!("got {}", obj.get_type().name()?)));
    }
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        let kind = array.dtype().kind();
        // float, signed and unsigned integer, bool, and object arrays (converted element by element).
        if !matches!(kind, b'f' | b'i' | b'u' | b'b' | b'O') {
            return Err(not_numeric(format!("got an array of dtype {}", array.dtype())));
        }
    }
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|e: PyErr| not_numeric(format!("got {} ({})", obj.get_type().name().map(|n| n.to_string()).unwrap_or_default(), e)))?;
    let array: &Bound<'_, PyArrayDyn<f64>> = &array;
    Ok(FloatArray { shape: array.shape().to_vec(), data: copy_c_order(array)? })
}

/// rust-numpy's array views hold at most this many dimensions (and panic beyond); NumPy 2 allows 64.
const MAX_VIEW_DIMENSIONS: usize = 32;

/// The entries of a float64 array in C order: a memcpy when the array is C-contiguous, else a strided
/// copy (through a C-ordered numpy copy for arrays with more dimensions than an ndarray view takes).
fn copy_c_order(array: &Bound<'_, PyArrayDyn<f64>>) -> PyResult<Vec<f64>> {
    if array.is_c_contiguous() {
        if let Ok(data) = array.to_vec() {
            return Ok(data);
        }
    }
    if array.ndim() <= MAX_VIEW_DIMENSIONS {
        return Ok(array.to_owned_array().iter().copied().collect());
    }
    let copy = array.call_method1("copy", ("C",))?;
    let copy = copy.cast::<PyArrayDyn<f64>>()?;
    copy.to_vec().map_err(|e| value_error(format!("cannot read the array: {e}")))
}

/// Joint-space vectors: one (n,) vector or a batch (N, n), rows in `data`.
pub(crate) struct JointBatch {
    /// N·n values, row after row.
    pub data: Vec<f64>,
    /// Whether the input was 2-D (the result is then stacked).
    pub batched: bool,
}

impl JointBatch {
    /// The rows (one for a 1-D input).
    pub fn rows(&self, n: usize) -> std::slice::Chunks<'_, f64> {
        self.data.chunks(n)
    }

    /// Row `k`.
    pub fn row(&self, n: usize, k: usize) -> &[f64] {
        &self.data[k * n..(k + 1) * n]
    }

    /// Number of rows N.
    pub fn count(&self, n: usize) -> usize {
        self.data.len() / n
    }
}

/// A (n,) vector or an (N, n) stack of vectors, e.g. joint positions; a wrong width raises
/// `ValueError` with the esg-core message ("joint positions q: expected 7 values, got 6").
pub(crate) fn joint_vectors(obj: &Bound<'_, PyAny>, n: usize, what: &str, name: &str) -> PyResult<JointBatch> {
    let array = float_array(obj, what)?;
    let wrong_length = |got: usize| {
        let text = esg_core::Error::WrongLength { what: what.to_owned(), expected: n, got }.to_string();
        value_error(format!("{text} ({name} has shape {})", shape_str(&array.shape)))
    };
    match array.shape.as_slice() {
        [len] if *len == n => Ok(JointBatch { data: array.data, batched: false }),
        [len] => Err(wrong_length(*len)),
        [_, len] if *len == n => Ok(JointBatch { data: array.data, batched: true }),
        [_, len] => Err(wrong_length(*len)),
        shape => Err(value_error(format!(
            "{name} must be a 1-D array of {n} values or a 2-D array of shape (N, {n}), got shape {}",
            shape_str(shape)
        ))),
    }
}

/// Exactly one (n,) vector.
pub(crate) fn joint_vector(obj: &Bound<'_, PyAny>, n: usize, what: &str, name: &str) -> PyResult<Vec<f64>> {
    let array = float_array(obj, what)?;
    match array.shape.as_slice() {
        [len] if *len == n => Ok(array.data),
        [len] => {
            let text = esg_core::Error::WrongLength { what: what.to_owned(), expected: n, got: *len }.to_string();
            Err(value_error(format!("{text} ({name} has shape {})", shape_str(&array.shape))))
        }
        shape => Err(value_error(format!("{name} must be a 1-D array of {n} values, got shape {}", shape_str(shape)))),
    }
}

/// A per-joint parameter: `None`, one number for every joint, or a sequence (one value per joint —
/// its length is checked by esg-core, which broadcasts a single value).
pub(crate) fn per_joint(obj: Option<&Bound<'_, PyAny>>, what: &str, name: &str) -> PyResult<Option<Vec<f64>>> {
    let Some(obj) = obj else { return Ok(None) };
    let array = float_array(obj, what)?;
    match array.shape.len() {
        0 | 1 => Ok(Some(array.data)),
        _ => Err(value_error(format!(
            "{name} must be a number or a 1-D sequence (one value per joint), got shape {}",
            shape_str(&array.shape)
        ))),
    }
}

/// A fixed-size vector such as the TCP offset (3,).
pub(crate) fn fixed_vector<const N: usize>(obj: &Bound<'_, PyAny>, what: &str, name: &str) -> PyResult<[f64; N]> {
    let array = float_array(obj, what)?;
    match (array.shape.as_slice(), <[f64; N]>::try_from(array.data.as_slice())) {
        ([_], Ok(v)) => Ok(v),
        _ => Err(value_error(format!("{name} must be a 1-D array of {N} values, got shape {}", shape_str(&array.shape)))),
    }
}

/// Whether `obj` is an integer for a count: a Python int or a NumPy integer scalar (anything with
/// `__index__` that is not an array).
fn is_integer(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(obj.is_instance_of::<PyInt>() || (!obj.is_instance_of::<PyUntypedArray>() && obj.hasattr("__index__")?))
}

/// A Python integer as i64; `None` when it does not fit (then only its sign and text are known).
fn integer_value(obj: &Bound<'_, PyAny>) -> PyResult<Option<i64>> {
    // pyo3 converts through `__index__`: a float raises TypeError, a too large int OverflowError.
    match obj.extract::<i64>() {
        Ok(v) => Ok(Some(v)),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => Ok(None),
        Err(e) => Err(e),
    }
}

/// The number of evenly spread directions, a Python integer of any size: `ValueError` when negative,
/// `EsgError` outside 1..=[`esg_core::MAX_DIRECTIONS`] (the esg-core message, with the exact value).
pub(crate) fn direction_count(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let value = integer_value(obj)?;
    let negative = match value {
        Some(v) => v < 0,
        None => obj.lt(0)?,
    };
    if negative {
        return Err(value_error(format!("the number of directions must be non-negative, got {}", obj.str()?)));
    }
    match value.and_then(|v| usize::try_from(v).ok()).filter(|v| (1..=esg_core::MAX_DIRECTIONS).contains(v)) {
        Some(count) => Ok(count),
        None => Err(crate::errors::esg_error_msg(format!(
            "number of directions must be between 1 and {}, got {}",
            esg_core::MAX_DIRECTIONS,
            obj.str()?
        ))),
    }
}

/// The task dimension of `esg.directions`: 1, 2 or 3, else `ValueError`.
pub(crate) fn task_dimension(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    match integer_value(obj)?.and_then(|v| usize::try_from(v).ok()).filter(|v| (1..=3).contains(v)) {
        Some(dim) => Ok(dim),
        None => Err(value_error(format!("dim must be 1, 2 or 3, got {}", obj.str()?))),
    }
}

/// Directions in task coordinates: an (N, d) array, or an integer N for esg's N evenly spread
/// directions ([`esg_core::directions`]).
pub(crate) fn directions(obj: &Bound<'_, PyAny>, d: usize) -> PyResult<Vec<Vec<f64>>> {
    if is_integer(obj)? {
        return esg_core::directions(d, direction_count(obj)?).map_err(crate::errors::esg_error);
    }
    let array = float_array(obj, "directions")?;
    match array.shape.as_slice() {
        [_, width] if *width == d => Ok(array.data.chunks(d).map(<[f64]>::to_vec).collect()),
        [_, width] => {
            let text = esg_core::Error::WrongLength { what: "direction".into(), expected: d, got: *width }.to_string();
            Err(value_error(format!("{text} (directions has shape {}; the task axes have {d} components)", shape_str(&array.shape))))
        }
        shape => Err(value_error(format!(
            "directions must be a 2-D array of shape (N, {d}) (one direction per row; [[...]] for a single one) or an int, got shape {}",
            shape_str(shape)
        ))),
    }
}

/// A C-ordered float64 numpy array of `shape` holding `data`. A length that does not match the shape
/// (a defect of the bindings or of esg-core, never of the input) raises `EsgError` rather than
/// panicking.
pub(crate) fn to_numpy<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let mismatch = || {
        crate::errors::esg_error_msg(format!(
            "internal error: {} values for an array of shape {} (please report this bug)",
            data.len(),
            shape_str(shape)
        ))
    };
    if shape.iter().try_fold(1usize, |acc, &s| acc.checked_mul(s)) != Some(data.len()) {
        return Err(mismatch());
    }
    // Large arrays: hand the Rust buffer over (no copy). Small ones: one numpy allocation and a memcpy.
    if data.len() > 4096 {
        let flat = Array1::from_vec(data).into_pyarray(py);
        return Ok(flat.reshape(shape)?.into_any());
    }
    let array = match *shape {
        [a] => ArrayView1::from_shape(a, &data).map(|v| v.to_pyarray(py).into_any()),
        [a, b] => ArrayView2::from_shape((a, b), &data).map(|v| v.to_pyarray(py).into_any()),
        [a, b, c] => ArrayView3::from_shape((a, b, c), &data).map(|v| v.to_pyarray(py).into_any()),
        _ => ArrayViewD::from_shape(IxDyn(shape), &data).map(|v| v.to_pyarray(py).into_any()),
    };
    array.map_err(|_| mismatch())
}

/// Appends the entries of `m` row after row (C order).
pub(crate) fn push_rows(out: &mut Vec<f64>, m: &nalgebra::DMatrix<f64>) {
    for i in 0..m.nrows() {
        out.extend(m.row(i).iter());
    }
}

/// The k×d matrix as a (k, d) array (also when k = 0).
pub(crate) fn matrix_to_numpy<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>, ncols: usize) -> PyResult<Bound<'py, PyAny>> {
    let mut data = Vec::with_capacity(m.len());
    push_rows(&mut data, m);
    to_numpy(py, data, &[m.nrows(), ncols])
}
