"""Where a time step goes: processor time per kernel and per time-loop method over a run of a deck.

:func:`cycle_profile` wraps every kernel the time loop calls (the element and nodal kernels, rigid bodies, joints,
walls, ties, prescribed motions, mass scaling) and the Python-level methods of one step in timers, runs the model,
and returns the time per cycle of each. Times are the process's CPU time (``time.process_time``), not wall time,
so that other jobs on a shared machine inflate them less (at one thread the two agree on an idle machine; with
more threads CPU time adds up the threads). A kernel's time includes the microsecond or so a call from Python costs;
what the table does not list (the loop's own Python statements) is the difference between the total and the sum
of the top-level entries. Used by ``benchmarks/solver_profile.py``; not part of a normal run.
"""
from __future__ import annotations

import time
import types
from contextlib import contextmanager

import pandas as pd

from ribwork.solver import time_loop
from ribwork.solver.materials import P_SIGY

# module-level kernels of ribwork.solver.time_loop called once or more per step
_LOOP_FUNCTIONS = ("rigid_step", "joint_forces", "joint_stiffness_moments", "rigid_walls", "body_loads",
                   "tie_forces", "tie_velocities", "tie_mass", "contact_forces")
_INTEGRATE_FUNCTIONS = ("apply_prescribed", "mass_scale_cycle", "curve_value")
# time-loop methods that group kernels (their time includes the kernels they call)
_METHODS = ("_forces", "_check_elements", "_erosion", "_mass_scale_cycle", "_min_step", "_outputs",
            "_rigid_motion", "_contact")


@contextmanager
def _timed(totals: dict, calls: dict, clock=time.process_time):
    """Replace the time loop's kernels and methods by timed wrappers (reading ``clock``) for the duration of the
    block."""
    def wrap(name, fn):
        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                totals[name] = totals.get(name, 0.0) + clock() - t0
                calls[name] = calls.get(name, 0) + 1
        return timed

    saved_functions = {n: getattr(time_loop, n) for n in _LOOP_FUNCTIONS}
    saved_ig, saved_kernels = time_loop.ig, time_loop.kernels
    saved_methods = {n: getattr(time_loop.Simulation, n) for n in _METHODS}
    try:
        for n, fn in saved_functions.items():
            setattr(time_loop, n, wrap(n, fn))
        ig = types.SimpleNamespace(**{n: getattr(saved_ig, n) for n in dir(saved_ig) if not n.startswith("__")})
        for n in _INTEGRATE_FUNCTIONS:
            setattr(ig, n, wrap(n, getattr(saved_ig, n)))
        time_loop.ig = ig
        time_loop.kernels = lambda *args: types.SimpleNamespace(
            **{n: wrap(n, k) if callable(k) else k for n, k in vars(saved_kernels(*args)).items()})
        for n, fn in saved_methods.items():
            setattr(time_loop.Simulation, n, wrap("Simulation." + n, fn))
        yield
    finally:
        for n, fn in saved_functions.items():
            setattr(time_loop, n, fn)
        time_loop.ig, time_loop.kernels = saved_ig, saved_kernels
        for n, fn in saved_methods.items():
            setattr(time_loop.Simulation, n, fn)


def cycle_profile(model, end_time: float, threads: int = 1, out_dir=None,
                  yield_scale: float = 1.0, wall: bool = False) -> tuple[pd.DataFrame, dict]:
    """Run ``model`` to ``end_time`` (ms) on ``threads`` threads with every kernel timed.

    ``yield_scale`` multiplies every material's yield stress (SIGY) in the profiled run: a small factor (1e-5)
    makes the plastic points the rule instead of the exception, to show what the plastic update costs.

    Returns (table, summary): one row per timed kernel or method with ``calls``, ``us_per_cycle`` (CPU) and
    ``percent`` of the run's CPU time, sorted by time; the run's summary (:meth:`Simulation.run`) with
    ``cpu_seconds`` added. A short run of the same model first compiles everything, so compilation is not in the
    table. ``wall``: wall-clock timers instead of CPU time (on more threads CPU time adds up the threads)."""
    warm = time_loop.Simulation(model, threads=threads)
    warm.mat_p[:, P_SIGY] *= yield_scale
    warm.end_cycle = 5
    warm.run(None, progress=False, end_time=end_time, vtu=False)
    totals: dict = {}
    calls: dict = {}
    clock = time.perf_counter if wall else time.process_time
    with _timed(totals, calls, clock):
        sim = time_loop.Simulation(model, threads=threads)
        sim.mat_p[:, P_SIGY] *= yield_scale
        cpu0 = clock()
        summary = sim.run(out_dir, progress=False, end_time=end_time, vtu=False)
        summary["cpu_seconds"] = clock() - cpu0
    cycles = max(summary["cycles"], 1)
    table = pd.DataFrame({"name": list(totals), "calls": [calls[n] for n in totals],
                          "us_per_cycle": [1e6 * totals[n] / cycles for n in totals],
                          "percent": [100.0 * totals[n] / summary["cpu_seconds"] for n in totals]})
    return table.sort_values("us_per_cycle", ascending=False, ignore_index=True), summary
