//! The fuzz harness of truck_core's batch step, shared by the libFuzzer target
//! (`fuzz_targets/batch_step.rs`) and the stable-Rust loop (`tests/stable.rs`).
//!
//! [`run`] decodes arbitrary bytes into vehicle parameters (a preset and overrides of any key,
//! either raw f64 bit patterns or the preset's value scaled by 2^-8 .. 2^8), and then either
//! - a [`Batch`] of 1-4 vehicles stepped with decoded inputs (steering, six brake torques,
//!   target speed; raw bits or values spread over and beyond their valid ranges), or
//! - a [`TaskBatch`] (DLC or SSC, with task options decoded the same way) stepped with decoded
//!   actions in both autoreset modes,
//!
//! and asserts what the core promises: no panic; a refused call (an error) changes nothing;
//! after an accepted step every output row and observation is finite (a failed vehicle reports
//! its last good state), rewards and statistics are finite.

use truck_core::params::PRESETS;
use truck_core::task::{keys, Autoreset, StepStore, TaskBatch, TaskConfig, ACTION_DIM, N_STATS};
use truck_core::vehicle::MAX_STEER_WHEEL_RAD;
use truck_core::{Batch, Input, Status, Vehicle, VehicleParams, N_OUTPUTS};

/// Reads the fuzzer's bytes; past the end it yields zeros (so every input decodes fully).
struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    fn exhausted(&self) -> bool {
        self.pos >= self.data.len()
    }
    fn raw_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    /// A value around `base`: 1 in 8 raw bits, else base x 2^((b - 128) / 16), sometimes negated.
    fn around(&mut self, base: f64) -> f64 {
        match self.u8() {
            0..=31 => self.raw_f64(),
            32..=47 => -base * scale(self.u8()),
            48..=55 => 0.0,
            _ => base * scale(self.u8()),
        }
    }
    /// A value spread over [-over * hi, over * hi] (1 in 16 raw bits).
    fn spread(&mut self, hi: f64, over: f64) -> f64 {
        if self.u8() < 16 {
            self.raw_f64()
        } else {
            let b = u16::from(self.u8()) << 8 | u16::from(self.u8());
            (f64::from(b) / 32767.5 - 1.0) * hi * over
        }
    }
}

fn scale(b: u8) -> f64 {
    2f64.powf((f64::from(b) - 128.0) / 16.0)
}

fn params(r: &mut Bytes) -> VehicleParams {
    let mut p = VehicleParams::preset(PRESETS[usize::from(r.u8()) % PRESETS.len()]).unwrap();
    let keys: Vec<&str> = VehicleParams::keys().collect();
    for _ in 0..r.u8() % 6 {
        let key = keys[usize::from(r.u8()) % keys.len()];
        let base = p.get(key).unwrap();
        let v = if key == "integrator.max_substeps" || key == "tire_load" {
            f64::from(r.u8() % 70)
        } else {
            r.around(if base == 0.0 { 0.1 } else { base })
        };
        let before = p;
        if p.set(key, v).is_err() {
            assert_eq!(p, before, "a refused set changed the parameters ({key} = {v})");
        }
    }
    p
}

/// Fuzz one input (panics on a broken promise; libFuzzer reports the panic as a crash).
pub fn run(data: &[u8]) {
    let mut r = Bytes { data, pos: 0 };
    let mode = r.u8();
    let p = params(&mut r);
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        // reproduce a finding with its decoded parameters: FUZZ_DEBUG=1 cargo fuzz run batch_step ARTIFACT
        eprintln!("mode {mode}: {p:#?}");
    }
    let steps = 10 + usize::from(r.u8());
    if mode & 1 == 0 {
        vehicles(&mut r, p, steps);
    } else {
        tasks(&mut r, p, steps, mode & 2 == 0);
    }
}

