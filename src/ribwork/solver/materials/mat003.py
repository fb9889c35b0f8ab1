"""*MAT_PLASTIC_KINEMATIC (MAT_003): bilinear elastic-plastic, mixed hardening, Cowper-Symonds.

As in the LS-DYNA Keyword Manual (material 3): yield stress

    sigma_y = [1 + (eps_dot / C)^(1/P)] (sigma_0 + beta E_p eps_p),   E_p = E Etan / (E - Etan)

with beta = 0 kinematic and beta = 1 isotropic hardening; the back stress grows with
(1 - beta) E_p. Elements erode when the effective plastic strain reaches FS.
VP = 0 scales the yield stress with the total effective (deviatoric) strain rate
sqrt(2/3 D':D'); VP = 1 is the viscoplastic form in which the plastic strain rate
d(eps_p)/dt enters the Cowper-Symonds factor (solved here by Newton iteration).

Deliberate differences from LS-DYNA, stated so results can be compared:
* the return-mapping denominator is exact for linear hardening, 3G + (1-beta) E_p + F beta E_p,
  where LS-DYNA uses 3G + E_p; the two agree for rate-independent input (F = 1) and differ only
  in how fast rate-scaled isotropic hardening converges within one step;
* strain rates are in 1/ms (ribwork's unit system): 1 /s = 1e-3 /ms, so SRC must be given in 1/ms
  (e.g. the common steel value C = 40.4 /s is SRC = 0.0404).

Filtered strain rate (VP = 0). The yield stress responds to the strain rate of the step, which the element
computes from the nodal velocities, so the Cowper-Symonds term acts as a viscosity of
eta = d(sigma_y)/d(rate) = sigma_y0 (F - 1) / (P rate) on the element; with P = 7 and bone's C = 2.5 /s this is
far above what the explicit step tolerates (a viscous stress eta D is stable only for dt below about
rho L^2 / eta; for a 1 mm cortical hexahedron at 100 /s that is 1e-5 ms against a step of 3e-4 ms). The
unfiltered update therefore chatters once it yields: a single hexahedron pulled at 1-100 /s shows a sawtooth
reaction up to 25 % above its median and settles about 20 % below the Cowper-Symonds yield. The rate that
enters F is therefore low-pass filtered per integration point,

    r <- r + (1 - exp(-r dt / W)) (rate - r),    W = 0.1 SIGY / E

(:func:`filtered_rate`; the first step takes the instantaneous rate), a first-order filter whose time
constant is the time the material needs to strain by W at the current rate: a tenth of the yield strain, so
the filter follows any loading that changes its rate over more than a few tenths of the yield strain and
settles long before the element yields. A fixed time constant cannot do both: the effective viscosity grows
as rate^(1/P - 1), so a constant that smooths a 1 /s pull lags a 100 /s one. Measured with
:mod:`ribwork.solver.rate_pull` (cortical bone): on a 1 mm hexahedron, windows of 0.05-0.2 x the yield strain
settle within 0.5 % of the Cowper-Symonds yield at 1, 10 and 100 /s without chatter, 0.02 x chatters at 10 and
100 /s and 0.5 x lags 12 % at 1 /s; with 0.1 x, a 2.5 mm hexahedron and BT shell settle within 0.35 %. The
window is a strain, so it does not depend on the element size (the controlling element's c dt / L is TSSFAC).
The filtered rate is the second state variable of the point (``epsp[1]``); callers that pass a one-element
``epsp`` get the unfiltered rate. Other codes filter the same way: LS-DYNA's *MAT_024 has VP = 3, "same as
VP=0, but with filtered effective total strain rates (only available for shells)" (Keyword Manual, as
transcribed in ansys-dyna-core's keyword classes, MAT_PIECEWISE_LINEAR_PLASTICITY); Abaqus/Explicit filters
the equivalent plastic strain rate with SRATE FACTOR (default 0.9 per increment, or a time constant SRATE
TIME; Abaqus Keywords Reference, *MATERIAL); Radioss LAW44 (which MAT_003 maps to) has FSMOOTH and a cut-off
frequency FCUT (Radioss Reference Guide, /MAT/LAW44). The filter law and W are ribwork's choice; LS-DYNA's
own filter constants were not found in what we could read, so results differ from LS-DYNA's VP = 0 by the
chatter it shows and we do not.
VP = 1 (plastic strain rate, solved implicitly by Newton iteration) needs no filter and is left unfiltered.

State per integration point: stress (6), back stress (6), effective plastic strain, filtered effective strain
rate.
"""
from __future__ import annotations

