//! numpy arguments: shape checks with messages naming the argument, reads in place where the
//! memory allows.
//!
//! The per-step inputs take a fast path for what a loop passes every step, float64 numpy
//! arrays: their data is read where it is, without rust-numpy's borrow registration (a
//! shared table updated twice per array and call, most of the binding's cost per step). The
//! GIL is held and no Python code runs while the data is read, so the array cannot be resized
//! or freed meanwhile. Anything else (other dtypes, lists, strided memory) goes through
//! rust-numpy's checked conversion.

use nalgebra::{DMatrix, Vector3};
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::value_error;

/// A float64 vector (any array-like; other dtypes converted).
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A float64 matrix (any array-like, C or Fortran order or strided).
pub type Matrix<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

fn shape_error(name: &str, got: &[usize], expected: &str) -> PyErr {
    let dims: Vec<String> = got.iter().map(usize::to_string).collect();
    let got = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    value_error(format!("{name}: shape {got}, expected {expected}"))
}

/// The elements of a length-`n` vector: in place for a contiguous float64 array, else
/// converted into `buf`.
pub fn vector<'a>(
    obj: &'a Bound<'_, PyAny>,
    buf: &'a mut Vec<f64>,
    name: &str,
    n: usize,
) -> PyResult<&'a [f64]> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if a.is_contiguous() {
            if a.len() != n {
                return Err(shape_error(name, a.shape(), &format!("({n},)")));
            }
            // SAFETY: a contiguous float64 array of length n (checked above); the GIL is held
            // and no Python code runs until the step has read it (module doc).
            if let Ok(s) = unsafe { a.as_slice() } {
                return Ok(s);
            }
        }
    }
    let like: Vector = obj.extract()?;
    if like.len() != n {
        return Err(shape_error(name, like.shape(), &format!("({n},)")));
    }
    buf.clear();
    buf.extend(like.as_array().iter());
    Ok(buf)
}

/// Copies a `rows`×`cols` array into the column-major `dst` (already of that size): one
/// `memcpy` for a Fortran-order float64 array, a transposing copy for C order, rust-numpy's
/// conversion for anything else.
pub fn fill_matrix(dst: &mut DMatrix<f64>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let (rows, cols) = dst.shape();
    let expected = || format!("({rows}, {cols})");
    if let Ok(a) = obj.cast::<PyArray2<f64>>() {
        if a.shape() != [rows, cols] {
            return Err(shape_error(name, a.shape(), &expected()));
        }
        let (fortran, c_order) = (a.is_fortran_contiguous(), a.is_c_contiguous());
        if fortran || c_order {
            // SAFETY: a contiguous float64 array of rows × cols elements (checked above); the
            // GIL is held and no Python code runs while it is read (module doc).
            if let Ok(s) = unsafe { a.as_slice() } {
                if fortran {
                    dst.as_mut_slice().copy_from_slice(s);
                } else {
                    for r in 0..rows {
                        for c in 0..cols {
                            dst[(r, c)] = s[r * cols + c];
                        }
                    }
                }
                return Ok(());
            }
        }
    }
    let like: Matrix = obj.extract()?;
    if like.shape() != [rows, cols] {
        return Err(shape_error(name, like.shape(), &expected()));
    }
    let a = like.as_array();
    for c in 0..cols {
        for r in 0..rows {
            dst[(r, c)] = a[[r, c]];
        }
    }
    Ok(())
}

/// A 3-vector.
pub fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let mut buf = Vec::new();
    let v = vector(obj, &mut buf, name, 3)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}
