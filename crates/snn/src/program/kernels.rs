//! The per-step maths of each native operator, as Nengo 4.1 computes it.
//!
//! An op whose views are contiguous, with each written view in a base of its
//! own (`inplace`, decided when the program is compiled; Nengo's optimizer
//! makes most ops so), computes on the memory directly: the written bases are
//! taken out of the memory (an O(1) swap) while the others are read. Any
//! other op gathers its operands into its own buffers, computes, and scatters
//! the results, so views of one base may overlap without aliasing trouble.
//! Both paths do the same arithmetic in the same order.

use super::team::Team;
use super::{FilterKind, HostIo, Layout, NeuronKind, Op, View, WriteMode};

/// The elements of a contiguous view.
fn span(v: &View) -> std::ops::Range<usize> {
    match &v.layout {
        Layout::Range { start, len } => *start..*start + *len,
        // In-place ops have contiguous views only (`in_place`).
        Layout::Index(_) => 0..0,
    }
}

fn read<'a>(mem: &'a [Vec<f64>], v: &View) -> &'a [f64] {
    &mem[v.base][span(v)]
}

/// A view's elements: in the memory when it is contiguous (the usual,
/// large case of a matrix), else gathered into `buf`.
fn read_or_gather<'a>(mem: &'a [Vec<f64>], v: &View, buf: &'a mut Vec<f64>) -> &'a [f64] {
    match &v.layout {
        Layout::Range { .. } => read(mem, v),
        Layout::Index(_) => {
            v.gather(mem, buf);
            buf
        }
    }
}

/// Runs `f` with the bases `outs` taken out of `mem`: `f` reads the other
/// bases from the memory and writes the taken ones; they go back after.
fn with_taken<const N: usize, R>(
    mem: &mut [Vec<f64>],
    outs: [usize; N],
    f: impl FnOnce(&[Vec<f64>], &mut [Vec<f64>; N]) -> R,
) -> R {
    let mut taken = outs.map(|b| std::mem::take(&mut mem[b]));
    let r = f(mem, &mut taken);
    for (b, v) in outs.into_iter().zip(taken) {
        mem[b] = v;
    }
    r
}
use crate::error::SnnError;
use multiversion::multiversion;

