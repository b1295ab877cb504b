//! Straight driving with the paper preset: the speed holds, nothing moves sideways, and the
//! loads are the hand statics of MODEL.md.

mod common;
use common::*;
use truck_core::{Input, Vehicle, VehicleParams};

#[test]
fn holds_speed_with_zero_lateral_motion_at_60_kmh() {
    let t = step_steer(VehicleParams::paper(), 60.0, 0.0, 20.0);
    for v in t.column("speed_mps").unwrap() {
        assert!((v - 60.0 / 3.6).abs() < 1e-9, "speed drifted to {v}");
    }
    for name in [
        "tractor_vy_mps",
        "tractor_yaw_rate_radps",
        "trailer_ay_mps2",
        "hitch_fy_n",
        "tractor_y_m",
        "articulation_rad",
        "ltr_trailer",
    ] {
        assert_eq!(peak_abs(&t, name), 0.0, "{name} moved");
    }
    // The trailer stays seated behind the tractor: X2 = X1 - (c + d).
    assert!((last(&t, "tractor_x_m") - last(&t, "trailer_x_m") - (1.016 + 5.5)).abs() < 1e-9);
    assert!((last(&t, "tractor_x_m") - 20.0 * 60.0 / 3.6).abs() < 1e-6);
}

#[test]
fn loads_are_the_hand_statics() {
    // Hand statics (g = 9.81): kingpin m2 g e / (d + e) = 137509.2 N; front axle
    // (m1 g b + F_zh (b - c)) / (a + b) = 98952.2 N; rear m1 g + F_zh - front = 81760.2 N;
    // trailer axle m2 g - F_zh = 144332.1 N.
    let mut v = Vehicle::new(VehicleParams::paper(), 60.0 / 3.6).unwrap();
    for _ in 0..500 {
        v.step(&Input { target_speed_mps: 60.0 / 3.6, ..Default::default() }).unwrap();
    }
    let o = v.outputs();
    let kp = 28730.0 * 9.81 * 5.24 / 10.74;
    let front = (4404.0 * 9.81 * 3.385 + kp * (3.385 - 1.016)) / 4.77;
    let rear = 4404.0 * 9.81 + kp - front;
    let trailer = 28730.0 * 9.81 - kp;
    assert!((o.hitch_fz_n - kp).abs() < 1e-6, "{}", o.hitch_fz_n);
    assert!((kp - 137_509.2).abs() < 0.1 && (front - 98_952.2).abs() < 0.1);
    assert!((rear - 81_760.2).abs() < 0.1 && (trailer - 144_332.1).abs() < 0.1);
    let fz = o.wheel_fz_n;
    assert!((fz[0] + fz[1] - front).abs() < 1e-6);
    assert!((fz[2] + fz[3] - rear).abs() < 1e-6);
    assert!((fz[4] + fz[5] - trailer).abs() < 1e-6);
    assert_eq!(fz[0], fz[1]);
}
