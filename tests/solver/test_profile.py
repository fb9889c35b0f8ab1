"""The cycle profiler counts every kernel call of a run and leaves the time loop as it found it; the throughput
module's traffic model and triad loop give the figures the benchmark prints."""
import numpy as np
import pytest

from ribwork.solver import time_loop
from ribwork.solver.profile import cycle_profile
from ribwork.solver.throughput import memory_bandwidth, model, traffic_per_element_cycle


def test_profile_counts_the_kernel_calls_of_each_cycle_and_restores_the_loop():
    m = model("mixed", 700)
    kernels_before, forces_before = time_loop.kernels, time_loop.Simulation._forces
    table, summary = cycle_profile(m, end_time=0.05, threads=1)
    calls = table.set_index("name").calls
    cycles = summary["cycles"]
    assert cycles > 10
    # forces: twice before the first step (time-step estimate, then with joints and body loads), then once a cycle
    assert calls["hex8_forces"] == cycles + 2
    assert calls["shell_bt_forces"] == cycles + 2
    assert calls["Simulation._forces"] == cycles + 2
    # translations and rotations each get a velocity update per cycle, plus the one at the last (output) time
    assert calls["update_velocity"] == 2 * (cycles + 1)
    assert (table.us_per_cycle >= 0).all() and table.percent.max() <= 100.0 + 1e-9
    assert time_loop.kernels is kernels_before and time_loop.Simulation._forces is forces_before


def test_traffic_model_adds_element_and_node_bytes():
    one_hex = traffic_per_element_cycle(1, 0, 0)
    one_shell = traffic_per_element_cycle(0, 1, 0, shell_points=3)
    node = traffic_per_element_cycle(1, 0, 1) - one_hex
    node_with_shells = traffic_per_element_cycle(0, 1, 1) - one_shell
    assert one_hex > 0 and one_shell > 0 and node > 0
    # with shells the nodes also carry the shells' own nodal sums, read, cleared and added once
    assert node_with_shells > node
    # per element-cycle: the mean over elements, the nodes' share spread over them
    mixed = traffic_per_element_cycle(3, 1, 2, shell_points=3)
    assert mixed == pytest.approx((3 * one_hex + one_shell + 2 * node_with_shells) / 4)
    # every extra layer through the shell thickness adds its state
    assert traffic_per_element_cycle(0, 1, 0, shell_points=5) > one_shell
    # on more threads the rows the scatter buffers are written, read back and cleared: more traffic, and a shell's
    # row (forces and moments) more than a hexahedron's
    hex_buffered = traffic_per_element_cycle(1, 0, 0, buffered_rows=(1, 0)) - one_hex
    shell_buffered = traffic_per_element_cycle(0, 1, 0, buffered_rows=(0, 1)) - one_shell
    assert 0 < hex_buffered < shell_buffered


def test_triad_bandwidth_is_positive_and_checked():
    result = memory_bandwidth(1, n=200_000, repeats=2)
    assert result["gigabytes_per_second"] > 0 and np.isfinite(result["seconds"])
