"""One run of a rib-segment deck (:mod:`ribwork.models.rib_segment`) and what the rating needs from it.

* the run lasts until the end-to-end displacement D reaches the level's corridor end (the characteristic
  average's last point) times ``1 + displacement_margin``, or ``max_displacement`` on a level without corridor;
  fracture does not stop it (the curve after the first eroded element is kept, flagged by the fracture row);
* ``curve.csv``: time_ms, displacement_mm = D(t), the change of the distance between the two pins (the
  posterior pin is fixed, the anterior one moves with its bracket: D follows from the bracket's travel along d,
  read from the rigid-body output), force_kN = the resultant force on the posterior bracket (the reaction that
  holds it), each component filtered with the SAE J211 CFC ``cfc`` phaseless filter before the resultant is
  taken; also the unfiltered resultant and the actuator travel;
* ``energies.csv``: the glstat energies and the balance error (total - initial - external work, divided by the
  largest external work); a run whose largest |error| passes ``energy_tolerance`` is marked failed;
* ``fracture.csv``: the first eroded element (time, D, F, element id, part, its (s, t) in the rib's
  coordinates: a shell's the circular mean of its nodes', a hexahedron's its nearest cortical node's);
* ``summary.csv``: cycles, wall time, element-cycles per second, the rib's mass and the mass scaling added.

Units: mm, ms, kg, kN, GPa.
"""
from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.atomic import write_csv
from ribwork.errors import RibworkInputError, SimulationError
from ribwork.models.rib_segment import (ANTERIOR_BRACKET_PID, BRACKET_MATERIAL, POSTERIOR_BRACKET_PID,
                                        end_to_end_change, run_end_time)
from ribwork.models.quasi_static import kinetic_evidence, loading_branch
from ribwork.models.settings import ModelSettings
from ribwork.models.smoke import energy_balance

log = logging.getLogger(__name__)

def cfc_filter(signal, dt_ms: float, cfc: float) -> np.ndarray:
    """SAE J211-1 (appendix C) phaseless 4-pole Butterworth filter of channel class ``cfc`` (Hz) applied to a
    signal sampled every ``dt_ms`` ms: the 2-pole difference equation forward, then backward."""
    from scipy.signal import lfilter

    x = np.asarray(signal, float)
    if x.size < 3:
        return x.copy()
    period = dt_ms * 1e-3
    wd = 2.0 * math.pi * cfc * 2.0775
    wa = math.sin(wd * period / 2.0) / math.cos(wd * period / 2.0)
    den = 1.0 + math.sqrt(2.0) * wa + wa * wa
    a0 = wa * wa / den
    b1 = -2.0 * (wa * wa - 1.0) / den
    b2 = (-1.0 + math.sqrt(2.0) * wa - wa * wa) / den
    num, rec = [a0, 2.0 * a0, a0], [1.0, -b1, -b2]
    # start from the first (last) value so the filter does not ring up from zero
    forward = lfilter(num, rec, x - x[0]) + x[0]
    backward = lfilter(num, rec, forward[::-1] - forward[-1]) + forward[-1]
    return backward[::-1]


def corridor_end(corridor_csv) -> float | None:
    """Last displacement (mm) of the corridor's characteristic average; None when there is no corridor file."""
    if corridor_csv is None or not Path(corridor_csv).exists():
        return None
    from ribwork.experiments.corridors import corridor_from_table

    corridor = corridor_from_table(pd.read_csv(corridor_csv), str(corridor_csv))
    return float(corridor.displacement[-1]) if corridor.displacement.size else float(corridor.upper[-1, 0])


