//! Core errors as Python exceptions.

use pyo3::exceptions::PyValueError;
use pyo3::PyErr;
use truck_core::ParamError;

pub fn to_py(e: ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}
