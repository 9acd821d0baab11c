//! `snn::program` for `pyhexapod.nengo`: the operator program as tuples in,
//! numpy arrays in and out, host ops as calls of a Python hook.
//!
//! Views are `(base, offset, shape, strides)` in elements. Ops are tuples
//! whose first item names the kind (see `op_spec`). A run without host ops
//! releases the GIL; a run with host ops holds it and calls
//! `hook(id, inputs)` for each, which returns the op's outputs (a sequence
//! of float64 arrays). An exception raised by the hook stops the run and is
//! re-raised as it is.

use numpy::ndarray::Array1;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use pyo3::{PyTraverseError, PyVisit};
use snn::program::{
    BaseSpec, FilterKind, HostIo, NeuronKind, OpSpec, ProbeSpec, Program, ProgramSpec, ViewSpec,
    WriteMode,
};
use std::sync::{Arc, Mutex, Weak};

use crate::errors::{self, detached, guarded};

type ViewTuple = (usize, usize, Vec<usize>, Vec<isize>);

fn view(t: ViewTuple) -> ViewSpec {
    ViewSpec {
        base: t.0,
        offset: t.1,
        shape: t.2,
        strides: t.3,
    }
}

fn item<'py, T: FromPyObjectOwned<'py>>(
    t: &Bound<'py, PyTuple>,
    i: usize,
    kind: &str,
) -> PyResult<T> {
    let obj = t
        .get_item(i)
        .map_err(|_| PyValueError::new_err(format!("op {kind}: missing item {i}")))?;
    obj.extract::<T>().map_err(Into::into)
}

fn v(t: &Bound<'_, PyTuple>, i: usize, kind: &str) -> PyResult<ViewSpec> {
    Ok(view(item::<ViewTuple>(t, i, kind)?))
}

fn op_spec(t: &Bound<'_, PyTuple>) -> PyResult<OpSpec> {
    let kind: String = item(t, 0, "?")?;
    let k = kind.as_str();
    Ok(match k {
        "time" => OpSpec::TimeUpdate {
            step: v(t, 1, k)?,
            time: v(t, 2, k)?,
        },
        "reset" => OpSpec::Reset {
            dst: v(t, 1, k)?,
            value: item(t, 2, k)?,
        },
        "copy" => OpSpec::Copy {
            src: v(t, 1, k)?,
            dst: v(t, 2, k)?,
            src_index: item(t, 3, k)?,
            dst_index: item(t, 4, k)?,
            inc: item(t, 5, k)?,
        },
        "elementwise" => OpSpec::ElementwiseInc {
            a: v(t, 1, k)?,
            x: v(t, 2, k)?,
            y: v(t, 3, k)?,
        },
        "dot" => OpSpec::DotInc {
            a: v(t, 1, k)?,
            x: v(t, 2, k)?,
            y: v(t, 3, k)?,
        },
        "bsrdot" => OpSpec::BsrDotInc {
            a: v(t, 1, k)?,
            x: v(t, 2, k)?,
            y: v(t, 3, k)?,
            indices: item(t, 4, k)?,
            indptr: item(t, 5, k)?,
        },
        "lif" => OpSpec::Neurons {
            kind: NeuronKind::Lif {
                tau_rc: item(t, 5, k)?,
                tau_ref: item(t, 6, k)?,
                min_voltage: item(t, 7, k)?,
                amplitude: item(t, 8, k)?,
            },
            j: v(t, 1, k)?,
            output: v(t, 2, k)?,
            voltage: Some(v(t, 3, k)?),
            refractory: Some(v(t, 4, k)?),
        },
        "lifrate" => OpSpec::Neurons {
            kind: NeuronKind::LifRate {
                tau_rc: item(t, 3, k)?,
                tau_ref: item(t, 4, k)?,
                amplitude: item(t, 5, k)?,
            },
            j: v(t, 1, k)?,
            output: v(t, 2, k)?,
            voltage: None,
            refractory: None,
        },
        "relu" => OpSpec::Neurons {
            kind: NeuronKind::RectifiedLinear {
                amplitude: item(t, 3, k)?,
            },
            j: v(t, 1, k)?,
            output: v(t, 2, k)?,
            voltage: None,
            refractory: None,
        },
        "spiking_relu" => OpSpec::Neurons {
            kind: NeuronKind::SpikingRectifiedLinear {
                amplitude: item(t, 4, k)?,
            },
            j: v(t, 1, k)?,
            output: v(t, 2, k)?,
            voltage: Some(v(t, 3, k)?),
            refractory: None,
        },
        "filter" => {
            let mode: String = item(t, 4, k)?;
            let mode = match mode.as_str() {
                "set" => WriteMode::Set,
                "inc" => WriteMode::Inc,
                "update" => WriteMode::Update,
                m => return Err(PyValueError::new_err(format!("unknown filter mode {m:?}"))),
            };
            let fk: String = item(t, 5, k)?;
            let a: Vec<f64> = item(t, 6, k)?;
            let b: Vec<f64> = item(t, 7, k)?;
            let c: Vec<f64> = item(t, 8, k)?;
            let d: f64 = item(t, 9, k)?;
            let one = |m: &[f64], name: &str| {
                m.first().copied().ok_or_else(|| {
                    PyValueError::new_err(format!("filter {fk}: matrix {name} is empty"))
                })
            };
            let filter = match fk.as_str() {
                "nox" => FilterKind::NoX { d },
                "onex" => FilterKind::OneX {
                    a: one(&a, "A")?,
                    b: one(&b, "B")? * one(&c, "C")?,
                },
                "nod" => FilterKind::NoD { a, b, c },
                "general" => FilterKind::General { a, b, c, d },
                f => return Err(PyValueError::new_err(format!("unknown filter kind {f:?}"))),
            };
            OpSpec::LinearFilter {
                input: v(t, 1, k)?,
                output: v(t, 2, k)?,
                state: v(t, 3, k)?,
                filter,
                mode,
            }
        }
        "host" => {
            let inputs: Vec<ViewTuple> = item(t, 2, k)?;
            let outputs: Vec<ViewTuple> = item(t, 3, k)?;
            OpSpec::Host {
                id: item(t, 1, k)?,
                inputs: inputs.into_iter().map(view).collect(),
                outputs: outputs.into_iter().map(view).collect(),
            }
        }
        other => return Err(PyValueError::new_err(format!("unknown op kind {other:?}"))),
    })
}

