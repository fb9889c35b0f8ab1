"""Element-cycles per second of the time loop on three standard models (used by
``benchmarks/solver_throughput.py`` and by the verification suite's throughput table).

An element-cycle is one element processed in one time step, with everything else the step does
(nodal updates, boundary conditions, energy sums) included, so the figure is comparable with
LS-DYNA's "time per zone cycle" and with OpenRadioss' elapsed time per element-cycle. The first
cycles (compilation, thread start-up) are excluded by a warm-up run.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

from ribwork.solver import examples as ex
from ribwork.solver.run import Simulation

MODELS = ("hex_block", "shell_plate", "mixed")


def _box_model(m, top, lx, ly):
    """Bottom face fixed, top face pulled slowly in z: every element deforms (elastic, bone-like)."""
    ex.add_spc6(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 2] == 0)), (1, 1, 1, 1, 1, 1))
    ex.add_node_set(m, 2, ex.nodes_where(m, top))
    ex.add_motion(m, 2, 3, ex.add_curve(m, 1, [0.0, 1e3], [0.1, 0.1]))
    ex.add_controls(m, 1.0e3)
    return m


def model(name: str, n_elements: int = 50_000):
    """One benchmark model of about ``n_elements`` elements:

    * ``hex_block``: a cube-ish block of hexahedra (FB stiffness hourglass), bottom fixed, top pulled;
    * ``shell_plate``: a square plate of BT shells (NIP 3), clamped along one edge, the opposite edge pulled
      out of plane;
    * ``mixed``: a hexahedron slab with BT shells on its top and bottom faces sharing its nodes
      (the layout of a rib: trabecular core, cortical shell), about 70 % hexahedra.
    """
    mat = ex.elastic(1, 2.0e-6, 10.0, 0.3)
    if name == "hex_block":
        nz = 20
        nx = int(round(np.sqrt(n_elements / nz)))
        m = ex.hex_block(nx, nx, nz, float(nx), float(nx), float(nz))
        ex.add_part(m, 1, mat, ihq=5)
        return _box_model(m, m.node_xyz[:, 2] == nz, nx, nx)
    if name == "shell_plate":
        n = int(round(np.sqrt(n_elements)))
        m = ex.shell_plate(n, n, float(n), float(n))
        ex.add_shell_part(m, 1, mat, 0.5, nip=3)
        ex.add_spc6(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1, 1, 1, 1))
        ex.add_node_set(m, 2, ex.nodes_where(m, m.node_xyz[:, 0] == n))
        ex.add_motion(m, 2, 3, ex.add_curve(m, 1, [0.0, 1e3], [0.1, 0.1]))
        ex.add_controls(m, 1.0e3)
        return m
    if name == "mixed":
        nz = 5
        nx = int(round(np.sqrt(n_elements / 7.0)))  # nx*ny*nz hexes + 2*nx*ny shells with ny = nx
        m = ex.hex_block(nx, nx, nz, float(nx), float(nx), float(nz))
        ex.add_part(m, 1, mat, ihq=5)
        skin = ex.shell_plate(nx, nx, float(nx), float(nx), pid=2)
        # map the plate's nodes onto the block's bottom (z = 0) and top (z = nz) nodes
        idx = np.arange(m.n_nodes).reshape(nx + 1, nx + 1, nz + 1) + 1
        bottom, top = idx[:, :, 0].ravel(), idx[:, :, nz].ravel()
        conn = skin.shell_nodes - 1
        m.shell_nodes = np.concatenate([bottom[conn][:, ::-1], top[conn]])
        m.shell_id = np.arange(1, 2 * len(conn) + 1, dtype=np.int64) + len(m.solid_id)
        m.shell_part = np.full(2 * len(conn), 2, np.int64)
        m.shell_thickness = np.full((2 * len(conn), 4), np.nan)
        m.shell_has_thickness = np.zeros(2 * len(conn), bool)
        ex.add_shell_part(m, 2, ex.elastic(2, 2.0e-6, 15.0, 0.3), 0.5, nip=3)
        return _box_model(m, m.node_xyz[:, 2] == nz, nx, nx)
    raise ValueError(f"unknown benchmark model {name!r}; choose from {MODELS}")


def measure(name: str, n_elements: int = 50_000, threads: int = 1, cycles: int = 200, warmup: int = 20) -> dict:
    """Run ``cycles`` steps of ``model(name, n_elements)`` on ``threads`` threads; return the throughput."""
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    m = model(name, n_elements)
    sim = Simulation(m, threads=threads)
    sim.end_cycle = warmup
    sim.run(None, progress=False)
    sim = Simulation(m, threads=threads)
    sim.end_cycle = cycles
    t0 = time.perf_counter()
    sim.run(None, progress=False)
    wall = time.perf_counter() - t0
    n_el = len(m.solid_id) + len(m.shell_id)
    rate = n_el * cycles / wall
    split = sim._split_layouts.get(numba.get_num_threads())
    return {"model": name, "hexahedra": len(m.solid_id), "shells": len(m.shell_id), "threads": threads,
            "buffered_hex_rows": 0 if split is None else split.hex.rows,
            "buffered_shell_rows": 0 if split is None else split.shell.rows,
            "cycles": cycles, "wall_seconds": wall, "element_cycles_per_second": rate,
            "microseconds_per_element_cycle": 1e6 / rate, "per_core_element_cycles_per_second": rate / threads}


@numba.njit(cache=True, parallel=True)
def _control_kernel(a, out):
    for i in numba.prange(a.shape[0]):
        acc = 0.0
        for k in range(100):
            acc += np.sin(a[i] + k)
        out[i] = acc


def control(threads: int, n: int = 200_000) -> dict:
    """A trivially parallel loop (no memory traffic, no synchronisation inside): its speed-up shows how many
    cores the machine really gave the run, so a poor solver speed-up can be told apart from a busy machine."""
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    a, out = np.linspace(0, 1, n), np.zeros(n)
    _control_kernel(a, out)
    t0 = time.perf_counter()
    for _ in range(5):
        _control_kernel(a, out)
    wall = time.perf_counter() - t0
    return {"model": "control_parallel_loop", "hexahedra": 0, "shells": 0, "threads": threads,
            "buffered_hex_rows": 0, "buffered_shell_rows": 0, "cycles": 5,
            "wall_seconds": wall, "element_cycles_per_second": 5 * n / wall,
            "microseconds_per_element_cycle": 1e6 * wall / (5 * n),
            "per_core_element_cycles_per_second": 5 * n / wall / threads}


def throughput_table(n_elements: int = 50_000, threads=(1, 2), cycles: int = 200, repeats: int = 1):
    """All models at each thread count, with the speed-up over one thread (a pandas DataFrame), and the
    control loop (:func:`control`) measured alongside.

    ``repeats`` > 1 measures every (model, threads) that many times, the thread counts taking turns, and keeps the
    fastest run (as ``timeit`` does): on a machine shared with other jobs a single run is often slowed by them, and
    interleaving keeps a burst of other work from falling on one thread count only."""
    import pandas as pd

    def best(runs):
        return max(runs, key=lambda r: r["element_cycles_per_second"])

    rows = []
    for name in list(MODELS) + [None]:
        runs = {t: [] for t in threads}
        for _ in range(max(1, int(repeats))):
            for t in threads:
                runs[t].append(control(t) if name is None else measure(name, n_elements, t, cycles))
        rows += [best(runs[t]) for t in threads]
    table = pd.DataFrame(rows)
    base = table[table.threads == 1].set_index("model").element_cycles_per_second
    table["speedup"] = table.element_cycles_per_second / table.model.map(base)
    return table


@numba.njit(cache=True, parallel=True)
def _triad(a, b, c, scalar):
    for i in numba.prange(a.shape[0]):
        a[i] = b[i] + scalar * c[i]


def memory_bandwidth(threads: int, n: int = 20_000_000, repeats: int = 5) -> dict:
    """Main-memory bandwidth of the STREAM triad a = b + s c on ``threads`` threads: three arrays of ``n`` doubles
    (160 MB each at the default, far beyond any cache), 24 bytes counted per element as STREAM does (the
    write-allocate read of ``a`` not counted); the fastest of ``repeats`` passes (GB/s = 1e9 bytes/s)."""
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    _triad(a, b, c, 3.0)
    best = math.inf
    for _ in range(max(1, int(repeats))):
        t0 = time.perf_counter()
        _triad(a, b, c, 3.0)
        best = min(best, time.perf_counter() - t0)
    if not np.all(a == 7.0):
        raise RuntimeError("the triad loop computed a wrong result")
    return {"threads": threads, "gigabytes_per_second": 24.0 * n / best / 1e9, "seconds": best}


# Bytes the time loop moves between memory and processor per element or node and cycle, if every array is
# streamed once per kernel that touches it (read, and written back where the kernel writes it) and a node's
# coordinates and velocities stay in cache while its elements are processed: a lower bound on the traffic of
# ribwork's kernels, counted from their argument lists (8-byte floats and indices, 1-byte flags).
_HEX_BYTES = (8 * 8  # connectivity
              + 5 * 8 + 1  # material row, density, wave speed, hourglass type and coefficient; eroded flag
              + 2 * 8 * (6 + 6 + 2 + 12 + 2)  # stress, back stress, plastic strain and rate, hourglass forces,
              #                                 internal and hourglass energy: read and written
              + 8 * 2)  # stable step and volume: written
_SHELL_BYTES_BASE = (4 * 8 + 9 * 8 + 1  # connectivity; material row, density, wave speed, thickness, NIP, rule,
                     #                    shear factor, hourglass coefficient; eroded flag
                     + 2 * 8 * (5 + 2)  # hourglass resultants, internal and hourglass energy: read and written
                     + 8 * 1)  # stable step: written
_SHELL_BYTES_PER_POINT = 2 * 8 * (6 + 6 + 2)  # stress, back stress, plastic strain and rate per layer
_NODE_BYTES = (8 * 9  # coordinates, velocities, angular velocities read by the element kernels
               + 2 * (8 * (3 + 3 + 1 + 1) + 3 + 8 * 9)  # velocity update (translations, rotations): forces,
               #        loads, inverse mass, damping, fixed flags read; velocity, previous velocity, acceleration
               #        read and written
               + 2 * 8 * (3 + 3 + 1 + 3)  # kinetic energy and external work (translations, rotations)
               + 8 * (3 + 3 + 3)  # move: coordinates read and written, velocities read
               + 8 * 6)  # gathered forces and moments written
# the elements add their forces to the nodes as they go (nodal rows in cache with the coordinates): the nodal forces
# cleared, and with shells their nodal sums read and cleared and the forces read again when the sums are added
_NODE_SCATTER_BYTES = 8 * 3
_NODE_SHELL_SCATTER_BYTES = 8 * (6 + 6 + 3)
# on more threads, per buffered (element, node) row of ribwork.solver.integrate.split_scatter: its index read by the
# kernel, the row written there, then read, cleared and added by add_split
_BUFFERED_ROW_BYTES = {3: 8 + 3 * 8 * 3, 6: 8 + 3 * 8 * 6}


def traffic_per_element_cycle(n_hexahedra: int, n_shells: int, n_nodes: int, shell_points: int = 3,
                              buffered_rows: tuple[int, int] = (0, 0)) -> float:
    """Estimated bytes moved per element-cycle by the time loop on a model of that size (see the table above), with
    ``buffered_rows`` the hexahedron and shell rows the threads' scatter buffers (0 on one thread): the speed at which
    the loop would be bound by memory bandwidth alone is bandwidth / this."""
    n_el = max(n_hexahedra + n_shells, 1)
    hex_bytes, shell_bytes = _HEX_BYTES, _SHELL_BYTES_BASE + shell_points * _SHELL_BYTES_PER_POINT
    node_bytes = _NODE_BYTES + _NODE_SCATTER_BYTES + (_NODE_SHELL_SCATTER_BYTES if n_shells else 0)
    buffered = buffered_rows[0] * _BUFFERED_ROW_BYTES[3] + buffered_rows[1] * _BUFFERED_ROW_BYTES[6]
    total = n_hexahedra * hex_bytes + n_shells * shell_bytes + n_nodes * node_bytes + buffered
    return total / n_el
