"""The explicit time loop: central-difference steps of an :class:`~ribwork.solver.assembly.AssembledModel`.

The Python loop advances time steps only; every loop over nodes or elements is a numba kernel working on the
buffers the assembly allocated (no allocation per step, apart from the rows buffered at output times).
"""
from __future__ import annotations

import math
import os
import time as _time
import types
from pathlib import Path

import numba
import numpy as np

from ribwork.errors import RibworkInputError, SimulationError
from ribwork.solver import integrate as ig
from ribwork.solver.assembly import N_CHUNKS, AssembledModel, _where
from ribwork.solver.contact import contact_forces
from ribwork.solver.d3plot import D3plotStates
from ribwork.solver.elements.hex8 import ERR_NEGATIVE_VOLUME, hex8_forces
from ribwork.solver.elements.shell_bt import shell_bt_forces
from ribwork.solver.history import OutputHistory
from ribwork.solver.loads import body_loads, rigid_walls
from ribwork.solver.output import Results
from ribwork.solver.rigid import joint_forces, joint_stiffness_moments, rigid_step
from ribwork.solver.tied import tie_forces, tie_mass, tie_velocities

PARALLEL_MIN_ELEMENTS = 4000  # below this, serial kernels (thread wake-up costs more than it saves)
_ELEMENT_KERNELS = ("hex8_forces", "shell_bt_forces")
_PARALLEL = {"hex8_forces": hex8_forces, "shell_bt_forces": shell_bt_forces, "add_split": ig.add_split,
             "add_shell_nodal": ig.add_shell_nodal,
             "update_velocity": ig.update_velocity,
             "kinetic_and_work": ig.kinetic_and_work, "move_nodes": ig.move_nodes,
             "nodal_loads": ig.nodal_loads}
_SERIAL: dict = {}


def kernels(parallel: bool, parallel_elements: bool | None = None) -> types.SimpleNamespace:
    """The time-loop kernels, multi-threaded or their serial twins (compiled on first use); ``parallel_elements``
    (default: as ``parallel``) chooses for the element kernels alone."""
    parallel_elements = parallel if parallel_elements is None else parallel_elements
    if not (parallel and parallel_elements) and not _SERIAL:
        _SERIAL.update({k: ig.serial_twin(v) for k, v in _PARALLEL.items()})
    chosen = {k: _PARALLEL[k] if (parallel_elements if k in _ELEMENT_KERNELS else parallel) else _SERIAL[k]
              for k in _PARALLEL}
    return types.SimpleNamespace(parallel_elements=parallel_elements, **chosen)


def kernels_for(n_elements: int) -> types.SimpleNamespace:
    """The kernels for a model of ``n_elements`` elements on numba's current thread count.

    The parallel builds from PARALLEL_MIN_ELEMENTS elements on (numba's parfor lowering lets LLVM optimise them
    better, so they are also the faster ones on a single thread for large models); on a single thread the element
    kernels' parallel builds at any size, since one thread wakes no other and they run 5-45 % faster than their
    serial twins there (measured with MAT_003 and elastic models of 100-3,000 elements). Every element writes only
    its own outputs, so both builds give the same bits; the nodal kernels, which sum energies, keep the size rule."""
    parallel = n_elements >= PARALLEL_MIN_ELEMENTS
    return kernels(parallel, parallel or numba.get_num_threads() == 1)


def mass_scale_factor(dte: np.ndarray, target: float) -> np.ndarray:
    """Factor on the density of elements whose step ``dte`` is below ``target`` (DT2MS) that brings it to
    ``target``: the step scales as 1 / sqrt(density)."""
    return (target / dte) ** 2


