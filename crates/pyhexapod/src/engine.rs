//! gait-core: the gait engine, its configuration from Python options, and its
//! outputs as arrays.

use gait_core::{BodyCommand, EngineConfig, GaitEngine as Engine, Inputs};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::arrays::{self, BoolArg, F64Arg, flat3, out, out_f32};
use crate::errors::{self, detached};
use crate::gait::{PyGait, gait_mode, state_number};
use crate::geometry::PyRobotGeometry;

/// Body velocity command (vx m/s, vy m/s, yaw rate rad/s) from 3 finite floats.
pub fn command(a: &F64Arg<'_>, what: &str) -> PyResult<BodyCommand> {
    let c = arrays::fixed::<3>(a, what)?;
    BodyCommand::new(c[0] as f32, c[1] as f32, c[2] as f32).map_err(errors::gait)
}

/// The gait engine: command in, phases, feet and 18 joint targets out.
#[pyclass(name = "GaitEngine", module = "pyhexapod._pyhexapod")]
pub struct PyGaitEngine {
    inner: Engine,
}

/// The walk parameters an `engine` dict may set: `EngineConfig` field names, and
/// `max_speed_m_s` for the command limit.
pub(crate) const ENGINE_OPTIONS: [&str; 11] = [
    "stand_height_m",
    "foot_radius_m",
    "lift_height_m",
    "lift_crispness",
    "max_stride_m",
    "min_frequency_hz",
    "swing_duration_s",
    "min_swing_s",
    "load_sharing_m_s_n",
    "load_sharing_max_m",
    "max_speed_m_s",
];

/// Sets the walk parameters of an `engine` dict (keys of [`ENGINE_OPTIONS`], finite float
/// values) on `config`. An unknown key is a GaitError that lists the known ones; the ranges
/// are checked by `EngineConfig::validate` when the engine is built.
pub(crate) fn apply_engine_options(
    config: &mut EngineConfig,
    options: &Bound<'_, PyDict>,
) -> PyResult<()> {
    for (key, value) in options.iter() {
        let key: String = key.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("engine option names must be str")
        })?;
        let v: f64 = value.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "engine option {key:?} must be a float, got {}",
                value
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".to_string(), |n| n.to_string())
            ))
        })?;
        if !v.is_finite() {
            return Err(errors::GaitError::new_err(format!(
                "engine option {key:?} must be finite, got {v}"
            )));
        }
        let v = v as f32;
        let slot = match key.as_str() {
            "stand_height_m" => &mut config.stand_height_m,
            "foot_radius_m" => &mut config.foot_radius_m,
            "lift_height_m" => &mut config.lift_height_m,
            "lift_crispness" => &mut config.lift_crispness,
            "max_stride_m" => &mut config.max_stride_m,
            "min_frequency_hz" => &mut config.min_frequency_hz,
            "swing_duration_s" => &mut config.swing_duration_s,
            "min_swing_s" => &mut config.min_swing_s,
            "load_sharing_m_s_n" => &mut config.load_sharing_m_s_n,
            "load_sharing_max_m" => &mut config.load_sharing_max_m,
            "max_speed_m_s" => &mut config.limits.max_speed_m_s,
            _ => {
                return Err(errors::GaitError::new_err(format!(
                    "unknown engine option {key:?} (known: {})",
                    ENGINE_OPTIONS.join(", ")
                )));
            }
        };
        *slot = v;
    }
    Ok(())
}

/// Builds an engine configuration from the Python-side options.
pub fn engine_config(
    gait: Option<&Bound<'_, PyAny>>,
    geometry: Option<PyRobotGeometry>,
    stand_height_m: Option<f64>,
    max_speed_m_s: Option<f64>,
    engine: Option<&Bound<'_, PyDict>>,
) -> PyResult<EngineConfig> {
    let mut config = EngineConfig::default();
    if let Some(g) = gait {
        config.mode = gait_mode(g)?;
    }
    if let Some(g) = geometry {
        config.geometry = g.inner;
    }
    if let Some(h) = stand_height_m {
        config.stand_height_m = arrays::finite("stand_height_m", h)? as f32;
    }
    if let Some(v) = max_speed_m_s {
        config.limits.max_speed_m_s = arrays::finite("max_speed_m_s", v)? as f32;
    }
    if let Some(e) = engine {
        for (key, given) in [
            ("stand_height_m", stand_height_m),
            ("max_speed_m_s", max_speed_m_s),
        ] {
            if given.is_some() && e.contains(key)? {
                return Err(errors::GaitError::new_err(format!(
                    "{key} given twice: as a keyword and in engine"
                )));
            }
        }
        apply_engine_options(&mut config, e)?;
    }
    config.validate().map_err(errors::gait)?;
    Ok(config)
}