pub(super) fn run<H>(
    op: &mut Op,
    mem: &mut [Vec<f64>],
    team: &mut Team,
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
            let next = mem[step.base][step.first()] + 1.0;
            mem[step.base][step.first()] = next;
            mem[time.base][time.first()] = next * dt;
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
            inplace: true,
            ..
        } => with_taken(mem, [dst.base], |mem, [d]| {
            let s = read(mem, src);
            let d = &mut d[span(dst)];
            let (scalar, inc) = (s.len() == 1 && d.len() != 1, *inc);
            rows(team, d, &|at, d| {
                let s = if scalar { s } else { &s[at..at + d.len()] };
                match (scalar, inc) {
                    (true, false) => d.fill(s[0]),
                    (true, true) => d.iter_mut().for_each(|d| *d += s[0]),
                    (false, false) => d.copy_from_slice(s),
                    (false, true) => d.iter_mut().zip(s).for_each(|(d, s)| *d += *s),
                }
            })
        }),
        Op::Copy {
            src,
            dst,
            inc,
            scratch,
            ..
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
            inplace: true,
            ..
        } => with_taken(mem, [y.base], |mem, [yv]| {
            let yb = &mut yv[span(y)];
            elementwise(read(mem, a), *a2, read(mem, x), *x2, yb, *y2);
        }),
        Op::ElementwiseInc {
            a,
            x,
            y,
            y2,
            a2,
            x2,
            buf,
            ..
        } => {
            let [ab, xb, yb] = buf;
            a.gather(mem, ab);
            x.gather(mem, xb);
            y.gather(mem, yb);
            elementwise(ab, *a2, xb, *x2, yb, *y2);
            y.scatter(mem, yb);
        }
        Op::DotInc {
            a,
            x,
            y,
            cols,
            inplace: true,
            ..
        } => with_taken(mem, [y.base], |mem, [yv]| {
            let (a, x, cols, y) = (read(mem, a), read(mem, x), *cols, &mut yv[span(y)]);
            match cols {
                // Few long rows (a decoder's): their blocks on the team.
                Some(n) if few_long_rows(y.len(), n) => {
                    long_dots(team, y, false, &|i| Some((&a[i * n..(i + 1) * n], x)))
                }
                _ => rows(team, y, &|at, y| dot_inc(a, x, y, cols, at)),
            }
        }),
        Op::DotInc {
            a, x, y, cols, buf, ..
        } => {
            let [ab, xb, yb] = buf;
            x.gather(mem, xb);
            y.gather(mem, yb);
            dot_inc(read_or_gather(mem, a, ab), xb, yb, *cols, 0);
            y.scatter(mem, yb);
        }
        Op::BsrDotInc {
            a,
            x,
            y,
            block,
            indices,
            indptr,
            one_a_row,
            inplace: true,
            buf,
        } => with_taken(mem, [y.base], |mem, [yv]| {
            let (a, x, y, block) = (read(mem, a), read(mem, x), &mut yv[span(y)], *block);
            let [rows_b, cols_b] = block;
            if *one_a_row && few_long_rows(y.len(), cols_b) {
                // Few long rows (the merged decoders: a block a
                // population): their blocks on the team.
                long_dots(team, y, true, &|g| {
                    let (i, r0) = (g / rows_b, g % rows_b);
                    (indptr[i + 1] > indptr[i]).then(|| {
                        let k = indptr[i];
                        let at = k * rows_b * cols_b + r0 * cols_b;
                        let xb = indices[k] * cols_b;
                        (&a[at..at + cols_b], &x[xb..xb + cols_b])
                    })
                });
            } else if *one_a_row {
                // Block rows of at most one block (the optimizer's block
                // diagonals): each row of the product is one row's dot, so
                // the rows split over the team with no scratch.
                rows(team, y, &|at, y| {
                    bsr_inc(a, x, y, at, block, indices, indptr, &mut Vec::new())
                });
            } else {
                bsr_inc(a, x, y, 0, block, indices, indptr, &mut buf[3]);
            }
        }),
        Op::BsrDotInc {
            a,
            x,
            y,
            block,
            indices,
            indptr,
            buf,
            ..
        } => {
            let [ab, xb, yb, inc] = buf;
            x.gather(mem, xb);
            y.gather(mem, yb);
            let a = read_or_gather(mem, a, ab);
            bsr_inc(a, xb, yb, 0, *block, indices, indptr, inc);
            y.scatter(mem, yb);
        }
        Op::Neurons {
            kind,
            j,
            output,
            voltage,
            refractory,
            inplace: true,
            scratch,
            ..
        } => {
            let (kind, j, out) = (*kind, &*j, &*output);
            // The population's step on views of the memory; `v` and `r`
            // empty for models without them.
            let mut step = |j: &[f64], o: &mut [f64], v: &mut [f64], r: &mut [f64]| {
                population(team, kind, dt, j, o, v, r, scratch)
            };
            let stepped = match (voltage, refractory) {
                (Some(vv), Some(rv)) => {
                    with_taken(mem, [out.base, vv.base, rv.base], |mem, [o, v, r]| {
                        step(
                            read(mem, j),
                            &mut o[span(out)],
                            &mut v[span(vv)],
                            &mut r[span(rv)],
                        )
                    })
                }
                (Some(vv), None) => with_taken(mem, [out.base, vv.base], |mem, [o, v]| {
                    step(read(mem, j), &mut o[span(out)], &mut v[span(vv)], &mut [])
                }),
                _ => with_taken(mem, [out.base], |mem, [o]| {
                    step(read(mem, j), &mut o[span(out)], &mut [], &mut [])
                }),
            };
            stepped.map_err(|_| nan_current(k, step_no))?;
        }
        Op::Neurons {
            kind,
            j,
            output,
            voltage,
            refractory,
            buf,
            scratch,
            ..
        } => {
            let [jb, ob, vb, rb] = buf;
            j.gather(mem, jb);
            ob.clear();
            ob.resize(jb.len(), 0.0);
            if let Some(v) = voltage {
                v.gather(mem, vb);
            }
            if let Some(r) = refractory {
                r.gather(mem, rb);
            }
            population(team, *kind, dt, jb, ob, vb, rb, scratch)
                .map_err(|_| nan_current(k, step_no))?;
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
            inplace,
            buf,
        } => {
            let [ub, xb, ob, yb, tb] = buf;
            let stateful = filter.order() > 0;
            match (*inplace, stateful) {
                (true, true) => with_taken(mem, [output.base, state.base], |mem, [o, x]| {
                    let (o, x) = (&mut o[span(output)], &mut x[span(state)]);
                    filter_step(filter, *mode, read(mem, input), x, o, yb, tb);
                }),
                (true, false) => with_taken(mem, [output.base], |mem, [o]| {
                    let o = &mut o[span(output)];
                    filter_step(filter, *mode, read(mem, input), &mut [], o, yb, tb);
                }),
                (false, _) => {
                    input.gather(mem, ub);
                    state.gather(mem, xb);
                    output.gather(mem, ob);
                    filter_step(filter, *mode, ub, xb, ob, yb, tb);
                    if stateful {
                        state.scatter(mem, xb);
                    }
                    output.scatter(mem, ob);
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

/// Any NaN (a fold with no early exit, so it vectorises).
fn has_nan(x: &[f64]) -> bool {
    x.iter().fold(false, |any, v| any | v.is_nan())
}

fn nan_current(op: usize, step: u64) -> SnnError {
    SnnError::NonFiniteState {
        what: "neuron input current",
        op,
        step,
    }
}

/// The neurons of a part of a population, about: a part is some
/// microseconds of work, so a thread's taking it (an atomic increment) and
/// the slower thread's last part are small against it.
const PART: usize = 1024;

/// How many parts a population of `n` neurons is split into on a team of
/// `threads`: one on one thread.
pub(super) fn parts(n: usize, threads: usize) -> usize {
    if threads == 1 { 1 } else { (n / PART).max(1) }
}

/// `f(at, part)` on the parts of `y` (rows `at..at + part.len()`) on
/// `team`: [`parts`] of whole cache lines (8 rows). For an op whose rows
/// are computed each on its own, so the split changes no bit.
pub(super) fn rows(team: &mut Team, y: &mut [f64], f: &(impl Fn(usize, &mut [f64]) + Sync)) {
    let n = y.len();
    let parts = parts(n, team.threads());
    if parts == 1 {
        return f(0, y);
    }
    let size = n.div_ceil(parts).next_multiple_of(8);
    let mut items: Vec<(usize, &mut [f64])> = y
        .chunks_mut(size)
        .enumerate()
        .map(|(k, part)| (k * size, part))
        .collect();
    team.for_each(&mut items, &|(at, part): &mut (usize, &mut [f64])| {
        f(*at, part)
    });
}

/// A population's step on `team`: split into [`parts`] of whole cache lines
/// (8 neurons), each stepped by [`neurons`] (every neuron's step depends on
/// that neuron alone, so the split changes no bit). `Err` if an input
/// current is NaN: the parts with one are not stepped, the others are (the
/// step is left partly done, as on any error).
#[allow(clippy::too_many_arguments)]
fn population(
    team: &mut Team,
    kind: NeuronKind,
    dt: f64,
    j: &[f64],
    out: &mut [f64],
    v: &mut [f64],
    r: &mut [f64],
    scratch: &mut Vec<Scratch>,
) -> Result<(), NanCurrent> {
    let n = j.len();
    let parts = parts(n, team.threads());
    if scratch.len() < parts {
        scratch.resize_with(parts, Default::default);
    }
    if parts == 1 {
        if has_nan(j) {
            return Err(NanCurrent);
        }
        let scratch = &mut scratch[0];
        neurons(
            kind,
            dt,
            &mut Part {
                j,
                out,
                v,
                r,
                scratch,
                nan: false,
            },
        );
        return Ok(());
    }
    /// The first `m` of `x` (empty if `x` is), `x` left with the rest.
    fn head<'a>(x: &mut &'a mut [f64], m: usize) -> &'a mut [f64] {
        if x.is_empty() {
            return &mut [];
        }
        let (h, t) = std::mem::take(x).split_at_mut(m);
        *x = t;
        h
    }
    let size = n.div_ceil(parts).next_multiple_of(8);
    let (mut j, mut out, mut v, mut r) = (j, &mut out[..n], v, r);
    let mut items = Vec::with_capacity(parts);
    for scratch in scratch.iter_mut() {
        if j.is_empty() {
            break;
        }
        let m = size.min(j.len());
        let (jh, jt) = j.split_at(m);
        j = jt;
        items.push(Part {
            j: jh,
            out: head(&mut out, m),
            v: head(&mut v, m),
            r: head(&mut r, m),
            scratch,
            nan: false,
        });
    }
    team.for_each(&mut items, &|p: &mut Part| {
        p.nan = has_nan(p.j);
        if !p.nan {
            neurons(kind, dt, p)
        }
    });
    if items.iter().any(|p| p.nan) {
        return Err(NanCurrent);
    }
    Ok(())
}

/// A NaN among a population's input currents.
struct NanCurrent;

/// A population's neurons, or a part of them: input currents, outputs,
/// voltages and refractory times (both empty for models without them).
struct Part<'a> {
    j: &'a [f64],
    out: &'a mut [f64],
    v: &'a mut [f64],
    r: &'a mut [f64],
    scratch: &'a mut Scratch,
    /// Set when `j` has a NaN (the part is then not stepped).
    nan: bool,
}

