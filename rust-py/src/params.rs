//! `Params`: the vehicle parameters, addressed by dotted keys.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use truck_core::VehicleParams;

use crate::errors::to_py;

#[pyclass(module = "truck_env._core", name = "Params", eq)]
#[derive(Clone, PartialEq)]
pub struct PyParams {
    pub inner: VehicleParams,
}

#[pymethods]
impl PyParams {
    /// Parameters of `preset` with `overrides` applied (each key checked; unknown keys refused).
    #[new]
    #[pyo3(signature = (preset = "paper", **overrides))]
    // py: **overrides: float
    fn new(preset: &str, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = VehicleParams::preset(preset).map_err(to_py)?;
        if let Some(o) = overrides {
            for (k, v) in o.iter() {
                let key: String = k.extract()?;
                let value: f64 = v
                    .extract()
                    .map_err(|_| PyValueError::new_err(format!("{key} = {v} is invalid: it must be a number")))?;
                inner.set(&key, value).map_err(to_py)?;
            }
        }
        Ok(PyParams { inner })
    }

    #[staticmethod]
    fn keys() -> Vec<&'static str> {
        VehicleParams::keys().collect()
    }

    fn get(&self, key: &str) -> PyResult<f64> {
        self.inner.get(key).map_err(to_py)
    }

    fn set(&mut self, key: &str, value: f64) -> PyResult<()> {
        self.inner.set(key, value).map_err(to_py)
    }

    fn to_dict(&self) -> Vec<(&'static str, f64)> {
        VehicleParams::keys().map(|k| (k, self.inner.get(k).unwrap_or(f64::NAN))).collect()
    }

    fn copy(&self) -> Self {
        self.clone()
    }

    fn static_kingpin_load_n(&self) -> f64 {
        self.inner.static_kingpin_load_n()
    }

    fn __repr__(&self) -> String {
        format!(
            "Params(trailer.mass_kg={}, trailer.yaw_inertia_kgm2={}, tire_load={}, ...)",
            self.inner.trailer.mass_kg,
            self.inner.trailer.yaw_inertia_kgm2,
            if self.inner.tire_load == truck_core::TireLoadMode::Static { "static" } else { "quasi-static" }
        )
    }

    fn __getstate__(&self) -> Vec<(&'static str, f64)> {
        self.to_dict()
    }

    fn __setstate__(&mut self, state: Vec<(String, f64)>) -> PyResult<()> {
        let mut p = VehicleParams::paper();
        for (k, v) in state {
            p.set(&k, v).map_err(to_py)?;
        }
        self.inner = p;
        Ok(())
    }

    fn __getnewargs__(&self) -> (&'static str,) {
        ("paper",)
    }
}
