"""The time loop on more threads: the same bits as on one thread."""
import numba
import numpy as np
import pytest

from ribwork.solver.run import Simulation
from ribwork.solver.throughput import model

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                reason="numba has one thread here (NUMBA_NUM_THREADS=1): nothing to compare")


def _state_after(m, threads, cycles):
    sim = Simulation(m, threads=threads)
    sim.end_cycle = cycles
    sim.run(None, progress=False)
    return sim, {name: getattr(sim, name).copy() for name in ("x", "v", "omega", "fint", "mom", "sig", "ssig", "eint",
                                                              "seint")}


@pytest.mark.parametrize("name", ["mixed", "shell_plate"])
def test_two_threads_run_to_the_bits_of_one(name):
    # a model large enough for the parallel kernels; on two threads each takes one range of elements and buffers
    # what it adds to the nodes the other range reaches first, so every nodal sum keeps the one-thread order
    threads_before = numba.get_num_threads()
    m = model(name, 6000)
    try:
        _, one = _state_after(m, 1, 40)
        sim, two = _state_after(m, 2, 40)
    finally:
        numba.set_num_threads(threads_before)
    layout = sim._split_layouts[2]
    assert layout.hex.rows + layout.shell.rows > 0  # the ranges do share nodes: the buffers were used
    assert np.abs(one["fint"]).max() > 0.0
    for key in one:
        assert two[key].tobytes() == one[key].tobytes(), key
