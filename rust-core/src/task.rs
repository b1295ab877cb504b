//! Rollover-mitigation tasks for reinforcement learning: the paper's double lane change (DLC)
//! and step-steer cornering (SSC), each as an episode with observations, a reward, terminations
//! and statistics. Everything per step happens here, in Rust, so that a batch of environments is
//! stepped in one call (see [`TaskBatch`]); the Gymnasium layer only moves arrays.
//!
//! **Control.** The agent acts at `1 / (frame_skip dt)` Hz (default 20 Hz: 5 physics steps of
//! 0.01 s per action). Action (7 numbers, clipped to [-1, 1]):
//! - `a[0]`: steering-wheel correction target `a[0] * max_correction_deg`, reached at no more than
//!   `max_steer_rate_degps` (rate-limited actuator). Added to the driver model's steering
//!   (assist mode, default) or the whole steering (full-steering mode, where `max_correction_deg`
//!   is the full range).
//! - `a[1..7]`: brake commands FL, FR, RL, RR, TL, TR: torque `max(a, 0) * max_brake_torque_nm`
//!   (zero or negative = no brake, so a zero action is "do nothing").
//!
//! **Reward** per agent step (all terms dimensionless):
//! `r = -(w_ltr LTR^2 + w_cone n + w_speed s^2 + w_track (e_y / 1 m)^2 + w_steer (c / c_max)^2
//! + w_brake b)` where LTR is the larger |LTR| of the two units over the step's physics steps
//! (capped at 100, where the observation clips it),
//! n the cones struck in the step (DLC; each cone once), s the fraction of the episode's initial
//! speed lost (braking buys stability with time: this keeps the trade honest), e_y the tractor's lateral error from the DLC
//! centreline (0 in the SSC), c the applied steering correction and b the mean brake command
//! (0..1) over the six wheels. A terminal step adds `-terminal_penalty`.
//!
//! **Termination** (reason codes in [`Reason`]): rollover (|LTR| >= 1 on either unit: a wheel
//! lifts), jackknife (|articulation| > `jackknife_deg`), leaving the corridor (DLC: a body corner
//! more than `corridor_margin_m` beyond the lane edge of a lane section), numerical failure (the
//! core's guard). **Truncation** when the manoeuvre ends: DLC, the tractor CG passes the end of
//! section 5 by `end_margin_m` (or [`TaskConfig::time_limit_s`] passes: a truck braked to a
//! crawl); SSC, `ssc_duration_s` elapsed.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
// rand's StdRng is this generator; it is used directly because its state can be read and set
// (seed, stream, word position), which an exact snapshot of an env needs
use rand_chacha::ChaCha12Rng as StdRng;
use rayon::prelude::*;

use crate::driver::{PathFollower, PathFollowerParams};
use crate::dynamics::ix;
use crate::error::ParamError;
use crate::inputs::{Driver, SteerProfile};
use crate::params::VehicleParams;
use crate::track::{BodyOutline, DlcTrack};
use crate::trig::{atan, sin_cos};
use crate::vehicle::{Dynamic, Input, Status, Vehicle, MAX_STEER_WHEEL_RAD};

pub const ACTION_DIM: usize = 7;
pub const OBS_DIM: usize = 19;

/// Observation names, units and scaling (obs = value / scale), in order.
pub const OBS_SPEC: [(&str, &str, f64); OBS_DIM] = [
    ("tractor_ay", "m/s^2", 9.81),
    ("trailer_ay", "m/s^2", 9.81),
    ("tractor_yaw_rate", "rad/s", 0.5),
    ("trailer_yaw_rate", "rad/s", 0.5),
    ("hitch_fx", "N", 1.0e5),
    ("hitch_fy", "N", 1.0e5),
    ("hitch_fz", "N", 1.0e5),
    ("articulation", "rad", 0.5),
    ("articulation_rate", "rad/s", 0.5),
    ("speed", "m/s", 30.0),
    ("driver_steer", "rad (steering wheel)", 10.0),
    ("ltr_tractor", "-", 1.0),
    ("ltr_trailer", "-", 1.0),
    ("path_lateral_error", "m", 5.0),
    ("path_heading_error", "rad", 0.5),
    ("curvature_10m", "1/m", 0.01),
    ("curvature_20m", "1/m", 0.01),
    ("curvature_30m", "1/m", 0.01),
    ("steer_correction", "rad (steering wheel)", 10.0),
];

/// Envs per rayon task, and the batch size from which the pool is used: one task of 16 envs
/// (~40 us of work) ran 2.5 x slower on a pool thread than on the calling thread (waking it, the
/// envs' state in the other core's cache); two tasks (N = 32) already gain 1.3 x on 2 cores.
pub const ENVS_PER_TASK: usize = 16;
pub const PARALLEL_FROM_ENVS: usize = 2 * ENVS_PER_TASK;

/// Episode statistics, in order (written for every env each step; final at episode end).
pub const STAT_NAMES: [&str; 16] = [
    "return",
    "length",
    "peak_ltr_tractor",
    "peak_ltr_trailer",
    "peak_tractor_ay_mps2",
    "peak_trailer_ay_mps2",
    "peak_tractor_yaw_rate_radps",
    "peak_trailer_yaw_rate_radps",
    "cone_strikes",
    "max_excursion_m",
    "speed_lost_mps",
    "brake_energy_j",
    "rms_path_error_m",
    "initial_speed_mps",
    "peak_articulation_rad",
    "time_s",
];
pub const N_STATS: usize = STAT_NAMES.len();

/// Sampled scenario parameters, in order.
pub const SAMPLE_NAMES: [&str; 5] =
    ["speed_mps", "mu", "trailer_mass_kg", "trailer_cg_height_m", "steer_amplitude_rad"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    DoubleLaneChange,
    StepSteer,
}

/// Why an episode ended (0 = it has not).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i8)]
pub enum Reason {
    None = 0,
    Rollover = 1,
    Jackknife = 2,
    LeftCorridor = 3,
    NumericalFailure = 4,
    ManoeuvreComplete = 5,
}

impl Reason {
    /// The reason of a code (`Reason as i8`), if it is one.
    pub fn from_code(code: i8) -> Option<Reason> {
        [
            Reason::None,
            Reason::Rollover,
            Reason::Jackknife,
            Reason::LeftCorridor,
            Reason::NumericalFailure,
            Reason::ManoeuvreComplete,
        ]
        .into_iter()
        .find(|r| *r as i8 == code)
    }
}

pub const REASON_NAMES: [&str; 6] =
    ["", "rollover", "jackknife", "left_corridor", "numerical_failure", "manoeuvre_complete"];

/// Every key [`TaskConfig::set`] accepts.
pub const TASK_KEYS: [&str; 37] = [
    "max_episode_steps",
    "reward_cone",
    "reward_speed",
    "speed_kmh.lo",
    "speed_kmh.hi",
    "mu.lo",
    "mu.hi",
    "trailer_mass_kg.lo",
    "trailer_mass_kg.hi",
    "trailer_cg_height_m.lo",
    "trailer_cg_height_m.hi",
    "steer_amplitude_deg.lo",
    "steer_amplitude_deg.hi",
    "full_steering",
    "max_correction_deg",
    "max_steer_rate_degps",
    "max_brake_torque_nm",
    "frame_skip",
    "driver_preview_s",
    "start_before_m",
    "end_margin_m",
    "corridor_margin_m",
    "jackknife_deg",
    "rollover_ltr",
    "ssc_onset_s",
    "ssc_ramp_s",
    "ssc_duration_s",
    "reward_ltr",
    "reward_tracking",
    "reward_steer",
    "reward_brake",
    "terminal_penalty",
    "track.section_1_m",
    "track.section_2_m",
    "track.section_3_m",
    "track.section_4_m",
    "track.section_5_m",
];

