//! Static stability margin (McGhee & Frank 1968).

use crate::leg::LEG_COUNT;
use crate::math;

/// Shortest horizontal distance (m) from `com_xy_m` to the edge of the support
/// polygon of the feet with `stance[i]` set, positive inside (statically
/// stable), negative outside. `None` with fewer than three stance feet.
pub fn stability_margin_m(
    feet_body_m: &[[f32; 3]; LEG_COUNT],
    stance: &[bool; LEG_COUNT],
    com_xy_m: [f32; 2],
) -> Option<f32> {
    let mut pts = [[0.0f32; 2]; LEG_COUNT];
    let mut n = 0;
    for (p, s) in feet_body_m.iter().zip(stance.iter()) {
        if *s && let Some(slot) = pts.get_mut(n) {
            *slot = [p[0], p[1]];
            n += 1;
        }
    }
    if n < 3 {
        return None;
    }
    let pts = &mut pts[..n];
    // Insertion sort by (x, y) for Andrew's monotone chain.
    for i in 1..pts.len() {
        let mut j = i;
        while j > 0 && (pts[j - 1][0], pts[j - 1][1]) > (pts[j][0], pts[j][1]) {
            pts.swap(j - 1, j);
            j -= 1;
        }
    }
    let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull = [[0.0f32; 2]; 2 * LEG_COUNT];
    let mut k = 0usize;
    for &p in pts.iter() {
        while k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
            k -= 1;
        }
        hull[k] = p;
        k += 1;
    }
    let lower = k + 1;
    for &p in pts.iter().rev().skip(1) {
        while k >= lower && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
            k -= 1;
        }
        hull[k] = p;
        k += 1;
    }
    let hull = &hull[..k.saturating_sub(1)]; // last point repeats the first
    let m = hull.len();
    let mut inside = m >= 3;
    let mut nearest = f32::INFINITY;
    for i in 0..m {
        let a = hull[i];
        let b = hull[(i + 1) % m];
        if cross(a, b, com_xy_m) < 0.0 {
            inside = false;
        }
        nearest = nearest.min(segment_distance(a, b, com_xy_m));
    }
    Some(if inside { nearest } else { -nearest })
}

