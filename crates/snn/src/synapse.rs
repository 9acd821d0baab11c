//! First-order lowpass synapses, discretised exactly.
//!
//! The continuous filter is `tau dy/dt = u - y`. Over one step of length dt
//! its exact solution is `y(t + dt) = a y(t) + integral of the input`, with
//! `a = exp(-dt / tau)`. How the input behaves inside a step decides the
//! integral:
//!
//! - [`Hold::Zero`]: the input is constant over the step that follows each
//!   sample (zero-order hold). This is Nengo's discretisation; the new output
//!   is visible one step later, so these synapses may close loops.
//! - [`Hold::Linear`]: the input is linear between consecutive samples
//!   (first-order hold), exact for ramps. It uses the current sample, so its
//!   output is visible in the same step. In a cascade of filters each
//!   zero-order stage after the first lags by dt / 2; linear hold does not.

use crate::error::{SnnError, positive};

/// How the input is assumed to vary within a time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Piecewise-constant input (Nengo's zero-order hold, one-step delay).
    #[default]
    Zero,
    /// Piecewise-linear input (first-order hold, no delay).
    Linear,
}

/// A lowpass synapse with time constant `tau_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lowpass {
    /// Time constant in seconds.
    pub tau_s: f64,
    /// Input hold used for the discretisation.
    pub hold: Hold,
}

impl Lowpass {
    /// Nengo's lowpass (zero-order hold).
    pub fn new(tau_s: f64) -> Self {
        Self {
            tau_s,
            hold: Hold::Zero,
        }
    }

    /// A lowpass with first-order hold.
    pub fn linear(tau_s: f64) -> Self {
        Self {
            tau_s,
            hold: Hold::Linear,
        }
    }

    /// Nengo's default connection synapse: 5 ms.
    pub fn nengo_default() -> Self {
        Self::new(0.005)
    }

    /// Checks tau.
    pub fn validate(&self) -> Result<(), SnnError> {
        positive("synapse tau_s", self.tau_s).map(|_| ())
    }

    /// Discrete coefficients for step `dt_s`.
    pub fn discretise(&self, dt_s: f64) -> Result<Discrete, SnnError> {
        self.validate()?;
        positive("dt_s", dt_s)?;
        let a = (-dt_s / self.tau_s).exp();
        let (b_prev, b_now) = match self.hold {
            Hold::Zero => (1.0 - a, 0.0),
            Hold::Linear => {
                // Integral of the exponential kernel against a ramp from u_prev to u_now.
                let w = self.tau_s * (-(-dt_s / self.tau_s).exp_m1()) / dt_s;
                (w - a, 1.0 - w)
            }
        };
        Ok(Discrete {
            a,
            b_prev,
            b_now,
            hold: self.hold,
        })
    }
}

/// Discrete-time lowpass: `y[n] = a y[n-1] + b_prev u[n-1] + b_now u[n]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete {
    /// Decay per step.
    pub a: f64,
    /// Weight of the previous input sample.
    pub b_prev: f64,
    /// Weight of the current input sample (0 for zero-order hold).
    pub b_now: f64,
    /// The hold it came from.
    pub hold: Hold,
}

/// State of a vector-valued lowpass.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterState {
    /// Output y.
    pub y: Vec<f64>,
    /// Previous input sample.
    pub u_prev: Vec<f64>,
}

impl FilterState {
    /// Zero state of `d` channels.
    pub fn zeros(d: usize) -> Self {
        Self {
            y: vec![0.0; d],
            u_prev: vec![0.0; d],
        }
    }

    /// Resets to zero.
    pub fn clear(&mut self) {
        self.y.fill(0.0);
        self.u_prev.fill(0.0);
    }

    /// Advances one step with input sample `u` (zero-order hold: `y` becomes
    /// the output of the next step; linear hold: of this one).
    #[inline]
    pub fn step(&mut self, f: &Discrete, u: &[f64]) {
        match f.hold {
            Hold::Zero => {
                for (y, &ui) in self.y.iter_mut().zip(u) {
                    *y = f.a * *y + f.b_prev * ui;
                }
            }
            Hold::Linear => {
                for ((y, up), &ui) in self.y.iter_mut().zip(self.u_prev.iter_mut()).zip(u) {
                    *y = f.a * *y + f.b_prev * *up + f.b_now * ui;
                    *up = ui;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Time at which a cascade of `k` filters first reaches `level` of a unit
    /// step that starts at t = 0, by linear interpolation between samples.
    fn cascade_crossing_s(syn: Lowpass, k: usize, dt: f64, level: f64) -> f64 {
        let f = syn.discretise(dt).unwrap();
        let mut stages: Vec<FilterState> = (0..k).map(|_| FilterState::zeros(1)).collect();
        // Sample n is time n dt and the step is 1 from t = 0 on; a zero-order
        // stage shows last step's state, a linear one its fresh state.
        let mut prev_out = 0.0;
        for n in 0..100_000 {
            let mut x = 1.0;
            for s in stages.iter_mut() {
                let before = s.y[0];
                s.step(&f, &[x]);
                x = if f.hold == Hold::Zero { before } else { s.y[0] };
            }
            if x >= level {
                let t_prev = (n as f64 - 1.0) * dt;
                return t_prev + dt * (level - prev_out) / (x - prev_out);
            }
            prev_out = x;
        }
        f64::INFINITY
    }

    #[test]
    fn four_stage_cascade_reaches_half_at_3_672_tau_within_one_dt() {
        let dt = 0.001;
        for &tau in &[0.005, 0.02, 0.1] {
            let t50 = cascade_crossing_s(Lowpass::linear(tau), 4, dt, 0.5);
            assert!((t50 - 3.672 * tau).abs() < dt, "tau {tau}: t50 {t50}");
            let t10 = cascade_crossing_s(Lowpass::linear(tau), 4, dt, 0.1);
            let t90 = cascade_crossing_s(Lowpass::linear(tau), 4, dt, 0.9);
            assert!((t10 - 1.745 * tau).abs() < dt, "t10 {t10}");
            assert!((t90 - 6.681 * tau).abs() < dt, "t90 {t90}");
        }
    }

    #[test]
    fn nengo_zero_order_cascade_lags_half_a_step_per_extra_stage() {
        let dt = 0.001;
        for &tau in &[0.005, 0.02, 0.1] {
            // The first stage is exact for the held step; stages 2..4 each lag dt / 2.
            let t50 = cascade_crossing_s(Lowpass::new(tau), 4, dt, 0.5);
            let lag = t50 - 3.672 * tau;
            assert!((lag - 1.5 * dt).abs() < 0.15 * dt, "tau {tau}: lag {lag}");
            let t1 = cascade_crossing_s(Lowpass::new(tau), 1, dt, 0.5);
            assert!(
                (t1 - tau * std::f64::consts::LN_2).abs() < 0.1 * dt,
                "one stage {t1}"
            );
        }
    }

    #[test]
    fn unit_dc_gain_for_both_holds() {
        for syn in [Lowpass::new(0.01), Lowpass::linear(0.01)] {
            let f = syn.discretise(0.001).unwrap();
            assert!((f.a + f.b_prev + f.b_now - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_tau_or_dt_is_an_error() {
        assert!(matches!(
            Lowpass::new(0.0).discretise(0.001),
            Err(SnnError::OutOfRange {
                what: "synapse tau_s",
                ..
            })
        ));
        assert!(matches!(
            Lowpass::new(0.005).discretise(f64::NAN),
            Err(SnnError::NonFinite { what: "dt_s", .. })
        ));
    }
}
