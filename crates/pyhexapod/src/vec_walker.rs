//! sim-rapier: a vector of simulations stepped in parallel, GIL released.
//!
//! The walkers are split into contiguous blocks, one per thread. The calling thread
//! serves the first block itself; every other block lives on a helper thread of its own
//! for the VecWalker's lifetime, so a walker's state stays in one core's cache. A step
//! of the fast preset is about 0.1 ms, too short to wait for sleeping threads to be
//! woken (on the project's 2-core VM, with another job running, a wake-up cost about a
//! step, and rayon, whose idle threads yield their core, stepped 2 walkers on 2 cores
//! no faster than one): after each request or reply a thread spins for up to [`SPIN`]
//! before it sleeps, which covers the gap between two steps of an env loop. The cost:
//! while other jobs keep the cores busy, the spinning competes with them and with the
//! calling thread, and fewer threads (`num_threads`) do better.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, RecvError, Sender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use gait_core::BodyCommand;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sim_rapier::Walker;
use sim_rapier::observation::{OBS_LEN, observation};

use crate::arrays::{self, F64Arg, out};
use crate::errors::{self, detached};
use crate::sim::{Recipe, Timing, recipe};

/// Observations and fall flags of one vector step.
type StepResult<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<bool>>);

/// How long a thread waiting for a request or a reply spins before it sleeps.
const SPIN: Duration = Duration::from_micros(100);

/// One walker's observation and fall flag after a step.
type Row = ([f64; OBS_LEN], bool);

/// What every block is asked to do (the arrays cover all environments).
#[derive(Clone)]
enum Request {
    /// Check each walker's command as `Walker::tick` would, changing nothing.
    Check(Arc<Vec<BodyCommand>>),
    /// One control tick of each walker.
    Step(Arc<Vec<BodyCommand>>),
    /// Rebuild the walkers whose mask entry is true.
    Reset(Arc<Vec<bool>>),
    /// Each walker's observation.
    Observe,
}

/// A block's answer to a [`Request`].
enum Reply {
    Done,
    Rows(Vec<Row>),
}

/// Contiguous environments, served by one thread.
struct Block {
    /// Index of the block's first environment.
    first: usize,
    walkers: Vec<Walker>,
}

impl Block {
    fn build(first: usize, len: usize, recipe: &Recipe) -> PyResult<Self> {
        let walkers = (0..len)
            .map(|_| recipe.build().map_err(errors::sim))
            .collect::<PyResult<_>>()?;
        Ok(Self { first, walkers })
    }

    /// Serves a request. A failing walker's error names its environment; the first one of
    /// the block is returned after every walker of the block was served.
    fn serve(&mut self, recipe: &Recipe, request: &Request) -> PyResult<Reply> {
        let first = self.first;
        let named = |k: usize, e| errors::sim_in(&format!("environment {}: ", first + k), e);
        let mut error = None;
        let mut keep = |r: PyResult<()>| {
            if let Err(e) = r {
                error.get_or_insert(e);
            }
        };
        let reply = match request {
            Request::Check(cmds) => {
                for (k, (w, c)) in self.walkers.iter().zip(&cmds[first..]).enumerate() {
                    keep(w.check_command(c).map_err(|e| named(k, e)));
                }
                Reply::Done
            }
            Request::Step(cmds) => {
                let mut rows = Vec::with_capacity(self.walkers.len());
                for (k, (w, c)) in self.walkers.iter_mut().zip(&cmds[first..]).enumerate() {
                    keep(w.tick(*c).map(|_| ()).map_err(|e| named(k, e)));
                    let fallen = w.recorder().is_fallen(&w.sim().body_state());
                    rows.push((observation(w), fallen));
                }
                Reply::Rows(rows)
            }
            Request::Reset(mask) => {
                for (w, m) in self.walkers.iter_mut().zip(&mask[first..]) {
                    if *m {
                        match recipe.build() {
                            Ok(new) => *w = new,
                            Err(e) => keep(Err(errors::sim(e))),
                        }
                    }
                }
                Reply::Done
            }
            Request::Observe => Reply::Rows(
                self.walkers
                    .iter()
                    .map(|w| (observation(w), false))
                    .collect(),
            ),
        };
        error.map_or(Ok(reply), Err)
    }
}

/// Receives from `rx`, spinning for [`SPIN`] before sleeping.
fn receive<T>(rx: &Receiver<T>) -> Result<T, RecvError> {
    let start = Instant::now();
    loop {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(TryRecvError::Disconnected) => return Err(RecvError),
            Err(TryRecvError::Empty) if start.elapsed() < SPIN => std::hint::spin_loop(),
            Err(TryRecvError::Empty) => return rx.recv(),
        }
    }
}

