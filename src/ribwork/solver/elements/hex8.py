"""8-node hexahedron, one-point (uniform strain) integration with Flanagan-Belytschko hourglass
control, as LS-DYNA ELFORM 1.

Formulation (Flanagan & Belytschko, IJNME 17 (1981) 679-706):

* uniform-strain gradient ``B[i, I] = dV/dx_iI`` (the volume-averaged shape function gradient
  times the volume), computed in closed form; it reproduces linear velocity fields exactly on any
  hexahedron, so the constant-strain patch test is exact;
* hourglass shape vectors ``gamma[a, I] = h[a, I] - (h[a] . x_j) B[j, I] / V`` for the four base
  vectors h (xi*eta, eta*zeta, zeta*xi, xi*eta*zeta); they are orthogonal to linear fields, so
  hourglass forces vanish for them;
* viscous form (IHQ 1, 2, 3): f = -a_h sum_a q_a gamma_a, a_h = QH rho c V^(2/3) / 4;
* stiffness form (IHQ 4, 5): dQ_a = k q_a dt, f = -sum_a Q_a gamma_a, k = QH (lambda + 2G) B:B / (3 V); the
  stored Q_a are turned with the element's spin each step (Q += dt W Q), so a rotating element keeps them.
  (IHQ 1 and 2/3 are treated alike, as are 4 and 5; LS-DYNA's "exact volume" variants differ only
  for strongly warped elements.)
* assumed-strain co-rotational stiffness (IHQ 6; Belytschko & Bindeman, CMAME 104 (1993) 31-67): see
  :func:`_assumed_strain_hourglass`; with QM = 1 an elastic element aligned with its edges bends exactly.
* stresses update in Jaumann-rotated rate form with the velocity gradient of the mid-step geometry,
  L_mid = L (I - dt/2 L)^-1 with L = v_iI B_jI / V on the end geometry (exact for the uniform part of the motion,
  so a rigid rotation leaves the stress unchanged); nodal forces, hourglass and time step use the end geometry;
  bulk viscosity q = rho l (Q1^2 l tr(D)^2 - Q2 c tr(D)) for tr(D) < 0,
  l = V^(1/3) (LS-DYNA Theory Manual, "Bulk viscosity");
* stable step of the element l_e / (Q + sqrt(Q^2 + c^2)), l_e = V / A_max (largest face area),
  Q = Q2 c + Q1^2 l |tr(D)| in compression.

The kernel writes element nodal forces into a per-element buffer ``fe``, or adds them to the nodes as it goes in
the order in which :func:`ribwork.solver.integrate.gather_forces` would sum ``fe`` per node (the time loop's way;
on more threads with the layout of :func:`ribwork.solver.integrate.split_scatter`, so that no two threads add to
one node).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ribwork.solver.materials import (KIND_PLASTIC_KINEMATIC, KIND_RIGID, P_BETA, P_E, P_EP, P_FS, P_G, P_LAM,
                                      P_NU, P_RATE_WINDOW, P_SIGY, P_SRC, P_VP)
from ribwork.solver.materials.elastic import elastic_update
from ribwork.solver.materials.mat003 import effective_rate, elastic_trial, filtered_rate, mat003_update_at

# natural coordinates of the 8 nodes (LS-DYNA / FB numbering)
XI = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
               [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=np.float64)
# hourglass base vectors h_a (4, 8): xi*eta, eta*zeta, zeta*xi, xi*eta*zeta
HG_BASE = np.stack([XI[:, 0] * XI[:, 1], XI[:, 1] * XI[:, 2], XI[:, 2] * XI[:, 0],
                    XI[:, 0] * XI[:, 1] * XI[:, 2]])
# the six faces (node indices, counter-clockwise seen from outside)
FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]],
                 dtype=np.int64)

ERR_NONE, ERR_NEGATIVE_VOLUME = 0, 1
IHQ_ASSUMED_STRAIN = 6  # Belytschko-Bindeman assumed-strain co-rotational stiffness
# the hourglass mode (row of HG_BASE) whose base vector lacks natural coordinate m: xi -> eta*zeta, eta -> zeta*xi,
# zeta -> xi*eta
MODE_WITHOUT = (1, 2, 0)


@njit(cache=True, inline="always")
def _fb_term(y, z, p1, p2, p3, p4, p5, p7):
    """FB's closed-form dV/dx_c of node 1, with nodes 2..8 renamed ``p1..p7`` (node ``p6`` does not enter); ``y``,
    ``z`` the eight nodes' coordinates (tuples) of the two components after c in cyclic order."""
    y1, y2, y3, y4, y5, y7 = y[p1], y[p2], y[p3], y[p4], y[p5], y[p7]
    z1, z2, z3, z4, z5, z7 = z[p1], z[p2], z[p3], z[p4], z[p5], z[p7]
    return (y1 * ((z5 - z2) - (z3 - z4)) + y2 * (z1 - z3) + y3 * ((z2 - z7) - (z4 - z1))
            + y4 * ((z7 - z5) - (z1 - z3)) + y5 * (z4 - z1) + y7 * (z3 - z4)) / 12.0


