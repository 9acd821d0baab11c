//! The paper's angle convention (Fig. 11) and the geometry of one iteration.
//!
//! Robot-relative, in degrees, wrapped to (-180, 180]: a strike from directly
//! behind the robot (the "south" when it faces north) is 0 deg, from its
//! right +90 deg; a pivot toward the right ("east") is +90 deg. The world
//! frame is ROS's: x, y in metres, heading in radians counter-clockwise
//! from +x, so a positive (rightward) pivot lowers the heading.

use crate::error::{SnnError, finite};

/// A planar pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// x in metres.
    pub x_m: f64,
    /// y in metres.
    pub y_m: f64,
    /// Heading in radians, counter-clockwise from +x.
    pub heading_rad: f64,
}

impl Pose2 {
    /// A pose from its parts.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
        }
    }

    /// Position as `[x, y]` in metres.
    pub fn position_m(&self) -> [f64; 2] {
        [self.x_m, self.y_m]
    }

    /// Checks that every field is finite.
    pub fn validate(&self) -> Result<(), SnnError> {
        finite("pose x_m", self.x_m)?;
        finite("pose y_m", self.y_m)?;
        finite("pose heading_rad", self.heading_rad)?;
        Ok(())
    }
}

/// Wraps an angle to (-180, 180] degrees.
pub fn wrap_deg(angle_deg: f64) -> f64 {
    let r = angle_deg.rem_euclid(360.0);
    if r > 180.0 { r - 360.0 } else { r }
}

/// Wraps an angle to (-pi, pi] radians.
pub fn wrap_rad(angle_rad: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let r = angle_rad.rem_euclid(tau);
    if r > std::f64::consts::PI { r - tau } else { r }
}

/// The strike angle of a toad at `toad_xy_m` as seen from `robot`, in the
/// paper's convention (behind = 0, right = +90, in front = 180).
pub fn stimulus_angle_deg(robot: Pose2, toad_xy_m: [f64; 2]) -> Result<f64, SnnError> {
    robot.validate()?;
    finite("toad x_m", toad_xy_m[0])?;
    finite("toad y_m", toad_xy_m[1])?;
    let (dx, dy) = (toad_xy_m[0] - robot.x_m, toad_xy_m[1] - robot.y_m);
    if dx == 0.0 && dy == 0.0 {
        return Err(SnnError::CoincidentPositions);
    }
    // Bearing of the toad counter-clockwise from the robot's forward axis.
    let bearing_deg = (dy.atan2(dx) - robot.heading_rad).to_degrees();
    // Behind (bearing 180) is 0; the right side (bearing -90) is +90.
    Ok(wrap_deg(bearing_deg + 180.0))
}

/// The world heading after a pivot of `turn_deg` (paper convention: positive
/// turns right, i.e. clockwise seen from above).
pub fn heading_after_turn_rad(heading_rad: f64, turn_deg: f64) -> Result<f64, SnnError> {
    finite("heading_rad", heading_rad)?;
    finite("turn_deg", turn_deg)?;
    Ok(wrap_rad(heading_rad - turn_deg.to_radians()))
}

/// Whether a turn of `turn_deg` in response to a strike from `strike_deg` is
/// away from the stimulus: the new heading points away from the toad (more
/// than 90 deg from it), and the pivot does not go toward the strike's side
/// unless it is a near-reversal (|turn| > 170 deg, where left and right meet).
/// Strikes within 5 deg of straight behind have no side; only the first part
/// applies.
pub fn is_turn_away(strike_deg: f64, turn_deg: f64) -> bool {
    let s = wrap_deg(strike_deg);
    let p = wrap_deg(turn_deg);
    let heading_away = wrap_deg(p + s).abs() < 90.0;
    let side_ok = s.abs() <= 5.0 || p * s < 0.0 || p.abs() > 170.0;
    heading_away && side_ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// The robot faces north (+y) as in the paper's figure.
    fn north() -> Pose2 {
        Pose2::new(0.0, 0.0, FRAC_PI_2)
    }

    #[test]
    fn paper_convention_strikes() {
        let s = |x, y| stimulus_angle_deg(north(), [x, y]).unwrap();
        assert!((s(0.0, -1.0) - 0.0).abs() < 1e-9, "south is 0");
        assert!((s(1.0, 0.0) - 90.0).abs() < 1e-9, "east is +90");
        assert!((s(-1.0, 0.0) + 90.0).abs() < 1e-9, "west is -90");
        assert!((s(0.0, 1.0) - 180.0).abs() < 1e-9, "north is 180");
    }

    #[test]
    fn pivot_east_is_plus_90() {
        let h = heading_after_turn_rad(FRAC_PI_2, 90.0).unwrap();
        assert!(h.abs() < 1e-12, "facing north, +90 faces east (+x): {h}");
    }

    #[test]
    fn turning_directly_away_points_away_from_the_toad() {
        for k in 0..36 {
            let a = (k as f64 * 10.0 + 3.0).to_radians();
            let toad = [a.cos(), a.sin()];
            let robot = Pose2::new(0.0, 0.0, 0.7);
            let s = stimulus_angle_deg(robot, toad).unwrap();
            let h = heading_after_turn_rad(robot.heading_rad, -s).unwrap();
            let away = (-toad[1]).atan2(-toad[0]);
            assert!(wrap_rad(h - away).abs() < 1e-9);
            assert!(is_turn_away(s, -s));
        }
    }

    #[test]
    fn turn_side_rules() {
        assert!(is_turn_away(90.0, -90.0));
        assert!(!is_turn_away(90.0, 90.0));
        assert!(!is_turn_away(30.0, 20.0), "toward the strike side");
        assert!(is_turn_away(171.0, -171.0));
        assert!(is_turn_away(171.0, 179.0), "reversal across the wrap");
        assert!(is_turn_away(2.0, 1.0), "no side straight behind");
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert!(matches!(
            stimulus_angle_deg(north(), [f64::NAN, 0.0]),
            Err(SnnError::NonFinite { .. })
        ));
        assert!(matches!(
            stimulus_angle_deg(north(), [0.0, 0.0]),
            Err(SnnError::CoincidentPositions)
        ));
        assert!(matches!(
            heading_after_turn_rad(0.0, f64::INFINITY),
            Err(SnnError::NonFinite {
                what: "turn_deg",
                ..
            })
        ));
    }
}
