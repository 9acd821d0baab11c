//! sim-rapier: the hexapod in physics under closed-loop gait control, MCAP logs
//! (the vector of simulations stepped in parallel is in `vec_walker.rs`).

use std::path::PathBuf;

use experiments::{FollowerConfig, MazeWorld, run_escape_experiment, run_maze_experiment};
use gait_core::BodyCommand;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList, PyListMethods};
use sim_rapier::observation::{OBS_LEN, observation};
use sim_rapier::{JointMapping, McapLog, RobotDescription, Walker, WalkerConfig, WallBox};

use crate::arrays::{self, F64Arg, flat3, out, out_f32};
use crate::errors::{self, detached};
use crate::gait::{PyGait, gait_mode, state_number};

/// Everything needed to rebuild a walker from scratch (reset).
#[derive(Clone)]
pub(crate) struct Recipe {
    desc: RobotDescription,
    config: WalkerConfig,
}

impl Recipe {
    pub(crate) fn build(&self) -> Result<Walker, sim_rapier::SimError> {
        Walker::new(self.desc.clone(), self.config)
    }
}

/// The configuration presets a walker starts from, by name (Walker's and VecWalker's `preset`).
pub(crate) const PRESETS: &str = "accurate, balanced, fast";

/// The walker configuration of a preset: "accurate" ([`WalkerConfig::default`]: dt 1/240 s,
/// 2 solver iterations, control every 2 steps, 120 Hz), "balanced"
/// ([`WalkerConfig::balanced`]: dt 1/60 s in 2 iterations, control every step, 60 Hz) or
/// "fast" ([`WalkerConfig::fast`]: dt 1/60 s, 1 iteration with 8 velocity passes, control
/// every step, 60 Hz).
pub(crate) fn preset_config(name: &str) -> PyResult<WalkerConfig> {
    match name {
        "accurate" => Ok(WalkerConfig::default()),
        "balanced" => Ok(WalkerConfig::balanced()),
        "fast" => Ok(WalkerConfig::fast()),
        _ => Err(errors::SimError::new_err(format!(
            "unknown preset {name:?} ({PRESETS})"
        ))),
    }
}

/// The timing options of a walker that override its preset's (None keeps the preset's).
#[derive(Clone, Copy)]
pub(crate) struct Timing {
    pub dt_s: Option<f64>,
    pub physics_steps_per_control: Option<i64>,
    pub solver_iterations: Option<i64>,
}

/// The recipe of a walker from the Python-side options (shared by Walker and VecWalker).
pub(crate) fn recipe(
    gait: Option<&Bound<'_, PyAny>>,
    urdf: Option<&str>,
    urdf_path: Option<PathBuf>,
    preset: &str,
    timing: Timing,
    contact_feedback: bool,
    engine: Option<&Bound<'_, PyDict>>,
) -> PyResult<Recipe> {
    let mut config = preset_config(preset)?;
    let desc = match (urdf, urdf_path) {
        (Some(_), Some(_)) => {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "give urdf (text) or urdf_path, not both",
            ));
        }
        (Some(text), None) => RobotDescription::from_urdf_str(text, JointMapping::default()),
        (None, Some(p)) => RobotDescription::from_urdf_file(&p, JointMapping::default()),
        (None, None) => RobotDescription::hexapod(),
    }
    .map_err(errors::urdf)?;
    // A given dt_s or solver_iterations retimes the preset as the walk example does: the
    // same effective servo damping at every substep (the other keeps the preset's value).
    let dt_s = timing
        .dt_s
        .map(|dt| arrays::finite("dt_s", dt).map(|v| v as f32))
        .transpose()?;
    let solver_iterations = timing
        .solver_iterations
        .map(|n| arrays::count("solver_iterations", n, 0))
        .transpose()?;
    config.sim = config
        .sim
        .retimed(dt_s, solver_iterations)
        .map_err(errors::sim)?;
    if let Some(n) = timing.physics_steps_per_control {
        config.physics_steps_per_control = arrays::count("physics_steps_per_control", n, 0)?;
    }
    config.contact_feedback = contact_feedback;
    if let Some(g) = gait {
        config.engine.mode = gait_mode(g)?;
    }
    if let Some(e) = engine {
        crate::engine::apply_engine_options(&mut config.engine, e)?;
    }
    Ok(Recipe { desc, config })
}