/// A thread owning one block: it builds it, reports the build as its first reply, then
/// serves requests until its request channel closes.
struct Helper {
    requests: Option<Sender<Request>>,
    replies: Mutex<Receiver<PyResult<Reply>>>,
    thread: Option<JoinHandle<()>>,
}

impl Helper {
    fn spawn(first: usize, len: usize, recipe: Arc<Recipe>) -> PyResult<Self> {
        let (request_tx, request_rx) = mpsc::channel::<Request>();
        let (reply_tx, reply_rx) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name(format!("pyhexapod-vec-{first}"))
            .spawn(move || {
                let mut block = match errors::guarded(|| Block::build(first, len, &recipe)) {
                    Ok(block) => block,
                    Err(e) => {
                        let _ = reply_tx.send(Err(e));
                        return;
                    }
                };
                if reply_tx.send(Ok(Reply::Done)).is_err() {
                    return;
                }
                while let Ok(request) = receive(&request_rx) {
                    let reply = errors::guarded(|| block.serve(&recipe, &request));
                    if reply_tx.send(reply).is_err() {
                        return;
                    }
                }
            })
            .map_err(|e| {
                errors::HexapodError::new_err(format!("cannot start a VecWalker thread: {e}"))
            })?;
        Ok(Self {
            requests: Some(request_tx),
            replies: Mutex::new(reply_rx),
            thread: Some(thread),
        })
    }

    fn lost() -> PyErr {
        errors::HexapodError::new_err(
            "internal error (please report): a VecWalker thread stopped; make a new VecWalker",
        )
    }

    fn send(&self, request: Request) -> PyResult<()> {
        match &self.requests {
            Some(tx) => tx.send(request).map_err(|_| Self::lost()),
            None => Err(Self::lost()),
        }
    }

