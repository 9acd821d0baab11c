//! Python bindings of the hexapod workspace, built by maturin into the
//! private module `pyhexapod._pyhexapod` behind the `pyhexapod` package.
//!
//! This is the only crate that knows pyo3. It converts types (numpy arrays
//! in and out for bulk data) and errors (all mapped in `errors.rs`), and releases the GIL
//! for long runs; every algorithm lives in the crates it binds.

mod arrays;
mod engine;
mod errors;
mod escape;
mod gait;
mod geometry;
mod maze;
mod nengo;
mod sim;
mod vec_walker;

use pyo3::prelude::*;

/// The native module; the Python package re-exports it.
#[pymodule]
fn _pyhexapod(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add("LEG_NAMES", gait::LEG_NAMES.to_vec())?;
    m.add_class::<gait::PyGait>()?;
    m.add_class::<gait::PyCoordinator>()?;
    m.add_class::<geometry::PyLegGeometry>()?;
    m.add_class::<geometry::PyRobotGeometry>()?;
    m.add_class::<engine::PyGaitEngine>()?;
    m.add_function(wrap_pyfunction!(gait::table2, m)?)?;
    m.add_function(wrap_pyfunction!(gait::table2_row_order, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::stability_margin_m, m)?)?;
    m.add_class::<maze::PyMaze>()?;
    m.add_class::<maze::PyRoute>()?;
    m.add_class::<maze::PyTraining>()?;
    m.add_function(wrap_pyfunction!(maze::train, m)?)?;
    m.add_class::<escape::PyEscapeNetwork>()?;
    m.add_function(wrap_pyfunction!(escape::stimulus_angle_deg, m)?)?;
    m.add_function(wrap_pyfunction!(escape::heading_after_turn_rad, m)?)?;
    m.add_function(wrap_pyfunction!(escape::wrap_deg, m)?)?;
    m.add_function(wrap_pyfunction!(escape::benchmark_strikes, m)?)?;
    m.add_function(wrap_pyfunction!(escape::run_kinematic_escape, m)?)?;
    m.add_class::<nengo::PyNengoProgram>()?;
    m.add_class::<sim::PyWalker>()?;
    m.add_class::<vec_walker::PyVecWalker>()?;
    m.add("OBS_LEN", sim_rapier::observation::OBS_LEN)?;
    Ok(())
}
