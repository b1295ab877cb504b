//! Small-angle steady-state cornering against a linear single-track tractor-semitrailer with a
//! rigid hinge, derived here.
//!
//! Axle forces (linear tires, SAE-style slip): F_f = C_f (delta - (v1 + a r)/u),
//! F_r = -C_r (v1 - b r)/u, F_3 = -C_3 (v2 - e r)/u, with C = 2 C_alpha per axle. F is the lateral
//! hitch force on the trailer (the tractor gets -F at x = -c). In a steady turn r1 = r2 = r:
//!
//! ```text
//! tractor:  m1 u r = F_f + F_r - F          0 = a F_f - b F_r + c F
//! trailer:  m2 u r = F_3 + F                0 = d F - e F_3
//! ```
//!
//! four linear equations in (v1, r, v2, F); the hinge constraint v2 + d r = v1 - c r + u Gamma
//! then gives the articulation Gamma, which the forces do not need. Lateral acceleration = u r.

mod common;
use common::*;
use nalgebra::{Matrix4, Vector4};
use truck_core::VehicleParams;

/// (yaw rate [rad/s], lateral acceleration [m/s^2]) of the rigid-hinge linear model.
fn linear_steady_state(p: &VehicleParams, u: f64, delta: f64) -> (f64, f64) {
    let (a, b, c) = (p.tractor.a_m, p.tractor.b_m, p.tractor.c_m);
    let (d, e) = (p.trailer.d_m, p.trailer.e_m);
    let (m1, m2) = (p.tractor.mass_kg, p.trailer.mass_kg);
    let cf = 2.0 * p.front_tire.cornering_stiffness_npr;
    let cr = 2.0 * p.rear_tire.cornering_stiffness_npr;
    let c3 = 2.0 * p.trailer_tire.cornering_stiffness_npr;
    // unknowns x = (v1, r, v2, F); F_f = cf delta - cf/u v1 - cf a/u r, etc.
    #[rustfmt::skip]
    let m = Matrix4::new(
        // tractor lateral: -cf/u v1 - cf a/u r - cr/u v1 + cr b/u r - F - m1 u r = -cf delta
        -(cf + cr) / u, (-cf * a + cr * b) / u - m1 * u, 0.0, -1.0,
        // tractor yaw: a F_f - b F_r + c F = 0
        -(a * cf - b * cr) / u, -(a * a * cf + b * b * cr) / u, 0.0, c,
        // trailer lateral: -c3/u v2 + c3 e/u r + F - m2 u r = 0
        0.0, c3 * e / u - m2 * u, -c3 / u, 1.0,
        // trailer yaw: d F - e F_3 = d F + e c3/u (v2 - e r) = 0
        0.0, -e * e * c3 / u, e * c3 / u, d,
    );
    let rhs = Vector4::new(-cf * delta, -a * cf * delta, 0.0, 0.0);
    let x = m.lu().solve(&rhs).expect("regular");
    (x[1], u * x[1])
}

#[test]
fn small_steer_matches_the_linear_rigid_hinge_model() {
    let p = VehicleParams::paper();
    let steer_wheel_deg = 10.0; // 0.5 deg at the road wheels
    for speed_kmh in [60.0, 90.0] {
        let t = step_steer(p, speed_kmh, steer_wheel_deg, 25.0);
        let (r_lin, ay_lin) = linear_steady_state(&p, speed_kmh / 3.6, (steer_wheel_deg / 20.0f64).to_radians());
        let r = last(&t, "tractor_yaw_rate_radps");
        let ay = last(&t, "tractor_ay_mps2");
        let r2 = last(&t, "trailer_yaw_rate_radps");
        assert!(rel(r, r_lin) < 0.02, "{speed_kmh} km/h: yaw rate {r} vs linear {r_lin}");
        assert!(rel(ay, ay_lin) < 0.02, "{speed_kmh} km/h: a_y {ay} vs linear {ay_lin}");
        assert!(rel(r2, r) < 1e-3, "steady: both units turn at one rate");
        // It must be a real turn, not a trivially small one.
        assert!(ay > 0.3, "a_y {ay}");
        eprintln!(
            "{speed_kmh} km/h: r {r:.6} lin {r_lin:.6} ({:.3} %), ay {ay:.5} lin {ay_lin:.5}",
            100.0 * rel(r, r_lin)
        );
    }
}
