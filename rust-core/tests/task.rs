//! The RL tasks: the uncontrolled truck completes the default DLC across the speed range, with
//! trailer LTR near 1 at 90 km/h; batches equal single envs bit for bit; seeding; bad actions.

use truck_core::task::{Autoreset, Reason, Span, TaskBatch, TaskConfig, ACTION_DIM, OBS_DIM, STAT_NAMES};

mod common;
use common::Bufs;

fn stat(b: &Bufs, name: &str) -> f64 {
    b.stats[STAT_NAMES.iter().position(|n| *n == name).unwrap()]
}

/// Run one episode with zero action (driver only); returns (reason, stats buffer).
fn uncontrolled(mut cfg: TaskConfig, speed_kmh: f64) -> (i8, Bufs) {
    cfg.speed_kmh = Span::fixed(speed_kmh);
    let mut b = TaskBatch::new(cfg, 1, 7, 1).unwrap();
    let mut bufs = Bufs::new(1);
    let act = vec![0.0; ACTION_DIM];
    for _ in 0..10_000 {
        b.step(&act, Autoreset::SameStep, bufs.view()).unwrap();
        if bufs.terminated[0] == 1 || bufs.truncated[0] == 1 {
            return (bufs.reason[0], bufs);
        }
    }
    panic!("episode did not end");
}

#[test]
fn uncontrolled_truck_completes_the_default_dlc_and_nearly_lifts_at_90() {
    for speed in [60.0, 75.0, 90.0] {
        let (reason, b) = uncontrolled(TaskConfig::double_lane_change(), speed);
        assert_eq!(reason, Reason::ManoeuvreComplete as i8, "{speed} km/h ended with reason {reason}");
        assert_eq!(b.truncated[0], 1);
        let ltr = stat(&b, "peak_ltr_trailer");
        assert!(ltr < 1.0, "{speed} km/h: LTR {ltr}");
        if speed == 90.0 {
            assert!(ltr > 0.8, "at 90 km/h mitigation must matter: LTR {ltr}");
        }
        let held = speed / 3.6 - stat(&b, "gate_min_speed_mps");
        assert!(held.abs() < 1.0, "{speed} km/h: the driver holds speed in the gates (lost {held} m/s)");
        assert_eq!(stat(&b, "brake_energy_j"), 0.0);
    }
}

#[test]
fn uncontrolled_truck_completes_the_default_ssc() {
    let (reason, b) = uncontrolled(TaskConfig::step_steer(), 90.0);
    assert_eq!(reason, Reason::ManoeuvreComplete as i8);
    assert!((stat(&b, "time_s") - 8.0).abs() < 0.011, "{}", stat(&b, "time_s"));
    assert!(stat(&b, "peak_ltr_trailer") > 0.2);
}

#[test]
fn braking_costs_speed_and_energy_and_lowers_ltr() {
    let mut cfg = TaskConfig::double_lane_change();
    cfg.speed_kmh = Span::fixed(90.0);
    let mut b = TaskBatch::new(cfg, 1, 3, 1).unwrap();
    let mut bufs = Bufs::new(1);
    let mut act = vec![0.5; ACTION_DIM];
    act[0] = 0.0;
    loop {
        b.step(&act, Autoreset::NextStep, bufs.view()).unwrap();
        if bufs.terminated[0] == 1 || bufs.truncated[0] == 1 {
            break;
        }
    }
    assert!(90.0 / 3.6 - stat(&bufs, "gate_mean_speed_mps") > 5.0);
    assert!(stat(&bufs, "time_lost_s") > 1.0);
    assert!(stat(&bufs, "brake_energy_j") > 1e5);
    let (_, free) = uncontrolled(TaskConfig::double_lane_change(), 90.0);
    assert!(stat(&bufs, "peak_ltr_trailer") < 0.8 * stat(&free, "peak_ltr_trailer"));
}

fn actions(n: usize, step: usize) -> Vec<f64> {
    // deterministic pseudo-random actions in [-1.2, 1.2] (some beyond the clip range)
    (0..n * ACTION_DIM).map(|k| ((k * 7919 + step * 104729) % 1000) as f64 / 1000.0 * 2.4 - 1.2).collect()
}

