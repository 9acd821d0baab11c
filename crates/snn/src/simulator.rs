//! Building a network and running it: seeded, deterministic, batched.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::dists::default_n_eval_points;
use crate::error::{SnnError, finite, positive};
use crate::network::{
    ConnFn, ConnectionId, Decoders, Encoders, EnsembleId, Network, NodeFn, NodeId, NodeKind, Obj,
    ProbeId, ProbeTarget, Transform,
};
use crate::neurons::{Encoded1, Encoded2, NeuronState, NeuronType, Stepper};
use crate::solver::LstsqL2;
use crate::synapse::{Discrete, FilterState, Hold};

/// Simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Time step in seconds (Nengo's 1 ms by default).
    pub dt_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self { dt_s: 0.001 }
    }
}

/// Activity-matrix size above which building uses all threads.
pub(crate) const PARALLEL_MIN_ENTRIES: usize = 1 << 18;

/// The parameters an ensemble was built with.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltEnsemble {
    /// Neurons.
    pub n_neurons: usize,
    /// Dimensions.
    pub dimensions: usize,
    /// Radius.
    pub radius: f64,
    /// Neuron model.
    pub neuron_type: NeuronType,
    /// Unit encoders, row-major `n x d`.
    pub encoders: Vec<f64>,
    /// Gains.
    pub gain: Vec<f64>,
    /// Biases.
    pub bias: Vec<f64>,
    /// Drawn max rates in Hz.
    pub max_rates_hz: Vec<f64>,
    /// Drawn intercepts.
    pub intercepts: Vec<f64>,
    /// Evaluation points, row-major `m x d` (already scaled by the radius).
    pub eval_points: Vec<f64>,
    /// `gain / radius * encoder`, row-major `n x d`: input current per unit input.
    pub scaled_encoders: Vec<f64>,
    /// `scaled_encoders` column-major (`d` rows of `n`), for the step loop.
    encoder_columns: Vec<f64>,
    seed: u64,
}

impl BuiltEnsemble {
    /// Input currents for a represented value `x` (length d).
    #[inline]
    pub fn currents(&self, x: &[f64], j: &mut [f64]) {
        let n = self.n_neurons;
        let (j, bias) = (&mut j[..n], &self.bias[..n]);
        match self.dimensions {
            // The common low-dimensional cases as straight, vectorisable loops.
            1 => {
                let x0 = x[0];
                for ((ji, b), e) in j.iter_mut().zip(bias).zip(&self.scaled_encoders[..n]) {
                    *ji = b + e * x0;
                }
            }
            2 => {
                let (x0, x1) = (x[0], x[1]);
                for ((ji, b), e) in j
                    .iter_mut()
                    .zip(bias)
                    .zip(self.scaled_encoders.chunks_exact(2))
                {
                    *ji = b + e[0] * x0 + e[1] * x1;
                }
            }
            d => {
                for ((ji, b), e) in j
                    .iter_mut()
                    .zip(bias)
                    .zip(self.scaled_encoders.chunks_exact(d))
                {
                    *ji = b + e.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
                }
            }
        }
    }

    /// Steady-state rates (rate model) at each evaluation point, row-major `m x n`.
    pub fn eval_activities(&self, points: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; points.len() / self.dimensions * self.n_neurons];
        self.fill_activities(points, &mut out);
        out
    }

    /// [`BuiltEnsemble::eval_activities`] into `out` (one row of `n` per point).
    fn fill_activities(&self, points: &[f64], out: &mut [f64]) {
        let (n, d) = (self.n_neurons, self.dimensions);
        let rate = self.neuron_type.rate_model();
        let fill = |(row, x): (&mut [f64], &[f64])| {
            self.currents(x, row);
            for v in row.iter_mut() {
                *v = rate.rate(*v);
            }
        };
        // Threads pay off only for big populations; small ones stay on this thread.
        if out.len() > PARALLEL_MIN_ENTRIES {
            out.par_chunks_mut(n)
                .zip(points.par_chunks(d))
                .for_each(fill);
        } else {
            out.chunks_mut(n).zip(points.chunks(d)).for_each(fill);
        }
    }

    /// Solves decoders for `f` (output size `d_out`) with `solver`; `n x d_out`.
    pub fn solve_decoders(
        &self,
        d_out: usize,
        f: Option<&ConnFn>,
        solver: &LstsqL2,
    ) -> Result<Vec<f64>, SnnError> {
        let (n, d) = (self.n_neurons, self.dimensions);
        let m = self.eval_points.len() / d;
        let mut targets = Vec::with_capacity(self.eval_points.len() / d * d_out);
        let mut buf = vec![0.0; d_out];
        for x in self.eval_points.chunks(d) {
            match f {
                Some(f) => f(x, &mut buf),
                None => buf.copy_from_slice(x),
            }
            for &v in &buf {
                finite("connection function output", v)?;
            }
            targets.extend_from_slice(&buf);
        }
        // Activities are computed chunk by chunk inside the solve, never stored whole.
        let x = solver.solve_streamed(n, m, &targets, d_out, |first, out| {
            let points = &self.eval_points[first * d..(first + out.len() / n) * d];
            self.fill_activities(points, out);
        })?;
        // Row-major n x d_out.
        Ok(x.transpose().as_slice().to_vec())
    }
}