/// A host op that is a plain Python function call (Nengo's `SimPyFunc`):
/// `f(t, x)` called from Rust, the result converted here when it is a float
/// or a flat sequence of finite floats of the output's size; anything else
/// goes to `finish(id, y)` in Python (Nengo's own checks and assignment).
struct PyFunc {
    f: Py<PyAny>,
    t: bool,
    x: bool,
    out: bool,
}

/// Probe buffers numpy is done with, by probe, for the program's next run.
type Buffers = Mutex<Vec<(usize, Vec<f64>)>>;
type Returned = Arc<Buffers>;

/// The owner of the memory of a numpy array of probe samples
/// ([`PyNengoProgram::take_probe`]): when numpy drops the last array that
/// views it, the buffer goes back to its program, whose next run writes its
/// samples there (the pages stay mapped: a large probe's fresh pages cost
/// a large part of a step to map, more on a VM whose host reclaims freed
/// memory).
#[pyclass(name = "ProbeSamples", module = "pyhexapod._pyhexapod", frozen)]
struct ProbeSamples {
    samples: Array1<f64>,
    probe: usize,
    back: Weak<Buffers>,
}

impl Drop for ProbeSamples {
    fn drop(&mut self) {
        if let Some(back) = self.back.upgrade()
            && let Ok(mut back) = back.lock()
        {
            let buf = std::mem::take(&mut self.samples)
                .into_raw_vec_and_offset()
                .0;
            back.push((self.probe, buf));
        }
    }
}

/// A compiled Nengo operator program (used by `pyhexapod.nengo.Simulator`).
#[pyclass(name = "NengoProgram", module = "pyhexapod._pyhexapod", unsendable)]
pub struct PyNengoProgram {
    inner: Program,
    pyfuncs: std::collections::HashMap<usize, PyFunc>,
    finish: Option<Py<PyAny>>,
    returned: Returned,
}

