//! The double lane change (DLC, the paper's first test): the heavy-vehicle ISO 3888-2 course of
//! [`crate::track::DlcTrack`], driven by the path-following driver model. The gates are the five
//! sections (the tractor CG between the first and the last cone); the manoeuvre is complete when
//! the whole vehicle, the trailer's rear included, has passed the end of section 5.

use super::config::TaskConfig;
use super::manoeuvre::{PathView, Progress, UnitPose};
use crate::driver::PathFollower;
use crate::error::ParamError;
use crate::inputs::Driver;
use crate::track::DlcTrack;
use crate::trig::atan;
use crate::vehicle::Vehicle;

#[derive(Clone, Debug)]
pub struct Dlc {
    pub track: DlcTrack,
    pub driver: PathFollower,
}

impl Dlc {
    pub const HAZARD_NAMES: &'static [&'static str] = &[];

    pub fn new(c: &TaskConfig) -> Result<Self, ParamError> {
        Ok(Dlc { track: c.track, driver: PathFollower::new(c.driver, c.track)? })
    }

    #[inline]
    pub fn steer_wheel_rad(&mut self, v: &Vehicle) -> f64 {
        self.driver.steer_wheel_rad(v.time_s(), v)
    }

    /// Largest excursion of a corner beyond the edges of the lane sections it is in [m].
    #[inline]
    pub fn excursion_m(&self, units: &[UnitPose; 2]) -> f64 {
        units.iter().map(|u| self.track.excursion(&u.corners()).0).fold(f64::NEG_INFINITY, f64::max)
    }

    /// The start pose's excursion beyond lane 1's edges, extended back to the start (every
    /// episode starts straight and centred, before the first cones: about -0.25 m).
    pub fn start_excursion_m(&self, units: &[UnitPose; 2]) -> f64 {
        let half_lane = 0.5 * self.track.lane_widths_m[0];
        units.iter().flat_map(|u| u.corners()).map(|p| p[1].abs() - half_lane).fold(f64::NEG_INFINITY, f64::max)
    }

    pub fn path_view(&self, x: f64, y: f64, yaw: f64) -> PathView {
        let (yc, slope, _) = self.track.centreline(x);
        PathView { lateral_m: y - yc, heading_rad: yaw - atan(slope) }
    }

    #[inline]
    pub fn progress(&self, units: &[UnitPose; 2]) -> Progress {
        let end = self.track.length_m();
        let x = units[0].x;
        Progress {
            in_gates: (0.0..=end).contains(&x),
            complete: units[1].rear()[0] > end,
            fraction: (x / end).clamp(0.0, 1.0),
        }
    }

    /// From the start pose until the trailer's rear passes the end of section 5 [m].
    pub fn course_distance_m(&self, _c: &TaskConfig, units: &[UnitPose; 2]) -> f64 {
        self.track.length_m() - units[1].rear()[0]
    }
}
