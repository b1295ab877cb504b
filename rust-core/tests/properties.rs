//! Property tests of the two force laws, the Dugoff tire (`tire::dugoff`) and the virtual Dugoff
//! hitch (`dynamics::hitch_force`, also through `Model::eval` on two-body states): the friction
//! bound |F| <= mu F_z, continuity in the slips (a Lipschitz bound derived below, which a jump
//! anywhere, e.g. at the branch switch lambda = 1, would break), the sign conventions and exact
//! mirror symmetry.

use proptest::prelude::*;
use truck_core::dynamics::{hitch_force, hitch_slips, ix, Frozen, Model, Stage, State, N_STATE};
use truck_core::loads::{quasi_static_loads, LoadDrivers};
use truck_core::tire::dugoff;
use truck_core::VehicleParams;

/// A slip value: mostly moderate, sometimes tiny (down to 1e-200) or exactly 0.
fn slip(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -max..max,
        1 => (-200.0f64..-3.0).prop_map(|e| 10f64.powf(e)),
        1 => (-200.0f64..-3.0).prop_map(|e| -(10f64.powf(e))),
        1 => Just(0.0),
    ]
}

/// Tire constants (C_sigma, C_alpha, mu, F_z) in and around the paper's ranges.
fn tire() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (1e4f64..1e6, 1e4f64..1e6, 0.05f64..2.0, 1.0f64..2e5)
}

/// Lipschitz constant of the Dugoff force in the slips, for |dF| <= L (|d sigma| + |d tan a|).
///
/// Linear branch (lambda >= 1): F = (C_s s, -C_a t) / (1 + s), and there 1 + s >= m0 =
/// min(1/2, C_s / cap) (it needs cap (1 + s) >= 2 C_s |s|), so |dFx/ds| <= C_s / m0^2,
/// |dFy/dt| <= C_a / m0 and |dFy/ds| = C_a |t| / (1 + s)^2 <= cap / (2 m0) (C_a |t| <= S <= cap (1 + s) / 2).
/// Saturated branch: F = k^ M with k = (C_s s, C_a t), S = |k|, M = cap (2 - lambda) / 2, and
/// cap / S <= q = max(4, 2 cap / C_s) there (S > cap (1 + s) / 2 > cap / 4 for s >= -1/2,
/// S >= C_s / 2 below); the direction changes by <= |dk| / S and lambda by <= cap/(2S) |ds| + |dk| / S,
/// so |dF| <= q (1.5 C + cap / 4)(|ds| + |dt|) with C = max(C_s, C_a).
fn dugoff_lipschitz(cs: f64, ca: f64, cap: f64) -> f64 {
    let m0 = (0.5f64).min(cs / cap);
    let lin = cs / (m0 * m0) + ca / m0 + cap / (2.0 * m0);
    let q = (4.0f64).max(2.0 * cap / cs);
    let sat = q * (1.5 * cs.max(ca) + cap / 4.0);
    lin.max(sat)
}

fn norm(f: (f64, f64)) -> f64 {
    f.0.hypot(f.1)
}

