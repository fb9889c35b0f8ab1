"""Central-difference time integration kernels (nodal loops, curves, boundary conditions).

Scheme (LS-DYNA Theory Manual, "Time integration"; Belytschko, Liu & Moran, Box 6.1):

    a^n       = M^-1 (f_ext^n + f_int^n)
    v^(n+1/2) = v^(n-1/2) + a^n (dt^(n-1/2) + dt^(n+1/2)) / 2
    x^(n+1)   = x^n + dt^(n+1/2) v^(n+1/2)

with lumped (diagonal) mass. Optional mass-proportional damping (``*DAMPING_GLOBAL``, force -D m v^n on
every deformable node) enters the velocity update as in :func:`update_velocity`. Kinetic energy at step n is reported as
1/2 m v^(n-1/2) . v^(n+1/2), the quantity the scheme conserves exactly for linear
undamped systems (so energy drift measures physics, not the staggering of v).
All kernels loop over nodes in ``prange`` and write only their own node (race-free).
"""
from __future__ import annotations

import types

import numpy as np
from numba import njit, prange


def serial_twin(kernel):
    """A single-threaded compilation of a ``parallel=True`` kernel (``prange`` runs as ``range``).

    Small models spend more time waking the thread pool than computing, so the time loop uses these below a
    size threshold or with one thread. The twin gets its own name so numba's on-disk cache keeps both."""
    fn = kernel.py_func
    name = fn.__name__ + "_serial"
    twin = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    twin.__qualname__ = name
    twin.__doc__ = fn.__doc__
    return njit(cache=True)(twin)


@njit(cache=True, inline="always")
def _node_sum3(fe_flat, node_ptr, node_slot, n):
    """The sums of columns 0-2 of the rows of ``fe_flat`` incident to node ``n`` (in CSR order)."""
    a0 = a1 = a2 = 0.0
    for k in range(node_ptr[n], node_ptr[n + 1]):
        s = node_slot[k]
        a0 += fe_flat[s, 0]
        a1 += fe_flat[s, 1]
        a2 += fe_flat[s, 2]
    return a0, a1, a2


@njit(cache=True, inline="always")
def _node_sum6(fe_flat, node_ptr, node_slot, n):
    """The sums of columns 0-5 of the rows of ``fe_flat`` incident to node ``n`` (in CSR order)."""
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for k in range(node_ptr[n], node_ptr[n + 1]):
        s = node_slot[k]
        a0 += fe_flat[s, 0]
        a1 += fe_flat[s, 1]
        a2 += fe_flat[s, 2]
        b0 += fe_flat[s, 3]
        b1 += fe_flat[s, 4]
        b2 += fe_flat[s, 5]
    return a0, a1, a2, b0, b1, b2


@njit(cache=True, parallel=True)
def gather_forces(fe_flat, node_ptr, node_slot, f):
    """f[n] = sum of element nodal forces incident to node n: the order of summation the element kernels' own
    scatter keeps (the tests hold the two to the same bits).

    ``fe_flat`` (n_el * nen, 3); ``node_ptr`` (n_nodes + 1,) and ``node_slot`` (n_el * nen,) are the
    node -> (element, local node) incidence in CSR form (slot = e * nen + local); ``f`` (n_nodes, 3)."""
    for n in prange(f.shape[0]):
        fx, fy, fz = _node_sum3(fe_flat, node_ptr, node_slot, n)
        f[n, 0] = fx
        f[n, 1] = fy
        f[n, 2] = fz


@njit(cache=True, parallel=True)
def gather_forces_moments(fe_flat, node_ptr, node_slot, f, mom):
    """f[n] += incident element forces (columns 0-2); mom[n] = incident element moments (columns 3-5).

    ``fe_flat`` (n_el * nen, 6); CSR as in :func:`gather_forces`."""
    for n in prange(f.shape[0]):
        a0, a1, a2, b0, b1, b2 = _node_sum6(fe_flat, node_ptr, node_slot, n)
        f[n, 0] += a0
        f[n, 1] += a1
        f[n, 2] += a2
        mom[n, 0] = b0
        mom[n, 1] = b1
        mom[n, 2] = b2


@njit(cache=True, parallel=True)
def add_shell_nodal(s_nodal, f, mom):
    """f[n] += the shells' nodal forces s_nodal[n, 0:3], mom[n] = their moments s_nodal[n, 3:6], and ``s_nodal``
    zeroed for the next step: what :func:`gather_forces_moments` does with forces the shell kernel added up per
    node itself (``shell_bt_forces(..., scatter_to=s_nodal)``)."""
    for n in prange(f.shape[0]):
        f[n, 0] += s_nodal[n, 0]
        f[n, 1] += s_nodal[n, 1]
        f[n, 2] += s_nodal[n, 2]
        mom[n, 0] = s_nodal[n, 3]
        mom[n, 1] = s_nodal[n, 4]
        mom[n, 2] = s_nodal[n, 5]
        for c in range(6):
            s_nodal[n, c] = 0.0


