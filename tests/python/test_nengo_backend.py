"""pyhexapod.nengo.Simulator against nengo.Simulator on the same models.

Each model is built by Nengo for both simulators with the same seed; the
probe data must agree within 1e-6 (decoded values, rates, voltages) and
spikes must be identical.
"""

import numpy as np
import pytest

nengo = pytest.importorskip("nengo")

from nengo.exceptions import BuildError, SimulationError, SimulatorClosed  # noqa: E402

import pyhexapod.nengo as hxn  # noqa: E402

TOL = 1e-6
T = 0.3


def run_both(net, t=T, seed=3, **kw):
    out = []
    for cls in (nengo.Simulator, hxn.Simulator):
        with cls(net, seed=seed, progress_bar=False, **kw) as sim:
            sim.run(t)
            out.append((sim, {p: sim.data[p].copy() for p in net.all_probes}))
    return out


def sine_ensemble(n, freq, **kw):
    """In the network being built: a node of sin(freq t) into an ensemble of
    `n` neurons (`kw` to `nengo.Ensemble`)."""
    stim = nengo.Node(lambda t: np.sin(freq * t))
    ens = nengo.Ensemble(n, 1, **kw)
    nengo.Connection(stim, ens)
    return ens


def assert_same(ref, ours, spikes=()):
    assert ref.keys() == ours.keys()
    for p in ref:
        a, b = ref[p], ours[p]
        assert a.shape == b.shape, p
        if p in spikes:
            np.testing.assert_array_equal(a, b, err_msg=str(p))
        else:
            np.testing.assert_allclose(b, a, rtol=0, atol=TOL, err_msg=str(p))


@pytest.mark.parametrize(
    "neuron_type",
    [nengo.LIF(), nengo.LIFRate(), nengo.RectifiedLinear(), nengo.SpikingRectifiedLinear(),
     nengo.LIF(tau_rc=0.03, tau_ref=0.0015, min_voltage=-0.5, amplitude=0.5)],
    ids=["LIF", "LIFRate", "ReLU", "SpikingReLU", "LIF-params"],
)
def test_ensemble_neuron_types(neuron_type):
    with nengo.Network(seed=1) as net:
        ens = sine_ensemble(40, 8, neuron_type=neuron_type)
        p_dec = nengo.Probe(ens, synapse=0.01)
        p_out = nengo.Probe(ens.neurons)
        p_in = nengo.Probe(ens.neurons, "input")
    (rsim, ref), (osim, ours) = run_both(net)
    assert_same(ref, ours, spikes={p_out} if neuron_type.spiking else ())
    # The model is not trivial: it spikes or fires.
    assert ours[p_out].sum() > 0
    assert osim.host_ops == 1 and osim.host_op_types == ["SimPyFunc"]


def test_lif_voltage_and_refractory_state_probes():
    with nengo.Network(seed=2) as net:
        ens = nengo.Ensemble(30, 2)
        nengo.Connection(nengo.Node([0.3, -0.4]), ens)
        pv = nengo.Probe(ens.neurons, "voltage")
        pr = nengo.Probe(ens.neurons, "refractory_time")
        ps = nengo.Probe(ens.neurons)
    (_, ref), (osim, ours) = run_both(net)
    assert_same(ref, ours, spikes={ps})
    # A constant node is a signal, not an op: everything runs natively.
    assert osim.host_ops == 0


@pytest.mark.parametrize("synapse", [None, nengo.Lowpass(0.005), nengo.Alpha(0.004),
                                     nengo.LinearFilter([1], [0.0001, 0.02, 1])],
                         ids=["none", "lowpass", "alpha", "2nd-order"])
def test_communication_channel(synapse):
    with nengo.Network(seed=4) as net:
        stim = nengo.Node(lambda t: [np.sin(5 * t), np.cos(3 * t)])
        a = nengo.Ensemble(60, 2)
        b = nengo.Ensemble(60, 2)
        nengo.Connection(stim, a)
        nengo.Connection(a, b, synapse=synapse)
        pa = nengo.Probe(a, synapse=0.01)
        pb = nengo.Probe(b, synapse=0.02)
        pbs = nengo.Probe(b.neurons)
    (_, ref), (_, ours) = run_both(net)
    assert_same(ref, ours, spikes={pbs})
    assert np.abs(ours[pb][-50:]).max() > 0.2


