"""Hexahedron (ELFORM 1, FB hourglass) kernel: NumPy reference and constant-strain patch test."""
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

from ribwork.solver.elements.hex8 import HG_BASE, _mode_sums, hex8_forces, hex_gradient
from ribwork.solver.materials import material_row
from ribwork.solver.model import Record
sys.path.insert(0, str(Path(__file__).parent))  # --import-mode=importlib: reach the sibling reference module
from solver_reference import XI, hex_element_reference, hex_gradient_gauss  # noqa: E402

E, NU, RHO = 10.0, 0.3, 2.0e-6  # GPa, -, kg/mm^3
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
G = E / (2 * (1 + NU))


def _mat():
    kind, row = material_row(Record("MAT_ELASTIC", {"mid": 1, "ro": RHO, "e": E, "pr": NU}))
    return np.array([kind]), row[None, :]


def _call(xyz, vel, conn, dt, sig, hgq, ihq=2, qh=0.1, q1=1.5, q2=0.06, scatter_to=None, eroded=None, split=()):
    ne = conn.shape[0]
    kinds, table = _mat()
    nch = 4
    fe = np.zeros((ne, 8, 3))
    dte = np.zeros(ne)
    out = dict(eint=np.zeros(ne), ehg=np.zeros(ne), evol=np.zeros(ne), err=np.zeros(ne, np.int8))
    hex8_forces(xyz, vel, conn, np.zeros(ne, np.int64), kinds, table, np.full(ne, RHO),
                np.full(ne, np.sqrt((LAM + 2 * G) / RHO)), np.full(ne, ihq, np.int64),
                np.full(ne, qh), q1, q2, dt, sig, np.zeros((ne, 6)), np.zeros((ne, 1)), hgq,
                np.zeros(ne, np.int8) if eroded is None else eroded, fe, dte, out["eint"], out["ehg"], out["evol"],
                out["err"], nch, np.zeros((nch, 8, 3)), np.zeros((nch, 8, 3)), np.zeros((nch, 3, 8)),
                np.zeros((nch, 4, 8)), np.zeros((nch, 6)), np.zeros((nch, 3)), np.zeros((nch, 4, 3)),
                *(() if scatter_to is None else (scatter_to,)), *split)
    return fe, dte, out


@pytest.mark.parametrize("ihq", [2, 5, 6])
def test_forces_added_to_the_nodes_are_the_gathered_forces_bit_for_bit(ihq):
    # one thread: the kernel's own sums into the nodal array must equal fe summed by the CSR gather to the last bit,
    # on a distorted block with an eroded element and a wedge (a node repeated in one element); and so must the
    # kernel's four chunks run as four threads' ranges (ribwork.solver.integrate.split_scatter: each adds to the
    # nodes it reaches first and buffers the rest for add_split), twice over (the buffer cleared between)
    from ribwork.solver import examples as ex
    from ribwork.solver import integrate as ig

    rng = np.random.default_rng(5)
    m = ex.hex_block(4, 3, 3, 4.0, 3.0, 3.0)
    xyz = m.node_xyz + 0.1 * rng.standard_normal(m.node_xyz.shape)
    conn = m.solid_nodes - 1
    conn[7, 3] = conn[7, 2]
    vel = rng.standard_normal(xyz.shape) * 10.0 ** rng.integers(-6, 2, size=(len(xyz), 1))
    eroded = np.zeros(len(conn), np.int8)
    eroded[5] = 1
    sig = rng.standard_normal((len(conn), 6)) * 1e-3
    hgq = rng.standard_normal((len(conn), 4, 3)) * 1e-4
    fe, dte, out = _call(xyz, vel, conn, 1e-4, sig.copy(), hgq.copy(), ihq=ihq, eroded=eroded.copy())
    ptr, slot = ig.incidence_csr(conn, len(xyz))
    gathered = np.full(xyz.shape, np.nan)
    ig.gather_forces(fe.reshape(-1, 3), ptr, slot, gathered)
    added = np.zeros(xyz.shape)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # as the time loop passes scatter_to: on one thread only
    try:
        _, dte2, out2 = _call(xyz, vel, conn, 1e-4, sig.copy(), hgq.copy(), ihq=ihq, scatter_to=added,
                              eroded=eroded.copy())
    finally:
        numba.set_num_threads(threads)
    assert added.tobytes() == gathered.tobytes()
    assert dte2.tobytes() == dte.tobytes() and out2["ehg"].tobytes() == out["ehg"].tobytes()
    assert np.abs(gathered).max() > 0.0
    layout = ig.split_scatter(conn, len(xyz), 4)
    assert 0 < layout.rows < conn.size and np.all(np.diff(layout.ptr) > 0) and layout.ptr[-1] == layout.rows
    buf = np.zeros((layout.rows, 3))
    for _ in range(2):
        added = np.zeros(xyz.shape)
        _call(xyz, vel, conn, 1e-4, sig.copy(), hgq.copy(), ihq=ihq, scatter_to=added, eroded=eroded.copy(),
              split=(layout.slot, buf))
        ig.add_split(buf, layout.node, layout.ptr, added)
        assert added.tobytes() == gathered.tobytes() and np.all(buf == 0.0)


def test_gradient_matches_gauss_quadrature():
    # reference: 2x2x2 Gauss integration of dN/dx det J, exact for trilinear maps; tolerance 1e-12 relative
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = XI * rng.uniform(0.5, 3.0, 3) + 0.25 * rng.standard_normal((8, 3))
        b = np.zeros((3, 8))
        vol = hex_gradient(x, b)
        b_ref, vol_ref = hex_gradient_gauss(x)
        assert vol == pytest.approx(vol_ref, rel=1e-12)
        np.testing.assert_allclose(b, b_ref, atol=1e-12 * np.abs(b_ref).max())


