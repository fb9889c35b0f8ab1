"""One run of a rib-ring deck (:mod:`ribwork.models.rib_ring`) and what the study needs from it.

* ``curve.csv``: time_ms, displacement_mm (the loader's travel, from the rigid-body output), force_kN (the
  resultant of the two plates' contact forces: the L-shaped loader moves as one body), and its components;
* ``energies.csv``: the glstat energies, the balance error (total - initial - external work, divided by the
  largest external work) and kinetic / internal energy;
* ``summary.csv``: one row: cycles, wall and CPU time, the final force (the mean resultant over the last
  ``final_window`` mm of the travel: the penalty contact's force chatters from sample to sample), the largest
  balance error, the kinetic / internal energy (its largest after the ramp, and the travel from which it stays
  under ``kinetic_limit``: the run is quasi-static when that comes before the final window; see
  :mod:`ribwork.models.quasi_static`), whether the run passed (stable, energy balance within
  ``energy_tolerance``); a run that goes unstable or misses the balance is written with ``failed`` true (its
  status names what the solver reported or the balance it missed), not raised, so the study marks it instead of
  using it;
* ``shapes.png``: the deformed ring at the states nearest 0, half and all of the travel, seen from above and
  from the side (the solver's VTU states, ``snapshots`` of them over the run).

Units: mm, ms, kg, kN, GPa.
"""
from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.atomic import atomic_path, write_csv
from ribwork.errors import SimulationError
from ribwork.models.rib_ring import LOADER_PIDS, loader_motion, parse_case
from ribwork.models.quasi_static import kinetic_evidence, quasi_static_where_read
from ribwork.models.settings import ModelSettings
from ribwork.models.smoke import energy_balance

log = logging.getLogger(__name__)


def loader_curve(rbdout: pd.DataFrame) -> pd.DataFrame:
    """Loader travel (posterior, mm) and the resultant force on the two plates (kN) per rbdout sample."""
    plates = [rbdout[rbdout["body"] == pid].sort_values("time").reset_index(drop=True) for pid in LOADER_PIDS]
    if any(p.empty for p in plates):
        raise SimulationError(f"rbdout: no rows of the loader plates {LOADER_PIDS}; the deck is not a rib-ring deck")
    n = min(len(p) for p in plates)
    force = sum(p[["x_force", "y_force", "z_force"]].to_numpy(float)[:n] for p in plates)
    return pd.DataFrame({"time_ms": plates[0]["time"].to_numpy(float)[:n],
                         "displacement_mm": -plates[0]["y_disp"].to_numpy(float)[:n],
                         "force_kN": np.linalg.norm(force, axis=1), "force_x_kN": force[:, 0],
                         "force_y_kN": force[:, 1], "force_z_kN": force[:, 2]})


def shapes_figure(run_dir, displacement: float, curve: pd.DataFrame, png, title: str) -> list[float]:
    """The deformed ring at the VTU states nearest 0, half and all of ``displacement`` (top and side views);
    returns the travel (mm) of the states drawn."""
    import matplotlib.pyplot as plt
    import meshio
    from matplotlib.collections import PolyCollection

    run_dir = Path(run_dir)
    states = sorted(run_dir.glob("d3plot_*.vtu"))
    if not states:
        raise SimulationError(f"{run_dir}: no VTU states (d3plot_*.vtu); the run wrote no deformed shapes")
    times = _state_times(run_dir, len(states))
    travel = np.interp(times, curve["time_ms"], curve["displacement_mm"])
    picks = sorted({int(np.argmin(np.abs(travel - target))) for target in (0.0, 0.5 * displacement, displacement)})
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4))
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(picks)))
    for colour, k in zip(colours, picks):
        mesh = meshio.read(states[k])
        quads = [c.data for c in mesh.cells if c.type == "quad"]
        if not quads:
            continue
        faces = mesh.points[np.concatenate(quads)]
        for ax, (a, b) in zip(axes, ((0, 1), (1, 2))):
            ax.add_collection(PolyCollection(faces[:, :, [a, b]], facecolor="none", edgecolor=colour, linewidth=0.25,
                                             label=f"{travel[k]:.1f} mm"))
    for ax, (xl, yl), view in zip(axes, (("x (mm, left-right)", "y (mm, anterior)"),
                                         ("y (mm, anterior)", "z (mm, superior)")), ("from above", "from the left")):
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(view)
    handles = [plt.Line2D([], [], color=c) for c in colours]
    axes[0].legend(handles, [f"loader {travel[k]:.1f} mm" for k in picks], loc="lower left", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)
    return [float(travel[k]) for k in picks]


