//! Describing a network: nodes, ensembles, connections and probes.
//!
//! A [`Network`] is only a description; [`crate::Simulator::new`] builds it
//! (solves decoders, draws parameters) for a given time step.

use std::fmt;
use std::sync::Arc;

use crate::dists::Dist;
use crate::error::{SnnError, count, positive};
use crate::neurons::NeuronType;
use crate::solver::LstsqL2;
use crate::synapse::Lowpass;

/// A function of time and input writing a node's output: `f(t_s, x, out)`.
pub type NodeFn = Arc<dyn Fn(f64, &[f64], &mut [f64]) + Send + Sync>;
/// A function computed across a connection: `f(x, out)`.
pub type ConnFn = Arc<dyn Fn(&[f64], &mut [f64]) + Send + Sync>;

/// Id of a node in its network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodeId(pub(crate) usize);
/// Id of an ensemble in its network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EnsembleId(pub(crate) usize);
/// Id of a connection in its network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConnectionId(pub(crate) usize);
/// Id of a probe in its network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ProbeId(pub(crate) usize);

/// Either end of a connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Obj {
    /// A node.
    Node(NodeId),
    /// An ensemble (its decoded value).
    Ensemble(EnsembleId),
}

impl From<NodeId> for Obj {
    fn from(id: NodeId) -> Self {
        Obj::Node(id)
    }
}

impl From<EnsembleId> for Obj {
    fn from(id: EnsembleId) -> Self {
        Obj::Ensemble(id)
    }
}

/// What a node computes.
#[derive(Clone)]
#[non_exhaustive]
pub enum NodeKind {
    /// A constant output.
    Constant(Vec<f64>),
    /// `out = f(t, x)`: an input (size_in 0), an output sink or any function.
    Function {
        /// Input size.
        size_in: usize,
        /// Output size.
        size_out: usize,
        /// The function.
        f: NodeFn,
    },
    /// Output equals the summed input.
    Passthrough(usize),
}

impl fmt::Debug for NodeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NodeKind::Constant(v) => f.debug_tuple("Constant").field(v).finish(),
            NodeKind::Function {
                size_in, size_out, ..
            } => f
                .debug_struct("Function")
                .field("size_in", size_in)
                .field("size_out", size_out)
                .finish_non_exhaustive(),
            NodeKind::Passthrough(n) => f.debug_tuple("Passthrough").field(n).finish(),
        }
    }
}

impl NodeKind {
    /// A time-varying input `f(t_s, out)` with `size_out` values.
    pub fn input(size_out: usize, f: impl Fn(f64, &mut [f64]) + Send + Sync + 'static) -> Self {
        NodeKind::Function {
            size_in: 0,
            size_out,
            f: Arc::new(move |t, _x, out| f(t, out)),
        }
    }

    /// Input size.
    pub fn size_in(&self) -> usize {
        match self {
            NodeKind::Constant(_) => 0,
            NodeKind::Function { size_in, .. } => *size_in,
            NodeKind::Passthrough(n) => *n,
        }
    }

    /// Output size.
    pub fn size_out(&self) -> usize {
        match self {
            NodeKind::Constant(v) => v.len(),
            NodeKind::Function { size_out, .. } => *size_out,
            NodeKind::Passthrough(n) => *n,
        }
    }
}

/// Encoders: drawn from a distribution or given (n rows of d).
#[derive(Debug, Clone, PartialEq)]
pub enum Encoders {
    /// Drawn and normalised to unit length.
    Dist(Dist),
    /// Given explicitly, row-major `n x d`; normalised to unit length.
    Given(Vec<f64>),
}

