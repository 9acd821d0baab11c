//! Neuron models with Nengo 4.1's exact equations.
//!
//! Currents are in Nengo's normalised units: a LIF neuron's threshold current
//! is 1. Rates are in Hz, time in seconds.

use crate::error::{SnnError, finite, positive};

/// A neuron model: spiking or rate, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NeuronType {
    /// Spiking leaky integrate-and-fire (Nengo `LIF`).
    Lif(LifParams),
    /// Rate-coded LIF (Nengo `LIFRate`): the steady-state firing rate.
    LifRate(LifParams),
    /// Rate rectified linear unit (Nengo `RectifiedLinear`).
    RectifiedLinear {
        /// Output scale (Nengo's `amplitude`).
        amplitude: f64,
    },
    /// Spiking rectified linear unit (Nengo `SpikingRectifiedLinear`).
    SpikingRectifiedLinear {
        /// Output scale (Nengo's `amplitude`).
        amplitude: f64,
    },
}

/// Parameters of the LIF models; the defaults are Nengo's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LifParams {
    /// Membrane RC time constant in seconds (0.02).
    pub tau_rc_s: f64,
    /// Absolute refractory period in seconds (0.002).
    pub tau_ref_s: f64,
    /// Voltages are floored at this value (0).
    pub min_voltage: f64,
    /// Scale of the output spikes or rates (1).
    pub amplitude: f64,
}

impl Default for LifParams {
    fn default() -> Self {
        Self {
            tau_rc_s: 0.02,
            tau_ref_s: 0.002,
            min_voltage: 0.0,
            amplitude: 1.0,
        }
    }
}

impl Default for NeuronType {
    fn default() -> Self {
        NeuronType::Lif(LifParams::default())
    }
}

impl LifParams {
    /// Checks the parameters (finite, tau_rc > 0, tau_ref >= 0).
    pub fn validate(&self) -> Result<(), SnnError> {
        positive("tau_rc_s", self.tau_rc_s)?;
        finite("tau_ref_s", self.tau_ref_s)?;
        if self.tau_ref_s < 0.0 {
            return Err(SnnError::OutOfRange {
                what: "tau_ref_s",
                value: self.tau_ref_s,
                expected: "must be >= 0",
            });
        }
        finite("min_voltage", self.min_voltage)?;
        if self.min_voltage > 0.0 {
            return Err(SnnError::OutOfRange {
                what: "min_voltage",
                value: self.min_voltage,
                expected: "must be <= 0",
            });
        }
        finite("amplitude", self.amplitude)?;
        Ok(())
    }

    /// Steady-state rate in Hz for input current `j` (Nengo `LIFRate.rates`).
    #[inline]
    pub fn rate(&self, j: f64) -> f64 {
        let x = j - 1.0;
        if x > 0.0 {
            self.amplitude / (self.tau_ref_s + self.tau_rc_s * (1.0 / x).ln_1p())
        } else {
            0.0
        }
    }

    /// Derivative of [`LifParams::rate`] with respect to the current.
    #[inline]
    pub fn rate_derivative(&self, j: f64) -> f64 {
        let x = j - 1.0;
        if x > 0.0 {
            let r = self.rate(j) / self.amplitude;
            self.amplitude * r * r * self.tau_rc_s / (x * (x + 1.0))
        } else {
            0.0
        }
    }
}

impl NeuronType {
    /// The default spiking LIF.
    pub fn lif() -> Self {
        NeuronType::Lif(LifParams::default())
    }

    /// The default rate LIF.
    pub fn lif_rate() -> Self {
        NeuronType::LifRate(LifParams::default())
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), SnnError> {
        match self {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => p.validate(),
            NeuronType::RectifiedLinear { amplitude }
            | NeuronType::SpikingRectifiedLinear { amplitude } => {
                finite("amplitude", *amplitude).map(|_| ())
            }
        }
    }

