//! The preview driver and the roads it follows: the DLC task's track without a cone at 60 and
//! 75 km/h, exact mirror symmetry, the roads' projections by hand, the curvature feed-forward's
//! and the off-tracking shift's steady states against their derivations, and refusals.

#[path = "driver/harness.rs"]
mod harness;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};

use harness::{dlc_preview, dlc_pure_pursuit, drive, task_track};
use truck_core::preview_driver::{offtracking_m2, understeer_gradient_s2pm, PreviewDriver, PreviewDriverParams};
use truck_core::road::{Curve, LaneChange, Road, LEFT, RIGHT};
use truck_core::{DlcTrack, Vehicle, VehicleParams};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---- the acceptance of issue #11, item 4 ----

#[test]
fn preview_driver_strikes_no_cone_on_the_task_dlc_at_60_and_75_kmh() {
    for kmh in [60.0, 75.0] {
        let m = dlc_preview(kmh, PreviewDriverParams::default());
        assert!(m.completed, "{kmh} km/h: the whole vehicle must pass the end of the course");
        assert_eq!(m.cones, 0, "{kmh} km/h: {m:?}");
        // every body corner inside its lane in every lane section
        assert!(m.excursion_m < 0.0, "{kmh} km/h: excursion {}", m.excursion_m);
        // the manoeuvre really happened: the trailer's load transfer of a 0.2-0.3 g lane change
        assert!(m.peak_ltr_trailer > 0.2 && m.peak_ltr_trailer < 0.6, "{kmh} km/h: {}", m.peak_ltr_trailer);
    }
}

#[test]
fn the_cone_count_sees_the_old_drivers_strikes() {
    // the same count on the task's pure-pursuit driver gives issue #11's 16 cones at 60 km/h:
    // the harness counts strikes, it does not just report zero
    let m = dlc_pure_pursuit(60.0);
    assert_eq!(m.cones, 16, "{m:?}");
    assert!(m.excursion_m > 0.5);
}

// ---- mirror symmetry ----

#[test]
fn a_mirrored_road_gives_the_exactly_mirrored_steering() {
    let track = task_track();
    let roads =
        [(Road::Dlc(track), 75.0), (Road::Curve(Curve::ramp()), 60.0), (Road::LaneChange(LaneChange::highway()), 80.0)];
    for (road, kmh) in roads {
        let mirror = road.mirrored();
        let run = |r: Road| {
            let mut d = PreviewDriver::new(PreviewDriverParams::default()).unwrap();
            drive(VehicleParams::paper(), &r, None, -30.0, kmh, &mut |v| d.steer_wheel_rad(v, &r))
        };
        let (a, b) = (run(road), run(mirror));
        assert!(a.completed && b.completed);
        assert_eq!(a.steer_rad.len(), b.steer_rad.len());
        assert!(a.steer_rad.iter().fold(0.0f64, |m, x| m.max(x.abs())) > 0.3, "the road must be steered");
        for (i, (x, y)) in a.steer_rad.iter().zip(&b.steer_rad).enumerate() {
            assert_eq!(*x, -*y, "{road:?}: step {i}");
        }
        for (x, y) in a.lateral_m.iter().zip(&b.lateral_m) {
            assert_eq!(*x, -*y);
        }
    }
}

// ---- projections by hand ----