/// One step of a population; `v` and `r` are empty for models without them.
///
/// [`neurons_body`] compiled for the CPU the code was built for and for
/// AVX2, picked at run time ([`multiversion`](macro@multiversion)): with AVX2 the first pass of
/// [`lif`] and its second pass's loop of [`lif_marked`] work on four
/// neurons an instruction. The same arithmetic in the same order (no fused
/// multiply-add), so the same bits.
fn neurons(kind: NeuronKind, dt: f64, p: &mut Part) {
    #[cfg(test)]
    if BASELINE.load(std::sync::atomic::Ordering::Relaxed) {
        return neurons_body(kind, dt, p);
    }
    neurons_any(kind, dt, p)
}

/// Set by a test to step populations with [`neurons_body`] as built for
/// the baseline CPU, not the run-time pick.
#[cfg(test)]
pub(super) static BASELINE: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

#[multiversion(targets("x86_64+avx2"))]
fn neurons_any(kind: NeuronKind, dt: f64, p: &mut Part) {
    neurons_body(kind, dt, p)
}

/// [`neurons`]' work (inlined into each of its compilations).
#[inline(always)]
fn neurons_body(kind: NeuronKind, dt: f64, part: &mut Part) {
    let (j, out, v, r) = (part.j, &mut *part.out, &mut *part.v, &mut *part.r);
    let scratch = &mut *part.scratch;
    match kind {
        NeuronKind::Lif {
            tau_rc,
            tau_ref,
            min_voltage,
            amplitude,
        } => {
            let p = LifParams {
                dt,
                whole: (-dt / tau_rc).exp_m1(),
                none: (-0.0f64 / tau_rc).exp_m1(),
                small: dt / tau_rc <= SMALL,
                tau_rc,
                tau_ref,
                min_voltage,
                amplitude,
            };
            lif(&p, j, out, v, r, scratch)
        }
        NeuronKind::LifRate {
            tau_rc,
            tau_ref,
            amplitude,
        } => lif_rate(tau_rc, tau_ref, amplitude, j, out),
        NeuronKind::RectifiedLinear { amplitude } => {
            for (o, &jv) in out.iter_mut().zip(j) {
                *o = amplitude * jv.max(0.0);
            }
        }
        NeuronKind::SpikingRectifiedLinear { amplitude } => spiking_relu(dt, amplitude, j, out, v),
    }
}

