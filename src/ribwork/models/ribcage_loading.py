"""The whole-ribcage point-loading deck (the paper's third validation stage, its Figure 9), one per loading site
of ``data/studies/ribcage_sites.csv`` (:mod:`ribwork.models.ribcage_sites` finds the site, its loading direction n
and the chest depth there).

The deck is the whole-ribcage model (:mod:`ribwork.models.ribcage`) with:

* T1-T12 fixed: the vertebrae's rigid material constrained in translation and rotation (CMO = 1, CON1 = CON2 = 7);
  everything else as the model (ribs, cartilages, sternum, intercostals, discs, joints, ties);
* the indenter: a rigid spherical segment (the test's Delrin segment; radius ``sphere_radius``, base radius
  ``footprint_radius``) glued to the surface: the surface nodes under its base join the rigid body
  (``*CONSTRAINED_EXTRA_NODES_SET``), its dome a patch of rigid shells (a gnomonic grid on the sphere, the apex a
  node on the loading line) whose thickness gives the dome the mass of the solid Delrin segment;
* the loader: a rigid flat square plate (normal -n, facing the dome, ``plate_gap`` from the apex) moving along -n,
  its rotations held, in frictionless penalty contact with the dome's nodes
  (``*CONTACT_AUTOMATIC_NODES_TO_SURFACE``), so the force on the segment stays along the plate normal, i.e. the
  site's surface normal;
* timing: the test's 2 mm/s (``test_speed``) run ``time_scale`` = ``speed`` / ``test_speed`` times faster (a
  half-cosine speed ramp over ``ramp_time``, then ``speed``), every Cowper-Symonds C multiplied by the time scale
  so the rate effect is the test's; mass scaling below ``mass_scaling_dt``; the run ends when the plate has
  travelled ``depth_fraction`` of the chest depth (or at ``end_time`` when that is set);
* history nodes for the coupling pattern: per rib the node of its sternal-end set nearest the set's centroid (the
  rib's anterior end), per level with a cartilage on the sternum the sternal surface node nearest the attachment
  centre, and the site's node.

Units: mm, ms, kg, kN, GPa.
"""
from __future__ import annotations

import copy
import logging
import re

import numpy as np
import pandas as pd

from ribwork.atomic import write_csv, write_text
from ribwork.errors import RibworkInputError
from ribwork.models.ribcage_sites import chest_depth, locate_site, site_of
from ribwork.models.settings import ModelSettings
from ribwork.solver.deck import deck_text, read_deck
from ribwork.solver.model import Curve, Model, Record

log = logging.getLogger(__name__)

SPHERE_PID, PLATE_PID = 9601, 9602
VELOCITY_CURVE, HOLD_CURVE = 9601, 9602
DELRIN = {"ro": 1.41e-6, "e": 2.8, "pr": 0.35}  # kg/mm^3, GPa (polyoxymethylene; rigid: sets the mass only)
PLATE_MATERIAL = {"ro": 1.0e-9, "e": 70.0, "pr": 0.33}  # near-massless: its motion is prescribed
PLATE_THICKNESS = 1.0  # mm (rigid: sets the plate's mass only)
PLASTIC = "MAT_PLASTIC_KINEMATIC"


def loading_motion(loading, depth: float) -> dict:
    """Time scale, ramp time, speed (mm/ms), target travel (mm) and end time (ms) of the plate: speed
    V (1 - cos(pi t / t_ramp)) / 2 during the ramp, V after; travel V (T - t_ramp / 2) = target at T."""
    target = loading.depth_fraction * depth
    end = loading.ramp_time / 2.0 + target / loading.speed
    if end < loading.ramp_time:
        raise RibworkInputError(f"ribcage_loading: the target travel {target:.3g} mm is reached before the speed "
                                f"ramp ({loading.ramp_time:g} ms) ends; give a shorter 'ramp_time' or a lower "
                                "'speed'")
    return {"time_scale": loading.speed / loading.test_speed, "ramp_time": loading.ramp_time,
            "speed": loading.speed, "target_mm": target, "end_time": end,
            "run_end_time": loading.end_time if loading.end_time > 0 else end}


