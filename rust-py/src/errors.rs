//! Core errors as structured Python exceptions, all `ValueError`s:
//!
//! - `ParameterError`: a refused parameter, option or input; `key` (the core's name), `value`
//!   (the refused number, or name), `allowed` (what it must be, as the message says) and `range`
//!   (`(kind, lo, hi)` of an interval refusal, in the key's SI unit, else None).
//! - `StateError`: snapshot bytes or a restored state that cannot be restored.
//! - `ArrayError`: a numpy buffer of the wrong shape, dtype or layout, read-only, or in use;
//!   `name` is the argument.
//!
//! The fields come from the core's [`truck_core::Error`] variants, never from its message: the
//! Python layer restates a refusal in its caller's names and units from them.

use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::{create_exception, IntoPyObjectExt, PyErr, PyResult};
use truck_core::params::Range;
use truck_core::Error;

// py: key: str | None
// py: value: object
// py: allowed: str | None
// py: range: tuple[str, float, float] | None
create_exception!(
    truck_env._core,
    ParameterError,
    PyValueError,
    "A refused parameter, option or input: attributes key, value, allowed and range ((kind, lo, hi) of an interval, else None)."
);
create_exception!(truck_env._core, StateError, PyValueError, "A state (get_state bytes) that cannot be restored.");
// py: name: str | None
create_exception!(
    truck_env._core,
    ArrayError,
    PyValueError,
    "A numpy buffer of the wrong shape, dtype or layout, read-only or in use: attribute name (the argument)."
);

/// The exception classes, with their attributes' defaults (for instances raised by Python code).
pub fn add_exceptions(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let p = py.get_type::<ParameterError>();
    for attr in ["key", "value", "allowed", "range"] {
        p.setattr(attr, py.None())?;
    }
    let a = py.get_type::<ArrayError>();
    a.setattr("name", py.None())?;
    m.add("ParameterError", p)?;
    m.add("StateError", py.get_type::<StateError>())?;
    m.add("ArrayError", a)?;
    Ok(())
}

/// `err` with attributes `attrs` set (or the error setting them raised).
fn with_attrs(py: Python<'_>, err: PyErr, attrs: PyResult<Vec<(&str, Bound<'_, PyAny>)>>) -> PyErr {
    let set = || -> PyResult<()> {
        for (name, v) in attrs? {
            err.value(py).setattr(name, v)?;
        }
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A `ParameterError` about `key`.
pub fn parameter_error<'py>(
    py: Python<'py>,
    message: String,
    key: impl IntoPyObjectExt<'py>,
    value: impl IntoPyObjectExt<'py>,
    allowed: Option<String>,
    range: Option<Range>,
) -> PyErr {
    let attrs = (|| {
        Ok(vec![
            ("key", key.into_bound_py_any(py)?),
            ("value", value.into_bound_py_any(py)?),
            ("allowed", allowed.into_bound_py_any(py)?),
            ("range", range.map(Range::parts).into_bound_py_any(py)?),
        ])
    })();
    with_attrs(py, ParameterError::new_err(message), attrs)
}

/// An `ArrayError` about argument `name`.
pub fn array_error(name: &str, message: String) -> PyErr {
    Python::attach(|py| {
        with_attrs(py, ArrayError::new_err(message), name.into_bound_py_any(py).map(|n| vec![("name", n)]))
    })
}

/// The exception of a core error, by its family.
pub fn to_py(e: Error) -> PyErr {
    let message = e.to_string();
    Python::attach(|py| match e {
        Error::Range { key, value, range } => {
            parameter_error(py, message, key, value, Some(range.describe()), Some(range))
        }
        Error::OutOfRange { key, value, allowed } => parameter_error(py, message, key, value, Some(allowed), None),
        Error::UnknownKey { key, valid } => {
            parameter_error(py, message, key.clone(), key, Some(format!("one of {valid}")), None)
        }
        Error::UnknownPreset { name, valid } => {
            parameter_error(py, message, "preset", name, Some(format!("one of {valid}")), None)
        }
        Error::Invalid { .. } => parameter_error(py, message, py.None(), py.None(), None, None),
        Error::State { .. } => StateError::new_err(message),
        Error::Buffer { .. } => array_error("buffers", message),
    })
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
    array_error(what, format!("{what} {why}"))
}

/// A numpy buffer that is not C-contiguous.
pub fn contiguous_error(what: &str) -> PyErr {
    array_error(what, format!("{what} must be C-contiguous (use numpy.ascontiguousarray)"))
}

/// A numpy buffer of the wrong shape.
pub fn shape_error(what: &str, expected: String, got: &[usize]) -> PyErr {
    array_error(what, format!("{what} must have shape {expected}, got {got:?}"))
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

/// `fmt_value(v)`: a number as every refusal prints it (`500`, `0.5`, `NaN`, `1e300`): the one
/// formatting, the core's.
#[pyfunction]
pub fn fmt_value(v: f64) -> String {
    truck_core::error::fmt_value(v)
}

/// `describe_range(kind, lo, hi, factor=1.0)`: the `range` of a `ParameterError` as its message
/// states it, with the bounds multiplied by `factor` (the same range in another unit, e.g. 3.6
/// for m/s as km/h).
#[pyfunction]
#[pyo3(signature = (kind, lo, hi, factor = 1.0))]
pub fn describe_range(kind: &str, lo: f64, hi: f64, factor: f64) -> PyResult<String> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(PyValueError::new_err(format!(
            "factor = {} is invalid: it must be finite and > 0",
            fmt_value(factor)
        )));
    }
    Range::from_parts(kind, lo, hi).map(|r| r.describe_scaled(factor)).ok_or_else(|| {
        PyValueError::new_err(format!(
            "kind = {kind:?} is invalid: it must be one of positive, non_negative, open_closed, closed, magnitude"
        ))
    })
}