struct LifParams {
    dt: f64,
    /// `expm1(-dt / tau_rc)`, a whole step.
    whole: f64,
    /// `expm1(-0 / tau_rc)`, no step (still refractory).
    none: f64,
    /// `dt / tau_rc <= SMALL`: the second pass uses [`lif_marked`].
    small: bool,
    tau_rc: f64,
    tau_ref: f64,
    min_voltage: f64,
    amplitude: f64,
}

/// Nengo's `LIF.step` for one neuron, every case (the reference form),
/// with its `expm1` and `log1p`:
///
/// ```text
/// refractory_time -= dt
/// delta_t = clip(dt - refractory_time, 0, dt)
/// voltage -= (J - voltage) * expm1(-delta_t / tau_rc)
/// spiked = voltage > 1; output = spiked * amplitude / dt
/// t_spike = dt + tau_rc * log1p(-(voltage - 1) / (J - 1))   (spiked only)
/// voltage[voltage < min_voltage] = min_voltage; voltage[spiked] = 0
/// refractory_time[spiked] = tau_ref + t_spike
/// ```
///
/// Both functions are called and one result kept, with no branch, so a
/// loop over neurons vectorises. `expm1` of the two common arguments is
/// computed once a step (the same call on the same argument, so the same
/// bits). Returns the output, voltage and refractory time, whether the
/// neuron spiked, and the `log1p` argument.
#[inline(always)]
fn lif_step(
    p: &LifParams,
    j: f64,
    v0: f64,
    r0: f64,
    expm1: impl Fn(f64) -> f64,
    log1p: impl Fn(f64) -> f64,
) -> (f64, f64, f64, bool, f64) {
    let dt = p.dt;
    let ref_t = r0 - dt;
    let left = dt - ref_t;
    // clip(left, 0, dt)
    let delta = if left < 0.0 {
        0.0
    } else if left > dt {
        dt
    } else {
        left
    };
    let partial = expm1(-delta / p.tau_rc);
    let e = if delta == dt {
        p.whole
    } else if delta == 0.0 {
        p.none
    } else {
        partial
    };
    let volt = v0 - (j - v0) * e;
    let spiked = volt > 1.0;
    let z = -(volt - 1.0) / (j - 1.0);
    let t_spike = dt + p.tau_rc * log1p(z);
    let r = if spiked { p.tau_ref + t_spike } else { ref_t };
    let floored = if volt < p.min_voltage {
        p.min_voltage
    } else {
        volt
    };
    let v = if spiked { 0.0 } else { floored };
    let out = if spiked { p.amplitude / dt } else { 0.0 };
    (out, v, r, spiked, z)
}

