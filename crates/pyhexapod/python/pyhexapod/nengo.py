"""A Nengo 4.1 backend: Nengo builds the model, Rust runs it.

``pyhexapod.nengo.Simulator`` has the interface of ``nengo.Simulator`` (it
is a subclass). Nengo's own builder and optimizer make the signals and
operators, so encoders, gains, biases and decoders are Nengo's bit for bit.
The operators then run in ``snn::program`` (Rust) in Nengo's step order:
``TimeUpdate``, ``Reset``, ``Copy``, ``ElementwiseInc``, ``DotInc``,
``BsrDotInc`` (the block-sparse products Nengo's optimizer makes when SciPy
is installed),
``SimNeurons`` for ``LIF``, ``LIFRate``, ``RectifiedLinear`` and
``SpikingRectifiedLinear``, ``SimProcess`` for ``LinearFilter`` synapses
(``Lowpass``, ``Alpha``, ``LinearFilter``) and probes. Every other operator
(a Python ``Node``, another neuron type or process, learning rules) runs its
own Nengo step function in Python at its place in the order: the signals it
declares (``reads``, ``sets``, ``incs``, ``updates``) are copied from the
Rust memory into Nengo's numpy ``SignalDict`` before it and the ones it
writes copied back after it.

Nengo is an optional dependency: ``pip install pyhexapod[nengo]``.
"""

import numbers
import os

import numpy as np

try:
    import nengo
    from nengo.builder.neurons import SimNeurons
    from nengo.builder.operator import (
        BsrDotInc,
        Copy,
        DotInc,
        ElementwiseInc,
        Reset,
        SimPyFunc,
        TimeUpdate,
    )
    from nengo.builder.probe import SimProbe
    from nengo.builder.processes import SimProcess
    from nengo.exceptions import BuildError, SimulationError, SimulatorClosed
    from nengo.utils.functions import function_name
    from nengo.utils.progress import NoProgressBar, Progress, ProgressTracker
except ImportError as e:  # pragma: no cover - exercised without nengo only
    raise ImportError(
        "pyhexapod.nengo needs Nengo 4.1: pip install 'pyhexapod[nengo]'"
    ) from e

from ._pyhexapod import NengoProgram, SnnError

__all__ = ["Simulator"]

_REAL_KINDS = "fiub"


def _bsr_op(op, view):
    """The native form of a BsrDotInc op, or None when its matrix is not one
    SciPy's ``bsr_matrix((A, indices, indptr)).dot(X)`` takes as it is (the
    host op then runs Nengo's own step, errors included)."""
    indices = np.asarray(op.indices)
    indptr = np.asarray(op.indptr)
    if op.A.ndim != 3 or op.X.ndim != 1 or indices.ndim != 1 or indptr.ndim != 1:
        return None
    if indices.dtype.kind not in "iu" or indptr.dtype.kind not in "iu":
        return None
    blocks, rows, cols = op.A.shape
    if len(indices) != blocks or blocks == 0 or len(indptr) < 2:
        return None
    if indices.min() < 0 or indptr[0] != 0 or indptr[-1] != blocks or np.any(np.diff(indptr) < 0):
        return None
    if op.X.size != (int(indices.max()) + 1) * cols or op.Y.size != (len(indptr) - 1) * rows:
        return None
    return (
        "bsrdot",
        view(op.A),
        view(op.X),
        view(op.Y),
        [int(i) for i in indices],
        [int(i) for i in indptr],
    )


def _neuron_op(op, view):
    """The native form of a SimNeurons op, or None."""
    n = op.neurons
    t = type(n)
    if op.state_extra:
        return None
    st = op.state
    j, out = view(op.J), view(op.output)
    if t is nengo.LIF and set(st) == {"voltage", "refractory_time"}:
        return (
            "lif",
            j,
            out,
            view(st["voltage"]),
            view(st["refractory_time"]),
            float(n.tau_rc),
            float(n.tau_ref),
            float(n.min_voltage),
            float(n.amplitude),
        )
    if t is nengo.LIFRate and not st:
        return ("lifrate", j, out, float(n.tau_rc), float(n.tau_ref), float(n.amplitude))
    if t is nengo.RectifiedLinear and not st:
        return ("relu", j, out, float(n.amplitude))
    if t is nengo.SpikingRectifiedLinear and set(st) == {"voltage"}:
        return ("spiking_relu", j, out, view(st["voltage"]), float(n.amplitude))
    return None