def _element_st(element: int, part: int, model, coords: pd.DataFrame) -> tuple[float, float]:
    """(s, t) of an element: a shell's the circular mean of its nodes' (t wraps at 1); a hexahedron's its nearest
    cortical node's."""
    if element in set(model.shell_id.tolist()):
        nodes = np.unique(model.shell_nodes[np.flatnonzero(model.shell_id == element)[0]])
        rows = coords.loc[nodes]
    else:
        nodes = model.solid_nodes[np.flatnonzero(model.solid_id == element)[0]]
        centre = model.node_xyz[model.node_index(nodes)].mean(axis=0)
        known = coords.index.to_numpy()
        xyz = model.node_xyz[model.node_index(known)]
        rows = coords.loc[[known[int(np.argmin(np.linalg.norm(xyz - centre, axis=1)))]]]
    angle = 2.0 * np.pi * rows["t"].to_numpy(float)
    t = float(np.arctan2(np.sin(angle).mean(), np.cos(angle).mean()) / (2.0 * np.pi)) % 1.0
    return float(rows["s"].mean()), t


KINETIC_LIMIT = 0.05  # a quasi-static run's specimen kinetic energy stays under this fraction of its internal energy


def specimen_kinetic(energies: pd.DataFrame, rb: pd.DataFrame, seg) -> np.ndarray:
    """The kinetic energy of the rib (its two pots included) at each energy sample: the model's less the two steel
    brackets' (rigid cubes of edge ``bracket_size``; the anterior one is the fixture's driven piston, not the
    specimen)."""
    bracket_mass = BRACKET_MATERIAL["ro"] * seg.bracket_size ** 3
    t = energies["time"].to_numpy(float)
    fixture = np.zeros_like(t)
    for body in (POSTERIOR_BRACKET_PID, ANTERIOR_BRACKET_PID):
        rows = rb[rb["body"] == body].sort_values("time")
        speed2 = (rows[["x_vel", "y_vel", "z_vel"]].to_numpy(float) ** 2).sum(axis=1)
        fixture += 0.5 * bracket_mass * np.interp(t, rows["time"].to_numpy(float), speed2)
    return np.maximum(energies["kinetic"].to_numpy(float) - fixture, 0.0)


def quasi_static_evidence(energies: pd.DataFrame, curve: pd.DataFrame, ramp_time: float) -> dict:
    """How quasi-static a run was (:func:`ribwork.models.quasi_static.kinetic_evidence` on the specimen's kinetic
    energy): the ratio after the ramp (largest, and at the end) and the end-to-end displacement from which it stays
    under ``KINETIC_LIMIT``; the halved-scaling rerun is the evidence for the force."""
    return kinetic_evidence(energies["time"], energies["specimen_kinetic"], energies["internal"], curve["time_ms"],
                            curve["displacement_mm"], ramp_time, KINETIC_LIMIT)


