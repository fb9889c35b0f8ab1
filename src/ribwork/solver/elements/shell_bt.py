"""4-node Belytschko-Lin-Tsay shell (LS-DYNA ELFORM 2) with through-thickness integration.

Formulation (Belytschko, Lin & Tsay, CMAME 42 (1984) 225-251; hourglass after Belytschko & Tsay,
IJNME 19 (1983) 405-419), one in-plane point, co-rotational frame:

* frame: e3 = (x31 x x42)/|.|, e1 = x21 minus its e3 part, normalised; e2 = e3 x e1. Stresses are
  kept in this frame, so they need no objective rotation;
* local in-plane gradients B1 = (y24, y31, y42, y13)/(2A), B2 = (x42, x13, x24, x31)/(2A);
* velocity strain at fibre height z: d = d_membrane + z kappa, with kappa_xx = B1.theta_y,
  kappa_yy = -B2.theta_x, 2 kappa_xy = B2.theta_y - B1.theta_x, and transverse shear
  2 d_xz = B1.v_z + theta_y/4..., 2 d_yz = B2.v_z - theta_x/4...;
* NIP points through the thickness (Gauss for QR = 0, trapezoidal for QR = 1, Lobatto for QR = 2 —
  the last is a ribwork extension); each point is a plane-stress material update;
  resultants n = sum sigma w, m = sum z sigma w, q = SHRF * sum tau w (transverse shear factor SHRF);
* nodal forces follow from the internal power (so they are energy-consistent):
  f_x = -A (B1 n_xx + B2 n_xy), f_y = -A (B2 n_yy + B1 n_xy), f_z = -A (B1 q_x + B2 q_y),
  m_x = A (B2 m_yy + B1 m_xy + q_y / 4), m_y = -A (B1 m_xx + B2 m_xy + q_x / 4), no drilling moment;
* hourglass: gamma = h - (h.x) B1 - (h.y) B2, h = (1, -1, 1, -1); rates of the bending (theta_x,
  theta_y, w) and membrane (u, v) modes resisted in stiffness form with
  C_theta = r E t^3 A/192 sum B^2, C_w = r SHRF G t^3/12 sum B^2, C_m = r E t A/8 sum B^2, r = QH
  (constants from the LS-DYNA Theory Manual as recalled in ../../reference notes; ribwork always uses the
  stiffness form for shells, where LS-DYNA's default IHQ 1 is a viscous form);
* thickness: ``*ELEMENT_SHELL_THICKNESS`` gives t1..t4 per node; the element uses their mean (the
  thickness at its single in-plane point) for membrane, bending and shear, and each node's own thickness
  for its lumped mass (rho A t_I / 4). The thickness does not change with membrane strain (ISTUPD = 0);
* triangles (n3 = n4) are degenerate quadrilaterals, as LS-DYNA treats them in ELFORM 2: A is the triangle
  area, the time-step length is 2A / max side, lumped mass goes 1/3 to each corner.
  This is known to be somewhat stiff; keep triangles few (the issue's "few triangles").
* stable step: L / c_plate, L = A / max side (quads), c_plate = sqrt(E / (rho (1 - nu^2))).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ribwork.solver.materials import (KIND_PLASTIC_KINEMATIC, KIND_RIGID, P_BETA, P_E, P_EP, P_FS, P_G, P_LAM,
                                      P_NU, P_RATE_WINDOW, P_SIGY, P_SRC, P_VP)
from ribwork.solver.materials.mat003 import (effective_rate, filtered_rate, mat003_plane_stress_update_at,
                                            plane_stress_elastic_trial)

MAX_NIP = 10
ERR_DEGENERATE = 2


def through_thickness_rule(nip: int, qr: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(zeta (MAX_NIP,), weights (MAX_NIP,)) on [-1, 1] for ``nip`` points; weights sum to 2.

    QR 0: Gauss-Legendre (LS-DYNA default, NIP <= 10); 1: trapezoidal; 2: Gauss-Lobatto (NIP >= 2)."""
    if not 1 <= nip <= MAX_NIP:
        raise ValueError(f"NIP = {nip} must be 1..{MAX_NIP}")
    z = np.zeros(MAX_NIP)
    w = np.zeros(MAX_NIP)
    if qr == 0.0:
        zz, ww = np.polynomial.legendre.leggauss(nip)
    elif qr == 1.0:
        if nip == 1:
            zz, ww = np.zeros(1), np.full(1, 2.0)
        else:
            zz = np.linspace(-1, 1, nip)
            ww = np.full(nip, 2.0 / (nip - 1))
            ww[[0, -1]] *= 0.5
    elif qr == 2.0:
        if nip < 2:
            raise ValueError("Lobatto integration needs NIP >= 2")
        # interior points are the roots of P'_{n-1}; weights 2 / (n (n-1) P_{n-1}(x)^2)
        n = nip
        inner = np.polynomial.legendre.Legendre.basis(n - 1).deriv().roots() if n > 2 else np.zeros(0)
        zz = np.concatenate([[-1.0], np.sort(inner), [1.0]])
        pn = np.polynomial.legendre.Legendre.basis(n - 1)(zz)
        ww = 2.0 / (n * (n - 1) * pn ** 2)
    else:
        raise ValueError(f"QR = {qr} is not supported; use 0 (Gauss), 1 (trapezoidal) or 2 (Lobatto)")
    z[:nip] = zz
    w[:nip] = ww
    return z, w


