//! A Nengo-compatible spiking neural engine and the paper's cockroach escape
//! reflex.
//!
//! The engine follows Nengo 4.1's equations: LIF neurons with sub-step spike
//! timing and partial refractory periods, NEF ensembles with Nengo's default
//! distributions, decoders by regularised least squares (`LstsqL2`), and
//! exactly discretised lowpass synapses. Networks are seeded and
//! deterministic; many independent trials run in one batched, parallel pass.
//!
//! [`escape`] builds the paper's pipeline (cerci -> giant interneurons ->
//! abdominal ganglia -> ventral nerve cord -> thoracic ganglia -> pivot), its
//! angle convention, strike -> turn mappings as data, metrics, training, and
//! the iterative escape loop over any [`escape::EscapeBody`].
//!
//! Deliberately absent: anything about gait, physics engines or Python. The
//! crate takes angles and positions in and gives turns and poses out.
//!
//! ```
//! use snn::{ConnectionSpec, EnsembleSpec, Network, NodeKind, ProbeTarget, SimConfig, Simulator, Lowpass};
//! let mut net = Network::new(1);
//! let input = net.node(NodeKind::Constant(vec![0.5]));
//! let ens = net.ensemble(EnsembleSpec::new(50, 1))?;
//! net.connect(input, ens, ConnectionSpec::default())?;
//! let probe = net.probe(ProbeTarget::Decoded(ens), Some(Lowpass::new(0.01)))?;
//! let mut sim = Simulator::new(&net, SimConfig::default())?;
//! sim.run(0.5)?;
//! let last = *sim.data(probe)?.last().unwrap();
//! assert!((last - 0.5).abs() < 0.1);
//! # Ok::<(), snn::SnnError>(())
//! ```

pub mod dists;
pub mod error;
pub mod escape;
pub mod network;
pub mod neurons;
pub mod program;
pub mod simulator;
pub mod solver;
pub mod synapse;
pub mod train;

pub use dists::Dist;
pub use error::{SnnError, SolverFailure, checked_count};
pub use network::{
    ConnectionId, ConnectionSpec, Decoders, EnsembleId, EnsembleSpec, Network, NodeId, NodeKind,
    Obj, ProbeId, ProbeTarget, Transform,
};
pub use neurons::{LifParams, NeuronType};
pub use simulator::{Model, Signal, SimConfig, SimState, Simulator, Trial};
pub use solver::LstsqL2;
pub use synapse::{Hold, Lowpass};