/// An ensemble of neurons representing a `dimensions`-vector (NEF).
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleSpec {
    /// Number of neurons.
    pub n_neurons: usize,
    /// Represented dimensions.
    pub dimensions: usize,
    /// Neuron model.
    pub neuron_type: NeuronType,
    /// Radius of the represented space.
    pub radius: f64,
    /// Firing rate at the preferred direction and |x| = radius, in Hz.
    pub max_rates: Dist,
    /// Where the neurons start firing along their preferred direction.
    pub intercepts: Dist,
    /// Preferred directions.
    pub encoders: Encoders,
    /// Evaluation points for decoder solving (scaled by the radius).
    pub eval_points: Dist,
    /// Number of evaluation points; `None` for Nengo's default.
    pub n_eval_points: Option<usize>,
    /// Seed for this ensemble; `None` to derive it from the network seed.
    pub seed: Option<u64>,
}

impl EnsembleSpec {
    /// `n_neurons` LIF neurons in `dimensions` dimensions with Nengo's defaults.
    pub fn new(n_neurons: usize, dimensions: usize) -> Self {
        Self {
            n_neurons,
            dimensions,
            neuron_type: NeuronType::default(),
            radius: 1.0,
            max_rates: Dist::default_max_rates(),
            intercepts: Dist::default_intercepts(),
            encoders: Encoders::Dist(Dist::default_encoders()),
            eval_points: Dist::default_eval_points(),
            n_eval_points: None,
            seed: None,
        }
    }

    /// The same ensemble with another neuron model.
    pub fn with_neuron_type(mut self, neuron_type: NeuronType) -> Self {
        self.neuron_type = neuron_type;
        self
    }

    /// The same ensemble with another radius.
    pub fn with_radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }

    /// The same ensemble with a fixed seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    pub(crate) fn validate(&self) -> Result<(), SnnError> {
        count("n_neurons", self.n_neurons)?;
        count("dimensions", self.dimensions)?;
        self.neuron_type.validate()?;
        positive("radius", self.radius)?;
        self.max_rates.validate()?;
        self.intercepts.validate()?;
        self.eval_points.validate()?;
        if let Some(m) = self.n_eval_points {
            count("n_eval_points", m)?;
        }
        match &self.encoders {
            Encoders::Dist(d) => d.validate()?,
            Encoders::Given(e) => {
                if e.len() != self.n_neurons * self.dimensions {
                    return Err(SnnError::DimensionMismatch {
                        context: "given encoders".into(),
                        expected: self.n_neurons * self.dimensions,
                        got: e.len(),
                    });
                }
                for &v in e {
                    crate::error::finite("encoder", v)?;
                }
            }
        }
        Ok(())
    }
}

/// A linear map applied after the connection's function.
#[derive(Debug, Clone, PartialEq)]
pub enum Transform {
    /// Identity (sizes must match).
    Identity,
    /// A scalar times the identity.
    Scalar(f64),
    /// A `rows x cols` matrix, row-major.
    Matrix {
        /// Output size (post's input size).
        rows: usize,
        /// Input size (function output size).
        cols: usize,
        /// Entries, row-major.
        data: Vec<f64>,
    },
}

/// How the decoders of an ensemble's outgoing connection are found.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoders {
    /// Solved at build time.
    Solve(LstsqL2),
    /// Given: `n_neurons x function size` row-major (Nengo's `NoSolver`).
    Given(Vec<f64>),
}

/// Parameters of a connection.
#[derive(Clone)]
pub struct ConnectionSpec {
    /// Function computed across the connection, with its output size.
    pub function: Option<(usize, ConnFn)>,
    /// Linear map after the function.
    pub transform: Transform,
    /// Synapse; `None` passes the value through within the same step.
    pub synapse: Option<Lowpass>,
    /// Decoders (only for connections from ensembles).
    pub decoders: Decoders,
}

impl fmt::Debug for ConnectionSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ConnectionSpec")
            .field("function_size", &self.function.as_ref().map(|(n, _)| *n))
            .field("transform", &self.transform)
            .field("synapse", &self.synapse)
            .field("decoders", &self.decoders)
            .finish()
    }
}