@njit(cache=True, inline="always")
def _shifted(xyz, vel, n, shift):
    """Position of node ``n`` at xyz - shift * vel."""
    return xyz[n, 0] - shift * vel[n, 0], xyz[n, 1] - shift * vel[n, 1], xyz[n, 2] - shift * vel[n, 2]


@njit(cache=True, inline="always")
def _local_frame(xyz, vel, omg, conn, e, shift, loc, frame):
    """Fill ``loc`` (4, 8) with local x, y, vx, vy, vz, theta_x, theta_y of element ``e`` at positions
    xyz - shift * vel, and ``frame`` (3, 3) with rows e1, e2, e3; return the area (<= 0 if degenerate).

    The four shifted positions are computed once, as scalars: stores into ``loc`` and ``frame`` could change
    ``xyz`` as far as the compiler knows, so expressions on the arrays would be reloaded and recomputed."""
    n1, n2, n3, n4 = conn[e, 0], conn[e, 1], conn[e, 2], conn[e, 3]
    x1, y1, z1 = _shifted(xyz, vel, n1, shift)
    x2, y2, z2 = _shifted(xyz, vel, n2, shift)
    x3, y3, z3 = _shifted(xyz, vel, n3, shift)
    x4, y4, z4 = _shifted(xyz, vel, n4, shift)
    ax, ay, az = x3 - x1, y3 - y1, z3 - z1
    bx, by, bz = x4 - x2, y4 - y2, z4 - z2
    e3x, e3y, e3z = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    nrm = math.sqrt(e3x * e3x + e3y * e3y + e3z * e3z)
    if not nrm > 0.0:
        return 0.0
    e3x, e3y, e3z = e3x / nrm, e3y / nrm, e3z / nrm
    rx, ry, rz = x2 - x1, y2 - y1, z2 - z1
    dot = rx * e3x + ry * e3y + rz * e3z
    e1x, e1y, e1z = rx - dot * e3x, ry - dot * e3y, rz - dot * e3z
    nrm = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    if not nrm > 0.0:
        return 0.0
    e1x, e1y, e1z = e1x / nrm, e1y / nrm, e1z / nrm
    e2x, e2y, e2z = e3y * e1z - e3z * e1y, e3z * e1x - e3x * e1z, e3x * e1y - e3y * e1x
    frame[0, 0], frame[0, 1], frame[0, 2] = e1x, e1y, e1z
    frame[1, 0], frame[1, 1], frame[1, 2] = e2x, e2y, e2z
    frame[2, 0], frame[2, 1], frame[2, 2] = e3x, e3y, e3z
    # positions relative to node 1 (node 1's own: x1 - x1, as the formula gives it)
    rel_x = (x1 - x1, x2 - x1, x3 - x1, x4 - x1)
    rel_y = (y1 - y1, y2 - y1, y3 - y1, y4 - y1)
    rel_z = (z1 - z1, z2 - z1, z3 - z1, z4 - z1)
    nodes = (n1, n2, n3, n4)
    for i in range(4):
        n = nodes[i]
        px, py, pz = rel_x[i], rel_y[i], rel_z[i]
        loc[i, 0] = e1x * px + e1y * py + e1z * pz
        loc[i, 1] = e2x * px + e2y * py + e2z * pz
        vx, vy, vz = vel[n, 0], vel[n, 1], vel[n, 2]
        loc[i, 2] = e1x * vx + e1y * vy + e1z * vz
        loc[i, 3] = e2x * vx + e2y * vy + e2z * vz
        loc[i, 4] = e3x * vx + e3y * vy + e3z * vz
        wx, wy, wz = omg[n, 0], omg[n, 1], omg[n, 2]
        loc[i, 5] = e1x * wx + e1y * wy + e1z * wz
        loc[i, 6] = e2x * wx + e2y * wy + e2z * wz
    lx1, lx2, lx3, lx4 = loc[0, 0], loc[1, 0], loc[2, 0], loc[3, 0]
    ly1, ly2, ly3, ly4 = loc[0, 1], loc[1, 1], loc[2, 1], loc[3, 1]
    return 0.5 * ((lx3 - lx1) * (ly4 - ly2) + (lx2 - lx4) * (ly3 - ly1))


