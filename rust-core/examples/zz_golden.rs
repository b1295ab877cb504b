use truck_core::task::{Autoreset, StepBuffers, TaskBatch, TaskConfig, ACTION_DIM, N_STATS, OBS_DIM};
use truck_core::{simulate, RunSpec, SteerProfile, VehicleParams};
fn mix(h: &mut u64, x: u64) {
    *h ^= x;
    *h = h.wrapping_mul(0x100000001b3);
}
fn main() {
    let mut h = 0xcbf29ce484222325u64;
    for (k, cfg) in [TaskConfig::double_lane_change(), TaskConfig::step_steer()].into_iter().enumerate() {
        for mode in [Autoreset::NextStep, Autoreset::SameStep] {
            let n = 16;
            let mut cfg = cfg.clone();
            cfg.base = if k == 0 { VehicleParams::realistic() } else { VehicleParams::paper() };
            let mut b = TaskBatch::new(cfg, n, 42, 0).unwrap();
            let (mut obs, mut rew, mut te, mut tr, mut re, mut fo, mut st) = (
                vec![0f32; n * OBS_DIM],
                vec![0.0; n],
                vec![0u8; n],
                vec![0u8; n],
                vec![0i8; n],
                vec![0f32; n * OBS_DIM],
                vec![0.0; n * N_STATS],
            );
            let mut s = 12345u64;
            for _ in 0..600 {
                let act: Vec<f64> = (0..n * ACTION_DIM)
                    .map(|_| {
                        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.6 - 1.3
                    })
                    .collect();
                b.step(
                    &act,
                    mode,
                    StepBuffers {
                        obs: &mut obs,
                        reward: &mut rew,
                        terminated: &mut te,
                        truncated: &mut tr,
                        reason: &mut re,
                        final_obs: &mut fo,
                        stats: &mut st,
                    },
                )
                .unwrap();
                for v in &obs {
                    mix(&mut h, v.to_bits() as u64);
                }
                for v in &rew {
                    mix(&mut h, v.to_bits());
                }
                for v in &st {
                    mix(&mut h, v.to_bits());
                }
                for v in &re {
                    mix(&mut h, *v as u64);
                }
                for v in &fo {
                    mix(&mut h, v.to_bits() as u64);
                }
            }
        }
    }
    let mut d = SteerProfile::step(0.5, 1.0, 0.2).unwrap();
    let t = simulate(VehicleParams::realistic(), &mut d, &RunSpec::new(20.0, 10.0)).unwrap();
    for v in &t.data {
        mix(&mut h, v.to_bits());
    }
    println!("{h:016x}");
}
