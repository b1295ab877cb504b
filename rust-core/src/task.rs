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
//! + w_brake b)` where LTR is the larger |LTR| of the two units over the step's physics steps,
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

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::driver::{PathFollower, PathFollowerParams};
use crate::dynamics::ix;
use crate::error::ParamError;
use crate::inputs::{Driver, SteerProfile};
use crate::params::VehicleParams;
use crate::track::{BodyOutline, DlcTrack};
use crate::trig::sin_cos;
use crate::vehicle::{Input, Status, Vehicle, MAX_STEER_WHEEL_RAD};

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
        self.driver.validate()?;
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
        scalar("ssc_onset_s", self.ssc_onset_s, -1.0, 100.0)?;
        scalar("ssc_ramp_s", self.ssc_ramp_s, -1.0, 100.0)?;
        scalar("ssc_duration_s", self.ssc_duration_s, 0.0, 3600.0)?;
        let w = &self.weights;
        for (k, v) in [
            ("reward.ltr", w.ltr),
            ("reward.cone", w.cone),
            ("reward.speed", w.speed),
            ("reward.tracking", w.tracking),
            ("reward.steer", w.steer),
            ("reward.brake", w.brake),
            ("reward.terminal_penalty", w.terminal_penalty),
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
        let mut p = c.base;
        for t in [&mut p.front_tire, &mut p.rear_tire, &mut p.trailer_tire] {
            t.mu = mu;
        }
        let k2 = p.trailer.yaw_inertia_kgm2 / p.trailer.mass_kg;
        p.trailer.mass_kg = mass;
        p.trailer.yaw_inertia_kgm2 = k2 * mass;
        p.trailer.cg_height_m = cg_h;
        let mut v = Vehicle::new(p, speed)?;
        let mut steering = match c.kind {
            TaskKind::DoubleLaneChange => {
                let mut y = *v.state();
                y[ix::X1] -= c.start_before_m;
                y[ix::X2] -= c.start_before_m;
                v.set_state(y);
                Steering::Path(PathFollower::new(c.driver, c.track)?)
            }
            TaskKind::StepSteer => Steering::Profile(SteerProfile::step(sign * amp, c.ssc_onset_s, c.ssc_ramp_s)?),
        };
        match &mut steering {
            Steering::Path(d) => d.reset(),
            Steering::Profile(d) => d.reset(),
        }
        self.vehicle = v;
        self.steering = steering;
        self.sample = [speed, mu, mass, cg_h, sign * amp];
        self.correction_rad = 0.0;
        self.driver_rad = 0.0;
        self.struck.iter_mut().for_each(|s| *s = false);
        self.stats = [0.0; N_STATS];
        self.stats[13] = speed;
        // the DLC's excursion starts below any real value; the SSC has no lanes: 0
        self.stats[9] = if self.cfg.kind == TaskKind::DoubleLaneChange { f64::NEG_INFINITY } else { 0.0 };
        self.sq_path_error = 0.0;
        self.done = Reason::None;
        Ok(())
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
            let o = self.vehicle.outputs();
            let s = &mut self.stats;
            let lt = o.ltr_tractor.abs().max(o.ltr_trailer.abs());
            ltr_max = ltr_max.max(lt);
            s[2] = s[2].max(o.ltr_tractor.abs());
            s[3] = s[3].max(o.ltr_trailer.abs());
            s[4] = s[4].max(o.tractor_ay_mps2.abs());
            s[5] = s[5].max(o.trailer_ay_mps2.abs());
            s[6] = s[6].max(o.tractor_yaw_rate_radps.abs());
            s[7] = s[7].max(o.trailer_yaw_rate_radps.abs());
            s[10] = s[13] - o.speed_mps;
            let w = self.vehicle.state();
            s[11] += dt * (0..6).map(|k| brake[k] * w[ix::W0 + k]).sum::<f64>();
            s[14] = s[14].max(o.articulation_rad.abs());
            s[15] = o.time_s;
            if lt >= c.rollover_ltr {
                reason = Reason::Rollover;
                break;
            }
            if o.articulation_rad.abs() > c.jackknife_deg.to_radians() {
                reason = Reason::Jackknife;
                break;
            }
            if c.kind == TaskKind::DoubleLaneChange {
                let exc = self.corridor(&o);
                if exc > c.corridor_margin_m {
                    reason = Reason::LeftCorridor;
                    break;
                }
                let (yc, _, _) = c.track.centreline(o.tractor_x_m);
                self.sq_path_error += (o.tractor_y_m - yc).powi(2);
                if o.tractor_x_m > c.track.length_m() + c.end_margin_m || o.time_s >= time_limit_s {
                    truncated = true;
                    break;
                }
            } else if o.time_s >= c.ssc_duration_s - 0.5 * dt {
                truncated = true;
                break;
            }
        }
        let terminated = reason != Reason::None;
        let o = self.vehicle.outputs();
        let e_y = if c.kind == TaskKind::DoubleLaneChange {
            o.tractor_y_m - c.track.centreline(o.tractor_x_m).0
        } else {
            0.0
        };
        let w = &c.weights;
        let mut reward = -(w.ltr * ltr_max * ltr_max
            + w.cone * (self.stats[8] - cones_before)
            + w.speed * ((self.sample[0] - o.speed_mps) / self.sample[0]).max(0.0).powi(2)
            + w.tracking * e_y * e_y
            + w.steer * (self.correction_rad / corr_max).powi(2)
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
    fn corridor(&mut self, o: &crate::outputs::Outputs) -> f64 {
        let b = BodyOutline::default();
        let c1 = BodyOutline::corners(
            b.tractor_front_m,
            b.tractor_rear_m,
            b.tractor_width_m,
            o.tractor_x_m,
            o.tractor_y_m,
            o.tractor_yaw_rad,
        );
        let c2 = BodyOutline::corners(
            b.trailer_front_m,
            b.trailer_rear_m,
            b.trailer_width_m,
            o.trailer_x_m,
            o.trailer_y_m,
            o.trailer_yaw_rad,
        );
        let track = &self.cfg.track;
        let exc = track.excursion(&c1).0.max(track.excursion(&c2).0);
        self.stats[9] = self.stats[9].max(exc);
        if exc > -0.3 {
            // a cone can be hit only near a lane edge: test the cones around the vehicle
            let units = [
                (
                    o.tractor_x_m,
                    o.tractor_y_m,
                    o.tractor_yaw_rad,
                    b.tractor_front_m,
                    b.tractor_rear_m,
                    b.tractor_width_m,
                ),
                (
                    o.trailer_x_m,
                    o.trailer_y_m,
                    o.trailer_yaw_rad,
                    b.trailer_front_m,
                    b.trailer_rear_m,
                    b.trailer_width_m,
                ),
            ];
            let (xlo, xhi) = (o.trailer_x_m - b.trailer_rear_m - 2.0, o.tractor_x_m + b.tractor_front_m + 2.0);
            for (k, cone) in self.cones.iter().enumerate() {
                if self.struck[k] || cone[0] < xlo || cone[0] > xhi {
                    continue;
                }
                for &(x, y, yaw, f, r, wdt) in &units {
                    let (s, cy) = sin_cos(yaw);
                    let (dx, dy) = (cone[0] - x, cone[1] - y);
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
            (o.tractor_y_m - yc, o.tractor_yaw_rad - slope.atan(), k(10.0), k(20.0), k(30.0))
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

/// N task environments stepped together, in parallel. Each env owns its RNG (env i seeded with
/// `seed + i`), so results are bit for bit those of N single envs, whatever the threads.
pub struct TaskBatch {
    envs: Vec<TaskEnv>,
    pool: Option<rayon::ThreadPool>,
    serial: bool,
}

/// One env's rows of the output buffers.
type Rows<'a> = (
    ((((((&'a mut TaskEnv, &'a [f64]), &'a mut [f32]), &'a mut f64), &'a mut u8), &'a mut u8), &'a mut i8),
    (&'a mut [f32], &'a mut [f64]),
);

impl TaskBatch {
    /// `n` envs of `cfg`, env i seeded with `seed + i`; `threads`: 0 = rayon's pool, 1 = serial,
    /// n >= 2 = a private pool.
    pub fn new(cfg: TaskConfig, n: usize, seed: u64, threads: usize) -> Result<Self, ParamError> {
        cfg.validate()?;
        if n == 0 || n > 1 << 20 {
            return Err(ParamError::OutOfRange { key: "num_envs", value: n as f64, allowed: "in [1, 1048576]".into() });
        }
        let cones = Arc::new(cfg.track.cones(3.0));
        let cfg = Arc::new(cfg);
        let envs = (0..n)
            .map(|i| TaskEnv::new(Arc::clone(&cfg), Arc::clone(&cones), seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TaskBatch { envs, pool: crate::batch::thread_pool(threads)?, serial: threads == 1 })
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
        let serial = self.serial;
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
                    .with_min_len(16)
                    .for_each(|r| work((r,)));
            }
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
        Ok(())
    }
}