def test_function_of_decoded_and_transform_and_slices():
    with nengo.Network(seed=5) as net:
        stim = nengo.Node(lambda t: np.sin(6 * t))
        a = nengo.Ensemble(50, 1)
        b = nengo.Ensemble(50, 2, neuron_type=nengo.LIFRate())
        out = nengo.Node(size_in=2)
        nengo.Connection(stim, a)
        nengo.Connection(a, b[1], function=lambda x: x ** 2)
        nengo.Connection(a, b[0], transform=-0.5, synapse=0.01)
        nengo.Connection(b, out, transform=[[1, 1], [0, 2]])
        p = nengo.Probe(out, synapse=0.01)
    (_, ref), (_, ours) = run_both(net)
    assert_same(ref, ours)


def test_neurons_to_neurons_transform():
    rng = np.random.RandomState(0)
    with nengo.Network(seed=6) as net:
        a = nengo.Ensemble(20, 1)
        b = nengo.Ensemble(25, 1)
        nengo.Connection(nengo.Node(0.6), a)
        nengo.Connection(a.neurons, b.neurons, transform=rng.uniform(-0.02, 0.03, size=(25, 20)))
        nengo.Connection(b.neurons, b.neurons[:5], transform=-0.01 * np.ones((5, 25)))
        ps = nengo.Probe(b.neurons)
        pv = nengo.Probe(b.neurons, "voltage")
    (_, ref), (_, ours) = run_both(net)
    assert_same(ref, ours, spikes={ps})
    assert ours[ps].sum() > 0


def test_probes_with_sample_every_and_synapses():
    with nengo.Network(seed=7) as net:
        stim = nengo.Node(lambda t: t)
        ens = nengo.Ensemble(30, 1)
        nengo.Connection(stim, ens)
        p1 = nengo.Probe(ens, synapse=0.01, sample_every=0.003)
        p2 = nengo.Probe(ens.neurons, sample_every=0.0025)
        p3 = nengo.Probe(stim, sample_every=0.01)
    (rsim, ref), (osim, ours) = run_both(net, t=0.1)
    assert_same(ref, ours, spikes={p2})
    assert ours[p1].shape == (33, 1) and ours[p2].shape == (40, 30) and ours[p3].shape == (10, 1)
    np.testing.assert_array_equal(osim.trange(sample_every=0.003), rsim.trange(sample_every=0.003))


def test_python_node_callbacks_in_order_and_errors():
    calls = []

    def f(t, x):
        calls.append(t)
        return 2 * x

    with nengo.Network(seed=8) as net:
        stim = nengo.Node(lambda t: np.cos(t * 10))
        ens = nengo.Ensemble(20, 1)
        fn = nengo.Node(f, size_in=1)
        nengo.Connection(stim, ens)
        nengo.Connection(ens, fn)
        p = nengo.Probe(fn)
    with hxn.Simulator(net, progress_bar=False) as sim:
        calls.clear()  # Nengo calls the function once while building
        sim.run_steps(5)
    np.testing.assert_allclose(calls, [0.001, 0.002, 0.003, 0.004, 0.005])
    calls.clear()
    (_, ref), (_, ours) = run_both(net, t=0.05)
    assert_same(ref, ours)

    with nengo.Network() as bad:
        nengo.Node(lambda t: np.nan if t > 0.0015 else 0.0)
    with hxn.Simulator(bad, progress_bar=False) as sim:
        sim.step()
        with pytest.raises(SimulationError, match="non-finite"):
            sim.step()


def test_reset_then_run_gives_the_same_data():
    with nengo.Network(seed=9) as net:
        stim = nengo.Node(lambda t: np.sin(10 * t))
        ens = nengo.Ensemble(30, 1)
        nengo.Connection(stim, ens)
        p = nengo.Probe(ens, synapse=0.01)
        ps = nengo.Probe(ens.neurons)
        noise = nengo.Node(nengo.processes.WhiteNoise(seed=None), size_out=1)
        pn = nengo.Probe(noise)
    with hxn.Simulator(net, seed=11, progress_bar=False) as sim:
        sim.run(0.1)
        first = {k: sim.data[k].copy() for k in (p, ps, pn)}
        sim.reset()
        assert sim.n_steps == 0 and sim.time == 0.0 and len(sim.data[p]) == 0
        sim.run(0.05)
        sim.run(0.05)
        for k in first:
            np.testing.assert_array_equal(sim.data[k], first[k])
    with nengo.Simulator(net, seed=11, progress_bar=False) as ref:
        ref.run(0.1)
        # Host processes draw from the same random streams as the reference.
        np.testing.assert_array_equal(ref.data[pn], first[pn])


