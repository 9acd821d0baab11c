//! All f32 maths of the crate, in one place.
//!
//! Why our own polynomials rather than `micromath`: micromath's `sin`,
//! `atan2` and `acos` have errors near 2e-3 rad, which at a 0.2 m leg is a
//! 0.4 mm foot error, four times the inverse-kinematics budget. Why not
//! `libm`: it works in f64 internally and costs about 7 KB of flash on a
//! Cortex-M4. The functions below are short range-reduced Taylor/Newton
//! forms; their error bounds against std are tested in this file (absolute
//! error below 2e-6 for the trigonometric functions on |x| <= 1e4 and
//! relative error below 2e-7 for `sqrt`).
//!
//! Under `cargo test` inherent methods such as `x.sqrt()` silently resolve to
//! std; nothing in this crate calls them: every call goes through here.

use core::f32::consts::{FRAC_PI_2, FRAC_PI_6, PI};

/// Tau (2π), one full turn in radians.
pub const TAU: f32 = 2.0 * PI;

// pi/2 split in three parts (Cody-Waite, Cephes' constants doubled): the
// first two have few mantissa bits, so k * part is exact for |k| < 2^13.
const PIO2_1: f32 = 1.570_312_5;
const PIO2_2: f32 = 4.837_513e-4;
const PIO2_3: f32 = 7.549_79e-8;
const TAN_PI_12: f32 = 0.267_949_2;
const SQRT_3: f32 = 1.732_050_8;

/// Absolute value (sign bit cleared).
#[inline]
pub fn abs(x: f32) -> f32 {
    f32::from_bits(x.to_bits() & 0x7fff_ffff)
}

/// Largest integer not above `x`; valid for |x| < 2^31 (phases, counts).
#[inline]
pub fn floor(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x { t - 1.0 } else { t }
}

/// `x` wrapped into `[0, 1)`: the phase of a cycle.
#[inline]
pub fn wrap01(x: f32) -> f32 {
    let w = x - floor(x);
    // x slightly below an integer can round up to exactly 1.0.
    if w >= 1.0 { 0.0 } else { w }
}

/// `x` wrapped into `[-0.5, 0.5)`: the shortest signed difference of phases.
#[inline]
pub fn wrap_half(x: f32) -> f32 {
    wrap01(x + 0.5) - 0.5
}

/// Angle wrapped into `[-π, π)`.
#[inline]
pub fn wrap_angle(x_rad: f32) -> f32 {
    wrap_half(x_rad / TAU) * TAU
}

/// Square root; NaN for negative input.
pub fn sqrt(x: f32) -> f32 {
    if x.is_nan() || x < 0.0 {
        return f32::NAN;
    }
    if x == 0.0 {
        return 0.0;
    }
    if x == f32::INFINITY {
        return x;
    }
    // Reciprocal square root: bit-level guess (within 3.5 %) and three
    // division-free Newton steps, then one Newton step on the root itself
    // to round it well. Divisions cost ten times a multiply on small cores.
    let half = 0.5 * x;
    let mut y = f32::from_bits(0x5f37_5a86 - (x.to_bits() >> 1));
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    let r = x * y;
    // r + (x - r²)·y/2: Newton for sqrt with the reciprocal already known.
    r + (x - r * r) * (0.5 * y)
}

/// Euclidean length of (x, y).
#[inline]
pub fn hypot(x: f32, y: f32) -> f32 {
    sqrt(x * x + y * y)
}

/// Reduces x to r in [-π/4, π/4] with x = k·π/2 + r; returns (k mod 4, r).
#[inline]
fn reduce(x: f32) -> (u32, f32) {
    let q = x * (2.0 / PI);
    let k = floor(q + 0.5);
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    ((k as i32 & 3) as u32, r)
}

#[inline]
fn sin_poly(r: f32) -> f32 {
    let r2 = r * r;
    // Taylor to r⁷: the next term, r⁹/9! at π/4, is 3e-7.
    r + r * r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0)))
}

#[inline]
fn cos_poly(r: f32) -> f32 {
    let r2 = r * r;
    1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0))))
}

