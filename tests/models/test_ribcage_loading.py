"""Whole-ribcage point loading: the indenter (glued rigid spherical segment pushed by a rigid plate in penalty
contact) against a linear spring, the motion's closed form, the sites table and the sites found on the quick
model, and refused input."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ribwork.errors import RibworkInputError
from ribwork.models.rib_ring import loader_travel
from ribwork.models.ribcage_loading import PLATE_PID, SPHERE_PID, add_indenter, frame, loading_motion
from ribwork.models.ribcage_sites import chest_depth, locate_site, read_sites, site_of
from ribwork.models.settings import ModelSettings
from ribwork.solver import examples as ex
from ribwork.solver.time_loop import Simulation

# a light column (its time step small, so the penalty contact, k ~ node mass / dt^2, is stiff against it): the
# segment on the column is a mass on a linear spring
SPRING = {"side": 10.0, "length": 10.0, "e": 0.01, "ro": 1.0e-10}  # mm, mm, GPa, kg/mm^3


def _turn(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k


def _spring_model(turn, travel=2.0, gap=0.1):
    """An elastic column (Poisson 0, so uniaxial: k = E A / L exactly) clamped at its base, the segment glued to its
    top face, the plate pushing along -n ``travel`` mm; the whole case turned by ``turn`` so n is oblique to the
    axes. Returns the model, n, the motion, the indenter and the top face's node ids."""
    s, length = SPRING["side"], SPRING["length"]
    m = ex.hex_block(2, 2, 4, s, s, length)
    m.node_xyz = (m.node_xyz - [s / 2, s / 2, 0.0]) @ turn.T
    ex.add_part(m, 1, ex.elastic(1, SPRING["ro"], SPRING["e"], 0.0))
    z = (m.node_xyz @ turn)[:, 2]
    ex.add_spc(m, ex.add_node_set(m, 1, m.node_id[np.isclose(z, 0.0)]), (1, 1, 1))
    m.shell_id, m.shell_part = np.zeros(0, np.int64), np.zeros(0, np.int64)
    m.shell_nodes, m.shell_thickness = np.zeros((0, 4), np.int64), np.zeros((0, 4))
    m.shell_has_thickness = np.zeros(0, bool)
    normal = turn @ [0.0, 0.0, 1.0]
    loading = ModelSettings.from_config({"ribcage_loading": {
        "footprint_radius": 4.0, "ramp_time": 3.0, "speed": travel / 4.0, "depth_fraction": 0.1,
        "plate_gap": gap}}).ribcage_loading
    motion = loading_motion(loading, 10.0 * travel)
    top = m.node_id[np.isclose(z, length)]
    geo = add_indenter(m, turn @ [0.0, 0.0, length], normal, top, 0.0, loading, motion)
    ex.add_controls(m, motion["end_time"], glstat_dt=0.05)
    m.entries.append(ex.Record("DATABASE_RBDOUT", {"dt": 0.05}))
    return m, normal, motion, geo, top


def _spring_case(tmp_path, turn):
    m, normal, motion, geo, _top = _spring_model(turn)
    Simulation(m).run(tmp_path / "run", progress=False, vtu=False)
    rb = pd.read_csv(tmp_path / "run" / "rbdout.csv")
    return rb, normal, motion, geo


@pytest.mark.parametrize("turn", [np.eye(3), _turn([1.0, -2.0, 0.5], 0.7)], ids=["axis", "oblique"])
def test_plate_pushes_the_glued_segment_on_a_linear_spring(tmp_path, turn):
    rb, normal, motion, geo = _spring_case(tmp_path, turn)
    plate = rb[rb.body == PLATE_PID].reset_index(drop=True)
    sphere = rb[rb.body == SPHERE_PID].reset_index(drop=True)
    travel = -plate[["x_disp", "y_disp", "z_disp"]].to_numpy() @ normal
    assert travel[-1] == pytest.approx(float(loader_travel(plate.time.iloc[-1], motion)), rel=1e-3)
    # the plate takes the column's force F = k x along n (x the segment's travel along -n)
    force = plate[["x_force", "y_force", "z_force"]].to_numpy()
    push = force @ normal
    pushed = -sphere[["x_disp", "y_disp", "z_disp"]].to_numpy() @ normal
    # the column's force: F = E A ln(L / (L - x)), the hypoelastic element's true stress under uniaxial strain (no
    # lateral strain at Poisson 0, so the area stays A); k x = E A x / L for small x
    e_a, length = SPRING["e"] * SPRING["side"] ** 2, SPRING["length"]
    spring = e_a * np.log(length / (length - pushed))
    late = travel > 0.5 * travel[-1]
    # the segment on the column chatters on the penalty spring (no damping): the force follows the spring on average
    assert np.mean(push[late]) == pytest.approx(np.mean(spring[late]), rel=0.03)
    slope, _ = np.polyfit(pushed[late], push[late] - spring[late], 1)
    assert abs(slope) <= 0.05 * e_a / length
    assert np.abs(push[late] - spring[late]).max() <= 0.2 * spring[late].max()
    # the force stays along the plate normal (frictionless contact, rotations of the plate held)
    lateral = np.linalg.norm(force[late] - push[late, None] * normal, axis=1)
    assert lateral.max() <= 1e-3 * np.abs(push[late]).max()
    # the segment follows the plate: the gap closed, the penalty's sink small against the travel
    sink = travel[-1] - pushed[-1] - 0.1  # the start gap is plate_gap (0.1 mm)
    assert 0.0 <= sink <= 0.03 * travel[-1]


