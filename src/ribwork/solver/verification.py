"""Verification cases of the explicit solver against analytic answers, and the suite that runs them.

Each ``case_*`` function runs one small model, returns its rows (computed vs reference, error, tolerance,
pass/fail, where the reference comes from) and the data of its plot. The tests in ``tests/solver`` call the
same functions with their own assertions; :func:`run_verification_suite` runs them all for the report and
writes ``cases.csv`` and one PNG per case. ``quick`` selects the coarser meshes (minutes, not tens of minutes).
Errors are relative, |computed - reference| / |reference|, except where the reference is 0 (then absolute,
on a quantity that is already normalised).
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ribwork.solver import examples as ex
from ribwork.solver.run import Simulation
from ribwork.solver.verification_cases import CASE_NAMES

E, NU, RHO = 10.0, 0.3, 2.0e-6  # GPa, -, kg/mm^3: a bone-like elastic solid
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
G = E / (2 * (1 + NU))
C_D = math.sqrt((LAM + 2 * G) / RHO)  # dilatational wave speed, mm/ms
STEEL = dict(ro=7.85e-6, e=200.0, pr=0.3, sigy=0.25, etan=2.0)  # MAT_003 cases, GPa


@dataclass
class CaseResult:
    case: str
    title: str
    rows: list[dict] = field(default_factory=list)
    series: list[dict] = field(default_factory=list)  # lines to plot: x, y, label, style
    xlabel: str = ""
    ylabel: str = ""
    logx: bool = False
    logy: bool = False

    def add(self, quantity, computed, reference, tolerance, source, absolute=False):
        computed, reference = float(computed), float(reference)
        if absolute or reference == 0.0:
            error = abs(computed - reference)
        else:
            error = abs(computed - reference) / abs(reference)
        self.rows.append({"case": self.case, "quantity": quantity, "computed": computed, "reference": reference,
                          "error": error, "tolerance": tolerance, "passed": bool(error <= tolerance),
                          "reference source": source})
        return error

    def line(self, x, y, label, style="-"):
        self.series.append({"x": np.asarray(x, float), "y": np.asarray(y, float), "label": label, "style": style})

    @property
    def passed(self) -> bool:
        return all(r["passed"] for r in self.rows)


def _workdir(work_dir, name):
    path = Path(work_dir) / name
    path.mkdir(parents=True, exist_ok=True)
    return path


def _read(path, name):
    import pandas as pd

    return pd.read_csv(Path(path) / name)


# ------------------------------------------------------------------------------------------ hexahedra
def case_hex_patch(work_dir, quick=True) -> CaseResult:
    """Dynamic constant-strain patch test: boundary nodes of a distorted 3x3x3 block move with v = A x0, interior
    nodes start on the same field; they must stay on it (uniform F, uniform stress) to round-off."""
    r = CaseResult("hex_patch", "Hexahedron patch test (distorted mesh, uniform strain rate)",
                   xlabel="time (ms)", ylabel="max interior-node deviation / displacement scale (-)", logy=True)
    m = ex.hex_block(3, 3, 3, 3.0, 3.0, 3.0)
    xyz = m.node_xyz
    boundary = np.any((xyz == 0) | (xyz == 3.0), axis=1)
    rng = np.random.default_rng(3)
    xyz[~boundary] += 0.15 * rng.uniform(-1, 1, (np.sum(~boundary), 3))
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU), ihq=5)
    a = np.array([[1.0, 0.3, -0.2], [0.1, -0.5, 0.4], [0.25, 0.05, 0.7]])  # 1/ms, 0.05 ms -> ~5 % strain
    v0 = xyz @ a.T
    ex.add_curve(m, 1, [0.0, 1e3], [1.0, 1.0])
    sid = 10
    for nid, vel in zip(m.node_id[boundary], v0[boundary]):
        ex.add_node_set(m, sid, [nid])
        for dof in range(3):
            ex.add_motion(m, sid, dof + 1, 1, sf=float(vel[dof]))
        sid += 1
    end = 0.05
    ex.add_controls(m, end, q1=0.0, q2=0.0, glstat_dt=end / 10)
    sim = Simulation(m, initial_velocity=v0)
    sim.run(_workdir(work_dir, "hex_patch"))
    exact = xyz + end * v0
    scale = np.abs(end * v0).max()
    dev = np.abs(sim.x[~boundary] - exact[~boundary]).max() / scale
    spread = np.abs(sim.sig - sim.sig.mean(axis=0)).max() / np.abs(sim.sig).max()
    r.add("interior node deviation from the linear field (relative)", dev, 0.0, 1e-10,
          "uniform-strain property, Flanagan & Belytschko (1981)", absolute=True)
    r.add("stress non-uniformity across elements (relative)", spread, 0.0, 1e-10,
          "uniform-strain property, Flanagan & Belytschko (1981)", absolute=True)
    r.line([0, end], [max(dev, 1e-17)] * 2, "computed (end of run)", "o-")
    r.line([0, end], [1e-10, 1e-10], "tolerance", "k--")
    return r


def _rotate_rigidly(x, axis, step, sig, steps=2000, dt=1e-3):
    """Rotate nodes ``x`` rigidly through 360 degrees about unit ``axis`` in ``steps`` exact rotations, calling
    ``step(x_new, velocity, angular_velocity, dt)`` each time (chord velocity; the angular velocity the midpoint
    rule sees, 2 tan(dtheta/2)/dt); returns the final nodes, and the angle (deg) and largest |sig|/E every 20 steps."""
    dth = 2 * np.pi / steps
    kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(dth) * kx + (1 - np.cos(dth)) * kx @ kx
    omega = np.tile(axis * 2 * np.tan(dth / 2) / dt, (len(x), 1))
    angles, smax = [], []
    for k in range(steps):
        x_new = x @ rot.T
        step(x_new, (x_new - x) / dt, omega, dt)
        x = x_new
        if k % 20 == 19:
            angles.append(np.degrees((k + 1) * dth))
            smax.append(max(np.abs(sig).max() / E, 1e-18))
    return x, angles, smax


def case_hex_rotation(work_dir, quick=True, ihq=5, qh=0.1) -> CaseResult:
    """A distorted 2 x 2 x 2 block of hexahedra (stiffness hourglass ``ihq``, ``qh``) rotated rigidly through 360
    degrees about an oblique axis in 2000 exact rotation steps (kernel driven with chord velocities)."""
    from ribwork.solver.elements.hex8 import hex8_forces
    from ribwork.solver.materials import material_row

    r = CaseResult("hex_rotation", "Hexahedra rotated rigidly through 360 degrees", xlabel="rotation angle (degrees)",
                   ylabel="largest stress / E (-)", logy=True)
    m = ex.hex_block(2, 2, 2, 2.0, 2.0, 2.0)
    x = m.node_xyz.copy()
    x[13] += np.array([0.2, -0.15, 0.1])  # the centre node: every element distorted
    x0 = x.copy()
    conn = m.solid_nodes - 1
    ne, nch = len(conn), 2
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    kind, row = material_row(ex.elastic(1, RHO, E, NU))
    sig, hgq = np.zeros((ne, 6)), np.zeros((ne, 4, 3))
    state = [np.zeros((ne, 6)), np.zeros((ne, 1)), np.zeros(ne, np.int8), np.zeros((ne, 8, 3)), np.zeros(ne),
             np.zeros(ne), np.zeros(ne), np.zeros(ne), np.zeros(ne, np.int8)]
    scratch = [np.zeros((nch, 8, 3)), np.zeros((nch, 8, 3)), np.zeros((nch, 3, 8)), np.zeros((nch, 4, 8)),
               np.zeros((nch, 6)), np.zeros((nch, 3)), np.zeros((nch, 4, 3))]

    # the nodal forces are added to a nodal array with an empty split layout, as the time loop on one thread adds
    # them, so that this case runs the kernel build the time loop compiles
    nodal, split = np.zeros((len(x), 3)), (np.zeros((0, 8), np.int64), np.zeros((0, 3)))

    def step(x_new, vel, _omega, dt):
        hex8_forces(x_new, vel, conn, np.zeros(ne, np.int64), np.array([kind]), row[None], np.full(ne, RHO),
                    np.full(ne, C_D), np.full(ne, ihq, np.int64), np.full(ne, qh), 0.0, 0.0, dt, sig, state[0],
                    state[1], hgq, *state[2:], nch, *scratch, nodal, *split)

    x, angles, smax = _rotate_rigidly(x, axis, step, sig)
    r.add("largest stress after 360 degrees / E", smax[-1], 0.0, 1e-9,
          "objectivity: rigid motion is stress-free (mid-step gradient, Cayley property, Simo & Hughes 8.3)",
          absolute=True)
    r.add("largest stiffness-hourglass force after 360 degrees (kN)", np.abs(hgq).max(), 0.0, 1e-12,
          "rigid motion has no hourglass component", absolute=True)
    r.line(angles, smax, "computed")
    r.line([0, 360], [1e-9, 1e-9], "tolerance", "k--")
    return r


def case_wave_arrival(work_dir, quick=True) -> CaseResult:
    """Velocity step into a uniaxial-strain bar: half-amplitude arrival at 50, 100, 150 mm vs x / c_d."""
    r = CaseResult("wave_arrival", "Elastic wave arrival in a bar (uniaxial strain)", xlabel="time (ms)",
                   ylabel="axial velocity (mm/ms = m/s)")
    m = ex.hex_block(200, 1, 1, 200.0, 1.0, 1.0)
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU))
    ex.add_spc(m, ex.add_node_set(m, 1, m.node_id), (0, 1, 1))
    ex.add_node_set(m, 2, ex.nodes_where(m, m.node_xyz[:, 0] == 0))
    ex.add_motion(m, 2, 1, ex.add_curve(m, 1, [0, 1e3], [1.0, 1.0]))
    ex.add_controls(m, 0.07, nodout_dt=2e-4)
    stations = (50.0, 100.0, 150.0)
    m.history_nodes = [int(m.node_id[np.flatnonzero(m.node_xyz[:, 0] == s)[0]]) for s in stations]
    out = _workdir(work_dir, "wave_arrival")
    Simulation(m).run(out)
    nod = _read(out, "nodout.csv")
    for nid, s in zip(m.history_nodes, stations):
        d = nod[nod.node == nid]
        t, v = d.time.to_numpy(), d.x_vel.to_numpy()
        k = int(np.argmax(v >= 0.5))
        t_arr = t[k - 1] + (0.5 - v[k - 1]) * (t[k] - t[k - 1]) / (v[k] - v[k - 1])
        r.add(f"arrival time at x = {s:.0f} mm (ms)", t_arr, s / C_D, 0.02,
              "c_d = sqrt((lambda + 2G)/rho), Graff, Wave Motion in Elastic Solids, ch. 2")
        r.line(t, v, f"x = {s:.0f} mm")
        r.line([s / C_D] * 2, [0, 1.2], f"x / c_d = {s / C_D:.4f} ms", "k:")
    return r


def case_bar_vibration(work_dir, quick=True) -> CaseResult:
    """Fixed-free bar in its first axial mode: period 4 L / c_d and total-energy drift over 10 periods."""
    r = CaseResult("bar_vibration", "Free axial vibration of a bar, energy conservation", xlabel="time (ms)",
                   ylabel="tip displacement (mm)")
    length = 50.0
    m = ex.hex_block(50, 1, 1, length, 1.0, 1.0)
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU))
    ex.add_spc(m, ex.add_node_set(m, 1, m.node_id), (0, 1, 1))
    ex.add_spc(m, ex.add_node_set(m, 3, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1))
    period = 4 * length / C_D
    ex.add_controls(m, 10 * period, q1=0.0, q2=0.0, glstat_dt=period / 40, nodout_dt=period / 200)
    tip = int(m.node_id[np.flatnonzero(m.node_xyz[:, 0] == length)[0]])
    m.history_nodes = [tip]
    v0 = np.zeros((m.n_nodes, 3))
    v0[:, 0] = np.sin(np.pi * m.node_xyz[:, 0] / (2 * length))
    out = _workdir(work_dir, "bar_vibration")
    Simulation(m, initial_velocity=v0).run(out)
    gl = _read(out, "glstat.csv")
    drift = np.abs(gl.total - gl.total.iloc[0]).max() / gl.total.iloc[0]
    d = _read(out, "nodout.csv")
    t, u = d.time.to_numpy(), d.x_disp.to_numpy()
    up = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))
    tz = t[up] - u[up] * (t[up + 1] - t[up]) / (u[up + 1] - u[up])
    r.add("first axial period (ms)", np.mean(np.diff(tz)), period, 0.01,
          "T = 4 L / c_d, fixed-free bar (Rao, Mechanical Vibrations)")
    r.add("total energy drift over 10 periods (relative)", drift, 0.0, 0.005, "energy conservation",
          absolute=True)
    r.line(t, u, "computed")
    amp = 2 * length / (np.pi * C_D)  # u = (v0 / omega) sin(omega t), omega = pi c / (2 L)
    r.line(t, amp * np.sin(np.pi * C_D * t / (2 * length)), "analytic", "k--")
    return r


def hex_cantilever(n_thick, work_dir, ihq=2, qh=0.1, tssfac=0.9):
    """Tip deflection / Timoshenko theory of a 100 x 10 x 10 mm hexahedron cantilever (5n x n x n elements)."""
    length, h, load = 100.0, 10.0, 1e-3
    inertia = h ** 4 / 12
    ref = load * length ** 3 / (3 * E * inertia) + load * length / (5 / 6 * G * h * h)
    period = 2 * np.pi / (1.8751 ** 2 * np.sqrt(E * inertia / (RHO * h * h * length ** 4)))
    m = ex.hex_block(5 * n_thick, n_thick, n_thick, length, h, h)
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU), ihq=ihq, qh=qh)
    ex.add_spc(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1))
    return tip_load_hold(m, length, period, _workdir(work_dir, f"hex_cantilever_n{n_thick}_ihq{ihq}"), load,
                         tssfac) / ref


def tip_load_hold(m, x_tip, t_period, out, load, tssfac=0.9):
    """Mean z deflection (mm) of the nodes at x = ``x_tip`` under a total tip load ``load`` (kN) cosine-ramped over
    3 periods and held 2 periods (mean over the face, then over the hold)."""
    tip = ex.nodes_where(m, m.node_xyz[:, 0] == x_tip)
    ex.add_node_set(m, 2, tip)
    ramp = 3 * t_period
    ex.add_cosine_ramp(m, 1, ramp)
    ex.add_load(m, 2, 3, 1, sf=load / len(tip))
    ex.add_controls(m, ramp + 2 * t_period, tssfac=tssfac, nodout_dt=t_period / 50)
    m.history_nodes = [int(n) for n in tip]
    Simulation(m).run(out)
    d = _read(out, "nodout.csv")
    return d[d.time > ramp].groupby("time").z_disp.mean().mean()


def case_hex_cantilever(work_dir, quick=True) -> CaseResult:
    r = CaseResult("hex_cantilever", "Hexahedron cantilever: convergence to beam theory",
                   xlabel="elements through the thickness n", ylabel="tip deflection / Timoshenko beam theory (-)",
                   logx=True)
    ns = (2, 4) if quick else (2, 4, 8)
    ratios = [hex_cantilever(n, work_dir) for n in ns]
    src = ("one-point hexahedra without hourglass stiffness keep 1 - 1/n^2 of the bending energy: "
           "delta_n = delta / (1 - 1/n^2); Timoshenko & Gere for delta")
    for n, q in zip(ns, ratios):
        r.add(f"deflection ratio, n = {n}", q, 1 / (1 - 1 / n ** 2), 0.02, src)
    if not quick:
        r.add("deflection ratio to beam theory, n = 8 (converged mesh)", ratios[-1], 1.0, 0.03,
              "Timoshenko cantilever PL^3/3EI + PL/kGA")
    nn = np.linspace(2, ns[-1], 50)
    r.line(ns, ratios, "computed", "o-")
    r.line(nn, 1 / (1 - 1 / nn ** 2), "1 / (1 - 1/n^2)", "k--")
    r.line([2, ns[-1]], [1, 1], "beam theory", "k:")
    return r


# One element through the thickness: every node is on the free surface and the element step V / A_max / c is
# above the lone element's 2 / omega_max (20 x 10 x 10 mm: 3.85 vs 3.15 us), whatever the hourglass type, so
# the one-layer runs take a smaller TSSFAC.
ONE_LAYER_TSSFAC = 0.6


def case_hex_assumed_strain(work_dir, quick=True) -> CaseResult:
    """Cantilever of 100 x 10 x 10 mm with one and two hexahedra through the thickness: the assumed-strain
    hourglass stiffness (IHQ 6, QM 1) against beam theory, the FB stiffness form (IHQ 4, QM 0.05) beside it."""
    r = CaseResult("hex_assumed_strain", "Hexahedron cantilever, coarse: assumed-strain hourglass (IHQ 6)",
                   xlabel="elements through the thickness n", ylabel="tip deflection / Timoshenko beam theory (-)")
    ns = (1, 2)
    src = ("Belytschko & Bindeman (1993): an element aligned with its edges bends exactly; "
           "Timoshenko cantilever PL^3/3EI + PL/kGA (5n elements along: constant curvature per element)")
    ratios = {}
    for ihq, qh in ((6, 1.0), (4, 0.05)):
        ratios[ihq] = [hex_cantilever(n, work_dir, ihq=ihq, qh=qh, tssfac=ONE_LAYER_TSSFAC if n == 1 else 0.9)
                       for n in ns]
    for n, q in zip(ns, ratios[6]):
        r.add(f"deflection ratio, IHQ 6 QM 1, n = {n}", q, 1.0, 0.05, src)
    # the FB form bends through its hourglass stiffness, (lambda + 2G) B:B / 3V times QM: several times too stiff
    # here (a line, not a row to pass: it is what IHQ 6 corrects)
    r.line(ns, ratios[6], "IHQ 6 QM 1", "o-")
    r.line(ns, ratios[4], "IHQ 4 QM 0.05: " + ", ".join(f"{q:.2f}" for q in ratios[4]), "s--")
    r.line([1, 2], [1, 1], "beam theory", "k:")
    return r


# ------------------------------------------------------------------------------------------ shells
SHELL_L, SHELL_B = 50.0, 5.0  # strip length and width, mm
BETA1 = 1.8751  # first root of 1 + cos cosh = 0


def strip_period(t):
    inertia = SHELL_B * t ** 3 / 12
    return 2 * np.pi / (BETA1 ** 2 * np.sqrt(E * inertia / (RHO * SHELL_B * t * SHELL_L ** 4)))


def shell_strip(nl, nw, t, thickness=None):
    """Cantilever strip of BT shells clamped at x = 0 (section thickness t, or nodal ``thickness(x, y)``)."""
    m = ex.shell_plate(nl, nw, SHELL_L, SHELL_B, thickness=thickness)
    ex.add_shell_part(m, 1, ex.elastic(1, RHO, E, NU), t)
    ex.add_spc6(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1, 1, 1, 1))
    return m


def strip_tip_deflection(m, t_period, out, load=1e-4):
    """Mean tip deflection (mm) of a strip under a cosine-ramped tip load (ramp 3 periods, held 2 periods)."""
    return tip_load_hold(m, SHELL_L, t_period, out, load)


def case_shell_cantilever(work_dir, quick=True) -> CaseResult:
    r = CaseResult("shell_cantilever", "BT shell cantilever strip: convergence to beam theory",
                   xlabel="elements along the length", ylabel="tip deflection / Timoshenko beam theory (-)",
                   logx=True)
    t, load = 2.0, 1e-4
    inertia = SHELL_B * t ** 3 / 12
    ref = load * SHELL_L ** 3 / (3 * E * inertia) + load * SHELL_L / (5 / 6 * G * SHELL_B * t)
    meshes = ((5, 1), (10, 2), (20, 4)) if quick else ((5, 1), (10, 2), (20, 4), (40, 8))
    ratios = []
    for nl, nw in meshes:
        q = strip_tip_deflection(shell_strip(nl, nw, t), strip_period(t), _workdir(work_dir, f"shell_cant_{nl}"),
                                 load) / ref
        ratios.append(q)
    r.add(f"deflection ratio, finest mesh {meshes[-1][0]} x {meshes[-1][1]}", ratios[-1], 1.0, 0.03,
          "Timoshenko cantilever PL^3/3EI + PL/kGA (Timoshenko & Gere)")
    r.add("error decreases with refinement (finest / coarsest error)",
          abs(ratios[-1] - 1) / max(abs(ratios[0] - 1), 1e-30), 0.0, 1.0, "convergence", absolute=True)
    r.line([nl for nl, _ in meshes], ratios, "computed", "o-")
    r.line([meshes[0][0], meshes[-1][0]], [1, 1], "beam theory", "k--")
    return r


def case_shell_frequency(work_dir, quick=True) -> CaseResult:
    r = CaseResult("shell_frequency", "BT shell cantilever: first natural frequency and energy drift",
                   xlabel="time (ms)", ylabel="tip deflection (mm)")
    t = 2.0
    tp = strip_period(t)
    m = shell_strip(10, 2, t) if quick else shell_strip(20, 4, t)
    ex.add_controls(m, 10 * tp, nodout_dt=tp / 100, glstat_dt=tp / 20)
    m.history_nodes = [int(n) for n in ex.nodes_where(m, m.node_xyz[:, 0] == SHELL_L)]
    sg = (np.cosh(BETA1) + np.cos(BETA1)) / (np.sinh(BETA1) + np.sin(BETA1))

    def phi(s):
        return np.cosh(s) - np.cos(s) - sg * (np.sinh(s) - np.sin(s))

    s = BETA1 * m.node_xyz[:, 0] / SHELL_L
    dphi = BETA1 / SHELL_L * (np.sinh(s) + np.sin(s) - sg * (np.cosh(s) - np.cos(s)))
    v0 = np.zeros((m.n_nodes, 3))
    v0[:, 2] = 0.01 * phi(s) / phi(BETA1)
    sim = Simulation(m, initial_velocity=v0)
    sim.omega[:, 1] = -0.01 * dphi / phi(BETA1)  # theta_y = -dw/dx (Kirchhoff)
    out = _workdir(work_dir, "shell_frequency")
    sim.run(out)
    d = _read(out, "nodout.csv").groupby("time").z_disp.mean()
    tt, u = d.index.to_numpy(), d.to_numpy()
    up = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))
    tz = tt[up] - u[up] * (tt[up + 1] - tt[up]) / (u[up + 1] - u[up])
    gl = _read(out, "glstat.csv")
    r.add("first bending period (ms)", np.mean(np.diff(tz)), tp, 0.03,
          "Euler-Bernoulli cantilever, f1 = 1.8751^2/(2 pi) sqrt(EI/(rho A L^4)) (Rao, table 8.4)")
    r.add("total energy drift over 10 periods (relative)", (gl.total.max() - gl.total.min()) / gl.total.iloc[0],
          0.0, 0.005, "energy conservation", absolute=True)
    r.line(tt, u, "computed")
    r.line(tt, 0.01 * tp / (2 * np.pi) * np.sin(2 * np.pi * tt / tp), "first mode, analytic period", "k--")
    return r


def case_thickness_cubed(work_dir, quick=True) -> CaseResult:
    """Nodal thickness (*ELEMENT_SHELL_THICKNESS) in bending: uniform t sweep (slope -3) and a tapered strip."""
    from scipy.integrate import quad

    from ribwork.solver.deck import read_deck, write_deck

    r = CaseResult("thickness_cubed", "Bending stiffness with per-node shell thickness", xlabel="thickness t (mm)",
                   ylabel="tip deflection (mm)", logx=True, logy=True)
    load = 1e-4
    ts = np.array([1.0, 1.5, 2.0])
    defl = [strip_tip_deflection(shell_strip(10, 2, 1.0, thickness=lambda x, y, t=t: np.full_like(x, t)),
                                 strip_period(t), _workdir(work_dir, f"thick_{t}"), load) for t in ts]
    slope = np.polyfit(np.log(ts), np.log(defl), 1)[0]
    r.add("log-log slope of deflection vs nodal thickness", slope, -3.0, 0.03,
          "beam theory: delta ~ 1/I ~ t^-3 (shear part < 0.3 %)")

    def taper(x):
        return 2.0 * (1 + x / SHELL_L)

    m = read_deck(write_deck(shell_strip(10, 2, 99.0, thickness=lambda x, y: taper(x)),
                             _workdir(work_dir, "taper") / "taper.k"))
    ref = quad(lambda x: load * (SHELL_L - x) ** 2 / (E * SHELL_B * taper(x) ** 3 / 12), 0, SHELL_L)[0]
    got = strip_tip_deflection(m, 1.5 * strip_period(4.0), _workdir(work_dir, "taper"), load)
    r.add("tapered strip t = 2 (1 + x/L): tip deflection (mm)", got, ref, 0.03,
          "integral of P (L-x)^2 / (E b t(x)^3 / 12) dx (Castigliano)")
    tt = np.linspace(1, 2, 20)
    r.line(ts, defl, "computed, uniform nodal thickness", "o")
    r.line(tt, defl[0] * tt ** -3.0, "t^-3", "k--")
    return r


def case_shell_rotation(work_dir, quick=True) -> CaseResult:
    """Strip of 4 BT shells rotated rigidly through 360 degrees (kernel driven with exact rotations)."""
    from ribwork.solver.elements.shell_bt import MAX_NIP, shell_bt_forces, through_thickness_rule
    from ribwork.solver.materials import material_row

    r = CaseResult("shell_rotation", "BT shell strip rotated rigidly through 360 degrees",
                   xlabel="rotation angle (degrees)", ylabel="largest stress / E (-)", logy=True)
    n = 4
    xs = np.linspace(0, 4.0, n + 1)
    x = np.concatenate([np.stack([xs, 0 * xs, 0 * xs], 1), np.stack([xs, 0 * xs + 1, 0 * xs], 1)])
    x0 = x.copy()
    conn = np.array([[i, i + 1, n + 2 + i, n + 1 + i] for i in range(n)])
    axis = np.array([1.0, 0.5, 0.8]) / np.linalg.norm([1.0, 0.5, 0.8])
    kind, row = material_row(ex.elastic(1, RHO, E, NU))
    z, w = through_thickness_rule(3)
    ne, nch = n, 2
    sig = np.zeros((ne, MAX_NIP, 6))
    state = [np.zeros((ne, MAX_NIP, 6)), np.zeros((ne, MAX_NIP, 2)), np.zeros((ne, 5)), np.zeros(ne, np.int8)]
    out = [np.zeros((ne, 4, 6)), np.zeros(ne), np.zeros(ne), np.zeros(ne), np.zeros(ne, np.int8)]
    scratch = [np.zeros((nch, 4, 8)), np.zeros((nch, 3, 3)), np.zeros((nch, 2, 4)), np.zeros((nch, 13)),
               np.zeros((nch, 6))]

    nodal, split = np.zeros((len(x), 6)), (np.zeros((0, 4), np.int64), np.zeros((0, 6)))  # as in hex_rotation

    def step(x_new, vel, omega, dt):
        shell_bt_forces(x_new, vel, omega, conn, np.zeros(ne, np.int64), np.array([kind]), row[None],
                        np.full(ne, RHO), np.full(ne, 2000.0), np.full(ne, 0.5), np.full(ne, 3, np.int64),
                        np.zeros(ne, np.int64), z[None], w[None], np.full(ne, 5 / 6), np.full(ne, 0.1), dt, sig,
                        *state, *out, nch, *scratch, nodal, *split)

    x, angles, smax = _rotate_rigidly(x, axis, step, sig)
    r.add("largest stress after 360 degrees / E", smax[-1], 0.0, 1e-9,
          "objectivity: rigid motion is stress-free (Cayley property of the midpoint rule, Simo & Hughes 8.3)",
          absolute=True)
    r.add("node position error after 360 degrees (mm)", np.abs(x - x0).max(), 0.0, 1e-9, "exact rotation",
          absolute=True)
    r.line(angles, smax, "computed")
    r.line([0, 360], [1e-9, 1e-9], "tolerance", "k--")
    return r


def case_plate_point_load(work_dir, quick=True) -> CaseResult:
    """Simply supported square BT shell plate under a central point load (bending in two directions, twist and
    the shell hourglass modes all take part), against Kirchhoff plate theory."""
    r = CaseResult("plate_point_load", "Simply supported square plate, central point load",
                   xlabel="elements per side", ylabel="centre deflection / plate theory (-)")
    a, t, load = 100.0, 2.0, 1e-4
    d_plate = E * t ** 3 / (12 * (1 - NU ** 2))
    ref = 0.0116 * load * a * a / d_plate
    period = 2 * np.pi / (np.pi ** 2 * 2 / a ** 2 * np.sqrt(d_plate / (RHO * t)))
    ratios, sizes = [], (10, 20) if quick else (10, 20, 40)
    for n in sizes:
        m = ex.shell_plate(n, n, a, a)
        ex.add_shell_part(m, 1, ex.elastic(1, RHO, E, NU), t)
        x = m.node_xyz
        edge = (x[:, 0] == 0) | (x[:, 0] == a) | (x[:, 1] == 0) | (x[:, 1] == a)
        ex.add_spc6(m, ex.add_node_set(m, 11, m.node_id[edge]), (0, 0, 1, 0, 0, 0))  # w = 0, rotations free
        ex.add_spc6(m, ex.add_node_set(m, 12, m.node_id[(x[:, 0] == 0) & (x[:, 1] == 0)]), (1, 1, 0, 0, 0, 0))
        ex.add_spc6(m, ex.add_node_set(m, 13, m.node_id[(x[:, 0] == a) & (x[:, 1] == 0)]), (0, 1, 0, 0, 0, 0))
        centre = m.node_id[(x[:, 0] == a / 2) & (x[:, 1] == a / 2)]
        ex.add_node_set(m, 2, centre)
        ramp = 3 * period
        ex.add_cosine_ramp(m, 1, ramp)
        ex.add_load(m, 2, 3, 1, sf=load)
        ex.add_controls(m, ramp + 2 * period, nodout_dt=period / 50)
        m.history_nodes = [int(centre[0])]
        out = _workdir(work_dir, f"plate_{n}")
        Simulation(m).run(out)
        d = _read(out, "nodout.csv")
        ratios.append(d[d.time > ramp].z_disp.mean() / ref)
    r.add(f"centre deflection ratio, {sizes[-1]} x {sizes[-1]} mesh", ratios[-1], 1.0, 0.03,
          "Kirchhoff plate, w = 0.0116 P a^2 / D (Timoshenko & Woinowsky-Krieger, Theory of Plates, table 23)")
    r.line(sizes, ratios, "computed", "o-")
    r.line([sizes[0], sizes[-1]], [1, 1], "plate theory", "k--")
    return r


def case_sandwich(work_dir, quick=True) -> CaseResult:
    """Rib-like sandwich cantilever: a soft hexahedron core with BT shell skins sharing its top and bottom nodes,
    under a tip load, against sandwich-beam theory (bending of skins and core, plus core shear)."""
    r = CaseResult("sandwich", "Hexahedron core with shell skins (shared nodes): sandwich cantilever",
                   xlabel="elements along the length", ylabel="tip deflection / sandwich beam theory (-)")
    length, b, h, t, load = 50.0, 5.0, 5.0, 0.5, 1e-3
    e_s, e_c, rho_s, rho_c = 15.0, 0.3, 2.0e-6, 1.0e-6  # cortical-like skins, trabecular-like core (GPa, kg/mm^3)
    g_c = e_c / (2 * (1 + NU))
    # flexural rigidity: skins at +-h/2 (parallel axis) + their own bending + the core; shear rigidity of the core
    d_flex = e_s * b * t * h ** 2 / 2 + 2 * e_s * b * t ** 3 / 12 + e_c * b * h ** 3 / 12
    s_shear = g_c * b * h ** 2 / h
    ref = load * length ** 3 / (3 * d_flex) + load * length / s_shear
    mass_per_length = 2 * rho_s * b * t + rho_c * b * h
    period = 2 * np.pi / (BETA1 ** 2 * np.sqrt(d_flex / (mass_per_length * length ** 4)))
    ratios, meshes = [], ((10, 1, 2), (20, 2, 4)) if quick else ((10, 1, 2), (20, 2, 4), (40, 4, 8))
    for nl, nw, nh in meshes:
        m = ex.hex_block(nl, nw, nh, length, b, h)
        idx = np.arange(m.n_nodes).reshape(nl + 1, nw + 1, nh + 1) + 1
        skin = ex.shell_plate(nl, nw, length, b, pid=2)
        conn = skin.shell_nodes - 1
        bottom, top = idx[:, :, 0].ravel(), idx[:, :, nh].ravel()
        m.shell_nodes = np.concatenate([bottom[conn][:, ::-1], top[conn]])
        m.shell_id = np.arange(1, 2 * len(conn) + 1, dtype=np.int64) + len(m.solid_id)
        m.shell_part = np.full(2 * len(conn), 2, np.int64)
        m.shell_thickness = np.full((2 * len(conn), 4), np.nan)
        m.shell_has_thickness = np.zeros(2 * len(conn), bool)
        ex.add_part(m, 1, ex.elastic(1, rho_c, e_c, NU))
        ex.add_shell_part(m, 2, ex.elastic(2, rho_s, e_s, NU), t, nip=3)
        ex.add_spc6(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1, 1, 1, 1))
        q = tip_load_hold(m, length, period, _workdir(work_dir, f"sandwich_{nl}"), load) / ref
        ratios.append(q)
    r.add(f"deflection ratio, finest mesh {meshes[-1][0]} x {meshes[-1][1]} x {meshes[-1][2]}", ratios[-1], 1.0,
          0.05, "sandwich beam: PL^3/(3D) + PL/S, D with skins, S = G_c b d^2 / c (Allen, Analysis and Design of "
          "Structural Sandwich Panels)")
    r.line([mm[0] for mm in meshes], ratios, "computed", "o-")
    r.line([meshes[0][0], meshes[-1][0]], [1, 1], "sandwich beam theory", "k--")
    return r


def case_rib_hourglass(work_dir, quick=True) -> CaseResult:
    """Hourglass check on rib-like geometry (module ribwork.solver.hourglass_check): a 60-degree arc of radius
    100 mm with a 13 x 6 mm elliptic section meshed as the rib mesh (16 nodes around, 2.5 mm stations, trabecular
    hexahedra under 0.6 mm cortical BT shells), clamped, tip load in its plane; the solver's hourglass choice for
    ribs (hexahedra IHQ 5, QH 0.1; shells QH 0.1) held to the limits, and in the full suite the alternatives it
    was chosen over drawn beside it (the viscous IHQ 2 misses the 3 % stiffness limit: docs/hourglass.md)."""
    from ribwork.solver.hourglass_check import HourglassChoice, run_check

    r = CaseResult("rib_hourglass", "Hourglass check: curved rib-like cantilever (cortical shells on trabecular hexes)",
                   xlabel="shell hourglass coefficient QH (-)", ylabel="tip stiffness / Castigliano (-)")
    choices = [HourglassChoice(5, 0.1, 0.1)]
    if not quick:
        choices += [HourglassChoice(5, 0.1, 0.05), HourglassChoice(2, 0.1, 0.1)]
    src = ("Castigliano tip compliance of a thin curved cantilever with the composite section of the mesh's polygon "
           "(bending, axial and shear energy)")
    rows = []
    for k, c in enumerate(choices):
        row = run_check(_workdir(work_dir, f"rib_hourglass_{c.hex_ihq}_{c.hex_qh:g}_{c.shell_qh:g}"), choice=c)
        rows.append(row)
        if k:  # an alternative the choice was made over: drawn in the figure, not held to the limits
            continue
        r.add(f"tip stiffness / reference, {c.label}", row["stiffness_ratio"], 1.0, 0.03, src)
        r.add(f"hourglass / internal energy, {c.label}", row["hourglass_over_internal"], 0.0, 0.05,
              "hourglass energy under 5 % of internal energy", absolute=True)
    for ihq in sorted({row["hex_ihq"] for row in rows}):
        sel = [row for row in rows if row["hex_ihq"] == ihq]
        r.line([row["shell_qh"] for row in sel], [row["stiffness_ratio"] for row in sel], f"hexahedra IHQ {ihq}",
               "o")
    r.line([0.0, 0.12], [1.03, 1.03], "3 % band", "k:")
    r.line([0.0, 0.12], [0.97, 0.97], "", "k:")
    return r


# ------------------------------------------------------------------------------------------ MAT_003
def _mat003_row(beta=0.0, src=0.0, srp=0.0, vp=0.0):
    from ribwork.solver.materials import material_row

    s = STEEL
    return material_row(ex.plastic_kinematic(1, s["ro"], s["e"], s["pr"], s["sigy"], s["etan"], beta, src, srp,
                                             vp=vp))[1]


def uniaxial_stress_path(p, strains, nu=STEEL["pr"]):
    """Axial stress (GPa) of one MAT_003 point driven through axial ``strains`` with zero lateral stress
    (lateral strain found by Newton iteration on the material kernel at each increment)."""
    from ribwork.solver.materials.mat003 import mat003_update

    sig, back, epsp = np.zeros(6), np.zeros(6), np.zeros(1)
    out = []
    e_prev = 0.0
    for e in strains:
        dx = e - e_prev
        dl = -nu * dx
        for _ in range(50):
            trial = [sig.copy(), back.copy(), epsp.copy()]
            mat003_update(p, np.array([dx, dl, dl, 0, 0, 0]), 1.0, *trial)
            bumped = [sig.copy(), back.copy(), epsp.copy()]
            mat003_update(p, np.array([dx, dl + 1e-9, dl + 1e-9, 0, 0, 0]), 1.0, *bumped)
            slope = (bumped[0][1] - trial[0][1]) / 1e-9
            dl -= trial[0][1] / slope
            if abs(trial[0][1]) < 1e-14:
                break
        sig, back, epsp = trial
        out.append(sig[0])
        e_prev = e
    return np.array(out)


def case_mat003_bilinear(work_dir, quick=True) -> CaseResult:
    r = CaseResult("mat003_bilinear", "MAT_003 uniaxial stress: bilinear curve and load reversal",
                   xlabel="axial strain (-)", ylabel="axial stress (GPa)")
    e, sigy, etan = STEEL["e"], STEEL["sigy"], STEEL["etan"]
    strains = np.linspace(0, 0.02, 81)[1:]
    s = uniaxial_stress_path(_mat003_row(1.0), strains)
    ref = np.where(strains <= sigy / e, e * strains, sigy + etan * (strains - sigy / e))
    r.add("max relative error on the bilinear curve", np.max(np.abs(s - ref) / np.abs(ref)), 0.0, 1e-9,
          "bilinear law E, ETAN (LS-DYNA Keyword Manual, MAT_003)", absolute=True)
    emax = 0.02
    path = np.concatenate([strains, np.linspace(emax, -emax, 161)[1:]])
    smax = sigy + etan * (emax - sigy / e)
    for beta, s_rev, name in ((0.0, smax - 2 * sigy, "kinematic (beta = 0)"), (1.0, -smax, "isotropic (beta = 1)")):
        sp = uniaxial_stress_path(_mat003_row(beta), path)
        e_rev = emax - (smax - s_rev) / e
        r.add(f"stress at -2 % after reversal, {name} (GPa)", sp[-1], s_rev + etan * (-emax - e_rev), 1e-9,
              "linear mixed hardening in uniaxial stress (Lubliner, Plasticity Theory, 3.3)")
        r.line(path, sp, f"computed, {name}")
    r.line(strains, ref, "bilinear law", "k--")
    return r


def case_mat003_rate(work_dir, quick=True) -> CaseResult:
    from ribwork.solver.materials.mat003 import mat003_update

    r = CaseResult("mat003_rate", "MAT_003 Cowper-Symonds rate scaling (C = 40.4 /s, P = 5)",
                   xlabel="effective strain rate (1/s)", ylabel="flow stress / static flow stress (-)", logx=True)
    c_ms, pexp = 40.4e-3, 5.0
    ep = STEEL["e"] * STEEL["etan"] / (STEEL["e"] - STEEL["etan"])
    p = _mat003_row(1.0, c_ms, pexp)
    rates, factors = [1.0, 10.0, 100.0], []
    for rate_s in rates:
        rate = rate_s * 1e-3  # 1/s -> 1/ms
        d = np.array([rate, -rate / 2, -rate / 2, 0, 0, 0])
        sig, back, epsp = np.zeros(6), np.zeros(6), np.zeros(1)
        dt = 0.02 / rate / 400
        for _ in range(400):
            mat003_update(p, d, dt, sig, back, epsp)
        f = (sig[0] - sig[1]) / (STEEL["sigy"] + ep * epsp[0])
        factors.append(f)
        r.add(f"yield scaling at {rate_s:g} /s", f, 1 + (rate / c_ms) ** (1 / pexp), 0.01,
              "Cowper-Symonds 1 + (rate/C)^(1/P) (Jones, Structural Impact, ch. 8)")
    rr = np.logspace(-0.5, 2.5, 60)
    r.line(rates, factors, "computed (isochoric extension)", "o")
    r.line(rr, 1 + (rr * 1e-3 / c_ms) ** (1 / pexp), "1 + (rate/C)^(1/P)", "k--")
    return r


def case_mat003_rate_pull(work_dir, quick=True) -> CaseResult:
    """One hexahedron and one BT shell of rib cortical bone (MAT_003, Cowper-Symonds C = 2.5 /s, P = 7) pulled in
    uniaxial stress at constant 1, 10 and 100 /s in the time loop (module ribwork.solver.rate_pull)."""
    from ribwork.solver.rate_pull import pull

    r = CaseResult("mat003_rate_pull", "MAT_003 constant-rate pulls in the time loop (bone, C = 2.5 /s, P = 7)",
                   xlabel="true axial strain (-)", ylabel="axial stress / Cowper-Symonds yield (-)")
    source = ("MAT_003 in uniaxial stress, sigma = F (SIGY + beta E_p eps_p) + (1 - beta) E_p eps_p, "
              "F = 1 + (rate/C)^(1/P) (LS-DYNA Keyword Manual, MAT_003)")
    for element in ("hex", "shell"):
        for rate in (1.0, 10.0, 100.0):
            res = pull(element, rate, _workdir(work_dir, f"rate_pull_{element}_{rate:g}"))
            name = "hexahedron" if element == "hex" else "BT shell"
            r.add(f"{name} {rate:g} /s: settled stress / Cowper-Symonds yield - 1 (last 20 %)", res.settled_error(),
                  0.0, 0.01, source, absolute=True)
            r.add(f"{name} {rate:g} /s: largest reaction deviation from its running median after yield",
                  res.median_deviation(), 0.0, 0.05, "smooth response: no chatter (21-sample running median)",
                  absolute=True)
            k = res.strain > 0.0
            r.line(res.strain[k], res.stress[k] / res.reference[k], f"{name}, {rate:g} /s",
                   "-" if element == "hex" else "--")
    return r


def case_erosion(work_dir, quick=True) -> CaseResult:
    r = CaseResult("erosion", "MAT_003 erosion at the failure strain FS (single hexahedron, uniaxial stress)",
                   xlabel="time (ms)", ylabel="kinetic + internal energy (J)")
    s = STEEL
    fs, v, length = 0.05, 1.0, 1.0
    m = ex.hex_block(1, 1, 1, length, length, length)
    ex.add_part(m, 1, ex.plastic_kinematic(1, s["ro"], s["e"], s["pr"], s["sigy"], s["etan"], 1.0, fs=fs), ihq=5)
    xyz = m.node_xyz
    for k in range(3):
        dofs = tuple(int(i == k) for i in range(3))
        ex.add_spc(m, ex.add_node_set(m, k + 1, ex.nodes_where(m, xyz[:, k] == 0)), dofs)
    ex.add_node_set(m, 4, ex.nodes_where(m, xyz[:, 2] == length))
    ex.add_motion(m, 4, 3, ex.add_curve(m, 1, [0, 0.01, 1], [0, v, v]))
    ex.add_controls(m, 0.08, glstat_dt=0.001)
    out = _workdir(work_dir, "erosion")
    Simulation(m).run(out)
    er = _read(out, "eroded.csv")
    ep = s["e"] * s["etan"] / (s["e"] - s["etan"])
    t_fail = length * (np.exp(fs + (s["sigy"] + ep * fs) / s["e"]) - 1) / v + 0.005
    got = float(er.time.iloc[0]) if len(er) else float("nan")
    r.add("erosion time (ms)", got, t_fail, 0.01, "eps_p = FS at log strain FS + sigma/E, ln(1 + v t / L)")
    gl = _read(out, "glstat.csv")
    r.line(gl.time, gl.internal + gl.kinetic, "internal + kinetic")
    r.line(gl.time, gl.eroded_internal, "eroded internal")
    r.line([t_fail, t_fail], [0, float((gl.internal + gl.eroded_internal).max())], "analytic erosion time", "k:")
    return r


def _shell_tension(fs, end, out):
    """One BT shell (1 x 1 mm, t = 0.5, NIP 3) of MAT_003 steel pulled in x at 1 mm/ms, laterally free."""
    st = STEEL
    m = ex.shell_plate(1, 1, 1.0, 1.0)
    ex.add_shell_part(m, 1, ex.plastic_kinematic(1, st["ro"], st["e"], st["pr"], st["sigy"], st["etan"], 1.0,
                                                 fs=fs), 0.5, nip=3)
    x = m.node_xyz
    ex.add_spc6(m, ex.add_node_set(m, 1, ex.nodes_where(m, x[:, 0] == 0)), (1, 0, 1, 1, 1, 1))
    ex.add_spc6(m, ex.add_node_set(m, 2, ex.nodes_where(m, (x[:, 0] == 0) & (x[:, 1] == 0))), (1, 1, 1, 1, 1, 1))
    ex.add_spc6(m, ex.add_node_set(m, 3, ex.nodes_where(m, x[:, 0] == 1.0)), (0, 0, 1, 1, 1, 1))
    ex.add_node_set(m, 4, ex.nodes_where(m, x[:, 0] == 1.0))
    ex.add_motion(m, 4, 1, ex.add_curve(m, 1, [0, 0.002, 1], [0, 1.0, 1.0]))  # short ramp, then 1 mm/ms
    ex.add_controls(m, end, glstat_dt=end / 100)
    sim = Simulation(m)
    sim.run(out)
    return sim


def case_mat003_shell(work_dir, quick=True) -> CaseResult:
    """MAT_003 in a BT shell (plane stress, 3 layers) in the time loop: uniaxial tension, then erosion at FS."""
    r = CaseResult("mat003_shell", "MAT_003 in a BT shell: uniaxial tension and erosion at FS",
                   xlabel="log strain (-)", ylabel="axial Cauchy stress (GPa)")
    st = STEEL
    ep = st["e"] * st["etan"] / (st["e"] - st["etan"])
    strains, stresses = [], []
    for end in np.linspace(0.004, 0.031, 10):
        sim = _shell_tension(1e20, end, _workdir(work_dir, f"mat003_shell_{end:.4f}"))
        u = sim.x[sim.model.node_xyz[:, 0] == 1.0, 0].mean() - 1.0
        strains.append(np.log1p(u))
        stresses.append(float(sim.ssig[0, :3, 0].mean()))
    strains, stresses = np.array(strains), np.array(stresses)
    ref = np.where(strains <= st["sigy"] / st["e"], st["e"] * strains,
                   st["sigy"] + st["etan"] * (strains - st["sigy"] / st["e"]))
    plastic = strains > 2 * st["sigy"] / st["e"]
    r.add("max relative stress error on the plastic branch", np.max(np.abs(stresses - ref)[plastic] / ref[plastic]),
          0.0, 0.01, "bilinear MAT_003 in uniaxial stress, sigma = SIGY + ETAN (eps - SIGY/E)", absolute=True)
    fs = 0.02
    sim = _shell_tension(fs, 0.04, _workdir(work_dir, "mat003_shell_erosion"))
    er = _read(_workdir(work_dir, "mat003_shell_erosion"), "eroded.csv")
    t_fail = np.expm1(fs + (st["sigy"] + ep * fs) / st["e"]) / 1.0 + 0.001  # ramp lag of 0.001 ms
    r.add("erosion time (ms), all layers at FS", float(er.time.iloc[0]) if len(er) else float("nan"), t_fail, 0.02,
          "eps_p = FS at log strain FS + sigma/E (LS-DYNA: shell deleted when its layers fail)")
    ee = np.linspace(0, strains.max(), 50)
    r.line(strains, stresses, "computed", "o")
    r.line(ee, np.where(ee <= st["sigy"] / st["e"], st["e"] * ee, st["sigy"] + st["etan"] * (ee - st["sigy"] / st["e"])),
           "bilinear law", "k--")
    return r


# ------------------------------------------------------------------------------------------ rigid bodies
def _rigid(mid, ro, cmo=0.0, con1=0.0, con2=0.0):
    return ex.Record("MAT_RIGID", {"mid": mid, "ro": ro, "e": 200.0, "pr": 0.3, "n": 0.0, "couple": 0.0, "m": 0.0,
                                   "alias": None, "cmo": cmo, "con1": con1, "con2": con2, "lco_a1": 0.0,
                                   "a2": 0.0, "a3": 0.0, "v1": 0.0, "v2": 0.0, "v3": 0.0})


def _merge(a, b):
    """One model holding the nodes and solids of ``a`` and ``b`` (b's ids shifted past a's); returns it and the
    node-id offset of b."""
    off = int(a.node_id.max())
    m = ex.Model()
    m.node_id = np.concatenate([a.node_id, b.node_id + off])
    m.node_xyz = np.concatenate([a.node_xyz, b.node_xyz])
    m.node_tc = np.zeros(len(m.node_id), np.int64)
    m.node_rc = np.zeros(len(m.node_id), np.int64)
    m.solid_id = np.concatenate([a.solid_id, b.solid_id + len(a.solid_id)])
    m.solid_part = np.concatenate([a.solid_part, b.solid_part])
    m.solid_nodes = np.concatenate([a.solid_nodes, b.solid_nodes + off])
    return m, off


PENDULUM = dict(length=100.0, h=10.0, rho=7.85e-6)  # mm, mm, kg/mm^3 (a steel bar)


def pendulum_model(n, theta0):
    """Rigid bar (MAT_RIGID, 2 x 1 x n hexahedra, 100 x 10 x 10 mm) hanging from the origin, turned by ``theta0``
    about y, on a revolute joint (axis y through the origin) to a fixed rigid part (CMO = 1, CON1 = CON2 = 7).
    Returns the model and the number of the bar's nodes (the ground's follow)."""
    length, h = PENDULUM["length"], PENDULUM["h"]
    m = ex.hex_block(2, 1, n, h, h, length)
    m.node_xyz = m.node_xyz - np.array([h / 2, 0.0, length])  # hangs from z = 0, x in [-h/2, h/2]
    c, s_ = np.cos(theta0), np.sin(theta0)
    x, z = m.node_xyz[:, 0].copy(), m.node_xyz[:, 2].copy()
    m.node_xyz[:, 0], m.node_xyz[:, 2] = c * x - s_ * z, s_ * x + c * z
    ground = ex.hex_block(1, 1, 1, 1.0, h, 1.0, pid=2)
    m, off = _merge(m, ground)
    ex.add_part(m, 1, _rigid(1, PENDULUM["rho"]))
    ex.add_part(m, 2, _rigid(2, PENDULUM["rho"], cmo=1.0, con1=7.0, con2=7.0))

    def node_at(p, first):
        ids, xyz = (m.node_id[:off], m.node_xyz[:off]) if first else (m.node_id[off:], m.node_xyz[off:])
        return int(ids[np.argmin(np.linalg.norm(xyz - p, axis=1))])

    a1, a2 = np.zeros(3), np.array([0.0, h, 0.0])
    m.entries.append(ex.Record("CONSTRAINED_JOINT_REVOLUTE", {"n1": node_at(a1, True), "n2": node_at(a1, False),
                                                              "n3": node_at(a2, True), "n4": node_at(a2, False),
                                                              "n5": 0, "n6": 0, "rps": 1.0, "damp": 0.0}))
    return m, off


def _run_rigid(m, end, dt, rbdout_dt, out):
    ex.add_controls(m, end, glstat_dt=end / 160)
    m.entries.append(ex.Record("DATABASE_RBDOUT", {"dt": rbdout_dt, "binary": 1, "lcur": 0, "ioopt": 1}))
    m.entries[[k for k, e in enumerate(m.entries) if e.keyword == "CONTROL_TIMESTEP"][0]].values["dtinit"] = dt
    return Simulation(m)


def _mean_period(t, y, downward=True):
    idx = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0)) if downward else np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tz = t[idx] + y[idx] * (t[idx + 1] - t[idx]) / (y[idx] - y[idx + 1])
    return float(np.mean(np.diff(tz))) if len(tz) > 1 else float("nan")


def case_pendulum(work_dir, quick=True) -> CaseResult:
    """Rigid bar (MAT_RIGID) swinging under gravity on a revolute joint to a fixed rigid part."""
    r = CaseResult("pendulum", "Rigid pendulum on a revolute joint under gravity", xlabel="time (ms)",
                   ylabel="centre-of-mass x (mm)")
    length, h, g, theta0 = PENDULUM["length"], PENDULUM["h"], 9.81e-3, np.radians(5.0)  # g in mm/ms^2
    m, _off = pendulum_model(20 if quick else 40, theta0)
    ex.add_curve(m, 1, [0.0, 1e6], [1.0, 1.0])
    m.entries.append(ex.Record("LOAD_BODY_Z", {"lcid": 1, "sf": -g, "lciddr": 0, "xc": 0.0, "yc": 0.0, "zc": 0.0,
                                               "cid": 0}))
    inertia = length ** 2 / 3 + h ** 2 / 12  # per unit mass, about the pivot axis
    period = 2 * np.pi * np.sqrt(inertia / (g * length / 2)) * (1 + theta0 ** 2 / 16 + 11 * theta0 ** 4 / 3072)
    out = _workdir(work_dir, "pendulum")
    _run_rigid(m, 3.2 * period, 0.5, period / 400, out).run(out)
    rb = _read(out, "rbdout.csv")
    rb = rb[rb.body == 1]
    xc = rb.x_disp.to_numpy() + (length / 2) * np.sin(theta0)
    t = rb.time.to_numpy()
    r.add("period (ms)", _mean_period(t, xc), period, 0.01,
          "compound pendulum T = 2 pi sqrt(I_O / (m g d)) (1 + theta0^2/16 + ...), Meriam & Kraige")
    gl = _read(out, "glstat.csv")
    r.line(t, xc, "computed")
    r.line(t, (length / 2) * np.sin(theta0) * np.cos(2 * np.pi * t / period), "small-angle analytic", "k--")
    r.add("energy balance (total / (initial + external work))", gl.energy_ratio.iloc[-1], 1.0, 0.01,
          "energy conservation of the rigid-body integrator")
    return r


def case_joint_stiffness(work_dir, quick=True) -> CaseResult:
    """The pendulum bar without gravity, with a rotational stiffness about the hinge axis
    (*CONSTRAINED_JOINT_STIFFNESS_GENERALIZED, load curve M = k theta): a torsional oscillator."""
    r = CaseResult("joint_stiffness", "Revolute joint with rotational stiffness: torsional oscillation",
                   xlabel="time (ms)", ylabel="hinge angle theta (rad)")
    length, h, k_theta, w0 = PENDULUM["length"], PENDULUM["h"], 50.0, 0.002  # kN mm/rad, rad/ms
    m, off = pendulum_model(20 if quick else 40, 0.0)
    ex.add_curve(m, 3, [-1.0, 1.0], [-k_theta, k_theta])
    m.entries.append(ex.Record("CONSTRAINED_JOINT_STIFFNESS_GENERALIZED", {
        "jsid": 1, "pida": 2, "pidb": 1, "cida": 0, "cidb": 0, "jid": 0, "lcidph": 0, "lcidt": 3, "lcidps": 0,
        "dlcidph": 0, "dlcidt": 0, "dlcidps": 0, "esph": 0.0, "fmph": 0.0, "est": 0.0, "fmt": 0.0, "esps": 0.0,
        "fmps": 0.0, "nsabph": -1e20, "psabph": 1e20, "nsabt": -1e20, "psabt": 1e20, "nsabps": -1e20,
        "psabps": 1e20}))
    mass = PENDULUM["rho"] * length * h * h
    inertia = mass * (length ** 2 / 3 + h ** 2 / 12)
    period = 2 * np.pi * np.sqrt(inertia / k_theta)
    v0 = np.zeros((m.n_nodes, 3))
    v0[:off] = np.cross([0.0, w0, 0.0], m.node_xyz[:off])  # spin about the hinge (y axis through the origin)
    out = _workdir(work_dir, "joint_stiffness")
    sim = _run_rigid(m, 3.2 * period, period / 1000, period / 400, out)
    sim.v = v0
    sim.run(out)
    jf = _read(out, "jntforc.csv")
    js = jf[jf.type == "stiffness"]
    t, th = js.time.to_numpy(), js.theta.to_numpy()
    r.add("period (ms)", _mean_period(t, th, downward=False), period, 0.01,
          "torsional oscillator T = 2 pi sqrt(I_O / k_theta) (Rao, Mechanical Vibrations)")
    r.add("moment / angle at the largest swing (kN mm/rad)", js.y_moment.abs().max() / np.abs(th).max(), k_theta,
          0.01, "the load curve M = k theta")
    r.line(t, th, "computed")
    r.line(t, w0 * period / (2 * np.pi) * np.sin(2 * np.pi * t / period), "analytic", "k--")
    return r


JOINT_LOCAL = dict(size=10.0, rho=7.85e-6, k=(20.0, 40.0, 60.0), cubic=4.0, amplitude=0.3)  # mm, kg/mm^3, kN mm/rad


def joint_axes() -> np.ndarray:
    """Columns x', y', z' of the local joint axes: the global axes turned by 40 degrees about (1, 2, 3)."""
    from ribwork.solver.rigid import _rodrigues

    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    out = np.zeros((3, 3))
    _rodrigues(*(axis * np.radians(40.0)), 1.0, out)
    return out