import math

from numba import njit

from ribwork.solver.materials import P_BETA, P_EP, P_G, P_LAM, P_RATE_WINDOW, P_SIGY, P_SRC, P_SRP, P_VP


@njit(cache=True)
def cowper_symonds_factor(rate, c, p):
    """1 + (rate / C)^(1/P); 1 when C <= 0 (no rate effects). ``rate`` and ``c`` in 1/ms."""
    if c <= 0.0 or rate <= 0.0:
        return 1.0
    return 1.0 + (rate / c) ** (1.0 / p)


@njit(cache=True)
def filtered_rate(previous, rate, dt, window):
    """One step of the strain-window low-pass filter: r <- r + (1 - exp(-r dt / window)) (rate - r) (with the
    instantaneous rate in place of r on the first step, r = 0), i.e. a first-order filter whose time constant is
    the time the material takes to strain by ``window`` at the current rate; ``rate`` itself when ``window`` <= 0."""
    if window <= 0.0:
        return rate
    return previous + (1.0 - math.exp(-(previous if previous > 0.0 else rate) * dt / window)) * (rate - previous)


@njit(cache=True)
def filter_gain(previous, dt, window):
    """The gain 1 - exp(-r dt / window) of :func:`filtered_rate` for a previous filtered rate ``previous`` > 0 and
    ``window`` > 0 (it does not depend on the new rate, so a caller that updates one point several times in a
    step computes it once); -1 where it does depend on the new rate (first step) or there is no filter."""
    if window <= 0.0 or not previous > 0.0:
        return -1.0
    return 1.0 - math.exp(-previous * dt / window)


@njit(cache=True)
def elastic_trial(lam, g, dt, d0, d1, d2, d3, d4, d5, s0, s1, s2, s3, s4, s5, b0, b1, b2, b3, b4, b5):
    """The elastic trial stress of strain rate ``d`` over ``dt`` from stress ``s`` and its von Mises equivalent
    relative to back stress ``b``: (s0', ..., s5', seq). Scalars in and out, so that an element kernel's elastic
    points pay for no call with array arguments (each costs some 30 ns, more than the update itself); the return
    mapping computes its trial with this function, so the two give the same bits."""
    tr = (d0 + d1 + d2) * dt
    s0 += lam * tr + 2.0 * g * d0 * dt
    s1 += lam * tr + 2.0 * g * d1 * dt
    s2 += lam * tr + 2.0 * g * d2 * dt
    s3 += 2.0 * g * d3 * dt
    s4 += 2.0 * g * d4 * dt
    s5 += 2.0 * g * d5 * dt
    pm = (s0 + s1 + s2) / 3.0
    # xi = deviatoric trial stress minus back stress
    x0, x1, x2 = s0 - pm - b0, s1 - pm - b1, s2 - pm - b2
    x3, x4, x5 = s3 - b3, s4 - b4, s5 - b5
    seq = math.sqrt(1.5 * (x0 * x0 + x1 * x1 + x2 * x2 + 2.0 * (x3 * x3 + x4 * x4 + x5 * x5)))
    return s0, s1, s2, s3, s4, s5, seq


@njit(cache=True)
def plane_stress_elastic_trial(lam, g, dt, d0, d1, d3, d4, d5, s0, s1, s3, s4, s5, b0, b1, b2, b3, b4, b5):
    """The first pass of :func:`mat003_plane_stress_update_at`'s secant iteration, in scalars: the elastic thickness
    strain rate dz = -nu / (1 - nu) (d0 + d1) and :func:`elastic_trial` from sigma_zz = 0. Returns (seq, s0', s1',
    s3', s4', s5', dz), with seq = inf where sigma_zz is not within the iteration's tolerance (the point iterates);
    a point whose seq lies at or under its rate-independent yield stress is updated by these values exactly as the
    iteration would update it."""
    nu = lam / (2.0 * (lam + g))
    dz = -nu / (1.0 - nu) * (d0 + d1)  # elastic guess
    n0, n1, n2, n3, n4, n5, seq = elastic_trial(lam, g, dt, d0, d1, dz, d3, d4, d5, s0, s1, 0.0, s3, s4, s5, b0, b1,
                                                b2, b3, b4, b5)
    if not abs(n2) <= 1e-12 * (abs(n0) + abs(n1) + 1e-30):
        seq = math.inf
    return seq, n0, n1, n3, n4, n5, dz