def test_frame_and_motion():
    for n in ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], np.array([1.0, 2.0, -3.0]) / np.sqrt(14.0)):
        e1, e2 = frame(n)
        assert np.cross(e1, e2) == pytest.approx(np.asarray(n), abs=1e-12)
    loading = ModelSettings().ribcage_loading
    motion = loading_motion(loading, 80.0)
    assert motion["time_scale"] == pytest.approx(loading.speed / 0.002)
    assert float(loader_travel(motion["end_time"], motion)) == pytest.approx(0.15 * 80.0, rel=1e-12)
    with pytest.raises(RibworkInputError, match="ramp_time"):
        loading_motion(loading, 1.0)
    with pytest.raises(RibworkInputError, match="footprint_radius"):
        ModelSettings.from_config({"ribcage_loading": {"footprint_radius": 20.0}})


def test_sites_table_is_refused_by_row_and_column(repo, tmp_path):
    sites = read_sites(repo / "data" / "studies" / "ribcage_sites.csv")
    assert {"upper_sternum", "lower_sternum", "costochondral_04_left", "costochondral_07_left",
            "anterolateral_04_left", "anterolateral_07_left"} <= set(sites)
    assert sites["upper_sternum"].region == "sternum" and sites["upper_sternum"].rib_level == 2
    with pytest.raises(RibworkInputError, match="no site 'xiphoid'"):
        site_of(repo / "data" / "studies" / "ribcage_sites.csv", "xiphoid")
    bad = tmp_path / "sites.csv"
    bad.write_text("site,region,rib_level,side,arc_fraction,tag,description\nmid_rib,rib,4,L,1.5,B,x\n")
    with pytest.raises(RibworkInputError, match="row 2 .*'arc_fraction'"):
        read_sites(bad)


def test_sites_found_on_the_quick_model(quick_run, repo):
    from ribwork.solver.deck import read_deck

    results = quick_run / "results"
    model = read_deck(results / "models" / "ribcage" / "ribcage.k")
    vtus = sorted((results / "mesh").glob("rib_*.vtu"))
    sites = read_sites(repo / "data" / "studies" / "ribcage_sites.csv")
    found = {name: locate_site(model, site, vtus, 8.0, 5.0) for name, site in sites.items()}
    upper, lower = found["upper_sternum"], found["lower_sternum"]
    # the sternal sites on the mid-line, facing anteriorly; the upper one above the lower one
    for f in (upper, lower):
        assert abs(f["point"][0]) < 5.0 and f["normal"][1] > 0.8
    assert upper["point"][2] > lower["point"][2]
    # rib sites on the left (-x), facing outward, the anterolateral site behind the costochondral junction
    for level in ("04", "07"):
        cc, al = found[f"costochondral_{level}_left"], found[f"anterolateral_{level}_left"]
        assert cc["point"][0] < 0 and al["point"][0] < 0 and al["normal"][0] < -0.5
        assert cc["point"][1] > al["point"][1]
    for name, f in found.items():
        assert len(f["footprint"]) >= 3
        depth = chest_depth(model, f["point"], f["normal"], 5.0, name)
        assert 30.0 < depth["depth_mm"] < 250.0
    with pytest.raises(RibworkInputError, match="site 'upper_sternum'.*vertebral node"):
        chest_depth(model, upper["point"] + [0.0, 0.0, 500.0], upper["normal"], 5.0, "upper_sternum")
    with pytest.raises(RibworkInputError, match="site 'high'.*level 11.*attachment height is missing"):
        locate_site(model, type(sites["upper_sternum"])("high", "sternum", 11, "", np.nan, ""), vtus)