#[test]
fn curve_projection_on_and_off_the_arc_the_straights_and_the_joins() {
    let c = Curve::ramp(); // entry 100 m, R 150 m, 90 deg left, exit 100 m
    let road = Road::Curve(c);
    let r = 150.0;
    assert!(close(road.length_m(), 100.0 + r * FRAC_PI_2 + 100.0, 1e-12));
    assert_eq!(road.start_m(), 0.0);
    // entry straight, and before the start
    let f = road.project(50.0, 0.3);
    assert_eq!((f.s_m, f.lateral_m, f.heading_rad, f.curvature_1pm), (50.0, 0.3, 0.0, 0.0));
    let f = road.project(-10.0, -1.0);
    assert_eq!((f.s_m, f.lateral_m), (-10.0, -1.0));
    // on the arc, 30 deg round: (100 + R sin 30, R (1 - cos 30))
    let (x, y) = (100.0 + r * 0.5, r * (1.0 - 3f64.sqrt() / 2.0));
    let f = road.project(x, y);
    assert!(close(f.s_m, 100.0 + r * FRAC_PI_6, 1e-9), "{f:?}");
    assert!(close(f.lateral_m, 0.0, 1e-9) && close(f.heading_rad, FRAC_PI_6, 1e-12), "{f:?}");
    assert_eq!(f.curvature_1pm, 1.0 / r);
    // 2 m towards the centre (100, 150) is 2 m to the left of a left turn; 3 m away is right
    let inward = road.project(x - 2.0 * 0.5, y + 2.0 * 3f64.sqrt() / 2.0);
    assert!(close(inward.lateral_m, 2.0, 1e-9) && close(inward.s_m, f.s_m, 1e-9), "{inward:?}");
    let outward = road.project(x + 3.0 * 0.5, y - 3.0 * 3f64.sqrt() / 2.0);
    assert!(close(outward.lateral_m, -3.0, 1e-9), "{outward:?}");
    // the arc ends at (250, 150) heading north; the exit runs up x = 250
    let (ex, ey, eh, ek) = road.point(100.0 + r * FRAC_PI_2);
    assert!(close(ex, 250.0, 1e-9) && close(ey, 150.0, 1e-9) && close(eh, FRAC_PI_2, 1e-15) && ek == 0.0);
    let f = road.project(249.0, 200.0); // 1 m west of a northbound line: left
    assert!(close(f.lateral_m, 1.0, 1e-9) && close(f.s_m, 100.0 + r * FRAC_PI_2 + 50.0, 1e-9), "{f:?}");
    assert!(close(f.heading_rad, FRAC_PI_2, 1e-15) && f.curvature_1pm == 0.0);
    // the joins: at the entry the straight (first piece) wins the tie; at the arc's end both agree
    let f = road.project(100.0, 0.5);
    assert_eq!((f.s_m, f.lateral_m, f.curvature_1pm), (100.0, 0.5, 0.0));
    let f = road.project(250.0 - 0.4, 150.0);
    assert!(close(f.s_m, 100.0 + r * FRAC_PI_2, 1e-9) && close(f.lateral_m, 0.4, 1e-9), "{f:?}");
    // a right turn: the mirror image, heading and curvature negative
    let right = Road::Curve(Curve { direction: RIGHT, ..c });
    let f = right.project(x, -y);
    assert!(close(f.heading_rad, -FRAC_PI_6, 1e-12) && f.curvature_1pm == -1.0 / r && close(f.lateral_m, 0.0, 1e-9));
    // 1 m further from the centre (100, -150), radially: the left of a right turn
    let f = right.project(x + 0.5, -y + 3f64.sqrt() / 2.0);
    assert!(close(f.lateral_m, 1.0, 1e-9) && close(f.s_m, 100.0 + r * FRAC_PI_6, 1e-9), "{f:?}");
}

#[test]
fn half_turn_exit_runs_back_beside_the_entry() {
    let c = Curve { angle_rad: PI, ..Curve::ramp() };
    let road = Road::Curve(c);
    // the exit runs west along y = 2 R = 300 from x = 100; north of it is its right
    let f = road.project(50.0, 301.0);
    assert!(close(f.s_m, 100.0 + 150.0 * PI + 50.0, 1e-9), "{f:?}");
    assert!(close(f.lateral_m, -1.0, 1e-9) && close(f.heading_rad, PI, 1e-15), "{f:?}");
    // on the entry side the entry straight is nearer
    let f = road.project(50.0, 1.0);
    assert_eq!((f.s_m, f.lateral_m), (50.0, 1.0));
}

#[test]
fn projection_of_the_paths_own_points_gives_them_back() {
    for road in [Road::Curve(Curve::ramp()), Road::Curve(Curve { direction: RIGHT, angle_rad: PI, ..Curve::ramp() })] {
        let mut s = -20.0;
        while s < road.length_m() + 50.0 {
            let (x, y, h, k) = road.point(s);
            let f = road.project(x, y);
            assert!(close(f.s_m, s, 1e-9) && f.lateral_m.abs() < 1e-9, "s {s}: {f:?}");
            assert!(close(f.heading_rad, h, 1e-12) && f.curvature_1pm == k, "s {s}: {f:?} vs {h} {k}");
            s += 0.731;
        }
    }
}

