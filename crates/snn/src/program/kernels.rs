//! The per-step maths of each native operator, as Nengo 4.1 computes it.
//!
//! Every kernel gathers its operands into the op's own buffers, computes, and
//! scatters the results: views of one base may overlap without aliasing
//! trouble, and the order of reads and writes is Nengo's.

use super::{FilterKind, HostIo, NeuronKind, Op, WriteMode};
use crate::error::SnnError;

pub(super) fn run<H>(
    op: &mut Op,
    mem: &mut [Vec<f64>],
    dt: f64,
    k: usize,
    step_no: u64,
    host: &mut H,
) -> Result<(), SnnError>
where
    H: FnMut(usize, &mut HostIo) -> Result<(), SnnError>,
{
    match op {
        Op::TimeUpdate { step, time } => {
            let mut s = Vec::with_capacity(1);
            step.gather(mem, &mut s);
            let next = s[0] + 1.0;
            step.scatter(mem, &[next]);
            time.scatter(mem, &[next * dt]);
        }
        Op::Reset { dst, value } => match &dst.layout {
            super::Layout::Range { start, len } => {
                mem[dst.base][*start..*start + *len].fill(*value)
            }
            super::Layout::Index(ix) => {
                let b = &mut mem[dst.base];
                for &i in ix {
                    b[i] = *value;
                }
            }
        },
        Op::Copy {
            src,
            dst,
            inc,
            scratch,
        } => {
            src.gather(mem, scratch);
            if scratch.len() == 1 && dst.len() != 1 {
                let v = scratch[0];
                scratch.resize(dst.len(), v);
            }
            if *inc {
                // Element by element, so repeated destinations accumulate (np.add.at).
                let b = &mut mem[dst.base];
                match &dst.layout {
                    super::Layout::Range { start, len } => {
                        for (d, s) in b[*start..*start + *len].iter_mut().zip(scratch.iter()) {
                            *d += *s;
                        }
                    }
                    super::Layout::Index(ix) => {
                        for (&i, s) in ix.iter().zip(scratch.iter()) {
                            b[i] += *s;
                        }
                    }
                }
            } else {
                dst.scatter(mem, scratch);
            }
        }
        Op::ElementwiseInc {
            a,
            x,
            y,
            y2,
            a2,
            x2,
            buf,
        } => {
            let [ab, xb, yb] = buf;
            a.gather(mem, ab);
            x.gather(mem, xb);
            y.gather(mem, yb);
            let at = |s: [usize; 2], i: usize, j: usize| {
                let ii = if s[0] == 1 { 0 } else { i };
                let jj = if s[1] == 1 { 0 } else { j };
                ii * s[1] + jj
            };
            for i in 0..y2[0] {
                for j in 0..y2[1] {
                    yb[i * y2[1] + j] += ab[at(*a2, i, j)] * xb[at(*x2, i, j)];
                }
            }
            y.scatter(mem, yb);
        }
        Op::DotInc { a, x, y, cols, buf } => {
            let [ab, xb, yb] = buf;
            x.gather(mem, xb);
            y.gather(mem, yb);
            // A is read in place when it is contiguous (the usual, large case).
            let a_slice: &[f64] = match &a.layout {
                super::Layout::Range { start, len } => &mem[a.base][*start..*start + *len],
                super::Layout::Index(_) => {
                    a.gather(mem, ab);
                    &ab[..]
                }
            };
            match cols {
                Some(n) => {
                    let n = *n;
                    if n > 0 {
                        for (yi, row) in yb.iter_mut().zip(a_slice.chunks_exact(n)) {
                            let mut acc = 0.0;
                            for (aij, xj) in row.iter().zip(xb.iter()) {
                                acc += aij * xj;
                            }
                            *yi += acc;
                        }
                    }
                }
                None => {
                    if a_slice.len() == 1 {
                        let s = a_slice[0];
                        for (yi, xi) in yb.iter_mut().zip(xb.iter()) {
                            *yi += s * xi;
                        }
                    } else {
                        let s = xb[0];
                        for (yi, ai) in yb.iter_mut().zip(a_slice) {
                            *yi += ai * s;
                        }
                    }
                }
            }
            y.scatter(mem, yb);
        }
        Op::Neurons {
            kind,
            j,
            output,
            voltage,
            refractory,
            buf,
        } => {
            let [jb, ob, vb, rb] = buf;
            j.gather(mem, jb);
            if jb.iter().any(|v| v.is_nan()) {
                return Err(SnnError::NonFiniteState {
                    what: "neuron input current",
                    op: k,
                    step: step_no,
                });
            }
            ob.clear();
            ob.resize(jb.len(), 0.0);
            if let Some(v) = voltage {
                v.gather(mem, vb);
            }
            if let Some(r) = refractory {
                r.gather(mem, rb);
            }
            match *kind {
                NeuronKind::Lif {
                    tau_rc,
                    tau_ref,
                    min_voltage,
                    amplitude,
                } => lif(dt, tau_rc, tau_ref, min_voltage, amplitude, jb, ob, vb, rb),
                NeuronKind::LifRate {
                    tau_rc,
                    tau_ref,
                    amplitude,
                } => lif_rate(tau_rc, tau_ref, amplitude, jb, ob),
                NeuronKind::RectifiedLinear { amplitude } => {
                    for (o, &jv) in ob.iter_mut().zip(jb.iter()) {
                        *o = amplitude * jv.max(0.0);
                    }
                }
                NeuronKind::SpikingRectifiedLinear { amplitude } => {
                    spiking_relu(dt, amplitude, jb, ob, vb)
                }
            }
            output.scatter(mem, ob);
            if let Some(v) = voltage {
                v.scatter(mem, vb);
            }
            if let Some(r) = refractory {
                r.scatter(mem, rb);
            }
        }
        Op::LinearFilter {
            input,
            output,
            state,
            filter,
            mode,
            buf,
        } => {
            let [ub, xb, yb, tb] = buf;
            input.gather(mem, ub);
            state.gather(mem, xb);
            let n = ub.len();
            yb.clear();
            match filter {
                FilterKind::NoX { d } => yb.extend(ub.iter().map(|u| *d * u)),
                FilterKind::OneX { a, b } => {
                    for (x, u) in xb.iter_mut().zip(ub.iter()) {
                        *x = *a * *x + *b * u;
                    }
                    yb.extend_from_slice(xb);
                }
                FilterKind::NoD { a, b, c } => {
                    advance(a, b, xb, ub, tb, n);
                    output_of(c, xb, n, yb);
                }
                FilterKind::General { a, b, c, d } => {
                    output_of(c, xb, n, yb);
                    for (y, u) in yb.iter_mut().zip(ub.iter()) {
                        *y += *d * u;
                    }
                    advance(a, b, xb, ub, tb, n);
                }
            }
            if !xb.is_empty() {
                state.scatter(mem, xb);
            }
            match mode {
                WriteMode::Set | WriteMode::Update => output.scatter(mem, yb),
                WriteMode::Inc => {
                    output.gather(mem, tb);
                    for (t, y) in tb.iter_mut().zip(yb.iter()) {
                        *t += y;
                    }
                    output.scatter(mem, tb);
                }
            }
        }
        Op::Host {
            id,
            inputs,
            outputs,
            io,
        } => {
            for (v, b) in inputs.iter().zip(io.inputs.iter_mut()) {
                v.gather(mem, b);
            }
            for o in &mut io.outputs {
                o.clear();
            }
            host(*id, io)?;
            for (v, b) in outputs.iter().zip(&io.outputs) {
                if b.len() != v.len() {
                    return Err(SnnError::BadProgram {
                        op: format!("op {k} (Host {id})"),
                        problem: format!(
                            "callback returned {} values for an output of {}",
                            b.len(),
                            v.len()
                        ),
                    });
                }
                v.scatter(mem, b);
            }
        }
    }
    Ok(())
}