def joint_moment(i, angle):
    """Moment-rotation law of local axis i (kN mm): M = k_i (angle + cubic angle^3)."""
    return JOINT_LOCAL["k"][i] * (angle + JOINT_LOCAL["cubic"] * angle ** 3)


def joint_local_axes_model(axis, w0):
    """A cube (2 x 2 x 2 hexahedra, centred on the origin) made a nodal rigid body (PID 50) on a spherical joint at
    its centre to a fixed *MAT_RIGID part (part 2, CMO = 1; its joint node and the nodes of its *DEFINE_COORDINATE_NODES
    system are *CONSTRAINED_EXTRA_NODES_SET nodes of no element), with *CONSTRAINED_JOINT_STIFFNESS_GENERALIZED
    (PIDA 50, PIDB 2) in local axes turned away from the global ones (CIDA by _NODES, CIDB by _VECTOR) and the
    non-linear curves of :func:`joint_moment`; the cube starts spinning at ``w0`` rad/ms about local axis ``axis``.
    Returns the model and the initial velocities."""
    size, rho = JOINT_LOCAL["size"], JOINT_LOCAL["rho"]
    body = ex.hex_block(2, 2, 2, size, size, size)
    body.node_xyz = body.node_xyz - size / 2
    ground = ex.hex_block(1, 1, 1, size, size, size, pid=2)
    ground.node_xyz = ground.node_xyz + np.array([3 * size, 0.0, 0.0])
    m, off = _merge(body, ground)
    axes = joint_axes()
    extra = np.array([[0.0, 0.0, 0.0], 5.0 * axes[:, 0], 5.0 * (axes[:, 1] + 0.3 * axes[:, 0])])
    first = int(m.node_id.max()) + 1
    m.node_id = np.concatenate([m.node_id, np.arange(first, first + 3)])
    m.node_xyz = np.concatenate([m.node_xyz, extra])
    m.node_tc = np.zeros(len(m.node_id), np.int64)
    m.node_rc = np.zeros(len(m.node_id), np.int64)
    ex.add_part(m, 1, ex.elastic(1, rho, 200.0, 0.3))
    ex.add_part(m, 2, _rigid(2, rho, cmo=1.0, con1=7.0, con2=7.0))
    centre = int(body.node_id[np.argmin(np.linalg.norm(body.node_xyz, axis=1))])
    m.entries.append(ex.Record("CONSTRAINED_NODAL_RIGID_BODY", {
        "pid": 50, "cid": 0, "nsid": ex.add_node_set(m, 1, body.node_id), "pnode": 0, "iprt": 0, "drflag": 0,
        "rrflag": 0}))
    m.entries.append(ex.Record("CONSTRAINED_EXTRA_NODES_SET", {"pid": 2, "nsid": ex.add_node_set(
        m, 2, np.arange(first, first + 3)), "iflag": 0}))
    m.entries.append(ex.Record("CONSTRAINED_JOINT_SPHERICAL", {"n1": centre, "n2": first, "n3": 0, "n4": 0, "n5": 0,
                                                               "n6": 0, "rps": 1.0, "damp": 0.0}))
    m.entries.append(ex.Record("DEFINE_COORDINATE_NODES", {"cid": 7, "n1": first, "n2": first + 1, "n3": first + 2,
                                                           "flag": 0, "dir": "X"}))
    xv = axes[:, 1] + 0.3 * axes[:, 0]
    m.entries.append(ex.Record("DEFINE_COORDINATE_VECTOR", {"cid": 8, "xx": axes[0, 0], "yx": axes[1, 0],
                                                            "zx": axes[2, 0], "xv": xv[0], "yv": xv[1], "zv": xv[2],
                                                            "nid": 0}))
    angle = np.linspace(-1.0, 1.0, 401)
    for i in range(3):
        ex.add_curve(m, 11 + i, angle, joint_moment(i, angle))
    m.entries.append(ex.Record("CONSTRAINED_JOINT_STIFFNESS_GENERALIZED", {
        "jsid": 1, "pida": 50, "pidb": 2, "cida": 7, "cidb": 8, "jid": 0, "lcidph": 11, "lcidt": 12, "lcidps": 13,
        "dlcidph": 0, "dlcidt": 0, "dlcidps": 0, "esph": 0.0, "fmph": 0.0, "est": 0.0, "fmt": 0.0, "esps": 0.0,
        "fmps": 0.0, "nsabph": -1e20, "psabph": 1e20, "nsabt": -1e20, "psabt": 1e20, "nsabps": -1e20,
        "psabps": 1e20}))
    v0 = np.zeros((m.n_nodes, 3))
    v0[: body.n_nodes] = np.cross(w0 * axes[:, axis], body.node_xyz)
    return m, v0


