//! Coasting (no drive, no brakes) loses mechanical energy monotonically: tire slip and the
//! hitch's velocity term only dissipate, and Heun adds no energy to damped modes.

use truck_core::{Input, SteerProfile, Vehicle, VehicleParams};

fn coast(mut p: VehicleParams, steer: SteerProfile, speed_mps: f64, steps: usize) -> Vec<f64> {
    p.drive.max_torque_nm = 0.0;
    let mut v = Vehicle::new(p, speed_mps).unwrap();
    let mut e = vec![v.mechanical_energy_j()];
    for i in 0..steps {
        let input =
            Input { steer_wheel_rad: steer.at(i as f64 * 0.01), target_speed_mps: speed_mps, ..Default::default() };
        v.step(&input).unwrap();
        e.push(v.mechanical_energy_j());
    }
    e
}

#[test]
fn coasting_through_a_turn_loses_energy_every_step() {
    let steer = SteerProfile::sine(80f64.to_radians(), 0.4, 0.5, 2.0).unwrap();
    for speed in [12.0, 25.0] {
        let e = coast(VehicleParams::paper(), steer.clone(), speed, 1500);
        let mut drops = 0;
        for w in e.windows(2) {
            // 1e-13 relative is the rounding floor of summing ~2e6 J from positions ~1e2 m
            // (the hitch spring term differences X2 - X1); any physical gain would be far larger.
            assert!(w[1] <= w[0] * (1.0 + 1e-13), "energy rose from {} to {} at {speed} m/s", w[0], w[1]);
            drops += usize::from(w[1] < w[0] * (1.0 - 1e-13));
        }
        assert!(drops > 1000, "energy must actually be dissipated ({drops} strict drops)");
        assert!(e[e.len() - 1] < 0.995 * e[0]);
    }
}

#[test]
fn rolling_resistance_slows_a_straight_coast() {
    let mut p = VehicleParams::paper();
    for t in [&mut p.front_tire, &mut p.rear_tire, &mut p.trailer_tire] {
        t.rolling_resistance = 0.006;
    }
    let e = coast(p, SteerProfile::step(0.0, 0.0, 0.0).unwrap(), 20.0, 1000);
    assert!(e.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-13)));
    // f_rr m g v over 10 s is ~0.6 % of the kinetic energy: it must show.
    assert!(e[1000] < 0.997 * e[0], "{} vs {}", e[1000], e[0]);
}
