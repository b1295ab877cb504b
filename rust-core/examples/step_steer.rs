//! A step steer of the paper preset: prints peak and final responses.
//! `cargo run --release -p truck_core --example step_steer -- 60 40` (speed km/h, steer deg)

use truck_core::{simulate, RunSpec, SteerProfile, VehicleParams};

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let speed_kmh = args.first().copied().unwrap_or(60.0);
    let steer_deg = args.get(1).copied().unwrap_or(40.0);
    let preset = std::env::args().nth(3).unwrap_or_else(|| "paper".into());
    let params = VehicleParams::preset(&preset).expect("preset");
    let mut driver = SteerProfile::step(steer_deg.to_radians(), 1.0, 0.2).unwrap();
    let spec = RunSpec::new(speed_kmh / 3.6, 10.0);
    let traj = simulate(params, &mut driver, &spec).expect("run");
    let col = |n: &str| traj.column(n).unwrap();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let last = |v: &[f64]| *v.last().unwrap();
    for name in [
        "tractor_ay_mps2",
        "tractor_yaw_rate_radps",
        "trailer_ay_mps2",
        "trailer_yaw_rate_radps",
        "hitch_fy_n",
        "hitch_fz_n",
        "kingpin_offset_m",
        "ltr_tractor",
        "ltr_trailer",
        "speed_mps",
        "substeps",
        "articulation_rad",
    ] {
        let v = col(name);
        println!("{name:>26}: peak {:>12.5} final {:>12.5}", peak(&v), last(&v));
    }
    println!("status {:?}, rows {}", traj.status, traj.rows());
}