@njit(cache=True, inline="always")
def _skip(fe, dte, e):
    """No force and no step limit from element ``e`` (eroded, rigid or degenerate)."""
    for i in range(4):
        for c in range(6):
            fe[e, i, c] = 0.0
    dte[e] = 1.0e30


@njit(cache=True, inline="always")
def _gradients(loc, area, bm):
    """bm (2, 4): B1, B2 of the local coordinates in ``loc``."""
    inv2a = 0.5 / area
    x1, x2, x3, x4 = loc[0, 0], loc[1, 0], loc[2, 0], loc[3, 0]
    y1, y2, y3, y4 = loc[0, 1], loc[1, 1], loc[2, 1], loc[3, 1]
    bm[0, 0], bm[0, 1], bm[0, 2], bm[0, 3] = (y2 - y4) * inv2a, (y3 - y1) * inv2a, (y4 - y2) * inv2a, (y1 - y3) * inv2a
    bm[1, 0], bm[1, 1], bm[1, 2], bm[1, 3] = (x4 - x2) * inv2a, (x1 - x3) * inv2a, (x2 - x4) * inv2a, (x3 - x1) * inv2a


@njit(cache=True, parallel=True)
def shell_bt_forces(xyz, vel, omg, conn, emat, mat_kind, mat_p, e_rho, e_c, e_thk, e_nip, e_sec, sec_z, sec_w,
                    e_shrf, e_qh, dt, sig, back, epsp, hgq, eroded, fe, dte, eint, ehg, err,
                    n_chunks, s_loc, s_frame, s_b, s_work, s_d, scatter_to=None, split_slot=None,
                    split_buf=None):
    """Nodal forces and moments of all BT shells for one step.

    Inputs: ``xyz`` (n_nodes, 3) end-of-step positions (mm), ``vel``, ``omg`` mid-step velocities (mm/ms) and
    angular velocities (rad/ms); ``conn`` (n_el, 4) 0-based (n3 = n4 for triangles); ``emat`` material row;
    ``e_rho`` density, ``e_c`` plate wave speed, ``e_thk`` thickness (mm), ``e_nip`` points, ``e_sec`` row in
    ``sec_z``/``sec_w`` (n_sec, MAX_NIP), ``e_shrf`` shear factor, ``e_qh`` hourglass coefficient (all (n_el,)).
    Strain rates use the mid-step geometry x - v dt/2 (exactly stress-free under rigid rotation: the
    Cayley-transform property of the midpoint rule); forces use the end-of-step geometry.
    State (updated): ``sig``, ``back`` (n_el, MAX_NIP, 6) local-frame stress [xx, yy, zz, xy, yz, zx] (GPa),
    ``epsp`` (n_el, MAX_NIP, 2) effective plastic strain and filtered effective strain rate (1/ms) per layer,
    ``hgq`` (n_el, 5) hourglass resultants, ``eroded``, ``eint``, ``ehg``.
    Outputs: ``fe`` (n_el, 4, 6) global nodal forces (kN) and moments (kN mm), ``dte``, ``err``.
    ``scatter_to`` (n_nodes, 6), only on one thread: the nodal forces and moments are added to it node by node
    instead of being written to ``fe``, in the order in which the gather sums ``fe`` (see
    :func:`ribwork.solver.elements.hex8.hex8_forces`), so a zeroed ``scatter_to`` ends with the gather's bits; on
    more threads with ``split_slot`` (n_el, 4) and ``split_buf`` (rows, 6) as there (an empty ``split_slot`` (0, 4) on
    one thread).
    """
    n_el = conn.shape[0]
    chunk = (n_el + n_chunks - 1) // n_chunks
    # an empty split_slot buffers nothing: one thread passes one, so that one compiled kernel serves every thread
    # count (each distinct argument type is another compilation of this kernel, some 10-20 s)
    buffered = False
    if split_slot is not None:
        buffered = split_slot.shape[0] > 0
    # one row per (element, layer), addressed by index in the loop, not by row views (see mat003_update_at)
    n_layer = sig.shape[1]
    sig_rows = sig.reshape(n_el * n_layer, 6)
    back_rows = back.reshape(n_el * n_layer, 6)
    epsp_rows = epsp.reshape(n_el * n_layer, epsp.shape[2])
    for ch in prange(n_chunks):
        row = ch * (s_loc.shape[0] // n_chunks)  # workspaces apart, as in hex8_forces
        loc = s_loc[row]
        frame = s_frame[row]
        bm = s_b[row]
        work = s_work[row]
        d = s_d[row]
        for e in range(ch * chunk, min(n_el, (ch + 1) * chunk)):
            tri = conn[e, 2] == conn[e, 3]
            m = emat[e]
            kind = mat_kind[m]
            if eroded[e] != 0 or kind == KIND_RIGID:
                # eroded, or a rigid-body shell (no stress; its nodes move with the body, ribwork.solver.rigid)
                _skip(fe, dte, e)
                continue
            t = e_thk[e]
            nip = e_nip[e]
            sec = e_sec[e]
            shrf = e_shrf[e]
            # ---- strain rates at mid-step geometry
            area = _local_frame(xyz, vel, omg, conn, e, 0.5 * dt, loc, frame)
            if not area > 0.0:
                err[e] = ERR_DEGENERATE
                _skip(fe, dte, e)
                continue
            _gradients(loc, area, bm)
            dmxx = dmyy = dmxy2 = kxx = kyy = kxy2 = gxz = gyz = 0.0
            for i in range(4):
                b1 = bm[0, i]
                b2 = bm[1, i]
                dmxx += b1 * loc[i, 2]
                dmyy += b2 * loc[i, 3]
                dmxy2 += b2 * loc[i, 2] + b1 * loc[i, 3]
                kxx += b1 * loc[i, 6]
                kyy -= b2 * loc[i, 5]
                kxy2 += b2 * loc[i, 6] - b1 * loc[i, 5]
                gxz += b1 * loc[i, 4] + 0.25 * loc[i, 6]
                gyz += b2 * loc[i, 4] - 0.25 * loc[i, 5]
            area_mid = area
            nxx = nyy = nxy = mxx = myy = mxy = qx = qy = 0.0
            power = 0.0
            n_failed = 0
            g_dt = mat_p[m, P_G] * dt
            nu = mat_p[m, P_NU]
            c_dt = mat_p[m, P_E] / (1.0 - nu * nu) * dt
            fs = mat_p[m, P_FS]
            for k in range(nip):
                z = 0.5 * t * sec_z[sec, k]
                wk = 0.5 * t * sec_w[sec, k]
                r = e * n_layer + k
                so0, so1, so3, so4, so5 = sig_rows[r, 0], sig_rows[r, 1], sig_rows[r, 3], sig_rows[r, 4], sig_rows[r, 5]
                d[0] = dmxx + z * kxx
                d[1] = dmyy + z * kyy
                d[2] = 0.0
                d[3] = 0.5 * (dmxy2 + z * kxy2)
                d[4] = 0.5 * gyz
                d[5] = 0.5 * gxz
                if dt > 0.0 and kind != KIND_RIGID:
                    if kind == KIND_PLASTIC_KINEMATIC:
                        if epsp_rows[r, 0] >= fs:
                            for c in range(6):
                                sig_rows[r, c] = 0.0
                        else:
                            # the secant iteration's first pass, with the elastic thickness rate, for a point it
                            # leaves elastic (sigma_zz within its tolerance, the trial stress under the
                            # rate-independent yield stress), in its own scalar steps: the same bits without a call
                            # with array arguments (see hex8_forces); every other point iterates
                            seq, n0, n1, n3, n4, n5, dz = plane_stress_elastic_trial(
                                mat_p[m, P_LAM], mat_p[m, P_G], dt, d[0], d[1], d[3], d[4], d[5], so0, so1, so3, so4,
                                so5, back_rows[r, 0], back_rows[r, 1], back_rows[r, 2], back_rows[r, 3],
                                back_rows[r, 4], back_rows[r, 5])
                            if seq <= mat_p[m, P_SIGY] + mat_p[m, P_BETA] * mat_p[m, P_EP] * epsp_rows[r, 0]:
                                sig_rows[r, 0], sig_rows[r, 1], sig_rows[r, 2] = n0, n1, 0.0
                                sig_rows[r, 3], sig_rows[r, 4], sig_rows[r, 5] = n3, n4, n5
                                d[2] = dz
                                if mat_p[m, P_SRC] > 0.0 and not mat_p[m, P_VP] > 0.5 and epsp_rows.shape[1] > 1:
                                    epsp_rows[r, 1] = filtered_rate(
                                        epsp_rows[r, 1], effective_rate(d[0], d[1], dz, d[3], d[4], d[5]), dt,
                                        mat_p[m, P_RATE_WINDOW])
                            else:
                                mat003_plane_stress_update_at(mat_p, m, d, dt, sig_rows, back_rows, epsp_rows, r,
                                                              work)
                    else:
                        # *MAT_ELASTIC in plane stress: E/(1-nu^2) [[1, nu], [nu, 1]], shears 2G (sigma_zz = 0)
                        sig_rows[r, 0] += c_dt * (d[0] + nu * d[1])
                        sig_rows[r, 1] += c_dt * (d[1] + nu * d[0])
                        sig_rows[r, 3] += 2.0 * g_dt * d[3]
                        sig_rows[r, 4] += 2.0 * g_dt * d[4]
                        sig_rows[r, 5] += 2.0 * g_dt * d[5]
                if kind == KIND_PLASTIC_KINEMATIC and epsp_rows[r, 0] >= fs:
                    n_failed += 1
                s0, s1, s3, s4, s5 = sig_rows[r, 0], sig_rows[r, 1], sig_rows[r, 3], sig_rows[r, 4], sig_rows[r, 5]
                power += wk * (0.5 * (s0 + so0) * d[0] + 0.5 * (s1 + so1) * d[1] + (s3 + so3) * d[3]
                               + shrf * ((s4 + so4) * d[4] + (s5 + so5) * d[5]))
                nxx += wk * s0
                nyy += wk * s1
                nxy += wk * s3
                mxx += wk * z * s0
                myy += wk * z * s1
                mxy += wk * z * s3
                qx += wk * shrf * s5
                qy += wk * shrf * s4
            if kind == KIND_PLASTIC_KINEMATIC and n_failed == nip:
                eroded[e] = 1
            if dt > 0.0:
                eint[e] += power * area_mid * dt
            # ---- forces at end-of-step geometry
            area = _local_frame(xyz, vel, omg, conn, e, 0.0, loc, frame)
            if not area > 0.0:
                err[e] = ERR_DEGENERATE
                _skip(fe, dte, e)
                continue
            _gradients(loc, area, bm)
            hx = loc[0, 0] - loc[1, 0] + loc[2, 0] - loc[3, 0]
            hy = loc[0, 1] - loc[1, 1] + loc[2, 1] - loc[3, 1]
            hg_tx = hg_ty = hg_w = hg_u = hg_v = 0.0
            qh = e_qh[e]
            if qh > 0.0 and not tri and kind != KIND_RIGID:
                bb = 0.0
                r_tx = r_ty = r_w = r_u = r_v = 0.0
                for i in range(4):
                    bb += bm[0, i] * bm[0, i] + bm[1, i] * bm[1, i]
                    gi = (1.0 if i % 2 == 0 else -1.0) - hx * bm[0, i] - hy * bm[1, i]
                    r_u += gi * loc[i, 2]
                    r_v += gi * loc[i, 3]
                    r_w += gi * loc[i, 4]
                    r_tx += gi * loc[i, 5]
                    r_ty += gi * loc[i, 6]
                ee = mat_p[m, P_E]
                c_rot = qh * ee * t * t * t * area / 192.0 * bb
                c_w = qh * shrf * mat_p[m, P_G] * t * t * t / 12.0 * bb
                c_m = qh * ee * t * area / 8.0 * bb
                hgq[e, 0] += c_rot * r_tx * dt
                hgq[e, 1] += c_rot * r_ty * dt
                hgq[e, 2] += c_w * r_w * dt
                hgq[e, 3] += c_m * r_u * dt
                hgq[e, 4] += c_m * r_v * dt
                hg_tx, hg_ty, hg_w, hg_u, hg_v = hgq[e, 0], hgq[e, 1], hgq[e, 2], hgq[e, 3], hgq[e, 4]
                # work on the mean of the resultants before and after their increment (trapezoidal: exact for
                # these elastic springs, so a vibrating hourglass mode neither gains nor loses energy)
                ehg[e] += (hg_tx * r_tx + hg_ty * r_ty + hg_w * r_w + hg_u * r_u + hg_v * r_v
                           - 0.5 * dt * (c_rot * (r_tx * r_tx + r_ty * r_ty) + c_w * r_w * r_w
                                         + c_m * (r_u * r_u + r_v * r_v))) * dt
            e1x, e1y, e1z = frame[0, 0], frame[0, 1], frame[0, 2]
            e2x, e2y, e2z = frame[1, 0], frame[1, 1], frame[1, 2]
            e3x, e3y, e3z = frame[2, 0], frame[2, 1], frame[2, 2]
            for i in range(4):
                b1 = bm[0, i]
                b2 = bm[1, i]
                gi = (1.0 if i % 2 == 0 else -1.0) - hx * b1 - hy * b2
                fx = -area * (b1 * nxx + b2 * nxy) - hg_u * gi
                fy = -area * (b2 * nyy + b1 * nxy) - hg_v * gi
                fz = -area * (b1 * qx + b2 * qy) - hg_w * gi
                mx = area * (b2 * myy + b1 * mxy + 0.25 * qy) - hg_tx * gi
                my = -area * (b1 * mxx + b2 * mxy + 0.25 * qx) - hg_ty * gi
                if scatter_to is None:
                    fe[e, i, 0] = e1x * fx + e2x * fy + e3x * fz
                    fe[e, i, 1] = e1y * fx + e2y * fy + e3y * fz
                    fe[e, i, 2] = e1z * fx + e2z * fy + e3z * fz
                    fe[e, i, 3] = e1x * mx + e2x * my
                    fe[e, i, 4] = e1y * mx + e2y * my
                    fe[e, i, 5] = e1z * mx + e2z * my
                else:
                    if split_slot is not None and buffered:
                        r = split_slot[e, i]
                        if r >= 0:
                            split_buf[r, 0] = e1x * fx + e2x * fy + e3x * fz
                            split_buf[r, 1] = e1y * fx + e2y * fy + e3y * fz
                            split_buf[r, 2] = e1z * fx + e2z * fy + e3z * fz
                            split_buf[r, 3] = e1x * mx + e2x * my
                            split_buf[r, 4] = e1y * mx + e2y * my
                            split_buf[r, 5] = e1z * mx + e2z * my
                            continue
                    n = conn[e, i]
                    scatter_to[n, 0] += e1x * fx + e2x * fy + e3x * fz
                    scatter_to[n, 1] += e1y * fx + e2y * fy + e3y * fz
                    scatter_to[n, 2] += e1z * fx + e2z * fy + e3z * fz
                    scatter_to[n, 3] += e1x * mx + e2x * my
                    scatter_to[n, 4] += e1y * mx + e2y * my
                    scatter_to[n, 5] += e1z * mx + e2z * my
            # stable step: characteristic length A / longest side (2 A / longest side for triangles)
            smax = 0.0
            for i in range(4):
                j = (i + 1) % 4
                lx = loc[j, 0] - loc[i, 0]
                ly = loc[j, 1] - loc[i, 1]
                ls = lx * lx + ly * ly
                if ls > smax:
                    smax = ls
            lchar = (2.0 if tri else 1.0) * area / math.sqrt(smax)
            dte[e] = lchar / e_c[e]


def shell_areas(xyz: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """Areas (n_el,) of shell elements (mm^2): half the norm of the diagonal cross product (exact for planar quads)."""
    a = xyz[conn[:, 2]] - xyz[conn[:, 0]]
    b = xyz[conn[:, 3]] - xyz[conn[:, 1]]
    return 0.5 * np.linalg.norm(np.cross(a, b), axis=1)
