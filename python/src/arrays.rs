//! numpy arguments: shape checks with messages naming the argument, reads in place where the
//! memory allows.

use nalgebra::{DMatrix, Vector3};
use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2, PyUntypedArrayMethods};
use pyo3::PyResult;

use crate::errors::value_error;

/// A float64 vector (any array-like; other dtypes converted).
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A float64 matrix (any array-like, C or Fortran order or strided).
pub type Matrix<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// The vector's elements as a slice of length `n`: in place when contiguous, else copied into
/// `buf`.
pub fn slice<'a>(
    arr: &'a Vector<'_>,
    buf: &'a mut Vec<f64>,
    name: &str,
    n: usize,
) -> PyResult<&'a [f64]> {
    let len = arr.len();
    if len != n {
        return Err(value_error(format!(
            "{name}: shape ({len},), expected ({n},)"
        )));
    }
    if let Ok(s) = arr.as_slice() {
        return Ok(s);
    }
    buf.clear();
    buf.extend(arr.as_array().iter());
    Ok(buf)
}

/// Copies a `rows`×`cols` array into the column-major `dst` (already of that size): one
/// `memcpy` for Fortran order, a transposing copy for C order or strided memory.
pub fn fill_matrix(dst: &mut DMatrix<f64>, arr: &Matrix<'_>, name: &str) -> PyResult<()> {
    let (rows, cols) = dst.shape();
    let shape = arr.shape();
    if shape != [rows, cols] {
        return Err(value_error(format!(
            "{name}: shape ({}, {}), expected ({rows}, {cols})",
            shape[0], shape[1]
        )));
    }
    if arr.is_fortran_contiguous() {
        if let Ok(s) = arr.as_slice() {
            dst.as_mut_slice().copy_from_slice(s);
            return Ok(());
        }
    }
    let a = arr.as_array();
    for c in 0..cols {
        for r in 0..rows {
            dst[(r, c)] = a[[r, c]];
        }
    }
    Ok(())
}

/// A 3-vector.
pub fn vector3(arr: &Vector<'_>, name: &str) -> PyResult<Vector3<f64>> {
    let a = arr.as_array();
    if a.len() != 3 {
        return Err(value_error(format!(
            "{name}: shape ({},), expected (3,)",
            a.len()
        )));
    }
    Ok(Vector3::new(a[0], a[1], a[2]))
}