def postprocess(run_dir, frame: dict, model, coords: pd.DataFrame, seg, curve_csv, energies_csv,
                fracture_csv) -> dict:
    """Curve, energies and fracture of a finished (or stopped) run in ``run_dir``."""
    run_dir = Path(run_dir)
    rb = pd.read_csv(run_dir / "rbdout.csv")
    post = rb[rb["body"] == POSTERIOR_BRACKET_PID].sort_values("time")
    ant = rb[rb["body"] == ANTERIOR_BRACKET_PID].sort_values("time")
    if post.empty or ant.empty:
        raise RibworkInputError(f"{run_dir / 'rbdout.csv'}: no rows of bracket bodies {POSTERIOR_BRACKET_PID} / "
                                f"{ANTERIOR_BRACKET_PID}; the deck is not a rib-segment deck")
    t = post["time"].to_numpy(float)
    travel = np.interp(t, ant["time"].to_numpy(float), ant["z_disp"].to_numpy(float))
    dt = float(np.median(np.diff(t))) if len(t) > 2 else seg.output_interval
    components = post[["x_force", "y_force", "z_force"]].to_numpy(float)
    filtered = np.column_stack([cfc_filter(components[:, k], dt, seg.cfc) for k in range(3)])
    curve = pd.DataFrame({"time_ms": t,
                          "displacement_mm": end_to_end_change(travel, frame["delta_mm"], frame["ap_distance_mm"]),
                          "force_kN": np.linalg.norm(filtered, axis=1),
                          "force_unfiltered_kN": np.linalg.norm(components, axis=1), "actuator_mm": travel})
    write_csv(curve_csv, curve)
    energies = energy_balance(pd.read_csv(run_dir / "glstat.csv"))
    energies["specimen_kinetic"] = specimen_kinetic(energies, rb, seg)
    write_csv(energies_csv, energies)
    quasi_static = quasi_static_evidence(energies, curve, float(frame["ramp_time_ms"]))
    eroded = pd.read_csv(run_dir / "eroded.csv")
    if len(eroded):
        first = eroded.sort_values("time").iloc[0]
        s, tt = _element_st(int(first["element"]), int(first["part"]), model, coords)
        tf = float(first["time"])
        fracture = {"fractured": True, "time_ms": tf, "displacement_mm": float(np.interp(tf, t, curve.displacement_mm)),
                    "force_kN": float(np.interp(tf, t, curve.force_kN)), "element": int(first["element"]),
                    "part": int(first["part"]), "s": s, "t": tt, "eroded_elements": len(eroded)}
    else:
        fracture = {"fractured": False, "time_ms": np.nan, "displacement_mm": np.nan, "force_kN": np.nan,
                    "element": -1, "part": -1, "s": np.nan, "t": np.nan, "eroded_elements": 0}
    write_csv(fracture_csv, pd.DataFrame([fracture]))
    worst = float(np.max(np.abs(energies["balance_error"]))) if len(energies) else math.nan
    return {**quasi_static, "max_balance_error": worst, "added_mass_kg": float(energies["added_mass"].max()) if len(energies) else 0.0,
            "fractured": fracture["fractured"], "final_displacement_mm": float(curve.displacement_mm.iloc[-1]),
            "peak_force_kN": float(curve.force_kN.max())}