/// Sine and cosine of `x_rad` together (one range reduction).
pub fn sin_cos(x_rad: f32) -> (f32, f32) {
    if !x_rad.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let (k, r) = reduce(x_rad);
    let (s, c) = (sin_poly(r), cos_poly(r));
    match k {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Sine and cosine of `x_cycles` full turns (angle 2π·x); the reduction is
/// exact in turns, so phases need no π at all.
pub fn sin_cos_cycles(x_cycles: f32) -> (f32, f32) {
    if !x_cycles.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let q = x_cycles * 4.0;
    let k = floor(q + 0.5);
    // x - k/4 is exact for |x| < 2^21; r in [-π/4, π/4].
    let r = (x_cycles - k * 0.25) * TAU;
    let (s, c) = (sin_poly(r), cos_poly(r));
    match (k as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Sine of an angle in radians.
#[inline]
pub fn sin(x_rad: f32) -> f32 {
    sin_cos(x_rad).0
}

/// Cosine of an angle in radians.
#[inline]
pub fn cos(x_rad: f32) -> f32 {
    sin_cos(x_rad).1
}

/// Arctangent on [0, 1] (argument reduced by π/6 above tan(π/12)).
#[inline]
fn atan_unit(t: f32) -> f32 {
    let (t, offset) = if t > TAN_PI_12 {
        // atan(t) = π/6 + atan((√3·t - 1) / (t + √3)), |argument| <= tan(π/12).
        ((SQRT_3 * t - 1.0) / (t + SQRT_3), FRAC_PI_6)
    } else {
        (t, 0.0)
    };
    let t2 = t * t;
    offset + t * (1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0)))))
}

/// Arctangent, result in (-π/2, π/2).
pub fn atan(x: f32) -> f32 {
    atan2(x, 1.0)
}

/// Four-quadrant arctangent of y/x, result in [-π, π]; `atan2(0, 0)` is 0.
pub fn atan2(y: f32, x: f32) -> f32 {
    if x.is_nan() || y.is_nan() {
        return f32::NAN;
    }
    let (ax, ay) = (abs(x), abs(y));
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    if ax == f32::INFINITY || ay == f32::INFINITY {
        // Only the ratio's limit matters; keep the polynomial finite.
        let (ix, iy) = (
            if ax == f32::INFINITY {
                1.0f32.copysign(x)
            } else {
                0.0
            },
            if ay == f32::INFINITY {
                1.0f32.copysign(y)
            } else {
                0.0
            },
        );
        return atan2(iy, ix);
    }
    // One division: the smaller over the larger magnitude, in [0, 1].
    let a = if ay > ax {
        FRAC_PI_2 - atan_unit(ax / ay)
    } else {
        atan_unit(ay / ax)
    };
    let a = if x < 0.0 { PI - a } else { a };
    if y < 0.0 { -a } else { a }
}

/// Arccosine for c in [-1, 1] (NaN outside), result in [0, π].
pub fn acos(c: f32) -> f32 {
    if !(-1.0..=1.0).contains(&c) {
        return f32::NAN;
    }
    // (1 - c)(1 + c) instead of 1 - c² keeps precision near |c| = 1.
    atan2(sqrt((1.0 - c) * (1.0 + c)), c)
}