#[test]
fn lane_change_and_dlc_are_graph_roads() {
    let lc = LaneChange { onset_m: 60.0, transition_m: 50.0, offset_m: 3.7, lane_width_m: 3.7, exit_m: 100.0 };
    let road = Road::LaneChange(lc);
    assert_eq!(road.length_m(), 210.0);
    // before the onset: straight on y = 0
    let f = road.project(30.0, -0.4);
    assert_eq!((f.s_m, f.lateral_m, f.heading_rad, f.curvature_1pm), (30.0, -0.4, 0.0, 0.0));
    // half way: y = 1.85, slope pi 3.7 / (2 50), curvature 0; lateral is y - f(x) (s = x)
    let f = road.project(85.0, 2.0);
    assert!(close(f.lateral_m, 0.15, 1e-12) && f.s_m == 85.0, "{f:?}");
    assert!(close(f.heading_rad, (PI * 3.7 / 100.0).atan(), 1e-15) && f.curvature_1pm.abs() < 1e-15, "{f:?}");
    // the onset: curvature jumps to pi^2 offset / (2 L^2)
    assert_eq!(road.project(59.999, 0.0).curvature_1pm, 0.0);
    assert!(close(road.project(60.0, 0.0).curvature_1pm, PI * PI * 3.7 / 5000.0, 1e-15));
    // in the new lane, 0.7 m to its right
    let f = road.project(120.0, 3.0);
    assert!(close(f.lateral_m, -0.7, 1e-12) && f.heading_rad == 0.0);
    // a change to the right
    let f = Road::LaneChange(LaneChange { offset_m: -3.7, ..lc }).project(120.0, -3.0);
    assert!(close(f.lateral_m, 0.7, 1e-12));

    // the DLC: sections 30, 60, 30, 60, 30 m; lane 3 centred on the offset
    let t = task_track();
    let road = Road::Dlc(t);
    assert_eq!((road.start_m(), road.length_m()), (0.0, 210.0));
    let f = road.project(60.0, 0.5 * t.offset_m + 0.2); // middle of section 2
    assert!(close(f.lateral_m, 0.2, 1e-12) && close(f.heading_rad, (PI * t.offset_m / 120.0).atan(), 1e-15));
    assert_eq!(road.point(100.0), (100.0, t.offset_m, 0.0, 0.0));
    assert!(close(road.project(100.0, t.offset_m - 0.3).lateral_m, -0.3, 1e-12));
    assert_eq!(road.lane_width_m(100.0), t.lane_widths_m[1]);
}

// ---- steady states against the derivations ----

/// A long left curve: 100 m of straight, then R = 300 m for half a turn.
fn long_curve() -> Road {
    Road::Curve(Curve {
        entry_m: 100.0,
        radius_m: 300.0,
        angle_rad: PI,
        direction: LEFT,
        exit_m: 50.0,
        lane_width_m: 3.7,
    })
}

/// Mean steering-wheel angle, peak |lateral| and mean trailer-rear lateral over the arc's second half.
fn settled(m: &harness::Measures) -> (f64, f64, f64, f64) {
    let (lo, hi) = (100.0 + 300.0 * PI * 0.5, 100.0 + 300.0 * PI * 0.95);
    let idx: Vec<usize> = (0..m.s_m.len()).filter(|&i| m.s_m[i] > lo && m.s_m[i] < hi).collect();
    assert!(idx.len() > 1000, "the arc's second half lasts over 10 s");
    let mean = |v: &[f64]| idx.iter().map(|&i| v[i]).sum::<f64>() / idx.len() as f64;
    let peak_lat = idx.iter().map(|&i| m.lateral_m[i].abs()).fold(0.0, f64::max);
    (mean(&m.steer_rad), peak_lat, mean(&m.lateral_m), mean(&m.trailer_rear_lateral_m))
}

