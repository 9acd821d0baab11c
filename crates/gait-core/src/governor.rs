//! The workspace governor: the body moves only as fast as its stance feet
//! can follow without leaving their workspace discs (radius `max_stride_m`
//! around each neutral point; see the `engine` module documentation).
//!
//! It acts twice per tick. Before the slew, [`reserve_limited`] plans the
//! body velocity so that every stance foot either lifts off before the edge
//! or can still be braked. After the lift-off gates, [`govern`] slows the
//! body at once if a stance foot would still leave its disc (only when a
//! gate holds a leg at the edge): the one case where the acceleration
//! limits give way.

use crate::cadence;
use crate::command::BodyCommand;
use crate::config::EngineConfig;
use crate::leg::LEG_COUNT;
use crate::leg_state::LegState;
use crate::math;

/// The command scaled down (direction kept) so that each stance foot,
/// moving with the ground, stays inside its workspace disc: either it
/// reaches its next lift-off before the edge (`speed <= room / t_left`)
/// or it could still be braked at the acceleration limits
/// (`speed <= sqrt(a room)`, half the kinematic bound `sqrt(2 a room)`
/// to leave room for discretisation). A leg already held by a gate can
/// count only on braking. `phases` and `rates_hz` are the oscillators' phases
/// (cycles) and last phase rates (cycles/s).
#[inline]
pub(crate) fn reserve_limited(
    cfg: &EngineConfig,
    neutral_body_m: &[[f32; 3]; LEG_COUNT],
    legs: &[LegState; LEG_COUNT],
    phases: &[f32; LEG_COUNT],
    rates_hz: &[f32; LEG_COUNT],
    command: &BodyCommand,
) -> BodyCommand {
    let r_m = cfg.max_stride_m;
    let mut scale = 1.0f32;
    for (i, leg) in legs.iter().enumerate() {
        if !leg.stance {
            continue;
        }
        let n = neutral_body_m[i];
        let gv = command.ground_velocity_at(n);
        let speed_m_s = math::hypot(gv[0], gv[1]);
        if speed_m_s < 1e-6 {
            continue;
        }
        let (px, py) = leg.offset_from_m(n);
        // Time to this leg's lift-off at its current phase rate
        // (coupling may slow a leg down to find its offset).
        // A margin of 1.5 covers the frequency falling meanwhile.
        let t_left_s = 1.5 * (1.0 - phases[i]) / rates_hz[i].max(1e-3) + 0.05;
        // Common case, cheaply: even straight outward at full speed the
        // foot lifts before the edge.
        let reach_m = r_m - speed_m_s * t_left_s;
        if leg.held_s <= 0.0 && reach_m > 0.0 && px * px + py * py < reach_m * reach_m {
            continue;
        }
        let (ux, uy) = (gv[0] / speed_m_s, gv[1] / speed_m_s);
        let pu = px * ux + py * uy;
        let c = px * px + py * py - r_m * r_m;
        let room_m = if c >= 0.0 {
            0.0
        } else {
            -pu + math::sqrt(pu * pu - c)
        };
        // The linear and yaw parts slew independently; the foot can
        // count only on the slower of the two decelerations.
        let accel_m_s2 = cfg
            .limits
            .max_accel_m_s2
            .min(cfg.limits.max_yaw_accel_rad_s2 * math::hypot(n[0], n[1]));
        let brake_m_s = math::sqrt(accel_m_s2 * room_m);
        let allowed_m_s = if leg.held_s > 0.0 {
            brake_m_s
        } else {
            brake_m_s.max(room_m / t_left_s)
        };
        scale = scale.min(allowed_m_s / speed_m_s);
    }
    scaled(command, scale)
}

/// The command scaled down (direction kept) so that the ground under no
/// neutral point moves faster than `top_m_s`, the gait's top speed
/// (`EngineConfig::top_speed_m_s`): faster, a stance stroke of
/// `max_stride_m` would need a swing shorter than the servos are asked to
/// make.
#[inline]
pub(crate) fn top_speed_limited(
    neutral_body_m: &[[f32; 3]; LEG_COUNT],
    top_m_s: f32,
    command: &BodyCommand,
) -> BodyCommand {
    let fastest_sq = cadence::fastest_sq(&neutral_body_m.map(|n| command.ground_velocity_at(n)));
    if fastest_sq <= top_m_s * top_m_s {
        return *command;
    }
    scaled(command, top_m_s / math::sqrt(fastest_sq))
}