def split_scatter(conn: np.ndarray, n_nodes: int, n_groups: int) -> types.SimpleNamespace:
    """How ``n_groups`` threads add the element forces of ``conn`` (n_el, nen) to the nodes without racing and
    with the bits of one thread.

    The elements are cut into ``n_groups`` consecutive ranges as the kernels' chunks cut them (``n_chunks =
    n_groups``), one per thread. A node's forces must be summed in element order, so the lowest range that touches
    it adds to the node itself, first; every later range writes its contributions to that node into rows of a
    buffer, which :func:`add_split` then adds in element order. Returns ``slot`` (n_el, nen) int64, the buffer row of
    each (element, local node) or -1 where it adds to the node itself, ``rows`` the buffer's row count, and the
    buffered nodes ``node`` with their rows ``ptr[k]:ptr[k+1]`` (consecutive, in element order). Only nodes on the
    ranges' boundaries are buffered, so for a mesh numbered along its length the buffer is a small fraction of the
    per-element forces a gather would read back."""
    n_el, nen = conn.shape
    chunk = max(1, -(-n_el // n_groups))
    group_of_slot = np.repeat(np.arange(n_el, dtype=np.int64) // chunk, nen)
    flat = conn.ravel()
    first_group = np.full(n_nodes, n_groups, dtype=np.int64)
    np.minimum.at(first_group, flat, group_of_slot)
    buffered = np.nonzero(group_of_slot > first_group[flat])[0]
    buffered = buffered[np.argsort(flat[buffered], kind="stable")]  # by node, in element order within a node
    slot = np.full(n_el * nen, -1, dtype=np.int64)
    slot[buffered] = np.arange(len(buffered), dtype=np.int64)
    node, counts = np.unique(flat[buffered], return_counts=True)
    ptr = np.zeros(len(node) + 1, dtype=np.int64)
    np.cumsum(counts, out=ptr[1:])
    return types.SimpleNamespace(slot=slot.reshape(n_el, nen), rows=len(buffered), node=node.astype(np.int64),
                                 ptr=ptr)


@njit(cache=True, parallel=True)
def add_split(buf, node, ptr, f):
    """f[node[k]] += the buffer rows ``ptr[k]:ptr[k+1]`` in order, and those rows zeroed for the next step (so an
    element that writes nothing, eroded or rigid, adds nothing): the later threads' share of the scatter that
    :func:`split_scatter` lays out. ``buf`` (rows, ncomp), ``f`` (n_nodes, >= ncomp)."""
    ncomp = buf.shape[1]
    for k in prange(node.shape[0]):
        n = node[k]
        for r in range(ptr[k], ptr[k + 1]):
            for c in range(ncomp):
                f[n, c] += buf[r, c]
                buf[r, c] = 0.0


def incidence_csr(conn: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Node -> element-slot incidence (CSR) for ``conn`` (n_el, nen) 0-based; built once before the loop."""
    flat = conn.ravel()
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=n_nodes)
    ptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(counts, out=ptr[1:])
    return ptr, order.astype(np.int64)


@njit(cache=True)
def curve_value(k, t, curve_ptr, curve_x, curve_y):
    """Linear interpolation of packed curve ``k`` at ``t``; constant beyond its end points."""
    lo, hi = curve_ptr[k], curve_ptr[k + 1]
    if t <= curve_x[lo]:
        return curve_y[lo]
    if t >= curve_x[hi - 1]:
        return curve_y[hi - 1]
    a, b = lo, hi - 1
    while b - a > 1:
        mid = (a + b) // 2
        if curve_x[mid] <= t:
            a = mid
        else:
            b = mid
    dx = curve_x[b] - curve_x[a]
    if dx <= 0.0:
        return curve_y[b]
    return curve_y[a] + (curve_y[b] - curve_y[a]) * (t - curve_x[a]) / dx


@njit(cache=True, parallel=True)
def nodal_loads(fext, t, ln_node, ln_dof, ln_curve, ln_sf, curve_ptr, curve_x, curve_y, clear_all=True):
    """fext = 0, then add sf * curve(t) on each (node, dof) of *LOAD_NODE_SET (dof 0..2).

    ``clear_all=False`` zeroes only the loaded (node, dof) entries instead of every node: the same result when
    nothing else writes ``fext`` (the time loop passes it when there are no body loads), without a pass over all
    nodes every step."""
    if clear_all:
        for n in prange(fext.shape[0]):
            fext[n, 0] = 0.0
            fext[n, 1] = 0.0
            fext[n, 2] = 0.0
    else:
        for k in range(ln_node.shape[0]):
            fext[ln_node[k], ln_dof[k]] = 0.0
    for k in range(ln_node.shape[0]):
        fext[ln_node[k], ln_dof[k]] += ln_sf[k] * curve_value(ln_curve[k], t, curve_ptr, curve_x, curve_y)


@njit(cache=True, parallel=True)
def update_velocity(v, vprev, acc, fint, fext, inv_mass, fixed, dt_avg, damp):
    """vprev = v; acc = (fint + fext) / m; v += acc dt_avg; constrained dofs (``fixed`` != 0) get v = a = 0.

    ``damp`` (n_nodes,) is the mass-proportional damping coefficient D (1/ms) of each node (*DAMPING_GLOBAL
    VALDMP; 0 = undamped). A damped node gets the damping force -D m v^n with v^n = (v^(n-1/2) + v^(n+1/2)) / 2,
    i.e. v^(n+1/2) = ((1 - D dt_avg / 2) v^(n-1/2) + dt_avg a^n) / (1 + D dt_avg / 2) (implicit in the damping
    term, unconditionally stable); an undamped node runs exactly the undamped update (bit-identical results).
    Returns the energy the damping dissipated in this step, sum D m (v^n)^2 dt_avg (J, >= 0)."""
    dissipated = 0.0
    for n in prange(v.shape[0]):
        d = damp[n]
        h = 0.5 * d * dt_avg
        w = 0.0
        for c in range(3):
            vprev[n, c] = v[n, c]
            if fixed[n, c] != 0:
                acc[n, c] = 0.0
                v[n, c] = 0.0
            else:
                acc[n, c] = (fint[n, c] + fext[n, c]) * inv_mass[n]
                if d == 0.0:
                    v[n, c] += acc[n, c] * dt_avg
                else:
                    v[n, c] = ((1.0 - h) * vprev[n, c] + acc[n, c] * dt_avg) / (1.0 + h)
                    vm = 0.5 * (vprev[n, c] + v[n, c])
                    w += vm * vm
        if d != 0.0 and inv_mass[n] > 0.0:
            dissipated += d * dt_avg * w / inv_mass[n]
    return dissipated


@njit(cache=True)
def apply_prescribed(v, vprev, x, x0, mass, t_mid, t_new, dt, dt_prev, pm_node, pm_dof, pm_vad, pm_curve,
                     pm_sf, pm_birth, pm_death, curve_ptr, curve_x, curve_y, reaction):
    """Impose *BOUNDARY_PRESCRIBED_MOTION on (node, dof) pairs; returns the work of the reactions over
    the half steps before and after t_n (as :func:`kinetic_and_work`).

    VAD 0: velocity = sf * curve(t_mid); 1: acceleration (v += sf * curve dt_avg); 2: displacement
    (v = (u(t_new) - u_now) / dt). Outside [birth, death] the dof is free. ``reaction`` (n_pm,) gets
    the force needed (kN), m (v_imposed - v_free) / dt_avg."""
    dt_avg = 0.5 * (dt_prev + dt)
    w_before = 0.0
    w_after = 0.0
    # a node set's entries share one curve: its value at t_mid (VAD 0, 1) and at t_new (VAD 2) is looked up once
    # per run of entries with the same curve
    curve_mid, value_mid = -1, 0.0
    curve_new, value_new = -1, 0.0
    for k in range(pm_node.shape[0]):
        if t_mid < pm_birth[k] or t_mid > pm_death[k]:
            reaction[k] = 0.0
            continue
        n, c = pm_node[k], pm_dof[k]
        free = v[n, c]
        if pm_vad[k] == 0 or pm_vad[k] == 1:
            if pm_curve[k] != curve_mid:
                curve_mid = pm_curve[k]
                value_mid = curve_value(curve_mid, t_mid, curve_ptr, curve_x, curve_y)
            if pm_vad[k] == 0:
                target = pm_sf[k] * value_mid
            else:
                target = vprev[n, c] + pm_sf[k] * value_mid * dt_avg
        else:
            if pm_curve[k] != curve_new:
                curve_new = pm_curve[k]
                value_new = curve_value(curve_new, t_new, curve_ptr, curve_x, curve_y)
            target = (x0[n, c] + pm_sf[k] * value_new - x[n, c]) / dt
        v[n, c] = target
        r = 0.0
        if dt_avg > 0.0:
            r = mass[n] * (target - free) / dt_avg
        reaction[k] = r
        w_before += r * vprev[n, c] * (0.5 * dt_prev)
        w_after += r * target * (0.5 * dt)
    return w_before, w_after


@njit(cache=True, parallel=True)
def kinetic_and_work(v, vprev, mass, fext, dt_prev, dt_new):
    """Kinetic energy 1/2 m v^(n-1/2).v^(n+1/2) and the work of fext^n split at t_n: over the half step
    before (f.v^(n-1/2) dt_prev/2) and after (f.v^(n+1/2) dt_new/2), so energies can be reported at t_n."""
    ke = 0.0
    w_before = 0.0
    w_after = 0.0
    for n in prange(v.shape[0]):
        for c in range(3):
            ke += 0.5 * mass[n] * v[n, c] * vprev[n, c]
            w_before += fext[n, c] * vprev[n, c] * (0.5 * dt_prev)
            w_after += fext[n, c] * v[n, c] * (0.5 * dt_new)
    return ke, w_before, w_after


@njit(cache=True, parallel=True)
def move_nodes(x, v, dt):
    """x += v dt."""
    for n in prange(x.shape[0]):
        for c in range(3):
            x[n, c] += v[n, c] * dt


@njit(cache=True)
def mass_scale_cycle(target, dte, e_rho, e_c, e_mass0, conn, share, mass, inv_mass, rot, inv_rot, alpha):
    """Selective mass scaling during the run (LS-DYNA DT2MS < 0, applied every cycle): every element whose stable
    step ``dte`` is below ``target`` gets its density raised by (target / dte)^2 so that its step becomes ``target``;
    the added mass goes to its nodes in the element's lumping shares ``share`` (n_el, nen), and to their rotary
    inertia with factor ``alpha`` (n_el,) (0 for hexahedra). ``e_mass0`` (n_el,) is rho0 V0 (or rho0 A0 t).
    Returns the mass added in this call (kg)."""
    added = 0.0
    for e in range(dte.shape[0]):
        if dte[e] < target:
            f = (target / dte[e]) ** 2
            dm = e_mass0[e] * (e_rho[e] * (f - 1.0))
            e_rho[e] *= f
            e_c[e] /= f ** 0.5
            dte[e] = target
            added += dm
            for i in range(conn.shape[1]):
                n = conn[e, i]
                mass[n] += dm * share[e, i]
                inv_mass[n] = 1.0 / mass[n]
                if alpha[e] > 0.0:
                    rot[n] += dm * share[e, i] * alpha[e]
                    inv_rot[n] = 1.0 / rot[n]
    return added


@njit(cache=True)
def any_nonzero(flags):
    """Whether any entry of ``flags`` is non-zero (the per-step element error check, without numpy's call cost)."""
    for i in range(flags.shape[0]):
        if flags[i] != 0:
            return True
    return False


@njit(cache=True)
def newly_flagged(flags, seen):
    """Whether some entry of ``flags`` is non-zero while its ``seen`` entry is not (an element eroded this step)."""
    for i in range(flags.shape[0]):
        if flags[i] != 0 and not seen[i]:
            return True
    return False


@njit(cache=True)
def smallest(values, empty):
    """The smallest entry of ``values`` (NaN if one is NaN, as numpy's min), ``empty`` for an empty array."""
    if values.shape[0] == 0:
        return empty
    low = values[0]
    for i in range(values.shape[0]):
        v = values[i]
        if v != v:
            return v
        if v < low:
            low = v
    return low


@njit(cache=True)
def rigid_prescribed_velocities(pv, pv_on, t_mid, body, dof, curve, sf, birth, death, curve_ptr, curve_x, curve_y):
    """*BOUNDARY_PRESCRIBED_MOTION_RIGID at the mid-step time ``t_mid``: ``pv`` (n_bodies, 6) gets the prescribed
    velocity sf * curve(t_mid) of each motion active then (birth <= t_mid <= death) in its dof (0-2 centre of mass,
    3-5 angular velocity), ``pv_on`` (n_bodies, 6) is 1 exactly there and 0 elsewhere."""
    for b in range(pv_on.shape[0]):
        for c in range(6):
            pv_on[b, c] = 0
    for k in range(body.shape[0]):
        if birth[k] <= t_mid <= death[k]:
            pv[body[k], dof[k]] = sf[k] * curve_value(curve[k], t_mid, curve_ptr, curve_x, curve_y)
            pv_on[body[k], dof[k]] = 1
