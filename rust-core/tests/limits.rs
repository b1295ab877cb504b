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
    // 3600 s at dt = 1e-6 s asked for 2 TB and aborted the process
    let mut p = VehicleParams::paper();
    p.integrator.dt_s = 1e-6;
    let mut d = SteerProfile::step(0.1, 1.0, 0.2).unwrap();
    let err = simulate(p, &mut d, &RunSpec::new(20.0, 3600.0)).unwrap_err().to_string();
    assert!(err.contains("duration_s = 3600") && err.contains("at most 1000000 steps"), "{err}");
    // dt = 1e-300 overflowed the step count; it is now below integrator.dt_s's range
    p.integrator.dt_s = 1e-300;
    let err = simulate(p, &mut d, &RunSpec::new(20.0, 1e-200)).unwrap_err().to_string();
    assert_eq!(err, "integrator.dt_s = 1e-300 is invalid: it must be finite and in [0.000001, 0.1]");
    let mut d = SteerProfile::step(0.1, 1.0, 0.2).unwrap();
    let t = simulate(VehicleParams::paper(), &mut d, &RunSpec::new(20.0, 2.0)).unwrap();
    assert_eq!(t.rows(), 201);
}

#[test]
fn negative_ssc_timing_is_refused_by_the_config_not_at_reset() {
    for key in ["ssc_onset_s", "ssc_ramp_s"] {
        let mut c = TaskConfig::step_steer();
        let err = c.set(key, -0.5).unwrap_err().to_string();
        assert!(err.contains(&format!("{key} = -0.5")) && err.contains("[0, 100]"), "{err}");
        c.set(key, 0.0).unwrap();
        c.validate().unwrap();
    }
}

#[test]
fn a_vehicle_whose_wheels_would_start_beyond_their_spin_bound_is_refused() {
    // found by the fuzzer: a 2 mm rolling radius at 20 m/s starts at 10000 rad/s, outside the
    // guard's 1000 rad/s, so the vehicle failed its first step (and its state did not restore).
    // The radius's physical range (>= 0.2 m: 300 rad/s at the top speed) now refuses it first.
    let mut p = VehicleParams::paper();
    p.rear_tire.rolling_radius_m = 0.002;
    let err = Vehicle::new(p, 20.0).unwrap_err().to_string();
    assert_eq!(err, "rear_tire.rolling_radius_m = 0.002 is invalid: it must be finite and in [0.2, 1]");
    let mut c = TaskConfig::double_lane_change();
    c.base = p;
    let err = c.validate().unwrap_err().to_string();
    assert!(err.contains("rear_tire.rolling_radius_m = 0.002"), "{err}");
    p.rear_tire.rolling_radius_m = 0.2;
    Vehicle::new(p, truck_core::vehicle::MAX_SPEED_MPS).unwrap();
}

#[test]
fn a_vehicle_that_does_not_stand_on_all_six_wheels_is_refused() {
    // found by the fuzzer: trailer.d_m = 1e-320 (kingpin over the trailer CG) leaves the
    // trailer axle unloaded; its LTR was 0 / 0 = NaN and reached the observation
    // (now below trailer.d_m's range: refused by set, and by validate if written directly)
    let mut p = VehicleParams::paper();
    let err = p.set("trailer.d_m", 9.634e-321).unwrap_err().to_string();
    assert_eq!(err, "trailer.d_m = 9.634e-321 is invalid: it must be finite and in [0.5, 15]");
    p.trailer.d_m = 9.634e-321;
    assert!(p.validate().unwrap_err().to_string().starts_with("trailer.d_m = 9.634e-321"));
    assert!(Vehicle::new(p, 20.0).is_err());
    // the fifth wheel far behind the rear axle lifts the front axle
    let mut p = VehicleParams::paper();
    p.set("tractor.c_m", 8.0).unwrap();
    let err = p.validate().unwrap_err().to_string();
    assert!(err.contains("wheel fl") && err.contains("positive"), "{err}");
    for preset in truck_core::params::PRESETS {
        VehicleParams::preset(preset).unwrap().validate().unwrap();
    }
}

#[test]
fn a_correction_range_that_is_zero_in_radians_gives_finite_rewards() {
    // found by the fuzzer: max_correction_deg = 8e-323 is in (0, 720] but 0 in radians, and the
    // steering term (correction / max)^2 was 0 / 0 = NaN
    use truck_core::task::{Autoreset, StepStore, ACTION_DIM};
    let mut c = TaskConfig::step_steer();
    c.set("max_correction_deg", 8e-323).unwrap();
    let mut b = TaskBatch::new(c, 1, 0, 1).unwrap();
    let mut out = StepStore::new(1);
    for _ in 0..20 {
        b.step(&[1.0; ACTION_DIM], Autoreset::NextStep, out.view()).unwrap();
        assert!(out.reward[0].is_finite(), "reward {}", out.reward[0]);
    }
    assert_eq!(out.obs[18], 0.0, "no correction is applied");
}

#[test]
fn every_task_option_error_names_the_option() {
    // reward weights were reported as "reward.cone" and the preview time as
    // "driver.preview_time_s": not the keys a user sets
    for key in truck_core::task::keys() {
        let key = key.as_str();
        for bad in [f64::NAN, -1e9] {
            let mut c = TaskConfig::step_steer();
            let err = match c.set(key, bad) {
                Err(e) => e.to_string(),
                Ok(()) => c.validate().unwrap_err().to_string(),
            };
            let base = key.split('.').next().unwrap();
            let base = if key.starts_with("track.") { key } else { base };
            assert!(err.contains(base), "{key} = {bad}: {err}");
        }
    }
}

#[test]
fn huge_load_transfer_from_degenerate_geometry_gives_finite_rewards() {
    // found by tests/test_hostile.py: tractor.track_m = 1e-300 gave LTRs near 1e299, whose
    // square made the reward -inf. Below the track's physical range now; the narrowest track
    // allowed under the highest CG still rolls over, with finite rewards
    use truck_core::task::{Autoreset, StepStore, ACTION_DIM};
    let mut c = TaskConfig::double_lane_change();
    assert!(c.base.set("tractor.track_m", 1e-300).is_err());
    c.base.set("tractor.track_m", 1.0).unwrap();
    c.base.set("trailer.track_m", 1.0).unwrap();
    c.base.set("trailer.cg_height_m", 4.0).unwrap();
    let mut b = TaskBatch::new(c, 1, 1, 1).unwrap();
    let mut out = StepStore::new(1);
    let mut ended = false;
    for _ in 0..20 {
        b.step(&[0.5; ACTION_DIM], Autoreset::NextStep, out.view()).unwrap();
        assert!(out.reward[0].is_finite() && out.obs.iter().all(|x| x.is_finite()), "reward {}", out.reward[0]);
        ended |= out.terminated[0] == 1;
    }
    assert!(ended, "the huge LTR ends the episode (rollover)");
}
