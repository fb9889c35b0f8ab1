"""Belytschko-Lin-Tsay shell kernel: energy-consistent forces (NumPy reference), patch test, rigid rotation."""
import sys
from pathlib import Path

import numpy as np
import pytest

from ribwork.solver.elements.shell_bt import MAX_NIP, shell_bt_forces, through_thickness_rule
from ribwork.solver.materials import material_row
from ribwork.solver import examples as ex

sys.path.insert(0, str(Path(__file__).parent))  # --import-mode=importlib: reach the sibling reference module
from solver_reference import shell_power_reference  # noqa: E402

E, NU, RHO = 10.0, 0.3, 2.0e-6


def call(xyz, vel, omg, conn, dt, sig, t=0.5, nip=3, qr=0.0, shrf=5 / 6, qh=0.0, mat=None, state=None,
         scatter_to=None, split=()):
    ne = conn.shape[0]
    kind, row = material_row(mat if mat is not None else ex.elastic(1, RHO, E, NU))
    z, w = through_thickness_rule(nip, qr)
    nch = 3
    st = state or dict(back=np.zeros((ne, MAX_NIP, 6)), epsp=np.zeros((ne, MAX_NIP, 2)), hgq=np.zeros((ne, 5)),
                       eroded=np.zeros(ne, np.int8))
    fe = np.zeros((ne, 4, 6))
    dte, eint, ehg, err = np.zeros(ne), np.zeros(ne), np.zeros(ne), np.zeros(ne, np.int8)
    shell_bt_forces(xyz, vel, omg, conn, np.zeros(ne, np.int64), np.array([kind]), row[None], np.full(ne, RHO),
                    np.full(ne, np.sqrt(E / (RHO * (1 - NU ** 2)))), np.full(ne, t), np.full(ne, nip, np.int64),
                    np.zeros(ne, np.int64), z[None], w[None], np.full(ne, shrf), np.full(ne, qh), dt, sig,
                    st["back"], st["epsp"], st["hgq"], st["eroded"], fe, dte, eint, ehg, err, nch,
                    np.zeros((nch, 4, 8)), np.zeros((nch, 3, 3)), np.zeros((nch, 2, 4)), np.zeros((nch, 13)),
                    np.zeros((nch, 6)), *(() if scatter_to is None else (scatter_to,)), *split)
    return fe, dte, eint, err, st


def test_forces_added_to_the_nodes_are_the_gathered_forces_bit_for_bit():
    # one thread: the kernel's own sums per node (then added to the hexahedra's forces) must equal fe gathered by
    # the CSR gather to the last bit, on a distorted plate with a triangle (node 3 = node 4) and hourglass control
    import numba

    from ribwork.solver import integrate as ig

    rng = np.random.default_rng(8)
    m = ex.shell_plate(4, 3, 4.0, 3.0)
    xyz = m.node_xyz + 0.05 * rng.standard_normal(m.node_xyz.shape)
    conn = m.shell_nodes - 1
    conn[4, 3] = conn[4, 2]
    vel, omg = rng.standard_normal((2,) + xyz.shape) * 10.0 ** rng.integers(-6, 2, size=(2, len(xyz), 1))
    sig = rng.standard_normal((len(conn), MAX_NIP, 6)) * 1e-3
    fe, dte, eint, err, _ = call(xyz, vel, omg, conn, 1e-4, sig.copy(), qh=0.1)
    ptr, slot = ig.incidence_csr(conn, len(xyz))
    f_hex = rng.standard_normal(xyz.shape)  # stands for the hexahedra's forces at the nodes
    f_ref, mom_ref = f_hex.copy(), np.full(xyz.shape, np.nan)
    ig.gather_forces_moments(fe.reshape(-1, 6), ptr, slot, f_ref, mom_ref)
    s_nodal = np.zeros((len(xyz), 6))
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # as the time loop passes scatter_to: on one thread only
    try:
        _, dte2, eint2, _, _ = call(xyz, vel, omg, conn, 1e-4, sig.copy(), qh=0.1, scatter_to=s_nodal)
    finally:
        numba.set_num_threads(threads)
    f, mom = f_hex.copy(), np.full(xyz.shape, np.nan)
    ig.add_shell_nodal(s_nodal, f, mom)
    assert f.tobytes() == f_ref.tobytes() and mom.tobytes() == mom_ref.tobytes()
    assert dte2.tobytes() == dte.tobytes() and eint2.tobytes() == eint.tobytes()
    assert np.all(s_nodal == 0.0) and np.abs(mom_ref).max() > 0.0
    # the kernel's three chunks as three threads' ranges (ribwork.solver.integrate.split_scatter), the same bits
    layout = ig.split_scatter(conn, len(xyz), 3)
    assert 0 < layout.rows < conn.size
    buf = np.zeros((layout.rows, 6))
    call(xyz, vel, omg, conn, 1e-4, sig.copy(), qh=0.1, scatter_to=s_nodal, split=(layout.slot, buf))
    ig.add_split(buf, layout.node, layout.ptr, s_nodal)
    f, mom = f_hex.copy(), np.full(xyz.shape, np.nan)
    ig.add_shell_nodal(s_nodal, f, mom)
    assert f.tobytes() == f_ref.tobytes() and mom.tobytes() == mom_ref.tobytes() and np.all(buf == 0.0)


