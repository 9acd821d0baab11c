//! An executor for a Nengo operator program: the signals and operators that
//! Nengo 4.1's own builder makes from a network, run step by step in Nengo's
//! step order.
//!
//! The program owns the signal memory: one `f64` buffer per Nengo base
//! signal, and views on them as element offset, shape and element strides
//! (Nengo's `Signal.elemoffset`, `shape`, `elemstrides`). Each step runs the
//! operators in the given order, then samples the probes (Nengo's
//! `Simulator._probe`: a probe with period `p` steps records after step `k`
//! when `k % p < 1`).
//!
//! Native kernels reproduce Nengo's step maths in `f64`: `TimeUpdate`,
//! `Reset`, `Copy` (slices, index arrays, set or increment with repeats),
//! `ElementwiseInc` (Nengo's broadcasting), `DotInc`, `BsrDotInc` (the
//! block-sparse products Nengo's optimizer makes when SciPy is installed),
//! `SimNeurons` for LIF,
//! LIFRate, RectifiedLinear and SpikingRectifiedLinear, and `SimProcess` for
//! linear filters given as discrete state-space matrices (Nengo's `NoX`,
//! `OneX`, `NoD` and `General` steps). Any other operator is an
//! [`OpSpec::Host`]: the caller's callback runs at that place in the order,
//! with the op's signals copied out of and back into the memory.
//!
//! A malformed program (a view outside its base, mismatched shapes, a bad
//! parameter, a write to a read-only base) is a [`SnnError::BadProgram`] at
//! [`Program::new`], never a panic while running.

mod kernels;
mod team;

use crate::error::SnnError;

/// A view on a base signal, in elements (Nengo's `elemoffset`, `shape`,
/// `elemstrides`). A scalar has an empty shape.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSpec {
    /// Index of the base signal in [`ProgramSpec::bases`].
    pub base: usize,
    /// Offset of the first element in the base, in elements.
    pub offset: usize,
    /// Shape of the view.
    pub shape: Vec<usize>,
    /// Strides per axis, in elements (may be negative or zero).
    pub strides: Vec<isize>,
}

impl ViewSpec {
    /// A contiguous 1-D view of `len` elements from `offset`.
    pub fn range(base: usize, offset: usize, len: usize) -> Self {
        Self {
            base,
            offset,
            shape: vec![len],
            strides: vec![1],
        }
    }

    /// A scalar view of element `offset`.
    pub fn scalar(base: usize, offset: usize) -> Self {
        Self {
            base,
            offset,
            shape: Vec::new(),
            strides: Vec::new(),
        }
    }

    /// A C-contiguous view of `shape` from `offset`.
    pub fn dense(base: usize, offset: usize, shape: &[usize]) -> Self {
        let mut strides = vec![1isize; shape.len()];
        for k in (0..shape.len().saturating_sub(1)).rev() {
            strides[k] = strides[k + 1] * shape[k + 1].max(1) as isize;
        }
        Self {
            base,
            offset,
            shape: shape.to_vec(),
            strides,
        }
    }

    /// Number of elements.
    pub fn size(&self) -> usize {
        self.shape.iter().product()
    }
}

/// One base signal: its initial value (C order) and whether it is read-only.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseSpec {
    /// Initial value, flattened in C order; its length is the base's size.
    pub init: Vec<f64>,
    /// Read-only bases (Nengo's `Signal.readonly`) may not be written by any op.
    pub readonly: bool,
}

/// A neuron model of a `SimNeurons` operator, with Nengo's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NeuronKind {
    /// `nengo.LIF`: state `voltage` and `refractory_time`.
    Lif {
        /// Membrane time constant (s).
        tau_rc: f64,
        /// Refractory period (s).
        tau_ref: f64,
        /// Voltage floor.
        min_voltage: f64,
        /// Spike amplitude (spikes are `amplitude / dt`).
        amplitude: f64,
    },
    /// `nengo.LIFRate`: no state.
    LifRate {
        /// Membrane time constant (s).
        tau_rc: f64,
        /// Refractory period (s).
        tau_ref: f64,
        /// Rate scale.
        amplitude: f64,
    },
    /// `nengo.RectifiedLinear`: no state.
    RectifiedLinear {
        /// Output scale.
        amplitude: f64,
    },
    /// `nengo.SpikingRectifiedLinear`: state `voltage`.
    SpikingRectifiedLinear {
        /// Spike amplitude (spikes are `amplitude / dt`).
        amplitude: f64,
    },
}

/// A discrete linear filter as Nengo steps it (`LinearFilter.make_step`
/// picks the kind from the discretised `A, B, C, D`). Matrices are row-major;
/// `nx` is the state order.
#[derive(Debug, Clone, PartialEq)]
pub enum FilterKind {
    /// No state: `y = d u`.
    NoX {
        /// The passthrough `D`.
        d: f64,
    },
    /// One state, no passthrough: `x = a x + b u`, `y = x` (`b = C B`).
    OneX {
        /// `A` (1 x 1).
        a: f64,
        /// `C B`.
        b: f64,
    },
    /// No passthrough: `x = A x + B u`, `y = C x`.
    NoD {
        /// `A`, `nx * nx`.
        a: Vec<f64>,
        /// `B`, `nx`.
        b: Vec<f64>,
        /// `C`, `nx`.
        c: Vec<f64>,
    },
    /// General: `y = C x + D u`, then `x = A x + B u`.
    General {
        /// `A`, `nx * nx`.
        a: Vec<f64>,
        /// `B`, `nx`.
        b: Vec<f64>,
        /// `C`, `nx`.
        c: Vec<f64>,
        /// `D`.
        d: f64,
    },
}