_FILTER_TYPES = (nengo.synapses.LinearFilter, nengo.synapses.Lowpass, nengo.synapses.Alpha)


def _filter_op(op, view, dt):
    """The native form of a SimProcess of a linear filter, or None."""
    proc = op.process
    if type(proc) not in _FILTER_TYPES or op.input is None or set(op.state) != {"X"}:
        return None
    lf = nengo.synapses.LinearFilter
    A, B, C, D = proc._get_ss(dt)  # Nengo's own discretisation
    X = op.state["X"].initial_value
    A, B, C, D = (np.asarray(m, dtype=np.float64) for m in (A, B, C, D))
    if op.input.size != op.output.size or X.size != A.shape[0] * op.output.size:
        return None
    # The same choice of step as LinearFilter.make_step.
    if lf.NoX.check(A, B, C, D, X):
        kind = "nox"
    elif lf.OneX.check(A, B, C, D, X):
        kind = "onex"
    elif lf.NoD.check(A, B, C, D, X):
        kind = "nod"
    elif lf.General.check(A, B, C, D, X):
        kind = "general"
    else:
        return None
    d = float(D.ravel()[0]) if D.size else 0.0
    return (
        "filter",
        view(op.input),
        view(op.output),
        view(op.state["X"]),
        op.mode,
        kind,
        [float(v) for v in A.ravel()],
        [float(v) for v in B.ravel()],
        [float(v) for v in C.ravel()],
        d,
    )


def _index(sl, sig):
    """A Copy's slice as first-axis integer indices (None for none)."""
    if sl is None:
        return None
    a = np.asarray(sl)
    if a.dtype.kind == "b":
        a = np.flatnonzero(a)
    if a.dtype.kind not in "iu":
        raise BuildError(f"pyhexapod.nengo: Copy index of dtype {a.dtype} on {sig}")
    return [int(i) for i in a.ravel()]