#[test]
fn curvature_feed_forward_holds_a_long_curve_with_the_derived_understeer() {
    let p = VehicleParams::paper();
    let k_us = understeer_gradient_s2pm(&p);
    assert!(close(k_us, 5.617e-3, 1e-6), "K_us = {k_us}");
    let road = long_curve();
    let (w, r, kmh) = (p.tractor.a_m + p.tractor.b_m, 300.0, 60.0);
    // the tractor kept on the line: no off-tracking shift
    let params = PreviewDriverParams { offtracking_share: 0.0, ..Default::default() };
    let mut d = PreviewDriver::new(params).unwrap();
    let m = drive(p, &road, None, 0.0, kmh, &mut |v| d.steer_wheel_rad(v, &road));
    let (steer, peak_lat, _, _) = settled(&m);
    let v = kmh / 3.6;
    let want = p.steering.ratio * (w + k_us * v * v) / r;
    assert!(peak_lat < 0.02, "settled lateral error {peak_lat} m");
    assert!((steer / want - 1.0).abs() < 0.03, "steer {steer} rad vs (W + K_us V^2) / R = {want}");
    // the understeer term is a quarter of the steer here: a law without it would miss by 25 %
    assert!((steer / (p.steering.ratio * w / r) - 1.0) > 0.25);
    // the model's own understeer gradient, from the settled run, agrees with the derivation
    let k_measured = (steer / p.steering.ratio * r - w) / (v * v);
    println!("steady curve: steer {steer:.5} rad (law {want:.5}), peak lateral {peak_lat:.4} m, K_us {k_measured:.4e} measured vs {k_us:.4e} derived");
    assert!((k_measured / k_us - 1.0).abs() < 0.03, "measured {k_measured}, derived {k_us}");
}

#[test]
fn offtracking_shift_shares_the_trailer_rear_offset_as_derived() {
    let p = VehicleParams::paper();
    let (kmh, r) = (60.0, 300.0);
    let v = kmh / 3.6;
    let delta = offtracking_m2(&p, 6.9, v);
    assert!(close(delta, -59.219 + 0.61188 * v * v, 0.01), "Delta = {delta}");
    let road = long_curve();
    for share in [0.0, 0.5] {
        let mut d = PreviewDriver::new(PreviewDriverParams { offtracking_share: share, ..Default::default() }).unwrap();
        let m = drive(p, &road, None, 0.0, kmh, &mut |v| d.steer_wheel_rad(v, &road));
        let (_, _, tractor, rear) = settled(&m);
        // the tractor moves inward (left) by w Delta / R; the trailer's rear runs (1 - w) Delta / R
        // outside (right of) the path
        let (want_tractor, want_rear) = (share * delta / r, -(1.0 - share) * delta / r);
        println!("share {share}: tractor {tractor:.4} m (derived {want_tractor:.4}), rear {rear:.4} m (derived {want_rear:.4})");
        assert!(close(tractor, want_tractor, 0.01), "share {share}: tractor {tractor} vs {want_tractor}");
        assert!(close(rear, want_rear, 0.03 * delta / r), "share {share}: rear {rear} vs {want_rear}");
    }
}

// ---- the driver's state and refusals ----