class Simulation(AssembledModel, OutputHistory):
    """One explicit analysis of ``model``: arrays, state and the time loop.

    Attributes of interest after :meth:`run`: ``x`` (n_nodes, 3) current coordinates (mm),
    ``v`` velocities (mm/ms), ``sig`` (n_solids, 6) stress (GPa), ``epsp`` effective plastic strain,
    ``eroded`` flags, ``time`` (ms), ``cycle``, ``results`` (the buffered output rows).
    """

    def run(self, out_dir=None, progress: bool | None = None, end_time: float | None = None,
            vtu: bool = True) -> dict:
        """Run to ``end_time`` (ms; default the deck's ENDTIM) and write results to ``out_dir`` (if given).

        ``vtu=False`` skips the VTU snapshots (d3plot interval) but writes every CSV. Returns a summary (cycles,
        time, energy balance error, wall time, element-cycles per second).
        Raises :class:`~ribwork.errors.SimulationError` for a negative volume, NaN or runaway energy;
        results up to that point are written before the error propagates (also on Ctrl-C).
        """
        if self.threads is not None:
            numba.set_num_threads(max(1, min(self.threads, numba.config.NUMBA_NUM_THREADS)))
        n_el = self.conn.shape[0] + self.sconn.shape[0]
        self.k = kernels_for(n_el)
        end_time = self.end_time if end_time is None else end_time
        self._end_time = end_time
        self._vtu = vtu
        res = Results(out_dir) if out_dir is not None else None
        self.results = res
        # *DATABASE_BINARY_D3PLOT: the snapshot states also go to a d3plot (ribwork.solver.d3plot)
        self._d3plot = D3plotStates(self) if (res is not None and vtu and self.dt_d3plot > 0) else None
        if progress is None:
            progress = bool(os.environ.get("RIBWORK_PROGRESS", "")) or (os.isatty(2) and out_dir is not None)
        wall0 = _time.perf_counter()
        self._lump_masses()
        self.kinetic = 0.5 * float(np.sum(self.mass[:, None] * self.v ** 2)
                                   + np.sum(self.rot_inertia[:, None] * self.omega ** 2))
        e0 = self.kinetic
        self.energy_error = 0.0
        self._balance_warned = False
        self._check_elements()
        dt0 = dt_new = self._first_step()
        self._setup_rigid(dt0)
        self._contact_stiffness(dt0)
        self._ready = True
        self._forces(0.0)  # again, now with body loads and joints
        dt_prev = 0.0
        next_gl = next_no = next_bn = next_d3 = 0.0
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=end_time, unit="ms", desc="ribwork solve", dynamic_ncols=True,
                       bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} ms [{elapsed}<{remaining}{postfix}]")
        if res is not None:
            res.log(f"model: {self.n} nodes, {self.conn.shape[0]} hexahedra, {self.sconn.shape[0]} shells, "
                    f"{len(self.model.parts)} parts; "
                    f"end time {end_time} ms, TSSFAC {self.tssfac}, initial dt {dt0:.4g} ms, "
                    f"added mass {self.added_mass:.4g} kg, threads {numba.get_num_threads()}")
            for line in self.tie_report:
                res.log(f"tie: {line}")
        status = "normal termination"
        try:
            while True:
                dt_avg = 0.5 * (dt_prev + dt_new)
                dissipated = self.k.update_velocity(self.v, self.vprev, self.acc, self.fint, self.fext,
                                                    self.inv_mass, self.fixed, dt_avg, self.damp)
                has_rot = self.sconn.shape[0] > 0
                if has_rot:
                    dissipated += self.k.update_velocity(self.omega, self.oprev, self.alpha, self.mom, self.mext,
                                                         self.inv_rot, self.fixed_rot, dt_avg, self.damp)
                # the damping forces' (negative) work counts as external work, like the stonewall's; split at t_n
                # like the other work terms (half before the outputs at t_n, half after)
                if dissipated != 0.0:
                    self.damping_energy += 0.5 * dissipated
                    self.external_work -= 0.5 * dissipated
                t_mid = self.time + 0.5 * dt_new
                bc_before, bc_after = ig.apply_prescribed(self.v, self.vprev, self.x, self.x0, self.mass, t_mid,
                                              self.time + dt_new, dt_new, dt_prev, self.prescribed["node"], self.prescribed["dof"],
                                              self.prescribed["vad"], self.prescribed["curve"], self.prescribed["sf"], self.prescribed["birth"],
                                              self.prescribed["death"], self.curve_ptr, self.curve_x, self.curve_y,
                                              self.reaction)
                if len(self.rb_mass):
                    self._rigid_motion(t_mid)
                    if len(self.js_a):
                        # moments from the orientation at t_n; the laws' potential counts as internal energy
                        self.js_energy = joint_stiffness_moments(self.rb_rot, self.rb_w, self.js_a, self.js_b, self.js_ca,
                                                        self.js_cb, self.js_curve, self.js_k, self.curve_ptr,
                                                        self.curve_x, self.curve_y, self.rb_mext, self.js_angle,
                                                        self.js_moment, self.js_lock, self.js_work)
                        if self.js_lock.any():
                            self._joint_locked()
                    self.external_work += rigid_step(self.x, self.v, self.omega, self.fint, self.fext, self.mom, self.rb_ptr, self.rb_nodes,
                               self.rb_r0, self.rb_mass, self.rb_inertia0, self.rb_xc, self.rb_vc, self.rb_rot,
                               self.rb_l, self.rb_w, self.rb_force, self.rb_fix_t, self.rb_fix_r, self.rb_pv,
                               self.rb_pv_on, self.rb_mext, dt_avg, dt_new)
                if len(self.wall_mass):
                    lost = rigid_walls(self.x, self.v, self.mass, dt_new, dt_avg, self.wall_ptr, self.wall_nodes,
                                       self.wall_point, self.wall_normal, self.wall_velocity, self.wall_mass, self.wall_force)
                    self.wall_lost += lost
                    self.external_work -= lost  # the stonewall's (negative) work on the nodes it stops
                if self.n_tied:
                    tie_velocities(self.v, self.acc, self.tie_slave, self.tie_master, self.tie_w)
                ke, w_before, w_after = self.k.kinetic_and_work(self.v, self.vprev, self.mass, self.fext, dt_prev,
                                                            dt_new)
                if has_rot:
                    rb, ra = ig.apply_prescribed(self.omega, self.oprev, self.omega, self.omega, self.rot_inertia,
                                                 t_mid, self.time + dt_new, dt_new, dt_prev, self.prescribed_rotation["node"],
                                                 self.prescribed_rotation["dof"], self.prescribed_rotation["vad"], self.prescribed_rotation["curve"], self.prescribed_rotation["sf"],
                                                 self.prescribed_rotation["birth"], self.prescribed_rotation["death"], self.curve_ptr, self.curve_x,
                                                 self.curve_y, self.reaction_rot)
                    ke_r, _wb, _wa = self.k.kinetic_and_work(self.omega, self.oprev, self.rot_inertia, self.mext,
                                                         dt_prev, dt_new)
                    ke += ke_r
                    bc_before += rb
                    bc_after += ra
                self.external_work += w_before + bc_before
                if self.cycle > 0:
                    self.kinetic = ke
                # --- outputs at time n (x^n, KE at n, v^n = v^(n-1/2) + a^n dt^(n-1/2) / 2)
                self._dt_prev = dt_prev
                if res is not None:
                    next_gl, next_no, next_bn, next_d3 = self._outputs(res, dt_new, e0, next_gl, next_no,
                                                                       next_bn, next_d3)
                if not math.isfinite(ke):
                    raise SimulationError(f"kinetic energy is not finite at t = {self.time:.6g} ms, cycle "
                                          f"{self.cycle}: the run went unstable, fastest at {self._culprit()} "
                                          "(check TSSFAC <= 0.9, material constants and units mm-ms-kg-GPa)")
                if self.time >= end_time * (1.0 - 1e-12) or (self.end_cycle and self.cycle >= self.end_cycle):
                    break
                self.k.move_nodes(self.x, self.v, dt_new)
                self.external_work += w_after + bc_after
                if dissipated != 0.0:
                    self.damping_energy += 0.5 * dissipated
                    self.external_work -= 0.5 * dissipated
                self.time += dt_new
                self.cycle += 1
                self._forces(dt_new)
                self._check_elements()
                self._erosion(res)
                dt_prev = dt_new
                if self.dt2ms != 0.0:
                    self._mass_scale_cycle()
                    if self.n_tied:
                        tie_mass(self.mass, self.inv_mass, self.tie_slave, self.tie_master, self.tie_w)
                dt_new = min(self.tssfac * self._min_step(), self.dt_cap)
                if self.dtmin_factor > 0.0 and dt_new < self.dtmin_factor * dt0:
                    raise SimulationError(f"time step {dt_new:.3g} ms fell below DTMIN x initial step at t = "
                                          f"{self.time:.6g} ms; an element is collapsing (see the smallest-step "
                                          "element)")
                if self.time + dt_new > end_time:
                    dt_new = max(end_time - self.time, 1e-12 * dt_new)
                if bar is not None and self.cycle % 200 == 0:
                    bar.n = min(self.time, end_time)
                    bar.set_postfix_str(f"dt {dt_new:.3g} ms, eroded {self.n_eroded()}", refresh=False)
                    bar.refresh()
        except KeyboardInterrupt:
            status = f"interrupted by the user at t = {self.time:.6g} ms (cycle {self.cycle})"
            raise
        except SimulationError as exc:
            status = f"error termination: {exc}"
            raise
        finally:
            wall = _time.perf_counter() - wall0
            if bar is not None:
                bar.n = min(self.time, end_time)
                bar.refresh()
                bar.close()
            self.summary = {"cycles": self.cycle, "time": self.time, "energy_error": self.energy_error,
                            "damping_energy": self.damping_energy,
                            "wall_seconds": wall, "status": status,
                            "element_cycles_per_second": (self.conn.shape[0] + self.sconn.shape[0])
                            * max(self.cycle, 1) / max(wall, 1e-12)}
            if res is not None:
                self._final_outputs(res, dt_new, e0)
                res.log(f"{status}; {self.cycle} cycles, t = {self.time:.6g} ms, wall {wall:.3g} s, "
                        f"energy balance error {100 * self.energy_error:.3g} %")
                if self._d3plot is not None:
                    self._d3plot.write(res.out_dir, res.log)
                res.write()
        return self.summary

    def _lump_masses(self):
        """Nodal masses and rotary inertias (and their inverses) from the first force evaluation: elements whose
        step is below |DT2MS| get their density raised first; the mass that adds is reported as added mass."""
        shell_mass0, _ = self._shell_masses()
        self._ready = False
        self._forces(0.0)
        self._mass_scaling()
        mass_e_scaled = self.e_rho * self.hex_vol0
        self.mass, self.rot_inertia = self._shell_masses()
        self.added_mass = float(mass_e_scaled.sum() - self.hex_mass0.sum() + self.mass.sum() - shell_mass0.sum())
        np.add.at(self.mass, self.conn.ravel(), np.repeat(mass_e_scaled / 8.0, 8))
        self.inv_rot = np.where(self.rot_inertia > 0, 1.0 / np.where(self.rot_inertia > 0, self.rot_inertia, 1.0), 0.0)
        # a node of no element is accepted on a rigid body (joint nodes added by *CONSTRAINED_EXTRA_NODES_SET or a
        # nodal rigid body's set): it moves with the body, whose mass comes from its other nodes
        massless = (self.mass <= 0.0) & (self.rb_owner < 0)
        if np.any(massless):
            i = int(np.argmax(massless))
            raise RibworkInputError(f"node {self.model.node_id[i]} has no mass (belongs to no element); remove it "
                                    "or attach it to an element")
        self.inv_mass = np.where(self.mass > 0.0, 1.0 / np.where(self.mass > 0.0, self.mass, 1.0), 0.0)
        if self.n_tied:
            tie_mass(self.mass, self.inv_mass, self.tie_slave, self.tie_master, self.tie_w)
        self._mass_scale_setup()

    def _first_step(self) -> float:
        """The first time step (ms): TSSFAC times the smallest element step, at most DTINIT; a model of rigid
        bodies alone keeps DTINIT throughout (``dt_cap``)."""
        dt_new = self.tssfac * self._min_step()
        if self.dtinit > 0.0:
            dt_new = min(dt_new, self.dtinit)
        self.dt_cap = math.inf
        if self._min_step() > 1e29:
            if self.dtinit <= 0.0:
                raise RibworkInputError("the model has no deformable element to set the time step; give DTINIT on "
                                        "*CONTROL_TIMESTEP (ms)")
            self.dt_cap = self.dtinit  # rigid bodies only: the step stays at DTINIT
        return dt_new

    def _forces(self, dt):
        k = self.k
        split = self._split_scatter()
        n_chunks = N_CHUNKS if split.groups == 1 else split.groups
        hex_args = (self.x, self.v, self.conn, self.emat, self.mat_kind, self.mat_p, self.e_rho, self.e_c, self.e_ihq,
                    self.e_qh, self.q1, self.q2, dt, self.sig, self.back, self.epsp, self.hgq, self.eroded, self.fe,
                    self.dte, self.eint, self.ehg, self.evol, self.err, n_chunks, self.s_x, self.s_v, self.s_b,
                    self.s_g, self.s_d, self.s_w, self.s_h, self.fint)
        shell_args = (self.x, self.v, self.omega, self.sconn, self.s_emat, self.mat_kind, self.mat_p, self.s_rho,
                      self.s_c, self.s_thk, self.s_nip, self.s_sec, self.sec_z, self.sec_w, self.s_shrf, self.s_qh, dt,
                      self.ssig, self.sback, self.sepsp, self.shgq, self.seroded, self.sfe, self.sdte, self.seint,
                      self.sehg, self.serr, n_chunks, self.ss_loc, self.ss_frame, self.ss_b, self.ss_work, self.ss_d,
                      self.s_nodal)
        # the elements add their forces to the nodes as they go, in the order a gather over the node->element
        # incidence would sum them (element by element, local node by local node); on more threads each thread
        # takes one range of elements and buffers what it adds to nodes an earlier range also touches
        # (ribwork.solver.integrate.split_scatter), so the sums are the same bits on any thread count. The
        # shells' sums are kept apart and added to the hexahedra's once.
        self.fint.fill(0.0)
        if self.conn.shape[0]:
            k.hex8_forces(*hex_args, split.hex.slot, split.hex_buf)
            if split.groups > 1:
                k.add_split(split.hex_buf, split.hex.node, split.hex.ptr, self.fint)
        if self.sconn.shape[0]:
            k.shell_bt_forces(*shell_args, split.shell.slot, split.shell_buf)
            if split.groups > 1:
                k.add_split(split.shell_buf, split.shell.node, split.shell.ptr, self.s_nodal)
            k.add_shell_nodal(self.s_nodal, self.fint, self.mom)
        # only *LOAD_NODE_SET and body loads write fext: without body loads only the loaded entries need clearing
        k.nodal_loads(self.fext, self.time, self.nodal_load["node"], self.nodal_load["dof"], self.nodal_load["curve"], self.nodal_load["sf"],
                      self.curve_ptr, self.curve_x, self.curve_y, len(self.body_load_dof) > 0 or self.n_tied > 0)
        if len(self.body_load_dof) and self._ready:
            body_loads(self.fext, self.mass, self.time, self.body_load_dof, self.body_load_curve, self.body_load_sf, self.curve_ptr,
                       self.curve_x, self.curve_y)
        if len(self.joint_pairs) and self._ready:
            # joint penalty forces are internal to the model: added to fint, their spring energy to internal
            self.joint_energy = joint_forces(self.x, self.v, self.fint, self.joint_node_a, self.joint_node_b, self.joint_stiffness, self.joint_damping,
                                             self.joint_force)
        if self.contacts and self._ready:
            self._contact()
        if self.n_tied:
            tie_forces(self.fint, self.tie_slave, self.tie_master, self.tie_w)
            tie_forces(self.fext, self.tie_slave, self.tie_master, self.tie_w)

    def _split_scatter(self):
        """The scatter's layout for the element kernels' thread count, built once per thread count; with one group
        (one thread, or the serial builds of a small model) an empty one: one thread adds to every node itself, and
        the kernels get arrays of the same types on every thread count, so they are compiled once."""
        groups = numba.get_num_threads() if self.k.parallel_elements else 1
        cached = self._split_layouts.get(groups)
        if cached is None and groups == 1:
            cached = types.SimpleNamespace(
                groups=1, hex=types.SimpleNamespace(slot=np.zeros((0, 8), np.int64), rows=0),
                shell=types.SimpleNamespace(slot=np.zeros((0, 4), np.int64), rows=0),
                hex_buf=np.zeros((0, 3)), shell_buf=np.zeros((0, 6)))
            self._split_layouts[1] = cached
        elif cached is None:
            hex_split = ig.split_scatter(self.conn, self.n, groups)
            shell_split = ig.split_scatter(self.sconn, self.n, groups)
            cached = types.SimpleNamespace(groups=groups, hex=hex_split, shell=shell_split,
                                           hex_buf=np.zeros((hex_split.rows, 3)),
                                           shell_buf=np.zeros((shell_split.rows, 6)))
            self._split_layouts[groups] = cached
        return cached

    def _contact(self):
        energy = 0.0
        for c in self.contacts:
            g = c["grid"]
            c["energy"] = contact_forces(self.x, self.fint, c["slaves"], c["k"], c["segs"], c["margin"], c["gap"],
                                         c["force"], g["h"], g["dims"], g["cell_ptr"], g["cursor"],
                                         g["cell_items"], g["origin"])
            energy += c["energy"]
        self.contact_energy = energy

    def _rigid_motion(self, t_mid):
        ig.rigid_prescribed_velocities(self.rb_pv, self.rb_pv_on, t_mid, self.rb_motion_body, self.rb_motion_dof,
                                       self.rb_motion_curve, self.rb_motion_sf, self.rb_motion_birth,
                                       self.rb_motion_death, self.curve_ptr, self.curve_x, self.curve_y)

    def _joint_locked(self):
        j = int(np.argmax(self.js_lock))
        rec = self.js_cards[j]
        raise SimulationError(f"{_where(rec)}*CONSTRAINED_JOINT_STIFFNESS_GENERALIZED {rec['jsid']}: the theta angle "
                              f"reached {np.degrees(self.js_angle[j, 1]):.1f} degrees at t = {self.time:.6g} ms; the "
                              "phi-theta-psi angles are singular at 90 degrees (orient CIDA/CIDB so that the largest "
                              "rotation is about the local x or z axis)")

    def _check_elements(self):
        if ig.any_nonzero(self.serr):
            e = int(np.flatnonzero(self.serr)[0])
            raise SimulationError(
                f"*ELEMENT_SHELL {self.model.shell_id[e]} (part {self.model.shell_part[e]}) collapsed to zero or "
                f"negative area at t = {self.time:.6g} ms, cycle {self.cycle}. Likely causes: excessive loading, "
                "in-plane hourglassing (raise QH), or material failure without erosion (FS)")
        if ig.any_nonzero(self.err):
            e = int(np.flatnonzero(self.err == ERR_NEGATIVE_VOLUME)[0])
            raise SimulationError(
                f"negative volume in *ELEMENT_SOLID {self.model.solid_id[e]} (part {self.model.solid_part[e]}) at "
                f"t = {self.time:.6g} ms, cycle {self.cycle}: the element turned inside out. Likely causes: "
                "excessive loading or impact velocity, hourglass modes (try IHQ 4/5 stiffness form), a too soft "
                "material or missing erosion (FS), or TSSFAC too large")

    def _erosion(self, res):
        for eroded, seen, eint, ids, parts in ((self.eroded, self.eroded_seen, self.eint, self.model.solid_id,
                                                self.model.solid_part),
                                               (self.seroded, self.seroded_seen, self.seint, self.model.shell_id,
                                                self.model.shell_part)):
            # a compiled scan first (no allocation); the new ones are found only when there are some
            if not ig.newly_flagged(eroded, seen):
                continue
            new = (eroded != 0) & ~seen
            if new.any():
                idx = np.flatnonzero(new)
                seen[idx] = True
                self.eroded_internal += float(eint[idx].sum())
                if res is not None:
                    for e in idx:
                        res.eroded.append((int(ids[e]), int(parts[e]), self.time))

    def _culprit(self) -> str:
        """Where an unstable run blows up: the element (id, part) at the fastest-moving node (a non-finite velocity
        counts as the fastest)."""
        speed = np.sqrt((self.v ** 2).sum(axis=1))
        speed[~np.isfinite(speed)] = np.inf
        n = int(np.argmax(speed))
        m = self.model
        node = f"node {m.node_id[n]} (speed {speed[n]:.3g} mm/ms)"
        for conn, ids, parts, keyword in ((self.conn, m.solid_id, m.solid_part, "ELEMENT_SOLID"),
                                          (self.sconn, m.shell_id, m.shell_part, "ELEMENT_SHELL")):
            hit = np.flatnonzero((conn == n).any(axis=1)) if len(conn) else np.zeros(0, np.int64)
            if len(hit):
                return f"*{keyword} {ids[hit[0]]} (part {parts[hit[0]]}), {node}"
        return node

    def _mass_scaling(self):
        """DT2MS != 0 at t = 0: raise the density of elements whose step is below |DT2MS| so that it equals
        |DT2MS| (before the nodal masses are lumped); later cycles use :meth:`_mass_scale_cycle`."""
        if self.dt2ms == 0.0:
            return
        target = abs(self.dt2ms)
        for dte, rho, c in ((self.dte, self.e_rho, self.e_c), (self.sdte, self.s_rho, self.s_c)):
            small = dte < target
            if np.any(small):
                scale = mass_scale_factor(dte[small], target)
                rho[small] *= scale
                c[small] /= np.sqrt(scale)
                dte[small] = target

    def _mass_scale_cycle(self):
        """DT2MS < 0 (and > 0, treated alike): keep every element's step at |DT2MS| or above by adding mass,
        every cycle, as LS-DYNA does; the running total is reported as added_mass in glstat."""
        target = abs(self.dt2ms)
        for dte, rho, c, conn, (m0, share, alpha) in ((self.dte, self.e_rho, self.e_c, self.conn, self.ms_hex),
                                                       (self.sdte, self.s_rho, self.s_c, self.sconn, self.ms_shell)):
            if len(dte):
                self.added_mass += ig.mass_scale_cycle(target, dte, rho, c, m0, conn, share, self.mass,
                                                       self.inv_mass, self.rot_inertia, self.inv_rot, alpha)

    def _min_step(self):
        return min(float(ig.smallest(self.dte, 1e30)), float(ig.smallest(self.sdte, 1e30)))

    def element_time_steps(self) -> tuple[np.ndarray, np.ndarray]:
        """Critical time step (ms) of every solid and every shell in the initial configuration, as the time loop
        computes it before TSSFAC and mass scaling (1e30 for rigid elements)."""
        self.k = kernels_for(self.conn.shape[0] + self.sconn.shape[0])
        self._ready = False
        self._forces(0.0)
        return self.dte.copy(), self.sdte.copy()


def run_deck(deck_path, out_dir, threads: int = 1, progress: bool | None = None,
             end_time: float | None = None) -> dict:
    """Read the keyword deck at ``deck_path`` and run it, writing LS-DYNA-named results into ``out_dir``.

    ``threads``: numba threads (the workflow passes the rule's ``threads``); ``progress``: show a tqdm
    bar (default: when stderr is a terminal); ``end_time``: override ENDTIM (ms).
    Returns the run summary (see :meth:`Simulation.run`).
    """
    from ribwork.solver.deck import read_deck

    deck_path = Path(deck_path)
    model = read_deck(deck_path)
    sim = Simulation(model, threads=threads, end_time=end_time)
    summary = sim.run(out_dir, progress=progress)
    return summary
