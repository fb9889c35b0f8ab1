"""Validated assembly of a :class:`~ribwork.solver.model.Model` into the arrays the time loop works on.

:class:`AssembledModel` checks every card the solver reads (a keyword or field it would not honour is refused
with a :class:`~ribwork.errors.RibworkInputError` naming the card and the fix), then turns nodes, elements,
materials, sections, boundary conditions, loads, rigid bodies, joints, walls, contacts and ties into plain numpy
arrays, and allocates once every buffer the step kernels write (nothing is allocated per step).
"""
from __future__ import annotations

import math

import numpy as np

from ribwork.errors import RibworkInputError
from ribwork.solver.contact import bucket_workspace, exterior_faces
from ribwork.solver.coordinates import coordinate_systems
from ribwork.solver.elements.hex8 import hex_volumes
from ribwork.solver.elements.shell_bt import MAX_NIP, shell_areas, through_thickness_rule
from ribwork.solver.materials import NPARAM, P_C, P_CPS, P_RHO, material_row
from ribwork.solver.model import Model
from ribwork.solver.rigid import rigid_body_properties
from ribwork.solver.tied import assemble_ties, tie_velocities

# keywords the reader accepts and the time loop runs; anything else read from a deck is refused
RUNNABLE = {"BOUNDARY_SPC_SET", "BOUNDARY_PRESCRIBED_MOTION_SET", "LOAD_NODE_SET", "CONTROL_TERMINATION",
            "CONTROL_TIMESTEP", "CONTROL_HOURGLASS", "CONTROL_BULK_VISCOSITY", "DATABASE_GLSTAT",
            "DATABASE_NODOUT", "DATABASE_BNDOUT", "DATABASE_BINARY_D3PLOT",
            "BOUNDARY_PRESCRIBED_MOTION_RIGID", "CONSTRAINED_NODAL_RIGID_BODY", "CONSTRAINED_EXTRA_NODES_SET",
            "CONSTRAINED_JOINT_SPHERICAL",
            "CONSTRAINED_JOINT_REVOLUTE", "RIGIDWALL_PLANAR", "RIGIDWALL_PLANAR_MOVING", "RIGIDWALL_PLANAR_FORCES",
            "RIGIDWALL_PLANAR_MOVING_FORCES", "LOAD_BODY_X", "LOAD_BODY_Y", "LOAD_BODY_Z", "DATABASE_RBDOUT",
            "DATABASE_JNTFORC", "DATABASE_RWFORC", "CONTACT_AUTOMATIC_NODES_TO_SURFACE",
            "CONTACT_AUTOMATIC_SURFACE_TO_SURFACE", "CONSTRAINED_JOINT_STIFFNESS_GENERALIZED", "DAMPING_GLOBAL",
            "CONTACT_TIED_NODES_TO_SURFACE", "DEFINE_COORDINATE_NODES", "DEFINE_COORDINATE_VECTOR",
            "DEFINE_COORDINATE_SYSTEM"}
# fields the time loop does not honour: a deck giving them a non-default value is refused, not half-run
_UNHONOURED_FIELDS = {
    "MAT_ELASTIC": ("da", "db", "k"),
    "MAT_RIGID": ("n", "couple", "m"),
    "SECTION_SHELL": ("nloc", "marea", "idof", "edgset"),
    "PART": ("eosid", "adpopt", "tmid"),
    "CONTROL_TIMESTEP": ("isdo", "tslimt", "lctm", "erode", "ms1st"),
    "CONTROL_TERMINATION": ("endeng",),
    "LOAD_NODE_SET": ("m1", "m2", "m3"),
    "BOUNDARY_PRESCRIBED_MOTION_SET": ("vid",),
    "BOUNDARY_PRESCRIBED_MOTION_RIGID": ("vid",),
    "CONTACT_AUTOMATIC_NODES_TO_SURFACE": ("sboxid", "mboxid", "vdc", "bt", "sst", "mst"),
    "CONTACT_AUTOMATIC_SURFACE_TO_SURFACE": ("sboxid", "mboxid", "vdc", "bt", "sst", "mst"),
}
_TC_DOFS = {0: (), 1: (0,), 2: (1,), 3: (2,), 4: (0, 1), 5: (1, 2), 6: (2, 0), 7: (0, 1, 2)}
N_CHUNKS = 64  # element chunks of the parallel kernels, each with its own scratch arrays

def _where(record) -> str:
    return f"{record.source}:{record.line}: " if record.source else ""