def test_interface():
    with nengo.Network(seed=10) as net:
        ens = nengo.Ensemble(10, 1)
        p = nengo.Probe(ens)
    sim = hxn.Simulator(net, dt=0.002, progress_bar=False)
    assert isinstance(sim, nengo.Simulator)
    with sim:
        assert sim.dt == 0.002
        sim.run(0.01)
        assert sim.n_steps == 5
        assert sim.time == pytest.approx(0.01)
        np.testing.assert_allclose(sim.trange(), 0.002 * np.arange(1, 6))
        sim.step()
        assert sim.n_steps == 6 and sim.data[p].shape == (6, 1)
        with pytest.raises(nengo.exceptions.ReadonlyError):
            sim.dt = 0.1
    assert sim.closed
    with pytest.raises(SimulatorClosed):
        sim.run(0.01)
    with pytest.raises(SimulatorClosed):
        sim.step()
    with pytest.raises(SimulatorClosed):
        sim.reset()
    with pytest.raises(SimulatorClosed):
        with sim:
            pass
    assert sim.data[p].shape == (6, 1)


def test_signals_are_synced_after_a_run():
    with nengo.Network(seed=12) as net:
        ens = nengo.Ensemble(10, 1)
        nengo.Connection(nengo.Node(0.5), ens)
    with hxn.Simulator(net, progress_bar=False) as sim, nengo.Simulator(net, progress_bar=False) as ref:
        sim.run(0.02)
        ref.run(0.02)
        def voltage(s):
            op = next(op for op in s.step_order if type(op).__name__ == "SimNeurons")
            return s.signals[op.state["voltage"]]

        assert np.abs(voltage(ref)).max() > 0
        np.testing.assert_allclose(voltage(sim), voltage(ref), atol=TOL, rtol=0)
        assert sim.signals[sim.model.step] == 20


def _model_with(*ops_and_signals):
    from nengo.builder import Model

    model = Model(dt=0.001)  # brings its step and time signals and TimeUpdate
    for op in ops_and_signals:
        model.add_op(op)
    return model


def test_foreign_signals_fall_back_to_host_ops():
    # A complex-valued signal cannot live in the f64 memory: the Copy reading
    # it runs as a host op, with numpy's own semantics (a ComplexWarning).
    from nengo.builder.operator import Copy
    from nengo.builder.signal import Signal

    src = Signal(np.ones(2, dtype=np.complex128), name="complex-src")
    dst = Signal(np.zeros(2), name="dst")
    with hxn.Simulator(None, model=_model_with(Copy(src, dst)), progress_bar=False) as sim:
        assert sim.host_op_types == ["Copy"]
        with pytest.warns(np.exceptions.ComplexWarning):
            sim.run_steps(2)
        np.testing.assert_array_equal(sim.signals[dst], [1.0, 1.0])


def test_bad_program_is_nengo_build_error_naming_the_op():
    # An index past the end of the destination: numpy would fail at the first
    # step, the program is refused when it is compiled.
    from nengo.builder.operator import Copy
    from nengo.builder.signal import Signal

    src = Signal(np.ones(2), name="src")
    dst = Signal(np.zeros(3), name="dst")
    model = _model_with(Copy(src, dst, dst_slice=[0, 5], inc=True))
    with pytest.raises(BuildError, match=r"op \d+ \(Copy\): dst index 5 is out of range for 3 rows"):
        hxn.Simulator(None, model=model, progress_bar=False)


def test_block_sparse_products_of_the_optimizer_run_natively():
    # Ensembles of one shape fed by different signals: with SciPy installed
    # Nengo's optimizer merges their encoder products into a BsrDotInc
    # operator, which must run in Rust with Nengo's results.
    pytest.importorskip("scipy")
    with nengo.Network(seed=8) as net:
        out = nengo.Node(size_in=2)
        spikes = []
        for k in range(3):
            stim = nengo.Node(lambda t, k=k: [np.sin((k + 2) * t), np.cos(3 * t)])
            ens = nengo.Ensemble(30, 2)
            nengo.Connection(stim, ens)
            nengo.Connection(ens, out, transform=[[1, 0], [0, -0.5 * k]])
            spikes.append(nengo.Probe(ens.neurons))
        p = nengo.Probe(out, synapse=0.01)
    (_, ref), (osim, ours) = run_both(net)
    assert_same(ref, ours, spikes=set(spikes))
    assert np.abs(ours[p][-50:]).max() > 0.2
    assert any(type(op).__name__ == "BsrDotInc" for op in osim._step_order)
    assert "BsrDotInc" not in osim.host_op_types