def _oscillator(i, inertia, w0):
    """Amplitude and period of I angle'' = -M_i(angle) started at angle 0 with angle' = w0 (energy integral:
    1/2 I w0^2 = U(amplitude), T = 4 int_0^amplitude d angle / sqrt(2 (U(amplitude) - U(angle)) / I))."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    k, c = JOINT_LOCAL["k"][i], JOINT_LOCAL["cubic"]

    def energy(a):
        return k * (a ** 2 / 2 + c * a ** 4 / 4)

    amp = brentq(lambda a: energy(a) - 0.5 * inertia * w0 ** 2, 0.0, 1.0)
    # substitution angle = amp sin(u) removes the end-point singularity
    period = 4 * quad(lambda u: amp * np.cos(u) / np.sqrt(2 * (energy(amp) - energy(amp * np.sin(u))) / inertia),
                      0.0, np.pi / 2, limit=200)[0]
    return amp, period


def case_joint_local_axes(work_dir, quick=True) -> CaseResult:
    """A nodal rigid body on a spherical joint to a fixed rigid part, with a non-linear rotational stiffness in local
    axes turned away from the global ones, swinging about each local axis in turn: amplitude and period of the
    non-linear oscillator, the other two angles staying zero, energy balance."""
    r = CaseResult("joint_local_axes", "Joint stiffness in local axes with non-linear moment curves",
                   xlabel="time (ms)", ylabel="joint angle / analytic amplitude (-)")
    names = ("phi", "theta", "psi")
    for i in range(3):
        axis = joint_axes()[:, i]
        inertia = float(axis @ _cube_inertia() @ axis)
        # spin for an amplitude of JOINT_LOCAL["amplitude"] (energy integral of the law)
        amp_target = JOINT_LOCAL["amplitude"]
        k, c = JOINT_LOCAL["k"][i], JOINT_LOCAL["cubic"]
        w0 = math.sqrt(2 * k * (amp_target ** 2 / 2 + c * amp_target ** 4 / 4) / inertia)
        m, v0 = joint_local_axes_model(i, w0)
        amp, period = _oscillator(i, inertia, w0)
        out = _workdir(work_dir, f"joint_local_axes_{names[i]}")
        ex.add_controls(m, 2.2 * period, glstat_dt=period / 100)
        m.entries.append(ex.Record("DATABASE_JNTFORC", {"dt": period / 400, "binary": 1, "lcur": 0, "ioopt": 1}))
        Simulation(m, initial_velocity=v0).run(out)
        js = _read(out, "jntforc.csv")
        js = js[js.type == "stiffness"]
        t, ang = js.time.to_numpy(), js[names[i]].to_numpy()
        r.add(f"{names[i]}: amplitude (rad)", np.abs(ang).max(), amp, 0.01,
              "energy integral 1/2 I w0^2 = int_0^A M(a) da of the curve M = k (a + 4 a^3)")
        r.add(f"{names[i]}: period (ms)", _mean_period(t, ang, downward=False), period, 0.01,
              "T = 4 int_0^A da / sqrt(2 (U(A) - U(a)) / I), the non-linear oscillator")
        others = [names[k] for k in range(3) if k != i]
        r.add(f"{names[i]}: largest other angle / amplitude", np.abs(js[others].to_numpy()).max() / amp, 0.0, 0.01,
              "a body of isotropic inertia spun about a local axis turns about it only", absolute=True)
        moment = js[["x_moment", "y_moment", "z_moment"]].to_numpy()[:, i]
        r.add(f"{names[i]}: moment at the largest angle / curve (kN mm)", np.abs(moment).max(),
              joint_moment(i, np.abs(ang).max()), 0.01,
              "the reported moment is the load curve (LCIDPH/LCIDT/LCIDPS) at the reported angle")
        gl = _read(out, "glstat.csv")
        r.add(f"{names[i]}: energy balance (total / (initial + external work))", gl.energy_ratio.iloc[-1], 1.0, 0.01,
              "the moments' work is stored as joint energy (internal)")
        r.line(t, ang / amp, f"{names[i]} about local {'xyz'[i]}'", ["-", "--", "-."][i])
    return r


def _cube_inertia() -> np.ndarray:
    """Inertia (3, 3) kg mm^2 about its centre of the cube of :func:`joint_local_axes_model` from its lumped nodal
    masses (each hexahedron's mass in eighths on its corners, as the time loop lumps it)."""
    from ribwork.solver.rigid import rigid_body_properties

    size, rho = JOINT_LOCAL["size"], JOINT_LOCAL["rho"]
    body = ex.hex_block(2, 2, 2, size, size, size)
    mass = np.zeros(body.n_nodes)
    np.add.at(mass, body.solid_nodes.ravel() - 1, rho * (size / 2) ** 3 / 8)
    xyz = body.node_xyz - size / 2
    return rigid_body_properties(xyz, mass, np.zeros(body.n_nodes), [np.arange(body.n_nodes)])[2][0]


def nodal_body_pendulum_model(theta0, length=40.0):
    """The cube of :func:`joint_local_axes_model` hanging ``length`` mm below a spherical joint at the origin, as a
    nodal rigid body (PID 50, its pivot node a node of no element in the body's set), joined to a *MAT_RIGID
    "vertebra" (part 2) held by *BOUNDARY_PRESCRIBED_MOTION_RIGID (zero velocity in all six dofs, VAD 0; the
    vertebra's joint node a *CONSTRAINED_EXTRA_NODES_SET node); turned by ``theta0`` about y, under gravity."""
    size, rho = JOINT_LOCAL["size"], JOINT_LOCAL["rho"]
    body = ex.hex_block(2, 2, 2, size, size, size)
    body.node_xyz = body.node_xyz - np.array([size / 2, size / 2, size / 2 + length])
    c, s_ = np.cos(theta0), np.sin(theta0)
    x, z = body.node_xyz[:, 0].copy(), body.node_xyz[:, 2].copy()
    body.node_xyz[:, 0], body.node_xyz[:, 2] = c * x + s_ * z, -s_ * x + c * z
    vertebra = ex.hex_block(1, 1, 1, size, size, size, pid=2)
    vertebra.node_xyz = vertebra.node_xyz + np.array([-size / 2, -size / 2, 2 * size])
    m, _off = _merge(body, vertebra)
    first = int(m.node_id.max()) + 1
    m.node_id = np.concatenate([m.node_id, [first, first + 1]])
    m.node_xyz = np.concatenate([m.node_xyz, np.zeros((2, 3))])
    m.node_tc = np.zeros(len(m.node_id), np.int64)
    m.node_rc = np.zeros(len(m.node_id), np.int64)
    # the body's hexahedra only lump its mass (their nodes are the rigid body's): a soft modulus gives a time step
    # that resolves the swing without a million cycles
    ex.add_part(m, 1, ex.elastic(1, rho, 1e-3, 0.3))
    ex.add_part(m, 2, _rigid(2, rho))
    m.entries.append(ex.Record("CONSTRAINED_NODAL_RIGID_BODY", {
        "pid": 50, "cid": 0, "nsid": ex.add_node_set(m, 1, np.append(body.node_id, first)), "pnode": 0, "iprt": 0,
        "drflag": 0, "rrflag": 0}))
    m.entries.append(ex.Record("CONSTRAINED_EXTRA_NODES_SET", {"pid": 2, "nsid": ex.add_node_set(m, 2, [first + 1]),
                                                               "iflag": 0}))
    m.entries.append(ex.Record("CONSTRAINED_JOINT_SPHERICAL", {"n1": first, "n2": first + 1, "n3": 0, "n4": 0,
                                                               "n5": 0, "n6": 0, "rps": 1.0, "damp": 0.0}))
    ex.add_curve(m, 1, [0.0, 1e6], [1.0, 1.0])
    ex.add_curve(m, 2, [0.0, 1e6], [0.0, 0.0])
    for dof in (1, 2, 3, 5, 6, 7):
        m.entries.append(ex.Record("BOUNDARY_PRESCRIBED_MOTION_RIGID", {"pid": 2, "dof": dof, "vad": 0, "lcid": 2,
                                                                        "sf": 1.0, "vid": 0, "death": 1e28,
                                                                        "birth": 0.0}))
    m.entries.append(ex.Record("LOAD_BODY_Z", {"lcid": 1, "sf": -9.81e-3, "lciddr": 0, "xc": 0.0, "yc": 0.0,
                                               "zc": 0.0, "cid": 0}))
    return m


def case_nodal_body_pendulum(work_dir, quick=True) -> CaseResult:
    """A nodal rigid body on a spherical joint to a *MAT_RIGID part held by prescribed rigid motion (the rib head on
    its vertebra), swinging under gravity: period of the compound pendulum, the joint holding, the vertebra at rest,
    energy balance."""
    r = CaseResult("nodal_body_pendulum", "Nodal rigid body on a spherical joint to a held rigid part (gravity)",
                   xlabel="time (ms)", ylabel="centre-of-mass x (mm)")
    length, theta0, g = 40.0, np.radians(5.0), 9.81e-3
    m = nodal_body_pendulum_model(theta0, length)
    size, rho = JOINT_LOCAL["size"], JOINT_LOCAL["rho"]
    mass = rho * size ** 3
    inertia = _cube_inertia()[1, 1] + mass * length ** 2  # about the pivot's y axis
    period = 2 * np.pi * np.sqrt(inertia / (mass * g * length)) * (1 + theta0 ** 2 / 16 + 11 * theta0 ** 4 / 3072)
    end = 2.2 * period
    ex.add_controls(m, end, glstat_dt=end / 200)
    m.entries.append(ex.Record("DATABASE_RBDOUT", {"dt": period / 400, "binary": 1, "lcur": 0, "ioopt": 1}))
    out = _workdir(work_dir, "nodal_body_pendulum")
    sim = Simulation(m)
    sim.run(out)
    rb = _read(out, "rbdout.csv")
    bob, held = rb[rb.body == 50], rb[rb.body == 2]
    t = bob.time.to_numpy()
    xc = bob.x_disp.to_numpy() - length * np.sin(theta0)
    r.add("period (ms)", _mean_period(t, xc), period, 0.01,
          "compound pendulum T = 2 pi sqrt(I_O / (m g d)) (1 + theta0^2/16 + ...), Meriam & Kraige")
    gap = float(np.linalg.norm(sim.x[sim.joint_node_a[0]] - sim.x[sim.joint_node_b[0]]))
    r.add("joint node separation at the end / pendulum length", gap / length, 0.0, 0.02,
          "the spherical joint holds the pivot; as a penalty joint its nodes part by F / k (k = 0.4 m_eff / dt0^2, "
          "module rigid), here the weight over k", absolute=True)
    r.add("vertebra displacement (mm)", np.abs(held[["x_disp", "y_disp", "z_disp"]].to_numpy()).max(), 0.0, 1e-12,
          "*BOUNDARY_PRESCRIBED_MOTION_RIGID with zero velocity in six dofs", absolute=True)
    gl = _read(out, "glstat.csv")
    r.add("energy balance (total / (initial + external work))", gl.energy_ratio.iloc[-1], 1.0, 0.01,
          "energy conservation (gravity's work is external work)")
    r.line(t, xc, "computed")
    r.line(t, -length * np.sin(theta0) * np.cos(2 * np.pi * t / period), "small-angle analytic", "k--")
    return r


def case_bar_wall(work_dir, quick=True) -> CaseResult:
    """Elastic bar hitting a fixed planar rigid wall end-on: rebound momentum, wall impulse, contact time."""
    r = CaseResult("bar_wall", "Elastic bar hitting a rigid wall", xlabel="time (ms)", ylabel="wall force (kN)")
    length, v0, gap = 100.0, 1.0, 0.5
    m = ex.hex_block(100, 1, 1, length, 1.0, 1.0)
    m.node_xyz[:, 0] += gap
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU))
    m.entries.append(ex.Record("RIGIDWALL_PLANAR", {"nsid": 0, "nsidex": 0, "boxid": 0, "offset": 0.0,
                                                    "birth": 0.0, "death": 1e20, "rwksf": 1.0, "xt": 0.0, "yt": 0.0,
                                                    "zt": 0.0, "xh": 1.0, "yh": 0.0, "zh": 0.0, "fric": 0.0,
                                                    "wvel": 0.0}))
    c0 = math.sqrt(E / RHO)
    t_contact = 2 * length / c0
    end = gap / v0 + 2.5 * t_contact
    # TSSFAC 0.6: a bar one element thick has every node on a free edge; its lumped-mass dilatation mode is
    # faster than L/c (single free cube: 2.73 c/L), so V/A_max x 0.9 is unstable there (as noted in the report)
    ex.add_controls(m, end, glstat_dt=end / 200, tssfac=0.6)
    m.entries.append(ex.Record("DATABASE_RWFORC", {"dt": 1e-4, "binary": 1, "lcur": 0, "ioopt": 1}))
    v_init = np.zeros((m.n_nodes, 3))
    v_init[:, 0] = -v0
    out = _workdir(work_dir, "bar_wall")
    sim = Simulation(m, initial_velocity=v_init)
    sim.run(out)
    mass = RHO * length
    momentum = float(np.sum(sim.mass * sim._velocity_now()[:, 0]))
    rw = _read(out, "rwforc.csv")
    t, f = rw.time.to_numpy(), rw.normal_force.to_numpy()
    impulse = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))
    on = t[np.abs(f) > 1e-3 * np.abs(f).max()]
    gl = _read(out, "glstat.csv")
    e0 = 0.5 * mass * v0 ** 2
    r.add("rebound momentum / (M v0), v0 the impact speed", momentum / (mass * v0), 1.0, 0.02,
          "elastic impact of a uniform bar on a rigid wall: momentum reversed (Goldsmith, Impact, ch. 2)")
    r.add("wall impulse / (2 M v0)", -impulse / (2 * mass * v0), 1.0, 0.02, "impulse-momentum theorem")
    r.add("contact duration (ms)", on[-1] - on[0], t_contact, 0.05, "2 L / c0, c0 = sqrt(E / rho) (Goldsmith)")
    r.add("kinetic energy after rebound / before", gl.kinetic.iloc[-1] / e0, 1.0, 0.03,
          "elastic impact conserves energy (stonewall loses the contact nodes' share)")
    r.line(t, -f, "computed (force on the wall, normal)")
    r.line([gap / v0, gap / v0, gap / v0 + t_contact, gap / v0 + t_contact],
           [0, RHO * c0 * v0, RHO * c0 * v0, 0], "analytic: rho c0 v0 A for 2 L / c0", "k--")
    return r