/// Slows the body, and with it the ground under every foot, so that no
/// stance foot that stays down this tick leaves its disc. All stance feet
/// move by the same fraction, so none slips. `velocity` is the slewed body
/// velocity and `ground_v_m_s` the ground velocity under each neutral
/// point that goes with it (body frame).
#[inline]
pub(crate) fn govern(
    velocity: &mut BodyCommand,
    ground_v_m_s: &mut [[f32; 2]; LEG_COUNT],
    legs: &[LegState; LEG_COUNT],
    lifted: &[bool; LEG_COUNT],
    neutral_body_m: &[[f32; 3]; LEG_COUNT],
    max_stride_m: f32,
    dt_s: f32,
) {
    let mut k = 1.0f32;
    for (i, leg) in legs.iter().enumerate() {
        if leg.stance && !lifted[i] {
            let (px, py) = leg.offset_from_m(neutral_body_m[i]);
            let (dx, dy) = (ground_v_m_s[i][0] * dt_s, ground_v_m_s[i][1] * dt_s);
            k = k.min(fraction_inside(px, py, dx, dy, max_stride_m));
        }
    }
    if k < 1.0 {
        *velocity = scaled(velocity, k);
        for gv in ground_v_m_s {
            *gv = [gv[0] * k, gv[1] * k];
        }
    }
}

/// Every component of `command` times `k`.
fn scaled(command: &BodyCommand, k: f32) -> BodyCommand {
    BodyCommand {
        vx_m_s: command.vx_m_s * k,
        vy_m_s: command.vy_m_s * k,
        yaw_rate_rad_s: command.yaw_rate_rad_s * k,
    }
}

