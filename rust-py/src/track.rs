//! `DlcTrack`, `BodyOutline` and `PathFollower`: the double lane change and its driver.

use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use truck_core::{BodyOutline, DlcTrack, PathFollower, PathFollowerParams};

use crate::errors::to_py;

#[pyclass(module = "truck_env._core", name = "DlcTrack", eq)]
#[derive(Clone, PartialEq)]
pub struct PyDlcTrack {
    pub inner: DlcTrack,
}

#[pymethods]
impl PyDlcTrack {
    /// A named layout (`"iso"`: ISO 3888-2 exactly; `"heavy"`: lengthened sections) for a
    /// vehicle of width `vehicle_width_m` (default: the body outline's widest unit).
    #[new]
    #[pyo3(signature = (name = "heavy", vehicle_width_m = None, section_lengths_m = None))]
    fn new(name: &str, vehicle_width_m: Option<f64>, section_lengths_m: Option<[f64; 5]>) -> PyResult<Self> {
        let b = vehicle_width_m.unwrap_or_else(|| BodyOutline::default().width_m());
        if !(b.is_finite() && b > 0.0 && b <= 5.0) {
            return Err(PyValueError::new_err(format!("vehicle_width_m = {b} is invalid: it must be in (0, 5]")));
        }
        let mut inner = DlcTrack::by_name(name, b).map_err(to_py)?;
        if let Some(s) = section_lengths_m {
            inner.section_lengths_m = s;
        }
        inner.validate().map_err(to_py)?;
        Ok(Self { inner })
    }

    #[getter]
    fn section_lengths_m(&self) -> [f64; 5] {
        self.inner.section_lengths_m
    }
    #[getter]
    fn lane_widths_m(&self) -> [f64; 3] {
        self.inner.lane_widths_m
    }
    #[getter]
    fn offset_m(&self) -> f64 {
        self.inner.offset_m
    }
    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.length_m()
    }
    fn stations_m(&self) -> [f64; 6] {
        self.inner.stations_m()
    }
    /// (x_start, x_end, centre_y, width) of lanes 1, 3 and 5 [m].
    fn lanes(&self) -> Vec<(f64, f64, f64, f64)> {
        self.inner.lanes().to_vec()
    }
    /// (y, dy/dx, curvature) of the centreline at `x_m`.
    fn centreline(&self, x_m: f64) -> (f64, f64, f64) {
        self.inner.centreline(x_m)
    }
    /// Cone positions, `(K, 2)` [m].
    #[pyo3(signature = (spacing_m = 3.0))]
    fn cones<'py>(&self, py: Python<'py>, spacing_m: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = self.inner.cones(spacing_m);
        let n = c.len();
        numpy::PyArray1::from_vec(py, c.into_iter().flatten().collect()).reshape([n, 2])
    }
    /// Largest excursion beyond a lane edge of the `(K, 2)` corner points, and its X.
    fn excursion(&self, corners: &Bound<'_, PyArray2<f64>>) -> PyResult<(f64, f64)> {
        let corners = corners.try_readonly().map_err(|e| crate::errors::borrow_error("corners", e))?;
        if corners.shape()[1] != 2 {
            return Err(PyValueError::new_err(format!("corners must have shape (K, 2), got {:?}", corners.shape())));
        }
        let pts: Vec<[f64; 2]> = corners.as_array().rows().into_iter().map(|r| [r[0], r[1]]).collect();
        Ok(self.inner.excursion(&pts))
    }
    fn __repr__(&self) -> String {
        format!(
            "DlcTrack(section_lengths_m={:?}, lane_widths_m={:?}, offset_m={:.4})",
            self.inner.section_lengths_m, self.inner.lane_widths_m, self.inner.offset_m
        )
    }
}

/// The plan-view outline as a dict (tractor/trailer front and rear from each CG, widths) [m].
#[pyfunction]
pub fn body_outline() -> Vec<(&'static str, f64)> {
    let b = BodyOutline::default();
    vec![
        ("tractor_front_m", b.tractor_front_m),
        ("tractor_rear_m", b.tractor_rear_m),
        ("tractor_width_m", b.tractor_width_m),
        ("trailer_front_m", b.trailer_front_m),
        ("trailer_rear_m", b.trailer_rear_m),
        ("trailer_width_m", b.trailer_width_m),
    ]
}

#[pyclass(module = "truck_env._core", name = "PathFollower")]
#[derive(Clone)]
pub struct PyPathFollower {
    pub inner: PathFollower,
}

#[pymethods]
impl PyPathFollower {
    /// Pure pursuit on `track`'s centreline; angles in rad, rate in rad/s.
    #[new]
    #[pyo3(signature = (track, preview_time_s = 1.0, min_preview_m = 5.0, max_steer_wheel_rad = None, max_rate_radps = None))]
    fn new(
        track: &PyDlcTrack,
        preview_time_s: f64,
        min_preview_m: f64,
        max_steer_wheel_rad: Option<f64>,
        max_rate_radps: Option<f64>,
    ) -> PyResult<Self> {
        let d = PathFollowerParams::default();
        let p = PathFollowerParams {
            preview_time_s,
            min_preview_m,
            max_steer_wheel_rad: max_steer_wheel_rad.unwrap_or(d.max_steer_wheel_rad),
            max_rate_radps: max_rate_radps.unwrap_or(d.max_rate_radps),
        };
        Ok(Self { inner: PathFollower::new(p, track.inner).map_err(to_py)? })
    }
    #[getter]
    fn preview_time_s(&self) -> f64 {
        self.inner.params.preview_time_s
    }
    #[getter]
    fn max_steer_wheel_rad(&self) -> f64 {
        self.inner.params.max_steer_wheel_rad
    }
    #[getter]
    fn max_rate_radps(&self) -> f64 {
        self.inner.params.max_rate_radps
    }
    #[getter]
    fn min_preview_m(&self) -> f64 {
        self.inner.params.min_preview_m
    }
}
