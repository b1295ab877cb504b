//! A double lane change driven by the path follower: prints peaks and the corridor excursion.
//! `cargo run --release -p truck_core --example dlc -- SPEED_KMH PREVIEW_S [iso|heavy] [preset]`

use truck_core::{simulate, BodyOutline, DlcTrack, PathFollower, PathFollowerParams, RunSpec, VehicleParams};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let speed_kmh: f64 = a.first().and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let preview: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let track_name = a.get(2).cloned().unwrap_or_else(|| "heavy".into());
    let preset = a.get(3).cloned().unwrap_or_else(|| "paper".into());
    let body = BodyOutline::default();
    let mut track = DlcTrack::by_name(&track_name, body.width_m()).unwrap();
    if let Ok(l) = std::env::var("SECTIONS") {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        track.section_lengths_m.copy_from_slice(&v);
    }
    let params = VehicleParams::preset(&preset).unwrap();
    let mut d = PathFollower::new(PathFollowerParams { preview_time_s: preview, ..Default::default() }, track).unwrap();
    let v = speed_kmh / 3.6;
    let duration = (track.length_m() + 60.0 + 40.0) / v;
    let spec = RunSpec { start_x_m: -60.0, ..RunSpec::new(v, duration) };
    let t = simulate(params, &mut d, &spec).unwrap();
    let col = |n: &str| t.column(n).unwrap();
    let peak = |n: &str| {
        let c = col(n);
        let (i, m) = c
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |(bi, bm), (i, x)| if x.abs() > bm { (i, x.abs()) } else { (bi, bm) });
        (m, i as f64 * 0.01)
    };
    for (n, s) in [
        ("tractor_ay_mps2", 1.0 / 9.81),
        ("trailer_ay_mps2", 1.0 / 9.81),
        ("tractor_yaw_rate_radps", 57.29578),
        ("trailer_yaw_rate_radps", 57.29578),
        ("hitch_fy_n", 1.0),
        ("ltr_trailer", 1.0),
        ("kingpin_offset_m", 1000.0),
        ("steer_wheel_rad", 57.29578),
    ] {
        let (m, ti) = peak(n);
        let c = col(n);
        let rms = (c.iter().map(|x| x * x).sum::<f64>() / c.len() as f64).sqrt();
        println!("{n:>24}: peak {:>10.4} at {ti:>6.2} s  rms {:>10.4}", m * s, rms * s);
    }
    let (x1, y1, p1, x2, y2, p2) = (
        col("tractor_x_m"),
        col("tractor_y_m"),
        col("tractor_yaw_rad"),
        col("trailer_x_m"),
        col("trailer_y_m"),
        col("trailer_yaw_rad"),
    );
    let mut worst = [(f64::NEG_INFINITY, 0.0); 2];
    for i in 0..t.rows() {
        let c1 =
            BodyOutline::corners(body.tractor_front_m, body.tractor_rear_m, body.tractor_width_m, x1[i], y1[i], p1[i]);
        let c2 =
            BodyOutline::corners(body.trailer_front_m, body.trailer_rear_m, body.trailer_width_m, x2[i], y2[i], p2[i]);
        for (k, c) in [c1, c2].iter().enumerate() {
            let e = track.excursion(c);
            if e.0 > worst[k].0 {
                worst[k] = e;
            }
        }
    }
    println!(
        "excursion tractor {:.3} m at x {:.1}, trailer {:.3} m at x {:.1}; status {:?}; duration {duration:.2}",
        worst[0].0, worst[0].1, worst[1].0, worst[1].1, t.status
    );
}
