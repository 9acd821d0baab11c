//! Neuron models with Nengo 4.1's exact equations.
//!
//! Currents are in Nengo's normalised units: a LIF neuron's threshold current
//! is 1. Rates are in Hz, time in seconds.

use wide::f64x4;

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
    /// LIF voltage factors `expm1(-delta / tau_rc)` of the coming steps, a
    /// ring of `n`-long rows: row `(phase + d) % rows` is for the step `d`
    /// steps ahead. Full steps have `expm1(-dt / tau_rc)`, fully refractory
    /// ones 0, the partly refractory step after a spike its own factor.
    factors: Vec<f64>,
    phase: usize,
    /// Threshold bits of the last step, one word per 64 neurons.
    above: Vec<u64>,
    /// Indices of the neurons that spiked in the last step, ascending.
    spiked: Vec<u32>,
    /// Currents for the models that need them all at once.
    scratch: Vec<f64>,
}

impl NeuronState {
    /// State for `n` neurons with the given initial voltages, none refractory.
    pub fn new(voltage: Vec<f64>) -> Self {
        Self {
            voltage,
            factors: Vec::new(),
            phase: 0,
            above: Vec::new(),
            spiked: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Indices of the neurons that spiked in the last step, ascending (empty
    /// for rate models).
    pub fn spiked(&self) -> &[u32] {
        &self.spiked
    }
}

/// Where a spike's refractory period ends, for spikes early or late in a step.
#[derive(Debug, Clone, Copy)]
struct RefractoryEnd {
    /// Step after the spike that is partly refractory (0: none, the neuron
    /// integrates fully from the next step).
    partial_step: u32,
    /// `expm1(a)` and `exp(a)`, `a = (tau_ref - partial_step dt) / tau_rc`.
    expm1_a: f64,
    exp_a: f64,
}

impl RefractoryEnd {
    fn new(p: &LifParams, dt_s: f64, partial_step: f64) -> Self {
        let a = (p.tau_ref_s - partial_step * dt_s) / p.tau_rc_s;
        Self {
            partial_step: partial_step as u32,
            expm1_a: a.exp_m1(),
            exp_a: a.exp(),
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
    /// Spikes with overshoot ratio `y = (v - 1) / (J - 1)` at least this
    /// crossed early enough in the step to end their refractory period in
    /// `early`, the others in `late` (one step later).
    y_split: f64,
    early: RefractoryEnd,
    late: RefractoryEnd,
}

impl Stepper {
    pub(crate) fn new(kind: NeuronType, dt_s: f64) -> Self {
        let p = match kind {
            NeuronType::Lif(p) | NeuronType::LifRate(p) => p,
            _ => LifParams::default(),
        };
        let full_step_factor = (-dt_s / p.tau_rc_s).exp_m1();
        // tau_ref = (k0 + frac) dt. A spike at t_spike into the step ends its
        // refractory period tau_ref + t_spike later, inside step k0 after it
        // if t_spike <= (1 - frac) dt, else inside step k0 + 1.
        let k0 = (p.tau_ref_s / dt_s).floor();
        let early = RefractoryEnd::new(&p, dt_s, k0);
        let late = RefractoryEnd::new(&p, dt_s, k0 + 1.0);
        // t_spike = dt + tau_rc ln(1 - y), so the split in t_spike is one in y.
        let frac_a = (p.tau_ref_s - k0 * dt_s) / p.tau_rc_s;
        Self {
            kind,
            dt_s,
            full_step_factor,
            y_split: -(-frac_a).exp_m1(),
            early,
            late,
        }
    }

    /// Advances the population by one step with input currents `j`, writing
    /// outputs (spikes as amplitude/dt, or rates) to `out`. Returns how many
    /// neurons spiked (0 for rate models); their indices are in
    /// [`NeuronState::spiked`]. For LIF, `out` must be the buffer of the
    /// previous step (or zeros): only the entries that spiked then are cleared.
    #[inline]
    pub(crate) fn step(&self, j: &[f64], out: &mut [f64], state: &mut NeuronState) -> usize {
        match self.kind {
            NeuronType::Lif(p) => self.step_lif(&p, &Given(j), out, state),
            _ => self.step_other(j, out, state),
        }
    }

    /// [`Stepper::step`] with the currents computed on the fly by `j`.
    #[inline]
    pub(crate) fn step_with<C: Currents>(
        &self,
        j: &C,
        out: &mut [f64],
        state: &mut NeuronState,
    ) -> usize {
        if let NeuronType::Lif(p) = self.kind {
            return self.step_lif(&p, j, out, state);
        }
        let mut buf = std::mem::take(&mut state.scratch);
        buf.resize(j.len(), 0.0);
        j.fill(0, &mut buf);
        let count = self.step_other(&buf, out, state);
        state.scratch = buf;
        count
    }

    /// The models other than LIF, on given currents.
    fn step_other(&self, j: &[f64], out: &mut [f64], state: &mut NeuronState) -> usize {
        state.spiked.clear();
        match self.kind {
            NeuronType::Lif(_) => unreachable!("handled above"),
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
                        state.spiked.push(i as u32);
                    }
                }
                state.spiked.len()
            }
        }
    }

    /// Nengo's `LIF.step` (sub-step spike times, partial refractory periods).
    ///
    /// Equal, neuron by neuron and up to rounding, to Nengo's vectorised
    /// update, but arranged for speed: one straight pass integrates every
    /// neuron as if it were not refractory and notes which crossed threshold,
    /// a pass over the short list of refractory neurons redoes those (their
    /// voltage is 0 from the reset), and only the neurons that spiked get
    /// refractory bookkeeping.
    ///
    /// Nengo computes the spike time `t_spike = dt + tau_rc ln(1 - y)` with
    /// the overshoot ratio `y = (v - 1) / (J - 1)`, counts the refractory time
    /// `tau_ref + t_spike` down by dt per step and integrates the step in
    /// which it runs out for `delta = dt - remaining` with the factor
    /// `expm1(-delta / tau_rc)`. Substituting `t_spike` makes that factor
    /// `exp(a) (1 - y) - 1` with `a = (tau_ref - k dt) / tau_rc` for the
    /// k-th step after the spike, so the logarithm and the exponential cancel
    /// and a spike costs one division and one multiply-add.
    #[inline]
    fn step_lif<C: Currents>(
        &self,
        p: &LifParams,
        j: &C,
        out: &mut [f64],
        state: &mut NeuronState,
    ) -> usize {
        let min_v = p.min_voltage;
        let n = j.len();
        let f = self.full_step_factor;
        // Steps ahead a spike can reach: its fully and partly refractory ones.
        let rows = self.early.partial_step.max(self.late.partial_step).max(1) as usize;
        if state.factors.len() != rows * n {
            state.factors = vec![f; rows * n];
            state.phase = 0;
        }
        let v = &mut state.voltage[..n];
        let words = n.div_ceil(64);
        state.above.resize(words, 0);
        let above = &mut state.above[..words];
        // This step's factors; the row is reset to full steps for its next use,
        // `rows` steps ahead.
        let now = state.phase;
        let fac = &mut state.factors[now * n..(now + 1) * n];
        for (w, ((vs, fs), bits)) in v
            .chunks_mut(64)
            .zip(fac.chunks_mut(64))
            .zip(above.iter_mut())
            .enumerate()
        {
            *bits = j.integrate(w * 64, vs, fs, f, min_v);
        }
        state.phase = if now + 1 == rows { 0 } else { now + 1 };
        let spiked = &mut state.spiked;
        for &i in spiked.iter() {
            out[i as usize] = 0.0;
        }
        spiked.clear();
        let spike_out = p.amplitude / self.dt_s;
        for (w, &bits) in above.iter().enumerate() {
            let mut bits = bits;
            while bits != 0 {
                let i = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                spiked.push(i as u32);
                // How far past threshold, relative to the distance the step could go.
                let y = (v[i] - 1.0) / (j.at(i) - 1.0);
                out[i] = spike_out;
                v[i] = 0.0;
                let end = if y >= self.y_split {
                    &self.early
                } else {
                    &self.late
                };
                let k = end.partial_step as usize;
                if k > 0 {
                    // Row of the step d ahead (d <= rows), without a division.
                    let row = |d: usize| {
                        if now + d >= rows {
                            now + d - rows
                        } else {
                            now + d
                        }
                    };
                    // Held at 0 for steps 1..k (factor 0), then the partial step.
                    for d in 1..k {
                        state.factors[row(d) * n + i] = 0.0;
                    }
                    state.factors[row(k) * n + i] = (end.expm1_a - y * end.exp_a).clamp(f, 0.0);
                }
            }
        }
        spiked.len()
    }
}

/// Input currents of a population, read where they are needed: the dense
/// pass integrates them in one loop with the voltages; spikes and refractory
/// neurons read single entries (the same arithmetic, so the same bits).
pub(crate) trait Currents {
    /// Number of neurons.
    fn len(&self) -> usize;
    /// The current of neuron `i`.
    fn at(&self, i: usize) -> f64;
    /// Writes the currents of neurons `start..start + out.len()` to `out`.
    fn fill(&self, start: usize, out: &mut [f64]);
    /// Integrates one LIF step for neurons `start..start + v.len()` (at most
    /// 64): `v -= (J - v) fac`, floored at `min_v`, then resets `fac` to the
    /// full-step factor `f`. Returns the bits of the neurons above threshold.
    fn integrate(&self, start: usize, v: &mut [f64], fac: &mut [f64], f: f64, min_v: f64) -> u64;
}

/// The LIF constants of the dense pass, as vectors.
#[derive(Clone, Copy)]
struct Lanes {
    f: f64x4,
    min_v: f64x4,
    one: f64x4,
}

impl Lanes {
    #[inline(always)]
    fn new(f: f64, min_v: f64) -> Self {
        Self {
            f: f64x4::splat(f),
            min_v: f64x4::splat(min_v),
            one: f64x4::splat(1.0),
        }
    }

    /// One LIF step of four neurons (`v -= (J - v) fac`, floored at `min_v`,
    /// as [`lif_one`] lane by lane); resets `fac` and returns the threshold bits.
    #[inline(always)]
    fn step(&self, v: &mut [f64; 4], fac: &mut [f64; 4], j: f64x4) -> u64 {
        let v4 = f64x4::new(*v);
        let t = v4 - (j - v4) * f64x4::new(*fac);
        let t = floor_at(t, self.min_v);
        *v = t.to_array();
        *fac = self.f.to_array();
        u64::from(t.simd_gt(self.one).to_bitmask())
    }
}

/// `t < min ? min : t` per lane (NaN stays NaN, as in the scalar update).
#[inline(always)]
fn floor_at(t: f64x4, min: f64x4) -> f64x4 {
    // MAXPD(min, t) returns t unless min > t: exactly the scalar rule.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    return min.fast_max(t);
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    return t.simd_lt(min).select(min, t);
}

/// One LIF step of one neuron (factor `fac`, reset to `f`) and its threshold bit.
#[inline(always)]
fn lif_one(v: &mut f64, fac: &mut f64, j: f64, f: f64, min_v: f64) -> u64 {
    let nv = *v - (j - *v) * *fac;
    let nv = if nv < min_v { min_v } else { nv };
    *v = nv;
    *fac = f;
    u64::from(nv > 1.0)
}

/// Currents given as a slice.
pub(crate) struct Given<'a>(pub(crate) &'a [f64]);

impl Currents for Given<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.0.len()
    }

    #[inline(always)]
    fn at(&self, i: usize) -> f64 {
        self.0[i]
    }

    #[inline(always)]
    fn fill(&self, start: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.0[start..start + out.len()]);
    }

    #[inline(always)]
    fn integrate(&self, start: usize, v: &mut [f64], fac: &mut [f64], f: f64, min_v: f64) -> u64 {
        let j = &self.0[start..start + v.len()];
        let lanes = Lanes::new(f, min_v);
        let mut bits = 0;
        let (vq, vr) = v.as_chunks_mut::<4>();
        let (fq, fr) = fac.as_chunks_mut::<4>();
        let (jq, jr) = j.as_chunks::<4>();
        let mut k = 0;
        for ((v4, f4), j4) in vq.iter_mut().zip(fq).zip(jq) {
            bits |= lanes.step(v4, f4, f64x4::new(*j4)) << k;
            k += 4;
        }
        for ((vi, fi), &ji) in vr.iter_mut().zip(fr).zip(jr) {
            bits |= lif_one(vi, fi, ji, f, min_v) << k;
            k += 1;
        }
        bits
    }
}