fn command(a: &F64Arg<'_>) -> PyResult<BodyCommand> {
    crate::engine::command(a, "command")
}

/// Converts JSON (from a serde-serialisable summary) into Python objects.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        V::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The hexapod in rapier3d physics, walking under gait-core with contact feedback.
#[pyclass(name = "Walker", module = "pyhexapod._pyhexapod")]
pub struct PyWalker {
    inner: Walker,
    recipe: Recipe,
}

#[pymethods]
impl PyWalker {
    /// Loads the robot (the project's URDF, or `urdf` text, or `urdf_path`) standing on flat ground.
    /// gait: a Gait, a name, or "speed". preset: "accurate" (dt 1/240 s, 2 solver iterations,
    /// control every 2 physics steps: 120 Hz), "fast" (dt 1/60 s, 1 iteration with 8 velocity
    /// passes, control every step: 60 Hz, the throughput preset) or "balanced" (the fast
    /// preset in 2 iterations: every gait's duty factor within 0.05 of nominal). A given dt_s or
    /// solver_iterations retimes the preset with the servo damping compensated for the substep
    /// dt_s / solver_iterations (SimConfig::with_dt); physics_steps_per_control replaces the
    /// preset's; None keeps the preset's value. engine: walk parameters by name, as
    /// GaitEngine's (e.g. {"lift_height_m": 0.03, "stand_height_m": 0.08}); out-of-range
    /// values raise GaitError naming the parameter (KinematicsError when a foot cannot reach).
    #[new]
    #[pyo3(signature = (gait = None, *, urdf = None, urdf_path = None, preset = "accurate",
        dt_s = None, physics_steps_per_control = None, solver_iterations = None,
        contact_feedback = true, engine = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        gait: Option<&Bound<'_, PyAny>>,
        urdf: Option<&str>,
        urdf_path: Option<PathBuf>,
        preset: &str,
        dt_s: Option<f64>,
        physics_steps_per_control: Option<i64>,
        solver_iterations: Option<i64>,
        contact_feedback: bool,
        engine: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let timing = Timing {
            dt_s,
            physics_steps_per_control,
            solver_iterations,
        };
        let recipe = recipe(
            gait,
            urdf,
            urdf_path,
            preset,
            timing,
            contact_feedback,
            engine,
        )?;
        let inner = detached(py, || recipe.build().map_err(errors::sim))?;
        Ok(Self { inner, recipe })
    }
    /// Rebuilds the simulation in its initial standing state (walls and logs are dropped;
    /// also after a divergence or `close`, which stop the walker).
    fn reset(&mut self, py: Python<'_>) -> PyResult<()> {
        let r = &self.recipe;
        self.inner = detached(py, || r.build().map_err(errors::sim))?;
        Ok(())
    }
    /// One control tick with command (vx m/s, vy m/s, yaw rate rad/s) in the body frame.
    /// After a divergence (or leaving the ground, or `close`) every tick raises SimError.
    fn tick(&mut self, command: F64Arg<'_>) -> PyResult<()> {
        let c = self::command(&command)?;
        self.inner.tick(c).map_err(errors::sim)?;
        Ok(())
    }
    /// Ticks with commands (N, 3), GIL released; returns a dict of arrays: time_s (N,),
    /// position_m (N, 3), roll_pitch_yaw_rad (N, 3), joint_angles_rad (N, 6, 3),
    /// contacts (N, 6), phase (N, 6), stance (N, 6), limb_state (N, 6). With `record=False`
    /// only the ticks run and the dict is empty.
    #[pyo3(signature = (commands, *, record = true))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        commands: F64Arg<'py>,
        record: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (c, shape) = arrays::floats(&commands, "commands", &[None, Some(3)])?;
        let n = shape[0];
        let w = &mut self.inner;
        let rec = detached(py, move || {
            let mut t = Vec::with_capacity(n);
            let mut pos = Vec::with_capacity(3 * n);
            let mut rpy = Vec::with_capacity(3 * n);
            let mut q = Vec::with_capacity(18 * n);
            let mut contacts = Vec::with_capacity(6 * n);
            let mut phase = Vec::with_capacity(6 * n);
            let mut stance = Vec::with_capacity(6 * n);
            let mut limb = Vec::with_capacity(6 * n);
            for r in c.chunks_exact(3) {
                let cmd = BodyCommand {
                    vx_m_s: r[0] as f32,
                    vy_m_s: r[1] as f32,
                    yaw_rate_rad_s: r[2] as f32,
                };
                let info = *w.tick(cmd).map_err(errors::sim)?;
                if !record {
                    continue;
                }
                let b = w.sim().body_state();
                t.push(w.sim().time_s());
                pos.extend(b.position_world_m);
                rpy.extend(b.roll_pitch_yaw_rad);
                q.extend(flat3(&w.sim().joint_angles_rad()));
                contacts.extend(w.sim().foot_contacts().map(|c| c.in_contact));
                phase.extend(info.phase);
                stance.extend(info.stance);
                limb.extend(info.limb_state.map(state_number));
            }
            Ok((t, pos, rpy, q, contacts, phase, stance, limb))
        })?;
        let (t, pos, rpy, q, contacts, phase, stance, limb) = rec;
        let d = PyDict::new(py);
        if !record {
            return Ok(d);
        }
        d.set_item("time_s", out(py, &[n], t))?;
        d.set_item("position_m", out_f32(py, &[n, 3], pos))?;
        d.set_item("roll_pitch_yaw_rad", out_f32(py, &[n, 3], rpy))?;
        d.set_item("joint_angles_rad", out_f32(py, &[n, 6, 3], q))?;
        d.set_item("contacts", out(py, &[n, 6], contacts))?;
        d.set_item("phase", out_f32(py, &[n, 6], phase))?;
        d.set_item("stance", out(py, &[n, 6], stance))?;
        d.set_item("limb_state", out(py, &[n, 6], limb))?;
        Ok(d)
    }
    /// Switches gait while walking (a Gait or a name).
    fn set_gait(&mut self, gait: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = match gait.extract::<PyGait>() {
            Ok(g) => g.inner,
            Err(_) => PyGait::from_name_str(&gait.extract::<String>()?)?.inner,
        };
        self.inner.set_gait(g);
        Ok(())
    }
    /// Disables a leg (an index 0..5 or a name such as "RM") while walking: it is held up
    /// and the other five walk the five-leg gait. `reset` stands on six legs again.
    fn disable_leg(&mut self, leg: &Bound<'_, PyAny>) -> PyResult<()> {
        let leg = crate::gait::leg_arg(leg)?;
        self.inner.disable_leg(leg).map_err(errors::sim)
    }
    /// Enables a disabled leg again.
    fn enable_leg(&mut self, leg: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.enable_leg(crate::gait::leg_arg(leg)?);
        Ok(())
    }
    /// The disabled leg's name, or None.
    #[getter]
    fn disabled_leg(&self) -> Option<&'static str> {
        self.inner.engine().disabled_leg().map(|l| l.name())
    }
    /// Adds a fixed box: centre (3,) and half extents (3,) in the world frame, metres.
    fn add_wall(&mut self, center_m: F64Arg<'_>, half_extents_m: F64Arg<'_>) -> PyResult<()> {
        let c = arrays::fixed::<3>(&center_m, "center_m")?;
        let h = arrays::fixed::<3>(&half_extents_m, "half_extents_m")?;
        self.inner
            .sim_mut()
            .add_wall(WallBox {
                center_m: c.map(|x| x as f32),
                half_extents_m: h.map(|x| x as f32),
            })
            .map_err(errors::sim)
    }
    /// Logs the run to an MCAP file (Foxglove-readable) at `rate_hz` of simulated time from now on.
    #[pyo3(signature = (path, rate_hz = 30.0))]
    fn log_mcap(&mut self, path: PathBuf, rate_hz: f64) -> PyResult<()> {
        let log = McapLog::create(&path, rate_hz).map_err(errors::sim)?;
        self.inner.attach_log(log);
        Ok(())
    }
    /// Finishes the MCAP log so the file is complete (also called by `close`).
    fn finish_log(&mut self) -> PyResult<()> {
        self.inner.finish_log().map_err(errors::sim)
    }
    /// Finishes any log and stops the walker: later ticks raise SimError (until `reset`).
    fn close(&mut self) -> PyResult<()> {
        self.inner.close().map_err(errors::sim)
    }
    /// The paper's experiment 1 in physics: from a stationary toad, `iterations` times compute the
    /// strike angle, get the turn from `policy` (an EscapeNetwork, or "away" / "gain" / "domenici"),
    /// turn on the spot and walk for `step_s` (GIL released). Returns the same dict as
    /// `run_kinematic_escape` (path_m, stimulus_deg, turn_deg, heading_rad, distance_m, toad_xy_m).
    #[pyo3(signature = (toad_xy_m, policy = None, *, iterations = 5, step_s = 0.5, gain = 1.0, seed = 0))]
    #[allow(clippy::too_many_arguments)]
    fn run_escape_experiment<'py>(
        &mut self,
        py: Python<'py>,
        toad_xy_m: F64Arg<'py>,
        policy: Option<&Bound<'py, PyAny>>,
        iterations: i64,
        step_s: f64,
        gain: f64,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let iterations = arrays::count("iterations", iterations, 0)?;
        let toad = arrays::fixed::<2>(&toad_xy_m, "toad_xy_m")?;
        let config = snn::escape::EscapeLoopConfig { iterations, step_s };
        let follower = FollowerConfig::default();
        let w = &mut self.inner;
        let trace = match policy {
            Some(p) if p.cast::<crate::escape::PyEscapeNetwork>().is_ok() => {
                let mut net = p
                    .cast::<crate::escape::PyEscapeNetwork>()?
                    .try_borrow_mut()?;
                let inner = net.network_mut();
                detached(py, move || {
                    run_escape_experiment(w, inner, toad, &config, follower)
                        .map_err(errors::experiment)
                })?
            }
            other => {
                let name = match other {
                    Some(p) => p.extract::<String>()?,
                    None => "away".to_owned(),
                };
                let mut policy = crate::escape::mapping_policy(&name, gain, seed)?;
                detached(py, move || {
                    run_escape_experiment(w, &mut policy, toad, &config, follower)
                        .map_err(errors::experiment)
                })?
            }
        };
        crate::escape::trace_dict(py, &trace)
    }
    /// The paper's experiment 2 in physics: the maze's walls as colliders (cells of `cell_m`),
    /// the route's cells as waypoints, walked from start to goal (GIL released). Returns a dict
    /// (waypoints_m, corners_m, moves, reached_goal, time_to_goal_s, wall_contact_ticks, path_m);
    /// SimError if a waypoint is unreachable.
    #[pyo3(signature = (maze, route, cell_m = 0.8))]
    fn run_maze_experiment<'py>(
        &mut self,
        py: Python<'py>,
        maze: &crate::maze::PyMaze,
        route: &crate::maze::PyRoute,
        cell_m: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let world = MazeWorld {
            cell_m: arrays::finite("cell_m", cell_m)?,
            ..MazeWorld::default()
        };
        let (m, r) = (&maze.inner, &route.inner);
        let w = &mut self.inner;
        let outcome = detached(py, move || {
            run_maze_experiment(w, m, r, &world, &FollowerConfig::default())
                .map_err(errors::experiment)
        })?;
        let v =
            serde_json::to_value(outcome).map_err(|e| errors::SimError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }
    /// Simulated time (s).
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.sim().time_s()
    }
    /// Control period (s).
    #[getter]
    fn control_dt_s(&self) -> f64 {
        f64::from(self.inner.control_dt_s())
    }
    /// Total robot mass (kg).
    #[getter]
    fn total_mass_kg(&self) -> f64 {
        f64::from(self.inner.sim().total_mass_kg())
    }
    /// Body position (m) in the world frame, shape (3,).
    #[getter]
    fn position_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[3], self.inner.sim().body_state().position_world_m)
    }
    /// Body orientation quaternion (x, y, z, w), shape (4,).
    #[getter]
    fn orientation_xyzw<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[4], self.inner.sim().body_state().orientation_xyzw)
    }
    /// Roll, pitch, yaw (rad), shape (3,).
    #[getter]
    fn roll_pitch_yaw_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[3], self.inner.sim().body_state().roll_pitch_yaw_rad)
    }
    /// Body linear velocity (m/s) in the world frame, shape (3,).
    #[getter]
    fn linear_velocity_m_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[3], self.inner.sim().body_state().linear_velocity_m_s)
    }
    /// Body angular velocity (rad/s) in the world frame, shape (3,).
    #[getter]
    fn angular_velocity_rad_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(
            py,
            &[3],
            self.inner.sim().body_state().angular_velocity_rad_s,
        )
    }
    /// Measured joint angles (rad), shape (6, 3).
    #[getter]
    fn joint_angles_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6, 3], flat3(&self.inner.sim().joint_angles_rad()))
    }
    /// Servo setpoints (rad), shape (6, 3).
    #[getter]
    fn joint_targets_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6, 3], flat3(&self.inner.sim().setpoints_rad()))
    }
    /// Foot positions (m) in the world frame, shape (6, 3).
    #[getter]
    fn foot_positions_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(
            py,
            &[6, 3],
            flat3(&self.inner.sim().foot_positions_world_m()),
        )
    }
    /// Feet sensed down over the last control period, shape (6,): the mean normal force
    /// above a tenth of the foot's share of the body weight, what gait-core is fed back
    /// and what the measured duty factors count.
    #[getter]
    fn sensed_contacts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        out(py, &[6], self.inner.sensed_contacts().to_vec())
    }
    /// Each foot's normal force averaged over the last control period (N), shape (6,):
    /// the load cells' reading that `sensed_contacts` thresholds.
    #[getter]
    fn foot_loads_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6], self.inner.foot_loads_n().to_vec())
    }
    /// Physical foot contacts in the last physics step (normal force over 1 N), shape (6,).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        out(
            py,
            &[6],
            self.inner
                .sim()
                .foot_contacts()
                .map(|c| c.in_contact)
                .to_vec(),
        )
    }
    /// Foot normal forces (N), shape (6,).
    #[getter]
    fn contact_forces_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(
            py,
            &[6],
            self.inner.sim().foot_contacts().map(|c| c.normal_force_n),
        )
    }
    /// Gait phase per leg (cycles, 0 = lift-off), shape (6,).
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6], self.inner.last_tick().phase)
    }
    /// Commanded stance per leg, shape (6,).
    #[getter]
    fn stance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        out(py, &[6], self.inner.last_tick().stance.to_vec())
    }
    /// gait-core's stepping frequency at the last tick (Hz).
    #[getter]
    fn frequency_hz(&self) -> f64 {
        self.inner.last_tick().frequency_hz as f64
    }
    /// True when the body is fallen (low, or rolled / pitched beyond 0.7 rad).
    #[getter]
    fn fallen(&self) -> bool {
        let r = self.inner.recorder();
        r.is_fallen(&self.inner.sim().body_state())
    }
    /// The observation vector (float64, length 48): position (3), roll/pitch/yaw (3),
    /// linear velocity (3), angular velocity (3), joint angles (18), contacts (6), phase cos/sin (12).
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out(py, &[OBS_LEN], observation(&self.inner).to_vec())
    }
    /// Metrics of the run so far (distance, speeds, heights, falls, duty factors...), as a dict.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.inner.summary())
            .map_err(|e| errors::SimError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }
}
