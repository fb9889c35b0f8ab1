"""Nodal, boundary, rigid-body, joint and wall kernels against slow NumPy references (tolerance 1e-12 unless
stated); the serial twins must agree with the parallel kernels exactly."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ribwork.solver import integrate as ig
from ribwork.solver.loads import body_loads, rigid_walls
from ribwork.solver.rigid import joint_forces, rigid_body_properties, rigid_step

RNG = np.random.default_rng(11)


def test_gather_matches_add_at():
    # reference: np.add.at scatter of element forces onto nodes
    conn = RNG.integers(0, 30, size=(50, 8))
    fe = RNG.standard_normal((50, 8, 6))
    ptr, slot = ig.incidence_csr(conn, 30)
    ref = np.zeros((30, 6))
    np.add.at(ref, conn.ravel(), fe.reshape(-1, 6))
    f3 = np.zeros((30, 3))
    ig.gather_forces(np.ascontiguousarray(fe[..., :3]).reshape(-1, 3), ptr, slot, f3)
    np.testing.assert_allclose(f3, ref[:, :3], rtol=1e-12, atol=1e-12)
    f, mom = np.ones((30, 3)), np.zeros((30, 3))
    ig.gather_forces_moments(fe.reshape(-1, 6), ptr, slot, f, mom)
    np.testing.assert_allclose(f, 1 + ref[:, :3], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(mom, ref[:, 3:], rtol=1e-12, atol=1e-12)
    serial = ig.serial_twin(ig.gather_forces)
    f3s = np.zeros((30, 3))
    serial(np.ascontiguousarray(fe[..., :3]).reshape(-1, 3), ptr, slot, f3s)
    np.testing.assert_array_equal(f3s, f3)


@pytest.mark.parametrize("groups", [1, 2, 3, 7])
def test_split_scatter_sums_in_the_gathers_order_bit_for_bit(groups):
    # randomly numbered elements (nodes repeated within an element, ranges sharing most nodes): each range adds to
    # the nodes it reaches first and buffers the rest; add_split then adds the buffers in element order
    conn = RNG.integers(0, 40, size=(30, 8))
    fe = RNG.standard_normal((30, 8, 3)) * 10.0 ** RNG.integers(-8, 8, size=(30, 8, 1))
    ptr, slot = ig.incidence_csr(conn, 45)
    f_ref = np.full((45, 3), np.nan)
    ig.gather_forces(fe.reshape(-1, 3), ptr, slot, f_ref)
    layout = ig.split_scatter(conn, 45, groups)
    chunk = -(-30 // groups)
    for kernel in (ig.add_split, ig.serial_twin(ig.add_split)):
        f, buf = np.zeros((45, 3)), np.zeros((layout.rows, 3))
        for g in reversed(range(groups)):  # the ranges in any order: no range writes what another does
            for e in range(g * chunk, min(30, (g + 1) * chunk)):
                for i in range(8):
                    if layout.slot[e, i] >= 0:
                        buf[layout.slot[e, i]] = fe[e, i]
                    else:
                        f[conn[e, i]] += fe[e, i]
        kernel(buf, layout.node, layout.ptr, f)
        assert f.tobytes() == f_ref.tobytes() and np.all(buf == 0.0)
    assert (layout.rows == 0) == (groups == 1) and np.all(f_ref[40:] == 0.0)


def test_velocity_energy_and_position_updates():
    # reference: the central-difference formulas written with NumPy arrays
    n = 40
    v, fint, fext = RNG.standard_normal((3, n, 3))
    mass = RNG.uniform(1, 2, n)
    fixed = (RNG.uniform(size=(n, 3)) < 0.2).astype(np.int8)
    vv, vprev, acc = v.copy(), np.zeros((n, 3)), np.zeros((n, 3))
    assert ig.update_velocity(vv, vprev, acc, fint, fext, 1 / mass, fixed, 0.3, np.zeros(n)) == 0.0
    ref = np.where(fixed != 0, 0.0, v + (fint + fext) / mass[:, None] * 0.3)
    np.testing.assert_allclose(vv, ref, rtol=1e-12)
    np.testing.assert_array_equal(vprev, v)
    # mass-proportional damping D (LS-DYNA *DAMPING_GLOBAL), force -D m (v_old + v_new) / 2:
    # v_new = ((1 - D dt/2) v_old + dt a) / (1 + D dt/2); dissipated energy sum D m ((v_old + v_new)/2)^2 dt
    damp = RNG.uniform(0.0, 2.0, n)
    damp[:5] = 0.0
    vd, vp2, acc2 = v.copy(), np.zeros((n, 3)), np.zeros((n, 3))
    w = ig.update_velocity(vd, vp2, acc2, fint, fext, 1 / mass, fixed, 0.3, damp)
    h = 0.5 * damp[:, None] * 0.3
    ref_d = np.where(fixed != 0, 0.0, ((1 - h) * v + 0.3 * (fint + fext) / mass[:, None]) / (1 + h))
    np.testing.assert_allclose(vd, ref_d, rtol=1e-12)
    np.testing.assert_array_equal(vd[:5], vv[:5])  # undamped nodes: bit-identical to the undamped update
    vm = np.where(fixed != 0, 0.0, 0.5 * (v + ref_d))
    assert w == pytest.approx(np.sum(damp[:, None] * mass[:, None] * vm ** 2) * 0.3, rel=1e-12)
    ke, wb, wa = ig.kinetic_and_work(vv, vprev, mass, fext, 0.2, 0.4)
    assert ke == pytest.approx(0.5 * np.sum(mass[:, None] * vv * vprev), rel=1e-12)
    assert wb == pytest.approx(np.sum(fext * vprev) * 0.1, rel=1e-12)
    assert wa == pytest.approx(np.sum(fext * vv) * 0.2, rel=1e-12)
    x = RNG.standard_normal((n, 3))
    x_ref = x + 0.4 * vv
    ig.move_nodes(x, vv, 0.4)
    np.testing.assert_allclose(x, x_ref, rtol=1e-12)


def test_curve_and_loads():
    # reference: np.interp (constant extrapolation), and fext = sum of sf * curve(t) per (node, dof)
    cx = np.array([0.0, 1.0, 3.0, 0.0, 2.0])
    cy = np.array([0.0, 2.0, -1.0, 5.0, 5.0])
    ptr = np.array([0, 3, 5])
    for t in (-1.0, 0.0, 0.5, 1.0, 2.2, 3.0, 9.0):
        assert ig.curve_value(0, t, ptr, cx, cy) == pytest.approx(np.interp(t, cx[:3], cy[:3]), abs=1e-14)
    fext = np.zeros((4, 3))
    ig.nodal_loads(fext, 0.5, np.array([1, 1, 3]), np.array([2, 2, 0]), np.array([0, 1, 0]),
                   np.array([2.0, 1.0, -1.0]), ptr, cx, cy)
    ref = np.zeros((4, 3))
    ref[1, 2] = 2.0 * 1.0 + 5.0
    ref[3, 0] = -1.0
    np.testing.assert_allclose(fext, ref)
    mass = np.array([1.0, 2.0, 3.0, 4.0])
    body_loads(fext, mass, 0.5, np.array([2]), np.array([1]), np.array([-2.0]), ptr, cx, cy)
    ref[:, 2] += mass * -10.0
    np.testing.assert_allclose(fext, ref)


def test_prescribed_velocity_and_reaction():
    # reference: imposed v = sf * curve(t_mid); reaction m (v_imposed - v_free) / dt_avg
    v = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    vprev = v.copy()
    mass = np.array([2.0, 3.0])
    reaction = np.zeros(1)
    ig.apply_prescribed(v, vprev, np.zeros((2, 3)), np.zeros((2, 3)), mass, 0.5, 0.6, 0.2, 0.2, np.array([1]),
                        np.array([1]), np.array([0]), np.array([0]), np.array([3.0]), np.array([0.0]),
                        np.array([1e9]), np.array([0, 2]), np.array([0.0, 1.0]), np.array([1.0, 1.0]), reaction)
    assert v[1, 1] == 3.0 and v[0, 0] == 1.0
    assert reaction[0] == pytest.approx(3.0 * (3.0 - 2.0) / 0.2)


def test_prescribed_motions_sharing_curves_are_each_the_motion_alone():
    # the curve value looked up once per run of entries with the same curve: every entry must get what it gets when
    # imposed alone (bit for bit), for velocity, acceleration and displacement entries on two curves
    x0 = RNG.standard_normal((4, 3))
    x = x0 + 0.01 * RNG.standard_normal((4, 3))
    v = RNG.standard_normal((4, 3))
    mass = RNG.uniform(1, 2, 4)
    node, dof = np.array([0, 1, 2, 3, 1, 2]), np.array([0, 1, 2, 0, 2, 0])
    vad, curve = np.array([0, 1, 2, 2, 0, 1]), np.array([0, 0, 0, 1, 1, 0])
    sf, birth, death = RNG.uniform(0.5, 2, 6), np.zeros(6), np.full(6, 1e9)
    ptr, cx, cy = np.array([0, 3, 5]), np.array([0.0, 0.4, 1.0, 0.0, 1.0]), np.array([0.0, 2.0, 1.0, 1.0, -1.0])
    args = (0.45, 0.5, 0.1, 0.08)
    v_all, reaction = v.copy(), np.zeros(6)
    ig.apply_prescribed(v_all, v.copy(), x, x0, mass, *args, node, dof, vad, curve, sf, birth, death, ptr, cx, cy,
                        reaction)
    for k in range(6):
        v_one, r_one = v.copy(), np.zeros(1)
        one = slice(k, k + 1)
        ig.apply_prescribed(v_one, v.copy(), x, x0, mass, *args, node[one], dof[one], vad[one], curve[one], sf[one],
                            birth[one], death[one], ptr, cx, cy, r_one)
        assert v_all[node[k], dof[k]] == v_one[node[k], dof[k]] and reaction[k] == r_one[0]
    u_new = sf[2] * (2.0 - (0.5 - 0.4) / 0.6)  # curve 0 at t_new = 0.5
    assert v_all[2, 2] == pytest.approx((x0[2, 2] + u_new - x[2, 2]) / 0.1, rel=1e-12)


def test_joint_forces_reference():
    # reference: f = k (x_b - x_a) + c (v_b - v_a) on a, -f on b; energy 1/2 k |d|^2
    x, v = RNG.standard_normal((2, 6, 3))
    ja, jb = np.array([0, 2]), np.array([1, 5])
    k, c = np.array([3.0, 4.0]), np.array([0.5, 0.0])
    fint, jf = np.zeros((6, 3)), np.zeros((2, 3))
    energy = joint_forces(x, v, fint, ja, jb, k, c, jf)
    ref = np.zeros((6, 3))
    e_ref = 0.0
    for a, b, kk, cc in zip(ja, jb, k, c):
        f = kk * (x[b] - x[a]) + cc * (v[b] - v[a])
        ref[a] += f
        ref[b] -= f
        e_ref += 0.5 * kk * np.sum((x[b] - x[a]) ** 2)
    np.testing.assert_allclose(fint, ref, rtol=1e-12)
    assert energy == pytest.approx(e_ref, rel=1e-12)


def test_rigid_wall_reference():
    # reference: nodes predicted behind the plane get v -= (gap / dt) n; wall force = -sum m dv / dt_avg n
    x = np.array([[0.1, 0.0, 0.0], [0.05, 1.0, 0.0], [2.0, 0.0, 0.0]])
    v = np.array([[-1.0, 0.3, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    mass = np.array([1.0, 2.0, 3.0])
    dt = 0.2
    v_ref = v.copy()
    v0 = v.copy()
    f_ref = np.zeros(3)
    for i in range(3):
        gap = x[i, 0] + v[i, 0] * dt
        if gap < 0:
            v_ref[i, 0] -= gap / dt
            f_ref[0] -= mass[i] * (-gap / dt) / dt
    wf = np.zeros((1, 3))
    lost = rigid_walls(x, v, mass, dt, dt, np.array([0, 3]), np.arange(3), np.zeros((1, 3)),
                       np.array([[1.0, 0, 0]]), np.zeros(1), np.zeros(1), wf)
    np.testing.assert_allclose(v, v_ref, rtol=1e-12)
    np.testing.assert_allclose(wf[0], f_ref, rtol=1e-12)
    assert lost == pytest.approx(0.5 * np.sum(mass * (v0[:, 0] ** 2 - v_ref[:, 0] ** 2)), rel=1e-12)


def test_rigid_step_torque_free_rotation_reference():
    # reference: torque-free rigid body, NumPy/scipy integration of the same scheme (L constant, omega from the
    # inertia at the mid-step orientation, R <- exp(omega dt) R, scipy Rotation for exp) over 200 steps; tolerance 1e-10
    xyz = RNG.standard_normal((8, 3)) * np.array([3.0, 1.0, 0.5])
    mass = RNG.uniform(1, 2, 8)
    mb, xc, i0, r0 = rigid_body_properties(xyz, mass, np.zeros(8), [np.arange(8)])
    w0 = np.array([0.3, -0.2, 0.5])
    x = xyz.copy()
    v = xc[0] + np.zeros((8, 3))
    v = np.cross(w0, xyz - xc[0])
    omega = np.zeros((8, 3))
    zeros = np.zeros((8, 3))
    state = dict(xc=xc.copy(), vc=np.zeros((1, 3)), rot=np.eye(3)[None].copy(), l=(i0[0] @ w0)[None].copy(),
                 w=np.zeros((1, 3)), f=np.zeros((1, 6)))
    rot_ref, l_ref = np.eye(3), i0[0] @ w0
    dt = 0.05
    for _ in range(200):
        rigid_step(x, v, omega, zeros, zeros, zeros, np.array([0, 8]), np.arange(8), r0, mb, i0, state["xc"],
                   state["vc"], state["rot"], state["l"], state["w"], state["f"], np.zeros((1, 3), np.int8),
                   np.zeros((1, 3), np.int8), np.zeros((1, 6)), np.zeros((1, 6), np.int8), np.zeros((1, 3)), dt,
                   dt)
        x += v * dt
        w_ref = np.linalg.solve(rot_ref @ i0[0] @ rot_ref.T, l_ref)
        r_half = Rotation.from_rotvec(w_ref * dt / 2).as_matrix() @ rot_ref
        w_ref = np.linalg.solve(r_half @ i0[0] @ r_half.T, l_ref)
        rot_ref = Rotation.from_rotvec(w_ref * dt).as_matrix() @ rot_ref
    np.testing.assert_allclose(state["rot"][0], rot_ref, atol=1e-10)
    np.testing.assert_allclose(x, xc[0] + r0 @ rot_ref.T, atol=1e-10)
    # physics: kinetic energy 1/2 w.L of a torque-free body is conserved; the second-order scheme keeps it to 1 %
    # over 6 rad of tumbling at 0.03 rad per step
    w_end = state["w"][0]
    assert 0.5 * w_end @ state["l"][0] == pytest.approx(0.5 * w0 @ (i0[0] @ w0), rel=1e-2)