def frame(normal) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors e1, e2 with e1 x e2 = ``normal`` (unit)."""
    n = np.asarray(normal, float)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def _grid(points_of, n: int, first_node: int, first_shell: int, pid: int):
    """An n x n quad grid: ``points_of(u, v)`` maps (u, v) in [-1, 1]^2 to points; quads ordered N1-N4 counter-
    clockwise in (u, v) (normal along du x dv)."""
    u, v = np.meshgrid(np.linspace(-1.0, 1.0, n + 1), np.linspace(-1.0, 1.0, n + 1), indexing="ij")
    xyz = points_of(u.reshape(-1, 1), v.reshape(-1, 1))
    ids = first_node + np.arange(len(xyz))
    g = ids.reshape(n + 1, n + 1)
    quads = np.stack([g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]], axis=-1).reshape(-1, 4)
    return ids, xyz, first_shell + np.arange(len(quads)), np.full(len(quads), pid), quads


def indenter_geometry(point, normal, apex_offset: float, loading) -> dict:
    """The spherical segment over the site: base plane through ``point`` + ``apex_offset`` n (the footprint's most
    outward node), base radius ``footprint_radius``, sphere radius ``sphere_radius``; its centre, apex, height and
    the solid segment's volume (mm^3)."""
    R, a = loading.sphere_radius, loading.footprint_radius
    h = R - np.sqrt(R * R - a * a)
    base = np.asarray(point, float) + apex_offset * np.asarray(normal, float)
    centre = base + (h - R) * normal
    return {"centre": centre, "apex": centre + R * normal, "height": h, "base": base,
            "volume": np.pi * h * h * (3.0 * R - h) / 3.0}