def _bsr_model(x_size=None):
    # Block row 0: blocks in block columns 2 and 0; block row 1: none; block
    # row 2: column 2 twice (SciPy sums duplicates) and column 1. Blocks of
    # 2 x 3; x grows every step so each step's product differs.
    from nengo.builder.operator import BsrDotInc, Copy
    from nengo.builder.signal import Signal

    rng = np.random.RandomState(3)
    a = Signal(rng.uniform(-1, 1, size=(5, 2, 3)), name="blocks")
    x = Signal(rng.uniform(-1, 1, size=x_size or 9), name="x")
    one = Signal(np.full(x_size or 9, 0.25), name="one")
    y = Signal(np.ones(6), name="y")
    ops = [
        Copy(one, x, inc=True),
        # reshape given, as Nengo's optimizer does (DotInc's shape check is
        # for dense products).
        BsrDotInc(a, x, y, indices=np.array([2, 0, 2, 1, 2]), indptr=np.array([0, 2, 2, 5]),
                  reshape=False),
    ]
    return _model_with(*ops), y


def test_block_sparse_product_with_empty_rows_and_duplicate_blocks():
    pytest.importorskip("scipy")
    values = []
    for cls in (nengo.Simulator, hxn.Simulator):
        model, y = _bsr_model()
        with cls(None, model=model, progress_bar=False, optimize=False) as sim:
            sim.run_steps(4)
            values.append(sim.signals[y].copy())
            if cls is hxn.Simulator:
                assert sim.host_ops == 0
    np.testing.assert_allclose(values[1], values[0], rtol=0, atol=1e-12)
    # The empty block row is untouched; the others moved.
    np.testing.assert_array_equal(values[1][2:4], [1.0, 1.0])
    assert np.all(values[1][[0, 1, 4, 5]] != 1.0)


def test_block_sparse_product_scipy_refuses_runs_as_nengos_step():
    # x longer than the matrix's columns: SciPy's dot raises at the first
    # step; the op runs as a host op so the same error comes from SciPy.
    pytest.importorskip("scipy")
    errors = []
    for cls in (nengo.Simulator, hxn.Simulator):
        model, _ = _bsr_model(x_size=10)
        with cls(None, model=model, progress_bar=False, optimize=False) as sim:
            if cls is hxn.Simulator:
                assert sim.host_op_types == ["BsrDotInc"]
            with pytest.raises(ValueError) as e:
                sim.run_steps(1)
            errors.append(str(e.value))
    assert errors[0] == errors[1]


def test_threads_split_large_populations_with_the_same_bits():
    # 6000 neurons: two parts on 2 threads, three on 3 (the smallest part is
    # 2048 neurons), LIF and SpikingRectifiedLinear (voltage, no refractory
    # time). The spikes and voltages are those of one thread and of Nengo.
    with nengo.Network(seed=4) as net:
        stim = nengo.Node(lambda t: np.sin(6 * t))
        probes = []
        for neuron_type in (nengo.LIF(), nengo.SpikingRectifiedLinear()):
            ens = nengo.Ensemble(6000, 1, neuron_type=neuron_type)
            nengo.Connection(stim, ens)
            probes += [nengo.Probe(ens.neurons), nengo.Probe(ens.neurons, "voltage")]
            probes.append(nengo.Probe(ens, synapse=0.01))
    data = {}
    for threads in (1, 2, 3):
        with hxn.Simulator(net, seed=5, progress_bar=False, threads=threads) as sim:
            assert sim.threads == threads and sim._program.threads == threads
            sim.run(0.1)
            data[threads] = [sim.data[p].copy() for p in probes]
    with nengo.Simulator(net, seed=5, progress_bar=False) as ref:
        ref.run(0.1)
        want = [ref.data[p] for p in probes]
    assert want[0].sum() > 0 and want[3].sum() > 0
    for threads in (2, 3):
        for got, one in zip(data[threads], data[1]):
            np.testing.assert_array_equal(got, one)
    for k in (0, 3):
        np.testing.assert_array_equal(data[2][k], want[k])
    for k in (1, 2, 4, 5):
        np.testing.assert_allclose(data[2][k], want[k], rtol=0, atol=TOL)