def case_rigid_loader_contact(work_dir, quick=True) -> CaseResult:
    """A rigid plate (MAT_RIGID shells, prescribed motion) pressed by penalty contact onto an elastic block in
    uniaxial stress (symmetry planes x = 0, y = 0, z = 0): contact force against E A u / H."""
    r = CaseResult("rigid_loader_contact", "Penalty contact of a rigid loader on an elastic block",
                   xlabel="block compression u (mm)", ylabel="contact force on the loader (kN)")
    size, n, gap, delta, t_load = 10.0, 5, 0.05, 0.1, 0.4
    block = ex.hex_block(n, n, n, size, size, size)
    plate = ex.shell_plate(6, 6, size + 2.0, size + 2.0, pid=2)
    m = block
    off = m.n_nodes
    pxyz = plate.node_xyz + np.array([-1.0, -1.0, size + gap])
    m.node_id = np.concatenate([m.node_id, plate.node_id + off])
    m.node_xyz = np.concatenate([m.node_xyz, pxyz])
    m.node_tc = np.zeros(len(m.node_id), np.int64)
    m.node_rc = np.zeros(len(m.node_id), np.int64)
    m.shell_id = plate.shell_id + len(m.solid_id)
    m.shell_part = plate.shell_part
    m.shell_nodes = (plate.shell_nodes + off)[:, ::-1]  # normal -z, toward the block
    m.shell_thickness = np.full((len(m.shell_id), 4), np.nan)
    m.shell_has_thickness = np.zeros(len(m.shell_id), bool)
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU), ihq=5, qh=0.05)
    ex.add_shell_part(m, 2, _rigid(2, 7.85e-6), 1.0)
    xyz = m.node_xyz[:off]
    for k in range(3):
        ex.add_spc(m, ex.add_node_set(m, k + 1, m.node_id[:off][xyz[:, k] == 0]), tuple(int(i == k) for i in range(3)))
    tt = np.linspace(0, t_load, 60)
    travel = gap + delta
    ex.add_curve(m, 1, np.append(tt, 1e3), np.append(-np.pi * travel / (2 * t_load) * np.sin(np.pi * tt / t_load),
                                                     0.0))
    m.entries.append(ex.Record("BOUNDARY_PRESCRIBED_MOTION_RIGID", {"pid": 2, "dof": 3, "vad": 0, "lcid": 1,
                                                                    "sf": 1.0, "vid": 0, "death": 1e28,
                                                                    "birth": 0.0}))
    m.part_sets[1] = np.array([1])
    m.set_records[("SET_PART_LIST", 1)] = ex.Record("SET_PART_LIST", {"sid": 1, "da1": 0.0, "da2": 0.0,
                                                                      "da3": 0.0, "da4": 0.0, "solver": None})
    m.entries.append(ex.Record("CONTACT_AUTOMATIC_NODES_TO_SURFACE", {
        "ssid": 1, "msid": 2, "sstyp": 2, "mstyp": 3, "sboxid": 0, "mboxid": 0, "spr": 0, "mpr": 0, "fs": 0.0,
        "fd": 0.0, "dc": 0.0, "vc": 0.0, "vdc": 0.0, "penchk": 0, "bt": 0.0, "dt": 1e20, "sfs": 1.0, "sfm": 1.0,
        "sst": 0.0, "mst": 0.0, "sfst": 1.0, "sfmt": 1.0, "fsf": 1.0, "vsf": 1.0}))
    end = 1.25 * t_load
    ex.add_controls(m, end, nodout_dt=end / 200, glstat_dt=end / 100)
    m.entries.append(ex.Record("DATABASE_RBDOUT", {"dt": end / 200, "binary": 1, "lcur": 0, "ioopt": 1}))
    m.history_nodes = [int(i) for i in m.node_id[:off][xyz[:, 2] == size]]  # the block's top face
    out = _workdir(work_dir, "rigid_loader_contact")
    sim = Simulation(m)
    sim.run(out)
    rb = _read(out, "rbdout.csv")
    nod = _read(out, "nodout.csv").groupby("time").z_disp.mean()  # mean over the top face
    u = -nod.to_numpy()
    f = rb.z_force.to_numpy()[: len(u)]
    k_block = E * size * size / size  # E A / H, kN/mm
    hold = nod.index.to_numpy() > t_load
    r.add("contact force / (E A u / H) while held", np.mean(f[hold]) / (k_block * np.mean(u[hold])), 1.0, 0.03,
          "uniaxial stress, Hooke's law; force from rbdout (loader), u from nodout (block top)")
    sim_k = float(np.sum(sim.contacts[0]["k"][sim.contacts[0]["gap"] < 0]))
    sink = delta - np.mean(u[hold])  # loader travel beyond first touch minus block compression
    r.add("penetration (mm) against the penalty law F / sum(k)", sink, np.mean(f[hold]) / sim_k, 0.05,
          "penalty contact: f = -k d per slave node (module ribwork.solver.contact)")
    r.line(u, f, "computed (loading and hold)")
    uu = np.linspace(0, max(u.max(), 1e-9), 20)
    r.line(uu, k_block * uu, "E A u / H", "k--")
    return r


