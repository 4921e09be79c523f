"""The arrays own the core's buffers (no copy), and the GIL is released while
the core integrates."""

import threading
import time

import numpy as np

import casimir


def rust_owned(a):
    """Whether `a` (or the array it views) is backed by a buffer Rust
    filled: numpy does not own the data, and the base chain ends at
    rust-numpy's container."""
    base = a
    while isinstance(base, np.ndarray):
        if base.flags.owndata:
            return False
        base = base.base
    return type(base).__name__ == "PySliceContainer"


def test_results_are_not_copied():
    run = casimir.simulate(casimir.System.rigid_body(), t_end=20)
    for a in (run.t, run.x, run.H, run.C, run.K, run.L, run.q):
        assert rust_owned(a), a
    fates = casimir.fate(casimir.System.rigid_body(), n=50, t_max=50)
    assert rust_owned(fates.starts) and rust_owned(fates.t_settle)
    assert not rust_owned(np.array(run.t)), "a numpy copy owns its data"
    assert run.x.shape == (21, 3) and run.q.shape == (21, 4) and run.K.shape == (21, 1)


def test_the_gil_is_released_while_the_core_integrates():
    body = casimir.System.rigid_body()
    ticks = []
    running = threading.Event()
    done = threading.Event()

    def count():
        running.set()
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    running.wait()
    start = time.perf_counter()
    casimir.simulate(body, t_end=20000, every=100)
    end = time.perf_counter()
    done.set()
    worker.join()
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.05, "the run is long enough to see"
    # With the GIL held through the run the other thread could not tick at all.
    assert len(during) >= 10, f"{len(during)} ticks in {end - start:.3f} s"


def test_systems_pickle_as_their_constructor():
    import pickle

    for system in (
        casimir.System.rigid_body(case="III", m0=0.6, inertia=(3, 2, 1)),
        casimir.System.typed(hamiltonian="x^2/2 + a*y^2", casimir="(x^2+y^2+z^2)/2", params=[("a", 0.7)]),
        casimir.System.preset("heavy-top", gain=0.5),
        casimir.System.algebra("so3", hamiltonian="x^2/2 + y^2/4 + z^2/6", casimir="(x^2+y^2+z^2)/2"),
    ):
        again = pickle.loads(pickle.dumps(system))
        assert repr(again) == repr(system)
        x = system.x0 if system.x0 is not None else np.array([0.3, 0.2, 0.1])
        assert np.array_equal(again.field(x), system.field(x))