/// A closed range sampled uniformly (lo == hi: fixed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    pub const fn fixed(v: f64) -> Self {
        Span { lo: v, hi: v }
    }
    fn sample(&self, rng: &mut StdRng) -> f64 {
        if self.lo == self.hi {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * rng.random::<f64>()
        }
    }
}

/// Reward weights (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardWeights {
    pub ltr: f64,
    /// Per cone struck (each cone counts once per episode).
    pub cone: f64,
    /// Weight of the squared fraction of the initial speed lost.
    pub speed: f64,
    pub tracking: f64,
    pub steer: f64,
    pub brake: f64,
    pub terminal_penalty: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            ltr: 1.0,
            cone: 1.0,
            speed: 0.5,
            tracking: 0.1,
            steer: 0.05,
            brake: 0.05,
            terminal_penalty: 100.0,
        }
    }
}

/// Everything that defines a task; shared by all envs of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskConfig {
    pub kind: TaskKind,
    /// Vehicle parameters before randomisation.
    pub base: VehicleParams,
    pub speed_kmh: Span,
    /// Road friction, set on all six tires.
    pub mu: Span,
    /// Trailer (with payload) mass [kg]; the yaw inertia scales with it (same radius of gyration).
    pub trailer_mass_kg: Span,
    pub trailer_cg_height_m: Span,
    /// SSC steering-wheel step amplitude [deg] (its sign is drawn at random: left or right).
    pub steer_amplitude_deg: Span,
    pub full_steering: bool,
    pub max_correction_deg: f64,
    pub max_steer_rate_degps: f64,
    pub max_brake_torque_nm: f64,
    pub frame_skip: u32,
    pub track: DlcTrack,
    pub driver: PathFollowerParams,
    /// DLC: the tractor CG starts this far before section 1 [m].
    pub start_before_m: f64,
    pub end_margin_m: f64,
    pub corridor_margin_m: f64,
    pub jackknife_deg: f64,
    pub rollover_ltr: f64,
    pub ssc_onset_s: f64,
    pub ssc_ramp_s: f64,
    pub ssc_duration_s: f64,
    /// Truncate after this many agent steps (0: only the task's own limits).
    pub max_episode_steps: u32,
    pub weights: RewardWeights,
}

impl TaskConfig {
    /// The DLC task's defaults: the paper vehicle, 60-90 km/h, the "assist" mode, and a heavy-
    /// vehicle DLC with 60 m transitions driven with a 0.7 s preview. The uncontrolled truck
    /// completes it across the speed range; at 90 km/h its trailer LTR peaks near 0.9.
    pub fn double_lane_change() -> Self {
        let body = BodyOutline::default();
        let mut track = DlcTrack::heavy_vehicle(body.width_m());
        track.section_lengths_m = [30.0, 60.0, 30.0, 60.0, 30.0];
        TaskConfig {
            kind: TaskKind::DoubleLaneChange,
            base: VehicleParams::paper(),
            speed_kmh: Span { lo: 60.0, hi: 90.0 },
            mu: Span::fixed(0.99),
            trailer_mass_kg: Span::fixed(28730.0),
            trailer_cg_height_m: Span::fixed(2.06),
            steer_amplitude_deg: Span::fixed(0.0),
            full_steering: false,
            max_correction_deg: 90.0,
            max_steer_rate_degps: 400.0,
            max_brake_torque_nm: 20e3,
            frame_skip: 5,
            track,
            driver: PathFollowerParams { preview_time_s: 0.7, ..Default::default() },
            start_before_m: 30.0,
            end_margin_m: 10.0,
            corridor_margin_m: 3.0,
            jackknife_deg: 45.0,
            rollover_ltr: 1.0,
            ssc_onset_s: 1.0,
            ssc_ramp_s: 0.2,
            ssc_duration_s: 8.0,
            max_episode_steps: 0,
            weights: RewardWeights::default(),
        }
    }

    /// The SSC task's defaults: 60-90 km/h, a steering-wheel step of 30-45 deg (left or right)
    /// at 1 s over 0.2 s, 8 s episodes.
    pub fn step_steer() -> Self {
        TaskConfig {
            kind: TaskKind::StepSteer,
            steer_amplitude_deg: Span { lo: 30.0, hi: 45.0 },
            ..Self::double_lane_change()
        }
    }