@pytest.mark.parametrize("qr", [0.0, 2.0])
def test_forces_are_minus_power_gradient(qr):
    # reference: solver_reference.shell_power_reference (frame and Jacobian-based gradients built from scratch);
    # for frozen stresses the nodal forces and moments are -dP/d(v, omega) exactly; tolerance 1e-10 relative
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = np.array([[0, 0, 0], [2.0, 0.1, 0.2], [2.2, 1.8, -0.1], [-0.1, 1.5, 0.1]]) + 0.05 * rng.standard_normal((4, 3))
        x = x @ np.linalg.qr(rng.standard_normal((3, 3)))[0].T  # arbitrary orientation
        # make the element planar (BT uses a flat projection; warped elements are outside this check)
        c = x.mean(0)
        nrm = np.cross(x[2] - x[0], x[3] - x[1])
        nrm /= np.linalg.norm(nrm)
        x = x - np.outer((x - c) @ nrm, nrm)
        nip = 5
        sig0 = np.zeros((1, MAX_NIP, 6))
        sig0[0, :nip] = rng.standard_normal((nip, 6)) * 0.01
        sig0[0, :, 2] = 0.0
        fe, *_ = call(x, np.zeros((4, 3)), np.zeros((4, 3)), np.arange(4)[None], 0.0, sig0.copy(), nip=nip, qr=qr)
        z, w = through_thickness_rule(nip, qr)
        grad = np.zeros((4, 6))
        for i in range(4):
            for c in range(6):
                v = np.zeros((4, 3))
                om = np.zeros((4, 3))
                (v if c < 3 else om)[i, c % 3] = 1.0
                grad[i, c] = shell_power_reference(x, v, om, sig0[0, :nip], z[:nip], w[:nip], 0.5, 5 / 6)
        np.testing.assert_allclose(fe[0], -grad, atol=1e-10 * np.abs(grad).max())


def test_through_thickness_rules_integrate_polynomials():
    # reference: Gauss with n points integrates degree 2n-1 exactly, Lobatto degree 2n-3 (Abramowitz & Stegun 25.4)
    for nip in range(1, 6):
        z, w = through_thickness_rule(nip, 0.0)
        for deg in range(2 * nip):
            assert np.sum(w * z ** deg) == pytest.approx((1 - (-1) ** (deg + 1)) / (deg + 1), abs=1e-13)
    for nip in range(2, 6):
        z, w = through_thickness_rule(nip, 2.0)
        assert z[0] == -1 and z[nip - 1] == 1
        for deg in range(2 * nip - 2):
            assert np.sum(w * z ** deg) == pytest.approx((1 - (-1) ** (deg + 1)) / (deg + 1), abs=1e-13)


def flat_mesh(n=4, seed=6, amp=0.2):
    g = np.arange(n + 1, dtype=float)
    X, Y = np.meshgrid(g, g, indexing="ij")
    xyz = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    conn = np.array([[idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]] for i in range(n) for j in range(n)])
    boundary = np.any((xyz[:, :2] == 0) | (xyz[:, :2] == n), axis=1)
    rng = np.random.default_rng(seed)
    xyz[~boundary, :2] += amp * rng.uniform(-1, 1, (np.sum(~boundary), 2))
    return xyz, conn, boundary