    /// Whether the model emits spikes (1/dt impulses) rather than rates.
    pub fn is_spiking(&self) -> bool {
        matches!(
            self,
            NeuronType::Lif(_) | NeuronType::SpikingRectifiedLinear { .. }
        )
    }

    /// The rate model that matches this neuron's steady state (used for decoders).
    pub fn rate_model(&self) -> NeuronType {
        match *self {
            NeuronType::Lif(p) => NeuronType::LifRate(p),
            NeuronType::SpikingRectifiedLinear { amplitude } => {
                NeuronType::RectifiedLinear { amplitude }
            }
            other => other,
        }
    }

    /// Steady-state rate in Hz for input current `j`.
    #[inline]
    pub fn rate(&self, j: f64) -> f64 {
        match self {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => p.rate(j),
            NeuronType::RectifiedLinear { amplitude }
            | NeuronType::SpikingRectifiedLinear { amplitude } => amplitude * j.max(0.0),
        }
    }

    /// Derivative of the steady-state rate with respect to the current.
    #[inline]
    pub fn rate_derivative(&self, j: f64) -> f64 {
        match self {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => p.rate_derivative(j),
            NeuronType::RectifiedLinear { amplitude }
            | NeuronType::SpikingRectifiedLinear { amplitude } => {
                if j > 0.0 {
                    *amplitude
                } else {
                    0.0
                }
            }
        }
    }

    /// Gain and bias that give `max_rate_hz` at x = 1 and threshold at `intercept`
    /// (Nengo's `gain_bias`).
    pub fn gain_bias(&self, max_rate_hz: f64, intercept: f64) -> Result<(f64, f64), SnnError> {
        positive("max_rate_hz", max_rate_hz)?;
        finite("intercept", intercept)?;
        if intercept >= 1.0 {
            return Err(SnnError::OutOfRange {
                what: "intercept",
                value: intercept,
                expected: "must be < 1",
            });
        }
        match self {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => {
                if p.tau_ref_s > 0.0 && max_rate_hz >= 1.0 / p.tau_ref_s {
                    return Err(SnnError::OutOfRange {
                        what: "max_rate_hz",
                        value: max_rate_hz,
                        expected: "must be below 1 / tau_ref",
                    });
                }
                let x = 1.0 / (1.0 - ((p.tau_ref_s - 1.0 / max_rate_hz) / p.tau_rc_s).exp());
                let gain = (1.0 - x) / (intercept - 1.0);
                let bias = 1.0 - gain * intercept;
                Ok((gain, bias))
            }
            NeuronType::RectifiedLinear { amplitude }
            | NeuronType::SpikingRectifiedLinear { amplitude } => {
                let gain = max_rate_hz / (amplitude * (1.0 - intercept));
                Ok((gain, -intercept * gain))
            }
        }
    }
}

/// Per-neuron state of a population.
#[derive(Debug, Clone, PartialEq)]
pub struct NeuronState {
    /// Membrane voltage (LIF) or accumulated charge (spiking ReLU).
    pub voltage: Vec<f64>,
    /// LIF neurons whose next step is still (partly) refractory: index and
    /// remaining refractory time in seconds. Every other neuron integrates a
    /// full step next.
    pub refractory: Vec<(u32, f64)>,
    spare: Vec<(u32, f64)>,
}

impl NeuronState {
    /// State for `n` neurons with the given initial voltages, none refractory.
    pub fn new(voltage: Vec<f64>) -> Self {
        Self {
            voltage,
            refractory: Vec::new(),
            spare: Vec::new(),
        }
    }
}

/// Precomputed constants for stepping a population at a fixed dt.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stepper {
    kind: NeuronType,
    dt_s: f64,
    /// `expm1(-dt / tau_rc)`, the voltage factor of a full, non-refractory step.
    full_step_factor: f64,
    /// Whether dt / tau_rc is small enough for the series in [`expm1_neg_small`]
    /// and [`ln_1m_small`] to be exact to f64 precision.
    small_step: bool,
    /// Largest possible overshoot ratio `(v - 1) / (J - 1)`: `-expm1(-dt / tau_rc)`.
    max_overshoot: f64,
}

