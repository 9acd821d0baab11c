//! Foot trajectories: swing curves with smooth lift-off and touch-down.
//!
//! Stance needs no curve: a stance foot moves with the ground in a straight
//! line (see `engine`). Swing blends from the lift-off point to the
//! touch-down target with the quintic `10u³ - 15u⁴ + 6u⁵`, whose velocity and
//! acceleration vanish at both ends, and adds a lift `64 u³ (1 - u)³`, which
//! peaks at `u = 1/2` and leaves and meets the ground with zero vertical
//! velocity. Polynomials only: no trigonometry per tick.

/// Quintic smooth step on [0, 1] (input clamped).
#[inline]
pub fn smooth_step(u: f32) -> f32 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

/// Lift profile on [0, 1]: 0 at the ends, 1 at the middle (input clamped).
#[inline]
pub fn lift_profile(u: f32) -> f32 {
    let u = u.clamp(0.0, 1.0);
    let v = u * (1.0 - u);
    64.0 * v * v * v
}

/// Swing foot position at progress `u` in [0, 1] from `start` to `target`
/// (body frame, m), lifted by up to `lift_m` above the straight line.
pub fn swing_point(start: [f32; 3], target: [f32; 3], lift_m: f32, u: f32) -> [f32; 3] {
    let s = smooth_step(u);
    [
        start[0] + (target[0] - start[0]) * s,
        start[1] + (target[1] - start[1]) * s,
        start[2] + (target[2] - start[2]) * s + lift_m * lift_profile(u),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swing_starts_and_ends_on_its_points_and_peaks_at_the_lift_height() {
        let a = [0.1, 0.2, -0.09];
        let b = [0.15, 0.2, -0.09];
        assert_eq!(swing_point(a, b, 0.04, 0.0), a);
        let end = swing_point(a, b, 0.04, 1.0);
        assert!(end.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() < 1e-7));
        let mid = swing_point(a, b, 0.04, 0.5);
        assert!((mid[2] - (-0.09 + 0.04)).abs() < 1e-6);
    }

    #[test]
    fn lift_off_and_touch_down_are_smooth() {
        // Finite-difference velocity near the ends tends to zero.
        let h = 1e-3;
        for u in [0.0f32, 1.0 - h] {
            let dz = (lift_profile(u + h) - lift_profile(u)) / h;
            let dx = (smooth_step(u + h) - smooth_step(u)) / h;
            assert!(dz.abs() < 1e-3 && dx.abs() < 1e-3, "u {u}: dz {dz} dx {dx}");
        }
        // Monotone horizontal progress.
        let mut last = 0.0;
        for i in 0..=100 {
            let s = smooth_step(i as f32 / 100.0);
            assert!(s >= last);
            last = s;
        }
    }
}