def run_rib_segment(segment_deck, frame_csv, rib_coordinates_csv, level, rate, curve_csv, energies_csv,
                    fracture_csv, summary_csv, corridor_csv=None, settings: dict | ModelSettings | None = None,
                    threads: int = 1, end_time: float | None = None) -> dict:
    """Run the rib-segment deck of ``level`` built for ``rate`` (its bracket speed and rate scaling in its frame
    row, see :func:`ribwork.models.rib_segment.loading`) into the folder of ``curve_csv`` (solver files in ``run/``) and write the four tables.
    ``end_time`` (ms; else ``rib_segment.end_time`` when > 0) overrides the corridor-based end (short checks). Raises SimulationError after writing the
    files; a run that goes unstable or misses the energy tolerance is written with ``failed`` true in the summary
    (its status names the element, part and time the solver reported), not raised."""
    settings = ModelSettings.from_config(settings)
    seg = settings.rib_segment
    from ribwork.solver.deck import read_deck
    from ribwork.solver.run import Simulation

    frame = pd.read_csv(frame_csv).iloc[0].to_dict()
    if frame.get("rate", rate) != rate:
        raise RibworkInputError(f"{frame_csv}: the deck was built for rate '{frame['rate']}', not '{rate}'; rebuild "
                                "it (rule rib_segment_deck)")
    target = corridor_end(corridor_csv)
    target = seg.max_displacement if target is None else target * (1.0 + seg.displacement_margin)
    if end_time is None:
        end_time = seg.end_time if seg.end_time > 0 else None
    end = run_end_time(frame, target, float(frame["velocity_mm_per_ms"]), float(frame["ramp_time_ms"])) \
        if end_time is None else float(end_time)
    out_dir = Path(curve_csv).parent
    model = read_deck(segment_deck)
    coords = pd.read_csv(rib_coordinates_csv)
    side = 0 if frame["side"] == "L" else 1
    coords = coords[(coords["rib"] == int(level)) & (coords["side"] == side)].set_index("node_id")
    sim = Simulation(model, threads=threads)
    rib = ~np.isin(model.solid_part, [POSTERIOR_BRACKET_PID, ANTERIOR_BRACKET_PID])
    rib_mass = float((sim.e_rho * sim.hex_vol0)[rib].sum() + (sim.s_rho * sim.s_area0 * sim.s_thk).sum())
    error = None
    start = time.perf_counter()
    try:
        result = sim.run(out_dir / "run", progress=False, end_time=end, vtu=False)
    except SimulationError as exc:
        error = exc
        result = sim.summary
    wall = time.perf_counter() - start
    found = postprocess(out_dir / "run", frame, model, coords, seg, curve_csv, energies_csv, fracture_csv)
    balanced = bool(found["max_balance_error"] <= seg.energy_tolerance)
    row = {"level": int(level), "rate": rate, "target_displacement_mm": target, "end_time_ms": end,
           "simulated_ms": float(result["time"]), "cycles": int(result["cycles"]), "wall_seconds": wall,
           "element_cycles_per_second": float(result["element_cycles_per_second"]),
           "elements": len(model.solid_id) + len(model.shell_id), "rib_mass_kg": rib_mass,
           "added_mass_kg": found["added_mass_kg"], "added_mass_fraction": found["added_mass_kg"] / rib_mass,
           "max_balance_error": found["max_balance_error"], "energy_tolerance": seg.energy_tolerance,
           "balanced": balanced, "stable": error is None, "failed": (error is not None) or not balanced,
           "fractured": found["fractured"], "final_displacement_mm": found["final_displacement_mm"],
           "cfc": seg.cfc, "threads": threads, "velocity_mm_per_ms": float(frame["velocity_mm_per_ms"]),
           "rate_factor": float(frame["rate_factor"]), "kinetic_ratio_max": found["kinetic_ratio_max"],
           "kinetic_ratio_end": found["kinetic_ratio_end"], "quasi_static_from_mm": found["quasi_static_from_mm"],
           "status": str(result.get("status", "")) if error is None else str(error)}
    write_csv(summary_csv, pd.DataFrame([row]))
    if row["failed"]:
        # written, not raised: the rating table marks the level failed instead of rating a broken curve
        log.warning("rib segment level %s (%s) failed: %s; energy balance error %.3g %%", level, rate,
                    row["status"], 100 * found["max_balance_error"])
    log.info("rib segment run: %s", row)
    return row


SCALING_TOLERANCE = 0.03  # the halved-scaling curve's largest force difference, fraction of the peak force compared
CHECK_FROM = 2.0  # mm: the comparison starts past the first millimetres (the ramp), or at 10 % of a shorter reach