def _usable_cores():
    """The cores this process may run on (its affinity where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


class Simulator(nengo.Simulator):
    """``nengo.Simulator`` with the operators executed in Rust (``snn::program``).

    Same parameters and attributes as ``nengo.Simulator``, and ``threads``:
    the most threads a step runs on (``None``, the default: the cores this
    process may use; ``1``: the calling thread only, as when several
    simulations run in parallel). A neuron population of a few thousand
    neurons or more is split over them (the results are the same bits on
    any number); a helper thread spins for 2 ms after each part before it
    sleeps. ``native_ops`` and ``host_ops`` count the operators of each kind
    (``host_op_types`` names the ones that run in Python).
    """

    def __init__(
        self,
        network,
        dt=0.001,
        seed=None,
        model=None,
        progress_bar=True,
        optimize=True,
        threads=None,
    ):
        self._program = None
        if threads is None:
            threads = _usable_cores()
        elif isinstance(threads, bool) or not isinstance(threads, numbers.Integral) or threads < 1:
            self.closed = True  # as Nengo's constructor starts (nothing to close)
            raise nengo.exceptions.ValidationError(
                f"must be an integer >= 1 or None, got {threads!r}", attr="threads", obj=self
            )
        self.threads = int(threads)
        super().__init__(
            network, dt=dt, seed=seed, model=model, progress_bar=progress_bar, optimize=optimize
        )

    # -- compiling the program ---------------------------------------------

    def _compile(self):
        bases, base_index = [], {}
        self._foreign = set()

        def base_of(sig):
            b = sig.base
            if b in base_index:
                return base_index[b]
            if b in self._foreign:
                return None
            arr = self.signals[b]
            if b.sparse or not isinstance(arr, np.ndarray) or arr.dtype.kind not in _REAL_KINDS:
                self._foreign.add(b)
                return None
            if not arr.flags.c_contiguous:
                raise BuildError(f"pyhexapod.nengo: base signal {b} is not C-contiguous")
            base_index[b] = len(bases)
            bases.append(b)
            return base_index[b]

        def view(sig):
            i = base_of(sig)
            if i is None:
                raise _Foreign(sig)
            strides = sig.elemstrides
            return (i, int(sig.elemoffset), tuple(int(d) for d in sig.shape), tuple(int(s) for s in strides))

        dt = float(self.dt)
        ops, self._host_io, host_types, pyfuncs = [], {}, [], []
        n_native = 0
        for k, op in enumerate(self._step_order):
            spec = None
            try:
                spec = self._native(op, view, dt)
            except _Foreign:
                spec = None
            if spec == "skip":
                n_native += 1
                continue
            if spec is not None:
                ops.append(spec)
                n_native += 1
                continue
            sigs = []
            for s in op.reads + op.sets + op.incs + op.updates:
                if s not in sigs:
                    sigs.append(s)
            ins = [s for s in sigs if base_of(s) is not None]
            writes = [s for s in op.sets + op.incs + op.updates if base_of(s) is not None]
            outs = []
            for s in writes:
                if s not in outs:
                    outs.append(s)
            self._host_io[k] = (
                [(s, self.signals[s]) for s in ins],
                [(s, self.signals[s]) for s in outs],
            )
            ops.append(("host", k, [view(s) for s in ins], [view(s) for s in outs]))
            host_types.append(type(op).__name__)
            if type(op) is SimPyFunc and len(ins) == len(sigs):
                pyfuncs.append((k, op))

        probes = []
        for probe in self.model.probes:
            period = 1.0 if probe.sample_every is None else probe.sample_every / self.dt
            sig = self.model.sig[probe]["in"]
            try:
                probes.append((view(sig), float(period)))
            except _Foreign:
                raise BuildError(
                    f"pyhexapod.nengo: cannot probe {probe}: its signal {sig} is not a "
                    "dense real array"
                ) from None
        self._bases = bases
        init = [np.ascontiguousarray(self.signals[b], dtype=np.float64).ravel() for b in bases]
        try:
            self._program = NengoProgram(
                dt,
                [(a, bool(b.readonly)) for a, b in zip(init, bases)],
                ops,
                probes,
                view(self.model.step),
            )
        except SnnError as e:
            raise BuildError(f"pyhexapod.nengo: {e}") from e
        self._program.set_threads(self.threads)
        # Python nodes: their function is called from Rust directly.
        for k, op in pyfuncs:
            self._program.set_pyfunc(
                k, op.fn, op.t is not None, op.x is not None, op.output is not None, self._finish
            )
        self.native_ops = n_native
        self.host_ops = len(host_types)
        self.host_op_types = sorted(set(host_types))

    def _native(self, op, view, dt):
        t = type(op)
        if t is SimProbe:
            return "skip"
        if t is TimeUpdate:
            return ("time", view(op.step), view(op.time))
        if t is Reset:
            return ("reset", view(op.dst), float(op.value))
        if t is Copy:
            return (
                "copy",
                view(op.src),
                view(op.dst),
                _index(op.src_slice, op.src),
                _index(op.dst_slice, op.dst),
                bool(op.inc),
            )
        if t is ElementwiseInc:
            if max(op.A.ndim, op.X.ndim, op.Y.ndim) > 2:
                return None
            return ("elementwise", view(op.A), view(op.X), view(op.Y))
        if t is DotInc:
            if op.A.ndim > 2:
                return None
            return ("dot", view(op.A), view(op.X), view(op.Y))
        if t is BsrDotInc:
            return _bsr_op(op, view)
        if t is SimNeurons:
            return _neuron_op(op, view)
        if t is SimProcess:
            return _filter_op(op, view, dt)
        return None

    # -- memory between Rust and numpy --------------------------------------

    def _push(self):
        """Nengo's numpy signals -> Rust (every writable base)."""
        for i, b in enumerate(self._bases):
            if not b.readonly:
                self._program.set_base(i, np.ascontiguousarray(self.signals[b], dtype=np.float64).ravel())

    def _pull(self):
        """Rust -> Nengo's numpy signals (every writable base)."""
        for i, b in enumerate(self._bases):
            if not b.readonly:
                arr = self.signals[b]
                arr[...] = self._program.base(i).reshape(arr.shape)

    def _host(self, k, values):
        ins, outs = self._host_io[k]
        for (sig, arr), v in zip(ins, values):
            if arr.flags.writeable:
                arr[...] = v.reshape(arr.shape)
        self._steps[k]()
        return [np.asarray(arr, dtype=np.float64).ravel() for _, arr in outs]

    def _finish(self, k, y):
        """A Python node's result that Rust did not take: Nengo's checks and
        assignment (``SimPyFunc``), then the output's new value."""
        op = self._step_order[k]
        out = self.signals[op.output]
        name = function_name(op.fn)
        try:
            if y is None or not np.all(np.isfinite(y)):
                raise SimulationError(f"Function '{name}' returned non-finite value")
            out[...] = y
        except (TypeError, ValueError) as e:
            raise SimulationError(
                f"Function '{name}' returned a value {y!r} of invalid type {type(y)!r}"
            ) from e
        return np.asarray(out, dtype=np.float64).ravel()

    # -- the simulator interface --------------------------------------------

    def reset(self, seed=None):
        """Reset as ``nengo.Simulator.reset`` (signals, random state, probes)."""
        # Nengo's reset: signals back to their initial values, a new random
        # state, every op's step function made anew (in order, so the random
        # streams of host ops are those of the reference simulator).
        super().reset(seed=seed)
        if self._program is None:
            try:
                self._compile()
            except BaseException:
                self.closed = True
                raise
        self._program.reset()
        self._push()

    def close(self):
        """Close as ``nengo.Simulator.close``; the Rust program (its memory
        and helper threads) is freed now, ``sim.data`` stays."""
        super().close()
        self._program = None

    def clear_probes(self):
        super().clear_probes()
        if getattr(self, "_program", None) is not None:
            for p in range(len(self.model.probes)):
                self._program.take_probe(p)

    def run_steps(self, steps, progress_bar=None):
        """Run ``steps`` steps (in Rust; host ops call back into Python).

        With a progress bar shown, Rust runs the steps in blocks of about
        1 % of the run and the bar advances between blocks; without one
        (``progress_bar=False``), in one block.
        """
        if self.closed:
            raise SimulatorClosed("Simulator cannot run because it is closed.")
        steps = int(steps)
        if steps < 0:
            raise nengo.exceptions.ValidationError(
                f"Must be non-negative (got {steps})", attr="steps"
            )
        if progress_bar is None:
            progress_bar = self.progress_bar
        with ProgressTracker(progress_bar, Progress("Simulating", "Simulation", steps)) as pt:
            shown = not isinstance(pt.progress_bar, NoProgressBar)
            block = max(1, steps // 100) if shown else steps
            done = 0
            while done < steps:
                n = min(block, steps - done)
                self._run(n)
                done += n
                pt.total_progress.step(n)

    def step(self):
        """Advance by one step (``dt`` seconds)."""
        if self.closed:
            raise SimulatorClosed("Simulator cannot run because it is closed.")
        self._run(1)

    def _run(self, steps):
        self._push()
        old_err = np.seterr(invalid="raise", divide="ignore")
        try:
            self._program.run_steps(steps, self._host if self._program.host_ops else None)
        except SnnError as e:
            raise SimulationError(f"pyhexapod.nengo: {e}") from e
        finally:
            np.seterr(**old_err)
            self._pull()
            self._collect()
            self._probe_step_time()

    def _collect(self):
        for p, probe in enumerate(self.model.probes):
            flat = self._program.take_probe(p)
            if flat.size == 0 and flat.shape == (0,):
                continue
            sig = self.model.sig[probe]["in"]
            rows = flat.reshape((-1,) + tuple(sig.shape)).astype(sig.dtype, copy=False)
            self._sim_data[probe].extend(rows)


class _Foreign(Exception):
    """A signal that does not live in the Rust memory (sparse or non-real)."""