def test_membrane_patch_test_exact():
    # reference: linear in-plane velocity v = A x on a distorted flat patch gives the uniform plane-stress
    # increment of Hooke's law in every element and zero force on interior nodes; tolerance 1e-10 relative
    xyz, conn, boundary = flat_mesh()
    a = np.array([[1.0, 0.4], [-0.2, 0.6]]) * 1e-3
    vel = np.zeros_like(xyz)
    vel[:, :2] = xyz[:, :2] @ a.T
    ne = len(conn)
    sig = np.zeros((ne, MAX_NIP, 6))
    dt = 1.0
    # the mid-step geometry x - v dt/2 is an affine image of the patch, so the strain rate is uniform there too
    fe, *_ = call(xyz, vel, np.zeros_like(xyz), conn, dt, sig)
    xm = xyz - 0.5 * dt * vel
    lg = a @ np.linalg.inv(np.eye(2) - 0.5 * dt * a)  # velocity gradient w.r.t. mid-step coordinates
    d = 0.5 * (lg + lg.T)
    c = E / (1 - NU ** 2)
    s_exact = np.array([c * (d[0, 0] + NU * d[1, 1]), c * (d[1, 1] + NU * d[0, 0]), E / (1 + NU) * d[0, 1]])
    assert xm.shape == xyz.shape
    for k in range(3):
        # local frame e1 follows edge n1-n2 of each element, so compare invariants: trace, and von Mises
        tr = sig[:, k, 0] + sig[:, k, 1]
        vm = np.sqrt(sig[:, k, 0] ** 2 - sig[:, k, 0] * sig[:, k, 1] + sig[:, k, 1] ** 2 + 3 * sig[:, k, 3] ** 2)
        vm_ref = np.sqrt(s_exact[0] ** 2 - s_exact[0] * s_exact[1] + s_exact[1] ** 2 + 3 * s_exact[2] ** 2)
        np.testing.assert_allclose(tr, s_exact[0] + s_exact[1], rtol=1e-10)
        np.testing.assert_allclose(vm, vm_ref, rtol=1e-10)
    # force half of the patch test (dt = 0, stress frozen): the uniform global stress, written in each element's
    # co-rotational frame (e1 along edge n1-n2), must give zero resultant on interior nodes. (In a finite step
    # the edge-aligned frame of each element turns by O(D dt) between mid and end geometry, as in LS-DYNA's BT.)
    s_glob = np.array([[s_exact[0], s_exact[2]], [s_exact[2], s_exact[1]]])
    sig2 = np.zeros((ne, MAX_NIP, 6))
    for e, cn in enumerate(conn):
        e1 = xyz[cn[1], :2] - xyz[cn[0], :2]
        e1 /= np.linalg.norm(e1)
        r = np.array([e1, [-e1[1], e1[0]]])
        sl = r @ s_glob @ r.T
        sig2[e, :3, 0], sig2[e, :3, 1], sig2[e, :3, 3] = sl[0, 0], sl[1, 1], sl[0, 1]
    fe, *_ = call(xyz, vel, np.zeros_like(xyz), conn, 0.0, sig2)
    f = np.zeros((len(xyz), 6))
    np.add.at(f, conn.ravel(), fe.reshape(-1, 6))
    assert np.abs(f[~boundary]).max() < 1e-10 * np.abs(f[boundary]).max()


def test_rigid_rotation_360_stays_stress_free():
    # reference: a rigid-body motion must not strain the element (objectivity). A strip of 4 shells rotates
    # through 360 degrees about an oblique axis in 2000 exact rotation steps; with mid-step geometry the midpoint
    # rule maps the chord velocity to an exactly skew gradient (Cayley transform, Simo & Hughes, Computational
    # Inelasticity sec. 8.3), so stresses stay at round-off. Tolerance: stress below 1e-9 E (strain 1e-9),
    # against ~1e-3 E that end-of-step geometry would accumulate.
    n = 4
    xs = np.linspace(0, 4.0, n + 1)
    xyz0 = np.concatenate([np.stack([xs, np.zeros_like(xs), np.zeros_like(xs)], 1),
                           np.stack([xs, np.ones_like(xs), np.zeros_like(xs)], 1)])
    conn = np.array([[i, i + 1, n + 2 + i, n + 1 + i] for i in range(n)])
    axis = np.array([1.0, 0.5, 0.8])
    axis /= np.linalg.norm(axis)
    steps = 2000
    dth = 2 * np.pi / steps
    kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(dth) * kx + (1 - np.cos(dth)) * kx @ kx
    dt = 1e-3
    sig = np.zeros((n, MAX_NIP, 6))
    st = None
    x = xyz0.copy()
    for _ in range(steps):
        x_new = x @ rot.T
        vel = (x_new - x) / dt
        omg = np.tile(axis * 2 * np.tan(dth / 2) / dt, (len(x), 1))  # the rate the midpoint rule sees (Cayley)
        fe, _dte, _e, err, st = call(x_new, vel, omg, conn, dt, sig, state=st)
        x = x_new
    assert not err.any()
    np.testing.assert_allclose(x, xyz0, atol=1e-9)
    assert np.abs(sig).max() < 1e-9 * E


def test_degenerate_triangle_is_constant_strain():
    # reference: a BT quadrilateral with n3 = n4 reduces to the constant-strain triangle (its B1, B2 at the shared
    # node sum to the CST gradients), so a mesh of triangles reproduces a linear in-plane field exactly: uniform
    # stress (in invariants) and zero force on interior nodes; tolerance 1e-10
    xyz, quads, boundary = flat_mesh(seed=8)
    tris = np.concatenate([quads[:, [0, 1, 2, 2]], quads[:, [0, 2, 3, 3]]])
    a = np.array([[1.0, 0.4], [-0.2, 0.6]]) * 1e-3
    vel = np.zeros_like(xyz)
    vel[:, :2] = xyz[:, :2] @ a.T
    sig = np.zeros((len(tris), MAX_NIP, 6))
    call(xyz, vel, np.zeros_like(xyz), tris, 1e-6, sig)
    tr = sig[:, 0, 0] + sig[:, 0, 1]
    np.testing.assert_allclose(tr, tr[0], rtol=1e-9)
    fe, *_ = call(xyz, np.zeros_like(xyz), np.zeros_like(xyz), tris, 0.0, sig)
    f = np.zeros((len(xyz), 6))
    np.add.at(f, tris.ravel(), fe.reshape(-1, 6))
    assert np.abs(f[~boundary, :3]).max() < 1e-9 * np.abs(f[boundary, :3]).max()