def test_mode_sums_are_the_base_vector_sums_bit_for_bit():
    # the written-out signs must be the rows of HG_BASE, summed in node order: equal to the last bit
    rng = np.random.default_rng(4)
    for _ in range(50):
        x = rng.standard_normal((8, 3)) * 10.0 ** rng.uniform(-3, 3)
        for c in range(3):
            sums = _mode_sums(x, c)
            for a in range(4):
                ref = 0.0
                for i in range(8):
                    ref += HG_BASE[a, i] * x[i, c]
                assert sums[a] == ref


@pytest.mark.parametrize("ihq", [2, 5])
def test_kernel_matches_numpy_reference(ihq):
    # reference: solver_reference.hex_element_reference (tensor algebra, Gauss gradient); tolerance 1e-11
    rng = np.random.default_rng(2)
    ne = 7
    xyz = np.concatenate([XI * rng.uniform(0.5, 2, 3) + 0.2 * rng.standard_normal((8, 3)) + 10 * e for e in range(ne)])
    conn = np.arange(8 * ne).reshape(ne, 8)
    vel = rng.standard_normal(xyz.shape)
    sig0 = rng.standard_normal((ne, 6)) * 0.01
    hgq0 = rng.standard_normal((ne, 4, 3)) * 1e-3 if ihq >= 4 else np.zeros((ne, 4, 3))
    dt = 1e-4
    sig, hgq = sig0.copy(), hgq0.copy()
    fe, dte, _ = _call(xyz, vel, conn, dt, sig, hgq, ihq=ihq)
    for e in range(ne):
        f_ref, s_ref, h_ref, dt_ref = hex_element_reference(xyz[conn[e]], vel[conn[e]], sig0[e], LAM, G, RHO, dt,
                                                            0.1, ihq >= 4, hgq0[e], 1.5, 0.06)
        np.testing.assert_allclose(sig[e], s_ref, rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose(fe[e], f_ref, rtol=1e-10, atol=1e-11 * np.abs(f_ref).max())
        np.testing.assert_allclose(hgq[e], h_ref, rtol=1e-11, atol=1e-16)
        assert dte[e] == pytest.approx(dt_ref, rel=1e-12)


def distorted_block(n=3, seed=3, amp=0.15):
    """(xyz, conn, boundary mask) of an n^3 block of unit hexes with interior nodes moved randomly."""
    g = np.arange(n + 1, dtype=float)
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    xyz = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    idx = np.arange((n + 1) ** 3).reshape(n + 1, n + 1, n + 1)
    conn = []
    for i in range(n):
        for j in range(n):
            for k in range(n):
                conn.append([idx[i, j, k], idx[i + 1, j, k], idx[i + 1, j + 1, k], idx[i, j + 1, k],
                             idx[i, j, k + 1], idx[i + 1, j, k + 1], idx[i + 1, j + 1, k + 1], idx[i, j + 1, k + 1]])
    boundary = np.any((xyz == 0) | (xyz == n), axis=1)
    rng = np.random.default_rng(seed)
    xyz[~boundary] += amp * rng.uniform(-1, 1, (np.sum(~boundary), 3))
    return xyz, np.array(conn, dtype=np.int64), boundary


def test_patch_test_constant_strain_exact():
    # reference: a linear velocity field v = A x must give the same stress C:sym(A) dt in every element of a
    # distorted patch, zero hourglass forces, and zero resultant force on interior nodes
    # (Flanagan & Belytschko 1981, "uniform strain" property); tolerance 1e-10 relative.
    xyz, conn, boundary = distorted_block()
    A = np.array([[1.0, 0.3, -0.2], [0.1, -0.5, 0.4], [0.25, 0.05, 0.7]]) * 1e-2
    vel = xyz @ A.T
    ne = conn.shape[0]
    for ihq in (2, 5):
        sig = np.zeros((ne, 6))
        fe, _dte, out = _call(xyz, vel, conn, 1.0, sig, np.zeros((ne, 4, 3)), ihq=ihq, q1=0.0, q2=0.0)
        lg = A @ np.linalg.inv(np.eye(3) - 0.5 * A)  # velocity gradient on the mid-step geometry, L (I - L/2)^-1
        d = 0.5 * (lg + lg.T)
        s_exact = LAM * np.trace(d) * np.eye(3) + 2 * G * d
        s_exact = np.array([s_exact[0, 0], s_exact[1, 1], s_exact[2, 2], s_exact[0, 1], s_exact[1, 2], s_exact[2, 0]])
        # the Jaumann term is second order (W sigma_old with sigma_old = 0), so the stress is exactly C:D
        np.testing.assert_allclose(sig, np.tile(s_exact, (ne, 1)), rtol=1e-10, atol=1e-10 * np.abs(s_exact).max())
        assert np.abs(out["ehg"]).max() < 1e-10 * np.abs(out["eint"]).max()
        f = np.zeros_like(xyz)
        np.add.at(f, conn.ravel(), fe.reshape(-1, 3))
        scale = np.abs(f[boundary]).max()
        assert np.abs(f[~boundary]).max() < 1e-10 * scale


def test_rigid_rotation_360_stays_stress_free(tmp_path):
    # reference: objectivity. A distorted block of hexahedra rotated rigidly through 360 degrees about an oblique
    # axis in 2000 exact steps keeps zero stress and zero hourglass force: the mid-step gradient of a rigid rotation
    # is exactly skew (Cayley property, Simo & Hughes 8.3); tolerance 1e-9 E (end-of-step gradients: ~1e-3 E)
    from ribwork.solver.verification import case_hex_rotation

    result = case_hex_rotation(tmp_path)
    assert result.passed, result.rows