impl FilterKind {
    pub(super) fn order(&self) -> usize {
        match self {
            Self::NoX { .. } => 0,
            Self::OneX { .. } => 1,
            Self::NoD { b, .. } | Self::General { b, .. } => b.len(),
        }
    }
}

/// How a `SimProcess` writes its output (Nengo's `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteMode {
    /// `output[...] = y`.
    Set,
    /// `output[...] += y`.
    Inc,
    /// `output[...] = y` as an update (the dependency order differs, not the maths).
    Update,
}

/// One operator of the program.
#[derive(Debug, Clone, PartialEq)]
pub enum OpSpec {
    /// `step += 1; time = step * dt` (scalars).
    TimeUpdate {
        /// The step counter.
        step: ViewSpec,
        /// The time in seconds.
        time: ViewSpec,
    },
    /// `dst[...] = value`.
    Reset {
        /// Signal to set.
        dst: ViewSpec,
        /// The value.
        value: f64,
    },
    /// `dst[dst_index] = src[src_index]` or `+=` with `inc` (repeated
    /// destination indices accumulate, as `np.add.at`). Indices select along
    /// the first axis; negative ones count from the end.
    Copy {
        /// Source.
        src: ViewSpec,
        /// Destination.
        dst: ViewSpec,
        /// Optional first-axis indices into `src`.
        src_index: Option<Vec<i64>>,
        /// Optional first-axis indices into `dst`.
        dst_index: Option<Vec<i64>>,
        /// Increment instead of set.
        inc: bool,
    },
    /// `y[...] += a * x` with Nengo's broadcasting (shapes padded to 2-D;
    /// each axis of `a` and `x` is 1 or that of `y`).
    ElementwiseInc {
        /// First factor.
        a: ViewSpec,
        /// Second factor.
        x: ViewSpec,
        /// Incremented signal.
        y: ViewSpec,
    },
    /// `y[...] += dot(a, x)`: matrix-vector, or a scalar times a vector.
    DotInc {
        /// Matrix (or scalar).
        a: ViewSpec,
        /// Vector (or scalar).
        x: ViewSpec,
        /// Incremented signal.
        y: ViewSpec,
    },
    /// `y[...] += B @ x` for a block-sparse `B` (Nengo's `BsrDotInc`, which
    /// its optimizer makes from many `DotInc`s when SciPy is installed): `a`
    /// holds the blocks, shape `(blocks, rows, cols)`; block row `i` has the
    /// blocks `indptr[i]..indptr[i + 1]`, block `k` in block column
    /// `indices[k]` (SciPy's BSR format). As SciPy's `bsr_matrix.dot`, the
    /// product goes into a zeroed vector block by block, which is then added
    /// to `y`; each block row is a dot product as [`OpSpec::DotInc`]'s, so
    /// results agree with SciPy's to rounding.
    BsrDotInc {
        /// The blocks, shape `(blocks, rows, cols)`.
        a: ViewSpec,
        /// Vector of `(max(indices) + 1) * cols` elements.
        x: ViewSpec,
        /// Incremented signal, `(indptr.len() - 1) * rows` elements.
        y: ViewSpec,
        /// Block column of each block.
        indices: Vec<usize>,
        /// Where each block row's blocks start in `indices` (one more than
        /// the block rows, from 0 to the number of blocks, non-decreasing).
        indptr: Vec<usize>,
    },
    /// `SimNeurons`: one step of a neuron population.
    Neurons {
        /// The model.
        kind: NeuronKind,
        /// Input currents.
        j: ViewSpec,
        /// Output (spikes of height `amplitude / dt`, or rates).
        output: ViewSpec,
        /// `voltage` state (LIF, SpikingRectifiedLinear).
        voltage: Option<ViewSpec>,
        /// `refractory_time` state (LIF).
        refractory: Option<ViewSpec>,
    },
    /// `SimProcess` of a linear filter: `output (mode) filter(input)` with
    /// state `x` of shape `(nx, size)`.
    LinearFilter {
        /// Filter input.
        input: ViewSpec,
        /// Filter output.
        output: ViewSpec,
        /// State (Nengo's `X`), `nx * size` elements.
        state: ViewSpec,
        /// The discrete filter.
        filter: FilterKind,
        /// How the output is written.
        mode: WriteMode,
    },
    /// An operator run by the caller: `inputs` are copied out before the
    /// callback, `outputs` written back from it after.
    Host {
        /// The caller's id of the operator.
        id: usize,
        /// Signals the callback sees (C order).
        inputs: Vec<ViewSpec>,
        /// Signals the callback writes (C order).
        outputs: Vec<ViewSpec>,
    },
}

impl OpSpec {
    fn name(&self) -> &'static str {
        match self {
            Self::TimeUpdate { .. } => "TimeUpdate",
            Self::Reset { .. } => "Reset",
            Self::Copy { .. } => "Copy",
            Self::ElementwiseInc { .. } => "ElementwiseInc",
            Self::DotInc { .. } => "DotInc",
            Self::BsrDotInc { .. } => "BsrDotInc",
            Self::Neurons { .. } => "SimNeurons",
            Self::LinearFilter { .. } => "SimProcess(LinearFilter)",
            Self::Host { .. } => "Host",
        }
    }
}

/// A probe: the view sampled and its period in steps (`sample_every / dt`,
/// 1 for every step).
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSpec {
    /// The probed signal.
    pub view: ViewSpec,
    /// Sampling period in steps (> 0).
    pub period: f64,
}