@njit(cache=True, inline="always")
def hex_gradient(x, b):
    """Closed-form uniform gradient ``b`` (3, 8) = dV/dx of the hexahedron with nodes ``x`` (8, 3);
    returns the exact volume V = sum_I b[0, I] x[I, 0].

    Node I's column is node 1's formula on the nodes renumbered so that I takes node 1's role (FB 1981, Table 1),
    written out with literal node indices on the 24 coordinates read once into tuples: the compiler must assume
    that a store into ``b`` may change ``x``, so formulas reading ``x`` itself would reload every coordinate after
    each store and could not share the differences that several columns have in common."""
    c0 = (x[0, 0], x[1, 0], x[2, 0], x[3, 0], x[4, 0], x[5, 0], x[6, 0], x[7, 0])
    c1 = (x[0, 1], x[1, 1], x[2, 1], x[3, 1], x[4, 1], x[5, 1], x[6, 1], x[7, 1])
    c2 = (x[0, 2], x[1, 2], x[2, 2], x[3, 2], x[4, 2], x[5, 2], x[6, 2], x[7, 2])
    b[0, 0] = _fb_term(c1, c2, 1, 2, 3, 4, 5, 7)
    b[1, 0] = _fb_term(c2, c0, 1, 2, 3, 4, 5, 7)
    b[2, 0] = _fb_term(c0, c1, 1, 2, 3, 4, 5, 7)
    b[0, 1] = _fb_term(c1, c2, 2, 3, 0, 5, 6, 4)
    b[1, 1] = _fb_term(c2, c0, 2, 3, 0, 5, 6, 4)
    b[2, 1] = _fb_term(c0, c1, 2, 3, 0, 5, 6, 4)
    b[0, 2] = _fb_term(c1, c2, 3, 0, 1, 6, 7, 5)
    b[1, 2] = _fb_term(c2, c0, 3, 0, 1, 6, 7, 5)
    b[2, 2] = _fb_term(c0, c1, 3, 0, 1, 6, 7, 5)
    b[0, 3] = _fb_term(c1, c2, 0, 1, 2, 7, 4, 6)
    b[1, 3] = _fb_term(c2, c0, 0, 1, 2, 7, 4, 6)
    b[2, 3] = _fb_term(c0, c1, 0, 1, 2, 7, 4, 6)
    b[0, 4] = _fb_term(c1, c2, 7, 6, 5, 0, 3, 1)
    b[1, 4] = _fb_term(c2, c0, 7, 6, 5, 0, 3, 1)
    b[2, 4] = _fb_term(c0, c1, 7, 6, 5, 0, 3, 1)
    b[0, 5] = _fb_term(c1, c2, 4, 7, 6, 1, 0, 2)
    b[1, 5] = _fb_term(c2, c0, 4, 7, 6, 1, 0, 2)
    b[2, 5] = _fb_term(c0, c1, 4, 7, 6, 1, 0, 2)
    b[0, 6] = _fb_term(c1, c2, 5, 4, 7, 2, 1, 3)
    b[1, 6] = _fb_term(c2, c0, 5, 4, 7, 2, 1, 3)
    b[2, 6] = _fb_term(c0, c1, 5, 4, 7, 2, 1, 3)
    b[0, 7] = _fb_term(c1, c2, 6, 5, 4, 3, 2, 0)
    b[1, 7] = _fb_term(c2, c0, 6, 5, 4, 3, 2, 0)
    b[2, 7] = _fb_term(c0, c1, 6, 5, 4, 3, 2, 0)
    vol = 0.0
    for node in range(8):
        vol += b[0, node] * c0[node]
    return vol


@njit(cache=True, inline="always")
def _max_face_area(x):
    """Largest face area (the norm of half the diagonals' cross product); one square root, of the largest square."""
    amax2 = 0.0
    for f in range(6):
        a, b, c, d = FACES[f, 0], FACES[f, 1], FACES[f, 2], FACES[f, 3]
        d1x, d1y, d1z = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
        d2x, d2y, d2z = x[d, 0] - x[b, 0], x[d, 1] - x[b, 1], x[d, 2] - x[b, 2]
        cx = d1y * d2z - d1z * d2y
        cy = d1z * d2x - d1x * d2z
        cz = d1x * d2y - d1y * d2x
        area2 = cx * cx + cy * cy + cz * cz
        if area2 > amax2:
            amax2 = area2
    return 0.5 * math.sqrt(amax2)


