"""The quick configuration's rib segments (levels 4 and 2, quasi-static, short runs), calibrated on level 4, built,
run and rated by the workflow (the session's quick run)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ribwork.models.rib_segment import ANTERIOR_BRACKET_PID, POSTERIOR_BRACKET_PID
from ribwork.solver.deck import read_deck


def test_quick_rib_segment_deck_run_and_rating(quick_run):
    results = quick_run / "results"
    deck_dir = results / "models" / "rib_segment" / "level_04" / "quasi_static"
    deck = read_deck(deck_dir / "segment.k")
    frame = pd.read_csv(deck_dir / "frame.csv").iloc[0]
    # the rib alone: its two parts and the two brackets, every cortical shell with nodal thickness
    assert len(set(deck.parts) - {POSTERIOR_BRACKET_PID, ANTERIOR_BRACKET_PID}) == 2
    assert deck.shell_has_thickness.all()
    # the anterior pin sits delta off d and ap_distance behind the posterior pin (at the origin), in the plane
    pins = deck.node_xyz[deck.node_index(deck.solid_nodes[np.isin(deck.solid_part, [ANTERIOR_BRACKET_PID])][0])]
    centre = pins.mean(axis=0)
    assert centre == pytest.approx([frame["delta_mm"], 0.0, -frame["ap_distance_mm"]], abs=1e-6)
    # time scaling: the bone cards' Cowper-Symonds C carries the run speed / test speed factor
    assert frame["rate_factor"] == pytest.approx(frame["velocity_mm_per_ms"] / 0.002)
    cards = [m for m in deck.materials.values() if m.keyword == "MAT_PLASTIC_KINEMATIC"]
    assert cards and all(m["src"] == pytest.approx(0.0025 * frame["rate_factor"]) for m in cards)
    assert frame["beam_stiffness_kN_per_mm"] > 0
    run = results / "studies" / "rib_segment" / "level_04" / "quasi_static"
    summary = pd.read_csv(run / "summary.csv").iloc[0]
    curve = pd.read_csv(run / "curve.csv")
    assert bool(summary["stable"]) and bool(summary["balanced"])
    assert summary["added_mass_fraction"] < 0.05
    assert list(curve.columns[:3]) == ["time_ms", "displacement_mm", "force_kN"]
    # D grows from zero with the ramped bracket travel (the first samples move less than the later ones)
    assert curve["displacement_mm"].iloc[0] < 1e-6 and np.all(np.diff(curve["displacement_mm"]) > 0)
    ratings = pd.read_csv(results / "studies" / "rib_segment" / "ratings.csv")
    assert list(ratings.columns[:9]) == ["level", "rate", "iso18571", "corridor_fraction", "peak_force_kN",
                                         "displacement_at_peak_mm", "fracture_s", "fracture_t", "calibrated"]
    assert set(ratings["level"]) == {2, 4}
    # level 4 is the calibration's level, level 2 blind
    assert ratings.set_index("level")["calibrated"].to_dict() == {2: False, 4: True}
    assert ratings["status"].str.startswith("partial").all()  # short checks, not a validation


def test_quick_calibration_and_scaling_check_records(quick_run):
    results = quick_run / "results" / "studies" / "rib_segment"
    calibration = pd.read_csv(results / "calibration.csv")
    assert len(calibration) == 2 and calibration["chosen"].sum() == 1
    assert calibration["value"].min() == pytest.approx(13.5) and calibration["value"].max() == pytest.approx(14.7)
    chosen = float(calibration.loc[calibration["chosen"], "value"].iloc[0])
    materials = pd.read_csv(results / "calibrated_materials.csv").set_index("material")
    assert materials.loc["rib_cortical_bone", "e"] == pytest.approx(chosen)
    deck = read_deck(quick_run / "results" / "models" / "rib_segment" / "level_02" / "quasi_static" / "segment.k")
    cortical = [m for m in deck.materials.values() if m.title == "rib_cortical_bone"]
    assert cortical[0]["e"] == pytest.approx(chosen)
    check = pd.read_csv(results / "scaling_check.csv").iloc[0]
    assert check["check_velocity_mm_per_ms"] == pytest.approx(0.5 * check["reference_velocity_mm_per_ms"])
    assert np.isfinite(check["max_force_difference_fraction"])
    assert 0.0 < check["max_difference_at_mm"] <= check["compared_to_mm"] + 1e-9
    short = check["max_difference_short_of_last_mm_fraction"]
    assert np.isnan(short) if check["compared_to_mm"] <= 1.0 else short <= check["max_force_difference_fraction"]
    stiffness = pd.read_csv(results / "stiffness.csv")
    assert set(stiffness["level"]) == {2, 4} and (stiffness["beam_N_per_mm"] > 0).all()


def test_study_command_runs_one_case(quick_run, tmp_path):
    """``ribwork study rib-segment`` builds and runs one case from a finished run's mesh and thickness."""
    import subprocess
    import sys

    out = tmp_path / "case"
    done = subprocess.run([sys.executable, "-m", "ribwork", "study", "rib-segment", "--level", "2", "--rate",
                           "dynamic", "--results", str(quick_run / "results"), "--out", str(out), "--config",
                           str(quick_run / "workflow" / "config" / "quick.yaml"), "--end-time", "0.05"],
                          cwd=quick_run, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "rib 2 dynamic" in done.stdout
    curve = pd.read_csv(out / "studies" / "rib_segment" / "level_02" / "dynamic" / "curve.csv")
    assert curve["time_ms"].iloc[-1] == pytest.approx(0.05, abs=1e-3)
    frame = pd.read_csv(out / "models" / "rib_segment" / "level_02" / "dynamic" / "frame.csv").iloc[0]
    assert frame["rate"] == "dynamic" and frame["rate_factor"] == 1.0
