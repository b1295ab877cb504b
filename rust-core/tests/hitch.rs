//! The virtual Dugoff hitch in the stiff limit: raising its stiffnesses drives the kingpin offset
//! to zero (it scales as 1 / stiffness) and the response converges to that of a rigid hinge.

mod common;
use common::*;
use truck_core::{Trajectory, VehicleParams};

fn run(k: f64) -> Trajectory {
    let mut p = VehicleParams::paper();
    p.hitch.longitudinal_stiffness_n *= k;
    p.hitch.lateral_stiffness_n *= k;
    p.integrator.max_substeps = 256;
    step_steer(p, 60.0, 20.0, 6.0)
}

fn max_diff(a: &Trajectory, b: &Trajectory, name: &str) -> f64 {
    let (x, y) = (a.column(name).unwrap(), b.column(name).unwrap());
    x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
}

#[test]
fn stiff_hitch_converges_to_a_rigid_hinge() {
    let runs: Vec<Trajectory> = [1.0, 10.0, 100.0].iter().map(|&k| run(k)).collect();
    let off: Vec<f64> = runs.iter().map(|t| peak_abs(t, "kingpin_offset_m")).collect();
    // Paper constants: a few mm in this 0.09 g turn; ~1/k after that.
    assert!(off[0] < 0.02, "{off:?}");
    assert!(off[1] < off[0] / 7.0 && off[2] < off[1] / 7.0, "offset must fall as 1/k: {off:?}");
    for name in ["tractor_yaw_rate_radps", "trailer_yaw_rate_radps", "hitch_fy_n"] {
        let d1 = max_diff(&runs[0], &runs[1], name);
        let d2 = max_diff(&runs[1], &runs[2], name);
        let scale = peak_abs(&runs[2], name);
        assert!(d2 < d1 / 3.0, "{name}: responses must converge ({d1:e} then {d2:e})");
        assert!(d2 < 0.01 * scale, "{name}: k = 10 and 100 within 1 % of peak ({d2:e} vs {scale:e})");
    }
    // The stiffer hitch needs more sub-steps at h = 0.01 s, and the rule provides them.
    assert!(peak_abs(&runs[2], "substeps") > peak_abs(&runs[0], "substeps"));
}
