"""Centroidal axis of an elongated closed surface (a rib, a costal cartilage) by iterative slicing.

As in the paper's mapping method (Methods, "Mapping of Rib Variable Cortical Thickness"): a
provisional axis is cut by planes normal to it, the centroids of the cross-sections define a new
axis, and the process is repeated. The provisional axis comes from the surface alone: the
geodesic distance from one end of the part, whose level sets are close to cross-sections of a
tube, binned and averaged (a principal curve that, unlike a PCA line, follows a curved rib).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ribwork.errors import RibworkInputError


@dataclass(frozen=True)
class SurfaceArrays:
    """Plain arrays of a closed triangle surface used by the slicer."""

    vertices: np.ndarray  #: (n_vertices, 3) float, mm
    faces: np.ndarray  #: (n_faces, 3) int
    edges: np.ndarray  #: (n_edges, 2) int, unique undirected edges
    face_edges: np.ndarray  #: (n_faces, 3) int, index into ``edges`` of each face's edges

    @classmethod
    def from_trimesh(cls, mesh) -> "SurfaceArrays":
        return cls(
            vertices=np.asarray(mesh.vertices, dtype=float),
            faces=np.asarray(mesh.faces, dtype=np.int64),
            edges=np.asarray(mesh.edges_unique, dtype=np.int64),
            face_edges=np.asarray(mesh.faces_unique_edges, dtype=np.int64),
        )


@dataclass(frozen=True)
class Section:
    """One planar cross-section loop, counter-clockwise about the plane normal."""

    points: np.ndarray  #: (n, 3) float, mm, on the input surface
    uv: np.ndarray  #: (n, 2) float, mm, coordinates in the plane frame (u, v)
    area: float  #: mm^2
    centroid_uv: np.ndarray  #: (2,) mm
    second_moments: np.ndarray  #: (3,) Iuu, Ivv, Iuv about the centroid, mm^4


@dataclass(frozen=True)
class CentroidalAxis:
    """A polyline through the section centroids, sampled every ``spacing`` mm, with its ends
    extended to the extremities of the surface."""

    s: np.ndarray  #: (n,) arc length from end A, mm
    points: np.ndarray  #: (n, 3) mm
    tangents: np.ndarray  #: (n, 3) unit
    mean_section_area: float  #: mm^2

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Point (k, 3) and unit tangent (k, 3) at arc lengths ``s`` (k,)."""
        s = np.atleast_1d(np.asarray(s, float))
        p = np.column_stack([np.interp(s, self.s, self.points[:, i]) for i in range(3)])
        t = np.column_stack([np.interp(s, self.s, self.tangents[:, i]) for i in range(3)])
        return p, t / np.linalg.norm(t, axis=1, keepdims=True)

    def reversed(self) -> "CentroidalAxis":
        return CentroidalAxis(self.s[-1] - self.s[::-1], self.points[::-1].copy(),
                              -self.tangents[::-1].copy(), self.mean_section_area)


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (u, v) with u x v = normal."""
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def polygon_properties(uv: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Signed area, centroid (2,) and central second moments (Iuu, Ivv, Iuv) of a closed polygon."""
    x, y = uv[:, 0], uv[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = 0.5 * cross.sum()
    cx = ((x + x1) * cross).sum() / (6.0 * area)
    cy = ((y + y1) * cross).sum() / (6.0 * area)
    # Moments about the origin (Green's theorem), then shifted to the centroid.
    iyy_o = ((y * y + y * y1 + y1 * y1) * cross).sum() / 12.0  # integral of v^2
    ixx_o = ((x * x + x * x1 + x1 * x1) * cross).sum() / 12.0  # integral of u^2
    ixy_o = ((x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y) * cross).sum() / 24.0
    iuu = ixx_o - area * cx * cx
    ivv = iyy_o - area * cy * cy
    iuv = ixy_o - area * cx * cy
    return float(area), np.array([cx, cy]), np.array([iuu, ivv, iuv])


def _point_in_polygon(pt: np.ndarray, uv: np.ndarray) -> bool:
    x, y = uv[:, 0], uv[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    crosses = (y > pt[1]) != (y1 > pt[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = x + (pt[1] - y) * (x1 - x) / (y1 - y)
    return bool(np.count_nonzero(crosses & (pt[0] < xint)) % 2)


def slice_loops(surf: SurfaceArrays, origin: np.ndarray, normal: np.ndarray) -> list[np.ndarray]:
    """All closed loops where the plane (origin, normal) cuts the surface, each (n, 3)."""
    d = (surf.vertices - origin) @ normal
    d[d == 0.0] = 1e-12  # a vertex exactly on the plane counts as above it
    above = d > 0
    e = surf.edges
    side = above[surf.faces]
    cut_faces = np.flatnonzero(side.any(axis=1) & ~side.all(axis=1))
    if not len(cut_faces):
        return []
    fe = surf.face_edges[cut_faces]
    fe_vertices = e[fe]
    fc = above[fe_vertices[..., 0]] != above[fe_vertices[..., 1]]  # two of each cut face's edges
    # Each cut face joins its two crossing edges: a segment of the section.
    seg = fe[fc].reshape(-1, 2)
    edge_ids = np.unique(seg)
    local = np.full(len(e), -1, dtype=np.int64)
    local[edge_ids] = np.arange(len(edge_ids))
    seg = local[seg]
    n = len(edge_ids)
    nb = np.full((n, 2), -1, dtype=np.int64)
    fill = np.zeros(n, dtype=np.int64)
    for a, b in seg:  # small: one entry per cut triangle of one plane
        nb[a, fill[a]] = b
        fill[a] += 1
        nb[b, fill[b]] = a
        fill[b] += 1
    ee = e[edge_ids]
    d0, d1 = d[ee[:, 0]], d[ee[:, 1]]
    t = d0 / (d0 - d1)
    pts = surf.vertices[ee[:, 0]] + t[:, None] * (surf.vertices[ee[:, 1]] - surf.vertices[ee[:, 0]])
    visited = np.zeros(n, dtype=bool)
    loops = []
    for start in range(n):
        if visited[start]:
            continue
        order = [start]
        visited[start] = True
        prev, cur = -1, start
        while True:
            a, b = nb[cur]
            nxt = a if a != prev else b
            if nxt < 0 or visited[nxt]:
                break
            visited[nxt] = True
            order.append(nxt)
            prev, cur = cur, nxt
        if len(order) >= 3:
            loops.append(pts[order])
    return loops


def cross_section(surf: SurfaceArrays, origin: np.ndarray, normal: np.ndarray,
                  u: np.ndarray | None = None, max_offset: float | None = None) -> Section | None:
    """The section loop of the plane (origin, normal) that contains ``origin`` (or, failing that,
    whose centroid is nearest to it within ``max_offset`` mm); ``None`` if there is none.

    The loop is returned counter-clockwise about ``normal`` in the frame (u, v = normal x u).
    """
    normal = normal / np.linalg.norm(normal)
    if u is None:
        u, v = plane_basis(normal)
    else:
        u = u - (u @ normal) * normal
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
    best, best_dist = None, np.inf
    for loop in slice_loops(surf, origin, normal):
        uv = (loop - origin) @ np.column_stack([u, v])
        area, cen, mom = polygon_properties(uv)
        if area < 0:
            loop, uv, area, mom = loop[::-1], uv[::-1], -area, -mom  # moments change sign too
        if _point_in_polygon(np.zeros(2), uv):
            return Section(loop, uv, area, cen, mom)
        dist = float(np.linalg.norm(cen))
        if dist < best_dist:
            best, best_dist = Section(loop, uv, area, cen, mom), dist
    if best is not None and max_offset is not None and best_dist > max_offset:
        return None
    return best


def _local_linear_smooth(s: np.ndarray, x: np.ndarray, s_out: np.ndarray, bandwidth: float) -> np.ndarray:
    """Local linear regression (Gaussian weights) of x (n, 3) sampled at s, evaluated at s_out.
    Unlike a moving average it does not pull the ends of an open curve inwards."""
    w = np.exp(-0.5 * ((s_out[:, None] - s[None, :]) / bandwidth) ** 2)
    ds = s[None, :] - s_out[:, None]
    s0 = w.sum(1)
    s1 = (w * ds).sum(1)
    s2 = (w * ds * ds).sum(1)
    t0 = w @ x
    t1 = (w * ds) @ x
    det = s0 * s2 - s1 * s1
    det = np.where(np.abs(det) < 1e-12, 1e-12, det)
    return (s2[:, None] * t0 - s1[:, None] * t1) / det[:, None]


def _arc_length(points: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def _resample(points: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    s = _arc_length(points)
    n = max(int(round(s[-1] / spacing)) + 1, 4)
    s_new = np.linspace(0.0, s[-1], n)
    return s_new, np.column_stack([np.interp(s_new, s, points[:, i]) for i in range(3)])


def _tangents(points: np.ndarray) -> np.ndarray:
    t = np.gradient(points, axis=0)
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def provisional_axis(surf: SurfaceArrays, bin_width: float) -> np.ndarray:
    """Principal curve from geodesic level sets: (k, 3) points from one end to the other."""
    v, e = surf.vertices, surf.edges
    length = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
    n = len(v)
    graph = coo_matrix((np.r_[length, length], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])),
                       shape=(n, n)).tocsr()
    d0 = dijkstra(graph, indices=0)
    end_a = int(np.argmax(d0))
    da = dijkstra(graph, indices=end_a)
    f = surf.faces
    tri = v[f]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    fd = da[f].mean(axis=1)
    n_bins = max(int(fd.max() / bin_width), 6)
    idx = np.minimum((fd / fd.max() * n_bins).astype(int), n_bins - 1)
    w = np.bincount(idx, weights=area, minlength=n_bins)
    cen = np.column_stack([np.bincount(idx, weights=area * tri.mean(1)[:, i], minlength=n_bins)
                           for i in range(3)])
    ok = w > 0
    return cen[ok] / w[ok, None]


def _extend_to_extremities(surf: SurfaceArrays, pts: np.ndarray, tan: np.ndarray,
                           radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Prolong both ends of the curve to the surface's extremities, following the curve's
    curvature there (a quadratic in arc length fitted over the last 3 section radii), so a
    tightly curved rib head keeps sections normal to its axis."""
    s = _arc_length(pts)
    pieces, tangents = [pts], [tan]
    for end in (0, 1):
        d = s - s[0] if end == 0 else s[-1] - s
        win = d <= 3.0 * radius
        if win.sum() < 4:
            win = np.argsort(d)[:4]
        coef = [np.polyfit(-d[win], pts[win, i], 2) for i in range(3)]  # parameter: distance outwards
        p_end = np.array([np.polyval(c, 0.0) for c in coef])
        t_end = np.array([np.polyval(np.polyder(c), 0.0) for c in coef])
        t_end /= np.linalg.norm(t_end)
        rel = surf.vertices - p_end
        along = rel @ t_end
        radial = np.linalg.norm(rel - along[:, None] * t_end, axis=1)
        # Only the end's own neighbourhood: a curved rib may come back across the tangent line.
        near = (radial < 3.0 * radius) & (along > -radius) & (np.linalg.norm(rel, axis=1) < 4.0 * radius)
        ext = max(float(along[near].max()) if near.any() else 0.0, 0.0)
        x = np.linspace(0.0, ext, max(int(np.ceil(ext / 0.5)), 1) + 1)[1:]
        # Follow the quadratic out to where it leaves the fitted window's plausibility (3 radii).
        x_c = np.minimum(x, 3.0 * radius)
        ext_pts = np.column_stack([np.polyval(c, x_c) for c in coef]) + (x - x_c)[:, None] * t_end
        ext_tan = np.column_stack([np.polyval(np.polyder(c), x_c) for c in coef])
        ext_tan /= np.linalg.norm(ext_tan, axis=1, keepdims=True)
        if end == 0:
            pieces.insert(0, ext_pts[::-1])
            tangents.insert(0, -ext_tan[::-1])
        else:
            pieces.append(ext_pts)
            tangents.append(ext_tan)
    pts, tan = np.vstack(pieces), np.vstack(tangents)
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
    return pts[keep], tan[keep]


def centroidal_axis(surf: SurfaceArrays, spacing: float = 1.0, n_iter: int = 3,
                    smoothing: float = 3.0, name: str = "surface", min_elongation: float = 4.0) -> CentroidalAxis:
    """Centroidal axis of an elongated closed surface.

    ``spacing``: distance between slicing planes (mm; the paper used 1 mm); ``n_iter``: number of
    slice-and-recentre passes; ``smoothing``: bandwidth (mm) of the local-linear smoothing of the
    centroids. Near each end (within 1.5 section radii) a plane normal to the axis cuts the end cap
    rather than a cross-section, so there the axis is the straight prolongation of the bulk's.
    Raises :class:`RibworkInputError` when the surface has no elongated axis.
    """
    size = float(np.linalg.norm(surf.vertices.max(0) - surf.vertices.min(0)))
    curve = provisional_axis(surf, bin_width=max(2.0 * spacing, size / 60.0))
    # A short part (the floating ribs' cartilage tips) still gets some 30 slices.
    spacing = min(spacing, max(_arc_length(curve)[-1] / 30.0, 0.1))
    areas = np.array([])
    for it in range(n_iter + 1):
        s, pts = _resample(curve, spacing)
        sm = _local_linear_smooth(s, pts, s, smoothing)
        tan = _tangents(sm)
        if it == n_iter:
            break
        cents, areas, s_ok = [], [], []
        for si, p, t in zip(s, sm, tan):
            sec = cross_section(surf, p, t, max_offset=None)
            if sec is None:
                continue
            u, v = plane_basis(t)
            c3 = p + sec.centroid_uv[0] * u + sec.centroid_uv[1] * v
            if np.linalg.norm(c3 - p) > 2.0 * np.sqrt(sec.area):
                continue
            cents.append(c3)
            areas.append(sec.area)
            s_ok.append(si)
        if len(cents) < 8:
            raise RibworkInputError(
                f"{name}: no elongated axis found (only {len(cents)} of {len(s)} slices normal to the "
                "provisional axis cut a single section); the mesher expects a rib-like, tube-shaped part."
            )
        cents, areas, s_ok = np.asarray(cents), np.asarray(areas), np.asarray(s_ok)
        radius = np.sqrt(np.median(areas) / np.pi)
        margin = min(1.5 * radius, 0.25 * (s_ok[-1] - s_ok[0]))
        keep = (s_ok > s_ok[0] + margin) & (s_ok < s_ok[-1] - margin) & (areas > 0.35 * np.median(areas))
        if keep.sum() < 4:
            raise RibworkInputError(
                f"{name}: not rib-like: the part is hardly longer than its section is wide; the mesher "
                "sweeps elongated, tube-shaped parts."
            )
        s_c = _arc_length(cents[keep])
        bulk = _local_linear_smooth(s_c, cents[keep], s_c, smoothing)
        bulk_tan = _tangents(_local_linear_smooth(s_c, cents[keep], s_c, 2.0 * smoothing))
        curve, _ = _extend_to_extremities(surf, bulk, bulk_tan, radius)
    mean_area = float(np.median(areas))
    pts, tan = sm, tan
    s = _arc_length(pts)
    length = s[-1]
    elongation = length / np.sqrt(mean_area)
    if elongation < min_elongation:
        raise RibworkInputError(
            f"{name}: not rib-like: axis length {length:.1f} mm is only {elongation:.1f} times the "
            f"section size (expected > {min_elongation:g}); the mesher sweeps elongated, tube-shaped parts."
        )
    return CentroidalAxis(s, pts, tan, mean_area)


def principal_axis(surf: SurfaceArrays, spacing: float = 1.0, smoothing: float = 6.0, name: str = "surface",
                   min_elongation: float = 2.0) -> CentroidalAxis:
    """Straight-sectioned axis of a plate-like part (the sternum) along its long principal axis.

    The iterative centroidal axis folds back on a flat, wide plate (the section planes of a
    short, wide part turn with every small centroid shift). Here every section plane is normal
    to the direction of largest spread of the surface (PCA of the area-weighted face centres),
    so the planes are parallel and can never cross; the axis points follow the (smoothed)
    section centroids, monotone along that direction. ``s`` is the distance along it (mm), so
    station spacings are the distances between section planes. Raises
    :class:`RibworkInputError` when the part has no long axis or the planes cut no sections.
    """
    tri = surf.vertices[surf.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    w = area / area.sum()
    fc = tri.mean(1)
    c = (w[:, None] * fc).sum(0)
    rel = fc - c
    vals, vecs = np.linalg.eigh((w[:, None] * rel).T @ rel)
    e = vecs[:, 2]
    if e[np.argmax(np.abs(e))] < 0:
        e = -e
    t = (surf.vertices - c) @ e
    t0, t1 = float(t.min()), float(t.max())
    length = t1 - t0
    n = max(int(np.ceil(length / spacing)) + 1, 16)
    ts = np.linspace(t0, t1, n)
    cents, areas, t_ok = [], [], []
    u, v = plane_basis(e)
    for x in ts[1:-1]:
        p = c + x * e
        sec = cross_section(surf, p, e, max_offset=None)
        if sec is None:
            continue
        cents.append(p + sec.centroid_uv[0] * u + sec.centroid_uv[1] * v)
        areas.append(sec.area)
        t_ok.append(x)
    if len(cents) < 8:
        raise RibworkInputError(
            f"{name}: no long axis found (only {len(cents)} of {n - 2} planes normal to the principal axis "
            "cut a section); the mesher expects an elongated part.")
    cents, areas, t_ok = np.asarray(cents), np.asarray(areas), np.asarray(t_ok)
    mean_area = float(np.median(areas))
    elongation = length / np.sqrt(mean_area)
    if elongation < min_elongation:
        raise RibworkInputError(
            f"{name}: not elongated: length {length:.1f} mm along the principal axis is only {elongation:.1f} "
            f"times the section size (expected > {min_elongation:g}).")
    # In-plane offsets of the centroids, smoothed along the axis and held constant beyond the
    # first and last sections.
    off = cents - c - ((cents - c) @ e)[:, None] * e
    off = _local_linear_smooth(t_ok, off, ts, smoothing)
    off[ts < t_ok[0]] = off[np.argmax(ts >= t_ok[0])]
    off[ts > t_ok[-1]] = off[len(ts) - 1 - np.argmax(ts[::-1] <= t_ok[-1])]
    off -= (off @ e)[:, None] * e
    pts = c + ts[:, None] * e + off
    return CentroidalAxis(ts - t0, pts, np.tile(e, (n, 1)), mean_area)
