"""Rigid parts (the thoracic vertebrae T1-T12, *MAT_20 in the paper): a coarse hexahedral
voxel mesh of the closed surface.

A rigid part only needs its mass distribution and a surface for joints and contact, not element
quality, so the vertebra is filled with cubes of side ``pitch`` on a lattice shared by all
vertebrae. The cubes are perfect elements (scaled Jacobian 1); the surface is a staircase within
about half a pitch of the input. Which cubes: those most inside the surface (the fraction of
``SUBSAMPLES``^3 points in each that lie inside), as many as make up the surface's volume, so the
rigid body's mass is the input's to within half a cube; cubes whose centre lies inside, the
simpler rule, miss it by 4-7 % on the stand-in vertebrae at 4 mm.
"""
from __future__ import annotations

import numpy as np

from ribwork.meshing.sweep import PartMesh

_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
#: Sample points per cube edge for the fraction of a cube inside the surface.
SUBSAMPLES = 4


def voxel_part(surface, name: str, pitch: float = 4.0) -> PartMesh:
    """Hexahedra (cubes of side ``pitch`` mm on the global lattice) filling ``surface``
    (trimesh, closed), with the outer faces as quads (outward): the cubes most inside it, as many
    as its volume holds. Block, station and around data are -1."""
    lo = np.floor(surface.bounds[0] / pitch).astype(int)
    hi = np.ceil(surface.bounds[1] / pitch).astype(int)
    ii, jj, kk = np.meshgrid(*(np.arange(a, b) for a, b in zip(lo, hi)), indexing="ij")
    cells = np.column_stack([ii.ravel(), jj.ravel(), kk.ravel()])
    grid = np.stack(np.meshgrid(*[np.arange(SUBSAMPLES)] * 3, indexing="ij"), -1).reshape(-1, 3)
    offsets = (grid + 0.5) / SUBSAMPLES
    samples = ((cells[:, None, :] + offsets[None]) * pitch).reshape(-1, 3)
    fraction = surface.contains(samples).reshape(len(cells), -1).mean(axis=1)
    n_cells = max(int(round(float(surface.volume) / pitch ** 3)), 1)
    # most inside first; ties in lattice order, so the choice is reproducible
    order = np.lexsort((np.arange(len(cells)), -fraction))
    cells = cells[np.sort(order[:n_cells])]
    corner = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]])
    lattice = (cells[:, None, :] + corner[None]).reshape(-1, 3)
    nodes, inverse = np.unique(lattice, axis=0, return_inverse=True)
    hexes = inverse.reshape(-1, 8)
    faces = hexes[:, _FACES].reshape(-1, 4)
    key = np.sort(faces, axis=1)
    _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    quads = faces[first[counts == 1]]
    n_h, n_q, n_p = len(hexes), len(quads), len(nodes)
    minus = lambda n: np.full(n, -1, dtype=np.int64)  # noqa: E731
    return PartMesh(name, nodes * pitch, hexes.astype(np.int64), quads.astype(np.int64), minus(n_h), minus(n_h),
                    minus(n_q), minus(n_q), minus(n_p), minus(n_p), 0, 0,
                    info={"voxel_pitch_mm": pitch, "source_volume_mm3": float(surface.volume)})