@njit(cache=True)
def effective_rate(d0, d1, d2, d3, d4, d5):
    """The effective (deviatoric) strain rate sqrt(2/3 D':D') of strain rate ``d`` (tensor shears), 1/ms."""
    dm = (d0 + d1 + d2) / 3.0
    a0, a1, a2 = d0 - dm, d1 - dm, d2 - dm
    return math.sqrt(2.0 / 3.0 * (a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * (d3 * d3 + d4 * d4 + d5 * d5)))


@njit(cache=True)
def mat003_update(p, d, dt, sig, back, epsp):
    """Radial-return update of one solid integration point; returns the plastic strain increment.

    ``d``: (6,) strain rate [dxx, dyy, dzz, dxy, dyz, dzx] (tensor shears) 1/ms; ``sig``, ``back``:
    (6,) GPa updated in place (already Jaumann-rotated by the caller); ``epsp``: (1,) effective plastic strain, or
    (2,) effective plastic strain and filtered effective strain rate (1/ms), both updated; with (1,) the Cowper-
    Symonds factor uses the unfiltered rate of this step.
    """
    return _radial_return(p.reshape(1, p.shape[0]), 0, d, dt, sig.reshape(1, 6), back.reshape(1, 6),
                          epsp.reshape(1, epsp.shape[0]), 0, -1.0)


@njit(cache=True)
def mat003_update_at(mat_p, m, d, dt, sig, back, epsp, i):
    """:func:`mat003_update` of point ``i``: row ``i`` of ``sig``, ``back`` (n, 6) and ``epsp`` (n, 1 or 2), with
    material row ``m`` of ``mat_p``.

    The element kernels' entry: indices, not row views, because every view costs two atomic reference-count
    updates that the compiler does not remove in a kernel this large (and that threads contend for)."""
    return _radial_return(mat_p, m, d, dt, sig, back, epsp, i, -1.0)


@njit(cache=True)
def _radial_return(mat_p, m, d, dt, sig, back, epsp, i, gain):
    """:func:`mat003_update_at` with the rate filter's gain given (``gain`` >= 0, from :func:`filter_gain`) or
    computed here (``gain`` < 0)."""
    g, lam, ep, beta = mat_p[m, P_G], mat_p[m, P_LAM], mat_p[m, P_EP], mat_p[m, P_BETA]
    s0, s1, s2, s3, s4, s5, seq = elastic_trial(lam, g, dt, d[0], d[1], d[2], d[3], d[4], d[5], sig[i, 0], sig[i, 1],
                                                sig[i, 2], sig[i, 3], sig[i, 4], sig[i, 5], back[i, 0], back[i, 1],
                                                back[i, 2], back[i, 3], back[i, 4], back[i, 5])
    sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3], sig[i, 4], sig[i, 5] = s0, s1, s2, s3, s4, s5
    pm = (s0 + s1 + s2) / 3.0
    x0, x1, x2 = s0 - pm - back[i, 0], s1 - pm - back[i, 1], s2 - pm - back[i, 2]
    x3, x4, x5 = s3 - back[i, 3], s4 - back[i, 4], s5 - back[i, 5]
    hard = mat_p[m, P_SIGY] + beta * ep * epsp[i, 0]
    c, pp = mat_p[m, P_SRC], mat_p[m, P_SRP]
    vp = mat_p[m, P_VP] > 0.5
    factor = 1.0
    if c > 0.0 and not vp:
        rate = effective_rate(d[0], d[1], d[2], d[3], d[4], d[5])
        if epsp.shape[1] > 1:
            if gain >= 0.0:
                rate = epsp[i, 1] + gain * (rate - epsp[i, 1])
            else:
                rate = filtered_rate(epsp[i, 1], rate, dt, mat_p[m, P_RATE_WINDOW])
            epsp[i, 1] = rate
        # the factor is >= 1, so a point at or below the rate-independent yield stress stays elastic at any rate:
        # the power is evaluated only where it can decide
        if seq > hard:
            factor = cowper_symonds_factor(rate, c, pp)
    if seq <= factor * hard:
        return 0.0
    hk = (1.0 - beta) * ep
    if not vp or c <= 0.0:
        dep = (seq - factor * hard) / (3.0 * g + hk + factor * beta * ep)
    else:
        # viscoplastic: seq - (3G + hk) dep = F(dep/dt) (hard + beta ep dep), Newton on dep
        dep = (seq - hard) / (3.0 * g + hk + beta * ep)
        for _it in range(30):
            rate = dep / dt
            f_cs = cowper_symonds_factor(rate, c, pp)
            dfs = 0.0
            if rate > 0.0:
                dfs = (1.0 / pp) * (rate / c) ** (1.0 / pp - 1.0) / (c * dt)
            h = hard + beta * ep * dep
            res = seq - (3.0 * g + hk) * dep - f_cs * h
            jac = -(3.0 * g + hk) - dfs * h - f_cs * beta * ep
            step = -res / jac
            dep_new = dep + step
            if dep_new <= 0.0:
                dep_new = 0.5 * dep
            if abs(dep_new - dep) <= 1e-13 * (1.0 + dep):
                dep = dep_new
                break
            dep = dep_new
    ratio = 1.5 * dep / seq  # n = 1.5 xi / seq; ds = -2G dep n, dback = (2/3) hk dep n
    sig[i, 0] -= 2.0 * g * ratio * x0
    sig[i, 1] -= 2.0 * g * ratio * x1
    sig[i, 2] -= 2.0 * g * ratio * x2
    sig[i, 3] -= 2.0 * g * ratio * x3
    sig[i, 4] -= 2.0 * g * ratio * x4
    sig[i, 5] -= 2.0 * g * ratio * x5
    kb = 2.0 / 3.0 * hk * ratio
    back[i, 0] += kb * x0
    back[i, 1] += kb * x1
    back[i, 2] += kb * x2
    back[i, 3] += kb * x3
    back[i, 4] += kb * x4
    back[i, 5] += kb * x5
    epsp[i, 0] += dep
    return dep