impl Stepper {
    pub(crate) fn new(kind: NeuronType, dt_s: f64) -> Self {
        let ratio = match kind {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => dt_s / p.tau_rc_s,
            _ => 0.0,
        };
        let full_step_factor = (-ratio).exp_m1();
        Self {
            kind,
            dt_s,
            full_step_factor,
            small_step: ratio <= SERIES_MAX_RATIO,
            max_overshoot: -full_step_factor,
        }
    }

    /// Advances the population by one step with input currents `j`, writing
    /// outputs (spikes as amplitude/dt, or rates) to `out`. Returns how many
    /// neurons spiked (0 for rate models); their indices go to `spiked`.
    #[inline]
    pub(crate) fn step(
        &self,
        j: &[f64],
        out: &mut [f64],
        state: &mut NeuronState,
        spiked: &mut Vec<u32>,
    ) -> usize {
        match self.kind {
            NeuronType::Lif(p) => self.step_lif(&p, j, out, state, spiked),
            NeuronType::LifRate(p) => {
                for (o, &ji) in out.iter_mut().zip(j) {
                    *o = p.rate(ji);
                }
                0
            }
            NeuronType::RectifiedLinear { amplitude } => {
                for (o, &ji) in out.iter_mut().zip(j) {
                    *o = amplitude * ji.max(0.0);
                }
                0
            }
            NeuronType::SpikingRectifiedLinear { amplitude } => {
                let scale = amplitude / self.dt_s;
                for (i, ((o, &ji), v)) in out
                    .iter_mut()
                    .zip(j)
                    .zip(state.voltage.iter_mut())
                    .enumerate()
                {
                    *v += ji.max(0.0) * self.dt_s;
                    let n = v.floor();
                    *o = scale * n;
                    *v -= n;
                    if n > 0.0 {
                        spiked.push(i as u32);
                    }
                }
                spiked.len()
            }
        }
    }

    /// Nengo's `LIF.step` (sub-step spike times, partial refractory periods).
    ///
    /// Equal, neuron by neuron, to Nengo's vectorised update, but arranged
    /// for speed: one straight pass integrates every neuron as if it were not
    /// refractory, a pass over the short list of refractory neurons redoes
    /// those (their voltage is 0 from the reset), and only the neurons that
    /// crossed threshold get a spike time.
    #[inline]
    fn step_lif(
        &self,
        p: &LifParams,
        j: &[f64],
        out: &mut [f64],
        state: &mut NeuronState,
        spiked: &mut Vec<u32>,
    ) -> usize {
        let dt = self.dt_s;
        let tau_rc = p.tau_rc_s;
        let min_v = p.min_voltage;
        let n = j.len();
        let f = self.full_step_factor;
        let v = &mut state.voltage[..n];
        for (vi, &ji) in v.iter_mut().zip(j) {
            let nv = *vi - (ji - *vi) * f;
            *vi = if nv < min_v { min_v } else { nv };
        }
        let spare = &mut state.spare;
        spare.clear();
        for &(i, r) in &state.refractory {
            let r = r - dt;
            let delta = dt - r;
            let factor = if delta >= dt {
                f
            } else if delta <= 0.0 {
                0.0
            } else if self.small_step {
                expm1_neg_small(delta / tau_rc)
            } else {
                (-delta / tau_rc).exp_m1()
            };
            let ji = j[i as usize];
            // The voltage was reset to 0 at the spike and held there since.
            let nv = -ji * factor;
            v[i as usize] = if nv < min_v { min_v } else { nv };
            // Listed next step only if that step is still (partly) refractory:
            // then this one was fully refractory and the voltage stays 0.
            if r > dt {
                spare.push((i, r));
            }
        }
        std::mem::swap(&mut state.refractory, spare);
        // Branch-free compaction of the neurons above threshold.
        spiked.clear();
        spiked.resize(n + 1, 0);
        let mut count = 0;
        for (i, &vi) in v.iter().enumerate() {
            spiked[count] = i as u32;
            count += usize::from(vi > 1.0);
        }
        spiked.truncate(count);
        out[..n].fill(0.0);
        let spike_out = p.amplitude / dt;
        for &i in spiked.iter() {
            let i = i as usize;
            // Solve v(t) = 1 backwards for the time of the threshold crossing.
            let y = (v[i] - 1.0) / (j[i] - 1.0);
            let log = if self.small_step && y <= self.max_overshoot {
                ln_1m_small(y)
            } else {
                (-y).ln_1p()
            };
            let t_spike = dt + tau_rc * log;
            out[i] = spike_out;
            v[i] = 0.0;
            let r = p.tau_ref_s + t_spike;
            if r > dt {
                state.refractory.push((i as u32, r));
            }
        }
        count
    }
}