    fn reply(&self) -> PyResult<Reply> {
        let rx = self.replies.lock().map_err(|_| Self::lost())?;
        receive(&rx).map_err(|_| Self::lost())?
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        // Closing the request channel ends the thread's loop.
        self.requests.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Sizes of `blocks` contiguous blocks covering `n` environments, as equal as possible.
fn block_sizes(n: usize, blocks: usize) -> Vec<usize> {
    (0..blocks)
        .map(|b| n / blocks + usize::from(b < n % blocks))
        .collect()
}

/// Many walkers stepped in parallel in Rust threads (one block of walkers per core), GIL
/// released.
#[pyclass(name = "VecWalker", module = "pyhexapod._pyhexapod")]
pub struct PyVecWalker {
    /// The first block, served by the calling thread.
    local: Block,
    /// The other blocks, each on its own thread, in environment order.
    helpers: Vec<Helper>,
    recipe: Arc<Recipe>,
    num_envs: usize,
}

impl PyVecWalker {
    /// Sends `request` to every block and returns the replies in environment order; the
    /// error of the lowest environment wins. Every helper's reply is received, also after
    /// an error, so that requests and replies stay paired. Call it without the GIL.
    fn exchange(&mut self, request: Request) -> PyResult<Vec<Reply>> {
        let sent: Vec<PyResult<()>> = self
            .helpers
            .iter()
            .map(|h| h.send(request.clone()))
            .collect();
        let mut replies = vec![self.local.serve(&self.recipe, &request)];
        for (h, s) in self.helpers.iter().zip(sent) {
            replies.push(s.and_then(|()| h.reply()));
        }
        replies.into_iter().collect()
    }

    /// The rows of every block's reply to `request`, in environment order.
    fn rows(&mut self, request: Request) -> PyResult<Vec<Row>> {
        let mut rows = Vec::with_capacity(self.num_envs);
        for reply in self.exchange(request)? {
            if let Reply::Rows(r) = reply {
                rows.extend(r);
            }
        }
        Ok(rows)
    }
}

#[pymethods]
impl PyVecWalker {
    /// `num_envs` identical walkers (arguments, the preset among them, as for Walker), in
    /// `num_threads` blocks (None: one per core this process may run on, at most one per
    /// walker): the calling thread steps the first block and a thread of its own each
    /// other block. On a machine whose cores other jobs keep busy, fewer threads do better.
    #[new]
    #[pyo3(signature = (num_envs, gait = None, *, urdf = None, urdf_path = None,
        preset = "accurate", dt_s = None, physics_steps_per_control = None,
        solver_iterations = None, contact_feedback = true, num_threads = None, engine = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: i64,
        gait: Option<&Bound<'_, PyAny>>,
        urdf: Option<&str>,
        urdf_path: Option<PathBuf>,
        preset: &str,
        dt_s: Option<f64>,
        physics_steps_per_control: Option<i64>,
        solver_iterations: Option<i64>,
        contact_feedback: bool,
        num_threads: Option<i64>,
        engine: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(errors::HexapodError::new_err(format!(
                "num_envs must be in 1..=4096, got {num_envs}"
            )));
        }
        let n = num_envs as usize;
        let threads = match num_threads {
            None => std::thread::available_parallelism()
                .map_or(1, |c| c.get())
                .min(n),
            Some(t) if (1..=num_envs).contains(&t) => t as usize,
            Some(t) => {
                return Err(errors::HexapodError::new_err(format!(
                    "num_threads must be in 1..=num_envs ({num_envs}) or None, got {t}"
                )));
            }
        };
        let timing = Timing {
            dt_s,
            physics_steps_per_control,
            solver_iterations,
        };
        let recipe = Arc::new(recipe(
            gait,
            urdf,
            urdf_path,
            preset,
            timing,
            contact_feedback,
            engine,
        )?);
        let sizes = block_sizes(n, threads);
        let firsts: Vec<usize> = sizes
            .iter()
            .scan(0, |next, len| {
                let first = *next;
                *next += len;
                Some(first)
            })
            .collect();
        // The helpers build their blocks while this thread builds the first.
        let helpers = firsts[1..]
            .iter()
            .zip(&sizes[1..])
            .map(|(first, len)| Helper::spawn(*first, *len, Arc::clone(&recipe)))
            .collect::<PyResult<Vec<_>>>()?;
        let r = &recipe;
        let local = detached(py, || Block::build(0, sizes[0], r))?;
        let hs = &helpers;
        detached(py, || hs.iter().try_for_each(|h| h.reply().map(|_| ())))?;
        Ok(Self {
            local,
            helpers,
            recipe,
            num_envs: n,
        })
    }
    /// Number of walkers.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    /// Control period (s), the same for every walker: the simulated time of one `step`.
    #[getter]
    fn control_dt_s(&self) -> f64 {
        f64::from(self.local.walkers[0].control_dt_s())
    }
    /// Number of threads that step the walkers (the calling one included).
    #[getter]
    fn num_threads(&self) -> usize {
        1 + self.helpers.len()
    }
    /// Resets the walkers whose `mask` (num_envs,) is True (all when None).
    #[pyo3(signature = (mask = None))]
    fn reset(&mut self, py: Python<'_>, mask: Option<arrays::BoolArg<'_>>) -> PyResult<()> {
        let n = self.num_envs;
        let mask: Vec<bool> = match mask {
            None => vec![true; n],
            Some(m) => {
                let v = m.as_array();
                if v.shape() != [n] {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "mask must have shape ({n},), got {:?}",
                        v.shape()
                    )));
                }
                v.iter().copied().collect()
            }
        };
        let request = Request::Reset(Arc::new(mask));
        detached(py, || self.exchange(request).map(|_| ()))
    }
    /// One control tick of every walker with commands (num_envs, 3); returns
    /// (observations (num_envs, 48), fallen (num_envs,)). Every command is checked
    /// first: a bad one (naming its environment) steps none of the walkers.
    fn step<'py>(&mut self, py: Python<'py>, commands: F64Arg<'py>) -> PyResult<StepResult<'py>> {
        let n = self.num_envs;
        let (c, _) = arrays::floats(&commands, "commands", &[Some(n), Some(3)])?;
        let cmds: Arc<Vec<BodyCommand>> = Arc::new(
            c.chunks_exact(3)
                .map(|r| BodyCommand {
                    vx_m_s: r[0] as f32,
                    vy_m_s: r[1] as f32,
                    yaw_rate_rad_s: r[2] as f32,
                })
                .collect(),
        );
        let rows = detached(py, || {
            self.exchange(Request::Check(Arc::clone(&cmds)))?;
            self.rows(Request::Step(cmds))
        })?;
        let obs = rows.iter().flat_map(|(o, _)| o.iter().copied()).collect();
        let fallen = rows.iter().map(|(_, f)| *f).collect();
        Ok((out(py, &[n, OBS_LEN], obs), out(py, &[n], fallen)))
    }
    /// Observations of every walker, shape (num_envs, 48).
    fn observations<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let rows = detached(py, || self.rows(Request::Observe))?;
        let obs = rows.iter().flat_map(|(o, _)| o.iter().copied()).collect();
        Ok(out(py, &[self.num_envs, OBS_LEN], obs))
    }
}