def test_curve_stiffness_and_coupling_from_solver_rows():
    from ribwork.models.ribcage_loading_run import coupling, fit_stiffness, plate_curve

    n = np.array([0.0, 0.8, 0.6])
    t = np.linspace(0.0, 4.0, 41)
    travel = 0.5 * t
    force = 0.008 * travel + 0.002 * travel ** 2  # kN: slope 8 N/mm at 0, curving up
    rows = pd.DataFrame({"time": t, "body": PLATE_PID, "x_disp": 0.0, "y_disp": -travel * n[1],
                         "z_disp": -travel * n[2], "x_force": 0.001, "y_force": force * n[1], "z_force": force * n[2]})
    other = rows.assign(body=SPHERE_PID, x_force=1.0)
    curve = plate_curve(pd.concat([other, rows]), n)
    assert curve["displacement_mm"].to_numpy() == pytest.approx(travel)
    assert curve["force_kN"].to_numpy() == pytest.approx(force)
    assert curve["force_across_kN"].to_numpy() == pytest.approx(np.full(len(t), 0.001))
    fit = fit_stiffness(curve, 0.2, 0.8)
    # the least-squares line of a parabola over [a, b] has the slope at its middle: 8 + 4 * (a + b) / 2 N/mm
    assert (fit["fit_from_mm"], fit["fit_to_mm"]) == pytest.approx((0.4, 1.6))
    assert fit["stiffness_N_per_mm"] == pytest.approx(8.0 + 2.0 * 2.0, rel=1e-6)
    assert np.isnan(fit_stiffness(curve.iloc[:2], 0.2, 0.8)["stiffness_N_per_mm"])  # too few samples to fit
    nodout = pd.DataFrame({"time": [4.0, 4.0, 4.0], "node": [11, 12, 13], "x_disp": [0.0, 1.0, 0.0],
                           "y_disp": [-0.8, 0.0, -1.6], "z_disp": [-0.6, 0.0, -1.2]})
    pattern = coupling(nodout, "rib_L01_anterior_end:11 sternum_level_02:12", 13, n, 2.0).set_index("landmark")
    assert pattern.loc["rib_L01_anterior_end", "along_load_mm"] == pytest.approx(1.0)
    assert pattern.loc["site", "over_plate_travel"] == pytest.approx(1.0)
    assert pattern.loc["sternum_level_02", "along_load_mm"] == pytest.approx(0.0)
    with pytest.raises(Exception, match="landmark rib_R02_anterior_end"):
        coupling(nodout, "rib_R02_anterior_end:99", 13, n, 2.0)


def test_point_loading_deck_on_the_quick_model(quick_run, repo, tmp_path):
    from ribwork.models.ribcage_loading import build_ribcage_loading
    from ribwork.solver.deck import read_deck

    results = quick_run / "results"
    settings = {"ribcage_loading": {"end_time": 0.5}}
    row = build_ribcage_loading(results / "models" / "ribcage" / "ribcage.k",
                                repo / "data" / "studies" / "ribcage_sites.csv",
                                sorted((results / "mesh").glob("rib_*.vtu")), "upper_sternum", tmp_path / "loading.k",
                                tmp_path / "site.csv", settings)
    assert row["target_displacement_mm"] == pytest.approx(0.15 * row["chest_depth_mm"])
    deck = read_deck(tmp_path / "loading.k")
    vertebrae = [rec for rec in deck.parts.values() if rec.title.startswith("vertebra_T")]
    assert len(vertebrae) == 12 and row["fixed_vertebrae"] == 12
    for rec in vertebrae:
        mat = deck.materials[rec["mid"]]
        assert (mat["cmo"], mat["con1"], mat["con2"]) == (1.0, 7.0, 7.0)
    plastic = [m for m in deck.materials.values() if m.keyword == "MAT_PLASTIC_KINEMATIC" and m["src"] > 0]
    assert plastic and all(m["src"] == pytest.approx(0.0025 * row["time_scale"]) for m in plastic)
    (extra,) = [r for r in deck.find("CONSTRAINED_EXTRA_NODES_SET") if r["pid"] == SPHERE_PID]
    assert len(deck.node_sets[extra["nsid"]]) == row["footprint_nodes"] >= 3
    (contact,) = deck.find("CONTACT_AUTOMATIC_NODES_TO_SURFACE")
    assert contact["msid"] == PLATE_PID and contact["fs"] == 0.0
    n = np.array([row["nx"], row["ny"], row["nz"]])
    quad = deck.node_xyz[deck.node_index(deck.shell_nodes[deck.shell_part == PLATE_PID][0])]
    facing = np.cross(quad[2] - quad[0], quad[3] - quad[1])
    assert facing / np.linalg.norm(facing) == pytest.approx(-n, abs=1e-9)
    motions = {r["dof"]: r["sf"] for r in deck.find("BOUNDARY_PRESCRIBED_MOTION_RIGID") if r["pid"] == PLATE_PID}
    assert [motions[d] for d in (1, 2, 3)] == pytest.approx(-n)
    assert deck.control("CONTROL_TERMINATION")["endtim"] == pytest.approx(0.5)
    with pytest.raises(RibworkInputError, match="no site 'sternum'"):
        build_ribcage_loading(results / "models" / "ribcage" / "ribcage.k",
                              repo / "data" / "studies" / "ribcage_sites.csv", [], "sternum", tmp_path / "x.k",
                              tmp_path / "x.csv", settings)