    /// Check the whole configuration, naming the first bad field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.base.validate()?;
        self.track.validate()?;
        // named by the option that sets it (TASK_KEYS), not the driver's own field
        self.driver.validate().map_err(|e| match e {
            ParamError::OutOfRange { key: "driver.preview_time_s", value, allowed } => {
                ParamError::OutOfRange { key: "driver_preview_s", value, allowed }
            }
            other => other,
        })?;
        let span = |key: &'static str, s: Span, lo: f64, hi: f64| -> Result<(), ParamError> {
            for v in [s.lo, s.hi] {
                if !(v.is_finite() && v >= lo && v <= hi) {
                    return Err(ParamError::OutOfRange { key, value: v, allowed: format!("in [{lo}, {hi}]") });
                }
            }
            if s.lo > s.hi {
                return Err(ParamError::Invalid { what: format!("{key}: low {} above high {}", s.lo, s.hi) });
            }
            Ok(())
        };
        span("speed_kmh", self.speed_kmh, 20.0, 150.0)?;
        // every drawn speed must be one the vehicle can start at (see vehicle::check_start)
        crate::vehicle::check_start(&self.base, self.speed_kmh.hi / 3.6)
            .map_err(|e| ParamError::Invalid { what: format!("speed_kmh.hi = {}: {e}", self.speed_kmh.hi) })?;
        span("mu", self.mu, 0.05, 2.0)?;
        span("trailer_mass_kg", self.trailer_mass_kg, 2000.0, 60000.0)?;
        span("trailer_cg_height_m", self.trailer_cg_height_m, 0.5, 4.0)?;
        span("steer_amplitude_deg", self.steer_amplitude_deg, 0.0, 540.0)?;
        let scalar = |key: &'static str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v > lo && v <= hi {
                Ok(())
            } else {
                Err(ParamError::OutOfRange { key, value: v, allowed: format!("in ({lo}, {hi}]") })
            }
        };
        scalar("max_correction_deg", self.max_correction_deg, 0.0, 720.0)?;
        scalar("max_steer_rate_degps", self.max_steer_rate_degps, 0.0, 5000.0)?;
        scalar("max_brake_torque_nm", self.max_brake_torque_nm, 0.0, 1e5)?;
        scalar("start_before_m", self.start_before_m, 0.0, 1000.0)?;
        scalar("end_margin_m", self.end_margin_m, -1.0, 1000.0)?;
        scalar("corridor_margin_m", self.corridor_margin_m, 0.0, 100.0)?;
        scalar("jackknife_deg", self.jackknife_deg, 0.0, 180.0)?;
        scalar("rollover_ltr", self.rollover_ltr, 0.0, 10.0)?;
        for (key, v) in [("ssc_onset_s", self.ssc_onset_s), ("ssc_ramp_s", self.ssc_ramp_s)] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return Err(ParamError::OutOfRange { key, value: v, allowed: "in [0, 100]".into() });
            }
        }
        scalar("ssc_duration_s", self.ssc_duration_s, 0.0, 3600.0)?;
        let w = &self.weights;
        for (k, v) in [
            ("reward_ltr", w.ltr),
            ("reward_cone", w.cone),
            ("reward_speed", w.speed),
            ("reward_tracking", w.tracking),
            ("reward_steer", w.steer),
            ("reward_brake", w.brake),
            ("terminal_penalty", w.terminal_penalty),
        ] {
            if !(v.is_finite() && (0.0..=1e6).contains(&v)) {
                return Err(ParamError::OutOfRange { key: k, value: v, allowed: "in [0, 1e6]".into() });
            }
        }
        if !(1..=100).contains(&self.frame_skip) {
            return Err(ParamError::OutOfRange {
                key: "frame_skip",
                value: f64::from(self.frame_skip),
                allowed: "an integer in [1, 100]".into(),
            });
        }
        Ok(())
    }

    /// Set one option by key (ranges as `key.lo` / `key.hi`, booleans as 0/1). Values are
    /// checked by [`TaskConfig::validate`]; an unknown key is refused with the list of valid ones.
    pub fn set(&mut self, key: &str, v: f64) -> Result<(), ParamError> {
        let flag = |v: f64| {
            if v == 0.0 || v == 1.0 {
                Ok(v == 1.0)
            } else {
                Err(ParamError::OutOfRange { key: "full_steering", value: v, allowed: "0 or 1".into() })
            }
        };
        match key {
            "speed_kmh.lo" => self.speed_kmh.lo = v,
            "speed_kmh.hi" => self.speed_kmh.hi = v,
            "mu.lo" => self.mu.lo = v,
            "mu.hi" => self.mu.hi = v,
            "trailer_mass_kg.lo" => self.trailer_mass_kg.lo = v,
            "trailer_mass_kg.hi" => self.trailer_mass_kg.hi = v,
            "trailer_cg_height_m.lo" => self.trailer_cg_height_m.lo = v,
            "trailer_cg_height_m.hi" => self.trailer_cg_height_m.hi = v,
            "steer_amplitude_deg.lo" => self.steer_amplitude_deg.lo = v,
            "steer_amplitude_deg.hi" => self.steer_amplitude_deg.hi = v,
            "full_steering" => self.full_steering = flag(v)?,
            "max_correction_deg" => self.max_correction_deg = v,
            "max_steer_rate_degps" => self.max_steer_rate_degps = v,
            "max_brake_torque_nm" => self.max_brake_torque_nm = v,
            "frame_skip" => {
                if v.fract() != 0.0 || !(1.0..=100.0).contains(&v) {
                    return Err(ParamError::OutOfRange {
                        key: "frame_skip",
                        value: v,
                        allowed: "an integer in [1, 100]".into(),
                    });
                }
                self.frame_skip = v as u32
            }
            "driver_preview_s" => self.driver.preview_time_s = v,
            "start_before_m" => self.start_before_m = v,
            "end_margin_m" => self.end_margin_m = v,
            "corridor_margin_m" => self.corridor_margin_m = v,
            "jackknife_deg" => self.jackknife_deg = v,
            "rollover_ltr" => self.rollover_ltr = v,
            "ssc_onset_s" => self.ssc_onset_s = v,
            "ssc_ramp_s" => self.ssc_ramp_s = v,
            "ssc_duration_s" => self.ssc_duration_s = v,
            "max_episode_steps" => {
                if v.fract() != 0.0 || !(0.0..=1e7).contains(&v) {
                    return Err(ParamError::OutOfRange {
                        key: "max_episode_steps",
                        value: v,
                        allowed: "an integer in [0, 1e7]".into(),
                    });
                }
                self.max_episode_steps = v as u32
            }
            "reward_ltr" => self.weights.ltr = v,
            "reward_cone" => self.weights.cone = v,
            "reward_speed" => self.weights.speed = v,
            "reward_tracking" => self.weights.tracking = v,
            "reward_steer" => self.weights.steer = v,
            "reward_brake" => self.weights.brake = v,
            "terminal_penalty" => self.weights.terminal_penalty = v,
            "track.section_1_m" => self.track.section_lengths_m[0] = v,
            "track.section_2_m" => self.track.section_lengths_m[1] = v,
            "track.section_3_m" => self.track.section_lengths_m[2] = v,
            "track.section_4_m" => self.track.section_lengths_m[3] = v,
            "track.section_5_m" => self.track.section_lengths_m[4] = v,
            _ => {
                return Err(ParamError::UnknownKey { key: key.to_string(), valid: TASK_KEYS.join(", ") });
            }
        }
        Ok(())
    }

    /// Agent step length [s].
    pub fn agent_dt_s(&self) -> f64 {
        self.base.integrator.dt_s * f64::from(self.frame_skip)
    }

    /// Simulated time after which an episode is truncated whatever happens [s]: the SSC's
    /// duration; for the DLC, 1.5 times the time to drive the course at the lowest speed (a truck
    /// braked to a crawl would otherwise never finish).
    pub fn time_limit_s(&self) -> f64 {
        match self.kind {
            TaskKind::DoubleLaneChange => {
                (self.start_before_m + self.track.length_m() + self.end_margin_m) / (self.speed_kmh.lo / 3.6) * 1.5
            }
            TaskKind::StepSteer => self.ssc_duration_s,
        }
    }

    /// Longest possible episode in agent steps (Gymnasium's `max_episode_steps`).
    pub fn max_episode_steps(&self) -> usize {
        let own = (self.time_limit_s() / self.agent_dt_s()).ceil() as usize;
        if self.max_episode_steps > 0 {
            own.min(self.max_episode_steps as usize)
        } else {
            own
        }
    }
}

/// The scenario's own steering source.
#[derive(Clone, Debug)]
enum Steering {
    Path(PathFollower),
    Profile(SteerProfile),
}

/// The DLC start pose's excursion beyond lane 1's edges (extended back to the start) [m]: the
/// initial value of the `max_excursion_m` statistic, so that an episode that ends before its
/// first lane still reports a finite value. Every episode starts straight and centred, so it is
/// the widest unit's half width minus lane 1's (about -0.25 m).
fn start_excursion_m(c: &TaskConfig) -> f64 {
    let b = BodyOutline::default();
    let half_lane = 0.5 * c.track.lane_widths_m[0];
    let corners = [
        BodyOutline::corners(b.tractor_front_m, b.tractor_rear_m, b.tractor_width_m, 0.0, 0.0, 0.0),
        BodyOutline::corners(b.trailer_front_m, b.trailer_rear_m, b.trailer_width_m, 0.0, 0.0, 0.0),
    ];
    corners.iter().flatten().map(|p| p[1].abs() - half_lane).fold(f64::NEG_INFINITY, f64::max)
}

/// One environment: vehicle, driver, RNG and episode bookkeeping.
#[derive(Clone, Debug)]
pub struct TaskEnv {
    cfg: Arc<TaskConfig>,
    cones: Arc<Vec<[f64; 2]>>,
    vehicle: Vehicle,
    steering: Steering,
    rng: StdRng,
    sample: [f64; 5],
    correction_rad: f64,
    driver_rad: f64,
    struck: Vec<bool>,
    stats: [f64; N_STATS],
    sq_path_error: f64,
    /// Set when an episode has ended and no reset happened yet.
    pub done: Reason,
}

/// What one agent step returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub reason: Reason,
}

impl TaskEnv {
    pub fn new(cfg: Arc<TaskConfig>, cones: Arc<Vec<[f64; 2]>>, seed: u64) -> Result<Self, ParamError> {
        let vehicle = Vehicle::new(cfg.base, cfg.speed_kmh.lo / 3.6)?;
        let steering = Steering::Profile(SteerProfile::Step { amplitude_rad: 0.0, onset_s: 0.0, ramp_s: 0.0 });
        let n = cones.len();
        let mut e = TaskEnv {
            cfg,
            cones,
            vehicle,
            steering,
            rng: StdRng::seed_from_u64(seed),
            sample: [0.0; 5],
            correction_rad: 0.0,
            driver_rad: 0.0,
            struck: vec![false; n],
            stats: [0.0; N_STATS],
            sq_path_error: 0.0,
            done: Reason::None,
        };
        e.reset(None)?;
        Ok(e)
    }

    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    pub fn sample(&self) -> &[f64; 5] {
        &self.sample
    }
    pub fn stats(&self) -> &[f64; N_STATS] {
        &self.stats
    }