def add_indenter(m: Model, point, normal, footprint, apex_offset: float, loading, motion: dict) -> dict:
    """Add to ``m`` the glued rigid spherical segment, the plate, their contact and the plate's motion (see the
    module). ``footprint``: node ids of ``m`` joined to the segment. Returns the indenter's geometry."""
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    e1, e2 = frame(normal)
    geo = indenter_geometry(point, normal, apex_offset, loading)
    R = loading.sphere_radius
    half = 0.6 * loading.footprint_radius  # the dome patch's half width (gnomonic): its corners stay above the base
    n_dome = max(2, 2 * int(np.ceil(half / loading.dome_element_size)))

    def on_sphere(u, v):
        d = half * u * e1 + half * v * e2 + R * normal
        return geo["centre"] + R * d / np.linalg.norm(d, axis=1, keepdims=True)

    next_node = int(m.node_id.max()) + 1
    next_shell = int(max(m.shell_id.max(initial=0), m.solid_id.max(initial=0))) + 1
    dome = _grid(on_sphere, n_dome, next_node, next_shell, SPHERE_PID)  # normal +n: outward
    plate_centre = geo["apex"] + loading.plate_gap * normal
    side = 0.5 * loading.plate_size
    n_plate = max(1, int(np.ceil(loading.plate_size / loading.plate_element_size)))
    # plate quads along (e2, e1): normal e2 x e1 = -n, facing the dome
    plate = _grid(lambda u, v: plate_centre + side * u * e2 + side * v * e1, n_plate, int(dome[0].max()) + 1,
                  int(dome[2].max()) + 1, PLATE_PID)
    new = len(dome[2]) + len(plate[2])
    m.node_id = np.concatenate([m.node_id, dome[0], plate[0]])
    m.node_xyz = np.vstack([m.node_xyz, dome[1], plate[1]])
    m.node_tc = np.concatenate([m.node_tc, np.zeros(len(dome[0]) + len(plate[0]), np.int64)])
    m.node_rc = np.concatenate([m.node_rc, np.zeros(len(dome[0]) + len(plate[0]), np.int64)])
    m.shell_id = np.concatenate([m.shell_id, dome[2], plate[2]])
    m.shell_part = np.concatenate([m.shell_part, dome[3], plate[3]])
    m.shell_nodes = np.vstack([m.shell_nodes.reshape(-1, 4), dome[4], plate[4]]).astype(np.int64)
    m.shell_thickness = np.vstack([m.shell_thickness.reshape(-1, 4), np.full((new, 4), np.nan)])
    m.shell_has_thickness = np.concatenate([m.shell_has_thickness, np.zeros(new, bool)])
    # the dome's shells carry the solid segment's mass: thickness = volume / dome area
    quads = dome[1][dome[4] - dome[0][0]]
    dome_area = float(0.5 * np.linalg.norm(np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1]),
                                           axis=1).sum())
    dome_thickness = geo["volume"] / dome_area
    mid = max(m.materials, default=0) + 1
    secid = max(m.sections, default=0) + 1
    for k, (pid, title, mat, t) in enumerate((
            (SPHERE_PID, "indenter_spherical_segment", DELRIN, dome_thickness),
            (PLATE_PID, "loader_plate", PLATE_MATERIAL, PLATE_THICKNESS))):
        m.sections[secid + k] = Record("SECTION_SHELL", {
            "secid": secid + k, "elform": 2, "shrf": 1.0, "nip": 2, "propt": 1.0, "qr": 0.0, "icomp": 0,
            "setyp": 1, "t1": t, "t2": t, "t3": t, "t4": t}, title=title)
        m.materials[mid + k] = Record("MAT_RIGID", {"mid": mid + k, **mat, "cmo": 0.0, "con1": 0.0, "con2": 0.0},
                                      title=f"{title} (rigid)")
        m.parts[pid] = Record("PART", {"pid": pid, "secid": secid + k, "mid": mid + k, "hgid": 0}, title=title)
    next_set = max([sid for _kw, sid in m.set_records] + [0]) + 1

    def add_set(title, nodes):
        nonlocal next_set
        sid = next_set
        next_set += 1
        m.node_sets[sid] = np.asarray(nodes, np.int64)
        m.set_records[("SET_NODE_LIST", sid)] = Record("SET_NODE_LIST", {"sid": sid}, title=title)
        return sid

    m.entries.append(Record("CONSTRAINED_EXTRA_NODES_SET", {"pid": SPHERE_PID, "iflag": 0,
                                                            "nsid": add_set("indenter_footprint", footprint)}))
    contact_id = len(m.find("CONTACT_")) + 1
    m.entries.append(Record("CONTACT_AUTOMATIC_NODES_TO_SURFACE", {
        "id": contact_id, "ssid": add_set("indenter_dome_nodes", dome[0]), "msid": PLATE_PID, "sstyp": 4,
        "mstyp": 3, "sboxid": 0, "mboxid": 0, "spr": 0, "mpr": 0, "fs": 0.0, "fd": 0.0, "dc": 0.0, "vc": 0.0,
        "vdc": 0.0, "penchk": 0, "bt": 0.0, "dt": 1e20, "sfs": loading.contact_sfs, "sfm": 1.0, "sst": 0.0,
        "mst": 0.0, "sfst": 1.0, "sfmt": 1.0, "fsf": 1.0, "vsf": 1.0}, title="loader_plate_on_indenter"))
    end = max(motion["run_end_time"], motion["end_time"]) * 2.0
    t = np.concatenate([np.linspace(0.0, motion["ramp_time"], 41), [end]])
    speed = np.where(t < motion["ramp_time"], 0.5 * motion["speed"] * (
        1.0 - np.cos(np.pi * np.minimum(t, motion["ramp_time"]) / motion["ramp_time"])), motion["speed"])
    m.curves[VELOCITY_CURVE] = Curve(VELOCITY_CURVE, t, speed, title="loader plate speed (along -n)")
    m.curves[HOLD_CURVE] = Curve(HOLD_CURVE, t[[0, -1]], np.zeros(2), title="zero velocity")
    for dof, component in zip((1, 2, 3), normal):
        m.entries.append(Record("BOUNDARY_PRESCRIBED_MOTION_RIGID", {
            "pid": PLATE_PID, "dof": dof, "vad": 0, "lcid": VELOCITY_CURVE, "sf": -float(component)}))
    for dof in (5, 6, 7):
        m.entries.append(Record("BOUNDARY_PRESCRIBED_MOTION_RIGID", {
            "pid": PLATE_PID, "dof": dof, "vad": 0, "lcid": HOLD_CURVE, "sf": 1.0}))
    return {**geo, "dome_thickness": dome_thickness, "dome_nodes": len(dome[0]), "plate_centre": plate_centre,
            "segment_mass_kg": DELRIN["ro"] * geo["volume"]}


