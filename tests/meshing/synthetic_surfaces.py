"""Synthetic rib-like closed surfaces the mesher did not make.

A rib stand-in: an elliptical section (height 2a along z, thickness 2b in the plane of the rib,
both varying along the rib) swept along a planar curved path (an elliptical arc of about 280 mm,
like a mid-level rib), with flat closed end caps, triangulated as a structured tube.
Variants: another triangulation (other counts, phase, diagonal direction), vertex noise, scale,
arbitrary rotation, mirror image.
"""
from __future__ import annotations

import numpy as np
import trimesh


def rib_path(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) and in-plane unit normals (n, 3) of the rib path at t in [0, 1]."""
    phi = np.deg2rad(-95.0 + 200.0 * t)
    p = np.column_stack([90.0 * np.cos(phi), 70.0 * np.sin(phi), np.zeros_like(phi)])
    dp = np.column_stack([-90.0 * np.sin(phi), 70.0 * np.cos(phi), np.zeros_like(phi)])
    tan = dp / np.linalg.norm(dp, axis=1, keepdims=True)
    normal = np.cross(tan, [0.0, 0.0, 1.0])
    return p, normal


def synthetic_rib(n_along: int = 160, n_around: int = 48, phase: float = 0.0, flip_diagonals: bool = False,
                  scale: float = 1.0, noise: float = 0.0, rotation_seed: int | None = None,
                  mirror: bool = False, seed: int = 0) -> trimesh.Trimesh:
    """Closed triangle surface of a rib stand-in (mm)."""
    t = np.linspace(0.0, 1.0, n_along)
    p, nrm = rib_path(t)
    a = 6.5 - 1.5 * t  # half height (mm)
    b = 3.2 - 1.0 * t + 0.6 * np.sin(np.pi * t)  # half thickness (mm)
    th = 2 * np.pi * (np.arange(n_around) + phase) / n_around
    z = np.array([0.0, 0.0, 1.0])
    ring = (p[:, None, :] + (b[:, None] * np.cos(th))[:, :, None] * nrm[:, None, :]
            + (a[:, None] * np.sin(th))[:, :, None] * z)
    verts = ring.reshape(-1, 3)
    idx = np.arange(n_along * n_around).reshape(n_along, n_around)
    i0, i1 = idx[:-1], idx[1:]
    j0, j1 = i0, np.roll(i0, -1, axis=1)
    k0, k1 = i1, np.roll(i1, -1, axis=1)
    if flip_diagonals:
        tris = np.concatenate([np.stack([j0, j1, k0], -1).reshape(-1, 3),
                               np.stack([j1, k1, k0], -1).reshape(-1, 3)])
    else:
        tris = np.concatenate([np.stack([j0, j1, k1], -1).reshape(-1, 3),
                               np.stack([j0, k1, k0], -1).reshape(-1, 3)])
    c0, c1 = len(verts), len(verts) + 1
    verts = np.vstack([verts, p[0], p[-1]])
    ring0, ring1 = idx[0], idx[-1]
    cap0 = np.column_stack([np.full(n_around, c0), np.roll(ring0, -1), ring0])
    cap1 = np.column_stack([np.full(n_around, c1), ring1, np.roll(ring1, -1)])
    faces = np.vstack([tris, cap0, cap1])
    mesh = trimesh.Trimesh(verts, faces, process=True)
    if mesh.volume < 0:
        mesh.invert()
    if noise:
        rng = np.random.default_rng(seed)
        mesh.vertices = mesh.vertices + mesh.vertex_normals * rng.uniform(-noise, noise, (len(mesh.vertices), 1))
    v = mesh.vertices * scale
    if mirror:
        v = v * np.array([-1.0, 1.0, 1.0])
    if rotation_seed is not None:
        v = v @ random_rotation(rotation_seed).T
    mesh = trimesh.Trimesh(v, mesh.faces, process=True)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def random_rotation(seed: int = 3) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def synthetic_cartilage(bend_radius: float, turn_deg: float = 70.0, straight: float = 15.0,
                        half_in_plane: float = 6.0, half_across: float = 4.0, spacing: float = 0.5,
                        n_around: int = 48) -> trimesh.Trimesh:
    """Closed triangle surface of a costal-cartilage stand-in (mm): an elliptical tube (half-sizes
    ``half_in_plane`` in the bend plane, ``half_across`` across it; a 12 x 8 mm cartilage) along
    a straight piece, a planar arc of ``bend_radius`` turning ``turn_deg`` and another straight
    piece (each ``straight`` mm), with flat end caps."""
    th = np.radians(turn_deg)
    s_arc = bend_radius * th
    s = np.linspace(0.0, 2 * straight + s_arc, int((2 * straight + s_arc) / spacing) + 1)
    a = np.clip((s - straight) / bend_radius, 0.0, th)          # heading angle along the path
    tan = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
    arc_end = np.array([straight + bend_radius * np.sin(th), bend_radius * (1 - np.cos(th)), 0.0])
    pts = np.where((s <= straight)[:, None], np.column_stack([s, 0 * s, 0 * s]),
                   np.where((s <= straight + s_arc)[:, None],
                            np.column_stack([straight + bend_radius * np.sin(a), bend_radius * (1 - np.cos(a)), 0 * s]),
                            arc_end + (s - straight - s_arc)[:, None] * tan))
    nrm = np.cross([0.0, 0.0, 1.0], tan)                         # in the bend plane, toward its centre
    phi = 2 * np.pi * np.arange(n_around) / n_around
    ring = (pts[:, None, :] + (half_in_plane * np.cos(phi))[None, :, None] * nrm[:, None, :]
            + (half_across * np.sin(phi))[None, :, None] * np.array([0.0, 0.0, 1.0]))
    idx = np.arange(len(s) * n_around).reshape(len(s), n_around)
    i0, i1 = idx[:-1], idx[1:]
    j1, k1 = np.roll(i0, -1, axis=1), np.roll(i1, -1, axis=1)
    tris = np.concatenate([np.stack([i0, j1, k1], -1).reshape(-1, 3), np.stack([i0, k1, i1], -1).reshape(-1, 3)])
    c0, c1 = len(s) * n_around, len(s) * n_around + 1
    verts = np.vstack([ring.reshape(-1, 3), pts[0], pts[-1]])
    cap0 = np.column_stack([np.full(n_around, c0), np.roll(idx[0], -1), idx[0]])
    cap1 = np.column_stack([np.full(n_around, c1), idx[-1], np.roll(idx[-1], -1)])
    mesh = trimesh.Trimesh(verts, np.vstack([tris, cap0, cap1]), process=True)
    if mesh.volume < 0:
        mesh.invert()
    return mesh