    /// Start a new episode: reseed if asked, draw the scenario, place the vehicle.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), ParamError> {
        if let Some(s) = seed {
            self.rng = StdRng::seed_from_u64(s);
        }
        let c = &*self.cfg;
        let speed = c.speed_kmh.sample(&mut self.rng) / 3.6;
        let mu = c.mu.sample(&mut self.rng);
        let mass = c.trailer_mass_kg.sample(&mut self.rng);
        let cg_h = c.trailer_cg_height_m.sample(&mut self.rng);
        let amp = c.steer_amplitude_deg.sample(&mut self.rng).to_radians();
        let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
        let sample = [speed, mu, mass, cg_h, sign * amp];
        let (mut v, mut steering) = Self::episode(c, &sample)?;
        if c.kind == TaskKind::DoubleLaneChange {
            let mut y = *v.state();
            y[ix::X1] -= c.start_before_m;
            y[ix::X2] -= c.start_before_m;
            v.set_state(y);
        }
        match &mut steering {
            Steering::Path(d) => d.reset(),
            Steering::Profile(d) => d.reset(),
        }
        self.vehicle = v;
        self.steering = steering;
        self.sample = sample;
        self.correction_rad = 0.0;
        self.driver_rad = 0.0;
        self.struck.iter_mut().for_each(|s| *s = false);
        self.stats = [0.0; N_STATS];
        self.stats[13] = speed;
        // the DLC's excursion starts at the start pose's (see `start_excursion_m`); the SSC has
        // no lanes: 0
        self.stats[9] = if self.cfg.kind == TaskKind::DoubleLaneChange { start_excursion_m(&self.cfg) } else { 0.0 };
        self.sq_path_error = 0.0;
        self.done = Reason::None;
        Ok(())
    }

    /// The vehicle (at its straight start) and the steering source of an episode whose scenario is
    /// `sample` ([`SAMPLE_NAMES`]): the base parameters with the drawn friction on all six tires
    /// and the drawn trailer mass (yaw inertia scaled with it, same radius of gyration) and CG
    /// height. Used by `reset` and, to rebuild an env exactly, by `restore`.
    fn episode(c: &TaskConfig, sample: &[f64; 5]) -> Result<(Vehicle, Steering), ParamError> {
        let [speed, mu, mass, cg_h, amp] = *sample;
        let mut p = c.base;
        for t in [&mut p.front_tire, &mut p.rear_tire, &mut p.trailer_tire] {
            t.mu = mu;
        }
        let k2 = p.trailer.yaw_inertia_kgm2 / p.trailer.mass_kg;
        p.trailer.mass_kg = mass;
        p.trailer.yaw_inertia_kgm2 = k2 * mass;
        p.trailer.cg_height_m = cg_h;
        let v = Vehicle::new(p, speed)?;
        let steering = match c.kind {
            TaskKind::DoubleLaneChange => Steering::Path(PathFollower::new(c.driver, c.track)?),
            TaskKind::StepSteer => Steering::Profile(SteerProfile::step(amp, c.ssc_onset_s, c.ssc_ramp_s)?),
        };
        Ok((v, steering))
    }

    /// Refuse a non-finite action (before anything moves).
    pub fn check_action(action: &[f64]) -> Result<(), ParamError> {
        if action.len() != ACTION_DIM {
            return Err(ParamError::Invalid {
                what: format!("action needs {ACTION_DIM} values, got {}", action.len()),
            });
        }
        for (i, a) in action.iter().enumerate() {
            if !a.is_finite() {
                return Err(ParamError::Invalid { what: format!("action[{i}] = {a} is not finite") });
            }
        }
        Ok(())
    }

    /// One agent step (`frame_skip` physics steps). The action must have passed `check_action`.
    pub fn step(&mut self, action: &[f64]) -> StepResult {
        let c = Arc::clone(&self.cfg);
        let dt = c.base.integrator.dt_s;
        let corr_max = c.max_correction_deg.to_radians();
        let target = action[0].clamp(-1.0, 1.0) * corr_max;
        let rate = c.max_steer_rate_degps.to_radians() * dt;
        let mut brake = [0.0; 6];
        for k in 0..6 {
            brake[k] = action[1 + k].clamp(0.0, 1.0) * c.max_brake_torque_nm;
        }
        let brake_frac = brake.iter().sum::<f64>() / (6.0 * c.max_brake_torque_nm);
        let mut ltr_max = 0.0f64;
        let cones_before = self.stats[8];
        let mut reason = Reason::None;
        let mut truncated = false;
        // a truck braked to a crawl never reaches the end: stop it at the task's time limit
        let time_limit_s = c.time_limit_s();
        for _ in 0..c.frame_skip {
            self.correction_rad += (target - self.correction_rad).clamp(-rate, rate);
            let t = self.vehicle.time_s();
            self.driver_rad = if c.full_steering {
                0.0
            } else {
                match &mut self.steering {
                    Steering::Path(d) => d.steer_wheel_rad(t, &self.vehicle),
                    Steering::Profile(p) => p.at(t),
                }
            };
            let steer = (self.driver_rad + self.correction_rad).clamp(-MAX_STEER_WHEEL_RAD, MAX_STEER_WHEEL_RAD);
            let input = Input { steer_wheel_rad: steer, brake_torque_nm: brake, target_speed_mps: self.sample[0] };
            let status = self.vehicle.step_unchecked(&input, None);
            if status != Status::Running {
                reason = Reason::NumericalFailure;
                break;
            }
            // what the outputs would say, read straight from the vehicle (building all of
            // `Outputs` every physics step cost more than the reads)
            let (y, l, dr) = (self.vehicle.state(), self.vehicle.loads(), self.vehicle.drivers());
            let time_s = self.vehicle.time_s();
            let articulation_rad = y[ix::PSI1] - y[ix::PSI2];
            let s = &mut self.stats;
            let lt = l.ltr_tractor.abs().max(l.ltr_trailer.abs());
            ltr_max = ltr_max.max(lt);
            s[2] = s[2].max(l.ltr_tractor.abs());
            s[3] = s[3].max(l.ltr_trailer.abs());
            s[4] = s[4].max(dr.tractor_ay_mps2.abs());
            s[5] = s[5].max(dr.trailer_ay_mps2.abs());
            s[6] = s[6].max(y[ix::R1].abs());
            s[7] = s[7].max(y[ix::R2].abs());
            s[10] = s[13] - y[ix::U1];
            s[11] += dt * (0..6).map(|k| brake[k] * y[ix::W0 + k]).sum::<f64>();
            s[14] = s[14].max(articulation_rad.abs());
            s[15] = time_s;
            if lt >= c.rollover_ltr {
                reason = Reason::Rollover;
                break;
            }
            if articulation_rad.abs() > c.jackknife_deg.to_radians() {
                reason = Reason::Jackknife;
                break;
            }
            if c.kind == TaskKind::DoubleLaneChange {
                let (x1, y1) = (y[ix::X1], y[ix::Y1]);
                let exc = self.corridor();
                if exc > c.corridor_margin_m {
                    reason = Reason::LeftCorridor;
                    break;
                }
                let yc = c.track.centreline_y(x1);
                self.sq_path_error += (y1 - yc).powi(2);
                if x1 > c.track.length_m() + c.end_margin_m || time_s >= time_limit_s {
                    truncated = true;
                    break;
                }
            } else if time_s >= c.ssc_duration_s - 0.5 * dt {
                truncated = true;
                break;
            }
        }
        let terminated = reason != Reason::None;
        let o = self.vehicle.outputs();
        let e_y = if c.kind == TaskKind::DoubleLaneChange {
            o.tractor_y_m - c.track.centreline_y(o.tractor_x_m)
        } else {
            0.0
        };
        let w = &c.weights;
        // (a max_correction_deg so small that it is 0 rad allows no correction and costs nothing)
        let steer_frac = if corr_max > 0.0 { self.correction_rad / corr_max } else { 0.0 };
        // capped where the observation clips it: degenerate parameters (a 1e-300 m track) can
        // give huge but finite LTRs whose square overflows
        let ltr_max = ltr_max.min(100.0);
        let mut reward = -(w.ltr * ltr_max * ltr_max
            + w.cone * (self.stats[8] - cones_before)
            + w.speed * ((self.sample[0] - o.speed_mps) / self.sample[0]).max(0.0).powi(2)
            + w.tracking * e_y * e_y
            + w.steer * steer_frac.powi(2)
            + w.brake * brake_frac);
        if terminated {
            reward -= w.terminal_penalty;
        }
        let s = &mut self.stats;
        s[0] += reward;
        s[1] += 1.0;
        if c.max_episode_steps > 0 && s[1] >= f64::from(c.max_episode_steps) && !terminated {
            truncated = true;
        }
        let physics_steps = (s[15] / dt).round().max(1.0);
        s[12] = (self.sq_path_error / physics_steps).sqrt();
        if terminated || truncated {
            self.done = if terminated { reason } else { Reason::ManoeuvreComplete };
        }
        StepResult {
            reward,
            terminated,
            truncated,
            reason: if truncated && !terminated { Reason::ManoeuvreComplete } else { reason },
        }
    }

    /// Largest excursion beyond a lane edge of either unit; counts cones inside a footprint.
    fn corridor(&mut self) -> f64 {
        let b = BodyOutline::default();
        let y = self.vehicle.state();
        // (x, y, sin yaw, cos yaw, front, rear, width) of each unit: one rotation per unit for
        // its corners and the cone test
        let unit = |x: usize, yy: usize, psi: usize, f: f64, r: f64, w: f64| {
            let (s, c) = sin_cos(y[psi]);
            (y[x], y[yy], s, c, f, r, w)
        };
        let units = [
            unit(ix::X1, ix::Y1, ix::PSI1, b.tractor_front_m, b.tractor_rear_m, b.tractor_width_m),
            unit(ix::X2, ix::Y2, ix::PSI2, b.trailer_front_m, b.trailer_rear_m, b.trailer_width_m),
        ];
        let track = &self.cfg.track;
        let exc = units
            .iter()
            .map(|&(x, yy, s, c, f, r, w)| track.excursion(&BodyOutline::corners_rotated(f, r, w, x, yy, s, c)).0)
            .fold(f64::NEG_INFINITY, f64::max);
        self.stats[9] = self.stats[9].max(exc);
        if exc > -0.3 {
            // a cone can be hit only near a lane edge: test the cones around the vehicle (the
            // cones are sorted by X, so the window is found by bisection)
            let (xlo, xhi) = (y[ix::X2] - b.trailer_rear_m - 2.0, y[ix::X1] + b.tractor_front_m + 2.0);
            let first = self.cones.partition_point(|cone| cone[0] < xlo);
            for (k, cone) in self.cones.iter().enumerate().skip(first) {
                if cone[0] > xhi {
                    break;
                }
                if self.struck[k] {
                    continue;
                }
                for &(x, yy, s, cy, f, r, wdt) in &units {
                    let (dx, dy) = (cone[0] - x, cone[1] - yy);
                    let (bx, by) = (cy * dx + s * dy, -s * dx + cy * dy);
                    if bx <= f && bx >= -r && by.abs() <= 0.5 * wdt {
                        self.struck[k] = true;
                        self.stats[8] += 1.0;
                        break;
                    }
                }
            }
        }
        exc
    }

    /// Write the observation (see [`OBS_SPEC`]).
    pub fn observe(&self, out: &mut [f32]) {
        let o = self.vehicle.outputs();
        let c = &self.cfg;
        let (ey, epsi, k10, k20, k30) = if c.kind == TaskKind::DoubleLaneChange {
            let (yc, slope, _) = c.track.centreline(o.tractor_x_m);
            let k = |d: f64| c.track.centreline(o.tractor_x_m + d).2;
            (o.tractor_y_m - yc, o.tractor_yaw_rad - atan(slope), k(10.0), k(20.0), k(30.0))
        } else {
            (0.0, 0.0, 0.0, 0.0, 0.0)
        };
        let raw = [
            o.tractor_ay_mps2,
            o.trailer_ay_mps2,
            o.tractor_yaw_rate_radps,
            o.trailer_yaw_rate_radps,
            o.hitch_fx_n,
            o.hitch_fy_n,
            o.hitch_fz_n,
            o.articulation_rad,
            o.articulation_rate_radps,
            o.speed_mps,
            self.driver_rad,
            o.ltr_tractor,
            o.ltr_trailer,
            ey,
            epsi,
            k10,
            k20,
            k30,
            self.correction_rad,
        ];
        for ((dst, v), spec) in out.iter_mut().zip(raw).zip(OBS_SPEC) {
            // bounded so that a wild (but finite) state cannot poison a network
            *dst = (v / spec.2).clamp(-100.0, 100.0) as f32;
        }
    }
}