# ------------------------------------------------------------------------------------------ tied interfaces
TIED_BAR = dict(length=20.0, width=4.0, stretch=0.01)  # mm, mm, mm (end displacement: strain 5e-4)


def tied_bar_model(tied: bool, na=2, nb=3, ihq=0):
    """Bar [0, L] x [0, W]^2 in uniaxial stress (symmetry planes x = 0, y = 0, z = 0), the end x = L pulled by a
    prescribed displacement. ``tied``: two blocks meeting at x = L/2, na x na and nb x nb elements across
    (non-matching), the finer one's end-face nodes tied (*CONTACT_TIED_NODES_TO_SURFACE) to the coarser one's end
    segments (*SET_SEGMENT); otherwise one node-shared block of nb x nb elements across."""
    length, width = TIED_BAR["length"], TIED_BAR["width"]
    half = length / 2
    if tied:
        a = ex.hex_block(5, na, na, half, width, width, pid=1)
        b = ex.hex_block(8, nb, nb, half, width, width, pid=2)
        b.node_xyz = b.node_xyz + np.array([half, 0.0, 0.0])
        m, off = _merge(a, b)
    else:
        m = ex.hex_block(13, nb, nb, length, width, width, pid=1)
        m.solid_part[m.node_xyz[m.solid_nodes[:, 0] - 1, 0] >= half - 1e-9] = 2
    ex.add_part(m, 1, ex.elastic(1, RHO, E, NU), ihq=ihq)
    ex.add_part(m, 2, ex.elastic(2, RHO, E, NU), ihq=ihq)
    xyz = m.node_xyz
    for k in range(3):
        ex.add_spc(m, ex.add_node_set(m, 10 + k, m.node_id[np.isclose(xyz[:, k], 0.0)]),
                   tuple(int(i == k) for i in range(3)))
    if tied:
        # master: the coarse block's end face at x = L/2 (its hexahedra's +x faces, N2 N3 N7 N6: outward normal)
        _add_tie(m, _end_segments(m, np.arange(len(a.solid_id)), half),
                 m.node_id[off:][np.isclose(xyz[off:, 0], half)], 2)
        m.entries[-1].title = "bar halves"
    end = m.node_id[np.isclose(xyz[:, 0], length)]
    ex.add_node_set(m, 3, end)
    period = 4 * length / math.sqrt(E / RHO)  # first axial mode of the fixed-free bar
    ramp = 10 * period
    tt = np.linspace(0.0, ramp, 60)
    ex.add_curve(m, 1, np.append(tt, 1e3), np.append(TIED_BAR["stretch"] * 0.5 * (1 - np.cos(np.pi * tt / ramp)),
                                                   TIED_BAR["stretch"]))
    ex.add_motion(m, 3, 1, 1, vad=2)
    ex.add_controls(m, ramp + 3 * period, glstat_dt=period / 10)
    m.entries.append(ex.Record("DATABASE_BNDOUT", {"dt": period / 20, "binary": 1, "lcur": 0, "ioopt": 1}))
    return m, ramp