/// Largest `k` in [0, 1] with |p + k·d| <= r (p already inside or on the
/// circle); 0 if p is outside and d does not point back in.
#[inline]
fn fraction_inside(px: f32, py: f32, dx: f32, dy: f32, r: f32) -> f32 {
    let (ex, ey) = (px + dx, py + dy);
    if ex * ex + ey * ey <= r * r {
        return 1.0;
    }
    // Solve |p + k d|² = r²: a k² + b k + c = 0 with c <= 0 when p is inside.
    let a = dx * dx + dy * dy;
    let b = 2.0 * (px * dx + py * dy);
    let c = px * px + py * py - r * r;
    if a <= 0.0 || c > 0.0 {
        // Already outside (only through rounding): allow inward motion only.
        return if b < 0.0 { 1.0 } else { 0.0 };
    }
    let root = math::sqrt((b * b - 4.0 * a * c).max(0.0));
    // The larger root. For an outward step (b > 0) `-b + root` cancels, so
    // take its product form -2c / (b + root), the same root without the
    // cancellation (off by 1e-5 of the step in f32 near the edge otherwise).
    let k = if b > 0.0 {
        -2.0 * c / (b + root)
    } else {
        (-b + root) / (2.0 * a)
    };
    k.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;

    /// Neutral points on a ring `radius_m` out, leg `i` at yaw
    /// `i * 60 deg + yaw0_rad`, 0.09 m below the body.
    fn ring(radius_m: f32, yaw0_rad: f32) -> [[f32; 3]; LEG_COUNT] {
        core::array::from_fn(|i| {
            let yaw = (i as f32) * core::f32::consts::PI / 3.0 + yaw0_rad;
            [radius_m * yaw.cos(), radius_m * yaw.sin(), -0.09]
        })
    }

    /// A leg in stance (or not) with its foot at `foot_m`, held `held_s`.
    fn leg_at(stance: bool, foot_m: [f32; 3], held_s: f32) -> LegState {
        LegState {
            stance,
            swing_u: 0.0,
            swing_start_m: [0.0; 3],
            foot_m,
            held_s,
            disabled: false,
            stowed: false,
        }
    }

    /// Distance a foot at `p` moves along the unit direction `u` before it
    /// reaches the circle of radius `r` (0 if it is already on or outside),
    /// by bisection: independent of the closed form in `reserve_limited`.
    fn room_by_bisection(p: (f32, f32), u: (f32, f32), r: f32) -> f32 {
        let outside = |t: f32| (p.0 + t * u.0).hypot(p.1 + t * u.1) >= r;
        if outside(0.0) {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0f32, 4.0 * r);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if outside(mid) { hi = mid } else { lo = mid }
        }
        lo
    }

    /// The governor's promise for one stance foot at foot speed `v` (m/s):
    /// it lifts off before its disc's edge (not for a held leg), or it can
    /// still be braked, at half the kinematic bound (`v² <= a·room`). The
    /// time to lift-off carries the documented 1.5 margin and 0.05 s. The
    /// room to the edge is taken `room_tol_m` longer (the f32 closed form
    /// loses about 1e-8 m next to the edge).
    #[allow(clippy::too_many_arguments)]
    fn keeps_promise(
        cfg: &EngineConfig,
        n: [f32; 3],
        leg: &LegState,
        phase: f32,
        rate: f32,
        gv: [f32; 2],
        v: f32,
        room_tol_m: f32,
    ) -> bool {
        let speed = gv[0].hypot(gv[1]);
        if speed < 1e-6 {
            return true;
        }
        let p = (leg.foot_m[0] - n[0], leg.foot_m[1] - n[1]);
        let room = (room_by_bisection(p, (gv[0] / speed, gv[1] / speed), cfg.max_stride_m)
            + room_tol_m)
            .max(0.0);
        let t_left = 1.5 * (1.0 - phase) / rate.max(1e-3) + 0.05;
        let a = cfg
            .limits
            .max_accel_m_s2
            .min(cfg.limits.max_yaw_accel_rad_s2 * n[0].hypot(n[1]));
        (leg.held_s <= 0.0 && v * t_left <= room) || v * v <= a * room
    }

    fn leg_strategy() -> impl Strategy<Value = (bool, f32, f32, f32, bool, f32, f32)> {
        (
            prop::bool::weighted(0.8),
            0.0f32..1.1,
            -3.2f32..3.2,
            0.0f32..1.0,
            prop::bool::weighted(0.2),
            0.05f32..3.0,
            prop::sample::select(std::vec![0.15f32, 0.16, 0.2]),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

        /// `reserve_limited` keeps the direction of the command, scales it so
        /// that every stance foot keeps the promise above, and no more: 0.1 %
        /// (and 0.001 of the command) faster, some foot would break it, unless
        /// it is the full command.
        #[test]
        fn the_reserve_is_kept_and_is_the_largest_that_is(
            legs_in in prop::array::uniform6(leg_strategy()),
            vx in -0.12f32..0.12, vy in -0.12f32..0.12, w in -0.6f32..0.6,
        ) {
            let cfg = EngineConfig::default();
            let mut neutral = [[0.0f32; 3]; LEG_COUNT];
            let mut legs = [leg_at(true, [0.0; 3], 0.0); LEG_COUNT];
            let (mut phases, mut rates) = ([0.0f32; LEG_COUNT], [1.0f32; LEG_COUNT]);
            for (i, &(stance, frac, angle, phase, held, rate, reach)) in legs_in.iter().enumerate() {
                let yaw = (i as f32) * core::f32::consts::PI / 3.0 + 0.5;
                neutral[i] = [reach * yaw.cos(), reach * yaw.sin(), -0.09];
                let rho = frac * cfg.max_stride_m;
                let foot = [neutral[i][0] + rho * angle.cos(), neutral[i][1] + rho * angle.sin(), -0.09];
                legs[i] = leg_at(stance, foot, if held { 0.1 } else { 0.0 });
                phases[i] = phase;
                rates[i] = rate;
            }
            let command = BodyCommand { vx_m_s: vx, vy_m_s: vy, yaw_rate_rad_s: w };
            let out = reserve_limited(&cfg, &neutral, &legs, &phases, &rates, &command);
            let full = vx.abs().max(vy.abs()).max(w.abs());
            prop_assume!(full > 1e-3);
            let k = if vx.abs() == full { out.vx_m_s / vx } else if vy.abs() == full { out.vy_m_s / vy } else { out.yaw_rate_rad_s / w };
            prop_assert!((0.0..=1.0).contains(&k), "scale {}", k);
            for (c, o) in [(vx, out.vx_m_s), (vy, out.vy_m_s), (w, out.yaw_rate_rad_s)] {
                prop_assert!((o - k * c).abs() <= 1e-6, "direction changed: {} vs {} x {}", o, k, c);
            }
            let all_keep = |s: f32, tol: f32| (0..LEG_COUNT).all(|i| {
                let gv = command.ground_velocity_at(neutral[i]);
                !legs[i].stance || keeps_promise(&cfg, neutral[i], &legs[i], phases[i], rates[i], gv, s * gv[0].hypot(gv[1]), tol)
            });
            prop_assert!(all_keep(k, 1e-6), "a foot breaks the promise at scale {}", k);
            if k < 1.0 {
                prop_assert!(!all_keep(k * 1.001 + 1e-3, -1e-6), "scale {} is not the largest", k);
            }
        }
    }

    /// A pivot 0.5 micrometre from a held stance foot's neutral point moves
    /// the ground under it at 2.5e-7 m/s, under the 1e-6 m/s below which a
    /// foot does not limit the command: the command passes whole although
    /// that foot stands outside its disc (where any real motion of it would
    /// be stopped).
    #[test]
    fn a_foot_the_command_barely_moves_does_not_limit_it() {
        let cfg = EngineConfig::default();
        let neutral = ring(0.15, 0.5);
        let mut legs = [leg_at(false, [0.0; 3], 0.0); LEG_COUNT];
        // Held, 1.2 disc radii out.
        let foot = [neutral[0][0] + 1.2 * cfg.max_stride_m, neutral[0][1], -0.09];
        legs[0] = leg_at(true, foot, 0.1);
        let w = 0.5f32;
        let pivot = [neutral[0][0] + 5e-7, neutral[0][1]];
        let command = BodyCommand {
            vx_m_s: w * pivot[1],
            vy_m_s: -w * pivot[0],
            yaw_rate_rad_s: w,
        };
        let gv = command.ground_velocity_at(neutral[0]);
        let speed = gv[0].hypot(gv[1]);
        assert!(speed > 1e-7 && speed < 1e-6, "{speed}");
        let limited = |c: &BodyCommand| {
            reserve_limited(
                &cfg,
                &neutral,
                &legs,
                &[0.5; LEG_COUNT],
                &[1.0; LEG_COUNT],
                c,
            )
        };
        assert_eq!(limited(&command), command);
        // The same foot with the pivot 10 cm away (0.05 m/s under it) stops the body.
        let far = BodyCommand {
            vx_m_s: w * pivot[1],
            vy_m_s: -w * (pivot[0] + 0.1),
            yaw_rate_rad_s: w,
        };
        let out = limited(&far);
        assert_eq!(out.yaw_rate_rad_s, 0.0);
    }

    /// Largest `k` in [0, 1] with |p + k d| <= r, by bisection: independent
    /// of the quadratic in `fraction_inside`.
    fn fraction_by_bisection(p: (f32, f32), d: (f32, f32), r: f32) -> f32 {
        let inside = |k: f32| (p.0 + k * d.0).hypot(p.1 + k * d.1) <= r;
        if inside(1.0) {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if inside(mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

        /// From any point of the disc (radius 0.06 m, `max_stride_m`'s
        /// default), a step `d` of up to twice the radius is cut to the
        /// largest fraction that stays inside: the bisection's within 1e-5.
        #[test]
        fn fraction_inside_is_the_largest_step_that_stays_in(
            frac in 0.0f32..1.0, angle in -3.2f32..3.2,
            step_frac in 0.0f32..2.0, step_angle in -3.2f32..3.2,
        ) {
            let r = 0.06f32;
            let p = (frac * r * angle.cos(), frac * r * angle.sin());
            let d = (step_frac * r * step_angle.cos(), step_frac * r * step_angle.sin());
            let k = fraction_inside(p.0, p.1, d.0, d.1, r);
            let want = fraction_by_bisection(p, d, r);
            prop_assert!((k - want).abs() <= 1e-5, "k {} against {} for p {:?} d {:?}", k, want, p, d);
        }
    }

    /// A foot just outside its disc (only through rounding) may move back
    /// in at full speed, never further out; standing still it is stopped.
    #[test]
    fn outside_the_disc_only_inward_motion_is_allowed() {
        let r = 0.06f32;
        assert_eq!(fraction_inside(0.0601, 0.0, -0.01, 0.0, r), 1.0);
        assert_eq!(fraction_inside(0.0601, 0.0, 0.01, 0.0, r), 0.0);
        assert_eq!(fraction_inside(0.0, -0.0601, 0.001, 0.0, r), 0.0);
        assert_eq!(fraction_inside(0.0601, 0.0, 0.0, 0.0, r), 0.0);
        // Outside at a slant that starts inward (mostly sideways): free; on
        // the circle itself the quadratic decides, as for a foot inside.
        assert_eq!(fraction_inside(0.0601, 0.0, -0.0001, 0.02, r), 1.0);
        let k = fraction_inside(0.06, 0.0, -0.001, 0.05, r);
        assert!((k - 0.048).abs() < 1e-3, "on the circle: {k}");
        // Inside, standing still or stepping back towards the centre: free.
        assert_eq!(fraction_inside(0.05, 0.03, 0.0, 0.0, r), 1.0);
        assert_eq!(fraction_inside(0.05, 0.03, -0.01, -0.01, r), 1.0);
    }

    /// Six legs on a ring (neutral points 0.15 m out), every foot 0.05 m
    /// ahead of its neutral point, the body at 0.1 m/s forward, 0.02 m/s
    /// left and 0.3 rad/s; `ground_dx_m` is how far the ground carries each
    /// foot forward in the 10 ms tick (the legs' sideways ground velocities
    /// differ, to see that all are scaled by the same factor).
    fn governed(
        stance: [bool; LEG_COUNT],
        lifted: [bool; LEG_COUNT],
        ground_dx_m: f32,
    ) -> (BodyCommand, [[f32; 2]; LEG_COUNT]) {
        let neutral = ring(0.15, 0.0);
        let legs: [LegState; LEG_COUNT] = core::array::from_fn(|i| {
            let n = neutral[i];
            leg_at(stance[i], [n[0] + 0.05, n[1], -0.09], 0.1)
        });
        let mut velocity = BodyCommand {
            vx_m_s: 0.1,
            vy_m_s: 0.02,
            yaw_rate_rad_s: 0.3,
        };
        let mut ground = [[0.0f32; 2]; LEG_COUNT];
        for (i, g) in ground.iter_mut().enumerate() {
            *g = [ground_dx_m / 0.01, 0.001 * i as f32];
        }
        govern(
            &mut velocity,
            &mut ground,
            &legs,
            &lifted,
            &neutral,
            0.06,
            0.01,
        );
        (velocity, ground)
    }

    /// A stance foot 0.05 m out that would move 0.02 m further in the tick
    /// may move only 0.01 m: the body and the ground under every leg are
    /// slowed to half, direction kept.
    #[test]
    fn govern_slows_everything_by_the_stance_foots_fraction() {
        let (v, g) = governed(
            [true, false, false, false, false, false],
            [false; LEG_COUNT],
            0.02,
        );
        for (got, want) in [(v.vx_m_s, 0.05), (v.vy_m_s, 0.01), (v.yaw_rate_rad_s, 0.15)] {
            assert!((got - want).abs() < 1e-5, "{} against {}", got, want);
        }
        for (i, gi) in g.iter().enumerate() {
            assert!((gi[0] - 1.0).abs() < 1e-4, "leg {}: {:?}", i, gi);
            assert!(
                (gi[1] - 0.0005 * i as f32).abs() < 1e-6,
                "leg {}: {:?}",
                i,
                gi
            );
        }
    }

    /// Only feet that stay down count: a swing foot, or a stance foot that
    /// lifts this tick, may go past its disc's edge; inside, nothing changes.
    #[test]
    fn govern_ignores_feet_that_lift_and_steps_that_stay_inside() {
        let untouched = |(v, g): (BodyCommand, [[f32; 2]; LEG_COUNT]), dx: f32| {
            assert_eq!(
                v,
                BodyCommand {
                    vx_m_s: 0.1,
                    vy_m_s: 0.02,
                    yaw_rate_rad_s: 0.3
                }
            );
            for (i, gi) in g.iter().enumerate() {
                assert_eq!(*gi, [dx / 0.01, 0.001 * i as f32]);
            }
        };
        let mut lifting = [false; LEG_COUNT];
        lifting[0] = true;
        untouched(governed([false; LEG_COUNT], [false; LEG_COUNT], 0.02), 0.02);
        untouched(governed([true; LEG_COUNT], [true; LEG_COUNT], 0.02), 0.02);
        untouched(
            governed([true, false, false, false, false, false], lifting, 0.02),
            0.02,
        );
        untouched(
            governed([true; LEG_COUNT], [false; LEG_COUNT], 0.005),
            0.005,
        );
    }
}
