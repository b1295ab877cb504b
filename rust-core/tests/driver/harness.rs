//! Closed-loop runs of a driver over a road, with the measures of issue #11: cones struck, peak
//! |LTR| of both units, the DLC corridor's excursion, and path errors.
#![allow(dead_code)]

use truck_core::dynamics::ix;
use truck_core::preview_driver::{PreviewDriver, PreviewDriverParams};
use truck_core::task::TaskConfig;
use truck_core::{BodyOutline, DlcTrack, Driver, Input, PathFollower, PathFollowerParams, Road, Status};
use truck_core::{Vehicle, VehicleParams};

/// What one run measured.
#[derive(Clone, Debug, Default)]
pub struct Measures {
    /// Cones inside either unit's plan-view rectangle at some step (each cone once).
    pub cones: usize,
    pub peak_ltr_tractor: f64,
    pub peak_ltr_trailer: f64,
    /// Largest excursion of a body corner beyond a DLC lane edge [m] (<= 0: inside).
    pub excursion_m: f64,
    /// The same per unit (tractor, trailer), with the x where it happened [m].
    pub unit_excursion_m: [(f64, f64); 2],
    /// Largest |lateral offset| of the tractor CG from the path [m].
    pub peak_tractor_lateral_m: f64,
    /// Largest |lateral offset| of a trailer rear corner from the path [m].
    pub peak_trailer_rear_lateral_m: f64,
    /// Largest |lateral offset| of the centre of the trailer's rear from the path [m].
    pub peak_trailer_rear_centre_m: f64,
    /// Largest excursion of a trailer rear corner beyond the lane edge (|lateral| - width / 2) [m].
    pub trailer_rear_excursion_m: f64,
    /// Steering-wheel angles of every step [rad].
    pub steer_rad: Vec<f64>,
    /// Tractor lateral offsets of every step [m].
    pub lateral_m: Vec<f64>,
    /// Signed lateral offset of the trailer's rear centre from the path at every step [m].
    pub trailer_rear_lateral_m: Vec<f64>,
    /// Tractor CG x of every step [m].
    pub x_m: Vec<f64>,
    /// Tractor CG arc length along the path at every step [m].
    pub s_m: Vec<f64>,
    /// Tractor speed of every step [m/s].
    pub speed_mps: Vec<f64>,
    pub completed: bool,
}

/// The DLC task's default track (sections 30, 60, 30, 60, 30 m, heavy-vehicle lane widths).
pub fn task_track() -> DlcTrack {
    TaskConfig::double_lane_change().track
}