def _tied_bar_run(out, tied, na, nb):
    """Run :func:`tied_bar_model` (stiffness hourglass control, IHQ 5: the interface's uneven nodal forces excite
    the one-point hexahedra's zero-energy modes, which a viscous form would let drift); returns (simulation, time
    after the ramp, end-force history)."""
    m, ramp = tied_bar_model(tied, na=na, nb=nb, ihq=5)
    sim = Simulation(m)
    sim.run(out)
    bnd = _read(out, "bndout.csv")
    return sim, ramp, bnd[bnd.dof == 1]


def case_tied_bar(work_dir, quick=True) -> CaseResult:
    """A bar made of two blocks with non-matching meshes joined by a constraint-based tie, pulled in uniaxial
    stress: end force against the node-shared bar and E A u / L, stress across the tie, energy balance; and the
    patch test on nested meshes (every coarse grid line also a fine one), where the tie reproduces a uniform
    stress exactly."""
    r = CaseResult("tied_bar", "Tied interface between non-matching meshes: bar in uniaxial stress",
                   xlabel="time (ms)", ylabel="end force (kN)")
    length, width, u = TIED_BAR["length"], TIED_BAR["width"], TIED_BAR["stretch"]
    force_ref = E * width * width * u / length
    s_ref = E * u / length
    na, nb = (2, 3) if quick else (4, 5)
    work_dir = Path(work_dir)
    tied, ramp, bnd = _tied_bar_run(_workdir(work_dir, "tied_bar"), True, na, nb)
    _shared, _r, bnd_shared = _tied_bar_run(_workdir(work_dir, "shared_bar"), False, na, nb)
    f_tied = float(bnd[bnd.time > ramp].force.mean())
    f_shared = float(bnd_shared[bnd_shared.time > ramp].force.mean())
    r.line(bnd.time, bnd.force, f"tied, {na} x {na} | {nb} x {nb} elements across")
    r.line(bnd_shared.time, bnd_shared.force, f"node-shared, {nb} x {nb} across", "--")
    r.line([ramp, float(bnd.time.max())], [force_ref, force_ref], "E A u / L (held after the ramp)", "k:")
    r.add("end force, tied / E A u / L", f_tied, force_ref, 0.01, "uniaxial stress, Hooke's law")
    r.add("end force, tied / node-shared", f_tied, f_shared, 0.01, "the node-shared bar, same loading")
    centre_x = tied.x0[tied.conn].mean(axis=1)[:, 0]
    near = np.abs(centre_x - length / 2) < length / 10  # the element layers next to the tie
    sxx = tied.sig[:, 0]
    r.add("sigma_xx away from the tie: largest deviation from E u / L (relative)",
          np.abs(sxx[~near] - s_ref).max() / s_ref, 0.0, 0.01, "uniform uniaxial stress (Saint-Venant)",
          absolute=True)
    r.add("sigma_xx next to the tie: largest deviation from E u / L (relative)",
          np.abs(sxx[near] - s_ref).max() / s_ref, 0.0, 0.10,
          "a node-to-segment tie of non-nested meshes is not patch-test exact: the fine interpolant of a coarse "
          "shape function integrates to another area (2 | 3 elements: 11 % for the middle node in 1D), so the "
          "interface tractions are uneven over the first layer", absolute=True)
    gap = np.abs(np.einsum("ka,kac->kc", tied.tie_w, tied.x[tied.tie_master]) - tied.x[tied.tie_slave]).max()
    r.add("slave-node distance from the master interpolation at the end (mm)", gap, 0.0, 1e-9,
          "the constraint: x_s = sum N_a x_a", absolute=True)
    r.add("energy balance (total / (initial + external work))",
          _read(work_dir / Path("tied_bar"), "glstat.csv").energy_ratio.iloc[-1], 1.0, 0.01,
          "the tie does no work (forces and velocities share the shape functions)")
    nested, _r, _b = _tied_bar_run(_workdir(work_dir, "tied_bar_nested"), True, na, 2 * na)
    r.add(f"patch test, nested meshes {na} | {2 * na}: largest stress deviation / (E u / L), all hexahedra",
          np.abs(nested.sig - np.array([s_ref, 0, 0, 0, 0, 0])).max() / s_ref, 0.0, 0.005,
          "a linear displacement field and its uniform stress are reproduced exactly when the coarse shape "
          "functions lie in the fine space", absolute=True)
    return r