def landmarks(model: Model) -> pd.DataFrame:
    """The coupling pattern's nodes: per rib its anterior end, per sternal level the sternal surface node nearest the
    cartilages' attachment centre."""
    rows = []
    titles = {rec.title: sid for (kw, sid), rec in model.set_records.items() if kw == "SET_NODE_LIST" and rec.title}
    for title in sorted(titles):
        found = re.fullmatch(r"rib_([LR])(\d\d)_sternal_end", title)
        if found:
            nodes = np.asarray(model.node_sets[titles[title]])
            xyz = model.node_xyz[model.node_index(nodes)]
            k = int(np.argmin(np.linalg.norm(xyz - xyz.mean(axis=0), axis=1)))
            rows.append({"landmark": f"rib_{found[1]}{found[2]}_anterior_end", "region": "rib",
                         "rib_level": int(found[2]), "side": found[1], "node": int(nodes[k])})
    sternal = np.unique(model.shell_nodes[np.isin(model.shell_part, [
        pid for pid, rec in model.parts.items() if rec.title == "sternum_cortical"])])
    sxyz = model.node_xyz[model.node_index(sternal)] if len(sternal) else np.zeros((0, 3))
    for level in range(1, 13):
        ties = [r for r in model.find("CONTACT_TIED_NODES_TO_SURFACE")
                if r.title in (f"cartilage_L{level:02d}_to_sternum", f"cartilage_R{level:02d}_to_sternum")]
        if not ties or not len(sternal):
            continue
        centre = np.concatenate([model.node_xyz[model.node_index(model.node_sets[r["ssid"]])] for r in ties]).mean(0)
        k = int(np.argmin(np.linalg.norm(sxyz - centre, axis=1)))
        rows.append({"landmark": f"sternum_level_{level:02d}", "region": "sternum", "rib_level": level, "side": "",
                     "node": int(sternal[k])})
    return pd.DataFrame(rows)


def _fix_vertebrae(m: Model, model_deck) -> list[str]:
    vertebrae = {pid: rec for pid, rec in m.parts.items() if rec.title and re.fullmatch(r"vertebra_T\d\d", rec.title)}
    if not vertebrae:
        raise RibworkInputError(f"{model_deck}: no *PART titled vertebra_TNN; the spine to hold is missing (rebuild "
                                "the ribcage model)")
    mids = {rec["mid"] for rec in vertebrae.values()}
    shared = sorted(rec.title for pid, rec in m.parts.items() if rec["mid"] in mids and pid not in vertebrae)
    if shared:
        raise RibworkInputError(f"{model_deck}: the vertebrae's rigid material is shared with {', '.join(shared)}; "
                                "fixing it would fix those too (give the vertebrae their own *MAT_RIGID)")
    for mid in mids:
        mat = m.materials[mid]
        if mat.keyword != "MAT_RIGID":
            raise RibworkInputError(f"{model_deck}: the vertebrae's material {mid} is not *MAT_RIGID")
        mat.values.update({"cmo": 1.0, "con1": 7.0, "con2": 7.0})
        mat.title = f"{mat.title} (fixed)"
    return sorted(rec.title for rec in vertebrae.values())


