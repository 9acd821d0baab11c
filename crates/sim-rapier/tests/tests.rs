//! sim-rapier's integration tests, one binary (one link of rapier), a module per area.

mod hostile;
mod mcap;
mod sensors;
mod stand;
mod topology;
mod tree_kernels;
mod walk;