/// Nengo's `LIF.step`, transcribed neuron by neuron: the oracle for the fast path.
#[cfg(test)]
fn nengo_lif_reference(
    p: &LifParams,
    dt: f64,
    j: &[f64],
    out: &mut [f64],
    v: &mut [f64],
    r: &mut [f64],
) {
    for i in 0..j.len() {
        r[i] -= dt;
        let delta_t = (dt - r[i]).clamp(0.0, dt);
        v[i] -= (j[i] - v[i]) * (-delta_t / p.tau_rc_s).exp_m1();
        let spiked = v[i] > 1.0;
        out[i] = if spiked { p.amplitude / dt } else { 0.0 };
        if spiked {
            let t_spike = dt + p.tau_rc_s * (-(v[i] - 1.0) / (j[i] - 1.0)).ln_1p();
            r[i] = p.tau_ref_s + t_spike;
        }
        if v[i] < p.min_voltage {
            v[i] = p.min_voltage;
        }
        if spiked {
            v[i] = 0.0;
        }
    }
}

/// Largest dt / tau_rc for which the series below are used (Nengo's default is 0.05).
const SERIES_MAX_RATIO: f64 = 0.1;

/// `expm1(-x)` for `0 <= x <= 0.1`: Taylor series to x^10, whose truncation
/// error (< x^11 / 11!) is below f64 rounding; far cheaper than libm's call.
#[inline(always)]
fn expm1_neg_small(x: f64) -> f64 {
    let z = -x;
    let mut acc = 1.0 / 3_628_800.0;
    for k in [
        362_880.0, 40_320.0, 5_040.0, 720.0, 120.0, 24.0, 6.0, 2.0, 1.0,
    ] {
        acc = acc * z + 1.0 / k;
    }
    acc * z
}