@njit(cache=True, inline="always")
def _mode_sums(x, c):
    """(h_a . x_c) for the four hourglass base vectors (rows of HG_BASE) and coordinate ``c`` of the nodes ``x``
    (8, 3), the signs written out: a product with +-1 is exact, so these are the sums sum_i HG_BASE[a, i] x[i, c]
    in the same order, without the 32 multiplications and the loads of the base vectors."""
    x0, x1, x2, x3, x4, x5, x6, x7 = x[0, c], x[1, c], x[2, c], x[3, c], x[4, c], x[5, c], x[6, c], x[7, c]
    return (x0 - x1 + x2 - x3 + x4 - x5 + x6 - x7,  # xi*eta
            x0 + x1 - x2 - x3 - x4 - x5 + x6 + x7,  # eta*zeta
            x0 - x1 - x2 + x3 - x4 + x5 + x6 - x7,  # zeta*xi
            -x0 + x1 - x2 + x3 + x4 - x5 + x6 - x7)  # xi*eta*zeta


@njit(cache=True, inline="always")
def _skip(fe, dte, e):
    """No force and no step limit from element ``e`` (eroded, rigid or inverted)."""
    for i in range(8):
        fe[e, i, 0] = 0.0
        fe[e, i, 1] = 0.0
        fe[e, i, 2] = 0.0
    dte[e] = 1.0e30