fn vehicles(r: &mut Bytes, p: VehicleParams, steps: usize) {
    let n = 1 + usize::from(r.u8() % 4);
    let mut vs = Vec::new();
    for _ in 0..n {
        let speed = r.spread(60.0, 1.1);
        match Vehicle::new(p, speed) {
            Ok(v) => vs.push(v),
            Err(_) => return,
        }
    }
    let threads = usize::from(r.u8() % 3);
    let Ok(mut b) = Batch::new(vs, threads) else { return };
    let mut out = vec![0.0; n * N_OUTPUTS];
    let mut status = vec![Status::Running; n];
    // the inputs of each step, decoded once: long runs replay them cyclically
    let mut table: Vec<Vec<Input>> = Vec::new();
    while table.len() < 8 && (table.is_empty() || !r.exhausted()) {
        let row = (0..n)
            .map(|_| {
                let mut inp = Input {
                    steer_wheel_rad: r.spread(MAX_STEER_WHEEL_RAD, 1.2),
                    target_speed_mps: r.spread(60.0, 1.1).abs(),
                    ..Default::default()
                };
                for t in &mut inp.brake_torque_nm {
                    *t = if r.u8() < 160 { 0.0 } else { r.spread(1e5, 1.1).abs() };
                }
                inp
            })
            .collect();
        table.push(row);
    }
    for s in 0..steps {
        let inputs = &table[s % table.len()];
        let refusable = inputs.iter().any(|i| i.validate().is_err());
        let before: Vec<_> = if refusable { b.vehicles().iter().map(|v| v.snapshot()).collect() } else { Vec::new() };
        match b.step(inputs, &mut out, &mut status) {
            Ok(()) => {
                for (i, row) in out.chunks_exact(N_OUTPUTS).enumerate() {
                    assert!(
                        row.iter().all(|x| x.is_finite()),
                        "vehicle {i} ({:?}): non-finite outputs {row:?}",
                        status[i]
                    );
                }
            }
            Err(_) => {
                assert!(refusable, "a valid input was refused");
                let after: Vec<_> = b.vehicles().iter().map(|v| v.snapshot()).collect();
                assert!(before == after, "a refused step moved a vehicle");
            }
        }
    }
}

fn tasks(r: &mut Bytes, p: VehicleParams, steps: usize, dlc: bool) {
    let mut cfg = if dlc { TaskConfig::double_lane_change() } else { TaskConfig::step_steer() };
    cfg.base = p;
    let all = keys();
    for _ in 0..r.u8() % 6 {
        let key = all[usize::from(r.u8()) % all.len()].as_str();
        let v = match key {
            "full_steering" => f64::from(r.u8() % 3),
            "frame_skip" | "max_episode_steps" => f64::from(r.u8()),
            _ => r.spread(200.0, 1.0),
        };
        let _ = cfg.set(key, v);
    }
    let n = 1 + usize::from(r.u8() % 4);
    let seed = u64::from(r.u8());
    let threads = usize::from(r.u8() % 3);
    let mode = if r.u8() & 1 == 0 { Autoreset::NextStep } else { Autoreset::SameStep };
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        eprintln!("task config: {cfg:#?}");
    }
    let Ok(mut b) = TaskBatch::new(cfg, n, seed, threads) else { return };
    let mut out = StepStore::new(n);
    let mut table: Vec<Vec<f64>> = Vec::new();
    while table.len() < 8 && (table.is_empty() || !r.exhausted()) {
        table.push((0..n * ACTION_DIM).map(|_| r.spread(1.0, 1.5)).collect());
    }
    for s in 0..steps {
        let actions = &table[s % table.len()];
        let refusable = actions.iter().any(|a| !a.is_finite());
        let before = if refusable { b.save_state(None).unwrap() } else { Vec::new() };
        match b.step(actions, mode, out.view()) {
            Ok(()) => {
                assert!(out.obs.iter().all(|x| x.is_finite()), "non-finite observation {:?}", out.obs);
                assert!(out.reward.iter().all(|x| x.is_finite()), "non-finite reward {:?}", out.reward);
                for (k, x) in out.stats.iter().enumerate() {
                    assert!(x.is_finite(), "non-finite statistic {} = {x}", k % N_STATS);
                }
                if mode == Autoreset::SameStep {
                    assert!(out.final_obs.iter().all(|x| x.is_finite()), "non-finite final observation");
                }
                // a snapshot restores into the same batch and is then the same state
                if s % 64 == 0 {
                    let st = b.save_state(None).unwrap();
                    b.load_state(None, &st).expect("a genuine state was refused");
                    assert_eq!(b.save_state(None).unwrap(), st);
                }
            }
            Err(_) => {
                assert!(refusable, "finite actions were refused");
                assert_eq!(b.save_state(None).unwrap(), before, "a refused step moved an env");
            }
        }
    }
}