#[test]
fn batch_equals_single_envs_bit_for_bit_for_any_thread_count() {
    // above the size from which the pool is used, and not a multiple of the task size
    let n = truck_core::task::PARALLEL_FROM_ENVS + 9;
    let steps = 400;
    let mut cfg = TaskConfig::double_lane_change();
    cfg.mu = Some(Span { lo: 0.6, hi: 1.0 });
    let mut reference: Vec<Vec<f32>> = vec![Vec::new(); n];
    for i in 0..n {
        let mut b = TaskBatch::new(cfg.clone(), 1, 100 + i as u64, 1).unwrap();
        let mut bufs = Bufs::new(1);
        for s in 0..steps {
            let a = actions(n, s);
            b.step(&a[i * ACTION_DIM..(i + 1) * ACTION_DIM], Autoreset::SameStep, bufs.view()).unwrap();
            reference[i].extend_from_slice(&bufs.obs);
            reference[i].push(bufs.reward[0] as f32);
        }
    }
    for threads in [1, 2, 3] {
        let mut b = TaskBatch::new(cfg.clone(), n, 100, threads).unwrap();
        let mut bufs = Bufs::new(n);
        let mut got: Vec<Vec<f32>> = vec![Vec::new(); n];
        for s in 0..steps {
            b.step(&actions(n, s), Autoreset::SameStep, bufs.view()).unwrap();
            for (i, g) in got.iter_mut().enumerate() {
                g.extend_from_slice(&bufs.obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
                g.push(bufs.reward[i] as f32);
            }
        }
        for i in 0..n {
            assert!(
                got[i].iter().zip(&reference[i]).all(|(a, b)| a.to_bits() == b.to_bits()),
                "threads {threads} env {i}"
            );
        }
    }
}

#[test]
fn seeds_set_the_scenario() {
    let mut cfg = TaskConfig::step_steer();
    cfg.mu = Some(Span { lo: 0.5, hi: 1.0 });
    let a = TaskBatch::new(cfg.clone(), 3, 42, 1).unwrap();
    let b = TaskBatch::new(cfg.clone(), 3, 42, 1).unwrap();
    let c = TaskBatch::new(cfg, 3, 43, 1).unwrap();
    for i in 0..3 {
        assert_eq!(a.envs()[i].sample(), b.envs()[i].sample());
    }
    assert_ne!(a.envs()[0].sample(), a.envs()[1].sample(), "envs of a batch draw different scenarios");
    assert_eq!(a.envs()[1].sample(), c.envs()[0].sample(), "env i of seed s is env 0 of seed s + i");
}

#[test]
fn a_non_finite_action_is_refused_and_moves_nothing() {
    let mut b = TaskBatch::new(TaskConfig::double_lane_change(), 4, 1, 2).unwrap();
    let before: Vec<_> = b.envs().iter().map(|e| e.vehicle().snapshot()).collect();
    let mut a = vec![0.0; 4 * ACTION_DIM];
    a[2 * ACTION_DIM + 3] = f64::NAN;
    let mut bufs = Bufs::new(4);
    let err = b.step(&a, Autoreset::NextStep, bufs.view()).unwrap_err().to_string();
    assert!(err.contains("env 2") && err.contains("action[3]"), "{err}");
    let after: Vec<_> = b.envs().iter().map(|e| e.vehicle().snapshot()).collect();
    assert_eq!(before, after);
}

#[test]
fn next_step_autoreset_resets_on_the_following_step() {
    let mut cfg = TaskConfig::step_steer();
    cfg.ssc_duration_s = 0.5;
    let mut b = TaskBatch::new(cfg, 1, 5, 1).unwrap();
    let mut bufs = Bufs::new(1);
    let a = vec![0.0; ACTION_DIM];
    let mut k = 0;
    while bufs.truncated[0] == 0 {
        b.step(&a, Autoreset::NextStep, bufs.view()).unwrap();
        k += 1;
    }
    assert_eq!(k, 10, "0.5 s at 20 Hz");
    b.step(&a, Autoreset::NextStep, bufs.view()).unwrap();
    assert_eq!((bufs.reward[0], bufs.terminated[0], bufs.truncated[0]), (0.0, 0, 0));
    assert_eq!(b.envs()[0].vehicle().time_s(), 0.0, "the reset step does not advance");
}

#[test]
fn max_excursion_starts_finite_at_the_start_pose() {
    // a DLC episode that ended before its first lane reported -inf (the soak script and the
    // fuzz harness had to special-case it)
    use truck_core::BodyOutline;
    let cfg = TaskConfig::double_lane_change();
    let half_lane = 0.5 * cfg.track.lane_widths_m[0];
    let b = TaskBatch::new(cfg, 1, 3, 1).unwrap();
    let o = BodyOutline::default();
    let widest = 0.5 * o.tractor_width_m.max(o.trailer_width_m);
    let got = b.envs()[0].stats().max_excursion_m;
    // straight and centred at the start: the widest unit's half width inside lane 1's half width
    assert!((got - (widest - half_lane)).abs() < 1e-12, "{got} vs {}", widest - half_lane);
    assert!(got < 0.0);
}