def test_run_on_the_spring_writes_the_stiffness_and_the_coupling(tmp_path):
    from ribwork.models.ribcage_loading_run import run_ribcage_loading
    from ribwork.solver.deck import deck_text

    m, normal, motion, _geo, top = _spring_model(_turn([0.3, 1.0, 0.2], 0.4), travel=0.3, gap=0.0)
    m.entries.append(ex.Record("DATABASE_NODOUT", {"dt": 0.05}))
    m.history_nodes = [int(top[0])]
    (tmp_path / "loading.k").write_text(deck_text(m))
    pd.DataFrame([{"site": "column_top", "nx": normal[0], "ny": normal[1], "nz": normal[2], "node": int(top[0]),
                   "target_displacement_mm": motion["target_mm"], "ramp_time_ms": motion["ramp_time"],
                   "chest_depth_mm": 3.0, "landmarks": f"corner:{int(top[0])}"}]).to_csv(tmp_path / "site.csv",
                                                                                       index=False)
    out = tmp_path / "out"
    row = run_ribcage_loading(tmp_path / "loading.k", tmp_path / "site.csv", out / "curve.csv", out / "energies.csv",
                              out / "summary.csv", out / "coupling.csv", out / "added_mass.csv", site="column_top")
    k = SPRING["e"] * SPRING["side"] ** 2 / SPRING["length"]
    assert row["stable"] and row["reached_target"] and row["balanced"]
    # 3 % strain at most: the true-stress spring's slope over the window is k within 3 %
    assert row["stiffness_N_per_mm"] == pytest.approx(1000.0 * k, rel=0.03)
    assert row["fit_to_mm"] == pytest.approx(0.8 * row["displacement_mm"])
    # the spring's own resisting force, from its stored energy, has the plate's slope; little goes into motion
    assert row["internal_energy_stiffness_N_per_mm"] == pytest.approx(row["stiffness_N_per_mm"], rel=0.03)
    assert abs(row["kinetic_force_in_fit_kN"]) <= 0.05 * row["final_force_kN"]
    pattern = pd.read_csv(out / "coupling.csv").set_index("landmark")
    # the top face moves with the segment: the plate's travel less the penalty's sink (no start gap here)
    assert 0.95 * row["displacement_mm"] <= pattern.loc["corner", "along_load_mm"] <= row["displacement_mm"]
    assert list(pd.read_csv(out / "curve.csv").columns[:3]) == ["time_ms", "displacement_mm", "force_kN"]
    # the column's mass (no mass scaling in this deck); the rigid segment and plate are not listed
    added = pd.read_csv(out / "added_mass.csv")
    assert added["part"].tolist() == [1]
    assert added["mass_kg"].iloc[0] == pytest.approx(SPRING["ro"] * SPRING["side"] ** 2 * SPRING["length"])
    assert added["added_mass_kg"].iloc[0] == pytest.approx(0.0, abs=1e-18)
    with pytest.raises(RibworkInputError, match="not the site run"):
        run_ribcage_loading(tmp_path / "loading.k", tmp_path / "site.csv", out / "curve.csv", out / "energies.csv",
                            out / "summary.csv", out / "coupling.csv", out / "added_mass.csv", site="upper_sternum")


def test_cli_refuses_an_unknown_site(quick_run, repo, tmp_path):
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "ribwork", "study", "ribcage", "--site", "mid_back", "--results",
                           str(quick_run / "results"), "--sites", str(repo / "data" / "studies" / "ribcage_sites.csv"),
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode != 0 and "no site 'mid_back'" in done.stderr