/// A whole program: time step, base signals, operators in step order, probes.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramSpec {
    /// Time step in seconds.
    pub dt: f64,
    /// Base signals.
    pub bases: Vec<BaseSpec>,
    /// Operators in step order.
    pub ops: Vec<OpSpec>,
    /// Probes.
    pub probes: Vec<ProbeSpec>,
    /// The step counter, read for probe sampling (Nengo's `model.step`).
    pub step: ViewSpec,
}

/// The signals and outputs a host callback works with.
#[derive(Debug, Clone, Default)]
pub struct HostIo {
    /// Current values of the op's `inputs`, C order, one vector per view.
    pub inputs: Vec<Vec<f64>>,
    /// New values of the op's `outputs`, to be filled by the callback (one
    /// vector per output view, each of the view's size; empty when called).
    pub outputs: Vec<Vec<f64>>,
    /// The size of each output view.
    pub output_sizes: Vec<usize>,
}

/// Where a view's elements are in its base.
#[derive(Debug, Clone, PartialEq)]
enum Layout {
    /// `len` consecutive elements from `start`.
    Range { start: usize, len: usize },
    /// Arbitrary elements (strided or indexed), in C order.
    Index(Vec<usize>),
}

impl Layout {
    fn len(&self) -> usize {
        match self {
            Self::Range { len, .. } => *len,
            Self::Index(ix) => ix.len(),
        }
    }

    fn from_indices(ix: Vec<usize>) -> Self {
        let contiguous = ix.windows(2).all(|w| w[1] == w[0] + 1);
        match (contiguous, ix.first()) {
            (true, Some(&start)) => Self::Range {
                start,
                len: ix.len(),
            },
            (true, None) => Self::Range { start: 0, len: 0 },
            _ => Self::Index(ix),
        }
    }
}

/// A resolved view: base, layout and (for shape checks) shape.
#[derive(Debug, Clone, PartialEq)]
struct View {
    base: usize,
    layout: Layout,
    shape: Vec<usize>,
}

impl View {
    fn len(&self) -> usize {
        self.layout.len()
    }

    fn gather(&self, mem: &[Vec<f64>], out: &mut Vec<f64>) {
        out.clear();
        let b = &mem[self.base];
        match &self.layout {
            Layout::Range { start, len } => out.extend_from_slice(&b[*start..*start + *len]),
            Layout::Index(ix) => out.extend(ix.iter().map(|&i| b[i])),
        }
    }

    fn scatter(&self, mem: &mut [Vec<f64>], src: &[f64]) {
        let b = &mut mem[self.base];
        match &self.layout {
            Layout::Range { start, len } => b[*start..*start + *len].copy_from_slice(src),
            Layout::Index(ix) => {
                for (&i, &v) in ix.iter().zip(src) {
                    b[i] = v;
                }
            }
        }
    }

    /// The element of a one-element view (a scalar signal) in its base.
    fn first(&self) -> usize {
        match &self.layout {
            Layout::Range { start, .. } => *start,
            Layout::Index(ix) => ix[0],
        }
    }

    /// The flat element indices in the base (C order).
    fn indices(&self) -> Vec<usize> {
        match &self.layout {
            Layout::Range { start, len } => (*start..*start + *len).collect(),
            Layout::Index(ix) => ix.clone(),
        }
    }
}

/// A compiled operator.
#[derive(Debug, Clone)]
enum Op {
    TimeUpdate {
        step: View,
        time: View,
    },
    Reset {
        dst: View,
        value: f64,
    },
    Copy {
        src: View,
        dst: View,
        inc: bool,
        /// Both views contiguous and in different bases: copied in place.
        inplace: bool,
        /// The gathered source.
        scratch: Vec<f64>,
    },
    ElementwiseInc {
        a: View,
        x: View,
        y: View,
        /// `[rows, cols]` of y; a's and x's 2-D shapes.
        y2: [usize; 2],
        a2: [usize; 2],
        x2: [usize; 2],
        inplace: bool,
        buf: [Vec<f64>; 3],
    },
    DotInc {
        a: View,
        x: View,
        y: View,
        /// `Some(n)`: a is a `rows x n` matrix; `None`: one side is a scalar.
        cols: Option<usize>,
        inplace: bool,
        buf: [Vec<f64>; 3],
    },
    BsrDotInc {
        a: View,
        x: View,
        y: View,
        /// Rows and columns of a block.
        block: [usize; 2],
        indices: Vec<usize>,
        indptr: Vec<usize>,
        /// No block row has more than one block (the optimizer's block
        /// diagonals): in place, the rows split over the team.
        one_a_row: bool,
        inplace: bool,
        /// Gathered A, x, y; a block row's sum of several blocks.
        buf: [Vec<f64>; 4],
    },
    Neurons {
        kind: NeuronKind,
        j: View,
        output: View,
        voltage: Option<View>,
        refractory: Option<View>,
        inplace: bool,
        buf: [Vec<f64>; 4],
        /// One per part of the population ([`kernels::parts`]).
        scratch: Vec<kernels::Scratch>,
    },
    LinearFilter {
        input: View,
        output: View,
        state: View,
        filter: FilterKind,
        mode: WriteMode,
        inplace: bool,
        /// Gathered input, state and output; the filter's output; scratch.
        buf: [Vec<f64>; 5],
    },
    Host {
        id: usize,
        inputs: Vec<View>,
        outputs: Vec<View>,
        io: HostIo,
    },
}

/// `n` zeros, not yet mapped: on Linux a large buffer asks for huge pages
/// (`MADV_HUGEPAGE`), so that its first writes map it 2 MiB at a time, not
/// 4 KiB (a probe of a large population writes tens of kilobytes a step;
/// mapping them a page at a time took a tenth of the step).
fn zeroed(n: usize) -> Vec<f64> {
    let buf = vec![0.0; n];
    #[cfg(target_os = "linux")]
    advise_huge_pages(&buf);
    buf
}