/// [`lif_step`] with libm's `expm1` and `log1p`: Nengo's step exactly.
#[inline]
fn lif_one(p: &LifParams, j: f64, out: &mut f64, v: &mut f64, r: &mut f64) {
    (*out, *v, *r, _, _) = lif_step(p, j, *v, *r, f64::exp_m1, f64::ln_1p);
}

/// Nengo's `LIF.step` on one population, with the result of [`lif_one`]
/// on every neuron.
///
/// Most neurons take a whole step (`delta_t = dt`) or none (still
/// refractory, `delta_t = 0`) and do not spike: for them `expm1` has one of
/// two arguments, computed once, and the first pass updates them with no
/// branch (it vectorises). It marks the others (a spike, or a refractory
/// period that ends within the step) and leaves their state as it was; the
/// second pass steps those, with [`lif_marked`] in a loop that vectorises
/// when `dt / tau_rc <= SMALL`, else with [`lif_one`] (Nengo's step
/// exactly).
#[inline(always)]
fn lif(
    p: &LifParams,
    j: &[f64],
    out: &mut [f64],
    v: &mut [f64],
    r: &mut [f64],
    scratch: &mut Scratch,
) {
    let dt = p.dt;
    let n = j.len();
    let (out, v, r) = (&mut out[..n], &mut v[..n], &mut r[..n]);
    let (whole, none, min_v) = (p.whole, p.none, p.min_voltage);
    let Scratch {
        marked,
        idx,
        js,
        vs,
        rs,
        os,
        libm,
    } = scratch;
    // Whole words of eight marks (the tail stays 0).
    marked.resize(n.div_ceil(8) * 8, 0);
    // Slices of one length, so the loop has no bounds checks and vectorises.
    let marks = &mut marked[..n];
    for i in 0..n {
        let (vi, ri) = (v[i], r[i]);
        let ref_t = ri - dt;
        let left = dt - ref_t;
        // clip(left, 0, dt) is dt or 0 unless the period ends within the step.
        let is_whole = left >= dt;
        let e = if is_whole { whole } else { none };
        let volt = vi - (j[i] - vi) * e;
        // `|`, not `||`: no branch.
        let mark = !(is_whole | (left <= 0.0)) | (volt > 1.0);
        marks[i] = u8::from(mark);
        let floored = if volt < min_v { min_v } else { volt };
        // A marked neuron keeps its state for the second pass.
        v[i] = if mark { vi } else { floored };
        r[i] = if mark { ri } else { ref_t };
        out[i] = 0.0;
    }
    // The marked neurons, gathered with their indices into lanes of their
    // own: a word of eight marks with none is skipped; of the others the
    // marks become the bits of one byte (each mark is 0 or 1, and the
    // product moves byte `k`'s bit to bit `56 + k` with no carry), taken
    // lowest first. The lanes have room for every neuron (grown once; each
    // entry is written before it is read).
    for buf in [&mut *js, &mut *vs, &mut *rs, &mut *os] {
        if buf.len() < n {
            buf.resize(n, 0.0);
        }
    }
    if idx.len() < n {
        idx.resize(n, 0);
        libm.resize(n, 0);
    }
    let mut m = 0;
    for (w, bytes) in marked.chunks_exact(8).enumerate() {
        let word = u64::from_le_bytes([
            bytes[0], bytes[1], bytes[2], bytes[3], bytes[4], bytes[5], bytes[6], bytes[7],
        ]);
        if word != 0 {
            let mut bits = word.wrapping_mul(0x0102_0408_1020_4080) >> 56;
            while bits != 0 {
                let i = w * 8 + bits.trailing_zeros() as usize;
                (idx[m], js[m], vs[m], rs[m]) = (i, j[i], v[i], r[i]);
                m += 1;
                bits &= bits - 1;
            }
        }
    }
    let idx = &idx[..m];
    if p.small {
        // Stepped by a loop with no branch (it vectorises), scattered back.
        let (js, vs, rs, os, libm) = (
            &mut js[..m],
            &mut vs[..m],
            &mut rs[..m],
            &mut os[..m],
            &mut libm[..m],
        );
        for k in 0..m {
            let (o, vn, rn, lm) = lif_marked(p, js[k], vs[k], rs[k]);
            (os[k], vs[k], rs[k], libm[k]) = (o, vn, rn, u8::from(lm));
        }
        for (k, &i) in idx.iter().enumerate() {
            if libm[k] != 0 {
                lif_one(p, j[i], &mut out[i], &mut v[i], &mut r[i]);
            } else {
                (out[i], v[i], r[i]) = (os[k], vs[k], rs[k]);
            }
        }
    } else {
        for &i in idx {
            lif_one(p, j[i], &mut out[i], &mut v[i], &mut r[i]);
        }
    }
}