/// Currents of a one-dimensional ensemble: `J = bias + e x`.
pub(crate) struct Encoded1<'a> {
    /// Biases.
    pub(crate) bias: &'a [f64],
    /// Gain-scaled encoders (one per neuron).
    pub(crate) enc: &'a [f64],
    /// The represented value.
    pub(crate) x: f64,
}

impl Currents for Encoded1<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.bias.len()
    }

    #[inline(always)]
    fn at(&self, i: usize) -> f64 {
        self.bias[i] + self.enc[i] * self.x
    }

    #[inline(always)]
    fn fill(&self, start: usize, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.at(start + k);
        }
    }

    #[inline(always)]
    fn integrate(&self, start: usize, v: &mut [f64], fac: &mut [f64], f: f64, min_v: f64) -> u64 {
        let end = start + v.len();
        let (b, e, x) = (&self.bias[start..end], &self.enc[start..end], self.x);
        let (lanes, x4) = (Lanes::new(f, min_v), f64x4::splat(x));
        let mut bits = 0;
        let (vq, vr) = v.as_chunks_mut::<4>();
        let (fq, fr) = fac.as_chunks_mut::<4>();
        let ((bq, br), (eq, er)) = (b.as_chunks::<4>(), e.as_chunks::<4>());
        let mut k = 0;
        for (((v4, f4), b4), e4) in vq.iter_mut().zip(fq).zip(bq).zip(eq) {
            let j = f64x4::new(*b4) + f64x4::new(*e4) * x4;
            bits |= lanes.step(v4, f4, j) << k;
            k += 4;
        }
        for (((vi, fi), &bi), &ei) in vr.iter_mut().zip(fr).zip(br).zip(er) {
            bits |= lif_one(vi, fi, bi + ei * x, f, min_v) << k;
            k += 1;
        }
        bits
    }
}

