//! Helpers shared by the integration tests.
#![allow(dead_code)]

use truck_core::{simulate, RunSpec, SteerProfile, Trajectory, VehicleParams};

/// Step steer of `steer_wheel_deg` at `speed_kmh`: onset 1 s, ramp 0.2 s.
pub fn step_steer(params: VehicleParams, speed_kmh: f64, steer_wheel_deg: f64, duration_s: f64) -> Trajectory {
    let mut d = SteerProfile::step(steer_wheel_deg.to_radians(), 1.0, 0.2).unwrap();
    let spec = RunSpec::new(speed_kmh / 3.6, duration_s);
    simulate(params, &mut d, &spec).unwrap()
}

pub fn last(t: &Trajectory, name: &str) -> f64 {
    *t.column(name).unwrap().last().unwrap()
}

pub fn peak_abs(t: &Trajectory, name: &str) -> f64 {
    t.column(name).unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