fn tf(cs: f64, ca: f64, mu: f64, fz: f64, s: f64, t: f64) -> (f64, f64) {
    let f = dugoff(cs, ca, mu, fz, s, t);
    (f.fx_n, f.fy_n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn tire_force_never_exceeds_the_friction_limit((cs, ca, mu, fz) in tire(), s in slip(5.0), t in slip(5.0)) {
        let f = tf(cs, ca, mu, fz, s, t);
        prop_assert!(f.0.is_finite() && f.1.is_finite(), "{f:?}");
        prop_assert!(norm(f) <= mu * fz * (1.0 + 1e-12), "|F| = {} > mu Fz = {}", norm(f), mu * fz);
    }

    #[test]
    fn no_load_gives_no_force((cs, ca, mu, _fz) in tire(), fz in -1e5f64..=0.0, s in slip(5.0), t in slip(5.0)) {
        prop_assert_eq!(tf(cs, ca, mu, fz, s, t), (0.0, 0.0));
    }

    #[test]
    fn tire_force_follows_the_sign_conventions((cs, ca, mu, fz) in tire(), s in slip(5.0), t in slip(5.0)) {
        // driving slip (wheel faster than the ground) pushes forward, braking slip backward;
        // the lateral force opposes the contact's sliding; no slip, no force
        let (fx, fy) = tf(cs, ca, mu, fz, s, t);
        if s == 0.0 { prop_assert_eq!(fx, 0.0); } else { prop_assert_eq!(fx.signum(), s.signum(), "fx {} at s {}", fx, s); prop_assert!(fx != 0.0); }
        if t == 0.0 { prop_assert_eq!(fy, 0.0); } else { prop_assert_eq!(fy.signum(), -t.signum(), "fy {} at t {}", fy, t); prop_assert!(fy != 0.0); }
    }

    #[test]
    fn tire_mirror_flips_the_lateral_force_exactly((cs, ca, mu, fz) in tire(), s in slip(5.0), t in slip(5.0)) {
        let (fx, fy) = tf(cs, ca, mu, fz, s, t);
        let (mx, my) = tf(cs, ca, mu, fz, s, -t);
        prop_assert_eq!(mx.to_bits(), fx.to_bits());
        prop_assert!(my == -fy, "{} vs {}", my, -fy);
    }

    #[test]
    fn tire_force_is_continuous_in_the_slips(
        (cs, ca, mu, fz) in tire(),
        s in -3.0f64..3.0,
        t in -3.0f64..3.0,
        ds in -1.0f64..1.0,
        dt in -1.0f64..1.0,
        h in (-9.0f64..-3.0).prop_map(|e| 10f64.powf(e)),
    ) {
        let cap = mu * fz;
        let a = tf(cs, ca, mu, fz, s, t);
        let b = tf(cs, ca, mu, fz, s + h * ds, t + h * dt);
        let step = h * (ds.abs() + dt.abs());
        let bound = dugoff_lipschitz(cs, ca, cap) * step + 1e-9 * cap;
        let d = norm((a.0 - b.0, a.1 - b.1));
        prop_assert!(d <= bound, "|dF| = {} > {} (L = {})", d, bound, dugoff_lipschitz(cs, ca, cap));
    }

    #[test]
    fn tire_force_is_continuous_across_the_branch_switch((cs, ca, mu, fz) in tire(), w in -0.99f64..0.99, rel in 1e-12f64..1e-6) {
        // on lambda = 1: S = cap (1 + s) / 2, i.e. C_a |t| = sqrt((cap (1 + s) / 2)^2 - (C_s s)^2),
        // which exists for -cap / (2 C_s + cap) < s < cap / (2 C_s - cap): take s = w x that limit
        let cap = mu * fz;
        let s = if w < 0.0 {
            w * cap / (2.0 * cs + cap)
        } else if 2.0 * cs > cap {
            w * (cap / (2.0 * cs - cap)).min(2.0)
        } else {
            w * 2.0
        };
        let half = cap * (1.0 + s) / 2.0;
        let k2 = half * half - (cs * s) * (cs * s);
        prop_assert!(k2 > 0.0);
        let t0 = k2.sqrt() / ca;
        let a = tf(cs, ca, mu, fz, s, t0 * (1.0 - rel));
        let b = tf(cs, ca, mu, fz, s, t0 * (1.0 + rel));
        let bound = dugoff_lipschitz(cs, ca, cap) * 2.0 * rel * t0 + 1e-9 * cap;
        prop_assert!(norm((a.0 - b.0, a.1 - b.1)) <= bound, "{:?} {:?} (bound {})", a, b, bound);
    }
}

/// Hitch constants (C_sigma_h, C_alpha_h, capacity) around the paper's 2e6, 4e5 and 2.75 MN.
fn hitch() -> impl Strategy<Value = (f64, f64, f64)> {
    (1e4f64..1e8, 1e4f64..1e8, prop_oneof![9 => 1.0f64..1e7, 1 => Just(0.0)])
}

fn hf(cx: f64, cy: f64, cap: f64, s: [f64; 2]) -> [f64; 2] {
    hitch_force(cx, cy, cap, s)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn hitch_force_never_exceeds_its_capacity((cx, cy, cap) in hitch(), sx in slip(100.0), sy in slip(100.0)) {
        let f = hf(cx, cy, cap, [sx, sy]);
        prop_assert!(f[0].is_finite() && f[1].is_finite());
        prop_assert!(f[0].hypot(f[1]) <= cap * (1.0 + 1e-12), "|F| = {} > {}", f[0].hypot(f[1]), cap);
    }

    #[test]
    fn hitch_force_opposes_the_slip((cx, cy, cap) in hitch(), sx in slip(100.0), sy in slip(100.0)) {
        let f = hf(cx, cy, cap, [sx, sy]);
        for (fk, sk) in [(f[0], sx), (f[1], sy)] {
            if sk == 0.0 || cap == 0.0 {
                prop_assert_eq!(fk, 0.0);
            } else {
                prop_assert_eq!(fk.signum(), -sk.signum(), "F {:?} at slip {:?}", f, (sx, sy));
            }
        }
    }

    #[test]
    fn hitch_mirror_flips_the_lateral_force_exactly((cx, cy, cap) in hitch(), sx in slip(100.0), sy in slip(100.0)) {
        let f = hf(cx, cy, cap, [sx, sy]);
        let m = hf(cx, cy, cap, [sx, -sy]);
        prop_assert_eq!(m[0].to_bits(), f[0].to_bits());
        prop_assert!(m[1] == -f[1]);
    }

    #[test]
    fn hitch_force_is_continuous_in_the_slips(
        (cx, cy, cap) in hitch(),
        sx in -1.0f64..1.0,
        sy in -1.0f64..1.0,
        dx in -1.0f64..1.0,
        dy in -1.0f64..1.0,
        h in (-10.0f64..-3.0).prop_map(|e| 10f64.powf(e)),
    ) {
        // F = -k (linear, Lipschitz 1 in k) or -k^ (cap - cap^2 / 4S) with S >= cap / 2
        // (magnitude slope cap^2 / 4S^2 <= 1, direction change <= (cap / S) |dk| <= 2 |dk|):
        // |dF| <= 3 |dk| <= 3 max(C) (|ds_x| + |ds_y|)
        let a = hf(cx, cy, cap, [sx, sy]);
        let b = hf(cx, cy, cap, [sx + h * dx, sy + h * dy]);
        let bound = 3.0 * cx.max(cy) * h * (dx.abs() + dy.abs()) + 1e-9 * cap;
        let d = (a[0] - b[0]).hypot(a[1] - b[1]);
        prop_assert!(d <= bound, "|dF| = {} > {}", d, bound);
    }

    #[test]
    fn hitch_force_is_continuous_across_its_saturation((cx, cy, _) in hitch(), cap in 1.0f64..1e7, ang in 0.0f64..std::f64::consts::TAU, rel in 1e-12f64..1e-6) {
        // S = cap / 2 along the direction ang
        let (sa, ca) = ang.sin_cos();
        let s0 = [0.5 * cap * ca / cx, 0.5 * cap * sa / cy];
        let a = hf(cx, cy, cap, [s0[0] * (1.0 - rel), s0[1] * (1.0 - rel)]);
        let b = hf(cx, cy, cap, [s0[0] * (1.0 + rel), s0[1] * (1.0 + rel)]);
        let bound = 3.0 * cap * rel + 1e-9 * cap;
        prop_assert!((a[0] - b[0]).hypot(a[1] - b[1]) <= bound, "{:?} {:?}", a, b);
    }
}

/// A two-body state at `speed`, both units heading `psi`, the kingpin displaced by `dp` from the
/// fifth wheel and moving relative to it at `dv` (tractor axes).
fn two_body(m: &Model, speed: f64, psi: f64, dp: [f64; 2], dv: [f64; 2]) -> State {
    let mut y = m.straight_state(speed);
    let (s, c) = psi.sin_cos();
    // rotate the straight layout (tractor CG at the origin) by psi
    let (x2, y2) = (y[ix::X2], y[ix::Y2]);
    y[ix::X2] = c * x2 - s * y2 + c * dp[0] - s * dp[1];
    y[ix::Y2] = s * x2 + c * y2 + s * dp[0] + c * dp[1];
    y[ix::PSI1] = psi;
    y[ix::PSI2] = psi;
    // same heading, so tractor axes = trailer axes: the relative velocity adds to the trailer's
    y[ix::U2] += dv[0];
    y[ix::V2] += dv[1];
    y
}

fn frozen(m: &Model, cap: f64) -> Frozen {
    let loads = quasi_static_loads(&m.params, &LoadDrivers::default());
    Frozen { cos_delta: 1.0, sin_delta: 0.0, tire_fz_n: loads.wheel_fz_n, hitch_capacity_n: cap, ..Default::default() }
}

fn eval(m: &Model, fr: &Frozen, y: &State) -> Stage {
    let mut dy = [0.0; N_STATE];
    let mut st = Stage::default();
    m.eval(fr, y, &mut dy, &mut st);
    st
}

fn mirror(y: &State) -> State {
    let mut m = *y;
    for k in [ix::V1, ix::R1, ix::V2, ix::R2, ix::Y1, ix::PSI1, ix::Y2, ix::PSI2] {
        m[k] = -m[k];
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn hitch_law_in_the_model_bounds_opposes_and_mirrors(
        speed in 0.0f64..40.0,
        psi in -3.0f64..3.0,
        dpx in -0.2f64..0.2,
        dpy in -0.2f64..0.2,
        dvx in -3.0f64..3.0,
        dvy in -3.0f64..3.0,
        cap in prop_oneof![1e4f64..3e6, Just(2.75e6)],
    ) {
        let m = Model::new(VehicleParams::paper());
        let fr = frozen(&m, cap);
        let y = two_body(&m, speed, psi, [dpx, dpy], [dvx, dvy]);
        let st = eval(&m, &fr, &y);
        let [hx, hy] = st.hitch_tractor_frame_n;
        // the model measures the offset we built (to rounding of the world-frame round trip)
        prop_assert!((st.kingpin_offset_m[0] - dpx).abs() < 1e-9 && (st.kingpin_offset_m[1] - dpy).abs() < 1e-9);
        prop_assert!(hx.hypot(hy) <= cap * (1.0 + 1e-12));
        // the force is the law of the measured slips (the factored function is what the model uses)
        let h = &m.params.hitch;
        let inv_vh = 1.0 / speed.max(h.min_speed_mps);
        let slip = hitch_slips(st.kingpin_offset_m, [dvx, dvy], inv_vh, 1.0 / h.relaxation_length_m);
        let want = hitch_force(h.longitudinal_stiffness_n, h.lateral_stiffness_n, cap, slip);
        prop_assert!((hx - want[0]).abs() <= 1e-6 * cap && (hy - want[1]).abs() <= 1e-6 * cap, "{:?} vs {:?}", (hx, hy), want);
        // in trailer axes the same force (the units share a heading here)
        let [tx, ty] = st.hitch_trailer_frame_n;
        prop_assert!((tx.hypot(ty) - hx.hypot(hy)).abs() <= 1e-9 * cap);
        // mirror: the mirrored two-body state gets exactly the mirrored force
        let ms = eval(&m, &fr, &mirror(&y));
        prop_assert_eq!(ms.hitch_tractor_frame_n[0].to_bits(), hx.to_bits());
        prop_assert!(ms.hitch_tractor_frame_n[1] == -hy);
    }

    #[test]
    fn the_hitch_pulls_a_displaced_kingpin_back(
        speed in 0.0f64..40.0,
        psi in -3.0f64..3.0,
        dpx in -0.2f64..0.2,
        dpy in -0.2f64..0.2,
    ) {
        // no relative velocity: the force on the trailer points against the offset
        prop_assume!(dpx.abs() > 1e-6 && dpy.abs() > 1e-6);
        let m = Model::new(VehicleParams::paper());
        let st = eval(&m, &frozen(&m, 2.75e6), &two_body(&m, speed, psi, [dpx, dpy], [0.0, 0.0]));
        let [hx, hy] = st.hitch_tractor_frame_n;
        prop_assert!(hx * dpx < 0.0 && hy * dpy < 0.0, "F {:?} at dp {:?}", (hx, hy), (dpx, dpy));
    }
}