def _end_segments(m, elems, x_face):
    """The +x faces (N2 N3 N7 N6, outward) of hexahedra ``elems`` that lie on the plane x = ``x_face``."""
    conn = m.solid_nodes[elems]
    return conn[np.isclose(m.node_xyz[conn[:, 1] - 1, 0], x_face)][:, [1, 2, 6, 5]]


def _add_tie(m, segs, slave_ids, sid):
    """*SET_SEGMENT ``sid`` of ``segs``, node set ``sid`` of ``slave_ids`` and the tie between them."""
    m.segment_sets[sid] = segs
    m.set_records[("SET_SEGMENT", sid)] = ex.Record("SET_SEGMENT", {"sid": sid, "da1": 0.0, "da2": 0.0, "da3": 0.0,
                                                                   "da4": 0.0, "solver": None})
    ex.add_node_set(m, sid, slave_ids)
    m.entries.append(ex.Record("CONTACT_TIED_NODES_TO_SURFACE", {"id": sid, "ssid": sid, "msid": sid, "sstyp": 4,
                                                                 "mstyp": 0}))


def tied_cantilever(na, nb, tied, work_dir):
    """Tip deflection / Timoshenko theory of the 100 x 10 x 10 mm hexahedron cantilever of :func:`hex_cantilever`
    (FB stiffness hourglass IHQ 5, QM 0.1), either one node-shared block of na x na elements across (``tied``
    False) or two halves of na x na and nb x nb elements across, the outer half's end-face nodes tied to the inner
    half's end segments at x = 50 mm."""
    length, h, load = 100.0, 10.0, 1e-3
    inertia = h ** 4 / 12
    ref = load * length ** 3 / (3 * E * inertia) + load * length / (5 / 6 * G * h * h)
    period = 2 * np.pi / (1.8751 ** 2 * np.sqrt(E * inertia / (RHO * h * h * length ** 4)))
    half = length / 2
    if tied:
        a = ex.hex_block(round(2.5 * na), na, na, half, h, h, pid=1)
        b = ex.hex_block(round(2.5 * nb), nb, nb, half, h, h, pid=2)
        b.node_xyz = b.node_xyz + np.array([half, 0.0, 0.0])
        m, off = _merge(a, b)
        _add_tie(m, _end_segments(m, np.arange(len(a.solid_id)), half),
                 m.node_id[off:][np.isclose(m.node_xyz[off:, 0], half)], 21)
    else:
        m = ex.hex_block(5 * na, na, na, length, h, h)
    for pid in (1, 2):
        ex.add_part(m, pid, ex.elastic(pid, RHO, E, NU), ihq=5, qh=0.1)
    ex.add_spc(m, ex.add_node_set(m, 1, ex.nodes_where(m, m.node_xyz[:, 0] == 0)), (1, 1, 1))
    out = _workdir(work_dir, f"tied_cantilever_{na}_{nb}_{'tied' if tied else 'shared'}")
    return tip_load_hold(m, length, period, out, load) / ref