#[cfg(target_os = "linux")]
fn advise_huge_pages(buf: &[f64]) {
    const HUGE: usize = 2 << 20;
    let (start, bytes) = (buf.as_ptr() as usize, std::mem::size_of_val(buf));
    let (lo, hi) = (start.next_multiple_of(HUGE), (start + bytes) / HUGE * HUGE);
    if hi > lo {
        // SAFETY: `lo..hi` lies within `buf`'s allocation, and the advice
        // changes only how the system backs its pages, not what they hold
        // (their contents stay zero). A failure (no huge pages) is harmless.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

/// A probe's samples, `buf[..len]`. The rest of `buf` is room: allocated
/// zeroed and not yet written (the system maps its pages on their first
/// write, not when they are allocated), or a buffer given back
/// ([`Program::give_back_probe_buffer`]) whose old values are never read.
#[derive(Debug, Clone, Default)]
struct Samples {
    buf: Vec<f64>,
    len: usize,
}

impl Samples {
    /// The most elements [`Program::run_steps`] allocates room for before a
    /// run (1 GiB).
    const UP_FRONT: usize = 1 << 27;

    /// Room for `more` elements after the samples: at least twice the room
    /// there was when it grows, so many short runs copy the samples a few
    /// times, not once a run.
    fn room(&mut self, more: usize) {
        let need = self.len.saturating_add(more);
        if need > self.buf.len() {
            let mut buf = zeroed(need.max(self.buf.len().saturating_mul(2)));
            buf[..self.len].copy_from_slice(&self.buf[..self.len]);
            self.buf = buf;
        }
    }

    /// The next `n` elements, to be written.
    fn next(&mut self, n: usize) -> &mut [f64] {
        if self.len + n > self.buf.len() {
            self.room(n);
        }
        self.len += n;
        &mut self.buf[self.len - n..self.len]
    }

    /// The samples, taken. The room stays the vector's spare capacity when
    /// it is at most the samples' size (a run's room for one sample more
    /// than it records), so that a buffer given back holds the next run of
    /// the same length; larger room is dropped.
    fn take(&mut self) -> Vec<f64> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.truncate(std::mem::take(&mut self.len));
        if buf.capacity() > 2 * buf.len() {
            buf.shrink_to_fit();
        }
        buf
    }
}

/// A compiled, runnable operator program with its signal memory and probe data.
#[derive(Debug, Clone)]
pub struct Program {
    dt: f64,
    bases: Vec<BaseSpec>,
    mem: Vec<Vec<f64>>,
    ops: Vec<Op>,
    probes: Vec<(View, f64)>,
    probe_data: Vec<Samples>,
    step: View,
    host_ops: usize,
    team: team::Team,
}

fn bad(op: impl Into<String>, problem: impl Into<String>) -> SnnError {
    SnnError::BadProgram {
        op: op.into(),
        problem: problem.into(),
    }
}

/// Resolves a view against the bases, checking every element is inside its base.
fn resolve(bases: &[BaseSpec], v: &ViewSpec, ctx: &str) -> Result<View, SnnError> {
    let base = bases.get(v.base).ok_or_else(|| {
        bad(
            ctx,
            format!("base {} does not exist ({} bases)", v.base, bases.len()),
        )
    })?;
    if v.shape.len() != v.strides.len() {
        return Err(bad(
            ctx,
            format!(
                "view has {} axes but {} strides",
                v.shape.len(),
                v.strides.len()
            ),
        ));
    }
    let n = base.init.len();
    let size = v
        .shape
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| bad(ctx, "view size overflows"))?;
    let mut ix = Vec::with_capacity(size);
    if size > 0 {
        // Walk the view in C order.
        let mut counter = vec![0usize; v.shape.len()];
        for _ in 0..size {
            let mut at = v.offset as i128;
            for (c, s) in counter.iter().zip(&v.strides) {
                at += *c as i128 * *s as i128;
            }
            if at < 0 || at >= n as i128 {
                return Err(bad(
                    ctx,
                    format!(
                        "view (offset {}, shape {:?}, strides {:?}) reaches element {at} of a base of {n}",
                        v.offset, v.shape, v.strides
                    ),
                ));
            }
            ix.push(at as usize);
            for k in (0..counter.len()).rev() {
                counter[k] += 1;
                if counter[k] < v.shape[k] {
                    break;
                }
                counter[k] = 0;
            }
        }
    }
    Ok(View {
        base: v.base,
        layout: Layout::from_indices(ix),
        shape: v.shape.clone(),
    })
}

/// Applies first-axis indices (negative from the end) to a view.
fn index_rows(view: View, index: &[i64], ctx: &str, which: &str) -> Result<View, SnnError> {
    let rows = *view.shape.first().ok_or_else(|| {
        bad(
            ctx,
            format!("{which} is a scalar and cannot take an index array"),
        )
    })?;
    let row_len = view.len().checked_div(rows).unwrap_or(0);
    let all = view.indices();
    let mut ix = Vec::with_capacity(index.len() * row_len);
    for &i in index {
        let r = if i < 0 { i + rows as i64 } else { i };
        if r < 0 || r >= rows as i64 {
            return Err(bad(
                ctx,
                format!("{which} index {i} is out of range for {rows} rows"),
            ));
        }
        let r = r as usize;
        ix.extend_from_slice(&all[r * row_len..(r + 1) * row_len]);
    }
    let mut shape = view.shape.clone();
    shape[0] = index.len();
    Ok(View {
        base: view.base,
        layout: Layout::from_indices(ix),
        shape,
    })
}

