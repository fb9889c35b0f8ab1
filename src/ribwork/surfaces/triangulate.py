"""Closed, manifold, outward-oriented triangle surfaces from stacks of section rings.

Every part (rib, cartilage, sternum, vertebra) is a *loft*: m rings of k points each,
joined ring to ring by two triangles per quad and closed at both ends by a fan around the
ring centroid. By construction every edge is shared by exactly two triangles (closed and
manifold); the orientation is made outward by the sign of the enclosed volume.
"""
from __future__ import annotations

import numpy as np


def loft(rings: np.ndarray, cap_centres: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(m*k + 2, 3)`` and triangles ``(n_faces, 3)`` of a closed loft of ``rings`` ``(m, k, 3)``.

    The end caps are fans around ``cap_centres`` (default: the ring centroids); each end ring
    must be star-shaped about its centre.
    """
    rings = np.asarray(rings, dtype=float)
    m, k, _ = rings.shape
    if m < 2 or k < 3:
        raise ValueError("a loft needs at least 2 rings of 3 points")
    if cap_centres is None:
        cap_centres = (rings[0].mean(axis=0), rings[-1].mean(axis=0))
    vertices = np.concatenate([rings.reshape(-1, 3), np.asarray(cap_centres[0], float)[None],
                               np.asarray(cap_centres[1], float)[None]])
    idx = np.arange(m * k).reshape(m, k)
    a = idx[:-1, :]
    b = np.roll(idx[:-1, :], -1, axis=1)
    c = np.roll(idx[1:, :], -1, axis=1)
    d = idx[1:, :]
    side = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    first, last = m * k, m * k + 1
    j = np.arange(k)
    cap0 = np.column_stack([np.full(k, first), (j + 1) % k, j])
    cap1 = np.column_stack([np.full(k, last), idx[-1, j], idx[-1, (j + 1) % k]])
    faces = np.concatenate([side, cap0, cap1])
    return orient_outward(vertices, faces)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Enclosed volume (mm^3), positive when the triangles face outward (divergence theorem)."""
    v0, v1, v2 = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() / 6.0)


def orient_outward(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flip all triangles when the surface encloses a negative volume."""
    if signed_volume(vertices, faces) < 0:
        faces = faces[:, ::-1].copy()
    return vertices, faces


def mirror_x(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact mirror image x -> -x (left -> right); the winding is reversed to stay outward."""
    v = vertices.copy()
    v[:, 0] *= -1.0
    return v, faces[:, ::-1].copy()


def stations(length: float, triangle_size: float, minimum: int = 4) -> int:
    """Number of rings so that ring spacing is at most ``triangle_size`` along ``length``."""
    return max(minimum, int(np.ceil(length / triangle_size)) + 1)


def around(perimeter: float, triangle_size: float, minimum: int = 8) -> int:
    """Number of points around a section of ``perimeter`` for edges of about ``triangle_size``."""
    return max(minimum, int(np.ceil(perimeter / triangle_size)))


def superellipse_polygon_sag(width: float, height: float, k: int, exponent: float = 2.0) -> float:
    """Largest distance (mm) between the superellipse of full axes ``width`` x ``height`` and the
    polygon of its ``k`` points at equal parameter steps (the rings of
    :func:`ribwork.surfaces.cross_section.section_rings`)."""
    e = 2.0 / exponent
    sub = 16
    phi = 2.0 * np.pi * np.arange(k * sub + 1) / (k * sub)
    c, s = np.cos(phi), np.sin(phi)
    pts = np.column_stack([0.5 * width * np.sign(c) * np.abs(c) ** e, 0.5 * height * np.sign(s) * np.abs(s) ** e])
    a, b = pts[:-1:sub], pts[sub::sub]
    ab = b - a
    ab_len = np.maximum(np.linalg.norm(ab, axis=1), 1e-12)
    between = pts[:-1].reshape(k, sub, 2)
    rel = between - a[:, None, :]
    dist = np.abs(rel[..., 0] * ab[:, None, 1] - rel[..., 1] * ab[:, None, 0]) / ab_len[:, None]
    return float(dist.max())


def around_for_chord(width: float, height: float, triangle_size: float, chord_tolerance: float | None,
                     exponent: float = 2.0, minimum: int = 8) -> int:
    """Points around a superellipse section: edges of about ``triangle_size`` and, with a
    ``chord_tolerance`` (mm), enough points that no edge strays further than that from the
    section (as a CAD system's STL export bounds its chord height)."""
    k = around(float(ellipse_perimeter(width, height)) if exponent == 2.0 else 2.0 * (width + height),
               triangle_size, minimum)
    if chord_tolerance is None:
        return k
    while superellipse_polygon_sag(width, height, k, exponent) > chord_tolerance and k < 4096:
        k = int(np.ceil(1.05 * k)) + 1
    return k


def ellipse_perimeter(width, height):
    """Ramanujan's approximation of the perimeter of an ellipse with full axes width, height."""
    a, b = 0.5 * np.asarray(width), 0.5 * np.asarray(height)
    return np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))