fn segment_distance(a: [f32; 2], b: [f32; 2], p: [f32; 2]) -> f32 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    math::hypot(p[0] - (a[0] + t * ex), p[1] - (a[1] + t * ey))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The margin without a hull algorithm, in f64: outside the support
    /// polygon, the distance to the nearest segment between any two stance
    /// feet (the polygon's nearest edge is one of them, and every such
    /// segment lies inside it); inside, the distance to the nearest line
    /// through two feet with every foot on one side of it (the polygon's
    /// edges). Inside means inside some triangle of three feet.
    fn brute_force_margin(pts: &[[f64; 2]], c: [f64; 2]) -> f64 {
        let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
            (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
        };
        let dist =
            |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let seg = |a: [f64; 2], b: [f64; 2]| {
            // Nearest of the two ends, or the foot of the perpendicular if
            // it falls between them.
            let l = dist(a, b);
            let along = ((c[0] - a[0]) * (b[0] - a[0]) + (c[1] - a[1]) * (b[1] - a[1])) / l;
            let ends = dist(a, c).min(dist(b, c));
            if along > 0.0 && along < l {
                ends.min(cross(a, b, c).abs() / l)
            } else {
                ends
            }
        };
        let n = pts.len();
        let inside = (0..n).any(|i| {
            (0..n).any(|j| {
                (0..n).any(|k| {
                    let (a, b, d) = (pts[i], pts[j], pts[k]);
                    cross(a, b, d) > 0.0
                        && cross(a, b, c) > 0.0
                        && cross(b, d, c) > 0.0
                        && cross(d, a, c) > 0.0
                })
            })
        });
        let mut best = f64::INFINITY;
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (pts[i], pts[j]);
                if dist(a, b) == 0.0 {
                    continue;
                }
                if inside {
                    if (0..n).all(|k| cross(a, b, pts[k]) >= -1e-12) {
                        best = best.min(cross(a, b, c).abs() / dist(a, b));
                    }
                } else {
                    best = best.min(seg(a, b));
                }
            }
        }
        if inside { best } else { -best }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

        /// Against the brute force above: six feet anywhere in a 0.6 m square,
        /// any of them down (no margin with fewer than three), the centre of
        /// mass inside or outside their polygon.
        #[test]
        fn margin_matches_a_brute_force_reference(
            feet in proptest::array::uniform6(proptest::array::uniform2(-0.3f32..0.3)),
            mask in 0u8..64,
            com in proptest::array::uniform2(-0.4f32..0.4),
        ) {
            let stance: [bool; LEG_COUNT] = core::array::from_fn(|i| mask & (1 << i) != 0);
            let feet3: [[f32; 3]; LEG_COUNT] = core::array::from_fn(|i| [feet[i][0], feet[i][1], -0.1]);
            let mut pts = [[0.0f64; 2]; LEG_COUNT];
            let mut n = 0;
            for i in (0..LEG_COUNT).filter(|&i| stance[i]) {
                pts[n] = [f64::from(feet[i][0]), f64::from(feet[i][1])];
                n += 1;
            }
            if n < 3 {
                prop_assert_eq!(stability_margin_m(&feet3, &stance, com), None);
                return Ok(());
            }
            let want = brute_force_margin(&pts[..n], [f64::from(com[0]), f64::from(com[1])]);
            let got = stability_margin_m(&feet3, &stance, com).unwrap();
            prop_assert!((f64::from(got) - want).abs() < 1e-5, "margin {} vs brute force {}", got, want);
        }
    }

    #[test]
    fn margin_of_a_tilted_triangle() {
        // Feet at (0.2, 0.1), (-0.1, 0.3), (-0.2, -0.2); the centre of mass
        // at (0, 0.05) is inside, nearest the edge from (-0.2, -0.2) to
        // (0.2, 0.1), by hand: edge (0.4, 0.3) of length 0.5, offset
        // (0.2, 0.25), |cross| / length = (0.4 * 0.25 - 0.3 * 0.2) / 0.5
        // = 0.08 (the other two edges: 0.153 and 0.147).
        let mut feet = [[0.0f32; 3]; LEG_COUNT];
        feet[0] = [0.2, 0.1, 0.0];
        feet[2] = [-0.1, 0.3, 0.0];
        feet[4] = [-0.2, -0.2, 0.0];
        let stance = [true, false, true, false, true, false];
        let m = stability_margin_m(&feet, &stance, [0.0, 0.05]).unwrap();
        assert!((m - 0.08).abs() < 1e-6, "{m}");
        // Outside beyond the corner (0.2, 0.1): the distance to it, 0.5.
        let m = stability_margin_m(&feet, &stance, [0.5, 0.5]).unwrap();
        assert!((m + 0.5).abs() < 1e-6, "{m}");
    }

    #[test]
    fn three_feet_at_one_point_give_minus_the_distance_to_it() {
        let feet = [[0.1f32, 0.2, 0.0]; LEG_COUNT];
        let m = stability_margin_m(&feet, &[true; LEG_COUNT], [0.4, -0.2]).unwrap();
        assert!((m + 0.5).abs() < 1e-6, "{m}");
    }

    #[test]
    fn margin_of_a_square_and_outside_points() {
        let feet = [
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
        ];
        let stance = [true, true, true, true, true, false];
        assert!((stability_margin_m(&feet, &stance, [0.0, 0.0]).unwrap() - 1.0).abs() < 1e-6);
        assert!((stability_margin_m(&feet, &stance, [0.5, 0.0]).unwrap() - 0.5).abs() < 1e-6);
        assert!((stability_margin_m(&feet, &stance, [3.0, 0.0]).unwrap() + 2.0).abs() < 1e-6);
        assert_eq!(
            stability_margin_m(&feet, &[true, true, false, false, false, false], [0.0, 0.0]),
            None
        );
        // Collinear support: never stable.
        let line = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
        ];
        assert!(
            stability_margin_m(&line, &[true, true, true, false, false, false], [1.0, 0.0])
                .unwrap()
                <= 0.0
        );
    }
}