/// An exact copy of everything that changes while a [`TaskEnv`] runs: the vehicle's dynamic
/// state, the driver's, the RNG's, the steering correction, the statistics, the struck cones
/// and the done flag. Restoring it ([`TaskEnv::restore`]) into an env of the same task
/// configuration continues bit for bit as the original would have.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskState {
    /// The vehicle's running state (its loads follow from its drivers).
    pub vehicle: Dynamic,
    /// The running episode's scenario ([`SAMPLE_NAMES`]); it determines the episode's vehicle
    /// parameters and steering source.
    pub sample: [f64; 5],
    pub correction_rad: f64,
    pub driver_rad: f64,
    /// The DLC path follower's last steering-wheel angle (0 in the SSC).
    pub driver_last_rad: f64,
    pub struck: Vec<bool>,
    pub stats: [f64; N_STATS],
    pub sq_path_error: f64,
    pub done: Reason,
    rng: StdRng,
    /// [`TaskEnv::config_fingerprint`] of the env it was taken from.
    config: u64,
}

const ENV_MAGIC: &[u8; 4] = b"TKEV";
const BATCH_MAGIC: &[u8; 4] = b"TKBA";

fn invalid(what: String) -> ParamError {
    ParamError::Invalid { what }
}

impl TaskEnv {
    /// An exact snapshot of the env's running state.
    pub fn snapshot(&self) -> TaskState {
        TaskState {
            vehicle: self.vehicle.snapshot(),
            sample: self.sample,
            correction_rad: self.correction_rad,
            driver_rad: self.driver_rad,
            driver_last_rad: match &self.steering {
                Steering::Path(d) => d.last_rad(),
                Steering::Profile(_) => 0.0,
            },
            struck: self.struck.clone(),
            stats: self.stats,
            sq_path_error: self.sq_path_error,
            done: self.done,
            rng: self.rng.clone(),
            config: self.config_fingerprint(),
        }
    }