def _state_times(run_dir: Path, n: int) -> np.ndarray:
    import xml.etree.ElementTree as ET

    pvd = run_dir / "d3plot.pvd"
    if pvd.exists():
        found = [float(e.get("timestep")) for e in ET.parse(pvd).getroot().iter("DataSet")]
        if len(found) == n:
            return np.array(found)
    raise SimulationError(f"{pvd}: missing or not matching the {n} VTU states; rerun the case")


def run_rib_ring(ring_deck, level, case, curve_csv, energies_csv, summary_csv, shapes_png,
                 settings: dict | ModelSettings | None = None, threads: int = 1, samples_csv=None) -> dict:
    """Run the rib-ring deck (level ``level``, case ``case``) into the folder of ``curve_csv`` (solver files in
    ``run/``) and write the four outputs (see the module). ``samples_csv``: the global study's samples (the factors
    of its ``morris_NNN`` cases, recorded in the summary). Returns the summary row."""
    settings = ModelSettings.from_config(settings)
    ring = settings.rib_ring
    from ribwork.solver.deck import read_deck
    from ribwork.solver.run import Simulation

    factors = parse_case(case, settings, samples_csv)
    motion = loader_motion(settings, factors["time_scale"])
    out_dir = Path(curve_csv).parent
    model = read_deck(ring_deck)
    sim = Simulation(model, threads=threads)
    error = None
    start, cpu = time.perf_counter(), time.process_time()
    try:
        result = sim.run(out_dir / "run", progress=False)
    except SimulationError as exc:
        error = exc
        result = sim.summary
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    curve = loader_curve(pd.read_csv(out_dir / "run" / "rbdout.csv"))
    write_csv(curve_csv, curve)
    energies = energy_balance(pd.read_csv(out_dir / "run" / "glstat.csv"))
    energies["kinetic_over_internal"] = np.where(energies["internal"] > 0, energies["kinetic"] / np.where(
        energies["internal"] > 0, energies["internal"], 1.0), np.nan)
    write_csv(energies_csv, energies)
    worst = float(np.max(np.abs(energies["balance_error"]))) if len(energies) else math.nan
    last = curve["displacement_mm"] >= curve["displacement_mm"].iloc[-1] - ring.final_window
    kinetic = kinetic_evidence(energies["time"], energies["kinetic"], energies["internal"], curve["time_ms"],
                               curve["displacement_mm"], motion["ramp_time"], ring.kinetic_limit)
    drawn = shapes_figure(out_dir / "run", ring.displacement, curve, shapes_png,
                          f"rib ring {int(level)}, {case.replace('_', ' ')}: deformed shape")
    balanced = bool(worst <= ring.energy_tolerance)
    status = str(result.get("status", "")) if error is None else str(error)
    if error is None and not balanced:
        status = (f"energy balance error {100 * worst:.3g} % of the external work, past the tolerance "
                  f"{100 * ring.energy_tolerance:g} % ({status})")
    row = {"level": int(level), "case": case, **factors, "end_time_ms": float(model.control(
        "CONTROL_TERMINATION")["endtim"]), "simulated_ms": float(result["time"]), "cycles": int(result["cycles"]),
           "wall_seconds": wall, "cpu_seconds": cpu,
           "element_cycles_per_second": float(result["element_cycles_per_second"]),
           "elements": len(model.solid_id) + len(model.shell_id), "added_mass_kg": float(sim.added_mass),
           "final_displacement_mm": float(curve["displacement_mm"].iloc[-1]),
           "final_force_kN": float(curve.loc[last, "force_kN"].mean()), "final_window_mm": ring.final_window,
           "peak_force_kN": float(curve["force_kN"].max()),
           "max_balance_error": worst, "energy_tolerance": ring.energy_tolerance,
           "max_kinetic_over_internal": kinetic["kinetic_ratio_max"], "final_kinetic_over_internal": float(
               energies["kinetic_over_internal"].iloc[-1]) if len(energies) else math.nan,
           "kinetic_limit": ring.kinetic_limit, "quasi_static_from_mm": kinetic["quasi_static_from_mm"],
           "quasi_static": quasi_static_where_read(kinetic["quasi_static_from_mm"],
                                                   float(curve.loc[last, "displacement_mm"].min())),
           "balanced": balanced, "stable": error is None,
           "failed": (error is not None) or not balanced, "shape_states_mm": " ".join(f"{d:.2f}" for d in drawn),
           "threads": threads, "status": status}
    write_csv(summary_csv, pd.DataFrame([row]))
    if row["failed"]:
        # written, not raised: the sensitivity table marks the case failed instead of using a broken force
        log.warning("rib ring level %s case %s failed: %s; energy balance error %.3g %%", level, case, row["status"],
                    100 * worst)
    log.info("rib ring run: %s", row)
    return row