/// [`lif_step`] for a neuron of the second pass when `dt / tau_rc <=`
/// [`SMALL`]: `expm1` and `log1p` then have arguments of at most `SMALL`
/// (the end of a refractory period: `|x| = delta_t / tau_rc`; a spike: the
/// overshoot `(v - 1) / (J - 1)` is at most `1 - exp(-dt / tau_rc)` when the
/// voltage before the step is at most 1), where [`expm1_small`] and
/// [`log1p_small`] take the place of libm's. `true` last for a spike with
/// a larger argument (a voltage set above 1 from outside): that neuron
/// takes libm's `log1p` ([`lif_one`]).
#[inline(always)]
fn lif_marked(p: &LifParams, j: f64, v0: f64, r0: f64) -> (f64, f64, f64, bool) {
    let (out, v, r, spiked, z) = lif_step(p, j, v0, r0, expm1_small, log1p_small);
    // A NaN argument is out of the series' range too.
    let in_range = z.abs() <= SMALL;
    (out, v, r, spiked & !in_range)
}

/// The bound on `|x|` of [`expm1_small`] and [`log1p_small`].
pub(super) const SMALL: f64 = 1.0 / 16.0;

/// `expm1(x)` for `|x| <= SMALL`: `x + x^2 (1/2! + x/3! + ... +
/// x^7/9!)`. The first left-out term is below `4e-18 |x|`; the result is
/// within one ulp of libm's (tested on the whole interval).
#[inline(always)]
pub(super) fn expm1_small(x: f64) -> f64 {
    const C: [f64; 8] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
    ];
    x + (x * x) * estrin8(&C, x)
}

/// `log1p(z)` for `|z| <= SMALL`: `z + z^2 (-1/2 + z/3 - ... +
/// z^11/13)`. The first left-out term is below `1.6e-17 |z|`; the result is
/// within one ulp of libm's (tested on the whole interval).
#[inline(always)]
pub(super) fn log1p_small(z: f64) -> f64 {
    const C: [f64; 12] = [
        -1.0 / 2.0,
        1.0 / 3.0,
        -1.0 / 4.0,
        1.0 / 5.0,
        -1.0 / 6.0,
        1.0 / 7.0,
        -1.0 / 8.0,
        1.0 / 9.0,
        -1.0 / 10.0,
        1.0 / 11.0,
        -1.0 / 12.0,
        1.0 / 13.0,
    ];
    z + (z * z) * estrin12(&C, z)
}

/// `sum c[k] x^k` for 8 coefficients by Estrin's scheme: pairs
/// `c[k] + c[k+1] x`, then pairs of those with `x^2`, then with `x^4`: a
/// chain of depth 3 instead of Horner's 7 (the terms fall by `|x| <= SMALL`
/// each, so the order of the sums does not reach the result's last bit).
#[inline(always)]
fn estrin8(c: &[f64; 8], x: f64) -> f64 {
    let k = |i: usize| c[i];
    let pair = |i: usize| k(i) + k(i + 1) * x;
    let x2 = x * x;
    (pair(0) + pair(2) * x2) + (pair(4) + pair(6) * x2) * (x2 * x2)
}

/// [`estrin8`] for 12 coefficients (depth 4 instead of 11).
#[inline(always)]
fn estrin12(c: &[f64; 12], x: f64) -> f64 {
    let k = |i: usize| c[i];
    let pair = |i: usize| k(i) + k(i + 1) * x;
    let x2 = x * x;
    let x4 = x2 * x2;
    let low = (pair(0) + pair(2) * x2) + (pair(4) + pair(6) * x2) * x4;
    low + (pair(8) + pair(10) * x2) * (x4 * x4)
}

/// Buffers [`lif`] reuses from step to step.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// 1 for a neuron of the second pass.
    marked: Vec<u8>,
    /// The neurons of the second pass.
    idx: Vec<usize>,
    /// Their input currents, voltages, refractory times, outputs, and 1
    /// for one that takes libm's `log1p`, in lanes of their own.
    js: Vec<f64>,
    vs: Vec<f64>,
    rs: Vec<f64>,
    os: Vec<f64>,
    libm: Vec<u8>,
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