impl Default for ConnectionSpec {
    /// Identity, Nengo's 5 ms lowpass, LstsqL2 with reg 0.1.
    fn default() -> Self {
        Self {
            function: None,
            transform: Transform::Identity,
            synapse: Some(Lowpass::nengo_default()),
            decoders: Decoders::Solve(LstsqL2::default()),
        }
    }
}

impl ConnectionSpec {
    /// Computes `f` (with `size_out` outputs) across the connection.
    pub fn function(
        mut self,
        size_out: usize,
        f: impl Fn(&[f64], &mut [f64]) + Send + Sync + 'static,
    ) -> Self {
        self.function = Some((size_out, Arc::new(f)));
        self
    }

    /// Sets the transform.
    pub fn transform(mut self, transform: Transform) -> Self {
        self.transform = transform;
        self
    }

    /// Sets the synapse.
    pub fn synapse(mut self, synapse: Option<Lowpass>) -> Self {
        self.synapse = synapse;
        self
    }

    /// Sets the solver.
    pub fn solver(mut self, solver: LstsqL2) -> Self {
        self.decoders = Decoders::Solve(solver);
        self
    }

    /// Uses the given decoders instead of solving.
    pub fn given_decoders(mut self, decoders: Vec<f64>) -> Self {
        self.decoders = Decoders::Given(decoders);
        self
    }
}

/// A connection as stored in the network.
#[derive(Debug, Clone)]
pub struct Connection {
    /// Source.
    pub pre: Obj,
    /// Target.
    pub post: Obj,
    /// Parameters.
    pub spec: ConnectionSpec,
}

/// What a probe records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeTarget {
    /// An ensemble's decoded value (identity decoders, LstsqL2 default).
    Decoded(EnsembleId),
    /// An ensemble's neuron outputs (spikes as 1/dt, or rates).
    Neurons(EnsembleId),
    /// A node's output.
    Node(NodeId),
    /// What a connection delivers to its target (after its synapse).
    Connection(ConnectionId),
}

/// A probe: a target and an optional filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// What to record.
    pub target: ProbeTarget,
    /// Filter applied to the recording.
    pub synapse: Option<Lowpass>,
}

/// A network description.
#[derive(Debug, Clone, Default)]
pub struct Network {
    /// Seed from which ensemble seeds are derived.
    pub seed: u64,
    pub(crate) nodes: Vec<NodeKind>,
    pub(crate) ensembles: Vec<EnsembleSpec>,
    pub(crate) connections: Vec<Connection>,
    pub(crate) probes: Vec<Probe>,
}

