//! sin and cos together, in pure Rust, for the yaw angles of the hot path.
//!
//! Why not `f64::sin_cos`: it calls the platform libm, which was 12 % of a step's time here, and
//! glibc picks a different code path (FMA or not) per CPU, so results could differ between
//! machines. This is fdlibm's kernel (the polynomials of `__kernel_sin` / `__kernel_cos`, error
//! below 1 ulp on [-pi/4, pi/4]) behind a three-part Cody-Waite reduction by pi/2, exact for
//! |x| < 2^19 pi/2 (~8e5 rad); beyond that it falls back to the standard library.
//! It is odd/even exactly (sin(-x) == -sin(x)), which the mirror-symmetry test needs.

// fdlibm's constants digit for digit as published, not rounded to what an f64 shows
#![allow(clippy::excessive_precision)]

const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0; // first 33 bits of pi/2
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11; // next 33 bits
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21; // next 33 bits
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Yaw angles of a manoeuvre are mostly small. Below 0.7 (< pi/4, so x 2/pi < 0.45) the
    // reduction gives n = +0 and r = x exactly: skipping it returns the same bits, cheaper
    // (`fast_path_is_the_reduced_path` checks).
    if x.abs() < 0.7 {
        return kernel(x);
    }
    reduced(x)
}

/// The reduction by pi/2 and the quadrant's signs around [`kernel`].
#[inline(always)]
fn reduced(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= 8.0e5 {
        return x.sin_cos();
    }
    // round to nearest (ties to even) without a libm call: adding 1.5 * 2^52 leaves no fraction bits
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let n = (x * INV_PIO2 + SHIFT) - SHIFT;
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    let (s, c) = kernel(r);
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// fdlibm's sin and cos polynomials for |r| <= pi/4.
#[inline(always)]
fn kernel(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::{reduced, sin_cos};

    #[test]
    fn fast_path_is_the_reduced_path() {
        let mut x = -0.7;
        while x < 0.7 {
            let (a, b) = (sin_cos(x), reduced(x));
            assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "x = {x}");
            x += 1.1e-5;
        }
        for x in [0.0, -0.0, 1e-300, -1e-300, 0.699_999_999_999_999_9, -0.699_999_999_999_999_9] {
            let (a, b) = (sin_cos(x), reduced(x));
            assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "x = {x}");
        }
    }

    #[test]
    fn agrees_with_std_to_an_ulp_or_two() {
        let mut worst = 0.0f64;
        let mut x = -200.0;
        while x < 200.0 {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            x += 0.001_234_567;
        }
        assert!(worst < 4.0 * f64::EPSILON, "worst error {worst:e}");
        assert_eq!(sin_cos(1e7), 1e7f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    #[test]
    fn exactly_odd_and_even() {
        let mut x = 0.0;
        while x < 50.0 {
            let (s, c) = sin_cos(x);
            let (sm, cm) = sin_cos(-x);
            // value equality (0.0 == -0.0): the sign of a zero does not reach the physics
            assert_eq!(s, -sm);
            assert_eq!(c, cm);
            x += 0.0137;
        }
    }
}
