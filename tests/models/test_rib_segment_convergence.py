"""The rib segment's mesh convergence: the comparison of two meshes' curves, and a convergence run on the
workflow's own mesh reproducing the workflow's run of that level (the wiring reuses that run in its place)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ribwork.config import load_config
from ribwork.models.rib_segment_convergence import compare_meshes, force_at, run_convergence_case
from ribwork.models.settings import ModelSettings


def _run(folder, stiffness, reach=25.0, failed=False, elements=1000):
    folder.mkdir(parents=True, exist_ok=True)
    d = np.linspace(0.0, reach, 251)
    pd.DataFrame({"time_ms": d, "displacement_mm": d, "force_kN": stiffness * d}).to_csv(folder / "curve.csv",
                                                                                         index=False)
    pd.DataFrame([{"elements": elements, "cycles": 100, "wall_seconds": 1.0, "failed": failed}]).to_csv(
        folder / "summary.csv", index=False)
    pd.DataFrame([{"beam_stiffness_kN_per_mm": stiffness, "mid_second_moment_mm4": 100.0}]).to_csv(
        folder / "frame.csv", index=False)
    return folder / "curve.csv", folder / "summary.csv", folder / "frame.csv"


def _settings(levels):
    return {"rib_segment": {"mesh_convergence": {"levels": levels, "displacement": 20.0, "tolerance": 0.05}}}


def test_force_at_reads_the_loading_branch_and_refuses_to_extrapolate():
    curve = pd.DataFrame({"displacement_mm": [0.0, 10.0, 20.0, 15.0], "force_kN": [0.0, 0.01, 0.03, 0.02]})
    assert force_at(curve, 15.0) == pytest.approx(0.02)
    assert np.isnan(force_at(curve, 21.0))


def test_comparison_against_the_tolerance(tmp_path):
    runs = {name: _run(tmp_path / name, k, **kw) for name, k, kw in (
        ("w4", 0.002, {}), ("o4", 0.00206, {"elements": 500}),  # 3 %: within
        ("w8", 0.002, {}), ("o8", 0.0022, {}),  # 10 %: outside
        ("w9", 0.002, {}), ("o9", 0.002, {"reach": 12.0}))}  # the other run stopped at 12 mm
    table = compare_meshes(*([runs[f"{mesh}{n}"][i] for n in (4, 8, 9)] for mesh in "wo" for i in range(3)),
                           tmp_path / "conv.csv", tmp_path / "conv.md", tmp_path / "conv.png",
                           settings=_settings([4, 8, 9]))
    rows = table.set_index("level")
    assert rows.loc[4, "force_difference_fraction"] == pytest.approx(0.03)
    assert rows.loc[4, "workflow_force_kN"] == pytest.approx(0.04)
    assert rows.loc[4, "other_beam_N_per_mm"] == pytest.approx(2.06)
    assert rows["within_tolerance"].to_dict() == {4: True, 8: False, 9: False}
    assert rows.loc[9, "displacement_mm"] == pytest.approx(12.0)  # compared where both reach, and said so
    text = (tmp_path / "conv.md").read_text()
    assert "stopped short" in text and "rib_segment/conv.png" in text
    assert (tmp_path / "conv.png").stat().st_size > 0
    assert pd.read_csv(tmp_path / "conv.csv")["level"].tolist() == [4, 8, 9]


def test_no_level_configured_writes_an_empty_table_and_says_so(tmp_path):
    table = compare_meshes([], [], [], [], [], [], tmp_path / "conv.csv", tmp_path / "conv.md", settings=_settings([]))
    assert table.empty and pd.read_csv(tmp_path / "conv.csv").empty
    assert "No level is compared" in (tmp_path / "conv.md").read_text()


def test_a_missing_run_is_refused_by_count(tmp_path):
    w = _run(tmp_path / "w", 0.002)
    with pytest.raises(Exception, match="2 level"):
        compare_meshes([w[0]], [w[1]], [w[2]], [w[0]], [w[1]], [w[2]], tmp_path / "c.csv", tmp_path / "c.md", tmp_path / "c.png",
                       settings=_settings([4, 8]))


def test_settings_refuse_a_bad_convergence_section():
    with pytest.raises(Exception, match="mesh_convergence"):
        ModelSettings.from_config({"rib_segment": {"mesh_convergence": {"rate": "slow"}}})
    with pytest.raises(Exception, match="mesh_convergence"):
        ModelSettings.from_config({"rib_segment": {"mesh_convergence": {"tolerance": 5.0}}})


def test_convergence_run_on_the_workflow_mesh_is_the_workflows_run(quick_run, tmp_path):
    """Built and run as the study's own runs are: on the same mesh, at the same rate and end, the curve is the
    workflow's run's, bit for bit (so the workflow may use its run of a configured level in its place)."""
    results = quick_run / "results"
    models = load_config(quick_run / "workflow" / "config" / "quick.yaml")["models"]
    models["rib_segment"]["mesh_convergence"] = {"levels": [4], "rate": "quasi_static"}
    out = tmp_path / "level_04"
    row = run_convergence_case(results / "mesh" / "ribcage.k", results / "mesh" / "parts.csv",
                               results / "thickness" / "rib_shell_thickness.k",
                               results / "thickness" / "rib_coordinates.csv",
                               results / "studies" / "rib_segment" / "calibrated_materials.csv", 4,
                               out / "segment.k", out / "frame.csv", out / "curve.csv", out / "energies.csv",
                               out / "fracture.csv", out / "summary.csv", settings=models, mesh="workflow")
    assert not row["failed"]
    ours = (out / "curve.csv").read_bytes()
    theirs = (results / "studies" / "rib_segment" / "level_04" / "quasi_static" / "curve.csv").read_bytes()
    assert ours == theirs