/// `ln(1 - y)` for `0 <= y <= 0.1`: `-2 atanh(y / (2 - y))`, with `z = y / (2 - y)`
/// at most 0.053, so the odd series to z^15 is exact to f64 rounding.
#[inline(always)]
fn ln_1m_small(y: f64) -> f64 {
    let z = y / (2.0 - y);
    let z2 = z * z;
    let mut acc = 1.0 / 15.0;
    for k in [13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
        acc = acc * z2 + 1.0 / k;
    }
    -2.0 * z * acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_lif_equals_nengo_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (p, dt) in [
            (LifParams::default(), 0.001),
            (
                LifParams {
                    tau_ref_s: 0.0,
                    min_voltage: -0.5,
                    ..LifParams::default()
                },
                0.001,
            ),
            (
                LifParams {
                    tau_rc_s: 0.005,
                    ..LifParams::default()
                },
                0.002,
            ),
        ] {
            let n = 64;
            let stepper = Stepper::new(NeuronType::Lif(p), dt);
            let v0: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
            let mut fast = NeuronState::new(v0.clone());
            let (mut v, mut r) = (v0, vec![0.0; n]);
            let (mut out_fast, mut out_ref) = (vec![0.0; n], vec![0.0; n]);
            let mut spiked = Vec::new();
            for _ in 0..2000 {
                let j: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..30.0)).collect();
                stepper.step(&j, &mut out_fast, &mut fast, &mut spiked);
                nengo_lif_reference(&p, dt, &j, &mut out_ref, &mut v, &mut r);
                assert_eq!(out_fast, out_ref);
                for (a, b) in fast.voltage.iter().zip(&v) {
                    assert!((a - b).abs() < 1e-12, "v {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn series_match_libm_to_rounding() {
        for k in 0..=1000 {
            let x = 0.1 * k as f64 / 1000.0;
            let e = (-x).exp_m1();
            assert!(
                (expm1_neg_small(x) - e).abs()
                    <= 4.0 * f64::EPSILON * e.abs().max(f64::MIN_POSITIVE)
            );
            let l = (-x).ln_1p();
            assert!(
                (ln_1m_small(x) - l).abs() <= 4.0 * f64::EPSILON * l.abs().max(f64::MIN_POSITIVE)
            );
        }
    }

    #[test]
    fn lif_rate_at_j2_is_nengo_value() {
        let rate = NeuronType::lif_rate().rate(2.0);
        assert!((rate - 63.04).abs() < 0.01, "rate {rate}");
    }

    #[test]
    fn spiking_lif_fires_63_spikes_in_one_second_at_j2() {
        let dt = 0.001;
        let stepper = Stepper::new(NeuronType::lif(), dt);
        let mut state = NeuronState::new(vec![0.0]);
        let mut out = [0.0];
        let spikes: usize = (0..1000)
            .map(|_| stepper.step(&[2.0], &mut out, &mut state, &mut Vec::new()))
            .sum();
        assert_eq!(spikes, 63);
    }

    #[test]
    fn spiking_rate_matches_rate_model_over_currents() {
        let dt = 0.001;
        let lif = NeuronType::lif();
        let stepper = Stepper::new(lif, dt);
        for &j in &[1.2, 1.5, 3.0, 6.0, 12.0] {
            let mut state = NeuronState::new(vec![0.0]);
            let mut out = [0.0];
            let spikes: usize = (0..10_000)
                .map(|_| stepper.step(&[j], &mut out, &mut state, &mut Vec::new()))
                .sum();
            let rate = lif.rate(j);
            // Sub-step spike timing keeps the count within one spike of 10 s of rate.
            assert!(
                (spikes as f64 - 10.0 * rate).abs() <= 1.5,
                "j {j}: {spikes} vs {rate}"
            );
        }
    }

    #[test]
    fn gain_bias_reproduces_max_rate_and_intercept() {
        for kind in [
            NeuronType::lif(),
            NeuronType::RectifiedLinear { amplitude: 1.0 },
        ] {
            let (gain, bias) = kind.gain_bias(300.0, -0.3).unwrap();
            assert!((kind.rate(gain + bias) - 300.0).abs() < 1e-9);
            assert!((gain * -0.3 + bias - if kind.is_spiking() { 1.0 } else { 0.0 }).abs() < 1e-9);
        }
    }

    #[test]
    fn rate_derivative_matches_finite_difference() {
        let lif = NeuronType::lif_rate();
        for &j in &[1.1, 1.7, 4.0, 20.0] {
            let h = 1e-6;
            let fd = (lif.rate(j + h) - lif.rate(j - h)) / (2.0 * h);
            let d = lif.rate_derivative(j);
            assert!((fd - d).abs() < 1e-4 * d.abs().max(1.0), "{fd} vs {d}");
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let bad = NeuronType::Lif(LifParams {
            tau_rc_s: 0.0,
            ..LifParams::default()
        });
        assert!(matches!(
            bad.validate(),
            Err(SnnError::OutOfRange {
                what: "tau_rc_s",
                ..
            })
        ));
        assert!(matches!(
            NeuronType::lif().gain_bias(600.0, 0.0),
            Err(SnnError::OutOfRange {
                what: "max_rate_hz",
                ..
            })
        ));
        assert!(matches!(
            NeuronType::lif().gain_bias(f64::NAN, 0.0),
            Err(SnnError::NonFinite { .. })
        ));
    }
}
