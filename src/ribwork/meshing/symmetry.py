"""Anatomical symmetry: mesh the left part and mirror it to the right when the surfaces mirror."""
from __future__ import annotations

import numpy as np

from ribwork.meshing.sweep import PartMesh

#: Node permutations that restore positive orientation after a reflection.
HEX_MIRROR_ORDER = np.array([0, 3, 2, 1, 4, 7, 6, 5])
QUAD_MIRROR_ORDER = np.array([0, 3, 2, 1])


def mirror_distance(left, right, n_samples: int = 2000) -> float:
    """Largest distance (mm) between the right surface and the mirror image (x -> -x) of the left
    one, both ways, on up to ``n_samples`` vertices of each (trimesh surfaces)."""
    import trimesh

    reflected = np.asarray(left.vertices) * np.array([-1.0, 1.0, 1.0])
    right_vertices = np.asarray(right.vertices)
    if reflected.shape == right_vertices.shape:
        # Same vertices (the parametric build's exact mirror images): every vertex of one surface is
        # a vertex of the other, so the distance below is 0 without the closest-point queries.
        a = reflected[np.lexsort(reflected.T)]
        b = right_vertices[np.lexsort(right_vertices.T)]
        if np.array_equal(a, b):
            return 0.0
    mirrored = left.copy()
    mirrored.vertices = reflected
    mirrored.invert()
    worst = 0.0
    for a, b in ((right, mirrored), (mirrored, right)):
        v = np.asarray(a.vertices)
        step = max(len(v) // n_samples, 1)
        _, d, _ = trimesh.proximity.closest_point(b, v[::step])
        worst = max(worst, float(d.max()))
    return worst


def mirror_part(part: PartMesh, name: str) -> PartMesh:
    """The mirror image (x -> -x) of a part mesh, with positive hexes and outward shells."""
    return PartMesh(name, part.points * np.array([-1.0, 1.0, 1.0]), part.hexes[:, HEX_MIRROR_ORDER],
                    part.quads[:, QUAD_MIRROR_ORDER], part.hex_block.copy(), part.hex_station.copy(),
                    part.quad_block.copy(), part.quad_station.copy(), part.point_station.copy(),
                    part.point_around.copy(), part.n_stations, part.n_section_nodes,
                    info={**part.info, "mirrored_from": part.name})
