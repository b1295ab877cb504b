//! No blow-up and no NaN at h = 0.01 s across 5-40 m/s: step steers, sines and full braking,
//! in both tire-load modes.

use truck_core::outputs::N_OUTPUTS;
use truck_core::{simulate, RunSpec, Status, SteerProfile, TireLoadMode, VehicleParams};

#[test]
fn every_manoeuvre_stays_finite_across_the_envelope() {
    let mut runs = 0;
    for mode in [TireLoadMode::Static, TireLoadMode::QuasiStatic] {
        let mut p = VehicleParams::paper();
        p.tire_load = mode;
        for speed in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0] {
            let profiles = [
                SteerProfile::step(90f64.to_radians(), 0.5, 0.2).unwrap(),
                SteerProfile::step(-360f64.to_radians(), 0.5, 0.5).unwrap(),
                SteerProfile::sine(120f64.to_radians(), 0.5, 0.5, 0.0).unwrap(),
                SteerProfile::sine(30f64.to_radians(), 2.0, 0.5, 0.0).unwrap(),
            ];
            for brake in [0.0, 30e3] {
                for prof in &profiles {
                    let mut d = prof.clone();
                    let spec = RunSpec { brake_torque_nm: [brake; 6], ..RunSpec::new(speed, 8.0) };
                    let t = simulate(p, &mut d, &spec).unwrap();
                    assert_eq!(t.status, Status::Running, "{mode:?} {speed} m/s brake {brake} {prof:?}");
                    assert_eq!(t.rows(), 801);
                    assert!(t.data.iter().all(|v| v.is_finite()), "{mode:?} {speed} m/s {prof:?}: non-finite");
                    // The coupling stays seated. In these deliberate jackknifes (articulation past
                    // 90 deg, >150 kN hitch force) the virtual tire's compliance l_h / C_alpha_h
                    // = 0.25 mm/kN gives several cm; the 2 cm requirement is for the paper's
                    // manoeuvres and is tested with them (tests/test_verification.py).
                    let kp = t.column("kingpin_offset_m").unwrap();
                    let worst = kp.iter().cloned().fold(0.0, f64::max);
                    assert!(worst < 0.15, "{mode:?} {speed} m/s {prof:?}: kingpin offset {worst}");
                    runs += 1;
                }
            }
        }
    }
    assert_eq!(runs, 2 * 8 * 4 * 2);
    let _ = N_OUTPUTS;
}

#[test]
fn full_braking_stops_the_truck_without_chatter() {
    let spec = RunSpec { brake_torque_nm: [30e3; 6], ..RunSpec::new(25.0, 15.0) };
    let mut d = SteerProfile::step(0.0, 0.0, 0.0).unwrap();
    let t = simulate(VehicleParams::paper(), &mut d, &spec).unwrap();
    let u = t.column("speed_mps").unwrap();
    assert!(u.last().unwrap().abs() < 0.05, "stopped: {}", u.last().unwrap());
    // Locked wheels slide at mu: deceleration about mu g = 9.7 m/s^2 -> stops in ~2.6 s.
    let stop = u.iter().position(|&v| v < 0.1).unwrap() as f64 * 0.01;
    assert!((2.3..3.5).contains(&stop), "stopping time {stop}");
    assert!(t.column("wheel_speed_fl_radps").unwrap().iter().all(|&w| w >= 0.0));
}