def run_scaling_check(mesh_deck, parts_csv, thickness_deck, rib_coordinates_csv, materials_csv, reference_curve_csv,
                      reference_summary_csv, segment_deck, frame_csv, curve_csv, energies_csv, fracture_csv, summary_csv, check_csv,
                      settings: dict | ModelSettings | None = None, threads: int = 1) -> dict:
    """The evidence that the time- and mass-scaled quasi-static run is quasi-static: the level
    ``scaling_check_level`` rebuilt and rerun with both scalings halved (half the bracket speed, the mass-scaling
    step / sqrt 2) up to D = ``scaling_check_displacement``, its force-displacement curve compared with the
    workflow's quasi-static run of that level (``reference_curve_csv`` and its ``reference_summary_csv``).
    ``check_csv``: one row, the largest force difference over D in [the lesser of 2 mm and 10 % of the reach, the
    check's end] as a fraction of the reference's largest force there, the D where it lies, the largest difference short of
    the last millimetre (:func:`compare_curves`), and whether the largest is within 3 %."""
    from ribwork.models.rib_segment import build_rib_segment

    settings = ModelSettings.from_config(settings)
    seg = settings.rib_segment
    level = seg.scaling_check_level
    frame = build_rib_segment(mesh_deck, parts_csv, thickness_deck, rib_coordinates_csv, materials_csv, level,
                              segment_deck, frame_csv, settings, rate="quasi_static", scaling=0.5)
    end = run_end_time(frame, seg.scaling_check_displacement, frame["velocity_mm_per_ms"], frame["ramp_time_ms"])
    row = run_rib_segment(segment_deck, frame_csv, rib_coordinates_csv, level, "quasi_static", curve_csv,
                          energies_csv, fracture_csv, summary_csv, settings=settings, threads=threads, end_time=end)
    compared = compare_curves(pd.read_csv(reference_curve_csv), pd.read_csv(curve_csv), seg.scaling_check_displacement)
    reference_summary = pd.read_csv(reference_summary_csv).iloc[0]
    difference = compared["max_force_difference_fraction"]
    check = {"level": level, "compared_to_mm": compared["compared_to_mm"], "reference_velocity_mm_per_ms":
        reference_summary["velocity_mm_per_ms"], "check_velocity_mm_per_ms": row["velocity_mm_per_ms"],
        "reference_added_mass_fraction": reference_summary["added_mass_fraction"],
        "check_added_mass_fraction": row["added_mass_fraction"], "peak_force_kN": compared["peak_force_kN"],
        "max_force_difference_fraction": difference, "max_difference_at_mm": compared["max_difference_at_mm"],
        "max_difference_short_of_last_mm_fraction": compared["max_difference_short_of_last_mm_fraction"],
        "tolerance": SCALING_TOLERANCE,
        "within_tolerance": bool(difference <= SCALING_TOLERANCE) if np.isfinite(difference) else False,
        "check_failed": bool(row["failed"]), "reference_kinetic_ratio_end": reference_summary["kinetic_ratio_end"],
        "check_kinetic_ratio_end": row["kinetic_ratio_end"]}
    write_csv(check_csv, pd.DataFrame([check]))
    log.info("quasi-static scaling check: %s", check)
    return check


def compare_curves(reference: pd.DataFrame, check: pd.DataFrame, displacement: float) -> dict:
    """How far the force-displacement curve ``check`` lies from ``reference`` (each with ``displacement_mm`` and
    ``force_kN``; their loading branches) over D from the lesser of 2 mm and 10 % of the reach to the reach, the least
    of ``displacement`` and the two curves' largest D, on 200 evenly spaced D: the largest |difference|
    as a fraction of the reference's largest |force| there (``peak_force_kN``), the D where it lies, and the largest
    short of the last millimetre."""
    reach = min(displacement, float(check["displacement_mm"].max()), float(reference["displacement_mm"].max()))
    start = min(CHECK_FROM, 0.1 * reach)
    grid = np.linspace(start, reach, 200) if reach > 0 else np.array([])
    f_ref = np.interp(grid, *loading_curve(reference))
    f_check = np.interp(grid, *loading_curve(check))
    peak = float(np.max(np.abs(f_ref))) if grid.size else np.nan
    gap = np.abs(f_check - f_ref)
    difference = float(gap.max() / peak) if grid.size and peak > 0 else np.nan
    # the largest short of the last millimetre as well: the two curves can part where the rib begins to yield, right
    # at the end of the compared travel
    at = float(grid[int(np.argmax(gap))]) if grid.size else np.nan
    short = grid <= reach - 1.0
    before = float(gap[short].max() / peak) if short.any() and peak > 0 else np.nan
    return {"compared_to_mm": reach, "peak_force_kN": peak, "max_force_difference_fraction": difference,
            "max_difference_at_mm": at, "max_difference_short_of_last_mm_fraction": before}


def loading_curve(curve: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """(displacement, force) of the loading branch, displacement strictly rising (for interpolation)."""
    d = curve["displacement_mm"].to_numpy(float)
    keep = loading_branch(d)
    return d[keep], curve["force_kN"].to_numpy(float)[keep]