#[derive(Clone)]
enum BuiltNode {
    Constant(Vec<f64>),
    Function { size_in: usize, f: NodeFn },
    Passthrough,
}

#[derive(Debug, Clone)]
enum Weights {
    /// From a node: optional function then a transform (`rows x cols`).
    FromNode,
    /// From an ensemble: `d_post x n` combined decoders and transform, stored
    /// neuron-major (`n` blocks of `d_post`) so a spike adds one contiguous block.
    FromEnsemble { neuron_major: Vec<f64> },
}

#[derive(Clone)]
struct BuiltConn {
    pre: Obj,
    post: Obj,
    d_out: usize,
    function: Option<(usize, ConnFn)>,
    transform: Transform,
    weights: Weights,
    filter: Option<Discrete>,
}

impl BuiltConn {
    /// Zero-order-hold synapses show their new value one step later.
    fn delayed(&self) -> bool {
        matches!(self.filter, Some(f) if f.hold == Hold::Zero)
    }
}

/// A built network: parameters drawn, decoders solved, ready to simulate.
#[derive(Clone)]
pub struct Model {
    dt_s: f64,
    nodes: Vec<BuiltNode>,
    node_sizes: Vec<usize>,
    ensembles: Vec<BuiltEnsemble>,
    steppers: Vec<Stepper>,
    conns: Vec<BuiltConn>,
    probes: Vec<(ProbeTarget, Option<Discrete>, Option<Vec<f64>>)>,
    order: Vec<Obj>,
    /// Connections with a zero-order-hold synapse (advanced after all objects).
    delayed: Vec<usize>,
    incoming: Vec<Vec<usize>>,
    outgoing: Vec<Vec<usize>>,
}