/// Drive `road` from a straight start at `start_x_m` (tractor CG) at `speed_kmh`, the speed
/// held by the vehicle's own controller, until the trailer's rear has passed the end of the
/// course by 2 m (or the numerical guard stops the run, or 3 times the course's time passes).
/// With `dlc` the cones of `dlc.cones(3.0)` are counted exactly as the task's corridor() tests
/// them (a cone inside a unit's rectangle of `BodyOutline::default()`), but for every step and
/// every cone (the task tests only near a lane edge), and the lane excursion is taken.
pub fn drive(
    params: VehicleParams,
    road: &Road,
    dlc: Option<&DlcTrack>,
    start_x_m: f64,
    speed_kmh: f64,
    steer: &mut dyn FnMut(&Vehicle) -> f64,
) -> Measures {
    let speed = speed_kmh / 3.6;
    let mut v = Vehicle::new(params, speed).unwrap();
    let mut y = *v.state();
    y[ix::X1] += start_x_m;
    y[ix::X2] += start_x_m;
    v.set_state(y);
    let b = BodyOutline::default();
    let cones = dlc.map(|t| t.cones(3.0)).unwrap_or_default();
    let mut struck = vec![false; cones.len()];
    let mut m = Measures {
        excursion_m: f64::NEG_INFINITY,
        unit_excursion_m: [(f64::NEG_INFINITY, f64::NAN); 2],
        trailer_rear_excursion_m: f64::NEG_INFINITY,
        ..Default::default()
    };
    let end_s = road.length_m() + 2.0;
    let max_steps = (3.0 * (end_s - start_x_m + 20.0) / speed / params.integrator.dt_s) as usize;
    for _ in 0..max_steps {
        let steer_rad = steer(&v);
        let input = Input { steer_wheel_rad: steer_rad, brake_torque_nm: [0.0; 6], target_speed_mps: speed };
        if v.step(&input).unwrap() != Status::Running {
            return m;
        }
        let (st, l) = (v.state(), v.loads());
        m.peak_ltr_tractor = m.peak_ltr_tractor.max(l.ltr_tractor.abs());
        m.peak_ltr_trailer = m.peak_ltr_trailer.max(l.ltr_trailer.abs());
        let tractor = BodyOutline::corners(
            b.tractor_front_m,
            b.tractor_rear_m,
            b.tractor_width_m,
            st[ix::X1],
            st[ix::Y1],
            st[ix::PSI1],
        );
        let trailer = BodyOutline::corners(
            b.trailer_front_m,
            b.trailer_rear_m,
            b.trailer_width_m,
            st[ix::X2],
            st[ix::Y2],
            st[ix::PSI2],
        );
        let f = road.project(st[ix::X1], st[ix::Y1]);
        m.peak_tractor_lateral_m = m.peak_tractor_lateral_m.max(f.lateral_m.abs());
        m.steer_rad.push(steer_rad);
        m.lateral_m.push(f.lateral_m);
        m.s_m.push(f.s_m);
        m.speed_mps.push(st[ix::U1]);
        let rc = [0.5 * (trailer[2][0] + trailer[3][0]), 0.5 * (trailer[2][1] + trailer[3][1])];
        let rear_lat = road.project(rc[0], rc[1]).lateral_m;
        m.peak_trailer_rear_centre_m = m.peak_trailer_rear_centre_m.max(rear_lat.abs());
        m.trailer_rear_lateral_m.push(rear_lat);
        m.x_m.push(st[ix::X1]);
        let mut rear_s = f64::INFINITY;
        for p in &trailer[2..4] {
            let g = road.project(p[0], p[1]);
            m.peak_trailer_rear_lateral_m = m.peak_trailer_rear_lateral_m.max(g.lateral_m.abs());
            let half = 0.5 * road.lane_width_m(g.s_m);
            m.trailer_rear_excursion_m = m.trailer_rear_excursion_m.max(g.lateral_m.abs() - half);
            rear_s = rear_s.min(g.s_m);
        }
        if let Some(t) = dlc {
            for (k, c) in [&tractor, &trailer].into_iter().enumerate() {
                let e = t.excursion(c);
                if e.0 > m.unit_excursion_m[k].0 {
                    m.unit_excursion_m[k] = e;
                }
                m.excursion_m = m.excursion_m.max(e.0);
            }
            let units = [
                (st[ix::X1], st[ix::Y1], st[ix::PSI1], b.tractor_front_m, b.tractor_rear_m, b.tractor_width_m),
                (st[ix::X2], st[ix::Y2], st[ix::PSI2], b.trailer_front_m, b.trailer_rear_m, b.trailer_width_m),
            ];
            for (k, cone) in cones.iter().enumerate() {
                if struck[k] {
                    continue;
                }
                for &(x, yy, psi, fr, rr, w) in &units {
                    let (s, c) = psi.sin_cos();
                    let (dx, dy) = (cone[0] - x, cone[1] - yy);
                    let (bx, by) = (c * dx + s * dy, -s * dx + c * dy);
                    if bx <= fr && bx >= -rr && by.abs() <= 0.5 * w {
                        struck[k] = true;
                        m.cones += 1;
                        break;
                    }
                }
            }
        }
        if rear_s > end_s {
            m.completed = true;
            break;
        }
    }
    m
}

/// The DLC task's run: its default track, the tractor CG 30 m before section 1, the paper preset.
pub fn dlc_with(speed_kmh: f64, steer: &mut dyn FnMut(&Vehicle) -> f64) -> Measures {
    let track = task_track();
    drive(VehicleParams::paper(), &Road::Dlc(track), Some(&track), -30.0, speed_kmh, steer)
}

/// The DLC run with the preview driver.
pub fn dlc_preview(speed_kmh: f64, params: PreviewDriverParams) -> Measures {
    let road = Road::Dlc(task_track());
    let mut d = PreviewDriver::new(params).unwrap();
    dlc_with(speed_kmh, &mut |v| d.steer_wheel_rad(v, &road))
}

/// The DLC run with the task's pure-pursuit path follower (0.7 s preview).
pub fn dlc_pure_pursuit(speed_kmh: f64) -> Measures {
    let mut d =
        PathFollower::new(PathFollowerParams { preview_time_s: 0.7, ..Default::default() }, task_track()).unwrap();
    dlc_with(speed_kmh, &mut |v| d.steer_wheel_rad(v.time_s(), v))
}