/// Whether an op can compute on its views in place: every view one
/// contiguous range, each written view in a base of its own that no other
/// view of the op reads (the kernel then takes the written bases out of the
/// memory while it reads the others).
fn in_place(reads: &[&View], writes: &[&View]) -> bool {
    let contiguous = |v: &&View| matches!(v.layout, Layout::Range { .. });
    reads.iter().chain(writes).all(contiguous)
        && writes.iter().enumerate().all(|(k, w)| {
            writes[k + 1..].iter().all(|o| o.base != w.base)
                && reads.iter().all(|r| r.base != w.base)
        })
}

fn writable(bases: &[BaseSpec], v: &View, ctx: &str, which: &str) -> Result<(), SnnError> {
    if bases[v.base].readonly {
        Err(bad(ctx, format!("{which} is in read-only base {}", v.base)))
    } else {
        Ok(())
    }
}

fn finite_param(ctx: &str, name: &str, v: f64) -> Result<f64, SnnError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(
            ctx,
            format!("parameter {name} must be finite, got {v}"),
        ))
    }
}

/// The parameters LIF and LIFRate share: all finite, `tau_rc > 0`, `tau_ref >= 0`.
fn lif_params(
    ctx: &str,
    model: &str,
    tau_rc: f64,
    tau_ref: f64,
    amplitude: f64,
) -> Result<(), SnnError> {
    finite_param(ctx, "tau_rc", tau_rc)?;
    finite_param(ctx, "tau_ref", tau_ref)?;
    finite_param(ctx, "amplitude", amplitude)?;
    if tau_rc <= 0.0 || tau_ref < 0.0 {
        return Err(bad(
            ctx,
            format!("{model} needs tau_rc > 0 and tau_ref >= 0"),
        ));
    }
    Ok(())
}

/// Pads a shape to two axes with leading ones (Nengo's `broadcast_shape(s, 2)`).
fn shape2(shape: &[usize], ctx: &str, which: &str) -> Result<[usize; 2], SnnError> {
    match shape {
        [] => Ok([1, 1]),
        [n] => Ok([1, *n]),
        [m, n] => Ok([*m, *n]),
        _ => Err(bad(
            ctx,
            format!("{which} has {} axes; at most 2 are supported", shape.len()),
        )),
    }
}

fn same_len(ctx: &str, what: &str, expected: usize, got: usize) -> Result<(), SnnError> {
    if expected == got {
        Ok(())
    } else {
        Err(bad(
            ctx,
            format!("{what}: expected {expected} elements, got {got}"),
        ))
    }
}