class AssembledModel:
    """The arrays of one model, validated: geometry, element groups, materials, boundary conditions, rigid bodies,
    joints, walls, contacts and ties, and the state and scratch buffers of the time loop."""

    def __init__(self, model: Model, threads: int | None = None, initial_velocity=None,
                 end_time: float | None = None):
        """``end_time`` (ms) overrides *CONTROL_TERMINATION's ENDTIM (the card may then be absent); the default
        output intervals (a hundredth of the run) follow it."""
        self.model = model
        if end_time is not None and not (math.isfinite(end_time) and end_time > 0.0):
            raise RibworkInputError(f"end time {end_time} ms: give a positive end time (--end-time, ms)")
        self._end_time_override = end_time
        self.threads = None if threads is None else int(threads)  # None: keep numba's current setting
        for rec in model.entries:
            if rec.keyword not in RUNNABLE:
                raise RibworkInputError(
                    f"{_where(rec)}*{rec.keyword} is read but not yet run by ribwork's solver; remove it, "
                    "or run this deck in LS-DYNA/OpenRadioss (supported in the time loop: "
                    f"{', '.join(sorted(RUNNABLE))})")
        records = (list(model.entries) + list(model.materials.values()) + list(model.sections.values())
                   + list(model.parts.values()))
        for rec in records:
            for name in _UNHONOURED_FIELDS.get(rec.keyword, ()):
                if rec.get(name, 0) not in (0, 0.0, None, ""):
                    raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: {name.upper()} = {rec.get(name)} is not "
                                            "honoured by ribwork's solver; leave it blank (0) or run the deck in "
                                            "LS-DYNA")
        if model.n_nodes == 0 or len(model.solid_id) + len(model.shell_id) == 0:
            raise RibworkInputError("the deck defines no *NODE or no *ELEMENT_SOLID/*ELEMENT_SHELL; nothing to solve")
        self.n = model.n_nodes
        self.x0 = model.node_xyz.astype(np.float64).copy()
        self.x = self.x0.copy()
        self.v = np.zeros((self.n, 3)) if initial_velocity is None else np.array(initial_velocity, float).copy()
        self.omega = np.zeros((self.n, 3))  # nodal angular velocity (rad/ms), used by shell nodes
        self._assemble_ties()  # before the elements: tied slave nodes are moved onto their master surface
        self._assemble_materials()
        self._assemble_solids()
        self._assemble_shells()
        self._assemble_controls()
        self._assemble_boundaries()
        self._assemble_rigid()
        self._check_ties()
        self._allocate()

    def _assemble_ties(self):
        """*CONTACT_TIED_NODES_TO_SURFACE: slave nodes projected on (and moved onto) their master segments."""
        records = self.model.find("CONTACT_TIED_NODES_TO_SURFACE")
        ties = assemble_ties(self.model, self.x0, records, self._set_nodes)
        self.x = self.x0.copy()
        self.tie_cards = records
        self.tie_slave, self.tie_master, self.tie_w = ties["slave"], ties["master"], ties["w"]
        self.tie_report = ties["report"]
        self.tie_untied = ties["untied"]  # slave node ids left free (reported in messages.log)
        self.n_tied = len(self.tie_slave)
        if self.n_tied:
            # the slaves start with the masters' interpolated velocity
            tie_velocities(self.v, np.zeros_like(self.v), self.tie_slave, self.tie_master, self.tie_w)

    def _check_ties(self):
        """Tied nodes may not be rigid-body nodes or carry their own constraints (their motion is the masters')."""
        if not self.n_tied:
            return
        m = self.model
        for label, nodes in (("slave", self.tie_slave), ("master", self.tie_master.ravel())):
            on_body = self.rb_owner[nodes] >= 0
            if np.any(on_body):
                n = int(nodes[np.argmax(on_body)])
                raise RibworkInputError(f"node {m.node_id[n]} is a {label} node of a tie and belongs to rigid body "
                                        f"{self.rb_ids[self.rb_owner[n]]}; constraint-based ties take deformable "
                                        "nodes only: join a rigid body with *CONSTRAINED_EXTRA_NODES_SET instead")
        # an SPC on a slave is kept only where its masters carry it too (a symmetry plane through the tie)
        master_fixed = (self.fixed[self.tie_master] != 0) | (self.tie_w[:, :, None] <= 1e-12)
        conflict = (self.fixed[self.tie_slave] != 0) & ~master_fixed.all(axis=1)
        constrained = conflict.any(axis=1)
        constrained |= np.isin(self.tie_slave, np.concatenate([self.prescribed["node"], self.nodal_load["node"]]))
        if np.any(constrained):
            n = int(self.tie_slave[np.argmax(constrained)])
            raise RibworkInputError(f"tied slave node {m.node_id[n]} has a prescribed motion, a nodal load or an SPC "
                                    "its master nodes do not share; put it on the master nodes instead (the slave "
                                    "follows them)")

    def _assemble_materials(self):
        m = self.model
        mids = sorted(m.materials)
        self.mat_index = {mid: i for i, mid in enumerate(mids)}
        self.mat_kind = np.zeros(max(len(mids), 1), dtype=np.int64)
        self.mat_p = np.zeros((max(len(mids), 1), NPARAM))
        for mid, i in self.mat_index.items():
            rec = m.materials[mid]
            self.mat_kind[i], self.mat_p[i] = material_row(rec, _where(rec))
        ctrl_hg = m.control("CONTROL_HOURGLASS")
        self.g_ihq = ctrl_hg.get("ihq", 1) if ctrl_hg else 1
        self.g_qh = ctrl_hg.get("qh", 0.1) if ctrl_hg else 0.1

    def _part(self, pid, element_keyword, section_keyword):
        """(part record, section record, material row, IHQ, QH) for part ``pid`` of ``element_keyword``."""
        m = self.model
        if pid not in m.parts:
            raise RibworkInputError(f"*{element_keyword} uses part {pid}, which no *PART defines; add it")
        part = m.parts[pid]
        sec = m.sections.get(part["secid"])
        if sec is None or sec.keyword != section_keyword:
            raise RibworkInputError(f"{_where(part)}*PART {pid}: SECID {part['secid']} is not a *{section_keyword}")
        if part["mid"] not in self.mat_index:
            raise RibworkInputError(f"{_where(part)}*PART {pid}: MID {part['mid']} is not defined; add the *MAT card")
        mi = self.mat_index[part["mid"]]
        ihq, qh = self.g_ihq, self.g_qh
        if part.get("hgid", 0):
            hg = m.hourglass.get(part["hgid"])
            if hg is None:
                raise RibworkInputError(f"{_where(part)}*PART {pid}: HGID {part['hgid']} has no *HOURGLASS card")
            ihq, qh = hg.get("ihq", 1), hg.get("qm", 0.1)
        if ihq not in (0, 1, 2, 3, 4, 5, 6):
            raise RibworkInputError(f"*HOURGLASS/CONTROL_HOURGLASS IHQ = {ihq} for part {pid} is not supported; "
                                    "use 1-3 (FB viscous), 4-5 (FB stiffness) or 6 (Belytschko-Bindeman "
                                    "assumed strain)")
        return part, sec, mi, (1 if ihq == 0 else ihq), qh

    def _assemble_solids(self):
        m = self.model
        try:
            self.conn = m.node_index(m.solid_nodes.ravel()).reshape(-1, 8).astype(np.int64)
        except KeyError as exc:
            raise RibworkInputError(f"*ELEMENT_SOLID refers to node {exc.args[0]}, which no *NODE defines; "
                                    "add the node or fix the connectivity") from None
        ne = len(m.solid_id)
        self.emat = np.zeros(ne, np.int64)
        self.e_ihq = np.zeros(ne, np.int64)
        self.e_qh = np.zeros(ne)
        for pid in np.unique(m.solid_part):
            part, sec, mi, ihq, qh = self._part(pid, "ELEMENT_SOLID", "SECTION_SOLID")
            if sec.get("elform", 1) not in (0, 1):
                raise RibworkInputError(f"{_where(sec)}*SECTION_SOLID {sec['secid']}: ELFORM {sec['elform']} is not "
                                        "supported; use ELFORM 1 (one-point hexahedron)")
            sel = m.solid_part == pid
            self.emat[sel] = mi
            self.e_ihq[sel] = ihq
            self.e_qh[sel] = qh
        self.e_rho = self.mat_p[self.emat, P_RHO].copy()
        self.e_c = self.mat_p[self.emat, P_C].copy()
        vol = hex_volumes(self.x0, self.conn)
        self.hex_vol0 = vol
        self.hex_mass0 = self.e_rho * vol
        bad = np.flatnonzero(~(vol > 0))
        if len(bad):
            e = bad[0]
            raise RibworkInputError(f"*ELEMENT_SOLID {m.solid_id[e]} (part {m.solid_part[e]}) has non-positive "
                                    f"initial volume {vol[e]:.3g} mm^3: its node order is inverted or it is "
                                    "degenerate; renumber N1-N4 and N5-N8 counter-clockwise seen from N5-N8")

    def _assemble_shells(self):
        m = self.model
        ns = len(m.shell_id)
        try:
            self.sconn = m.node_index(m.shell_nodes.ravel()).reshape(-1, 4).astype(np.int64)
        except KeyError as exc:
            raise RibworkInputError(f"*ELEMENT_SHELL refers to node {exc.args[0]}, which no *NODE defines; "
                                    "add the node or fix the connectivity") from None
        self.s_emat = np.zeros(ns, np.int64)
        self.s_qh = np.zeros(ns)
        self.s_shrf = np.ones(ns)
        self.s_nip = np.zeros(ns, np.int64)
        self.s_sec = np.zeros(ns, np.int64)
        node_t = np.array(m.shell_thickness, dtype=float).reshape(ns, 4) if ns else np.zeros((0, 4))
        rules: dict[tuple, int] = {}
        zs, ws = [], []
        for pid in np.unique(m.shell_part):
            part, sec, mi, _ihq, qh = self._part(pid, "ELEMENT_SHELL", "SECTION_SHELL")
            if sec.get("elform", 2) not in (0, 2):
                raise RibworkInputError(f"{_where(sec)}*SECTION_SHELL {sec['secid']}: ELFORM {sec['elform']} is not "
                                        "supported; use ELFORM 2 (Belytschko-Lin-Tsay)")
            if sec.get("icomp", 0):
                raise RibworkInputError(f"{_where(sec)}*SECTION_SHELL {sec['secid']}: ICOMP = 1 (composite layer "
                                        "angles) is not supported; use ICOMP = 0")
            nip = sec.get("nip", 2) or 2
            qr = float(sec.get("qr", 0.0) or 0.0)
            if not 1 <= nip <= MAX_NIP or qr not in (0.0, 1.0, 2.0) or (qr == 2.0 and nip < 2):
                raise RibworkInputError(f"{_where(sec)}*SECTION_SHELL {sec['secid']}: NIP = {nip}, QR = {qr} not "
                                        f"supported; use NIP 1..{MAX_NIP} and QR 0 (Gauss), 1 (trapezoidal) or "
                                        "2 (Lobatto, NIP >= 2)")
            if (nip, qr) not in rules:
                rules[(nip, qr)] = len(zs)
                z, w = through_thickness_rule(nip, qr)
                zs.append(z)
                ws.append(w)
            sel = m.shell_part == pid
            self.s_emat[sel] = mi
            self.s_qh[sel] = qh
            self.s_shrf[sel] = sec.get("shrf", 1.0) or 1.0
            self.s_nip[sel] = nip
            self.s_sec[sel] = rules[(nip, qr)]
            t1 = sec.get("t1", 0.0) or 0.0
            sec_t = [t1] + [sec.get(f"t{i}") if sec.get(f"t{i}") else t1 for i in (2, 3, 4)]
            missing = sel[:, None] & ~(np.nan_to_num(node_t, nan=0.0) > 0)
            node_t[missing] = np.broadcast_to(np.array(sec_t, float), node_t.shape)[missing]
        if ns and not np.all(node_t > 0):
            e = int(np.argmax(~np.all(node_t > 0, axis=1)))
            raise RibworkInputError(f"*ELEMENT_SHELL {m.shell_id[e]} (part {m.shell_part[e]}) has no positive "
                                    "thickness: give T1..T4 on *SECTION_SHELL or *ELEMENT_SHELL_THICKNESS")
        self.shell_node_t = node_t  # (n_shells, 4) mm
        self.s_thk = node_t.mean(axis=1) if ns else np.zeros(0)
        self.sec_z = np.array(zs) if zs else np.zeros((1, MAX_NIP))
        self.sec_w = np.array(ws) if ws else np.zeros((1, MAX_NIP))
        self.s_rho = self.mat_p[self.s_emat, P_RHO].copy() if ns else np.zeros(0)
        self.s_c = self.mat_p[self.s_emat, P_CPS].copy() if ns else np.zeros(0)
        self.s_area0 = shell_areas(self.x0, self.sconn) if ns else np.zeros(0)
        if ns and np.any(~(self.s_area0 > 0)):
            e = int(np.argmax(~(self.s_area0 > 0)))
            raise RibworkInputError(f"*ELEMENT_SHELL {m.shell_id[e]} (part {m.shell_part[e]}) has zero area; "
                                    "check its nodes")

    def _shell_masses(self):
        """Translational (n_nodes,) and rotary (n_nodes,) lumped masses of the shells: node I of a quad gets
        rho A t_I / 4 (t_I its own thickness), a triangle's three corners rho A t_I / 3; rotary inertia is that mass
        times max(t^2/12, A/8) (the usual explicit-code scaling that keeps rotations at the translational step)."""
        mass = np.zeros(self.n)
        rot = np.zeros(self.n)
        if not len(self.sconn):
            return mass, rot
        tri = self.sconn[:, 2] == self.sconn[:, 3]
        share = np.where(tri[:, None], np.array([1 / 3, 1 / 3, 1 / 3, 0.0]), 0.25)
        m_i = (self.s_rho * self.s_area0)[:, None] * self.shell_node_t * share
        alpha = np.maximum(self.s_thk ** 2 / 12.0, self.s_area0 / 8.0)
        np.add.at(mass, self.sconn.ravel(), m_i.ravel())
        np.add.at(rot, self.sconn.ravel(), (m_i * alpha[:, None]).ravel())
        return mass, rot

    def _assemble_controls(self):
        m = self.model
        term = m.control("CONTROL_TERMINATION")
        self.end_time = term.get("endtim", 0.0) if term else 0.0
        if self._end_time_override is not None:
            self.end_time = float(self._end_time_override)
        self.end_cycle = term.get("endcyc", 0) if term else 0
        self.dtmin_factor = term.get("dtmin", 0.0) if term else 0.0
        if self.end_time <= 0.0 and self.end_cycle <= 0:
            raise RibworkInputError("*CONTROL_TERMINATION is missing or has ENDTIM = 0 and ENDCYC = 0; "
                                    "give the end time in ms (or --end-time on the command line)")
        ts = m.control("CONTROL_TIMESTEP")
        self.tssfac = ts.get("tssfac", 0.9) if ts else 0.9
        if self.tssfac <= 0.0:
            self.tssfac = 0.9
        self.dt2ms = ts.get("dt2ms", 0.0) if ts else 0.0
        self.dtinit = ts.get("dtinit", 0.0) if ts else 0.0
        bv = m.control("CONTROL_BULK_VISCOSITY")
        self.q1 = bv.get("q1", 1.5) if bv else 1.5
        self.q2 = bv.get("q2", 0.06) if bv else 0.06
        self.damping = 0.0  # *DAMPING_GLOBAL VALDMP (1/ms), mass-proportional damping of deformable nodes
        for rec in m.find("DAMPING_GLOBAL"):
            if rec.get("lcid", 0) != 0:
                raise RibworkInputError(f"{_where(rec)}*DAMPING_GLOBAL: LCID = {rec['lcid']} (time-varying damping "
                                        "curve) is not supported; set LCID = 0 and give a constant VALDMP")
            stiff = [n.upper() for n in ("stx", "sty", "stz", "srx", "sry", "srz") if rec.get(n, 0.0) != 0.0]
            if stiff:
                raise RibworkInputError(f"{_where(rec)}*DAMPING_GLOBAL: {', '.join(stiff)} (per-dof damping scale "
                                        "factors) are not supported; leave STX..SRZ blank (0)")
            valdmp = float(rec.get("valdmp", 0.0))
            if not math.isfinite(valdmp) or valdmp < 0.0:
                raise RibworkInputError(f"{_where(rec)}*DAMPING_GLOBAL: VALDMP = {valdmp} must be >= 0 (1/ms)")
            self.damping = valdmp  # the last card wins, as for the other *CONTROL cards

        def interval(name, default):
            rec = m.control(name)
            return rec.get("dt", 0.0) if rec else default

        span = self.end_time if self.end_time > 0 else 1.0
        self.dt_glstat = interval("DATABASE_GLSTAT", span / 100.0) or span / 100.0
        self.dt_nodout = interval("DATABASE_NODOUT", span / 100.0 if m.history_nodes else 0.0)
        self.dt_bndout = interval("DATABASE_BNDOUT", 0.0)
        self.dt_d3plot = interval("DATABASE_BINARY_D3PLOT", 0.0)
        # rbdout / jntforc / rwforc share one interval (the smallest given; default that of glstat)
        given = [d for d in (interval("DATABASE_RBDOUT", 0.0), interval("DATABASE_JNTFORC", 0.0),
                             interval("DATABASE_RWFORC", 0.0)) if d > 0]
        self.dt_rigid = min(given) if given else self.dt_glstat
        self._next_rigid = 0.0
        try:
            self.history = m.node_index(m.history_nodes) if m.history_nodes else np.zeros(0, np.int64)
        except KeyError as exc:
            raise RibworkInputError(f"*DATABASE_HISTORY_NODE lists node {exc.args[0]}, which no *NODE defines") from None

    def _set_nodes(self, rec, sid):
        m = self.model
        if sid not in m.node_sets:
            raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: node set {sid} has no *SET_NODE_LIST; add it")
        try:
            return m.node_index(m.node_sets[sid])
        except KeyError as exc:
            raise RibworkInputError(f"*SET_NODE_LIST {sid} lists node {exc.args[0]}, which no *NODE defines") from None

    def _assemble_boundaries(self):
        m = self.model
        self.fixed = np.zeros((self.n, 3), np.int8)
        self.fixed_rot = np.zeros((self.n, 3), np.int8)
        for i, (tc, rc) in enumerate(zip(m.node_tc, m.node_rc)):
            for c in _TC_DOFS.get(int(tc), ()):
                self.fixed[i, c] = 1
            for c in _TC_DOFS.get(int(rc), ()):
                self.fixed_rot[i, c] = 1
        for rec in m.find("BOUNDARY_SPC_SET"):
            if rec.get("cid", 0):
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_SPC_SET: CID = {rec['cid']} (local system) is "
                                        "not supported; give the constraint in global axes (CID 0)")
            nodes = self._set_nodes(rec, rec["nsid"])
            for c, name in enumerate(("dofx", "dofy", "dofz")):
                if rec.get(name, 0):
                    self.fixed[nodes, c] = 1
            for c, name in enumerate(("dofrx", "dofry", "dofrz")):
                if rec.get(name, 0):
                    self.fixed_rot[nodes, c] = 1
        curves = sorted(m.curves)
        self.curve_index = {lc: i for i, lc in enumerate(curves)}
        xs, ys = [], []
        for lc in curves:
            cx, cy = m.curves[lc].scaled()
            xs.append(cx)
            ys.append(cy)
        self.curve_ptr = np.zeros(len(curves) + 1, np.int64)
        self.curve_ptr[1:] = np.cumsum([len(a) for a in xs]) if xs else []
        self.curve_x = np.concatenate(xs) if xs else np.zeros(1)
        self.curve_y = np.concatenate(ys) if ys else np.zeros(1)

        def curve(rec, lcid):
            if lcid not in self.curve_index:
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: LCID {lcid} has no *DEFINE_CURVE; add it")
            return self.curve_index[lcid]

        motions = {k: [] for k in ("node", "dof", "vad", "curve", "sf", "birth", "death", "card")}
        self.prescribed_cards = []
        for rec in m.find("BOUNDARY_PRESCRIBED_MOTION_SET"):
            dof = rec["dof"]
            if dof not in (1, 2, 3, 5, 6, 7):
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_PRESCRIBED_MOTION_SET: DOF = {dof} is not supported; "
                                        "use 1, 2, 3 (x, y, z translation) or 5, 6, 7 (rotation about x, y, z)")
            if dof >= 5 and rec.get("vad", 0) not in (0, 1):
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_PRESCRIBED_MOTION_SET: rotations (DOF 5-7) take "
                                        "VAD 0 (angular velocity) or 1 (angular acceleration)")
            if rec.get("vad", 0) not in (0, 1, 2):
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_PRESCRIBED_MOTION_SET: VAD = {rec['vad']} is not "
                                        "supported; use 0 (velocity), 1 (acceleration) or 2 (displacement)")
            nodes = self._set_nodes(rec, rec["nsid"])
            card = len(self.prescribed_cards)
            self.prescribed_cards.append(rec)
            for nn in nodes:
                motions["node"].append(nn)
                motions["dof"].append(dof - 1)  # 0-2 translations, 4-6 rotations
                motions["vad"].append(rec.get("vad", 0))
                motions["curve"].append(curve(rec, rec["lcid"]))
                motions["sf"].append(rec.get("sf", 1.0))
                motions["birth"].append(rec.get("birth", 0.0))
                death = rec.get("death", 1e28)
                motions["death"].append(death if death > 0 else 1e28)
                motions["card"].append(card)
        ints = ("node", "dof", "vad", "curve", "card")
        all_motions = {k: np.array(v, dtype=np.int64 if k in ints else np.float64) for k, v in motions.items()}
        rot = all_motions["dof"] >= 4
        self.prescribed = {k: a[~rot] for k, a in all_motions.items()}
        self.prescribed_rotation = {k: a[rot] for k, a in all_motions.items()}
        self.prescribed_rotation["dof"] = self.prescribed_rotation["dof"] - 4
        if len(self.prescribed["node"]):
            both = self.fixed[self.prescribed["node"], self.prescribed["dof"]] != 0
            if np.any(both):
                k = int(np.argmax(both))
                raise RibworkInputError(f"node {m.node_id[self.prescribed['node'][k]]} has both an SPC and a prescribed "
                                        f"motion in dof {self.prescribed['dof'][k] + 1}; remove one")
        loads = {k: [] for k in ("node", "dof", "curve", "sf")}
        for rec in m.find("LOAD_NODE_SET"):
            dof = rec["dof"]
            if dof not in (1, 2, 3) or rec.get("cid", 0):
                raise RibworkInputError(f"{_where(rec)}*LOAD_NODE_SET: DOF = {dof} / CID = {rec.get('cid', 0)} not "
                                        "supported; use DOF 1-3 in global axes")
            for nn in self._set_nodes(rec, rec["nsid"]):
                loads["node"].append(nn)
                loads["dof"].append(dof - 1)
                loads["curve"].append(curve(rec, rec["lcid"]))
                loads["sf"].append(rec.get("sf", 1.0))
        self.nodal_load = {k: np.array(v, dtype=np.float64 if k == "sf" else np.int64) for k, v in loads.items()}

    def _element_buffers(self, prefix, conn, ncomp):
        """Per-element buffers of one element group (prefix "" hexahedra, "s" shells), allocated once."""
        ne, nen = conn.shape
        # fe: the kernels' per-element nodal forces, written only for elements that add nothing (the time loop has
        # the elements add their forces to the nodes as they go)
        fe = np.zeros((ne, nen, ncomp))
        for name, value in (("eroded", np.zeros(ne, np.int8)), ("eroded_seen", np.zeros(ne, bool)), ("fe", fe),
                            ("dte", np.full(ne, 1e30)), ("eint", np.zeros(ne)), ("ehg", np.zeros(ne)),
                            ("err", np.zeros(ne, np.int8))):
            setattr(self, prefix + name, value)

    def _assemble_rigid(self):
        """Rigid bodies (rigid parts, nodal rigid bodies), their prescribed motions, joints, walls, body loads."""
        m = self.model
        body_nodes, self.rb_ids, self.rb_fix = [], [], []
        owner = np.full(self.n, -1, np.int64)

        def add_body(nodes, body_id, fix_t=0, fix_r=0, where=""):
            nodes = np.unique(nodes)
            clash = owner[nodes] >= 0
            if np.any(clash):
                raise RibworkInputError(f"{where}node {m.node_id[nodes[clash][0]]} belongs to two rigid bodies "
                                        f"({self.rb_ids[owner[nodes[clash][0]]]} and {body_id}); merge them")
            owner[nodes] = len(body_nodes)
            body_nodes.append(nodes)
            self.rb_ids.append(int(body_id))
            self.rb_fix.append((fix_t, fix_r))

        self.rigid_part_body = {}
        extra = {}  # *CONSTRAINED_EXTRA_NODES_SET: part id -> node indices that move with that rigid part
        for rec in m.find("CONSTRAINED_EXTRA_NODES_SET"):
            part = m.parts.get(rec["pid"])
            mat = None if part is None else m.materials.get(part["mid"])
            if mat is None or mat.keyword != "MAT_RIGID":
                raise RibworkInputError(f"{_where(rec)}*CONSTRAINED_EXTRA_NODES_SET: part {rec['pid']} is not a "
                                        "*MAT_RIGID part")
            extra.setdefault(rec["pid"], []).append(self._set_nodes(rec, rec["nsid"]))
        for pid, part in m.parts.items():
            mat = m.materials.get(part["mid"])
            if mat is None or mat.keyword != "MAT_RIGID":
                continue
            nodes = [self.conn[m.solid_part == pid].ravel(), self.sconn[m.shell_part == pid].ravel()]
            nodes = np.concatenate(nodes + extra.get(pid, []))
            if not len(nodes):
                continue
            cmo = mat.get("cmo", 0.0)
            if cmo not in (0.0, 1.0):
                raise RibworkInputError(f"{_where(mat)}*MAT_RIGID {mat['mid']}: CMO = {cmo} (local constraints) is "
                                        "not supported; use CMO = 1 (global) or 0")
            fix = (int(mat.get("con1", 0)), int(mat.get("con2", 0))) if cmo == 1.0 else (0, 0)
            self.rigid_part_body[pid] = len(body_nodes)
            add_body(nodes, pid, *fix, where=_where(mat))
        self.nodal_body = {}  # *CONSTRAINED_NODAL_RIGID_BODY PID -> body index (joint stiffness PIDA/PIDB take it)
        for rec in m.find("CONSTRAINED_NODAL_RIGID_BODY"):
            if rec.get("cid", 0) or rec.get("pnode", 0):
                raise RibworkInputError(f"{_where(rec)}*CONSTRAINED_NODAL_RIGID_BODY: CID/PNODE are not supported")
            if rec["pid"] in self.rigid_part_body or rec["pid"] in self.nodal_body:
                raise RibworkInputError(f"{_where(rec)}*CONSTRAINED_NODAL_RIGID_BODY: PID {rec['pid']} is already "
                                        "the id of another rigid body; give each rigid body its own PID")
            self.nodal_body[rec["pid"]] = len(body_nodes)
            add_body(self._set_nodes(rec, rec["nsid"]), rec["pid"], where=_where(rec))
        self.rb_owner = owner
        self.rb_node_lists = body_nodes
        if len(body_nodes):
            spc_on_body = (self.fixed.any(axis=1) | self.fixed_rot.any(axis=1)) & (owner >= 0)
            if np.any(spc_on_body):
                i = int(np.argmax(spc_on_body))
                raise RibworkInputError(f"node {m.node_id[i]} of rigid body {self.rb_ids[owner[i]]} has an SPC; "
                                        "constrain the body instead (*MAT_RIGID CMO = 1, CON1, CON2)")
        # prescribed rigid motion (velocities of the centre of mass / angular velocity)
        self.rb_motions = []
        for rec in m.find("BOUNDARY_PRESCRIBED_MOTION_RIGID"):
            if rec["pid"] not in self.rigid_part_body:
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_PRESCRIBED_MOTION_RIGID: part {rec['pid']} is not "
                                        "a *MAT_RIGID part")
            if rec["dof"] not in (1, 2, 3, 5, 6, 7) or rec.get("vad", 0) != 0:
                raise RibworkInputError(f"{_where(rec)}*BOUNDARY_PRESCRIBED_MOTION_RIGID: use DOF 1-3 or 5-7 with "
                                        "VAD = 0 (velocity)")
            if rec["lcid"] not in self.curve_index:
                raise RibworkInputError(f"{_where(rec)}: LCID {rec['lcid']} has no *DEFINE_CURVE; add it")
            dof = rec["dof"] - 1 if rec["dof"] <= 3 else rec["dof"] - 2
            death = rec.get("death", 1e28)
            self.rb_motions.append((self.rigid_part_body[rec["pid"]], dof, self.curve_index[rec["lcid"]],
                                    rec.get("sf", 1.0), rec.get("birth", 0.0), death if death > 0 else 1e28))
        # the same motions as arrays for the time loop's kernel (body, dof 0-5, curve, sf, birth, death)
        motions = self.rb_motions
        self.rb_motion_body = np.array([mo[0] for mo in motions], np.int64)
        self.rb_motion_dof = np.array([mo[1] for mo in motions], np.int64)
        self.rb_motion_curve = np.array([mo[2] for mo in motions], np.int64)
        self.rb_motion_sf = np.array([mo[3] for mo in motions], float)
        self.rb_motion_birth = np.array([mo[4] for mo in motions], float)
        self.rb_motion_death = np.array([mo[5] for mo in motions], float)
        # joints: node pairs
        pairs, self.joint_cards = [], []
        for rec in m.entries:
            if rec.keyword not in ("CONSTRAINED_JOINT_SPHERICAL", "CONSTRAINED_JOINT_REVOLUTE"):
                continue
            names = ("n1", "n2") if rec.keyword.endswith("SPHERICAL") else ("n1", "n2", "n3", "n4")
            try:
                idx = m.node_index([rec[k] for k in names])
            except KeyError as exc:
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: node {exc.args[0]} is not defined") from None
            for a, b in zip(idx[0::2], idx[1::2]):
                pairs.append((a, b, len(self.joint_cards), rec.get("rps", 1.0) or 1.0, rec.get("damp", 0.0)))
            self.joint_cards.append(rec)
        self.joint_pairs = pairs
        # rigid walls
        walls, self.wall_cards = [], []
        for rec in m.entries:
            if not rec.keyword.startswith("RIGIDWALL_PLANAR"):
                continue
            if (rec.get("fric", 0.0) != 0.0 or rec.get("offset", 0.0) != 0.0 or rec.get("boxid", 0)
                    or rec.get("birth", 0.0) != 0.0 or rec.get("death", 1e20) < 1e20 or rec.get("wvel", 0.0) != 0.0
                    or ("FORCES" in rec.keyword and (rec.get("soft", 0) or rec.get("ssid", 0)))):
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: FRIC, OFFSET, BOXID, BIRTH, DEATH, WVEL and the "
                                        "_FORCES segment fields must be left at their defaults (a frictionless wall "
                                        "through XT, YT, ZT, active for the whole run)")
            head = np.array([rec["xh"], rec["yh"], rec["zh"]], float)
            tail = np.array([rec["xt"], rec["yt"], rec["zt"]], float)
            if not np.linalg.norm(head - tail) > 0:
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: the head point equals the tail point; give "
                                        "XH, YH, ZH on the side the nodes are on")
            nodes = np.arange(self.n) if not rec.get("nsid", 0) else self._set_nodes(rec, rec["nsid"])
            if rec.get("nsidex", 0):
                nodes = np.setdiff1d(nodes, self._set_nodes(rec, rec["nsidex"]))
            nodes = nodes[owner[nodes] < 0]  # rigid-body nodes are not stonewalled
            moving = "MOVING" in rec.keyword
            walls.append((nodes, tail, (head - tail) / np.linalg.norm(head - tail),
                          rec.get("v0", 0.0) if moving else 0.0, rec.get("mass", 0.0) if moving else 0.0))
            self.wall_cards.append(rec)
        self.wall_ptr = np.zeros(len(walls) + 1, np.int64)
        self.wall_ptr[1:] = np.cumsum([len(w[0]) for w in walls]) if walls else []
        self.wall_nodes = np.concatenate([w[0] for w in walls]).astype(np.int64) if walls else np.zeros(0, np.int64)
        self.wall_point = np.array([w[1] for w in walls], float).reshape(-1, 3)
        self.wall_normal = np.array([w[2] for w in walls], float).reshape(-1, 3)
        self.wall_velocity = np.array([w[3] for w in walls], float)
        self.wall_mass = np.array([w[4] for w in walls], float)
        self.wall_force = np.zeros((len(walls), 3))
        # body loads (gravity): acceleration = SF * curve(t) in mm/ms^2
        body_loads = []
        for rec in m.entries:
            if rec.keyword.startswith("LOAD_BODY_"):
                if rec.get("cid", 0) or rec.get("lciddr", 0):
                    raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: CID and LCIDDR are not supported")
                if rec["lcid"] not in self.curve_index:
                    raise RibworkInputError(f"{_where(rec)}: LCID {rec['lcid']} has no *DEFINE_CURVE; add it")
                body_loads.append(("XYZ".index(rec.keyword[-1]), self.curve_index[rec["lcid"]], rec.get("sf", 1.0)))
        self.body_load_dof = np.array([b[0] for b in body_loads], np.int64)
        self.body_load_curve = np.array([b[1] for b in body_loads], np.int64)
        self.body_load_sf = np.array([b[2] for b in body_loads], float)
        self._assemble_contacts()
        self._assemble_joint_stiffness()

    def _assemble_joint_stiffness(self):
        """*CONSTRAINED_JOINT_STIFFNESS_GENERALIZED between two rigid bodies (*MAT_RIGID parts or nodal rigid bodies
        by their PID), in the local systems CIDA/CIDB (global axes for 0) carried by the bodies, with moment-rotation
        curves LCIDPH/LCIDT/LCIDPS (linear ESPH/EST/ESPS where no curve is given)."""
        rows = []
        self.js_cards = []
        systems = coordinate_systems(self.model)
        for rec in self.model.find("CONSTRAINED_JOINT_STIFFNESS_GENERALIZED"):
            where = f"{_where(rec)}*CONSTRAINED_JOINT_STIFFNESS_GENERALIZED {rec['jsid']}"
            bodies = []
            for side in ("pida", "pidb"):
                pid = rec[side]
                body = self.rigid_part_body.get(pid, self.nodal_body.get(pid))
                if body is None:
                    raise RibworkInputError(f"{where}: {side.upper()} {pid} is neither a *MAT_RIGID part nor a "
                                            "*CONSTRAINED_NODAL_RIGID_BODY PID; give a rigid body's id")
                bodies.append(body)
            if bodies[0] == bodies[1]:
                raise RibworkInputError(f"{where}: PIDA and PIDB are the same rigid body; give two bodies")
            axes = []
            for side in ("cida", "cidb"):
                cid = rec.get(side, 0)
                if cid and cid not in systems:
                    raise RibworkInputError(f"{where}: {side.upper()} {cid} has no *DEFINE_COORDINATE_NODES, _VECTOR "
                                            "or _SYSTEM; add it (or 0 for the global axes)")
                axes.append(systems[cid][1] if cid else np.eye(3))
            unsupported = [k for k in ("dlcidph", "dlcidt", "dlcidps") if rec.get(k, 0)]
            unsupported += [k for k in ("fmph", "fmt", "fmps") if rec.get(k, 0.0)]
            unsupported += [k for k in ("nsabph", "nsabt", "nsabps") if rec.get(k, -1e20) > -1e19]
            unsupported += [k for k in ("psabph", "psabt", "psabps") if rec.get(k, 1e20) < 1e19]
            if unsupported:
                raise RibworkInputError(f"{where}: fields {', '.join(f.upper() for f in unsupported)} are not "
                                        "supported (elastic moments only: no damping curves, friction or stops); "
                                        "leave them blank")
            curves, ks = [], []
            for lc, es in (("lcidph", "esph"), ("lcidt", "est"), ("lcidps", "esps")):
                lcid = rec.get(lc, 0)
                if lcid and lcid not in self.curve_index:
                    raise RibworkInputError(f"{where}: {lc.upper()} {lcid} has no *DEFINE_CURVE; add it")
                curves.append(self.curve_index[lcid] if lcid else -1)
                ks.append(rec.get(es, 0.0))
            rows.append((bodies[0], bodies[1], curves, ks, axes[0], axes[1]))
            self.js_cards.append(rec)
        self.js_a = np.array([r[0] for r in rows], np.int64)
        self.js_b = np.array([r[1] for r in rows], np.int64)
        self.js_curve = np.array([r[2] for r in rows], np.int64).reshape(-1, 3)
        self.js_k = np.array([r[3] for r in rows], float).reshape(-1, 3)
        self.js_ca = np.array([r[4] for r in rows], float).reshape(-1, 3, 3)
        self.js_cb = np.array([r[5] for r in rows], float).reshape(-1, 3, 3)
        self.js_angle = np.zeros((len(rows), 3))
        self.js_moment = np.zeros((len(rows), 3))
        self.js_lock = np.zeros(len(rows), np.int8)
        self.js_work = np.zeros((4, 3, 3))
        self.js_energy = 0.0

    def _contact_parts(self, rec, sid, styp, side):
        m = self.model
        if styp == 3:
            return [sid]
        if styp == 2:
            if sid not in m.part_sets:
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: {side} part set {sid} has no *SET_PART_LIST")
            return [int(p) for p in m.part_sets[sid]]
        raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: {side} type {styp} is not supported; use 2 (part set)"
                                " or 3 (part)" + (", 4 (node set) or 5 (all)" if side == "slave" else ""))

    def _assemble_contacts(self):
        """Penalty contacts: slave nodes of deformable parts against the surface of a rigid loader."""
        m = self.model
        self.contacts = []
        for rec in m.entries:
            if not rec.keyword.startswith("CONTACT_") or rec.keyword == "CONTACT_TIED_NODES_TO_SURFACE":
                continue
            if rec.get("fs", 0.0) != 0.0 or rec.get("fd", 0.0) != 0.0:
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: friction (FS, FD) is not supported; set 0")
            master_parts = self._contact_parts(rec, rec["msid"], rec.get("mstyp", 0) or 3, "master")
            segs = []
            for pid in master_parts:
                if pid not in self.rigid_part_body:
                    raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: master part {pid} is not a *MAT_RIGID "
                                            "part; ribwork's contact takes a rigid loader as master")
                segs.append(self.sconn[m.shell_part == pid])
                segs.append(exterior_faces(self.conn[m.solid_part == pid]))
            segs = np.concatenate(segs).astype(np.int64)
            sstyp = rec.get("sstyp", 0) or 3
            if sstyp == 4:
                slaves = self._set_nodes(rec, rec["ssid"])
            elif sstyp == 5:
                slaves = np.arange(self.n)
            else:
                parts = self._contact_parts(rec, rec["ssid"], sstyp, "slave")
                slaves = np.unique(np.concatenate([self.conn[np.isin(m.solid_part, parts)].ravel(),
                                                   self.sconn[np.isin(m.shell_part, parts)].ravel()]))
            # the loader's own nodes are not slaves; a node of another rigid body is (a rigid indenter pushed by
            # the loader: the contact force on it joins that body's resultant)
            master_bodies = [self.rigid_part_body[pid] for pid in master_parts]
            slaves = slaves[~np.isin(self.rb_owner[slaves], master_bodies)].astype(np.int64)
            diag = np.linalg.norm(self.x0[segs[:, 2]] - self.x0[segs[:, 0]], axis=1) if len(segs) else np.zeros(1)
            if not len(segs):
                raise RibworkInputError(f"{_where(rec)}*{rec.keyword}: the master parts have no shells or solid "
                                        "faces to contact")
            self.contacts.append({"record": rec, "segs": segs, "slaves": slaves, "margin": 0.5 * float(diag.max()),
                                  "grid": bucket_workspace(self.x0, segs, 0.5 * float(diag.max())),
                                  "sfs": rec.get("sfs", 1.0) or 1.0, "gap": np.zeros(len(slaves)),
                                  "force": np.zeros(3), "energy": 0.0})

    def _allocate(self):
        ne = self.conn.shape[0]
        n = self.n
        ns = self.sconn.shape[0]
        self.ssig = np.zeros((ns, MAX_NIP, 6))
        self.sback = np.zeros((ns, MAX_NIP, 6))
        self.sepsp = np.zeros((ns, MAX_NIP, 2))  # effective plastic strain, filtered strain rate
        self.shgq = np.zeros((ns, 5))
        self._element_buffers("s", self.sconn, 6)
        self.mom = np.zeros((n, 3))
        self.s_nodal = np.zeros((n, 6))  # the shells' nodal forces and moments as added up on one thread (zero between)
        self.mext = np.zeros((n, 3))
        self.alpha = np.zeros((n, 3))
        self.oprev = np.zeros((n, 3))
        self.reaction_rot = np.zeros(len(self.prescribed_rotation["node"]))
        self.ss_loc = np.zeros((N_CHUNKS, 4, 8))
        self.ss_frame = np.zeros((N_CHUNKS, 3, 3))
        self.ss_b = np.zeros((N_CHUNKS, 2, 4))
        self.ss_work = np.zeros((N_CHUNKS, 13))
        self.ss_d = np.zeros((N_CHUNKS, 6))
        self.sig = np.zeros((ne, 6))
        self.back = np.zeros((ne, 6))
        self.epsp = np.zeros((ne, 2))  # effective plastic strain, filtered strain rate
        self.hgq = np.zeros((ne, 4, 3))
        self._element_buffers("", self.conn, 3)
        self.evol = np.zeros(ne)
        self.fint = np.zeros((n, 3))
        self._split_layouts = {}  # the threads' scatter layouts by thread count (ribwork.solver.integrate.split_scatter)
        self.fext = np.zeros((n, 3))
        self.acc = np.zeros((n, 3))
        self.vprev = np.zeros((n, 3))
        self.reaction = np.zeros(len(self.prescribed["node"]))
        self.s_x = np.zeros((N_CHUNKS, 8, 3))
        self.s_v = np.zeros((N_CHUNKS, 8, 3))
        self.s_b = np.zeros((N_CHUNKS, 3, 8))
        self.s_g = np.zeros((N_CHUNKS, 4, 8))
        self.s_d = np.zeros((N_CHUNKS, 6))
        self.s_w = np.zeros((N_CHUNKS, 3))
        self.s_h = np.zeros((N_CHUNKS, 4, 3))
        self.time = 0.0
        self.cycle = 0
        self.kinetic = 0.0
        self.external_work = 0.0
        self.damping_energy = 0.0  # dissipated by *DAMPING_GLOBAL (J); also subtracted from external_work
        # per-node damping coefficient: deformable nodes get VALDMP, rigid-body nodes 0 (they move with their body)
        self.damp = np.where(self.rb_owner < 0, self.damping, 0.0).astype(np.float64)
        self.eroded_internal = 0.0
        self.added_mass = 0.0

    def _mass_scale_setup(self):
        """Per-element masses (rho0 V0, normalised by the current density) and lumping shares for DT2MS < 0."""
        ne, ns = self.conn.shape[0], self.sconn.shape[0]
        self.ms_hex = (self.hex_vol0.copy(), np.full((ne, 8), 0.125), np.zeros(ne))
        if ns:
            tri = self.sconn[:, 2] == self.sconn[:, 3]
            share = np.where(tri[:, None], np.array([1 / 3, 1 / 3, 1 / 3, 0.0]), 0.25) * self.shell_node_t
            share = share / share.sum(axis=1, keepdims=True)
            vol = self.s_area0 * self.s_thk
            alpha = np.maximum(self.s_thk ** 2 / 12.0, self.s_area0 / 8.0)
        else:
            share, vol, alpha = np.zeros((0, 4)), np.zeros(0), np.zeros(0)
        self.ms_shell = (vol, share, alpha)

    def _setup_rigid(self, dt0):
        """Rigid-body mass properties and joint stiffnesses (needs the nodal masses and the first step)."""
        n_b = len(self.rb_node_lists)
        self.rb_mass, self.rb_xc, self.rb_inertia0, self.rb_r0 = rigid_body_properties(
            self.x0, self.mass, self.rot_inertia, self.rb_node_lists)
        if n_b and np.any(~(self.rb_mass > 0)):
            b = int(np.argmax(~(self.rb_mass > 0)))
            raise RibworkInputError(f"rigid body {self.rb_ids[b]} has no mass: none of its nodes belongs to an "
                                    "element; add its elements or give the body's nodes to another body")
        self.rb_ptr = np.zeros(n_b + 1, np.int64)
        self.rb_ptr[1:] = np.cumsum([len(b) for b in self.rb_node_lists]) if n_b else []
        self.rb_nodes = (np.concatenate(self.rb_node_lists) if n_b else np.zeros(0, np.int64)).astype(np.int64)
        self.rb_xc0 = self.rb_xc.copy()
        self.rb_vc = np.zeros((n_b, 3))
        self.rb_w = np.zeros((n_b, 3))
        self.rb_l = np.zeros((n_b, 3))
        # initial motion from the nodes' velocities: the centre's velocity is their mass-weighted mean, the angular
        # momentum about the centre sum m r x (v - v_c) + J omega (the rigid part of a given velocity field)
        for b, nodes in enumerate(self.rb_node_lists):
            mi = self.mass[nodes, None]
            self.rb_vc[b] = (mi * self.v[nodes]).sum(0) / self.rb_mass[b]
            r = self.x0[nodes] - self.rb_xc[b]
            self.rb_l[b] = (mi * np.cross(r, self.v[nodes] - self.rb_vc[b])).sum(0) + (
                self.rot_inertia[nodes, None] * self.omega[nodes]).sum(0)
            self.rb_w[b] = np.linalg.solve(self.rb_inertia0[b], self.rb_l[b])
        self.rb_rot = np.tile(np.eye(3), (n_b, 1, 1))
        self.rb_force = np.zeros((n_b, 6))
        self.rb_mext = np.zeros((n_b, 3))
        self.rb_fix_t = np.zeros((n_b, 3), np.int8)
        self.rb_fix_r = np.zeros((n_b, 3), np.int8)
        for b, (ct, cr) in enumerate(self.rb_fix):
            for c in _TC_DOFS.get(ct, ()):
                self.rb_fix_t[b, c] = 1
            for c in _TC_DOFS.get(cr, ()):
                self.rb_fix_r[b, c] = 1
        self.rb_pv = np.zeros((n_b, 6))
        self.rb_pv_on = np.zeros((n_b, 6), np.int8)
        # joints: k = RPS * 0.1 * (stability limit of two masses), 1/m = 0 for a fully fixed body; a rigid body's node
        # at r from its centre moves under a force like a mass of at least 1 / (1/M + |r|^2 / I_min) (its rotation
        # adds the lever), the bound that keeps a joint far from the centre stable
        inv_m = np.where(self.mass > 0, 1.0 / np.where(self.mass > 0, self.mass, 1.0), 0.0)
        for b in range(n_b):
            nodes = self.rb_node_lists[b]
            fixed = np.all(self.rb_fix_t[b] != 0) and np.all(self.rb_fix_r[b] != 0)
            lever = ((self.x0[nodes] - self.rb_xc[b]) ** 2).sum(axis=1) / np.linalg.eigvalsh(self.rb_inertia0[b])[0]
            inv_m[nodes] = 0.0 if fixed else 1.0 / self.rb_mass[b] + lever
        node_a = np.array([p[0] for p in self.joint_pairs], np.int64)
        node_b = np.array([p[1] for p in self.joint_pairs], np.int64)
        rps = np.array([p[3] for p in self.joint_pairs], float)
        damp = np.array([p[4] for p in self.joint_pairs], float)
        inv = inv_m[node_a] + inv_m[node_b] if len(node_a) else np.zeros(0)
        # a joint between two fully fixed bodies carries nothing (e.g. adjacent vertebrae held by CMO): it stays
        # inactive (k = 0) instead of getting an infinite stiffness
        self.joint_stiffness = np.where(inv > 0, rps * 0.1 * 4.0 / (dt0 ** 2 * np.where(inv > 0, inv, 1.0)), 0.0)
        self.joint_damping = damp * 2.0 * np.sqrt(self.joint_stiffness / np.where(inv > 0, inv, 1.0))
        self.joint_node_a, self.joint_node_b = node_a, node_b
        self.joint_card = np.array([p[2] for p in self.joint_pairs], np.int64)
        self.joint_force = np.zeros((len(node_a), 3))
        self.joint_energy = 0.0
        self.wall_lost = 0.0

    def _contact_stiffness(self, dt0):
        """k = SFS * 0.1 * m / dt0^2 per slave node (the soft-constraint form, LS-DYNA SOFT = 1 style): it scales
        with the node's mass, i.e. its tributary volume, so a uniform pressure loads the surface uniformly, and a
        node on its contact spring alone stays well inside the stability limit (omega dt = 0.32 < 2)."""
        for c in self.contacts:
            c["k"] = c["sfs"] * 0.1 * self.mass[c["slaves"]] / dt0 ** 2
