"""Mesh convergence of the rib-segment test: the same rib, surfaces, thickness atlas and materials on two meshes.

The other mesh is the one a second configuration's ``meshing`` and ``thickness`` sections build
(``models.rib_segment.mesh_convergence.mesh_config``; the quick configuration's by default) from the workflow's own
surfaces, with the nodal thickness mapped from the workflow's atlas, so that only the discretisation differs. Each
compared level is run on both meshes at ``mesh_convergence.rate`` to D = ``displacement`` x (1 +
``displacement_margin``), built and run exactly as the workflow's rib-segment runs are
(:func:`ribwork.models.rib_segment.build_rib_segment`, :func:`ribwork.models.rib_segment_run.run_rib_segment`), and
the two forces at D = ``displacement`` are compared: ``|F_other - F_workflow| / F_workflow`` against
``tolerance``. Units: mm, ms, kg, kN, GPa.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.atomic import atomic_path, write_csv, write_text
from ribwork.errors import RibworkInputError
from ribwork.models.rib_segment_run import compare_curves, loading_curve, run_rib_segment
from ribwork.models.settings import ModelSettings

log = logging.getLogger(__name__)

CONVERGENCE_COLUMNS = ["level", "rate", "displacement_mm", "workflow_force_kN", "other_force_kN",
                       "force_difference_fraction", "tolerance", "within_tolerance", "max_difference_fraction",
                       "max_difference_at_mm", "workflow_elements", "other_elements", "workflow_cycles",
                       "other_cycles", "workflow_wall_seconds", "other_wall_seconds", "workflow_failed",
                       "other_failed", "workflow_beam_N_per_mm", "other_beam_N_per_mm",
                       "workflow_mid_second_moment_mm4", "other_mid_second_moment_mm4", "workflow_reach_mm",
                       "other_reach_mm"]


def run_convergence_case(mesh_deck, parts_csv, thickness_deck, rib_coordinates_csv, materials_csv, level,
                         segment_deck, frame_csv, curve_csv, energies_csv, fracture_csv, summary_csv,
                         settings: dict | ModelSettings | None = None, threads: int = 1,
                         mesh: str = "workflow") -> dict:
    """Build the rib-segment deck of ``level`` from the given mesh (``mesh`` names it in the log: ``workflow`` or
    ``other``), thickness cards and materials at the
    convergence study's rate, and run it to D = ``displacement`` x (1 + ``displacement_margin``): the margin keeps
    the filter's end effects off the compared displacement. Writes the run's four tables as
    :func:`run_rib_segment` does; returns its summary row."""
    from ribwork.models.rib_segment import build_rib_segment, run_end_time

    settings = ModelSettings.from_config(settings)
    seg = settings.rib_segment
    conv = seg.mesh_convergence
    frame = build_rib_segment(mesh_deck, parts_csv, thickness_deck, rib_coordinates_csv, materials_csv, level,
                              segment_deck, frame_csv, settings, rate=conv.rate)
    end = run_end_time(frame, conv.displacement * (1.0 + seg.displacement_margin), frame["velocity_mm_per_ms"],
                       frame["ramp_time_ms"])
    if seg.end_time > 0:  # short checks stop every rib-segment run there
        end = min(end, seg.end_time)
    log.info("mesh convergence: rib %s on the %s mesh, %s, to %.2f ms", level, mesh, conv.rate, end)
    return run_rib_segment(segment_deck, frame_csv, rib_coordinates_csv, level, conv.rate, curve_csv, energies_csv,
                           fracture_csv, summary_csv, settings=settings, threads=threads, end_time=end)


def force_at(curve: pd.DataFrame, displacement: float) -> float:
    """Force (kN) of the curve's loading branch at end-to-end displacement ``displacement`` (mm), NaN where the
    curve does not reach it."""
    d, f = loading_curve(curve)
    if d.size == 0 or displacement > d[-1] or displacement < d[0]:
        return float("nan")
    return float(np.interp(displacement, d, f))


def compare_case(level: int, workflow_curve: pd.DataFrame, other_curve: pd.DataFrame, workflow_summary: dict,
                 other_summary: dict, settings: ModelSettings, workflow_frame: dict | None = None,
                 other_frame: dict | None = None) -> dict:
    """One row of the convergence table: both meshes' forces at the compared displacement (or at the shorter
    curve's end when a run stopped short, ``displacement_mm`` then says where), their difference as a fraction of
    the workflow mesh's force, and the largest difference over the curve (:func:`compare_curves`); with the
    decks' frame rows, the beam-theory stiffness and mid-rib second moment of each mesh's own section (how much of
    a difference the meshes' sections make, against what their fields make)."""
    conv = settings.rib_segment.mesh_convergence
    reach = min(conv.displacement, float(workflow_curve["displacement_mm"].max()),
                float(other_curve["displacement_mm"].max()))
    f_workflow, f_other = force_at(workflow_curve, reach), force_at(other_curve, reach)
    difference = abs(f_other - f_workflow) / abs(f_workflow) if f_workflow else float("nan")
    over = compare_curves(workflow_curve, other_curve, reach)
    failed = bool(workflow_summary["failed"]) or bool(other_summary["failed"])
    return {"level": int(level), "rate": conv.rate, "displacement_mm": reach, "workflow_force_kN": f_workflow,
            "other_force_kN": f_other, "force_difference_fraction": difference, "tolerance": conv.tolerance,
            "within_tolerance": bool(np.isfinite(difference) and difference <= conv.tolerance and not failed
                                     and reach >= conv.displacement - 1e-9),
            "max_difference_fraction": over["max_force_difference_fraction"],
            "max_difference_at_mm": over["max_difference_at_mm"],
            "workflow_elements": int(workflow_summary["elements"]), "other_elements": int(other_summary["elements"]),
            "workflow_cycles": int(workflow_summary["cycles"]), "other_cycles": int(other_summary["cycles"]),
            "workflow_wall_seconds": float(workflow_summary["wall_seconds"]),
            "other_wall_seconds": float(other_summary["wall_seconds"]),
            "workflow_failed": bool(workflow_summary["failed"]), "other_failed": bool(other_summary["failed"]),
            "workflow_reach_mm": float(workflow_curve["displacement_mm"].max()),
            "other_reach_mm": float(other_curve["displacement_mm"].max()),
            **{f"{name}_beam_N_per_mm": 1000.0 * float(frame["beam_stiffness_kN_per_mm"]) if frame else float("nan")
               for name, frame in (("workflow", workflow_frame), ("other", other_frame))},
            **{f"{name}_mid_second_moment_mm4": float(frame["mid_second_moment_mm4"]) if frame else float("nan")
               for name, frame in (("workflow", workflow_frame), ("other", other_frame))}}


def _read_run(curve_csv, summary_csv) -> tuple[pd.DataFrame, dict]:
    curve = pd.read_csv(curve_csv)
    missing = {"displacement_mm", "force_kN"} - set(curve.columns)
    if missing:
        raise RibworkInputError(f"{curve_csv}: no column(s) {', '.join(sorted(missing))}; a rib-segment curve has "
                                "time_ms, displacement_mm, force_kN (rerun rule rib_segment_run)")
    return curve, pd.read_csv(summary_csv).iloc[0].to_dict()


def figure(rows: list[dict], curves: dict, displacement: float, png) -> None:
    """One panel per level: both meshes' force against end-to-end displacement, the compared displacement
    marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(rows), figsize=(4.6 * len(rows), 3.8), squeeze=False, constrained_layout=True)
    for ax, row in zip(axes[0], rows):
        workflow_curve, other_curve = curves[row["level"]]
        for curve, style, label in ((workflow_curve, "-", f"workflow mesh ({row['workflow_elements']:,} elements)"),
                                    (other_curve, "--", f"other mesh ({row['other_elements']:,} elements)")):
            ax.plot(curve["displacement_mm"], 1000.0 * curve["force_kN"], style, color="black", lw=1.4, label=label)
        ax.axvline(row["displacement_mm"], color="0.6", lw=0.8, ls=":")
        ax.set_title(f"Rib {row['level']}: {100 * row['force_difference_fraction']:.1f} % at "
                     f"D = {row['displacement_mm']:.0f} mm", fontsize=10)
        ax.set_xlabel("end-to-end displacement D (mm)")
        ax.set_ylabel("force (N)")
        ax.set_xlim(0, max(displacement, row["displacement_mm"]) * 1.15)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)


def _paragraph(table: pd.DataFrame, settings: ModelSettings, mesh_config: str) -> str:
    conv = settings.rib_segment.mesh_convergence
    lines = [f"Each level was run at the {conv.rate.replace('_', '-')} rate on the workflow's mesh and on the mesh "
             f"that the meshing and thickness sections of `{mesh_config}` build from the same surfaces and thickness "
             f"atlas; the forces are compared at D = {conv.displacement:g} mm (target: within "
             f"{100 * conv.tolerance:g} % of the workflow mesh's force). From "
             "results/studies/rib_segment/mesh_convergence.csv:", ""]
    for row in table.itertuples():
        verdict = "within" if row.within_tolerance else "outside"
        short = "" if row.displacement_mm >= conv.displacement - 1e-9 else \
            f" (a run stopped short: compared at D = {row.displacement_mm:.1f} mm, not a convergence result)"
        failed = " One of the two runs failed (its summary gives the reason)." if (
            row.workflow_failed or row.other_failed) else ""
        lines.append(
            f"- **Rib {row.level}**: {1000 * row.workflow_force_kN:.1f} N on the workflow mesh "
            f"({row.workflow_elements:,} elements) against {1000 * row.other_force_kN:.1f} N on the other "
            f"({row.other_elements:,} elements) at D = {row.displacement_mm:.1f} mm: "
            f"{100 * row.force_difference_fraction:.1f} %, {verdict} the {100 * row.tolerance:g} %{short}; the "
            f"largest difference over the curve is {100 * row.max_difference_fraction:.1f} % of the workflow "
            f"mesh's largest force, at D = {row.max_difference_at_mm:.1f} mm. Beam theory on each mesh's own cortical "
            f"section gives {row.workflow_beam_N_per_mm:.2f} and {row.other_beam_N_per_mm:.2f} N/mm "
            f"({100 * (row.other_beam_N_per_mm / row.workflow_beam_N_per_mm - 1):+.1f} %; mid-rib second moment "
            f"{row.workflow_mid_second_moment_mm4:.0f} and {row.other_mid_second_moment_mm4:.0f} mm^4): that much "
            "of the difference is the sections', the rest the finite-element field's. Cost: "
            f"{row.workflow_cycles:,} cycles in {row.workflow_wall_seconds:.0f} s (a run to D = "
            f"{row.workflow_reach_mm:.1f} mm) against {row.other_cycles:,} in {row.other_wall_seconds:.0f} s (to "
            f"{row.other_reach_mm:.1f} mm).{failed}")
    return "\n".join(lines) + "\n"


def compare_meshes(workflow_curves, workflow_summaries, workflow_frames, other_curves, other_summaries,
                   other_frames, convergence_csv, summary_md, figure_png=None,
                   settings: dict | ModelSettings | None = None,
                   mesh_config: str = "workflow/config/quick.yaml") -> pd.DataFrame:
    """The convergence table (one row per level of ``mesh_convergence.levels``, in that order; the six lists of
    files follow it), its paragraph for the report (``summary_md``, with the figure when levels are compared) and
    the figure. With no level configured, the table is empty and the paragraph says so."""
    settings = ModelSettings.from_config(settings)
    conv = settings.rib_segment.mesh_convergence
    files = [list(workflow_curves), list(workflow_summaries), list(workflow_frames), list(other_curves),
             list(other_summaries), list(other_frames)]
    if any(len(f) != len(conv.levels) for f in files):
        raise RibworkInputError(f"mesh convergence: {len(conv.levels)} level(s) configured "
                                f"(models.rib_segment.mesh_convergence.levels = {conv.levels}) but "
                                f"{', '.join(str(len(f)) for f in files)} curve / summary files given")
    rows, curves = [], {}
    for level, wc, ws, wf, oc, os_, of in zip(conv.levels, *files):
        workflow_curve, workflow_summary = _read_run(wc, ws)
        other_curve, other_summary = _read_run(oc, os_)
        rows.append(compare_case(level, workflow_curve, other_curve, workflow_summary, other_summary, settings,
                                 pd.read_csv(wf).iloc[0].to_dict(), pd.read_csv(of).iloc[0].to_dict()))
        curves[int(level)] = (workflow_curve, other_curve)
    table = pd.DataFrame(rows, columns=CONVERGENCE_COLUMNS)
    write_csv(convergence_csv, table)
    if not rows:
        write_text(summary_md, "No level is compared in this configuration "
                               "(`models.rib_segment.mesh_convergence.levels` is empty).\n")
        return table
    if figure_png is None:
        raise RibworkInputError("mesh convergence: levels are configured but no figure path is given")
    figure(rows, curves, conv.displacement, figure_png)
    rel = f"../results/studies/rib_segment/{Path(figure_png).name}"
    text = _paragraph(table, settings, mesh_config)
    text += (f"\n```{{figure}} {rel}\n:width: 100%\n\nForce against end-to-end displacement of each compared level "
             f"on the workflow's mesh (solid) and on the mesh of `{mesh_config}` (dashed), "
             f"{conv.rate.replace('_', '-')} rate; the dotted line is the compared displacement. From "
             "results/studies/rib_segment/mesh_convergence/ and the workflow's runs.\n```\n")
    write_text(summary_md, text)
    log.info("rib-segment mesh convergence:\n%s", table.to_string())
    return table