#[pymethods]
impl PyGaitEngine {
    /// gait: a Gait, "tripod" / "tetrapod" / "wave", or "speed" for the speed-driven continuum;
    /// max_speed_m_s: the command limit (gait-core's default is conservative; the simulated
    /// robot's walker uses 0.25); engine: a dict of walk parameters by name (stand_height_m,
    /// foot_radius_m, lift_height_m, lift_crispness, max_stride_m, min_frequency_hz,
    /// swing_duration_s, min_swing_s, load_sharing_m_s_n, load_sharing_max_m, max_speed_m_s); a
    /// name given both ways is a GaitError.
    #[new]
    #[pyo3(signature = (gait = None, *, geometry = None, stand_height_m = None, max_speed_m_s = None,
        engine = None))]
    fn new(
        gait: Option<&Bound<'_, PyAny>>,
        geometry: Option<PyRobotGeometry>,
        stand_height_m: Option<f64>,
        max_speed_m_s: Option<f64>,
        engine: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config = engine_config(gait, geometry, stand_height_m, max_speed_m_s, engine)?;
        Engine::new(config)
            .map(|inner| Self { inner })
            .map_err(errors::gait)
    }
    /// One tick of `dt_s` (0 < dt_s <= 0.05) with command (vx, vy, yaw_rate), optional foot
    /// contacts (6,) and, with them, optional foot loads in newtons (6,; finite, >= 0) for load
    /// sharing (engine option `load_sharing_m_s_n`); loads without contacts are a GaitError.
    #[pyo3(signature = (dt_s, command, contacts = None, loads_n = None))]
    fn tick(
        &mut self,
        dt_s: f64,
        command: F64Arg<'_>,
        contacts: Option<BoolArg<'_>>,
        loads_n: Option<F64Arg<'_>>,
    ) -> PyResult<()> {
        let cmd = self::command(&command, "command")?;
        let inputs = match (contacts, loads_n) {
            (None, None) => Inputs::open_loop(cmd),
            (Some(c), None) => Inputs::with_contacts(cmd, arrays::bools::<6>(&c, "contacts")?),
            (Some(c), Some(f)) => Inputs::with_loads(
                cmd,
                arrays::bools::<6>(&c, "contacts")?,
                arrays::fixed::<6>(&f, "loads_n")?.map(|v| v as f32),
            ),
            (None, Some(_)) => {
                return Err(errors::GaitError::new_err(
                    "loads_n needs contacts: pass the feet sensed down too",
                ));
            }
        };
        arrays::finite("dt_s", dt_s)?;
        self.inner
            .tick(dt_s as f32, &inputs)
            .map_err(errors::gait)?;
        Ok(())
    }
    /// Runs N ticks of `dt_s` with commands (N, 3) without the GIL; returns a dict of arrays
    /// `phase` (N, 6), `stance` (N, 6), `limb_state` (N, 6), `foot_body_m` (N, 6, 3),
    /// `joint_angles_rad` (N, 6, 3), `velocity` (N, 3), `frequency_hz` (N,), `duty_factor` (N,).
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        dt_s: f64,
        commands: F64Arg<'py>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let (c, shape) = arrays::floats(&commands, "commands", &[None, Some(3)])?;
        let n = shape[0];
        arrays::finite("dt_s", dt_s)?;
        let cmds = c
            .chunks_exact(3)
            .map(|r| BodyCommand::new(r[0] as f32, r[1] as f32, r[2] as f32).map_err(errors::gait))
            .collect::<PyResult<Vec<_>>>()?;
        let engine = &mut self.inner;
        let outs = detached(py, move || {
            let mut outs = Vec::with_capacity(n);
            for (k, cmd) in cmds.into_iter().enumerate() {
                let o = engine
                    .tick(dt_s as f32, &Inputs::open_loop(cmd))
                    .map_err(|e| errors::GaitError::new_err(format!("tick {k}: {e}")))?;
                outs.push(*o);
            }
            Ok(outs)
        })?;
        outputs_dict(py, &outs)
    }
    /// Switches gait smoothly while walking (a Gait or a name).
    fn set_gait(&mut self, gait: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = if let Ok(g) = gait.extract::<PyGait>() {
            g.inner
        } else {
            PyGait::from_name_str(&gait.extract::<String>()?)?.inner
        };
        self.inner.set_gait(g);
        Ok(())
    }
    /// Disables a leg (an index 0..5 or a name such as "RM"): it is held up at its stow
    /// point and the other five walk the five-leg gait. One leg at a time.
    fn disable_leg(&mut self, leg: &Bound<'_, PyAny>) -> PyResult<()> {
        let leg = crate::gait::leg_arg(leg)?;
        self.inner.disable_leg(leg).map_err(errors::gait)
    }
    /// Enables a disabled leg again: it swings back down and the six-leg gait returns.
    fn enable_leg(&mut self, leg: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.enable_leg(crate::gait::leg_arg(leg)?);
        Ok(())
    }
    /// The disabled leg's name, or None.
    #[getter]
    fn disabled_leg(&self) -> Option<&'static str> {
        self.inner.disabled_leg().map(|l| l.name())
    }
    /// The gait in effect.
    #[getter]
    fn gait(&self) -> PyGait {
        PyGait {
            inner: *self.inner.gait(),
        }
    }
    /// True while a gait transition is in progress.
    /// The top speed of the gait in effect, m/s: the fastest the ground may move under a
    /// neutral point, a stance stroke of `max_stride_m` at the highest stepping frequency
    /// (swings of `min_swing_s`). A faster command is walked at this speed, in its direction.
    #[getter]
    fn top_speed_m_s(&self) -> f64 {
        self.inner.top_speed_m_s() as f64
    }

    #[getter]
    fn in_transition(&self) -> bool {
        self.inner.in_transition()
    }
    /// Oscillator phase per leg (cycles, 0 = lift-off), shape (6,).
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6], self.inner.output().phase)
    }
    /// Stance flag per leg, shape (6,).
    #[getter]
    fn stance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        out(py, &[6], self.inner.output().stance.to_vec())
    }
    /// The paper's limb state (1..4 = s1 RLE, s2 PLE, s3 PDE, s4 RDF) per leg, shape (6,).
    #[getter]
    fn limb_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<u8>> {
        out(
            py,
            &[6],
            self.inner
                .output()
                .limb_state
                .iter()
                .map(|s| state_number(*s))
                .collect(),
        )
    }
    /// Foot targets in the body frame (m), shape (6, 3).
    #[getter]
    fn foot_body_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6, 3], flat3(&self.inner.output().foot_body_m))
    }
    /// Joint targets (rad), rows legs, columns coxa, femur, tibia: shape (6, 3).
    #[getter]
    fn joint_angles_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        out_f32(py, &[6, 3], flat3(&self.inner.output().joint_angles_rad))
    }
    /// Body velocity after the acceleration limits (vx, vy, yaw rate), shape (3,).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let v = self.inner.output().velocity;
        out_f32(py, &[3], [v.vx_m_s, v.vy_m_s, v.yaw_rate_rad_s])
    }
    /// Stepping frequency (Hz).
    #[getter]
    fn frequency_hz(&self) -> f64 {
        f64::from(self.inner.output().frequency_hz)
    }
    /// Duty factor in effect.
    #[getter]
    fn duty_factor(&self) -> f64 {
        f64::from(self.inner.output().duty_factor)
    }
}