impl Program {
    /// Checks and compiles a program; the memory starts at the bases' initial values.
    pub fn new(spec: ProgramSpec) -> Result<Self, SnnError> {
        let ProgramSpec {
            dt,
            bases,
            ops: op_specs,
            probes: probe_specs,
            step,
        } = spec;
        // Nengo builds models with dt = 0 (time stays 0), so 0 is allowed.
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(bad(
                "program",
                format!("dt must be finite and >= 0, got {dt}"),
            ));
        }
        for (i, b) in bases.iter().enumerate() {
            if let Some(v) = b.init.iter().find(|v| v.is_nan()) {
                return Err(bad(
                    format!("base {i}"),
                    format!("initial value contains {v}"),
                ));
            }
        }
        let step = resolve(&bases, &step, "step counter")?;
        same_len("step counter", "size", 1, step.len())?;
        let mut ops = Vec::with_capacity(op_specs.len());
        let mut host_ops = 0;
        for (k, spec) in op_specs.iter().enumerate() {
            let ctx = format!("op {k} ({})", spec.name());
            let ctx = ctx.as_str();
            let r = |v: &ViewSpec| resolve(&bases, v, ctx);
            let op = match spec {
                OpSpec::TimeUpdate { step, time } => {
                    let (step, time) = (r(step)?, r(time)?);
                    same_len(ctx, "step", 1, step.len())?;
                    same_len(ctx, "time", 1, time.len())?;
                    writable(&bases, &step, ctx, "step")?;
                    writable(&bases, &time, ctx, "time")?;
                    Op::TimeUpdate { step, time }
                }
                OpSpec::Reset { dst, value } => {
                    let dst = r(dst)?;
                    writable(&bases, &dst, ctx, "dst")?;
                    if value.is_nan() {
                        return Err(bad(ctx, "reset value is NaN"));
                    }
                    Op::Reset { dst, value: *value }
                }
                OpSpec::Copy {
                    src,
                    dst,
                    src_index,
                    dst_index,
                    inc,
                } => {
                    let mut src = r(src)?;
                    let mut dst = r(dst)?;
                    if let Some(ix) = src_index {
                        src = index_rows(src, ix, ctx, "src")?;
                    }
                    if let Some(ix) = dst_index {
                        dst = index_rows(dst, ix, ctx, "dst")?;
                    }
                    writable(&bases, &dst, ctx, "dst")?;
                    if src.len() != dst.len() && src.len() != 1 {
                        return Err(bad(
                            ctx,
                            format!(
                                "src has {} elements, dst {} (only a single element broadcasts)",
                                src.len(),
                                dst.len()
                            ),
                        ));
                    }
                    let ix = dst.indices();
                    let mut sorted = ix.clone();
                    sorted.sort_unstable();
                    if !*inc && sorted.windows(2).any(|w| w[0] == w[1]) {
                        return Err(bad(
                            ctx,
                            "repeated destination indices when copy is not an increment",
                        ));
                    }
                    Op::Copy {
                        inplace: in_place(&[&src], &[&dst]),
                        src,
                        dst,
                        inc: *inc,
                        scratch: Vec::new(),
                    }
                }
                OpSpec::ElementwiseInc { a, x, y } => {
                    let (a, x, y) = (r(a)?, r(x)?, r(y)?);
                    writable(&bases, &y, ctx, "Y")?;
                    let a2 = shape2(&a.shape, ctx, "A")?;
                    let x2 = shape2(&x.shape, ctx, "X")?;
                    let y2 = shape2(&y.shape, ctx, "Y")?;
                    for k in 0..2 {
                        let (da, dx, dy) = (a2[k], x2[k], y2[k]);
                        if !((da == 1 || da == dy) && (dx == 1 || dx == dy) && da.max(dx) == dy) {
                            return Err(bad(
                                ctx,
                                format!(
                                    "incompatible shapes: {:?} += {:?} * {:?}",
                                    y.shape, a.shape, x.shape
                                ),
                            ));
                        }
                    }
                    Op::ElementwiseInc {
                        inplace: in_place(&[&a, &x], &[&y]),
                        a,
                        x,
                        y,
                        y2,
                        a2,
                        x2,
                        buf: Default::default(),
                    }
                }
                OpSpec::DotInc { a, x, y } => {
                    let (a, x, y) = (r(a)?, r(x)?, r(y)?);
                    writable(&bases, &y, ctx, "Y")?;
                    let cols = if a.shape.is_empty() || x.shape.is_empty() {
                        let other = if a.shape.is_empty() { &x } else { &a };
                        same_len(ctx, "Y (scalar times array)", other.len(), y.len())?;
                        None
                    } else {
                        let n = *a.shape.last().unwrap_or(&1);
                        same_len(ctx, "X (columns of A)", n, x.len())?;
                        let rows = a.len().checked_div(n).unwrap_or(0);
                        same_len(ctx, "Y (rows of A)", rows, y.len())?;
                        Some(n)
                    };
                    Op::DotInc {
                        inplace: in_place(&[&a, &x], &[&y]),
                        a,
                        x,
                        y,
                        cols,
                        buf: Default::default(),
                    }
                }
                OpSpec::BsrDotInc {
                    a,
                    x,
                    y,
                    indices,
                    indptr,
                } => {
                    let (a, x, y) = (r(a)?, r(x)?, r(y)?);
                    writable(&bases, &y, ctx, "Y")?;
                    let &[blocks, rows, cols] = a.shape.as_slice() else {
                        return Err(bad(
                            ctx,
                            format!(
                                "A has shape {:?}; a block-sparse matrix needs (blocks, rows, cols)",
                                a.shape
                            ),
                        ));
                    };
                    same_len(ctx, "indices (one per block)", blocks, indices.len())?;
                    if indptr.first() != Some(&0)
                        || indptr.last() != Some(&blocks)
                        || indptr.windows(2).any(|w| w[1] < w[0])
                    {
                        return Err(bad(
                            ctx,
                            format!(
                                "indptr {indptr:?} must rise from 0 to the number of blocks ({blocks})"
                            ),
                        ));
                    }
                    let block_cols = indices.iter().max().map_or(0, |m| m + 1);
                    same_len(ctx, "X (block columns x cols)", block_cols * cols, x.len())?;
                    same_len(
                        ctx,
                        "Y (block rows x rows)",
                        (indptr.len() - 1) * rows,
                        y.len(),
                    )?;
                    Op::BsrDotInc {
                        inplace: in_place(&[&a, &x], &[&y]),
                        a,
                        x,
                        y,
                        block: [rows, cols],
                        indices: indices.clone(),
                        one_a_row: indptr.windows(2).all(|w| w[1] - w[0] <= 1),
                        indptr: indptr.clone(),
                        buf: Default::default(),
                    }
                }
                OpSpec::Neurons {
                    kind,
                    j,
                    output,
                    voltage,
                    refractory,
                } => {
                    let (j, output) = (r(j)?, r(output)?);
                    let n = j.len();
                    same_len(ctx, "output", n, output.len())?;
                    writable(&bases, &output, ctx, "output")?;
                    let (needs_v, needs_r) = match *kind {
                        NeuronKind::Lif {
                            tau_rc,
                            tau_ref,
                            min_voltage,
                            amplitude,
                        } => {
                            lif_params(ctx, "LIF", tau_rc, tau_ref, amplitude)?;
                            if min_voltage.is_nan() || min_voltage > 0.0 {
                                return Err(bad(
                                    ctx,
                                    format!("min_voltage must be <= 0, got {min_voltage}"),
                                ));
                            }
                            (true, true)
                        }
                        NeuronKind::LifRate {
                            tau_rc,
                            tau_ref,
                            amplitude,
                        } => {
                            lif_params(ctx, "LIFRate", tau_rc, tau_ref, amplitude)?;
                            (false, false)
                        }
                        NeuronKind::RectifiedLinear { amplitude } => {
                            finite_param(ctx, "amplitude", amplitude)?;
                            (false, false)
                        }
                        NeuronKind::SpikingRectifiedLinear { amplitude } => {
                            finite_param(ctx, "amplitude", amplitude)?;
                            (true, false)
                        }
                    };
                    let state = |spec: &Option<ViewSpec>,
                                 needed: bool,
                                 name: &str|
                     -> Result<Option<View>, SnnError> {
                        match (spec, needed) {
                            (Some(v), true) => {
                                let v = r(v)?;
                                same_len(ctx, name, n, v.len())?;
                                writable(&bases, &v, ctx, name)?;
                                Ok(Some(v))
                            }
                            (None, false) => Ok(None),
                            (None, true) => Err(bad(ctx, format!("missing {name} state"))),
                            (Some(_), false) => {
                                Err(bad(ctx, format!("this neuron type has no {name} state")))
                            }
                        }
                    };
                    let voltage = state(voltage, needs_v, "voltage")?;
                    let refractory = state(refractory, needs_r, "refractory_time")?;
                    let writes: Vec<&View> = [Some(&output), voltage.as_ref(), refractory.as_ref()]
                        .into_iter()
                        .flatten()
                        .collect();
                    Op::Neurons {
                        inplace: in_place(&[&j], &writes),
                        kind: *kind,
                        j,
                        output,
                        voltage,
                        refractory,
                        buf: Default::default(),
                        scratch: Default::default(),
                    }
                }
                OpSpec::LinearFilter {
                    input,
                    output,
                    state,
                    filter,
                    mode,
                } => {
                    let (input, output, state) = (r(input)?, r(output)?, r(state)?);
                    let n = output.len();
                    same_len(ctx, "input", n, input.len())?;
                    writable(&bases, &output, ctx, "output")?;
                    let nx = filter.order();
                    same_len(ctx, "state X (order x size)", nx * n, state.len())?;
                    if nx > 0 {
                        writable(&bases, &state, ctx, "state X")?;
                    }
                    let mats: Vec<(&str, &[f64], usize)> = match filter {
                        FilterKind::NoX { d } => vec![("D", std::slice::from_ref(d), 1)],
                        FilterKind::OneX { a, b } => vec![
                            ("A", std::slice::from_ref(a), 1),
                            ("B", std::slice::from_ref(b), 1),
                        ],
                        FilterKind::NoD { a, b, c } => vec![
                            ("A", a.as_slice(), nx * nx),
                            ("B", b.as_slice(), nx),
                            ("C", c.as_slice(), nx),
                        ],
                        FilterKind::General { a, b, c, d } => vec![
                            ("A", a.as_slice(), nx * nx),
                            ("B", b.as_slice(), nx),
                            ("C", c.as_slice(), nx),
                            ("D", std::slice::from_ref(d), 1),
                        ],
                    };
                    for (name, m, len) in mats {
                        same_len(ctx, name, len, m.len())?;
                        if let Some(v) = m.iter().find(|v| !v.is_finite()) {
                            return Err(bad(ctx, format!("filter matrix {name} contains {v}")));
                        }
                    }
                    if nx == 0
                        && matches!(filter, FilterKind::NoD { .. } | FilterKind::General { .. })
                    {
                        return Err(bad(ctx, "a stateful filter kind needs at least one state"));
                    }
                    let stateful = if nx > 0 {
                        vec![&output, &state]
                    } else {
                        vec![&output]
                    };
                    Op::LinearFilter {
                        inplace: in_place(&[&input], &stateful),
                        input,
                        output,
                        state,
                        filter: filter.clone(),
                        mode: *mode,
                        buf: Default::default(),
                    }
                }
                OpSpec::Host {
                    id,
                    inputs,
                    outputs,
                } => {
                    host_ops += 1;
                    let inputs = inputs.iter().map(r).collect::<Result<Vec<_>, _>>()?;
                    let outputs = outputs.iter().map(r).collect::<Result<Vec<_>, _>>()?;
                    for o in &outputs {
                        writable(&bases, o, ctx, "host output")?;
                    }
                    Op::Host {
                        id: *id,
                        io: HostIo {
                            inputs: inputs.iter().map(|v| Vec::with_capacity(v.len())).collect(),
                            outputs: outputs
                                .iter()
                                .map(|v| Vec::with_capacity(v.len()))
                                .collect(),
                            output_sizes: outputs.iter().map(View::len).collect(),
                        },
                        inputs,
                        outputs,
                    }
                }
            };
            ops.push(op);
        }
        let mut probes = Vec::with_capacity(probe_specs.len());
        for (k, p) in probe_specs.iter().enumerate() {
            let ctx = format!("probe {k}");
            let v = resolve(&bases, &p.view, &ctx)?;
            if !(p.period.is_finite() && p.period > 0.0) {
                return Err(bad(
                    ctx,
                    format!("period must be finite and > 0, got {}", p.period),
                ));
            }
            probes.push((v, p.period));
        }
        let mem = bases.iter().map(|b| b.init.clone()).collect();
        Ok(Self {
            dt,
            mem,
            ops,
            probe_data: vec![Samples::default(); probes.len()],
            probes,
            step,
            bases,
            host_ops,
            team: team::Team::new(1),
        })
    }

    /// Lets the large ops of a step run on up to `threads` threads (the
    /// caller's and `threads - 1` helpers, started on first use, which spin
    /// for 2 ms after each part before they sleep): neuron populations,
    /// copies, row-wise products and probes of 2048 elements or more, split
    /// in rows. The results are the same bits on any number of threads. 1,
    /// the default, runs everything on the caller's thread; 0 is an error.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), SnnError> {
        if threads == 0 {
            return Err(SnnError::ZeroCount {
                what: "threads",
                value: 0,
            });
        }
        if threads != self.team.threads() {
            self.team = team::Team::new(threads);
        }
        Ok(())
    }

    /// The most threads a step runs on ([`Program::set_threads`]).
    pub fn threads(&self) -> usize {
        self.team.threads()
    }

    /// The time step in seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// How many operators run through the host callback.
    pub fn host_ops(&self) -> usize {
        self.host_ops
    }

    /// Number of base signals.
    pub fn n_bases(&self) -> usize {
        self.mem.len()
    }

    /// The current value of base `i` (C order).
    pub fn base(&self, i: usize) -> Result<&[f64], SnnError> {
        self.mem
            .get(i)
            .map(Vec::as_slice)
            .ok_or(SnnError::UnknownId {
                kind: "base signal",
                index: i,
            })
    }

    /// Overwrites base `i` (e.g. from a caller's copy of the signals).
    pub fn set_base(&mut self, i: usize, value: &[f64]) -> Result<(), SnnError> {
        let b = self.mem.get_mut(i).ok_or(SnnError::UnknownId {
            kind: "base signal",
            index: i,
        })?;
        if b.len() != value.len() {
            return Err(SnnError::DimensionMismatch {
                context: format!("base signal {i}"),
                expected: b.len(),
                got: value.len(),
            });
        }
        b.copy_from_slice(value);
        Ok(())
    }

    /// Sets every base back to its initial value and clears the probe data.
    pub fn reset(&mut self) {
        for (m, b) in self.mem.iter_mut().zip(&self.bases) {
            m.copy_from_slice(&b.init);
        }
        self.clear_probes();
    }

    /// Drops all recorded probe data.
    pub fn clear_probes(&mut self) {
        for d in &mut self.probe_data {
            d.len = 0;
        }
    }

    /// The current step count (the step counter signal).
    pub fn n_steps(&self) -> f64 {
        self.mem[self.step.base][self.step.first()]
    }

    /// Samples recorded by probe `p` so far, rows of the probe's size back to back.
    pub fn probe_data(&self, p: usize) -> Result<&[f64], SnnError> {
        self.probe_data
            .get(p)
            .map(|d| &d.buf[..d.len])
            .ok_or(SnnError::UnknownId {
                kind: "probe",
                index: p,
            })
    }

    /// Number of elements of probe `p`'s signal.
    pub fn probe_size(&self, p: usize) -> Result<usize, SnnError> {
        self.probes
            .get(p)
            .map(|(v, _)| v.len())
            .ok_or(SnnError::UnknownId {
                kind: "probe",
                index: p,
            })
    }

    /// Takes (and clears) the samples recorded by probe `p`.
    pub fn take_probe_data(&mut self, p: usize) -> Result<Vec<f64>, SnnError> {
        self.probe_data
            .get_mut(p)
            .map(Samples::take)
            .ok_or(SnnError::UnknownId {
                kind: "probe",
                index: p,
            })
    }

    /// Gives probe `p` a buffer for its next samples: one that
    /// [`Program::take_probe_data`] returned and its user is done with, so
    /// that the next run writes to memory the system has already mapped
    /// rather than to fresh pages (mapping them is a large part of a step
    /// of a large probe). Its values are not read. Kept if the probe has no
    /// samples and `buf` (with its spare capacity) is larger than its room,
    /// dropped otherwise.
    pub fn give_back_probe_buffer(&mut self, p: usize, mut buf: Vec<f64>) -> Result<(), SnnError> {
        let d = self.probe_data.get_mut(p).ok_or(SnnError::UnknownId {
            kind: "probe",
            index: p,
        })?;
        if d.len == 0 && buf.capacity() > d.buf.len() {
            // The spare capacity is the rest of a run's room: its pages
            // were mapped with the run's (or are a few).
            buf.resize(buf.capacity(), 0.0);
            d.buf = buf;
        }
        Ok(())
    }

    /// Runs `steps` steps. `host(id, io)` runs each [`OpSpec::Host`] op; it
    /// returns an error (e.g. [`SnnError::HostFailed`]) to stop the run.
    /// On an error the step in progress is left partly done, as in Nengo.
    pub fn run_steps<H>(&mut self, steps: u64, mut host: H) -> Result<(), SnnError>
    where
        H: FnMut(usize, &mut HostIo) -> Result<(), SnnError>,
    {
        // Room for every sample of this run up front (a probe that records
        // each step otherwise grows its buffer by copies), up to
        // `Samples::UP_FRONT`: a longer run grows as it goes.
        for ((view, period), data) in self.probes.iter().zip(&mut self.probe_data) {
            let samples = ((steps as f64 / period).ceil() as usize).saturating_add(1);
            data.room(samples.saturating_mul(view.len()).min(Samples::UP_FRONT));
        }
        for _ in 0..steps {
            self.step_once(&mut host)?;
        }
        Ok(())
    }

    fn step_once<H>(&mut self, host: &mut H) -> Result<(), SnnError>
    where
        H: FnMut(usize, &mut HostIo) -> Result<(), SnnError>,
    {
        let dt = self.dt;
        let step_no = self.n_steps() as u64 + 1;
        for (k, op) in self.ops.iter_mut().enumerate() {
            kernels::run(op, &mut self.mem, &mut self.team, dt, k, step_no, host)?;
        }
        let n = self.n_steps();
        for ((view, period), data) in self.probes.iter().zip(&mut self.probe_data) {
            // A period of one step samples every step (and skips the fmod).
            if *period == 1.0 || n % *period < 1.0 {
                let b = &self.mem[view.base];
                let d = data.next(view.len());
                match &view.layout {
                    Layout::Range { start, .. } => {
                        let b = &b[*start..];
                        // A large probe is copied by the team: the first
                        // write to each page of the samples maps it (about a
                        // microsecond a page), on the thread that writes it.
                        kernels::rows(&mut self.team, d, &|at, d| {
                            d.copy_from_slice(&b[at..at + d.len()])
                        });
                    }
                    Layout::Index(ix) => {
                        for (d, &i) in d.iter_mut().zip(ix) {
                            *d = b[i];
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
