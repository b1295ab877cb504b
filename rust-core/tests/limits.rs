//! Sizes and settings that once panicked, aborted or exhausted memory are refused with errors
//! naming the field, the value and the allowed range.

use truck_core::batch::{MAX_ENVS, MAX_THREADS};
use truck_core::task::{TaskBatch, TaskConfig};
use truck_core::{simulate, Batch, RunSpec, SteerProfile, Vehicle, VehicleParams};

#[test]
fn batch_sizes_and_thread_counts_outside_their_ranges_are_refused() {
    let err = Batch::new(Vec::new(), 1).err().unwrap().to_string();
    assert!(err.contains("num_envs = 0") && err.contains("[1, 1048576]"), "{err}");
    let err = TaskBatch::new(TaskConfig::double_lane_change(), MAX_ENVS + 1, 0, 1).err().unwrap().to_string();
    assert!(err.contains("num_envs = 1048577"), "{err}");
    for threads in [MAX_THREADS + 1, 100_000, usize::MAX] {
        let v = vec![Vehicle::new(VehicleParams::paper(), 20.0).unwrap()];
        let err = Batch::new(v, threads).err().unwrap().to_string();
        assert!(err.contains("threads = ") && err.contains("[0, 256]"), "{err}");
        let err = TaskBatch::new(TaskConfig::step_steer(), 1, 0, threads).err().unwrap().to_string();
        assert!(err.contains("threads"), "{err}");
    }
    // 0 (shared pool), 1 (serial) and a private pool all work
    for threads in [0, 1, 3] {
        TaskBatch::new(TaskConfig::step_steer(), 2, 0, threads).unwrap();
    }
}

#[test]
fn a_run_too_long_to_keep_in_memory_is_refused() {
    // 3600 s at dt = 1e-6 s asked for 2 TB and aborted the process; dt = 1e-300 overflowed the
    // step count
    for (dt, duration) in [(1e-6, 3600.0), (1e-300, 1e-200)] {
        let mut p = VehicleParams::paper();
        p.integrator.dt_s = dt;
        let mut d = SteerProfile::step(0.1, 1.0, 0.2).unwrap();
        let err = simulate(p, &mut d, &RunSpec::new(20.0, duration)).unwrap_err().to_string();
        assert!(err.contains("duration_s = ") && err.contains("at most 1000000 steps"), "{err}");
    }
    let mut d = SteerProfile::step(0.1, 1.0, 0.2).unwrap();
    let t = simulate(VehicleParams::paper(), &mut d, &RunSpec::new(20.0, 2.0)).unwrap();
    assert_eq!(t.rows(), 201);
}

#[test]
fn negative_ssc_timing_is_refused_by_the_config_not_at_reset() {
    for key in ["ssc_onset_s", "ssc_ramp_s"] {
        let mut c = TaskConfig::step_steer();
        c.set(key, -0.5).unwrap();
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains(&format!("{key} = -0.5")) && err.contains("[0, 100]"), "{err}");
        c.set(key, 0.0).unwrap();
        c.validate().unwrap();
    }
}

#[test]
fn a_vehicle_whose_wheels_would_start_beyond_their_spin_bound_is_refused() {
    // found by the fuzzer: a 2 mm rolling radius at 20 m/s starts at 10000 rad/s, outside the
    // guard's 1000 rad/s, so the vehicle failed its first step (and its state did not restore)
    let mut p = VehicleParams::paper();
    p.rear_tire.rolling_radius_m = 0.002;
    let err = Vehicle::new(p, 20.0).unwrap_err().to_string();
    assert!(err.contains("rear_tire.rolling_radius_m = 0.002") && err.contains("at least 0.02 m"), "{err}");
    Vehicle::new(p, 1.0).unwrap();
    let mut c = TaskConfig::double_lane_change();
    c.base = p;
    let err = c.validate().unwrap_err().to_string();
    assert!(err.contains("speed_kmh.hi = 90") && err.contains("rear_tire.rolling_radius_m"), "{err}");
}