    /// Restore a snapshot (of this env or another of the same task configuration). Everything is
    /// checked first (see [`TaskEnv::encode_state`]); on error the env is unchanged.
    pub fn restore(&mut self, s: &TaskState) -> Result<(), ParamError> {
        *self = self.restored(s)?;
        Ok(())
    }

    /// This env with the state `s`, checked: the scenario inside the task's ranges, the vehicle
    /// state one the numerical guard accepts, every number finite, and a finite observation.
    fn restored(&self, s: &TaskState) -> Result<TaskEnv, ParamError> {
        let c = &*self.cfg;
        let mine = self.config_fingerprint();
        if s.config != mine {
            return Err(invalid(format!(
                "state configuration fingerprint = {:#018x} is invalid: this env's configuration is {mine:#018x} \
                 (a state restores only into an env built with the same task options and parameters)",
                s.config
            )));
        }
        if s.struck.len() != self.cones.len() {
            return Err(invalid(format!(
                "state: struck cones has {} entries, this task's track has {} cones",
                s.struck.len(),
                self.cones.len()
            )));
        }
        let deg = std::f64::consts::PI / 180.0;
        let ranges = [
            ("speed_mps", s.sample[0], c.speed_kmh.lo / 3.6, c.speed_kmh.hi / 3.6),
            ("mu", s.sample[1], c.mu.lo, c.mu.hi),
            ("trailer_mass_kg", s.sample[2], c.trailer_mass_kg.lo, c.trailer_mass_kg.hi),
            ("trailer_cg_height_m", s.sample[3], c.trailer_cg_height_m.lo, c.trailer_cg_height_m.hi),
            (
                "|steer_amplitude_rad|",
                s.sample[4].abs(),
                c.steer_amplitude_deg.lo * deg,
                c.steer_amplitude_deg.hi * deg,
            ),
        ];
        for (name, v, lo, hi) in ranges {
            // the draw lo + (hi - lo) u and the unit conversions may round by an ulp or so
            let tol = 1e-9 * (lo.abs() + hi.abs() + 1.0);
            if !(v.is_finite() && v >= lo - tol && v <= hi + tol) {
                return Err(invalid(format!(
                    "state: scenario {name} = {} is invalid: it must be in this task's range [{lo}, {hi}]",
                    crate::error::fmt_value(v)
                )));
            }
        }
        let (mut vehicle, mut steering) = Self::episode(c, &s.sample).map_err(|e| invalid(format!("state: {e}")))?;
        vehicle.try_restore(s.vehicle)?;
        match &mut steering {
            Steering::Path(d) => d.set_last_rad(s.driver_last_rad).map_err(|e| invalid(format!("state: {e}")))?,
            Steering::Profile(_) => {
                if s.driver_last_rad != 0.0 {
                    return Err(invalid(format!(
                        "state: driver.last_rad = {} is invalid: it must be 0 in the step-steer task",
                        s.driver_last_rad
                    )));
                }
            }
        }
        let corr_max = c.max_correction_deg.to_radians();
        let checks = [
            ("correction_rad", s.correction_rad, corr_max * (1.0 + 1e-12)),
            ("driver_rad", s.driver_rad, MAX_STEER_WHEEL_RAD),
        ];
        for (name, v, lim) in checks {
            if !(v.is_finite() && v.abs() <= lim) {
                return Err(invalid(format!(
                    "state: {name} = {} is invalid: it must be finite with |value| <= {lim}",
                    crate::error::fmt_value(v)
                )));
            }
        }
        if !(s.sq_path_error.is_finite() && s.sq_path_error >= 0.0) {
            return Err(invalid(format!(
                "state: sq_path_error = {} is invalid: it must be finite and >= 0",
                s.sq_path_error
            )));
        }
        let mut stats = s.stats;
        // states saved before `max_excursion_m` started finite hold -inf until lane 1: that is
        // the start pose's value now (every DLC episode starts straight and centred)
        if c.kind == TaskKind::DoubleLaneChange && stats[9] == f64::NEG_INFINITY {
            stats[9] = start_excursion_m(c);
        }
        for (k, v) in stats.iter().enumerate() {
            if !v.is_finite() {
                return Err(invalid(format!(
                    "state: stats.{} = {} is invalid: it must be finite",
                    STAT_NAMES[k],
                    crate::error::fmt_value(*v),
                )));
            }
        }
        let env = TaskEnv {
            cfg: Arc::clone(&self.cfg),
            cones: Arc::clone(&self.cones),
            vehicle,
            steering,
            rng: s.rng.clone(),
            sample: s.sample,
            correction_rad: s.correction_rad,
            driver_rad: s.driver_rad,
            struck: s.struck.clone(),
            stats,
            sq_path_error: s.sq_path_error,
            done: s.done,
        };
        let mut obs = [0.0f32; OBS_DIM];
        env.observe(&mut obs);
        if let Some(k) = obs.iter().position(|v| !v.is_finite()) {
            return Err(invalid(format!(
                "state: it gives a non-finite observation {} = {}: it is not a state the core runs",
                OBS_SPEC[k].0, obs[k]
            )));
        }
        Ok(env)
    }

    /// Fingerprint of the task configuration (FNV-1a of its full description): a state can be
    /// restored only into an env whose configuration has the same fingerprint.
    pub fn config_fingerprint(&self) -> u64 {
        crate::snapshot::fnv1a(format!("{:?}", *self.cfg).as_bytes())
    }

    /// The env's state as bytes. Encoding, version 1 (all little-endian; f64 as IEEE bits):
    ///
    /// | offset | size | field |
    /// |---|---|---|
    /// | 0 | 4 | magic `TKEV` |
    /// | 4 | 2 | version (u16) = [`crate::snapshot::STATE_VERSION`] |
    /// | 6 | 1 | task kind: 0 DLC, 1 SSC |
    /// | 7 | 1 | done: the [`Reason`] code |
    /// | 8 | 8 | configuration fingerprint (u64, [`TaskEnv::config_fingerprint`]) |
    /// | 16 | 8 x 77 | the vehicle's dynamic state: `y` (18 values, [`crate::dynamics::ix`] order), time, speed-controller integral, load drivers (8), mean stage (40), held input (8), drive torque ([`crate::snapshot::flatten`]) |
    /// | 632 | 4 + 1 + 1 | sub-step count (u32), status code and bound index (u8, u8) |
    /// | 638 | 32 + 8 + 16 | RNG (ChaCha12): seed, stream (u64), word position (u128) |
    /// | 694 | 8 x 25 | scenario sample (5), steering correction, driver angle, path follower's last angle, squared path error sum, statistics (16) |
    /// | 894 | 4 + n | struck cones: count (u32), one byte 0/1 each |
    pub fn encode_state(&self) -> Vec<u8> {
        let s = self.snapshot();
        let mut w = crate::snapshot::Writer::default();
        w.bytes(ENV_MAGIC);
        w.u16(crate::snapshot::STATE_VERSION);
        w.u8(u8::from(self.cfg.kind == TaskKind::StepSteer));
        w.u8(s.done as i8 as u8);
        w.u64(self.config_fingerprint());
        w.f64s(&crate::snapshot::flatten(&s.vehicle));
        w.u32(s.vehicle.substeps);
        let (code, bound) = crate::snapshot::status_code(s.vehicle.status);
        w.u8(code);
        w.u8(bound);
        w.bytes(&s.rng.get_seed());
        w.u64(s.rng.get_stream());
        w.u128(s.rng.get_word_pos());
        w.f64s(&s.sample);
        w.f64s(&[s.correction_rad, s.driver_rad, s.driver_last_rad, s.sq_path_error]);
        w.f64s(&s.stats);
        w.u32(s.struck.len() as u32);
        w.bytes(&s.struck.iter().map(|b| u8::from(*b)).collect::<Vec<_>>());
        w.buf
    }