#[test]
fn restoring_the_last_angle_continues_bit_for_bit() {
    let road = Road::Dlc(task_track());
    let mut v = Vehicle::new(VehicleParams::paper(), 75.0 / 3.6).unwrap();
    let mut d = PreviewDriver::new(PreviewDriverParams::default()).unwrap();
    let step = |v: &mut Vehicle, d: &mut PreviewDriver| {
        let s = d.steer_wheel_rad(v, &road);
        let input = truck_core::Input { steer_wheel_rad: s, target_speed_mps: 75.0 / 3.6, ..Default::default() };
        v.step(&input).unwrap();
        s
    };
    for _ in 0..150 {
        step(&mut v, &mut d);
    }
    assert!(d.last_rad().abs() > 0.1, "mid-manoeuvre");
    let (mut v2, mut d2) = (v.clone(), PreviewDriver::new(PreviewDriverParams::default()).unwrap());
    d2.set_last_rad(d.last_rad()).unwrap();
    for _ in 0..300 {
        assert_eq!(step(&mut v, &mut d).to_bits(), step(&mut v2, &mut d2).to_bits());
    }
    assert!(d2.set_last_rad(f64::NAN).unwrap_err().to_string().contains("preview_driver.last_rad"));
    assert!(d2.set_last_rad(100.0).is_err());
    d2.reset();
    assert_eq!(d2.last_rad(), 0.0);
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let ok = PreviewDriverParams::default();
    assert!(ok.validate().is_ok());
    type Spoil = fn(&mut PreviewDriverParams);
    let cases: [(&str, Spoil); 9] = [
        ("preview_driver.preview_time_s", |p| p.preview_time_s = 0.0),
        ("preview_driver.preview_time_s", |p| p.preview_time_s = f64::NAN),
        ("preview_driver.min_preview_m", |p| p.min_preview_m = -1.0),
        ("preview_driver.feedforward_time_s", |p| p.feedforward_time_s = 3.0),
        ("preview_driver.yaw_rate_gain_s", |p| p.yaw_rate_gain_s = -0.1),
        ("preview_driver.offtracking_share", |p| p.offtracking_share = 1.5),
        ("preview_driver.trailer_rear_m", |p| p.trailer_rear_m = f64::INFINITY),
        ("preview_driver.max_steer_wheel_rad", |p| p.max_steer_wheel_rad = 20.0),
        ("preview_driver.max_rate_radps", |p| p.max_rate_radps = 0.0),
    ];
    for (key, spoil) in cases {
        let mut p = ok;
        spoil(&mut p);
        let e = PreviewDriver::new(p).unwrap_err().to_string();
        assert!(e.starts_with(key), "{key}: {e}");
    }
    let c = Curve::ramp();
    let roads: [(&str, Road); 8] = [
        ("road.radius_m", Road::Curve(Curve { radius_m: 5.0, ..c })),
        ("road.angle_rad", Road::Curve(Curve { angle_rad: 4.0, ..c })),
        ("road.angle_rad", Road::Curve(Curve { angle_rad: 0.0, ..c })),
        ("road.direction", Road::Curve(Curve { direction: 0.5, ..c })),
        ("road.entry_m", Road::Curve(Curve { entry_m: -1.0, ..c })),
        ("road.transition_m", Road::LaneChange(LaneChange { transition_m: 0.0, ..LaneChange::highway() })),
        ("road.lane_width_m", Road::LaneChange(LaneChange { lane_width_m: 1.0, ..LaneChange::highway() })),
        ("road.offset_m", Road::LaneChange(LaneChange { offset_m: f64::NAN, ..LaneChange::highway() })),
    ];
    for (key, road) in roads {
        let e = road.validate().unwrap_err().to_string();
        assert!(e.starts_with(key), "{key}: {e}");
        assert!(truck_core::RoadFollower::new(ok, road).is_err());
    }
    for road in [Road::Curve(c), Road::LaneChange(LaneChange::highway()), Road::Dlc(DlcTrack::heavy_vehicle(2.55))] {
        assert!(road.validate().is_ok());
    }
}

// ---- the table of the report (run with --ignored --nocapture) ----

#[test]
#[ignore]
fn print_the_driver_table() {
    println!("| km/h | driver | cones | peak LTR trailer | peak LTR tractor | max excursion [m] |");
    println!("|---|---|---|---|---|---|");
    for kmh in [60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 90.0] {
        for (name, m) in [
            ("preview", dlc_preview(kmh, PreviewDriverParams::default())),
            ("pure pursuit 0.7 s", dlc_pure_pursuit(kmh)),
        ] {
            println!(
                "| {kmh} | {name} | {} | {:.3} | {:.3} | {:+.3} |",
                m.cones, m.peak_ltr_trailer, m.peak_ltr_tractor, m.excursion_m
            );
        }
    }
    let lc = Road::LaneChange(LaneChange::highway());
    let cv = Road::Curve(Curve::ramp());
    for (name, road, kmh) in [("lane change 3.7 m / 50 m", lc, 80.0), ("curve R 150 m, 90 deg", cv, 60.0)] {
        let mut d = PreviewDriver::new(PreviewDriverParams::default()).unwrap();
        let m = drive(VehicleParams::paper(), &road, None, -30.0, kmh, &mut |v| d.steer_wheel_rad(v, &road));
        println!(
            "{name} at {kmh} km/h: tractor CG peak |lateral| {:.3} m, trailer rear centre {:.3} m, rear corners {:.3} m \
             (beyond the lane edge {:+.3} m), peak LTR {:.3} / {:.3}",
            m.peak_tractor_lateral_m,
            m.peak_trailer_rear_centre_m,
            m.peak_trailer_rear_lateral_m,
            m.trailer_rear_excursion_m,
            m.peak_ltr_trailer,
            m.peak_ltr_tractor
        );
    }
}
