//! Core errors as Python exceptions.

use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::{PyErr, PyResult};
use truck_core::ParamError;

pub fn to_py(e: ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A numpy buffer that cannot be borrowed: read-only where it must be written, or in use (the
/// same array, or a view of it, passed twice; or being stepped by another thread).
pub fn borrow_error(what: &str, e: numpy::BorrowError) -> PyErr {
    let why = match e {
        numpy::BorrowError::NotWriteable => "is read-only: it must be a writeable array".to_string(),
        numpy::BorrowError::AlreadyBorrowed => {
            "is in use: it must not be (a view of) another argument, nor a buffer another thread is stepping"
                .to_string()
        }
        other => format!("cannot be borrowed: {other}"),
    };
    PyValueError::new_err(format!("{what} {why}"))
}

/// A numpy buffer that is not C-contiguous.
pub fn contiguous_error(what: &str) -> PyErr {
    PyValueError::new_err(format!("{what} must be C-contiguous (use numpy.ascontiguousarray)"))
}

/// Refuse an array that is not C-contiguous. (numpy's `as_slice` also hands out Fortran-ordered
/// arrays, whose memory order is the transpose: their rows would be read scrambled.)
pub fn require_c_order<'py, A: PyUntypedArrayMethods<'py>>(what: &str, a: &A) -> PyResult<()> {
    if a.is_c_contiguous() {
        Ok(())
    } else {
        Err(contiguous_error(what))
    }
}