    /// Decode bytes of [`TaskEnv::encode_state`] written by an env of this configuration. The
    /// framing is checked here (magic, version, task, fingerprint, lengths, codes); the values
    /// when the state is restored.
    pub fn decode_state(&self, bytes: &[u8]) -> Result<TaskState, ParamError> {
        let mut r = crate::snapshot::Reader::new(bytes, "state");
        let magic = r.take(4, "magic")?;
        if magic != ENV_MAGIC {
            return Err(invalid(format!(
                "state starts with {magic:?}, not {ENV_MAGIC:?}: it is not a TaskBatch env state (get_state)"
            )));
        }
        let version = r.u16("version")?;
        if version != crate::snapshot::STATE_VERSION {
            return Err(invalid(format!(
                "state version = {version} is invalid: this build reads version {}",
                crate::snapshot::STATE_VERSION
            )));
        }
        let kind = r.u8("task kind")?;
        let want = u8::from(self.cfg.kind == TaskKind::StepSteer);
        if kind != want {
            return Err(invalid(format!(
                "state task kind = {kind} is invalid: this env's task is {want} (0 = dlc, 1 = ssc)"
            )));
        }
        let code = r.u8("done")? as i8;
        let done = Reason::from_code(code)
            .ok_or_else(|| invalid(format!("state done = {code} is invalid: it must be a reason code in [0, 5]")))?;
        let fp = r.u64("fingerprint")?;
        let mine = self.config_fingerprint();
        if fp != mine {
            return Err(invalid(format!(
                "state configuration fingerprint = {fp:#018x} is invalid: this env's configuration is {mine:#018x} \
                 (a state restores only into an env built with the same task options and parameters)"
            )));
        }
        let flat = r.f64s::<{ crate::snapshot::DYNAMIC_F64 }>("vehicle state")?;
        let substeps = r.u32("substeps")?;
        let (code, bound) = (r.u8("status")?, r.u8("status bound")?);
        let status = crate::snapshot::status_from_code(code, bound)?;
        let vehicle = crate::snapshot::unflatten(&flat, substeps, status);
        let mut seed = [0u8; 32];
        seed.copy_from_slice(r.take(32, "rng seed")?);
        let mut rng = StdRng::from_seed(seed);
        rng.set_stream(r.u64("rng stream")?);
        rng.set_word_pos(r.u128("rng word position")?);
        let sample = r.f64s::<5>("sample")?;
        let [correction_rad, driver_rad, driver_last_rad, sq_path_error] = r.f64s::<4>("episode state")?;
        let stats = r.f64s::<N_STATS>("stats")?;
        let n = r.u32("struck count")? as usize;
        if n != self.cones.len() {
            return Err(invalid(format!(
                "state struck count = {n} is invalid: this task's track has {} cones",
                self.cones.len()
            )));
        }
        let struck = r
            .take(n, "struck cones")?
            .iter()
            .enumerate()
            .map(|(k, b)| match b {
                0 => Ok(false),
                1 => Ok(true),
                _ => Err(invalid(format!("state struck[{k}] = {b} is invalid: it must be 0 or 1"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        r.finish()?;
        Ok(TaskState {
            vehicle,
            sample,
            correction_rad,
            driver_rad,
            driver_last_rad,
            struck,
            stats,
            sq_path_error,
            done,
            rng,
            config: fp,
        })
    }
}

/// How a batch handles episodes that end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Autoreset {
    /// Gymnasium's NEXT_STEP: the step after the end resets (its action is ignored, reward 0).
    NextStep,
    /// SB3's convention: reset in the same step; the final observation is kept separately.
    SameStep,
}

/// Output buffers of [`TaskBatch::step`], all caller-owned (N rows each).
pub struct StepBuffers<'a> {
    pub obs: &'a mut [f32],
    pub reward: &'a mut [f64],
    pub terminated: &'a mut [u8],
    pub truncated: &'a mut [u8],
    pub reason: &'a mut [i8],
    /// Final observation of envs that ended this step (SameStep mode); others untouched.
    pub final_obs: &'a mut [f32],
    /// Episode statistics of every env (final values for those that ended).
    pub stats: &'a mut [f64],
}

/// Owned output buffers for a batch of `n` envs (what [`StepBuffers`] borrows), for Rust callers
/// (tests, examples, the fuzz harness); the Python binding lends numpy arrays instead.
#[derive(Clone, Debug, PartialEq)]
pub struct StepStore {
    pub obs: Vec<f32>,
    pub reward: Vec<f64>,
    pub terminated: Vec<u8>,
    pub truncated: Vec<u8>,
    pub reason: Vec<i8>,
    pub final_obs: Vec<f32>,
    pub stats: Vec<f64>,
}

impl StepStore {
    pub fn new(n: usize) -> Self {
        StepStore {
            obs: vec![0.0; n * OBS_DIM],
            reward: vec![0.0; n],
            terminated: vec![0; n],
            truncated: vec![0; n],
            reason: vec![0; n],
            final_obs: vec![0.0; n * OBS_DIM],
            stats: vec![0.0; n * N_STATS],
        }
    }

    pub fn view(&mut self) -> StepBuffers<'_> {
        StepBuffers {
            obs: &mut self.obs,
            reward: &mut self.reward,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            reason: &mut self.reason,
            final_obs: &mut self.final_obs,
            stats: &mut self.stats,
        }
    }

    /// Everything env `i` reported in the last step, as bit patterns (to compare runs exactly).
    pub fn env_bits(&self, i: usize) -> Vec<u64> {
        let rows =
            |v: &[f32]| v[i * OBS_DIM..(i + 1) * OBS_DIM].iter().map(|x| u64::from(x.to_bits())).collect::<Vec<_>>();
        let mut v = rows(&self.obs);
        v.extend(rows(&self.final_obs));
        v.extend(self.stats[i * N_STATS..(i + 1) * N_STATS].iter().map(|x| x.to_bits()));
        v.extend([
            self.reward[i].to_bits(),
            u64::from(self.terminated[i]),
            u64::from(self.truncated[i]),
            self.reason[i] as u64,
        ]);
        v
    }
}

/// N task environments stepped together, in parallel. Each env owns its RNG (env i seeded with
/// `seed + i`), so results are bit for bit those of N single envs, whatever the threads.
pub struct TaskBatch {
    envs: Vec<TaskEnv>,
    pool: crate::batch::Pool,
}

/// One env's rows of the output buffers.
type Rows<'a> = (
    ((((((&'a mut TaskEnv, &'a [f64]), &'a mut [f32]), &'a mut f64), &'a mut u8), &'a mut u8), &'a mut i8),
    (&'a mut [f32], &'a mut [f64]),
);

impl TaskBatch {
    /// `n` envs of `cfg` (1 to [`crate::batch::MAX_ENVS`]), env i seeded with `seed + i`;
    /// `threads`: 0 = the shared pool (all cores), 1 = serial, n in [2, 256] = a private pool.
    pub fn new(cfg: TaskConfig, n: usize, seed: u64, threads: usize) -> Result<Self, ParamError> {
        cfg.validate()?;
        crate::batch::check_num_envs(n)?;
        let pool = crate::batch::Pool::new(threads)?;
        let cones = Arc::new(cfg.track.cones(3.0));
        let cfg = Arc::new(cfg);
        let envs = (0..n)
            .map(|i| TaskEnv::new(Arc::clone(&cfg), Arc::clone(&cones), seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TaskBatch { envs, pool })
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }
    pub fn envs(&self) -> &[TaskEnv] {
        &self.envs
    }
    pub fn config(&self) -> &TaskConfig {
        &self.envs[0].cfg
    }

    /// Reset env `i` (reseeding it with `seed` if given).
    pub fn reset(&mut self, i: usize, seed: Option<u64>) -> Result<(), ParamError> {
        let n = self.envs.len();
        self.envs
            .get_mut(i)
            .ok_or_else(|| ParamError::OutOfRange { key: "index", value: i as f64, allowed: format!("in [0, {n})") })?
            .reset(seed)
    }

    fn index(&self, i: usize) -> Result<usize, ParamError> {
        let n = self.envs.len();
        if i < n {
            Ok(i)
        } else {
            Err(ParamError::OutOfRange { key: "index", value: i as f64, allowed: format!("in [0, {n})") })
        }
    }

    /// An exact snapshot of env `i`.
    pub fn snapshot(&self, i: usize) -> Result<TaskState, ParamError> {
        Ok(self.envs[self.index(i)?].snapshot())
    }

    /// Restore env `i` from a snapshot (checked; on error nothing changes).
    pub fn restore(&mut self, i: usize, s: &TaskState) -> Result<(), ParamError> {
        let i = self.index(i)?;
        self.envs[i].restore(s)
    }

    /// The state as bytes: of env `i` ([`TaskEnv::encode_state`]), or with `None` of the whole
    /// batch (magic `TKBA`, version u16, 2 zero bytes, env count u32, then each env's state
    /// preceded by its length u32).
    pub fn save_state(&self, i: Option<usize>) -> Result<Vec<u8>, ParamError> {
        if let Some(i) = i {
            return Ok(self.envs[self.index(i)?].encode_state());
        }
        let mut w = crate::snapshot::Writer::default();
        w.bytes(BATCH_MAGIC);
        w.u16(crate::snapshot::STATE_VERSION);
        w.u16(0);
        w.u32(self.envs.len() as u32);
        for e in &self.envs {
            let b = e.encode_state();
            w.u32(b.len() as u32);
            w.bytes(&b);
        }
        Ok(w.buf)
    }

    /// Restore bytes of [`TaskBatch::save_state`]: env `i`'s, or with `None` the whole batch's.
    /// Every env's state is decoded and checked before any env changes: on error nothing has.
    pub fn load_state(&mut self, i: Option<usize>, bytes: &[u8]) -> Result<(), ParamError> {
        if let Some(i) = i {
            let i = self.index(i)?;
            let s = self.envs[i].decode_state(bytes)?;
            return self.envs[i].restore(&s);
        }
        let mut r = crate::snapshot::Reader::new(bytes, "batch state");
        let magic = r.take(4, "magic")?;
        if magic != BATCH_MAGIC {
            return Err(invalid(format!(
                "batch state starts with {magic:?}, not {BATCH_MAGIC:?}: it is not a TaskBatch state (get_state())"
            )));
        }
        let version = r.u16("version")?;
        if version != crate::snapshot::STATE_VERSION {
            return Err(invalid(format!(
                "batch state version = {version} is invalid: this build reads version {}",
                crate::snapshot::STATE_VERSION
            )));
        }
        r.u16("reserved")?;
        let n = r.u32("env count")? as usize;
        if n != self.envs.len() {
            return Err(invalid(format!(
                "batch state env count = {n} is invalid: this batch has {} envs",
                self.envs.len()
            )));
        }
        let mut next = Vec::with_capacity(n);
        for (k, e) in self.envs.iter().enumerate() {
            let len = r.u32("env state length")? as usize;
            let s = e
                .decode_state(r.take(len, "env state")?)
                .and_then(|s| e.restored(&s))
                .map_err(|err| invalid(format!("env {k}: {err}")))?;
            next.push(s);
        }
        r.finish()?;
        self.envs = next;
        Ok(())
    }

    /// Observation of every env into `obs` (N x OBS_DIM).
    pub fn observe(&self, obs: &mut [f32]) {
        for (e, row) in self.envs.iter().zip(obs.chunks_exact_mut(OBS_DIM)) {
            e.observe(row);
        }
    }

    /// One agent step of every env. Actions (N x ACTION_DIM) are all checked first: on error
    /// nothing has moved.
    pub fn step(&mut self, actions: &[f64], mode: Autoreset, b: StepBuffers<'_>) -> Result<(), ParamError> {
        let n = self.envs.len();
        let sizes = [
            (actions.len(), n * ACTION_DIM, "actions"),
            (b.obs.len(), n * OBS_DIM, "obs"),
            (b.reward.len(), n, "reward"),
            (b.terminated.len(), n, "terminated"),
            (b.truncated.len(), n, "truncated"),
            (b.reason.len(), n, "reason"),
            (b.final_obs.len(), n * OBS_DIM, "final_obs"),
            (b.stats.len(), n * N_STATS, "stats"),
        ];
        for (got, want, what) in sizes {
            if got != want {
                return Err(ParamError::Invalid { what: format!("{what} buffer has {got} values, needs {want}") });
            }
        }
        for (i, a) in actions.chunks_exact(ACTION_DIM).enumerate() {
            TaskEnv::check_action(a).map_err(|e| ParamError::Invalid { what: format!("env {i}: {e}") })?;
        }
        let work = |((((((((env, act), obs), reward), term), trunc), reason), (fin, stats)),): (Rows<'_>,)| {
            if mode == Autoreset::NextStep && env.done != Reason::None {
                let failed = env.reset(None).is_err();
                *reward = 0.0;
                *term = u8::from(failed);
                *trunc = 0;
                *reason = if failed { Reason::NumericalFailure as i8 } else { 0 };
            } else {
                let r = env.step(act);
                *reward = r.reward;
                *term = u8::from(r.terminated);
                *trunc = u8::from(r.truncated && !r.terminated);
                *reason = r.reason as i8;
                if mode == Autoreset::SameStep && (r.terminated || r.truncated) {
                    env.observe(fin);
                    stats.copy_from_slice(env.stats());
                    if env.reset(None).is_err() {
                        *reason = Reason::NumericalFailure as i8;
                    }
                    env.observe(obs);
                    return;
                }
            }
            env.observe(obs);
            stats.copy_from_slice(env.stats());
        };
        // (the results are the same either way)
        let pool = self.pool.get().filter(|_| n >= PARALLEL_FROM_ENVS);
        let serial = pool.is_none();
        let envs = &mut self.envs;
        let mut run = move || {
            if serial {
                envs.iter_mut()
                    .zip(actions.chunks_exact(ACTION_DIM))
                    .zip(b.obs.chunks_exact_mut(OBS_DIM))
                    .zip(b.reward.iter_mut())
                    .zip(b.terminated.iter_mut())
                    .zip(b.truncated.iter_mut())
                    .zip(b.reason.iter_mut())
                    .zip(b.final_obs.chunks_exact_mut(OBS_DIM).zip(b.stats.chunks_exact_mut(N_STATS)))
                    .for_each(|r| work((r,)));
            } else {
                envs.par_iter_mut()
                    .zip(actions.par_chunks_exact(ACTION_DIM))
                    .zip(b.obs.par_chunks_exact_mut(OBS_DIM))
                    .zip(b.reward.par_iter_mut())
                    .zip(b.terminated.par_iter_mut())
                    .zip(b.truncated.par_iter_mut())
                    .zip(b.reason.par_iter_mut())
                    .zip(b.final_obs.par_chunks_exact_mut(OBS_DIM).zip(b.stats.par_chunks_exact_mut(N_STATS)))
                    .with_min_len(ENVS_PER_TASK)
                    .for_each(|r| work((r,)));
            }
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
        Ok(())
    }
}