#[pymethods]
impl PyNengoProgram {
    /// `bases`: (initial value as 1-D float64 array, readonly); `ops`: op
    /// tuples in step order; `probes`: (view, period in steps); `step`: the
    /// step counter's view.
    #[new]
    fn new(
        dt: f64,
        bases: Vec<(PyReadonlyArray1<'_, f64>, bool)>,
        ops: Vec<Bound<'_, PyTuple>>,
        probes: Vec<(ViewTuple, f64)>,
        step: ViewTuple,
    ) -> PyResult<Self> {
        let bases = bases
            .into_iter()
            .map(|(a, readonly)| {
                Ok(BaseSpec {
                    init: a.as_array().iter().copied().collect(),
                    readonly,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let ops = ops.iter().map(op_spec).collect::<PyResult<Vec<_>>>()?;
        let probes = probes
            .into_iter()
            .map(|(v, period)| ProbeSpec {
                view: view(v),
                period,
            })
            .collect();
        let spec = ProgramSpec {
            dt,
            bases,
            ops,
            probes,
            step: view(step),
        };
        let inner = guarded(|| Program::new(spec).map_err(errors::snn))?;
        Ok(Self {
            inner,
            pyfuncs: Default::default(),
            finish: None,
            returned: Default::default(),
        })
    }

    /// Runs host op `id` as the call `f(t, x)` (each argument only if
    /// passed: `t` is the op's first input, `x` the next); its result is
    /// written to the op's one output (if `out`), through `finish(id, y)`
    /// when it is not a float or a flat sequence of finite floats.
    fn set_pyfunc(
        &mut self,
        id: usize,
        f: Py<PyAny>,
        t: bool,
        x: bool,
        out: bool,
        finish: Py<PyAny>,
    ) {
        self.pyfuncs.insert(id, PyFunc { f, t, x, out });
        self.finish = Some(finish);
    }

    /// Number of host ops.
    #[getter]
    fn host_ops(&self) -> usize {
        self.inner.host_ops()
    }

    /// The step counter.
    #[getter]
    fn n_steps(&self) -> f64 {
        self.inner.n_steps()
    }

    /// Runs `steps` steps; `hook(id, inputs) -> outputs` runs the host ops.
    #[pyo3(signature = (steps, hook=None))]
    fn run_steps(&mut self, py: Python<'_>, steps: u64, hook: Option<Py<PyAny>>) -> PyResult<()> {
        let prog = &mut self.inner;
        let returned =
            std::mem::take(&mut *self.returned.lock().unwrap_or_else(|e| e.into_inner()));
        for (p, buf) in returned {
            prog.give_back_probe_buffer(p, buf).map_err(errors::snn)?;
        }
        if prog.host_ops() == 0 {
            return detached(py, || {
                prog.run_steps(steps, |_, _| unreachable_host())
                    .map_err(errors::snn)
            });
        }
        let hook = hook.ok_or_else(|| {
            PyValueError::new_err("this program has host ops: run_steps needs a hook")
        })?;
        let mut failure: Option<PyErr> = None;
        let (pyfuncs, finish) = (&self.pyfuncs, &self.finish);
        let result = guarded(|| {
            Ok(prog.run_steps(steps, |id, io| {
                let r = match (pyfuncs.get(&id), finish) {
                    (Some(pf), Some(fin)) => call_pyfunc(py, pf, fin, id, io),
                    _ => call_hook(py, &hook, id, io),
                };
                r.map_err(|e| {
                    failure = Some(e);
                    snn::SnnError::HostFailed { op: id }
                })
            }))
        })?;
        match (result, failure) {
            (Err(_), Some(e)) => Err(e),
            (Err(e), None) => Err(errors::snn(e)),
            (Ok(()), _) => Ok(()),
        }
    }

    /// A copy of base `i` (C order).
    fn base<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let b = self.inner.base(i).map_err(errors::snn)?;
        Ok(PyArray1::from_slice(py, b))
    }

    /// Overwrites base `i`.
    fn set_base(&mut self, i: usize, value: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let v: Vec<f64> = value.as_array().iter().copied().collect();
        self.inner.set_base(i, &v).map_err(errors::snn)
    }

    /// Takes the samples probe `p` recorded since the last call (flat).
    fn take_probe<'py>(
        &mut self,
        py: Python<'py>,
        p: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self.inner.take_probe_data(p).map_err(errors::snn)?;
        if d.is_empty() {
            return Ok(PyArray1::from_vec(py, d));
        }
        let owner = Bound::new(
            py,
            ProbeSamples {
                samples: Array1::from_vec(d),
                probe: p,
                back: Arc::downgrade(&self.returned),
            },
        )?;
        let samples = &owner.get().samples;
        // SAFETY: `owner` becomes the array's base object, so it outlives
        // the array, and its `samples` are never changed (it is frozen)
        // until it is dropped: the memory stays valid and in place.
        Ok(unsafe { PyArray1::borrow_from_array(samples, owner.clone().into_any()) })
    }

    /// Lets a large population's step run on up to `threads` threads.
    fn set_threads(&mut self, threads: usize) -> PyResult<()> {
        self.inner.set_threads(threads).map_err(errors::snn)
    }

    /// The most threads a step runs on.
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }

    /// The Python objects this program holds, for Python's garbage
    /// collector (the simulator holds the program and the program the
    /// simulator's `finish`: a cycle only the collector can free).
    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        for pf in self.pyfuncs.values() {
            visit.call(&pf.f)?;
        }
        if let Some(f) = &self.finish {
            visit.call(f)?;
        }
        Ok(())
    }

    fn __clear__(&mut self) {
        self.pyfuncs.clear();
        self.finish = None;
    }

    /// Bases back to their initial values, probe data dropped.
    fn reset(&mut self) {
        self.inner.reset();
    }
}

fn unreachable_host() -> Result<(), snn::SnnError> {
    Err(snn::SnnError::BadProgram {
        op: "host".into(),
        problem: "a host op ran in a program counted without host ops".into(),
    })
}

fn call_pyfunc(
    py: Python<'_>,
    pf: &PyFunc,
    finish: &Py<PyAny>,
    id: usize,
    io: &mut HostIo,
) -> PyResult<()> {
    let f = pf.f.bind(py);
    let y = match (pf.t, pf.x) {
        (true, true) => f.call1((io.inputs[0][0], PyArray1::from_slice(py, &io.inputs[1])))?,
        (true, false) => f.call1((io.inputs[0][0],))?,
        (false, true) => f.call1((PyArray1::from_slice(py, &io.inputs[0]),))?,
        (false, false) => f.call0()?,
    };
    if !pf.out {
        return Ok(());
    }
    let n = io.output_sizes[0];
    let slot = &mut io.outputs[0];
    // The common results, converted here: a float (broadcast, as numpy's
    // `output[...] = y`), or a list / 1-D float64 array of the output's
    // size, every value finite.
    if y.is_instance_of::<pyo3::types::PyFloat>() {
        let v: f64 = y.extract()?;
        if v.is_finite() {
            slot.resize(n, v);
            return Ok(());
        }
    } else if let Ok(a) = y.extract::<PyReadonlyArray1<'_, f64>>() {
        let a = a.as_array();
        if a.len() == n && a.iter().all(|v| v.is_finite()) {
            slot.extend(a.iter().copied());
            return Ok(());
        }
    } else if y.is_exact_instance_of::<PyList>()
        && let Ok(v) = y.extract::<Vec<f64>>()
        && v.len() == n
        && v.iter().all(|v| v.is_finite())
    {
        slot.extend(v);
        return Ok(());
    }
    // Anything else: Nengo's checks and assignment, in Python.
    let out = finish.bind(py).call1((id, y))?;
    let a: PyReadonlyArray1<'_, f64> = out.extract()?;
    slot.extend(a.as_array().iter().copied());
    Ok(())
}

fn call_hook(py: Python<'_>, hook: &Py<PyAny>, id: usize, io: &mut HostIo) -> PyResult<()> {
    let inputs = PyList::empty(py);
    for i in &io.inputs {
        inputs.append(PyArray1::from_slice(py, i))?;
    }
    let out = hook.bind(py).call1((id, inputs))?;
    let n = io.outputs.len();
    let got = out.len()?;
    if got != n {
        return Err(PyValueError::new_err(format!(
            "host hook for op {id} returned {got} outputs, expected {n}"
        )));
    }
    for (k, slot) in io.outputs.iter_mut().enumerate() {
        let a: PyReadonlyArray1<'_, f64> = out.get_item(k)?.extract()?;
        slot.extend(a.as_array().iter().copied());
    }
    Ok(())
}