/// Nengo's `LIF.step` on one population.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn lif(
    dt: f64,
    tau_rc: f64,
    tau_ref: f64,
    min_voltage: f64,
    amplitude: f64,
    j: &[f64],
    out: &mut [f64],
    v: &mut [f64],
    r: &mut [f64],
) {
    let spike = amplitude / dt;
    // expm1(-delta / tau_rc) for the two common deltas, computed once per
    // step: the whole step (dt, a neuron out of its refractory period) and
    // none (still refractory, expm1(-0) = -0). The same calls with the same
    // arguments, so the same bits as calling it per neuron.
    let whole = (-dt / tau_rc).exp_m1();
    let none = (-0.0f64 / tau_rc).exp_m1();
    for i in 0..j.len() {
        let ref_t = r[i] - dt;
        // clip(dt - refractory_time, 0, dt)
        let delta = (dt - ref_t).clamp(0.0, dt);
        let e = if delta == dt {
            whole
        } else if delta == 0.0 {
            none
        } else {
            (-delta / tau_rc).exp_m1()
        };
        let mut volt = v[i] - (j[i] - v[i]) * e;
        let spiked = volt > 1.0;
        out[i] = if spiked { spike } else { 0.0 };
        let mut ref_new = ref_t;
        if spiked {
            let t_spike = dt + tau_rc * (-(volt - 1.0) / (j[i] - 1.0)).ln_1p();
            ref_new = tau_ref + t_spike;
        }
        if volt < min_voltage {
            volt = min_voltage;
        }
        if spiked {
            volt = 0.0;
        }
        v[i] = volt;
        r[i] = ref_new;
    }
}

/// Nengo's `LIFRate.step`.
fn lif_rate(tau_rc: f64, tau_ref: f64, amplitude: f64, j: &[f64], out: &mut [f64]) {
    for (o, &jv) in out.iter_mut().zip(j) {
        let jj = jv - 1.0;
        *o = if jj > 0.0 {
            amplitude / (tau_ref + tau_rc * (1.0 / jj).ln_1p())
        } else {
            0.0
        };
    }
}

/// Nengo's `SpikingRectifiedLinear.step`.
#[allow(clippy::needless_range_loop)]
fn spiking_relu(dt: f64, amplitude: f64, j: &[f64], out: &mut [f64], v: &mut [f64]) {
    let scale = amplitude / dt;
    for i in 0..j.len() {
        v[i] += j[i].max(0.0) * dt;
        let n = v[i].floor();
        out[i] = scale * n;
        v[i] -= n;
    }
}

/// `X = A X + B u` for state `X` of shape `(nx, n)`, row-major.
fn advance(a: &[f64], b: &[f64], x: &mut [f64], u: &[f64], tmp: &mut Vec<f64>, n: usize) {
    let nx = b.len();
    tmp.clear();
    tmp.resize(nx * n, 0.0);
    for r in 0..nx {
        for col in 0..n {
            let mut acc = 0.0;
            for l in 0..nx {
                acc += a[r * nx + l] * x[l * n + col];
            }
            tmp[r * n + col] = acc + b[r] * u[col];
        }
    }
    x.copy_from_slice(tmp);
}

/// `y = C X` for state `X` of shape `(nx, n)`.
fn output_of(c: &[f64], x: &[f64], n: usize, y: &mut Vec<f64>) {
    y.clear();
    for col in 0..n {
        let mut acc = 0.0;
        for (l, cl) in c.iter().enumerate() {
            acc += cl * x[l * n + col];
        }
        y.push(acc);
    }
}
