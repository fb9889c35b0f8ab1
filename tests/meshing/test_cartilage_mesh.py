"""Costal cartilages meet the quality limits of issue 3 (no inverted element, hex scaled Jacobian
>= 0.4, quad scaled Jacobian >= 0.5, aspect ratio <= 8 and p99 <= 4, warpage <= 15 deg) with the
options mesh_ribcage sweeps them with, also where they bend about as tightly as they are wide."""
from __future__ import annotations

from dataclasses import replace

import pytest

from ribwork.meshing.quality import QualityThresholds
from ribwork.meshing.rib import SweepOptions, mesh_swept_surface
from ribwork.meshing.ribcage import SQUARE_CORE_SECTIONS

from synthetic_surfaces import synthetic_cartilage

#: As mesh_ribcage sweeps the costal cartilages at the default density (meshing.element_length
#: 2.5, cartilage_n_around 14, the ribs' section shape, sag passes and surface fit).
OPTIONS = SweepOptions(element_length=2.5, n_around=14, n_through=1, min_elongation=1.5, axis_smoothing=3.0,
                       **SQUARE_CORE_SECTIONS)


@pytest.fixture(scope="module")
def surfaces(tmp_path_factory, repo):
    from ribwork.surfaces import build_ribcage_surfaces

    out = tmp_path_factory.mktemp("surfaces")
    # the default surfaces settings (workflow/config/default.yaml)
    build_ribcage_surfaces(geometry_dir=repo / "data" / "geometry", out_dir=out, triangle_size=1.0,
                           chord_tolerance=0.01)
    return out


@pytest.mark.parametrize("bend", [1.1, 2.0, 4.0])
def test_a_bent_cartilage_tube_meets_the_quality_limits(tmp_path, bend):
    # a 12 x 8 mm tube turning 70 deg with a radius of `bend` half-sizes (6 mm) in the bend plane:
    # the section planes cross 0.1 half-size outside the tube's inner side at 1.1
    path = tmp_path / "cartilage_L04.stl"
    synthetic_cartilage(bend_radius=bend * 6.0).export(path)
    # raises naming the part if a quality limit is missed
    part, q, f = mesh_swept_surface(path, "cartilage_L04", OPTIONS, quality_limits=QualityThresholds(),
                                    fidelity_limits=None)
    assert q["hex_n_inverted"] == 0
    assert abs(f["volume_ratio"] - 1.0) < 0.015      # 14 nodes around an 8 x 12 mm ellipse


@pytest.mark.parametrize("element_length", [2.5, 3.0])     # meshing.cartilage_element_length
@pytest.mark.parametrize("level", [2, 3, 4, 5, 7, 9])
def test_parametric_cartilages_meet_the_quality_limits(surfaces, level, element_length):
    # cartilages 3-5 failed with the Hermite centre lines (hex scaled Jacobian 0.20-0.22, warpage
    # 19-32 deg at the rib end, where they bent with a radius of about the section's half-size)
    name = f"cartilage_L{level:02d}"
    options = replace(OPTIONS, element_length=element_length)
    part, q, f = mesh_swept_surface(surfaces / f"{name}.stl", name, options, quality_limits=QualityThresholds(),
                                    fidelity_limits=None)
    assert q["hex_n_inverted"] == 0
    assert abs(f["volume_ratio"] - 1.0) <= 0.01


@pytest.fixture(scope="module")
def first_cartilage_2mm(tmp_path_factory, repo):
    """cartilage_L01.stl with 2 mm triangles and no chord tolerance (a coarser surface than the
    default one, as a user's might be)."""
    from ribwork.surfaces.build import build_ribcage, write_stl

    part = build_ribcage(repo / "data" / "geometry", triangle_size=2.0).parts["cartilage_L01.stl"]
    path = tmp_path_factory.mktemp("cartilage_1") / "cartilage_L01.stl"
    write_stl(path, part.vertices, part.faces)
    return path


@pytest.mark.parametrize("source, element_length", [("2mm", 2.5), ("2mm", 3.0), ("default", 2.5), ("default", 3.0)])
def test_first_cartilage_meets_the_quality_limits(surfaces, first_cartilage_2mm, source, element_length):
    # Arriving horizontally at the manubrium and blending from the 18.4 x 4.8 mm rib end to its
    # 12 x 8 mm section over 12 mm, rib 1's 35 mm cartilage made an S-bend of some 170 deg (1.6
    # half-sizes): hex scaled Jacobian 0.31, warpage 18 deg at the rib end. It now descends onto
    # the manubrium and blends over its whole length (rib_levels.csv, rib 1).
    path = first_cartilage_2mm if source == "2mm" else surfaces / "cartilage_L01.stl"
    options = replace(OPTIONS, element_length=element_length)
    part, q, f = mesh_swept_surface(path, "cartilage_L01", options, quality_limits=QualityThresholds(),
                                    fidelity_limits=None)
    assert q["hex_n_inverted"] == 0
    assert abs(f["volume_ratio"] - 1.0) <= 0.01