@njit(cache=True, parallel=True)
def hex8_forces(xyz, vel, conn, emat, mat_kind, mat_p, e_rho, e_c, e_ihq, e_qh, q1, q2, dt,
                sig, back, epsp, hgq, eroded, fe, dte, eint, ehg, evol, err,
                n_chunks, s_x, s_v, s_b, s_g, s_d, s_w, s_h, scatter_to=None, split_slot=None, split_buf=None):
    """Internal + hourglass nodal forces of all hexahedra for one step.

    Inputs: ``xyz``, ``vel`` (n_nodes, 3) end-of-step positions (mm) and mid-step velocities (mm/ms);
    ``conn`` (n_el, 8) 0-based nodes; ``emat`` (n_el,) row in ``mat_kind``/``mat_p``;
    ``e_rho``, ``e_c`` (n_el,) density (kg/mm^3, including any mass scaling) and wave speed (mm/ms);
    ``e_ihq``, ``e_qh`` (n_el,) hourglass type and coefficient; ``q1``, ``q2`` bulk viscosity;
    ``dt`` the step just taken (ms; 0 for the initial force evaluation).
    State updated in place: ``sig``, ``back`` (n_el, 6) GPa, ``epsp`` (n_el, 2) effective plastic strain and
    filtered effective strain rate (1/ms; (n_el, 1): Cowper-Symonds on the unfiltered rate), ``hgq`` (n_el, 4, 3)
    stiffness-hourglass forces (kN), ``eroded`` (n_el,) int8 (set when epsp >= FS), ``eint``, ``ehg``
    (n_el,) accumulated internal and hourglass energy (kN*mm = J).
    Outputs: ``fe`` (n_el, 8, 3) element nodal forces (kN, acting on the nodes), ``dte`` (n_el,)
    stable step (ms), ``evol`` (n_el,) volume (mm^3), ``err`` (n_el,) int8 error code.
    Scratch (n_chunks, ...) arrays ``s_*`` are per-chunk workspaces so that nothing is allocated: ``s_x``, ``s_v``
    (8, 3) node coordinates and velocities, ``s_b`` (3, 8) gradient, ``s_g`` (4, 8) hourglass shape vectors,
    ``s_d`` (6,) strain rate, ``s_w`` (3,) spin, ``s_h`` (4, 3) hourglass mode forces.
    ``scatter_to`` (n_nodes, 3), only on one thread: the element forces are added to it node by node instead of
    being written to ``fe`` (it is not written then). The elements go in order, so each node receives its forces in
    the order in which :func:`ribwork.solver.integrate.gather_forces` sums ``fe`` (element by element, local node
    by local node), and a zeroed ``scatter_to`` ends with the same bits as the gather, without ``fe`` written and
    read back. With more threads two chunks could add to one node at once, so there ``split_slot`` (n_el, 8) and
    ``split_buf`` come with it (:func:`ribwork.solver.integrate.split_scatter`, one chunk per thread): a
    contribution with a row >= 0 is written to that row of ``split_buf`` instead, for
    :func:`ribwork.solver.integrate.add_split` to add in order after the kernel, again with the gather's bits. One
    thread passes an empty ``split_slot`` (0, 8), so that every thread count runs the same compiled kernel.
    """
    n_el = conn.shape[0]
    chunk = (n_el + n_chunks - 1) // n_chunks
    # an empty split_slot buffers nothing: one thread passes one, so that one compiled kernel serves every thread
    # count (each distinct argument type is another compilation of this kernel, some 10-20 s)
    buffered = False
    if split_slot is not None:
        buffered = split_slot.shape[0] > 0
    for ch in prange(n_chunks):
        # chunks far apart in the scratch rows: two threads' workspaces never share a cache line, however few
        # the chunks
        row = ch * (s_x.shape[0] // n_chunks)
        x = s_x[row]
        v = s_v[row]
        b = s_b[row]
        gam = s_g[row]
        d = s_d[row]
        w = s_w[row]
        mode_force = s_h[row]
        for e in range(ch * chunk, min(n_el, (ch + 1) * chunk)):
            if eroded[e] != 0:
                _skip(fe, dte, e)
                continue
            if mat_kind[emat[e]] == KIND_RIGID:
                # rigid-body elements carry no stress; their nodes move with the body (ribwork.solver.rigid)
                _skip(fe, dte, e)
                continue
            for i in range(8):
                n = conn[e, i]
                for c in range(3):
                    x[i, c] = xyz[n, c]
                    v[i, c] = vel[n, c]
            vol = hex_gradient(x, b)
            evol[e] = vol
            if not vol > 0.0:
                err[e] = ERR_NEGATIVE_VOLUME
                _skip(fe, dte, e)
                continue
            inv = 1.0 / vol
            m = emat[e]
            kind = mat_kind[m]
            qh = e_qh[e]
            hourglass = qh > 0.0 and kind != KIND_RIGID
            # one pass over the nodes for everything built from the gradient and the velocities: the velocity
            # gradient on the end geometry, L_ij = sum_I v_iI b_jI / V, and with hourglass control the
            # Flanagan-Belytschko shape vectors gam_a, the mode rates q_ac = sum_I v_cI gam_aI and B:B (every sum
            # over the nodes in node order, as separate loops would take it)
            l00 = l01 = l02 = l10 = l11 = l12 = l20 = l21 = l22 = 0.0
            q00 = q01 = q02 = q10 = q11 = q12 = q20 = q21 = q22 = q30 = q31 = q32 = 0.0
            bb = 0.0
            if hourglass:
                hx = _mode_sums(x, 0)
                hy = _mode_sums(x, 1)
                hz = _mode_sums(x, 2)
            else:
                hx = hy = hz = (0.0, 0.0, 0.0, 0.0)
            for i in range(8):
                b0, b1, b2 = b[0, i], b[1, i], b[2, i]
                v0, v1, v2 = v[i, 0], v[i, 1], v[i, 2]
                l00 += v0 * b0
                l01 += v0 * b1
                l02 += v0 * b2
                l10 += v1 * b0
                l11 += v1 * b1
                l12 += v1 * b2
                l20 += v2 * b0
                l21 += v2 * b1
                l22 += v2 * b2
                if hourglass:
                    g0 = HG_BASE[0, i] - (hx[0] * b0 + hy[0] * b1 + hz[0] * b2) * inv
                    g1 = HG_BASE[1, i] - (hx[1] * b0 + hy[1] * b1 + hz[1] * b2) * inv
                    g2 = HG_BASE[2, i] - (hx[2] * b0 + hy[2] * b1 + hz[2] * b2) * inv
                    g3 = HG_BASE[3, i] - (hx[3] * b0 + hy[3] * b1 + hz[3] * b2) * inv
                    gam[0, i] = g0
                    gam[1, i] = g1
                    gam[2, i] = g2
                    gam[3, i] = g3
                    q00 += v0 * g0
                    q01 += v1 * g0
                    q02 += v2 * g0
                    q10 += v0 * g1
                    q11 += v1 * g1
                    q12 += v2 * g1
                    q20 += v0 * g2
                    q21 += v1 * g2
                    q22 += v2 * g2
                    q30 += v0 * g3
                    q31 += v1 * g3
                    q32 += v2 * g3
                    bb += b0 * b0 + b1 * b1 + b2 * b2
            l00 *= inv
            l01 *= inv
            l02 *= inv
            l10 *= inv
            l11 *= inv
            l12 *= inv
            l20 *= inv
            l21 *= inv
            l22 *= inv
            # ... mapped to the mid-step geometry x - v dt/2 of the element's uniform (affine) motion:
            # L_mid = L (I - dt/2 L)^-1, exact for affine velocity fields, so a rigid rotation gives an exactly skew
            # L_mid (Cayley transform, Simo & Hughes 8.3) and stays stress-free
            if dt > 0.0:
                h = 0.5 * dt
                m00, m01, m02 = 1.0 - h * l00, -h * l01, -h * l02
                m10, m11, m12 = -h * l10, 1.0 - h * l11, -h * l12
                m20, m21, m22 = -h * l20, -h * l21, 1.0 - h * l22
                c00 = m11 * m22 - m12 * m21
                c01 = m02 * m21 - m01 * m22
                c02 = m01 * m12 - m02 * m11
                c10 = m12 * m20 - m10 * m22
                c11 = m00 * m22 - m02 * m20
                c12 = m02 * m10 - m00 * m12
                c20 = m10 * m21 - m11 * m20
                c21 = m01 * m20 - m00 * m21
                c22 = m00 * m11 - m01 * m10
                idet = 1.0 / (m00 * c00 + m01 * c10 + m02 * c20)
                n00, n01, n02 = (l00 * c00 + l01 * c10 + l02 * c20) * idet, (l00 * c01 + l01 * c11 + l02 * c21) * idet, (
                    l00 * c02 + l01 * c12 + l02 * c22) * idet
                n10, n11, n12 = (l10 * c00 + l11 * c10 + l12 * c20) * idet, (l10 * c01 + l11 * c11 + l12 * c21) * idet, (
                    l10 * c02 + l11 * c12 + l12 * c22) * idet
                n20, n21, n22 = (l20 * c00 + l21 * c10 + l22 * c20) * idet, (l20 * c01 + l21 * c11 + l22 * c21) * idet, (
                    l20 * c02 + l21 * c12 + l22 * c22) * idet
                l00, l01, l02, l10, l11, l12, l20, l21, l22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
            d[0] = l00
            d[1] = l11
            d[2] = l22
            d[3] = 0.5 * (l01 + l10)
            d[4] = 0.5 * (l12 + l21)
            d[5] = 0.5 * (l20 + l02)
            w[0] = 0.5 * (l01 - l10)  # W_xy
            w[1] = 0.5 * (l12 - l21)  # W_yz
            w[2] = 0.5 * (l20 - l02)  # W_zx
            # the stress row by index, not a row view (see mat003_update_at)
            s_old0, s_old1, s_old2 = sig[e, 0], sig[e, 1], sig[e, 2]
            s_old3, s_old4, s_old5 = sig[e, 3], sig[e, 4], sig[e, 5]
            if dt > 0.0 and kind != KIND_RIGID:
                _jaumann(sig, e, w, dt)
                if kind == KIND_PLASTIC_KINEMATIC:
                    _jaumann(back, e, w, dt)
                    # a point whose trial stress stays under the rate-independent yield stress is elastic at any
                    # rate: updated here with the return mapping's own scalar steps (the same bits), the others
                    # by the return mapping (a call with array arguments, which costs more than this update)
                    n0, n1, n2, n3, n4, n5, seq = elastic_trial(
                        mat_p[m, P_LAM], mat_p[m, P_G], dt, d[0], d[1], d[2], d[3], d[4], d[5], sig[e, 0], sig[e, 1],
                        sig[e, 2], sig[e, 3], sig[e, 4], sig[e, 5], back[e, 0], back[e, 1], back[e, 2], back[e, 3],
                        back[e, 4], back[e, 5])
                    if seq <= mat_p[m, P_SIGY] + mat_p[m, P_BETA] * mat_p[m, P_EP] * epsp[e, 0]:
                        sig[e, 0], sig[e, 1], sig[e, 2], sig[e, 3], sig[e, 4], sig[e, 5] = n0, n1, n2, n3, n4, n5
                        if mat_p[m, P_SRC] > 0.0 and not mat_p[m, P_VP] > 0.5 and epsp.shape[1] > 1:
                            epsp[e, 1] = filtered_rate(epsp[e, 1], effective_rate(d[0], d[1], d[2], d[3], d[4], d[5]),
                                                       dt, mat_p[m, P_RATE_WINDOW])
                    else:
                        mat003_update_at(mat_p, m, d, dt, sig, back, epsp, e)
                    if epsp[e, 0] >= mat_p[m, P_FS]:
                        eroded[e] = 1
                else:
                    elastic_update(mat_p, m, d, dt, sig, e)
            trd = d[0] + d[1] + d[2]
            rho = e_rho[e]
            cw = e_c[e]
            qv = 0.0
            qdt = 0.0
            if trd < 0.0:
                lq = vol ** (1.0 / 3.0)  # the length of the bulk viscosity (a power: only in compression)
                qv = rho * lq * (q1 * q1 * lq * trd * trd - q2 * cw * trd)
                qdt = q2 * cw + q1 * q1 * lq * (-trd)
            le = vol / _max_face_area(x)
            dte[e] = le / (qdt + math.sqrt(qdt * qdt + cw * cw))
            # internal power with mid-step stress (trapezoidal), bulk viscosity work included
            if dt > 0.0:
                pw = (0.5 * ((sig[e, 0] + s_old0) * d[0] + (sig[e, 1] + s_old1) * d[1] + (sig[e, 2] + s_old2) * d[2])
                      + (sig[e, 3] + s_old3) * d[3] + (sig[e, 4] + s_old4) * d[4] + (sig[e, 5] + s_old5) * d[5])
                eint[e] += (pw - qv * trd) * vol * dt
            # Flanagan-Belytschko hourglass: the twelve mode forces first, then each nodal force in one pass (the
            # stress part less the modes' parts in mode order, as a running sum would take them); the mode rates
            # wait in mode_force until the forces replace them
            if hourglass:
                mode_force[0, 0], mode_force[0, 1], mode_force[0, 2] = q00, q01, q02
                mode_force[1, 0], mode_force[1, 1], mode_force[1, 2] = q10, q11, q12
                mode_force[2, 0], mode_force[2, 1], mode_force[2, 2] = q20, q21, q22
                mode_force[3, 0], mode_force[3, 1], mode_force[3, 2] = q30, q31, q32
                if e_ihq[e] == IHQ_ASSUMED_STRAIN:
                    ehg[e] += _assumed_strain_hourglass(x, b, vol, mat_p[m, P_E], mat_p[m, P_NU], mat_p[m, P_G], qh,
                                                        dt, hgq[e], mode_force) * dt
                else:
                    stiff = e_ihq[e] >= 4
                    if stiff:
                        coef = qh * (mat_p[m, P_LAM] + 2.0 * mat_p[m, P_G]) * bb / (3.0 * vol) * dt
                        # the stored hourglass forces turn with the material (spin W, as the stress): Q += dt W Q
                        for a in range(4):
                            h0, h1, h2 = hgq[e, a, 0], hgq[e, a, 1], hgq[e, a, 2]
                            hgq[e, a, 0] = h0 + dt * (w[0] * h1 - w[2] * h2)
                            hgq[e, a, 1] = h1 + dt * (-w[0] * h0 + w[1] * h2)
                            hgq[e, a, 2] = h2 + dt * (w[2] * h0 - w[1] * h1)
                    else:
                        coef = qh * rho * cw * vol ** (2.0 / 3.0) / 4.0
                    power = 0.0
                    for a in range(4):
                        for c in range(3):
                            q = mode_force[a, c]
                            if stiff:
                                hgq[e, a, c] += coef * q
                                fq = hgq[e, a, c]
                                # work on the mean of the force before and after its increment (trapezoidal:
                                # exact for this elastic spring, so a vibrating mode neither gains nor loses energy)
                                power += (fq - 0.5 * coef * q) * q
                            else:
                                fq = coef * q
                                power += fq * q
                            mode_force[a, c] = fq
                    ehg[e] += power * dt
            sxx, syy, szz = sig[e, 0] - qv, sig[e, 1] - qv, sig[e, 2] - qv
            sxy, syz, szx = sig[e, 3], sig[e, 4], sig[e, 5]
            # the mode forces as scalars: a store into fe could change mode_force as far as the compiler knows, so
            # reading the array in the node loop would reload all twelve for every node
            m00, m01, m02 = mode_force[0, 0], mode_force[0, 1], mode_force[0, 2]
            m10, m11, m12 = mode_force[1, 0], mode_force[1, 1], mode_force[1, 2]
            m20, m21, m22 = mode_force[2, 0], mode_force[2, 1], mode_force[2, 2]
            m30, m31, m32 = mode_force[3, 0], mode_force[3, 1], mode_force[3, 2]
            for i in range(8):
                f0 = -(sxx * b[0, i] + sxy * b[1, i] + szx * b[2, i])
                f1 = -(sxy * b[0, i] + syy * b[1, i] + syz * b[2, i])
                f2 = -(szx * b[0, i] + syz * b[1, i] + szz * b[2, i])
                if hourglass:
                    g0, g1, g2, g3 = gam[0, i], gam[1, i], gam[2, i], gam[3, i]
                    f0 = f0 - m00 * g0 - m10 * g1 - m20 * g2 - m30 * g3
                    f1 = f1 - m01 * g0 - m11 * g1 - m21 * g2 - m31 * g3
                    f2 = f2 - m02 * g0 - m12 * g1 - m22 * g2 - m32 * g3
                if scatter_to is None:
                    fe[e, i, 0] = f0
                    fe[e, i, 1] = f1
                    fe[e, i, 2] = f2
                else:
                    if split_slot is not None and buffered:
                        r = split_slot[e, i]
                        if r >= 0:
                            split_buf[r, 0] = f0
                            split_buf[r, 1] = f1
                            split_buf[r, 2] = f2
                            continue
                    n = conn[e, i]
                    scatter_to[n, 0] += f0
                    scatter_to[n, 1] += f1
                    scatter_to[n, 2] += f2


@njit(cache=True, inline="always")
def _assumed_strain_hourglass(x, b, vol, e_mod, nu, g_mod, qm, dt, hq, mode_force):
    """IHQ 6: Belytschko-Bindeman assumed-strain hourglass stiffness in the element's co-rotational frame.

    The element is taken as the parallelepiped of its centroid Jacobian: co-rotational axes r_1, r_2, r_3 from the
    Jacobian columns dx/dxi, dx/deta, dx/dzeta (Gram-Schmidt in that order) and half-lengths a_k from the gradient,
    c_k = 1 / (8 a_k) = |r_k . b| / (sqrt(8) V). In that frame the generalised hourglass displacement q_(a,i) =
    gam_a . u_i (local component i) of mode a adds u_i = q_(a,i) h_a(xi) / 8 inside the element, whose strain is
    linear (modes xi*eta, eta*zeta, zeta*xi) or bilinear (xi*eta*zeta) in the natural coordinates. The assumed
    strain keeps of it what a bent or twisted solid has, so the hourglass energy is the exact energy of that field:

    * normal strains of the bending modes: eps_ii = c_i q_(a,i) xi_k for the mode a = xi_i xi_k; the two normal
      strains that vary with xi_k (i, j != k) carry plane stress across k (sigma_kk = 0: the element cannot
      strain along k linearly in xi_k, the quintessential-bending choice), modulus E / (1 - nu^2), coupling nu:
      U_k = E/(1 - nu^2) V/6 (e_i^2 + e_j^2 + 2 nu e_i e_j). The shear those modes make (dropped: in true bending
      it is cancelled by the quadratic deflection the element lacks; this is the shear locking of full
      integration);
    * shear of the twisting modes (u_i along the product of the other two coordinates): gamma_ij = (c_j d_i +
      c_i d_j) xi_k, U = G V/6 sum_k gamma_k^2 (a rigid-section torsion is strained, an in-plane warp is not);
    * normal strains of the xi*eta*zeta mode: eps_ii = c_i q_(4,i) xi_j xi_k, U = E V/18 sum_i (c_i q_(4,i))^2
      (its shear dropped as for bending).

    None of it contains lambda alone, so a nearly incompressible material does not lock. The generalised hourglass
    forces Q = QM dU/dq are integrated in rate form in the co-rotational frame (``hq`` (4, 3) holds them in
    local components), so a rigid rotation carries them along and does not strain them (its q-rates are 0: the
    gamma vectors are orthogonal to every linear velocity field). A plastic (MAT_003) element uses its elastic
    E and nu: the hourglass part stays elastic, as in LS-DYNA's stiffness forms.
    ``mode_force`` (4, 3) holds on entry the global mode rates qdot_a = sum_I v_I gam_aI (the caller builds them
    with the shape vectors gam_a) and on return the global mode forces (the nodal force is -sum_a mode_force_a
    gam_a); returns the hourglass power sum_a Q_a . qdot_a (kN mm/ms)."""
    # centroid Jacobian columns (times 8)
    j00 = j01 = j02 = j10 = j11 = j12 = j20 = j21 = j22 = 0.0
    for i in range(8):
        j00 += XI[i, 0] * x[i, 0]
        j01 += XI[i, 0] * x[i, 1]
        j02 += XI[i, 0] * x[i, 2]
        j10 += XI[i, 1] * x[i, 0]
        j11 += XI[i, 1] * x[i, 1]
        j12 += XI[i, 1] * x[i, 2]
        j20 += XI[i, 2] * x[i, 0]
        j21 += XI[i, 2] * x[i, 1]
        j22 += XI[i, 2] * x[i, 2]
    n = 1.0 / math.sqrt(j00 * j00 + j01 * j01 + j02 * j02)
    r00, r01, r02 = j00 * n, j01 * n, j02 * n
    dot = j10 * r00 + j11 * r01 + j12 * r02
    t0, t1, t2 = j10 - dot * r00, j11 - dot * r01, j12 - dot * r02
    n = 1.0 / math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    r10, r11, r12 = t0 * n, t1 * n, t2 * n
    r20, r21, r22 = r01 * r12 - r02 * r11, r02 * r10 - r00 * r12, r00 * r11 - r01 * r10
    # c_k from the gradient's local components
    s0 = s1 = s2 = 0.0
    for i in range(8):
        g0 = r00 * b[0, i] + r01 * b[1, i] + r02 * b[2, i]
        g1 = r10 * b[0, i] + r11 * b[1, i] + r12 * b[2, i]
        g2 = r20 * b[0, i] + r21 * b[1, i] + r22 * b[2, i]
        s0 += g0 * g0
        s1 += g1 * g1
        s2 += g2 * g2
    inv = 1.0 / (math.sqrt(8.0) * vol)
    c = (math.sqrt(s0) * inv, math.sqrt(s1) * inv, math.sqrt(s2) * inv)
    # hourglass rates in local components, kept in mode_force until the forces replace them
    for a in range(4):
        q0, q1, q2 = mode_force[a, 0], mode_force[a, 1], mode_force[a, 2]
        mode_force[a, 0] = r00 * q0 + r01 * q1 + r02 * q2
        mode_force[a, 1] = r10 * q0 + r11 * q1 + r12 * q2
        mode_force[a, 2] = r20 * q0 + r21 * q1 + r22 * q2
    qd = mode_force
    # power on the mid-step forces (Q_old + Q_new) / 2: the end-step forces alone add K qdot^2 dt^2 / 2 every step,
    # which high-frequency content accumulates into a visible drift
    power = 0.0
    for a in range(4):
        power += 0.5 * (hq[a, 0] * qd[a, 0] + hq[a, 1] * qd[a, 1] + hq[a, 2] * qd[a, 2])
    bend = qm * e_mod / (1.0 - nu * nu) * vol / 3.0 * dt
    twist = qm * g_mod * vol / 3.0 * dt
    for k in range(3):
        i = (k + 1) % 3
        j = (k + 2) % 3
        # bending: the normal strains along i and j that vary with xi_k
        ai, aj = MODE_WITHOUT[j], MODE_WITHOUT[i]  # u_i along xi_i xi_k, u_j along xi_j xi_k
        ei = c[i] * qd[ai, i]
        ej = c[j] * qd[aj, j]
        hq[ai, i] += bend * c[i] * (ei + nu * ej)
        hq[aj, j] += bend * c[j] * (ej + nu * ei)
        # twisting: the shear strain gamma_ij that varies with xi_k
        di, dj = MODE_WITHOUT[i], MODE_WITHOUT[j]  # u_i along xi_j xi_k, u_j along xi_i xi_k
        gk = c[j] * qd[di, i] + c[i] * qd[dj, j]
        hq[di, i] += twist * c[j] * gk
        hq[dj, j] += twist * c[i] * gk
    warp = qm * e_mod * vol / 9.0 * dt
    for i in range(3):
        hq[3, i] += warp * c[i] * c[i] * qd[3, i]
    for a in range(4):
        h0, h1, h2 = hq[a, 0], hq[a, 1], hq[a, 2]
        power += 0.5 * (h0 * qd[a, 0] + h1 * qd[a, 1] + h2 * qd[a, 2])
        mode_force[a, 0] = r00 * h0 + r10 * h1 + r20 * h2
        mode_force[a, 1] = r01 * h0 + r11 * h1 + r21 * h2
        mode_force[a, 2] = r02 * h0 + r12 * h1 + r22 * h2
    return power


@njit(cache=True, inline="always")
def _jaumann(s, e, w, dt):
    """Row ``e`` of ``s`` (n, 6): sigma += dt (W sigma - sigma W) for the spin
    W = [[0, wxy, -wzx], [-wxy, 0, wyz], [wzx, -wyz, 0]]."""
    wxy, wyz, wzx = w[0], w[1], w[2]
    sxx, syy, szz, sxy, syz, szx = s[e, 0], s[e, 1], s[e, 2], s[e, 3], s[e, 4], s[e, 5]
    # (W s - s W) = W s + (W s)^T for symmetric s and skew W
    ws00 = wxy * sxy - wzx * szx
    ws11 = -wxy * sxy + wyz * syz
    ws22 = wzx * szx - wyz * syz
    ws01 = wxy * syy - wzx * syz
    ws10 = -wxy * sxx + wyz * szx
    ws12 = -wxy * szx + wyz * szz
    ws21 = wzx * sxy - wyz * syy
    ws20 = wzx * sxx - wyz * sxy
    ws02 = wxy * syz - wzx * szz
    s[e, 0] = sxx + dt * 2.0 * ws00
    s[e, 1] = syy + dt * 2.0 * ws11
    s[e, 2] = szz + dt * 2.0 * ws22
    s[e, 3] = sxy + dt * (ws01 + ws10)
    s[e, 4] = syz + dt * (ws12 + ws21)
    s[e, 5] = szx + dt * (ws20 + ws02)


def hex_lumped_mass(xyz, conn, rho_e):
    """Lumped nodal mass (kg): each hexahedron gives rho V / 8 to each of its nodes.

    ``xyz`` (n_nodes, 3) mm, ``conn`` (n_el, 8) 0-based, ``rho_e`` (n_el,) kg/mm^3."""
    vol = hex_volumes(xyz, conn)
    mass = np.zeros(xyz.shape[0])
    np.add.at(mass, conn.ravel(), np.repeat(rho_e * vol / 8.0, 8))
    return mass


@njit(cache=True)
def hex_volumes(xyz, conn):
    """Exact volumes (n_el,) of hexahedra (mm^3)."""
    out = np.empty(conn.shape[0])
    x = np.empty((8, 3))
    b = np.empty((3, 8))
    for e in range(conn.shape[0]):
        for i in range(8):
            for c in range(3):
                x[i, c] = xyz[conn[e, i], c]
        out[e] = hex_gradient(x, b)
    return out