/// Stacks engine outputs into a dict of arrays.
pub fn outputs_dict<'py>(
    py: Python<'py>,
    outs: &[gait_core::Output],
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use pyo3::types::PyDictMethods;
    let n = outs.len();
    let d = pyo3::types::PyDict::new(py);
    d.set_item(
        "phase",
        out_f32(py, &[n, 6], outs.iter().flat_map(|o| o.phase)),
    )?;
    d.set_item(
        "stance",
        out(py, &[n, 6], outs.iter().flat_map(|o| o.stance).collect()),
    )?;
    d.set_item(
        "limb_state",
        out(
            py,
            &[n, 6],
            outs.iter()
                .flat_map(|o| o.limb_state.map(state_number))
                .collect(),
        ),
    )?;
    d.set_item(
        "foot_body_m",
        out_f32(
            py,
            &[n, 6, 3],
            outs.iter()
                .flat_map(|o| flat3(&o.foot_body_m).collect::<Vec<_>>()),
        ),
    )?;
    d.set_item(
        "joint_angles_rad",
        out_f32(
            py,
            &[n, 6, 3],
            outs.iter()
                .flat_map(|o| flat3(&o.joint_angles_rad).collect::<Vec<_>>()),
        ),
    )?;
    d.set_item(
        "velocity",
        out_f32(
            py,
            &[n, 3],
            outs.iter().flat_map(|o| {
                [
                    o.velocity.vx_m_s,
                    o.velocity.vy_m_s,
                    o.velocity.yaw_rate_rad_s,
                ]
            }),
        ),
    )?;
    d.set_item(
        "frequency_hz",
        out_f32(py, &[n], outs.iter().map(|o| o.frequency_hz)),
    )?;
    d.set_item(
        "duty_factor",
        out_f32(py, &[n], outs.iter().map(|o| o.duty_factor)),
    )?;
    Ok(d)
}