def test_threads_default_and_bad_values():
    with nengo.Network(seed=1) as net:
        nengo.Ensemble(10, 1)
    with hxn.Simulator(net, progress_bar=False) as sim:
        import os

        assert sim.threads == len(os.sched_getaffinity(0))
        assert sim._program.threads == sim.threads
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(nengo.exceptions.ValidationError, match="threads"):
            hxn.Simulator(net, progress_bar=False, threads=bad)


def test_a_forked_child_runs_on_its_own_thread_and_closes():
    # After a run on two threads the helper exists in the parent only; a
    # forked child runs the same steps on its one thread (same data as the
    # parent's) and drops its simulator without waiting for that helper.
    import os
    import sys
    import time

    with nengo.Network(seed=2) as net:
        ens = sine_ensemble(4200, 6)
        p = nengo.Probe(ens.neurons)
    sim = hxn.Simulator(net, seed=3, progress_bar=False, threads=2)
    sim.run(0.02)
    pid = os.fork()
    if pid == 0:  # the child: exit 0 when its steps are the parent's
        code = 1
        try:
            sim.run(0.02)
            child = sim.data[p].copy()
            program = sim._program
            sim.close()
            assert sim._program is None
            assert sys.getrefcount(program) == 2  # this name and the call's
            raised = []  # a panic while the program is dropped is unraisable
            sys.unraisablehook = raised.append
            del program  # the Rust program and its team dropped here
            assert not raised, raised[0].exc_value
            np.save(f"/tmp/pyhexapod-fork-{os.getppid()}.npy", child)
            code = 0
        finally:
            os._exit(code)
    sim.run(0.02)
    parent = sim.data[p].copy()
    sim.close()
    deadline = time.monotonic() + 120
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            pytest.fail("the forked child hangs")
        time.sleep(0.05)
    assert os.waitstatus_to_exitcode(status) == 0
    path = f"/tmp/pyhexapod-fork-{os.getpid()}.npy"
    child = np.load(path)
    os.remove(path)
    assert parent.sum() > 0
    np.testing.assert_array_equal(child, parent)


def test_probe_memory_numpy_is_done_with_holds_the_next_run():
    # A probe's samples reach numpy without a copy; once numpy drops them
    # (here at reset), the next run of the same length writes to the same
    # memory, and its data is that run's, not the previous one's.
    import gc

    with nengo.Network(seed=4) as net:
        ens = sine_ensemble(40, 7)
        ps = nengo.Probe(ens.neurons)
        p = nengo.Probe(ens, synapse=0.01)
    with hxn.Simulator(net, seed=5, progress_bar=False) as sim:
        sim.run(0.2)
        first = sim.data[ps].copy()
        address = np.asarray(sim._sim_data[ps][0]).__array_interface__["data"][0]
        sim.reset()
        gc.collect()
        # Memory the allocator would hand out next, were the samples freed.
        blockers = [np.ones(len(first) * 40 + 40) for _ in range(4)]
        sim.run(0.1)
        again = np.asarray(sim._sim_data[ps][0]).__array_interface__["data"][0]
        assert again == address
        sim.run(0.1)
        np.testing.assert_array_equal(sim.data[ps], first)
        decoded = sim.data[p].copy()
        del blockers
    with nengo.Simulator(net, seed=5, progress_bar=False) as ref:
        ref.run(0.2)
    np.testing.assert_array_equal(ref.data[ps], first)
    np.testing.assert_allclose(decoded, ref.data[p], atol=1e-6)


def test_a_simulator_and_its_program_are_freed():
    # The program holds the simulator's `finish` and the simulator the
    # program: Python's collector frees the cycle of an unclosed simulator.
    import gc
    import weakref

    with nengo.Network(seed=1) as net:
        ens = nengo.Ensemble(10, 1)
        nengo.Connection(nengo.Node(lambda t: t), ens)
    sim = hxn.Simulator(net, progress_bar=False)
    sim.run(0.01)
    assert sim._program.host_ops == 1
    gone = weakref.ref(sim)
    sim.closed = True  # no ResourceWarning from Nengo's __del__
    del sim
    gc.collect()
    assert gone() is None