@njit(cache=True)
def mat003_plane_stress_update(p, d, dt, sig, back, epsp, work):
    """Plane-stress MAT_003 update (shell layers): the thickness strain rate d[2] is found so that
    sigma_zz = 0 by secant iteration on the 3D radial return (LS-DYNA iterates likewise for shells).

    ``work``: (13,) scratch. On return d[2] holds the thickness strain rate (used for thickness update).
    Transverse shears d[4], d[5] enter the 3D update as usual.
    """
    return mat003_plane_stress_update_at(p.reshape(1, p.shape[0]), 0, d, dt, sig.reshape(1, 6), back.reshape(1, 6),
                                         epsp.reshape(1, epsp.shape[0]), 0, work)


@njit(cache=True)
def mat003_plane_stress_update_at(mat_p, m, d, dt, sig, back, epsp, i, work):
    """:func:`mat003_plane_stress_update` of point ``i`` (rows of ``sig``, ``back``, ``epsp`` as in
    :func:`mat003_update_at`), with material row ``m`` of ``mat_p``."""
    for c in range(6):
        work[c] = sig[i, c]
        work[6 + c] = back[i, c]
    work[12] = epsp[i, 0]
    rate0 = epsp[i, 1] if epsp.shape[1] > 1 else 0.0
    # every iteration restarts from rate0, so the filter's gain is the same in all of them
    gain = filter_gain(rate0, dt, mat_p[m, P_RATE_WINDOW]) if epsp.shape[1] > 1 else -1.0
    nu = mat_p[m, P_LAM] / (2.0 * (mat_p[m, P_LAM] + mat_p[m, P_G]))
    dz = -nu / (1.0 - nu) * (d[0] + d[1])  # elastic guess (as plane_stress_elastic_trial)
    dep = 0.0
    z_prev, s_prev = 0.0, 0.0
    have_prev = False
    for _it in range(40):
        for c in range(6):
            sig[i, c] = work[c]
            back[i, c] = work[6 + c]
        epsp[i, 0] = work[12]
        if epsp.shape[1] > 1:
            epsp[i, 1] = rate0
        sig[i, 2] = 0.0
        d[2] = dz
        dep = _radial_return(mat_p, m, d, dt, sig, back, epsp, i, gain)
        s = sig[i, 2]
        if abs(s) <= 1e-12 * (abs(sig[i, 0]) + abs(sig[i, 1]) + 1e-30):
            break
        if have_prev and s != s_prev:
            dz_new = dz - s * (dz - z_prev) / (s - s_prev)
        else:
            # elastic stiffness of sigma_zz to d_zz: (lam + 2G) dt
            dz_new = dz - s / ((mat_p[m, P_LAM] + 2.0 * mat_p[m, P_G]) * dt)
        z_prev, s_prev, have_prev = dz, s, True
        dz = dz_new
    sig[i, 2] = 0.0
    return dep