def case_tied_cantilever(work_dir, quick=True) -> CaseResult:
    """Bending across a tie: the cantilever made of two halves joined by a constraint-based tie, against the
    node-shared cantilever (same meshes: identical; non-matching meshes: the beam-theory blend of the two meshes'
    compliances)."""
    r = CaseResult("tied_cantilever", "Tied interface in bending: hexahedron cantilever halves, tip load",
                   xlabel="elements across the outer half", ylabel="tip deflection / Timoshenko beam theory (-)")
    na, nb = (2, 3) if quick else (4, 5)
    shared_a, shared_b = tied_cantilever(na, na, False, work_dir), tied_cantilever(nb, nb, False, work_dir)
    same = tied_cantilever(na, na, True, work_dir)
    mixed = tied_cantilever(na, nb, True, work_dir)
    r.add(f"matching meshes {na} | {na}, tied / node-shared", same, shared_a, 1e-9,
          "coincident slave nodes get a master node's full share: the kinematics of the node-shared mesh")
    # tip deflection of a cantilever under a tip load: int_0^L (L - x)^2 / EI dx, 7/8 of it from the inner half
    blend = 7 / 8 * shared_a + 1 / 8 * shared_b
    r.add(f"non-matching meshes {na} | {nb}, tied / blend of the node-shared {na} and {nb} meshes", mixed, blend,
          0.02 if quick else 0.01,
          "beam theory: the inner half carries 7/8 of the tip compliance (int (L - x)^2 dx), each half with its "
          "mesh's bending stiffness (the node-shared runs)")
    r.line([na, nb], [shared_a, shared_b], "node-shared meshes", "o--")
    r.line([na, nb], [same, mixed], f"tied: inner half {na} across", "s-")
    r.line([nb], [blend], "beam-theory blend", "k^")
    return r


CASES = [globals()[f"case_{name}"] for name in CASE_NAMES]


def plot_case(result: CaseResult, path) -> None:
    """PNG of one case's series (matplotlib Agg), written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ribwork.atomic import atomic_path

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    for s in result.series:
        ax.plot(s["x"], s["y"], s["style"], label=s["label"], markersize=4)
    ax.set_xscale("log" if result.logx else "linear")
    ax.set_yscale("log" if result.logy else "linear")
    ax.set_xlabel(result.xlabel)
    ax.set_ylabel(result.ylabel)
    ax.set_title(f"{result.title}\n{'all within tolerance' if result.passed else 'OUTSIDE TOLERANCE'}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    plt.close(fig)



def run_verification_suite(cases_csv, throughput_csv, figures, settings=None, threads: int = 1, cases=None,
                           throughput_elements: int | None = None):
    """Run the verification cases; write ``cases_csv``, one figure per case (``figures``: the paths, each named
    ``<case>.png``, exactly one per case run) and ``throughput_csv``; return the cases table (a pandas DataFrame).

    Columns of cases.csv: case, quantity, computed, reference, error, tolerance, passed, reference source.
    A failed case is recorded (passed = False), never hidden. ``settings``: the ``solver`` section (plain
    dict or :class:`~ribwork.solver.settings.SolverSettings`; None: the defaults); its ``verification_quick``
    uses the coarser meshes and a 20,000-element throughput measurement (full: the finest meshes and
    50,000 elements). ``cases``: the case functions to run (None: all).
    """
    import numba
    import pandas as pd

    from ribwork.atomic import write_csv
    from ribwork.errors import RibworkInputError
    from ribwork.solver.settings import SolverSettings
    from ribwork.solver.throughput import throughput_table

    quick = SolverSettings.from_config(settings).verification_quick
    selected = cases or CASES
    names = [c.__name__.removeprefix("case_") for c in selected]
    figure_of = {Path(p).stem: Path(p) for p in ([figures] if isinstance(figures, (str, Path)) else figures)}
    if sorted(figure_of) != sorted(names):
        raise RibworkInputError(f"the figures declared ({', '.join(sorted(figure_of)) or 'none'}) are not one "
                                f"<case>.png per verification case run ({', '.join(names)}); declare exactly those "
                                "(solver.smk: expand over ribwork.solver.verification_cases.CASE_NAMES)")
    threads = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    # The cases' models are small, so they run on one thread, with the kernel builds every one-thread run uses
    # (on more threads a small model takes the serial twins, another 10-15 s of compilation); the thread count
    # is the throughput table's.
    numba.set_num_threads(1)
    rows = []
    with tempfile.TemporaryDirectory(prefix="ribwork-verification-") as work:
        for case in selected:
            result = case(work, quick)
            rows += result.rows
            plot_case(result, figure_of[result.case])
    table = pd.DataFrame(rows, columns=["case", "quantity", "computed", "reference", "error", "tolerance",
                                        "passed", "reference source"])
    # Four significant digits: the table is read by people (the report); pass/fail is decided above.
    write_csv(cases_csv, table, float_format="%.4g")
    numba.set_num_threads(threads)
    n_el = throughput_elements or (20_000 if quick else 50_000)
    tp = throughput_table(n_el, tuple(sorted({1, threads})), cycles=100 if quick else 200)
    write_csv(throughput_csv, tp.round({"wall_seconds": 3, "element_cycles_per_second": 0,
                                                    "microseconds_per_element_cycle": 3,
                                                    "per_core_element_cycles_per_second": 0, "speedup": 2}))
    return table
