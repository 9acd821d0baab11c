//! Metrics of predicted turns and network dynamics.

use super::angles::{is_turn_away, wrap_deg};

/// Mean absolute error in degrees (plain difference, no wrap).
pub fn mae_deg(pred: &[f64], target: &[f64]) -> f64 {
    mean(pred.iter().zip(target).map(|(p, t)| (p - t).abs()))
}

/// Mean squared error in degrees squared.
pub fn mse_deg2(pred: &[f64], target: &[f64]) -> f64 {
    mean(pred.iter().zip(target).map(|(p, t)| (p - t) * (p - t)))
}

/// Mean absolute error along the circle (differences wrapped to ±180).
pub fn circular_mae_deg(pred: &[f64], target: &[f64]) -> f64 {
    mean(pred.iter().zip(target).map(|(p, t)| wrap_deg(p - t).abs()))
}

/// Largest absolute error along the circle.
pub fn max_error_deg(pred: &[f64], target: &[f64]) -> f64 {
    pred.iter()
        .zip(target)
        .map(|(p, t)| wrap_deg(p - t).abs())
        .fold(0.0, f64::max)
}

/// Share of turns away from the stimulus (see [`is_turn_away`]).
pub fn share_turns_away(strikes_deg: &[f64], turns_deg: &[f64]) -> f64 {
    mean(
        strikes_deg
            .iter()
            .zip(turns_deg)
            .map(|(s, p)| f64::from(u8::from(is_turn_away(*s, *p)))),
    )
}

/// Times after `t_step_s` at which `y` first covers 10, 50 and 90 % of the
/// way from `from` to `to`, linearly interpolated; `None` if never reached.
pub fn step_latencies_s(
    t_s: &[f64],
    y: &[f64],
    t_step_s: f64,
    from: f64,
    to: f64,
) -> [Option<f64>; 3] {
    let mut out = [None; 3];
    for (k, level) in [0.1, 0.5, 0.9].into_iter().enumerate() {
        let target = from + level * (to - from);
        let rising = to >= from;
        let mut prev: Option<(f64, f64)> = None;
        for (&t, &v) in t_s.iter().zip(y) {
            if t < t_step_s {
                continue;
            }
            let reached = if rising { v >= target } else { v <= target };
            if reached {
                let tc = match prev {
                    Some((tp, vp)) if v != vp => tp + (t - tp) * (target - vp) / (v - vp),
                    _ => t,
                };
                out[k] = Some(tc - t_step_s);
                break;
            }
            prev = Some((t, v));
        }
    }
    out
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_share() {
        assert_eq!(mae_deg(&[1.0, -1.0], &[0.0, 0.0]), 1.0);
        assert_eq!(mse_deg2(&[2.0], &[0.0]), 4.0);
        assert!((circular_mae_deg(&[179.0], &[-179.0]) - 2.0).abs() < 1e-9);
        assert!((max_error_deg(&[10.0, 0.0], &[0.0, 0.0]) - 10.0).abs() < 1e-12);
        assert_eq!(share_turns_away(&[90.0, 90.0], &[-90.0, 90.0]), 0.5);
    }

    #[test]
    fn latency_of_a_first_order_step() {
        let tau = 0.01;
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-4).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 0.02 {
                    0.0
                } else {
                    1.0 - (-(t - 0.02) / tau).exp()
                }
            })
            .collect();
        let l = step_latencies_s(&t, &y, 0.02, 0.0, 1.0);
        assert!((l[0].unwrap() - tau * (1.0f64 / 0.9).ln()).abs() < 2e-4);
        assert!((l[1].unwrap() - tau * 2f64.ln()).abs() < 2e-4);
        assert!((l[2].unwrap() - tau * 10f64.ln()).abs() < 2e-4);
    }
}
