//! Steering profiles and whole runs.

use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use truck_core::{simulate as core_simulate, RunSpec, SteerProfile, N_OUTPUTS};

use crate::errors::to_py;
use crate::params::PyParams;
use crate::track::PyPathFollower;
use pyo3::exceptions::PyTypeError;

#[pyclass(module = "truck_env._core", name = "SteerProfile")]
#[derive(Clone)]
pub struct PySteerProfile {
    pub inner: SteerProfile,
}

#[pymethods]
impl PySteerProfile {
    #[staticmethod]
    #[pyo3(signature = (amplitude_rad, onset_s = 1.0, ramp_s = 0.2))]
    fn step(amplitude_rad: f64, onset_s: f64, ramp_s: f64) -> PyResult<Self> {
        Ok(Self { inner: SteerProfile::step(amplitude_rad, onset_s, ramp_s).map_err(to_py)? })
    }

    #[staticmethod]
    #[pyo3(signature = (amplitude_rad, frequency_hz, onset_s = 1.0, cycles = 0.0))]
    fn sine(amplitude_rad: f64, frequency_hz: f64, onset_s: f64, cycles: f64) -> PyResult<Self> {
        Ok(Self { inner: SteerProfile::sine(amplitude_rad, frequency_hz, onset_s, cycles).map_err(to_py)? })
    }

    #[staticmethod]
    fn table(time_s: Vec<f64>, steer_wheel_rad: Vec<f64>) -> PyResult<Self> {
        Ok(Self { inner: SteerProfile::table(time_s, steer_wheel_rad).map_err(to_py)? })
    }

    #[staticmethod]
    fn from_csv(text: &str) -> PyResult<Self> {
        Ok(Self { inner: SteerProfile::from_csv(text).map_err(to_py)? })
    }

    fn at(&self, time_s: f64) -> PyResult<f64> {
        if !time_s.is_finite() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "time_s = {time_s} is invalid: it must be finite"
            )));
        }
        Ok(self.inner.at(time_s))
    }

    fn __repr__(&self) -> String {
        format!("SteerProfile({:?})", self.inner)
    }
}

/// Run from straight driving at `speed_mps` for `duration_s`, steered by `driver` (a
/// `SteerProfile` or a `PathFollower`), the tractor CG starting at X = `start_x_m`; returns the
/// `(steps + 1, len(OUTPUT_NAMES))` history and the final status name.
#[pyfunction]
// py: driver: SteerProfile | PathFollower
#[pyo3(signature = (params, driver, speed_mps, duration_s, brake_torque_nm = None, start_x_m = 0.0))]
pub fn simulate<'py>(
    py: Python<'py>,
    params: &PyParams,
    driver: &Bound<'py, PyAny>,
    speed_mps: f64,
    duration_s: f64,
    brake_torque_nm: Option<[f64; 6]>,
    start_x_m: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, &'static str)> {
    let spec = RunSpec {
        brake_torque_nm: brake_torque_nm.unwrap_or([0.0; 6]),
        start_x_m,
        ..RunSpec::new(speed_mps, duration_s)
    };
    let p = params.inner;
    let traj = if let Ok(s) = driver.cast::<PySteerProfile>() {
        let mut d = s.borrow().inner.clone();
        py.detach(|| core_simulate(p, &mut d, &spec))
    } else if let Ok(f) = driver.cast::<PyPathFollower>() {
        let mut d = f.borrow().inner.clone();
        py.detach(|| core_simulate(p, &mut d, &spec))
    } else {
        return Err(PyTypeError::new_err(format!(
            "driver must be a SteerProfile or a PathFollower, not {}",
            driver.get_type().name()?
        )));
    }
    .map_err(to_py)?;
    let rows = traj.rows();
    let arr = numpy::PyArray1::from_vec(py, traj.data).reshape([rows, N_OUTPUTS])?;
    Ok((arr, traj.status.name()))
}