fn mix_seed(seed: u64, a: u64, b: u64) -> u64 {
    // SplitMix64 finaliser over the combined words: decorrelates nearby seeds.
    let mut z =
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Model {
    /// Builds `net` for time step `config.dt_s`.
    pub fn build(net: &Network, config: SimConfig) -> Result<Self, SnnError> {
        let dt_s = positive("dt_s", config.dt_s)?;
        if dt_s > 0.1 {
            return Err(SnnError::OutOfRange {
                what: "dt_s",
                value: dt_s,
                expected: "must be <= 0.1 s",
            });
        }
        // Ensembles, and then decoders, are independent: build them in parallel.
        let ensembles = net
            .ensembles
            .par_iter()
            .enumerate()
            .map(|(i, spec)| {
                let seed = spec.seed.unwrap_or_else(|| mix_seed(net.seed, 1, i as u64));
                build_ensemble(spec, seed, dt_s)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let steppers = ensembles
            .iter()
            .map(|e| Stepper::new(e.neuron_type, dt_s))
            .collect();
        let nodes: Vec<BuiltNode> = net
            .nodes
            .iter()
            .map(|k| match k {
                NodeKind::Constant(v) => BuiltNode::Constant(v.clone()),
                NodeKind::Function { size_in, f, .. } => BuiltNode::Function {
                    size_in: *size_in,
                    f: f.clone(),
                },
                NodeKind::Passthrough(_) => BuiltNode::Passthrough,
            })
            .collect();
        let node_sizes = net.nodes.iter().map(NodeKind::size_out).collect();
        let conns = net
            .connections
            .par_iter()
            .map(|c| {
                let d_out = net.size_in(c.post)?;
                let filter = c.spec.synapse.map(|s| s.discretise(dt_s)).transpose()?;
                let weights = match c.pre {
                    Obj::Node(_) => Weights::FromNode,
                    Obj::Ensemble(e) => {
                        let ens = &ensembles[e.0];
                        let fn_out = c.spec.function.as_ref().map_or(ens.dimensions, |(n, _)| *n);
                        let dec = match &c.spec.decoders {
                            Decoders::Solve(s) => ens.solve_decoders(
                                fn_out,
                                c.spec.function.as_ref().map(|(_, f)| f),
                                s,
                            )?,
                            Decoders::Given(d) => d.clone(),
                        };
                        Weights::FromEnsemble {
                            neuron_major: combine(
                                &dec,
                                ens.n_neurons,
                                fn_out,
                                &c.spec.transform,
                                d_out,
                            ),
                        }
                    }
                };
                Ok(BuiltConn {
                    pre: c.pre,
                    post: c.post,
                    d_out,
                    function: c.spec.function.clone(),
                    transform: c.spec.transform.clone(),
                    weights,
                    filter,
                })
            })
            .collect::<Result<Vec<_>, SnnError>>()?;
        let probes = net
            .probes
            .iter()
            .map(|p| {
                // Probes filter without delay: the recording at t includes the
                // sample at t (a zero-order hold's weight moves to the current sample).
                let filter = p
                    .synapse
                    .map(|s| s.discretise(dt_s))
                    .transpose()?
                    .map(|f| Discrete {
                        b_prev: if f.hold == Hold::Zero { 0.0 } else { f.b_prev },
                        b_now: if f.hold == Hold::Zero {
                            f.b_prev
                        } else {
                            f.b_now
                        },
                        hold: Hold::Linear,
                        ..f
                    });
                let decoders = match p.target {
                    ProbeTarget::Decoded(e) => {
                        let ens = &ensembles[e.0];
                        let dec = ens.solve_decoders(ens.dimensions, None, &LstsqL2::default())?;
                        Some(combine(
                            &dec,
                            ens.n_neurons,
                            ens.dimensions,
                            &Transform::Identity,
                            ens.dimensions,
                        ))
                    }
                    _ => None,
                };
                Ok((p.target, filter, decoders))
            })
            .collect::<Result<Vec<_>, SnnError>>()?;
        let n_obj = net.nodes.len() + net.ensembles.len();
        let index = |o: Obj| match o {
            Obj::Node(n) => n.0,
            Obj::Ensemble(e) => net.nodes.len() + e.0,
        };
        let mut incoming = vec![Vec::new(); n_obj];
        let mut outgoing = vec![Vec::new(); n_obj];
        for (ci, c) in conns.iter().enumerate() {
            incoming[index(c.post)].push(ci);
            outgoing[index(c.pre)].push(ci);
        }
        let objs: Vec<Obj> = (0..net.nodes.len())
            .map(|i| Obj::Node(NodeId(i)))
            .chain((0..net.ensembles.len()).map(|i| Obj::Ensemble(EnsembleId(i))))
            .collect();
        // Kahn's algorithm over the connections that act within one step.
        let mut indeg = vec![0usize; n_obj];
        for c in conns.iter().filter(|c| !c.delayed()) {
            indeg[index(c.post)] += 1;
        }
        let mut ready: Vec<usize> = (0..n_obj).filter(|&i| indeg[i] == 0).rev().collect();
        let mut order = Vec::with_capacity(n_obj);
        while let Some(i) = ready.pop() {
            order.push(objs[i]);
            for &ci in &outgoing[i] {
                if !conns[ci].delayed() {
                    let p = index(conns[ci].post);
                    indeg[p] -= 1;
                    if indeg[p] == 0 {
                        ready.push(p);
                    }
                }
            }
        }
        if order.len() != n_obj {
            let stuck = (0..n_obj).find(|&i| indeg[i] > 0).map(|i| objs[i]);
            return Err(SnnError::AlgebraicLoop {
                object: format!("{stuck:?}"),
            });
        }
        let delayed = (0..conns.len()).filter(|&ci| conns[ci].delayed()).collect();
        Ok(Self {
            dt_s,
            nodes,
            node_sizes,
            ensembles,
            steppers,
            conns,
            probes,
            order,
            delayed,
            incoming,
            outgoing,
        })
    }

    /// Time step in seconds.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The built parameters of an ensemble.
    pub fn ensemble(&self, id: EnsembleId) -> Result<&BuiltEnsemble, SnnError> {
        self.ensembles.get(id.0).ok_or(SnnError::UnknownId {
            kind: "ensemble",
            index: id.0,
        })
    }

    /// Number of neurons in the model.
    pub fn n_neurons(&self) -> usize {
        self.ensembles.iter().map(|e| e.n_neurons).sum()
    }

    /// Combined decoders of a connection from an ensemble, row-major `n x d_post`.
    pub fn connection_weights(&self, id: ConnectionId) -> Result<&[f64], SnnError> {
        match self.conns.get(id.0).map(|c| &c.weights) {
            Some(Weights::FromEnsemble { neuron_major }) => Ok(neuron_major),
            Some(Weights::FromNode) => Err(SnnError::UnknownId {
                kind: "ensemble connection",
                index: id.0,
            }),
            None => Err(SnnError::UnknownId {
                kind: "connection",
                index: id.0,
            }),
        }
    }

    /// Replaces the combined weights (`n x d_post`, row-major) of a connection
    /// from an ensemble, for example after training.
    pub fn set_connection_weights(
        &mut self,
        id: ConnectionId,
        weights: Vec<f64>,
    ) -> Result<(), SnnError> {
        let conn = self.conns.get_mut(id.0).ok_or(SnnError::UnknownId {
            kind: "connection",
            index: id.0,
        })?;
        let Obj::Ensemble(e) = conn.pre else {
            return Err(SnnError::UnknownId {
                kind: "ensemble connection",
                index: id.0,
            });
        };
        let expected = self.ensembles[e.0].n_neurons * conn.d_out;
        if weights.len() != expected {
            return Err(SnnError::DimensionMismatch {
                context: "connection weights".into(),
                expected,
                got: weights.len(),
            });
        }
        for &w in &weights {
            finite("connection weight", w)?;
        }
        conn.weights = Weights::FromEnsemble {
            neuron_major: weights,
        };
        Ok(())
    }

    fn obj_index(&self, o: Obj) -> usize {
        match o {
            Obj::Node(n) => n.0,
            Obj::Ensemble(e) => self.nodes.len() + e.0,
        }
    }

    /// Fresh state for trial `trial` (initial voltages drawn from the seed and trial).
    pub fn new_state(&self, trial: u64) -> SimState {
        let neurons = self
            .ensembles
            .iter()
            .map(|e| {
                let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(e.seed, 2, trial));
                let v = match e.neuron_type {
                    // Nengo's LIF initial state: voltages U(0, 1), not refractory.
                    NeuronType::Lif(_) | NeuronType::SpikingRectifiedLinear { .. } => {
                        (0..e.n_neurons).map(|_| rng.random::<f64>()).collect()
                    }
                    _ => vec![0.0; e.n_neurons],
                };
                NeuronState::new(v)
            })
            .collect();
        let n_obj = self.nodes.len() + self.ensembles.len();
        let mut obj_in = vec![Vec::new(); n_obj];
        let mut obj_out = vec![Vec::new(); n_obj];
        for (i, n) in self.nodes.iter().enumerate() {
            let size_in = match n {
                BuiltNode::Constant(_) => 0,
                BuiltNode::Function { size_in, .. } => *size_in,
                BuiltNode::Passthrough => self.node_sizes[i],
            };
            obj_in[i] = vec![0.0; size_in];
            obj_out[i] = vec![0.0; self.node_sizes[i]];
        }
        for (i, e) in self.ensembles.iter().enumerate() {
            obj_in[self.nodes.len() + i] = vec![0.0; e.dimensions];
            obj_out[self.nodes.len() + i] = vec![0.0; e.n_neurons];
        }
        let conn_buf = self.conns.iter().map(|c| vec![0.0; c.d_out]).collect();
        let conn_u = self.conns.iter().map(|c| vec![0.0; c.d_out]).collect();
        let fn_buf = self
            .conns
            .iter()
            .map(|c| vec![0.0; c.function.as_ref().map_or(0, |(n, _)| *n)])
            .collect();
        let filters = self
            .conns
            .iter()
            .map(|c| c.filter.map(|_| FilterState::zeros(c.d_out)))
            .collect();
        let probe_state = self
            .probes
            .iter()
            .map(|(t, f, _)| {
                let d = self.probe_dims(*t);
                (f.map(|_| FilterState::zeros(d)), vec![0.0; d], Vec::new())
            })
            .collect();
        let max_n = self
            .ensembles
            .iter()
            .map(|e| e.n_neurons)
            .max()
            .unwrap_or(0);
        SimState {
            trial,
            step: 0,
            neurons,
            obj_in,
            obj_out,
            currents: vec![0.0; max_n],
            conn_buf,
            conn_u,
            fn_buf,
            filters,
            probe_state,
            overrides: Vec::new(),
            spike_counts: vec![0; self.ensembles.len()],
        }
    }

    fn probe_dims(&self, t: ProbeTarget) -> usize {
        match t {
            ProbeTarget::Decoded(e) => self.ensembles[e.0].dimensions,
            ProbeTarget::Neurons(e) => self.ensembles[e.0].n_neurons,
            ProbeTarget::Node(n) => self.node_sizes[n.0],
            ProbeTarget::Connection(c) => self.conns[c.0].d_out,
        }
    }

    /// Advances `state` by one step.
    pub fn step(&self, state: &mut SimState) {
        state.step += 1;
        let t = state.step as f64 * self.dt_s;
        let n_nodes = self.nodes.len();
        for &obj in &self.order {
            let oi = self.obj_index(obj);
            // Gather the input: the sum of what the incoming connections deliver.
            {
                let x = &mut state.obj_in[oi];
                match self.incoming[oi].as_slice() {
                    [] => {}
                    // One input (the common case): its value (0 + value, up to the sign of zero).
                    &[ci] => x.copy_from_slice(&state.conn_buf[ci]),
                    many => {
                        x.fill(0.0);
                        for &ci in many {
                            for (a, b) in x.iter_mut().zip(&state.conn_buf[ci]) {
                                *a += b;
                            }
                        }
                    }
                }
            }
            match obj {
                Obj::Node(n) => {
                    let out = &mut state.obj_out[oi];
                    if let Some((_, sig)) = state.overrides.iter().find(|(id, _)| *id == n) {
                        sig.write(t, out);
                    } else {
                        match &self.nodes[n.0] {
                            BuiltNode::Constant(v) => out.copy_from_slice(v),
                            BuiltNode::Function { f, .. } => f(t, &state.obj_in[oi], out),
                            BuiltNode::Passthrough => out.copy_from_slice(&state.obj_in[oi]),
                        }
                    }
                }
                Obj::Ensemble(e) => {
                    let ens = &self.ensembles[e.0];
                    let n = ens.n_neurons;
                    let (x, out, neurons) = (
                        &state.obj_in[oi],
                        &mut state.obj_out[oi],
                        &mut state.neurons[e.0],
                    );
                    let stepper = &self.steppers[e.0];
                    let bias = &ens.bias[..n];
                    // Low dimensions: currents computed inside the neuron update.
                    let count = match ens.dimensions {
                        1 => stepper.step_with(
                            &Encoded1 {
                                bias,
                                enc: &ens.scaled_encoders,
                                x: x[0],
                            },
                            out,
                            neurons,
                        ),
                        2 => stepper.step_with(
                            &Encoded2 {
                                bias,
                                enc0: &ens.encoder_columns[..n],
                                enc1: &ens.encoder_columns[n..],
                                x: [x[0], x[1]],
                            },
                            out,
                            neurons,
                        ),
                        _ => {
                            let j = &mut state.currents[..n];
                            ens.currents(x, j);
                            stepper.step(j, out, neurons)
                        }
                    };
                    state.spike_counts[e.0] += count as u64;
                }
            }
            for &ci in &self.outgoing[oi] {
                self.conn_output(ci, oi, state);
                let c = &self.conns[ci];
                if !c.delayed() {
                    match (&c.filter, &mut state.filters[ci]) {
                        (Some(f), Some(fs)) => {
                            fs.step(f, &state.conn_u[ci]);
                            state.conn_buf[ci].copy_from_slice(&fs.y);
                        }
                        _ => {
                            let (u, b) = (&state.conn_u[ci], &mut state.conn_buf[ci]);
                            b.copy_from_slice(u);
                        }
                    }
                }
            }
        }
        // Zero-order-hold synapses: advance now, seen by their targets next step.
        for &ci in &self.delayed {
            if let (Some(f), Some(fs)) = (&self.conns[ci].filter, &mut state.filters[ci]) {
                fs.step(f, &state.conn_u[ci]);
                state.conn_buf[ci].copy_from_slice(&fs.y);
            }
        }
        let _ = n_nodes;
        self.record_probes(state);
    }

    fn conn_output(&self, ci: usize, pre_index: usize, state: &mut SimState) {
        let c = &self.conns[ci];
        let u = &mut state.conn_u[ci];
        match (&c.weights, c.pre) {
            (Weights::FromEnsemble { neuron_major }, Obj::Ensemble(e)) => {
                let d = c.d_out;
                let a = &state.obj_out[pre_index];
                if self.ensembles[e.0].neuron_type.is_spiking() {
                    // Only spiking neurons contribute: add their weight blocks,
                    // in index order (the sums are those of the dense product).
                    let spiked = state.neurons[e.0].spiked();
                    match d {
                        1 => {
                            let mut acc = 0.0;
                            for &i in spiked {
                                let i = i as usize;
                                acc += neuron_major[i] * a[i];
                            }
                            u[0] = acc;
                        }
                        2 => {
                            let (mut acc0, mut acc1) = (0.0, 0.0);
                            for &i in spiked {
                                let i = i as usize;
                                let (w, s) = (&neuron_major[2 * i..2 * i + 2], a[i]);
                                acc0 += w[0] * s;
                                acc1 += w[1] * s;
                            }
                            u[0] = acc0;
                            u[1] = acc1;
                        }
                        _ => {
                            u.fill(0.0);
                            for &i in spiked {
                                let i = i as usize;
                                let s = a[i];
                                for (uk, w) in u.iter_mut().zip(&neuron_major[i * d..(i + 1) * d]) {
                                    *uk += w * s;
                                }
                            }
                        }
                    }
                } else {
                    u.fill(0.0);
                    for (i, &s) in a.iter().enumerate() {
                        if s != 0.0 {
                            for (uk, w) in u.iter_mut().zip(&neuron_major[i * d..(i + 1) * d]) {
                                *uk += w * s;
                            }
                        }
                    }
                }
            }
            _ => {
                let x = &state.obj_out[pre_index];
                let v: &[f64] = match &c.function {
                    Some((_, f)) => {
                        f(x, &mut state.fn_buf[ci]);
                        &state.fn_buf[ci]
                    }
                    None => x,
                };
                apply_transform(&c.transform, v, u);
            }
        }
    }

    fn record_probes(&self, state: &mut SimState) {
        for (pi, (target, filter, decoders)) in self.probes.iter().enumerate() {
            let (fs, buf, data) = &mut state.probe_state[pi];
            match target {
                ProbeTarget::Decoded(e) => {
                    let ens = &self.ensembles[e.0];
                    let a = &state.obj_out[self.nodes.len() + e.0];
                    let dec = decoders.as_ref().expect("decoded probes carry decoders");
                    let d = ens.dimensions;
                    buf.fill(0.0);
                    for (i, &s) in a.iter().enumerate() {
                        if s != 0.0 {
                            for (b, w) in buf.iter_mut().zip(&dec[i * d..(i + 1) * d]) {
                                *b += w * s;
                            }
                        }
                    }
                }
                ProbeTarget::Neurons(e) => {
                    buf.copy_from_slice(&state.obj_out[self.nodes.len() + e.0])
                }
                ProbeTarget::Node(n) => buf.copy_from_slice(&state.obj_out[n.0]),
                ProbeTarget::Connection(c) => buf.copy_from_slice(&state.conn_buf[c.0]),
            }
            match (filter, fs) {
                (Some(f), Some(fs)) => {
                    fs.step(f, buf);
                    data.extend_from_slice(&fs.y);
                }
                _ => data.extend_from_slice(buf),
            }
        }
    }
}

/// Combines `n x fn_out` decoders with a transform into `n x d_out` weights.
fn combine(dec: &[f64], n: usize, fn_out: usize, t: &Transform, d_out: usize) -> Vec<f64> {
    let mut w = vec![0.0; n * d_out];
    for i in 0..n {
        apply_transform(
            t,
            &dec[i * fn_out..(i + 1) * fn_out],
            &mut w[i * d_out..(i + 1) * d_out],
        );
    }
    w
}

fn apply_transform(t: &Transform, v: &[f64], out: &mut [f64]) {
    match t {
        Transform::Identity => out.copy_from_slice(v),
        Transform::Scalar(s) => {
            for (o, x) in out.iter_mut().zip(v) {
                *o = s * x;
            }
        }
        Transform::Matrix { cols, data, .. } => {
            for (r, o) in out.iter_mut().enumerate() {
                *o = data[r * cols..(r + 1) * cols]
                    .iter()
                    .zip(v)
                    .map(|(a, b)| a * b)
                    .sum();
            }
        }
    }
}

fn build_ensemble(
    spec: &crate::network::EnsembleSpec,
    seed: u64,
    dt_s: f64,
) -> Result<BuiltEnsemble, SnnError> {
    let _ = dt_s;
    let (n, d) = (spec.n_neurons, spec.dimensions);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = spec
        .n_eval_points
        .unwrap_or_else(|| default_n_eval_points(n, d));
    let mut eval_points = spec.eval_points.sample(m, d, &mut rng)?;
    for v in &mut eval_points {
        *v *= spec.radius;
    }
    let mut encoders = match &spec.encoders {
        Encoders::Dist(dist) => dist.sample(n, d, &mut rng)?,
        Encoders::Given(e) => e.clone(),
    };
    for row in encoders.chunks_mut(d) {
        let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Err(SnnError::OutOfRange {
                what: "encoder norm",
                value: 0.0,
                expected: "encoders must be non-zero",
            });
        }
        for v in row.iter_mut() {
            *v /= norm;
        }
    }
    let max_rates_hz = spec.max_rates.sample(n, 1, &mut rng)?;
    let intercepts = spec.intercepts.sample(n, 1, &mut rng)?;
    let mut gain = Vec::with_capacity(n);
    let mut bias = Vec::with_capacity(n);
    for (&r, &x) in max_rates_hz.iter().zip(&intercepts) {
        let (g, b) = spec.neuron_type.gain_bias(r, x)?;
        gain.push(g);
        bias.push(b);
    }
    let scaled_encoders: Vec<f64> = encoders
        .chunks(d)
        .zip(&gain)
        .flat_map(|(row, g)| row.iter().map(move |e| e * g / spec.radius))
        .collect();
    let encoder_columns = (0..d)
        .flat_map(|k| scaled_encoders.iter().skip(k).step_by(d).copied())
        .collect();
    Ok(BuiltEnsemble {
        n_neurons: n,
        dimensions: d,
        radius: spec.radius,
        neuron_type: spec.neuron_type,
        encoders,
        gain,
        bias,
        max_rates_hz,
        intercepts,
        eval_points,
        scaled_encoders,
        encoder_columns,
        seed,
    })
}

/// A function of time writing a node's output.
pub type SignalFn = Arc<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// A node's output for one trial, overriding its built function.
#[derive(Clone)]
pub enum Signal {
    /// A constant.
    Constant(Vec<f64>),
    /// A function of time.
    Function(SignalFn),
}

impl Signal {
    fn write(&self, t: f64, out: &mut [f64]) {
        match self {
            Signal::Constant(v) => out.copy_from_slice(v),
            Signal::Function(f) => f(t, out),
        }
    }
}

/// The mutable state of one simulation (one trial).
#[derive(Clone)]
pub struct SimState {
    trial: u64,
    step: u64,
    neurons: Vec<NeuronState>,
    obj_in: Vec<Vec<f64>>,
    obj_out: Vec<Vec<f64>>,
    currents: Vec<f64>,
    conn_buf: Vec<Vec<f64>>,
    conn_u: Vec<Vec<f64>>,
    fn_buf: Vec<Vec<f64>>,
    filters: Vec<Option<FilterState>>,
    probe_state: Vec<(Option<FilterState>, Vec<f64>, Vec<f64>)>,
    overrides: Vec<(NodeId, Signal)>,
    spike_counts: Vec<u64>,
}

impl SimState {
    /// Steps simulated so far.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Recorded data of a probe, row-major `steps x dims`.
    pub fn probe_data(&self, id: ProbeId) -> Result<&[f64], SnnError> {
        self.probe_state
            .get(id.0)
            .map(|p| p.2.as_slice())
            .ok_or(SnnError::UnknownId {
                kind: "probe",
                index: id.0,
            })
    }

    /// Total spikes emitted by an ensemble so far.
    pub fn spike_count(&self, id: EnsembleId) -> Result<u64, SnnError> {
        self.spike_counts
            .get(id.0)
            .copied()
            .ok_or(SnnError::UnknownId {
                kind: "ensemble",
                index: id.0,
            })
    }

    /// Membrane voltages of an ensemble.
    pub fn voltages(&self, id: EnsembleId) -> Result<&[f64], SnnError> {
        self.neurons
            .get(id.0)
            .map(|n| n.voltage.as_slice())
            .ok_or(SnnError::UnknownId {
                kind: "ensemble",
                index: id.0,
            })
    }
}

/// One independent trial of a batch: node overrides and a trial index for the
/// initial state.
#[derive(Clone)]
pub struct Trial {
    /// Nodes whose output this trial replaces.
    pub inputs: Vec<(NodeId, Signal)>,
    /// Trial index: picks the initial voltages (trial 0 = a plain run).
    pub index: u64,
}

/// Runs a [`Model`]: `run`, `reset`, probes, and batches of trials.
pub struct Simulator {
    model: Arc<Model>,
    state: SimState,
}

impl Simulator {
    /// Builds `net` with `config`.
    pub fn new(net: &Network, config: SimConfig) -> Result<Self, SnnError> {
        Ok(Self::from_model(Model::build(net, config)?))
    }

    /// Wraps an already built model.
    pub fn from_model(model: Model) -> Self {
        let state = model.new_state(0);
        Self {
            model: Arc::new(model),
            state,
        }
    }

    /// The built model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Mutable access to the model (e.g. to set trained weights); resets the state.
    pub fn model_mut(&mut self) -> &mut Model {
        self.reset();
        Arc::make_mut(&mut self.model)
    }

    /// Time step.
    pub fn dt_s(&self) -> f64 {
        self.model.dt_s
    }

    /// Simulated time so far.
    pub fn time_s(&self) -> f64 {
        self.state.step as f64 * self.model.dt_s
    }

    /// Runs `n` steps.
    pub fn run_steps(&mut self, n: u64) {
        for _ in 0..n {
            self.model.step(&mut self.state);
        }
    }

    /// Runs for `duration_s` (rounded to whole steps).
    pub fn run(&mut self, duration_s: f64) -> Result<(), SnnError> {
        let n = steps_for(duration_s, self.model.dt_s)?;
        self.run_steps(n);
        Ok(())
    }

    /// Back to time zero with the initial state (same seed, same result);
    /// inputs set with [`Simulator::set_input`] stay.
    pub fn reset(&mut self) {
        let overrides = std::mem::take(&mut self.state.overrides);
        self.state = self.model.new_state(self.state.trial);
        self.state.overrides = overrides;
    }

    /// The current state (probe data, spike counts).
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// Recorded data of a probe, row-major `steps x dims`.
    pub fn data(&self, id: ProbeId) -> Result<&[f64], SnnError> {
        self.state.probe_data(id)
    }

    /// Overrides a node's output from now on (for this simulator's run).
    pub fn set_input(&mut self, node: NodeId, signal: Signal) -> Result<(), SnnError> {
        self.check_override(node, &signal)?;
        self.state.overrides.retain(|(id, _)| *id != node);
        self.state.overrides.push((node, signal));
        Ok(())
    }

    fn check_override(&self, node: NodeId, signal: &Signal) -> Result<(), SnnError> {
        let size = *self
            .model
            .node_sizes
            .get(node.0)
            .ok_or(SnnError::UnknownId {
                kind: "node",
                index: node.0,
            })?;
        if let Signal::Constant(v) = signal {
            if v.len() != size {
                return Err(SnnError::DimensionMismatch {
                    context: "node override".into(),
                    expected: size,
                    got: v.len(),
                });
            }
            for &x in v {
                finite("node input", x)?;
            }
        }
        Ok(())
    }

    /// Runs independent trials for `duration_s` each, in parallel, and returns
    /// their final states (with probe data). Each trial starts from its own
    /// initial state; the simulator's own state is untouched.
    pub fn run_batch(&self, trials: &[Trial], duration_s: f64) -> Result<Vec<SimState>, SnnError> {
        let n = steps_for(duration_s, self.model.dt_s)?;
        for t in trials {
            for (node, sig) in &t.inputs {
                self.check_override(*node, sig)?;
            }
        }
        let model = &self.model;
        Ok(trials
            .par_iter()
            .map(|t| {
                let mut s = model.new_state(t.index);
                s.overrides = t.inputs.clone();
                for _ in 0..n {
                    model.step(&mut s);
                }
                s
            })
            .collect())
    }
}

/// Whole steps in `duration_s`.
pub(crate) fn steps_for(duration_s: f64, dt_s: f64) -> Result<u64, SnnError> {
    finite("duration_s", duration_s)?;
    if duration_s < 0.0 {
        return Err(SnnError::OutOfRange {
            what: "duration_s",
            value: duration_s,
            expected: "must be >= 0",
        });
    }
    Ok((duration_s / dt_s).round() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::EnsembleSpec;

    #[test]
    fn fused_currents_step_exactly_like_precomputed_ones() {
        // The step loop computes 1-D and 2-D currents inside the LIF update;
        // it must match BuiltEnsemble::currents followed by a plain step bit
        // for bit, or decoders and spikes would disagree.
        for d in [1, 2] {
            let spec = EnsembleSpec::new(70, d);
            let ens = build_ensemble(&spec, 11, 0.001).unwrap();
            let stepper = Stepper::new(ens.neuron_type, 0.001);
            let v0: Vec<f64> = (0..70).map(|i| (i as f64 * 0.37).fract()).collect();
            let (mut fused, mut plain) = (NeuronState::new(v0.clone()), NeuronState::new(v0));
            let (mut out_f, mut out_p, mut j) = (vec![0.0; 70], vec![0.0; 70], vec![0.0; 70]);
            for step in 0..3000 {
                let t = step as f64 * 0.001;
                let x = [(7.0 * t).sin(), (3.0 * t).cos()];
                let n = ens.n_neurons;
                if d == 1 {
                    let src = Encoded1 {
                        bias: &ens.bias,
                        enc: &ens.scaled_encoders,
                        x: x[0],
                    };
                    stepper.step_with(&src, &mut out_f, &mut fused);
                } else {
                    let src = Encoded2 {
                        bias: &ens.bias,
                        enc0: &ens.encoder_columns[..n],
                        enc1: &ens.encoder_columns[n..],
                        x,
                    };
                    stepper.step_with(&src, &mut out_f, &mut fused);
                }
                ens.currents(&x[..d], &mut j);
                stepper.step(&j, &mut out_p, &mut plain);
                assert_eq!(out_f, out_p, "d {d} step {step}");
                assert_eq!(fused.voltage, plain.voltage, "d {d} step {step}");
                assert_eq!(fused.spiked(), plain.spiked());
            }
        }
    }
}