impl Network {
    /// An empty network with a seed.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            ..Self::default()
        }
    }

    /// Adds a node.
    pub fn node(&mut self, kind: NodeKind) -> NodeId {
        self.nodes.push(kind);
        NodeId(self.nodes.len() - 1)
    }

    /// Adds an ensemble after checking its parameters.
    pub fn ensemble(&mut self, spec: EnsembleSpec) -> Result<EnsembleId, SnnError> {
        spec.validate()?;
        self.ensembles.push(spec);
        Ok(EnsembleId(self.ensembles.len() - 1))
    }

    /// The parameters of an ensemble.
    pub fn ensemble_spec(&self, id: EnsembleId) -> Result<&EnsembleSpec, SnnError> {
        self.ensembles.get(id.0).ok_or(SnnError::UnknownId {
            kind: "ensemble",
            index: id.0,
        })
    }

    pub(crate) fn size_out(&self, obj: Obj) -> Result<usize, SnnError> {
        match obj {
            Obj::Node(id) => {
                self.nodes
                    .get(id.0)
                    .map(NodeKind::size_out)
                    .ok_or(SnnError::UnknownId {
                        kind: "node",
                        index: id.0,
                    })
            }
            Obj::Ensemble(id) => self.ensemble_spec(id).map(|e| e.dimensions),
        }
    }

    pub(crate) fn size_in(&self, obj: Obj) -> Result<usize, SnnError> {
        match obj {
            Obj::Node(id) => {
                self.nodes
                    .get(id.0)
                    .map(NodeKind::size_in)
                    .ok_or(SnnError::UnknownId {
                        kind: "node",
                        index: id.0,
                    })
            }
            Obj::Ensemble(id) => self.ensemble_spec(id).map(|e| e.dimensions),
        }
    }

    /// Connects `pre` to `post`, checking sizes.
    pub fn connect(
        &mut self,
        pre: impl Into<Obj>,
        post: impl Into<Obj>,
        spec: ConnectionSpec,
    ) -> Result<ConnectionId, SnnError> {
        let (pre, post) = (pre.into(), post.into());
        let pre_out = self.size_out(pre)?;
        let post_in = self.size_in(post)?;
        if post_in == 0 {
            return Err(SnnError::DimensionMismatch {
                context: "connection target has no input".into(),
                expected: 1,
                got: 0,
            });
        }
        let fn_out = spec.function.as_ref().map_or(pre_out, |(n, _)| *n);
        let (rows, cols) = match &spec.transform {
            Transform::Identity | Transform::Scalar(_) => (fn_out, fn_out),
            Transform::Matrix { rows, cols, data } => {
                if data.len() != rows * cols {
                    return Err(SnnError::DimensionMismatch {
                        context: "transform entries".into(),
                        expected: rows * cols,
                        got: data.len(),
                    });
                }
                for &v in data {
                    crate::error::finite("transform entry", v)?;
                }
                (*rows, *cols)
            }
        };
        if let Transform::Scalar(s) = spec.transform {
            crate::error::finite("transform scalar", s)?;
        }
        if cols != fn_out {
            return Err(SnnError::DimensionMismatch {
                context: "transform columns vs function output".into(),
                expected: fn_out,
                got: cols,
            });
        }
        if rows != post_in {
            return Err(SnnError::DimensionMismatch {
                context: "transform rows vs target input".into(),
                expected: post_in,
                got: rows,
            });
        }
        if let Some(syn) = &spec.synapse {
            syn.validate()?;
        }
        match (&spec.decoders, pre) {
            (Decoders::Solve(s), _) => s.validate()?,
            (Decoders::Given(d), Obj::Ensemble(e)) => {
                let n = self.ensembles[e.0].n_neurons;
                if d.len() != n * fn_out {
                    return Err(SnnError::DimensionMismatch {
                        context: "given decoders".into(),
                        expected: n * fn_out,
                        got: d.len(),
                    });
                }
            }
            (Decoders::Given(_), Obj::Node(_)) => {
                return Err(SnnError::DimensionMismatch {
                    context: "decoders given for a connection from a node".into(),
                    expected: 0,
                    got: 1,
                });
            }
        }
        self.connections.push(Connection { pre, post, spec });
        Ok(ConnectionId(self.connections.len() - 1))
    }

    /// Adds a probe.
    pub fn probe(
        &mut self,
        target: ProbeTarget,
        synapse: Option<Lowpass>,
    ) -> Result<ProbeId, SnnError> {
        let ok = match target {
            ProbeTarget::Decoded(e) | ProbeTarget::Neurons(e) => e.0 < self.ensembles.len(),
            ProbeTarget::Node(n) => n.0 < self.nodes.len(),
            ProbeTarget::Connection(c) => c.0 < self.connections.len(),
        };
        if !ok {
            return Err(SnnError::UnknownId {
                kind: "probe target",
                index: 0,
            });
        }
        if let Some(s) = &synapse {
            s.validate()?;
        }
        self.probes.push(Probe { target, synapse });
        Ok(ProbeId(self.probes.len() - 1))
    }

    /// Number of neurons in all ensembles.
    pub fn n_neurons(&self) -> usize {
        self.ensembles.iter().map(|e| e.n_neurons).sum()
    }
}