/// Currents of a two-dimensional ensemble: `J = bias + e0 x0 + e1 x1`.
pub(crate) struct Encoded2<'a> {
    /// Biases.
    pub(crate) bias: &'a [f64],
    /// Gain-scaled encoders along the first dimension.
    pub(crate) enc0: &'a [f64],
    /// Gain-scaled encoders along the second dimension.
    pub(crate) enc1: &'a [f64],
    /// The represented value.
    pub(crate) x: [f64; 2],
}

impl Currents for Encoded2<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.bias.len()
    }

    #[inline(always)]
    fn at(&self, i: usize) -> f64 {
        self.bias[i] + self.enc0[i] * self.x[0] + self.enc1[i] * self.x[1]
    }

    #[inline(always)]
    fn fill(&self, start: usize, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.at(start + k);
        }
    }

    #[inline(always)]
    fn integrate(&self, start: usize, v: &mut [f64], fac: &mut [f64], f: f64, min_v: f64) -> u64 {
        let end = start + v.len();
        let b = &self.bias[start..end];
        let (e0, e1) = (&self.enc0[start..end], &self.enc1[start..end]);
        let [x0, x1] = self.x;
        let lanes = Lanes::new(f, min_v);
        let (x04, x14) = (f64x4::splat(x0), f64x4::splat(x1));
        let mut bits = 0;
        let (vq, vr) = v.as_chunks_mut::<4>();
        let (fq, fr) = fac.as_chunks_mut::<4>();
        let (bq, br) = b.as_chunks::<4>();
        let ((e0q, e0r), (e1q, e1r)) = (e0.as_chunks::<4>(), e1.as_chunks::<4>());
        let mut k = 0;
        for ((((v4, f4), b4), e04), e14) in vq.iter_mut().zip(fq).zip(bq).zip(e0q).zip(e1q) {
            let j = f64x4::new(*b4) + f64x4::new(*e04) * x04 + f64x4::new(*e14) * x14;
            bits |= lanes.step(v4, f4, j) << k;
            k += 4;
        }
        for ((((vi, fi), &bi), &e0i), &e1i) in vr.iter_mut().zip(fr).zip(br).zip(e0r).zip(e1r) {
            bits |= lif_one(vi, fi, bi + e0i * x0 + e1i * x1, f, min_v) << k;
            k += 1;
        }
        bits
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_lif_equals_nengo_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let lif = |tau_rc_s, tau_ref_s, min_voltage| LifParams {
            tau_rc_s,
            tau_ref_s,
            min_voltage,
            amplitude: 1.0,
        };
        for (p, dt) in [
            (LifParams::default(), 0.001),
            (lif(0.02, 0.0, -0.5), 0.001),
            (lif(0.005, 0.002, 0.0), 0.002),
            // Refractory periods that are not whole steps, shorter than a step,
            // and a large dt / tau_rc.
            (lif(0.02, 0.0025, 0.0), 0.001),
            (lif(0.02, 0.0004, -1.0), 0.001),
            (lif(0.01, 0.003, 0.0), 0.0007),
            (lif(0.002, 0.001, 0.0), 0.001),
        ] {
            // More than one 64-neuron word, and a partial last word.
            let n = 150;
            let stepper = Stepper::new(NeuronType::Lif(p), dt);
            let v0: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
            // `free` runs on its own; `synced` restarts each step from Nengo's
            // voltages, so it measures the rounding of a single step.
            let mut free = NeuronState::new(v0.clone());
            let mut synced = NeuronState::new(v0.clone());
            let (mut v, mut r) = (v0, vec![0.0; n]);
            let (mut out_fast, mut out_ref) = (vec![0.0; n], vec![0.0; n]);
            let mut spikes = 0;
            for step in 0..2000 {
                // Random currents each step exercise every refractory case;
                // held currents (every other block of 100 steps) regular
                // firing, down to just above threshold.
                let j: Vec<f64> = if step / 100 % 2 == 0 {
                    (0..n).map(|_| rng.random_range(-2.0..30.0)).collect()
                } else {
                    (0..n).map(|i| 0.95 + 0.002 * (i * i) as f64).collect()
                };
                nengo_lif_reference(&p, dt, &j, &mut out_ref, &mut v, &mut r);
                let fired: Vec<u32> = (0..n as u32)
                    .filter(|&i| out_ref[i as usize] > 0.0)
                    .collect();
                spikes += fired.len();
                stepper.step(&j, &mut out_fast, &mut synced);
                assert_eq!(out_fast, out_ref, "{p:?} dt {dt} step {step}");
                assert_eq!(synced.spiked(), fired);
                for ((a, b), ji) in synced.voltage.iter_mut().zip(&v).zip(&j) {
                    // Nengo's refractory time cancels (dt + tau_rc ln(1 - y) is
                    // small for an early spike), ours does not: a partial step's
                    // -J factor differs by J times some ulps of dt / tau_rc
                    // (and a spike in that step carries it into the next
                    // factor), tens of ulps in all.
                    let tol = 64.0 * f64::EPSILON * (dt / p.tau_rc_s * ji.abs() + b.abs().max(1.0));
                    assert!(
                        (*a - b).abs() <= tol,
                        "{p:?} dt {dt} step {step}: v {a} vs {b}"
                    );
                    *a = *b;
                }
                // Rounding differences stay rounding: same spikes, close
                // voltages over the whole run. (A spike turns an ulp of v into
                // J_next / (J - 1) ulps, in both updates alike.)
                stepper.step(&j, &mut out_fast, &mut free);
                assert_eq!(out_fast, out_ref, "free run: {p:?} dt {dt} step {step}");
                for (a, b) in free.voltage.iter().zip(&v) {
                    assert!(
                        (a - b).abs() <= 1e-10,
                        "free run: {p:?} dt {dt} step {step}: v {a} vs {b}"
                    );
                }
            }
            assert!(spikes > 10 * n, "{p:?}: only {spikes} spikes");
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
            .map(|_| stepper.step(&[2.0], &mut out, &mut state))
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
                .map(|_| stepper.step(&[j], &mut out, &mut state))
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