/// Linear interpolation from `a` to `b` by `t`.
#[inline]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn grid(lo: f32, hi: f32, n: usize) -> impl Iterator<Item = f32> {
        (0..=n).map(move |i| lo + (hi - lo) * (i as f32) / (n as f32))
    }

    #[test]
    fn sin_cos_within_2e_6_of_std() {
        let mut worst = 0.0f64;
        for x in grid(-1.0e4, 1.0e4, 400_000).chain(grid(-7.0, 7.0, 100_000)) {
            let (s, c) = sin_cos(x);
            let xd = x as f64;
            worst = worst
                .max((s as f64 - xd.sin()).abs())
                .max((c as f64 - xd.cos()).abs());
        }
        assert!(worst < 2e-6, "worst sin/cos error {worst}");
    }

    /// `sin` and `cos` alone (the public API a robot's code calls) are
    /// the two halves of `sin_cos`, in that order.
    #[test]
    fn sin_and_cos_within_2e_6_of_std() {
        for x in grid(-7.0, 7.0, 10_000) {
            let xd = x as f64;
            assert!((sin(x) as f64 - xd.sin()).abs() < 2e-6, "sin({x})");
            assert!((cos(x) as f64 - xd.cos()).abs() < 2e-6, "cos({x})");
        }
    }

    #[test]
    fn sin_cos_cycles_within_2e_6_of_std() {
        let mut worst = 0.0f64;
        for x in grid(-100.0, 100.0, 400_000).chain(grid(-2.0, 2.0, 100_000)) {
            let (s, c) = sin_cos_cycles(x);
            let a = x as f64 * 2.0 * std::f64::consts::PI;
            worst = worst
                .max((s as f64 - a.sin()).abs())
                .max((c as f64 - a.cos()).abs());
        }
        assert!(worst < 2e-6, "worst sin/cos (cycles) error {worst}");
        assert!(sin_cos_cycles(f32::NAN).0.is_nan());
    }

    #[test]
    fn atan2_within_2e_6_of_std() {
        let mut worst = 0.0f64;
        for y in grid(-3.0, 3.0, 600) {
            for x in grid(-3.0, 3.0, 601) {
                let e = (atan2(y, x) as f64 - (y as f64).atan2(x as f64)).abs();
                // -π and π are the same angle.
                let e = e.min((e - 2.0 * std::f64::consts::PI).abs());
                worst = worst.max(e);
            }
        }
        assert!(worst < 2e-6, "worst atan2 error {worst}");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert!(atan2(f32::NAN, 1.0).is_nan());
        // NaN beside an infinity is NaN too, not the infinity's limit.
        assert!(atan2(f32::NAN, f32::INFINITY).is_nan());
        assert!(atan2(f32::INFINITY, f32::NAN).is_nan());
        // Infinities: the limits of the ratio, as std (IEEE 754) gives them.
        let inf = f32::INFINITY;
        for (y, x) in [
            (inf, 1.0),
            (1.0, inf),
            (inf, inf),
            (-inf, -inf),
            (1.0, -inf),
            (-inf, 2.0),
            (inf, -inf),
        ] {
            let want = (y as f64).atan2(x as f64);
            assert!(
                (atan2(y, x) as f64 - want).abs() < 2e-6,
                "atan2({y}, {x}) = {} against {want}",
                atan2(y, x)
            );
        }
    }

    /// `atan` within 2e-6 of std on [-50, 50], and π/2 at infinity.
    #[test]
    fn atan_within_2e_6_of_std() {
        for x in grid(-50.0, 50.0, 20_000) {
            assert!(
                (atan(x) as f64 - (x as f64).atan()).abs() < 2e-6,
                "atan({x})"
            );
        }
        assert!((atan(f32::INFINITY) - FRAC_PI_2).abs() < 1e-6);
    }

    #[test]
    fn acos_within_2e_6_of_std() {
        let mut worst = 0.0f64;
        for c in grid(-1.0, 1.0, 200_000) {
            worst = worst.max((acos(c) as f64 - (c as f64).acos()).abs());
        }
        // Near |c| = 1 the f32 input itself carries 6e-8, i.e. 3.5e-4 rad of
        // acos; the bound is against the f64 acos of the same f32 input.
        assert!(worst < 2e-6, "worst acos error {worst}");
        assert!(acos(1.5).is_nan());
        assert!(acos(f32::NAN).is_nan());
    }

    #[test]
    fn sqrt_within_2e_7_relative_of_std() {
        let mut worst = 0.0f64;
        for i in 0..200_000 {
            let x = 1e-12f32 * 1.0002f32.powi(i);
            let e = ((sqrt(x) as f64 - (x as f64).sqrt()) / (x as f64).sqrt()).abs();
            worst = worst.max(e);
        }
        assert!(worst < 2e-7, "worst sqrt relative error {worst}");
        assert_eq!(sqrt(0.0), 0.0);
        assert!(sqrt(-1.0).is_nan());
        assert!(sqrt(f32::NAN).is_nan());
        assert_eq!(sqrt(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn wraps_and_floor() {
        assert_eq!(wrap01(1.25), 0.25);
        assert_eq!(wrap01(-0.25), 0.75);
        assert_eq!(wrap01(-1e-9), 0.0);
        assert_eq!(wrap_half(0.75), -0.25);
        assert_eq!(floor(-1.5), -2.0);
        assert_eq!(floor(2.0), 2.0);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-6);
        assert_eq!(abs(-2.5), 2.5);
        assert!(!sin(f32::INFINITY).is_finite());
    }
}