def build_ribcage_loading(model_deck, sites_csv, rib_vtus, site, loading_deck, site_csv,
                          settings: dict | ModelSettings | None = None) -> dict:
    """Write ``loading_deck``, the point-loading deck of ``site`` of ``sites_csv`` found on the model ``model_deck``
    and the rib meshes ``rib_vtus`` (see the module), and ``site_csv``: one row of the site's position, loading
    direction, chest depth (with its method), target travel, the indenter, the motion and the coupling landmarks
    (``landmark:node`` pairs, the deck's history nodes). ``settings``: the configuration's ``models`` section.
    Returns the row."""
    settings = ModelSettings.from_config(settings)
    loading = settings.ribcage_loading
    spec = site_of(sites_csv, site)
    m = read_deck(model_deck)
    found = locate_site(m, spec, rib_vtus, loading.footprint_radius, loading.search_radius, model_deck)
    depth = chest_depth(m, found["point"], found["normal"], loading.depth_band, site, model_deck)
    motion = loading_motion(loading, depth["depth_mm"])
    fixed = _fix_vertebrae(m, model_deck)
    for mat in m.materials.values():
        if mat.keyword == PLASTIC and mat.get("src", 0.0) > 0:
            mat.values["src"] = float(mat["src"]) * motion["time_scale"]
    marks = landmarks(m)
    m.entries = [r for r in m.entries if not (r.keyword.startswith("CONTROL_") or r.keyword.startswith("DATABASE_"))]
    indenter = add_indenter(m, found["point"], found["normal"], found["footprint"], found["apex_offset"], loading,
                            motion)
    m.history_nodes = sorted(set(marks["node"].tolist()) | {found["node"]})
    m.entries.append(Record("CONTROL_TIMESTEP", {"dtinit": 0.0, "tssfac": loading.tssfac,
                                                 "dt2ms": -loading.mass_scaling_dt}))
    m.entries.append(Record("CONTROL_TERMINATION", {"endtim": motion["run_end_time"], "endcyc": 0, "dtmin": 0.0,
                                                    "endeng": 0.0, "endmas": 1.0e8}))
    for keyword in ("DATABASE_GLSTAT", "DATABASE_RBDOUT", "DATABASE_NODOUT"):
        m.entries.append(Record(keyword, {"dt": loading.output_interval}))
    # a hair under the interval, so that the last state falls inside the run and is the ribcage at full load
    m.entries.append(Record("DATABASE_BINARY_D3PLOT",
                            {"dt": (1.0 - 1e-6) * motion["run_end_time"] / loading.snapshots}))
    n, p = found["normal"], found["point"]
    text = deck_text(m).replace("*KEYWORD\n", f"*KEYWORD\n$ ribwork whole-ribcage point loading at {site} "
                                "(ribwork.models.ribcage_loading), body axes: x right, y anterior, z superior\n"
                                f"$ site {np.round(p, 3).tolist()} mm, loading direction -n, n = "
                                f"{np.round(n, 4).tolist()}; chest depth {depth['depth_mm']:.2f} mm, target "
                                f"{motion['target_mm']:.2f} mm at {motion['end_time']:.4g} ms (time scale "
                                f"{motion['time_scale']:g}, Cowper-Symonds C x the time scale)\n"
                                "$ units: mm, ms, kg, kN, GPa\n", 1)
    write_text(loading_deck, text)
    row = {"site": site, "region": spec.region, "rib_level": spec.rib_level, "side": spec.side,
           "arc_fraction": spec.arc_fraction, "node": found["node"],
           **{f"{axis}_mm": float(v) for axis, v in zip("xyz", p)},
           **{f"n{axis}": float(v) for axis, v in zip("xyz", n)},
           "footprint_nodes": len(found["footprint"]), "chest_depth_mm": depth["depth_mm"],
           "depth_vertebra": depth["vertebra"],
           "depth_method": ("distance along the loading direction from the site to the plane normal to it through "
                            f"the most anterior vertebral node within {loading.depth_band:g} mm of the site's "
                            "height"),
           "depth_fraction": loading.depth_fraction, "target_displacement_mm": motion["target_mm"],
           "sphere_radius_mm": loading.sphere_radius, "footprint_radius_mm": loading.footprint_radius,
           "segment_height_mm": indenter["height"], "segment_mass_kg": indenter["segment_mass_kg"],
           "time_scale": motion["time_scale"], "speed_mm_per_ms": motion["speed"], "ramp_time_ms": motion["ramp_time"],
           "end_time_ms": motion["end_time"], "run_end_time_ms": motion["run_end_time"],
           "fixed_vertebrae": len(fixed), "landmarks": " ".join(f"{a}:{b}" for a, b in zip(marks["landmark"],
                                                                                          marks["node"]))}
    write_csv(site_csv, pd.DataFrame([row]))
    log.info("ribcage loading deck: %s", row)
    return row