/// One step of a linear filter (Nengo's `LinearFilter` steps) on input `u`
/// and state `x` (`(nx, n)`, empty for `NoX`), its output `y` written into
/// `out` as `mode` says.
fn filter_step(
    filter: &FilterKind,
    mode: WriteMode,
    u: &[f64],
    x: &mut [f64],
    out: &mut [f64],
    y: &mut Vec<f64>,
    tmp: &mut Vec<f64>,
) {
    let n = u.len();
    y.clear();
    match filter {
        FilterKind::NoX { d } => y.extend(u.iter().map(|u| *d * u)),
        FilterKind::OneX { a, b } => {
            for (x, u) in x.iter_mut().zip(u) {
                *x = *a * *x + *b * u;
            }
            y.extend_from_slice(x);
        }
        FilterKind::NoD { a, b, c } => {
            advance(a, b, x, u, tmp, n);
            output_of(c, x, n, y);
        }
        FilterKind::General { a, b, c, d } => {
            output_of(c, x, n, y);
            for (y, u) in y.iter_mut().zip(u) {
                *y += *d * u;
            }
            advance(a, b, x, u, tmp, n);
        }
    }
    match mode {
        WriteMode::Set | WriteMode::Update => out.copy_from_slice(y),
        WriteMode::Inc => out.iter_mut().zip(y.iter()).for_each(|(o, y)| *o += y),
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

/// `y += a * x` with Nengo's broadcasting on 2-D shapes (each axis of `a`
/// and `x` is 1 or that of `y`).
fn elementwise(
    a: &[f64],
    a2: [usize; 2],
    x: &[f64],
    x2: [usize; 2],
    y: &mut [f64],
    y2: [usize; 2],
) {
    let at = |s: [usize; 2], i: usize, j: usize| {
        let ii = if s[0] == 1 { 0 } else { i };
        let jj = if s[1] == 1 { 0 } else { j };
        ii * s[1] + jj
    };
    for i in 0..y2[0] {
        for j in 0..y2[1] {
            y[i * y2[1] + j] += a[at(a2, i, j)] * x[at(x2, i, j)];
        }
    }
}

/// `y += dot(a, x)`: `a` a matrix of `cols` columns, or (`None`) one side a
/// scalar; `y` is the product's rows from `at` on.
fn dot_inc(a: &[f64], x: &[f64], y: &mut [f64], cols: Option<usize>, at: usize) {
    match cols {
        Some(1) => {
            let s = x[0];
            for (yi, ai) in y.iter_mut().zip(&a[at..]) {
                *yi += *ai * s;
            }
        }
        Some(n) if n > 0 => {
            for (yi, row) in y.iter_mut().zip(a[at * n..].chunks_exact(n)) {
                *yi += dot(row, x);
            }
        }
        Some(_) => {}
        None => {
            if a.len() == 1 {
                let s = a[0];
                for (yi, xi) in y.iter_mut().zip(&x[at..]) {
                    *yi += s * xi;
                }
            } else {
                let s = x[0];
                for (yi, ai) in y.iter_mut().zip(&a[at..]) {
                    *yi += ai * s;
                }
            }
        }
    }
}

/// `y += B x` for the block-sparse `B` of `a` (`blocks x rows x cols`),
/// `indices` and `indptr`: as SciPy's `bsr_matrix.dot`, each block row of
/// the product is summed from zero block by block, then added to `y`. A
/// row of one block is that block's product, added as it is made; a row of
/// several is summed in `inc` first. `y` is the product's rows from `at`
/// on (any rows: a row's sum is the same whichever rows are computed with
/// it).
#[allow(clippy::too_many_arguments)]
fn bsr_inc(
    a: &[f64],
    x: &[f64],
    y: &mut [f64],
    at: usize,
    [rows, cols]: [usize; 2],
    indices: &[usize],
    indptr: &[usize],
    inc: &mut Vec<f64>,
) {
    if rows == 0 {
        return;
    }
    let size = rows * cols;
    // Rows `r0..r1` of block `k` and the part of `x` it multiplies.
    let block = |k: usize, r0: usize, r1: usize| {
        let xb = &x[indices[k] * cols..(indices[k] + 1) * cols];
        (&a[k * size + r0 * cols..k * size + r1 * cols], xb)
    };
    let end = at + y.len();
    let mut g = at;
    while g < end {
        // Rows `r0..r1` of block row `i`, at `y[g - at..]`.
        let (i, r0) = (g / rows, g % rows);
        let r1 = rows.min(r0 + (end - g));
        let out = &mut y[g - at..g - at + (r1 - r0)];
        let (b0, b1) = (indptr[i], indptr[i + 1]);
        match (b1 - b0, cols) {
            // No block, or blocks of no column: the product is zero.
            (0, _) | (_, 0) => out.iter_mut().for_each(|o| *o += 0.0),
            (1, _) => {
                let (blk, xb) = block(b0, r0, r1);
                block_inc(blk, xb, out, cols);
            }
            _ => {
                inc.clear();
                inc.resize(r1 - r0, 0.0);
                for k in b0..b1 {
                    let (blk, xb) = block(k, r0, r1);
                    block_inc(blk, xb, inc, cols);
                }
                for (o, d) in out.iter_mut().zip(inc.iter()) {
                    *o += d;
                }
            }
        }
        g += r1 - r0;
    }
}

/// `out += 0 + blk xb` for one `rows x cols` block (`cols > 0`).
fn block_inc(blk: &[f64], xb: &[f64], out: &mut [f64], cols: usize) {
    if cols == 1 {
        // One column (an encoder block): a scaled copy, which vectorises.
        let s = xb[0];
        for (o, v) in out.iter_mut().zip(blk) {
            *o += 0.0 + v * s;
        }
    } else {
        for (o, row) in out.iter_mut().zip(blk.chunks_exact(cols)) {
            *o += 0.0 + dot(row, xb);
        }
    }
}

/// Columns of one block of a long dot product ([`dot`]): the dot is the
/// sum, in order, of its blocks' dots, whichever thread computes each.
const DOT_BLOCK: usize = 1024;

/// A dot product: the blocks of [`DOT_BLOCK`] columns each summed by
/// [`dot_block`], their sums added in order. [`long_dots`] computes the
/// same blocks on a team, so a row's sum has the same bits on any number of
/// threads.
fn dot(a: &[f64], x: &[f64]) -> f64 {
    a.chunks(DOT_BLOCK)
        .zip(x[..a.len()].chunks(DOT_BLOCK))
        .fold(0.0, |sum, (a, x)| sum + dot_block(a, x))
}

/// One block's dot in sixteen interleaved partial sums (four registers of
/// four with AVX2: one running sum would wait on every add), added as a
/// tree. [`multiversion`](macro@multiversion): compiled for the build's CPU and for AVX2, the
/// same arithmetic in the same order (no fused multiply-add), so the same
/// bits.
#[multiversion(targets("x86_64+avx2"))]
fn dot_block(a: &[f64], x: &[f64]) -> f64 {
    const L: usize = 16;
    let mut acc = [0.0f64; L];
    let (ac, ar) = a.split_at(a.len() - a.len() % L);
    let (xc, xr) = x[..a.len()].split_at(ac.len());
    for (a16, x16) in ac.chunks_exact(L).zip(xc.chunks_exact(L)) {
        for k in 0..L {
            acc[k] += a16[k] * x16[k];
        }
    }
    let mut tail = 0.0;
    for (a, x) in ar.iter().zip(xr) {
        tail += a * x;
    }
    let mut w = L;
    while w > 1 {
        w /= 2;
        for k in 0..w {
            acc[k] += acc[k + w];
        }
    }
    acc[0] + tail
}

/// Rows too few for [`rows`] to split (under two parts) and long enough
/// for [`long_dots`] to split their columns (two blocks or more).
fn few_long_rows(rows: usize, cols: usize) -> bool {
    rows < 2 * PART && cols >= 2 * DOT_BLOCK
}

/// `y[i] += 0.0 + dot(a_i, x_i)` (`zero`) or `y[i] += dot(a_i, x_i)` for
/// each row `i` of `y`, with `row(i)` its `(a_i, x_i)` (`None`: a row of no
/// terms, `y[i] += 0.0`). For the few long rows that [`rows`] would leave
/// on one thread (the decoders: a dimension's sum over a population): the
/// rows' blocks are spread over the team and each row's block sums added in
/// order, the bits of [`dot`].
fn long_dots<'a>(
    team: &mut Team,
    y: &mut [f64],
    zero: bool,
    row: &(impl Fn(usize) -> Option<(&'a [f64], &'a [f64])> + Sync),
) {
    let add = |y: &mut f64, d: f64| *y += if zero { 0.0 + d } else { d };
    // (row, first column, the block's sum), in row and column order; on
    // one thread the team steps them in order on the caller.
    let mut items: Vec<(usize, usize, f64)> = (0..y.len())
        .flat_map(|i| {
            let n = row(i).map_or(0, |(a, _)| a.len());
            (0..n).step_by(DOT_BLOCK).map(move |c| (i, c, 0.0))
        })
        .collect();
    team.for_each(&mut items, &|(i, c, sum): &mut (usize, usize, f64)| {
        if let Some((a, x)) = row(*i) {
            let end = (*c + DOT_BLOCK).min(a.len());
            *sum = dot_block(&a[*c..end], &x[*c..end]);
        }
    });
    let mut blocks = items.iter().peekable();
    for (i, yi) in y.iter_mut().enumerate() {
        if row(i).is_none() {
            *yi += 0.0;
            continue;
        }
        let mut sum = 0.0;
        while let Some(&(_, _, s)) = blocks.next_if(|b| b.0 == i) {
            sum += s;
        }
        add(yi, sum);
    }
}
