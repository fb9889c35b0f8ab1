# Model stage: mesh deck + rib cortical thickness cards + data/materials -> the whole-ribcage deck
# results/models/ribcage/ribcage.k (with the files it includes beside it) and its per-part summary;
# a smoke run of it; the report chapter's tables. Each rule calls one function of ribwork.models
# with the whole `models` configuration section (docs/CONVENTIONS.md). Units: mm, ms, kg, kN, GPa.
from ribwork.models.settings import ModelSettings

MODELS = config["models"]
# what the rules' own wiring reads (levels, rates, cases); the rules pass the section itself, MODELS
MODEL_SETTINGS = ModelSettings.from_config(MODELS)
MATERIALS_DIR = DATA_DIR / "materials"


rule model_ribcage:
    input:
        verified_materials=verified("materials"),
        mesh_deck="results/mesh/ribcage.k",
        parts_csv="results/mesh/parts.csv",
        thickness_deck="results/thickness/rib_shell_thickness.k",
        materials_csv=str(MATERIALS_DIR / "materials.csv"),
        joints_csv=str(MATERIALS_DIR / "joints.csv"),
        joint_curves_csv=str(MATERIALS_DIR / "joint_curves.csv"),
    output:
        model_deck="results/models/ribcage/ribcage.k",
        summary_csv="results/models/ribcage/summary.csv",
        ties_csv="results/models/ribcage/ties.csv",
    params:
        **ribwork_call("ribwork.models.ribcage:build_ribcage_model"),
        settings=MODELS,
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    log:
        "logs/models/model_ribcage.log",
    benchmark:
        "benchmarks/models/model_ribcage.tsv"
    script:
        CALL


# The whole ribcage for a short time: vertebrae held, a small sternal load; energies and cost.
rule model_smoke:
    input:
        model_deck=rules.model_ribcage.output.model_deck,
        parts_csv="results/mesh/parts.csv",
    output:
        energies_csv="results/models/ribcage/smoke/energies.csv",
        summary_csv="results/models/ribcage/smoke/summary.csv",
    params:
        **ribwork_call("ribwork.models.smoke:smoke_run"),
        settings=MODELS,
    threads: 2
    resources:
        mem_mb=3000,
        runtime=30,
    log:
        "logs/models/model_smoke.log",
    benchmark:
        "benchmarks/models/model_smoke.tsv"
    script:
        CALL


rule model_report_tables:
    input:
        materials_csv=str(MATERIALS_DIR / "materials.csv"),
        joints_csv=str(MATERIALS_DIR / "joints.csv"),
        joint_curves_csv=str(MATERIALS_DIR / "joint_curves.csv"),
        summary_csv=rules.model_ribcage.output.summary_csv,
        ties_csv=rules.model_ribcage.output.ties_csv,
        smoke_summary_csv=rules.model_smoke.output.summary_csv,
        energies_csv=rules.model_smoke.output.energies_csv,
    output:
        materials_table_csv="results/models/report/materials.csv",
        plasticity_table_csv="results/models/report/materials_plasticity.csv",
        joints_table_csv="results/models/report/joints.csv",
        parts_table_csv="results/models/report/parts_by_kind.csv",
        smoke_table_csv="results/models/report/smoke.csv",
        ties_table_csv="results/models/report/ties.csv",
        numbers_md="results/models/report/numbers.md",
        energy_png="results/models/report/smoke_energies.png",
    params:
        **ribwork_call("ribwork.models.report:write_model_report_tables"),
        costovertebral_lambda=MODELS["costovertebral_lambda"],
        intervertebral_lambda=MODELS["intervertebral_lambda"],
    log:
        "logs/models/report_tables.log",
    benchmark:
        "benchmarks/models/report_tables.tsv"
    script:
        CALL


REPORT_STAGE_INPUTS.extend([
    *rules.model_report_tables.output,
    rules.model_ribcage.output.summary_csv,
    rules.model_smoke.output.energies_csv,
])


# Rib-segment validation (Kindig 2009 A-P bending, the paper's Figures 3 and 6): one deck per rib level, one run
# per level and rate, the ratings against the corridors, Figure 6 and a picture of one set-up.
RIB_SEGMENT = MODEL_SETTINGS.rib_segment
RIB_SEGMENT_LEVELS = [f"{level:02d}" for level in RIB_SEGMENT.levels]
RIB_SEGMENT_RATES = list(RIB_SEGMENT.rates)
RIB_SEGMENT_CHECK_LEVEL = RIB_SEGMENT.scaling_check_level
RIB_SEGMENT_CALIBRATION_LEVEL = RIB_SEGMENT.calibration_level
RIB_SEGMENT_CALIBRATED_RUN = (f"results/studies/rib_segment/level_{RIB_SEGMENT_CALIBRATION_LEVEL:02d}/"
                              f"{RIB_SEGMENT.calibration_rate}")
# the decks read the calibrated materials when the protocol calibrates, the data's otherwise
RIB_SEGMENT_MATERIALS = ("results/studies/rib_segment/calibrated_materials.csv" if RIB_SEGMENT_CALIBRATION_LEVEL
                         else str(MATERIALS_DIR / "materials.csv"))


def rib_segment_corridor(wildcards):
    """The level's Kindig 2009 corridor, for the levels that have one (2-10); others run without."""
    return {"corridor_csv": f"results/corridors/kindig2009/level_{wildcards.level}.csv"} \
        if 2 <= int(wildcards.level) <= 10 else {}


rule rib_segment_calibration:
    input:
        verified_materials=verified("materials"),
        mesh_deck="results/mesh/ribcage.k",
        parts_csv="results/mesh/parts.csv",
        thickness_deck="results/thickness/rib_shell_thickness.k",
        rib_coordinates_csv="results/thickness/rib_coordinates.csv",
        materials_csv=str(MATERIALS_DIR / "materials.csv"),
        ranges_csv=str(MATERIALS_DIR / "calibration_ranges.csv"),
        corridor_csv=f"results/corridors/kindig2009/level_{max(RIB_SEGMENT_CALIBRATION_LEVEL, 2):02d}.csv",
    output:
        calibration_csv="results/studies/rib_segment/calibration.csv",
        calibrated_materials_csv="results/studies/rib_segment/calibrated_materials.csv",
        # the chosen point's run is the calibration level's run at its rate (rule order below)
        curve_csv=f"{RIB_SEGMENT_CALIBRATED_RUN}/curve.csv",
        energies_csv=f"{RIB_SEGMENT_CALIBRATED_RUN}/energies.csv",
        fracture_csv=f"{RIB_SEGMENT_CALIBRATED_RUN}/fracture.csv",
        summary_csv=f"{RIB_SEGMENT_CALIBRATED_RUN}/summary.csv",
    params:
        **ribwork_call("ribwork.models.rib_segment_calibration:calibrate_rib_segment"),
        settings=MODELS,
        experiments=config["experiments"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=480,
    log:
        "logs/studies/rib_segment_calibration.log",
    benchmark:
        "benchmarks/studies/rib_segment_calibration.tsv"
    script:
        CALL


ruleorder: rib_segment_calibration > rib_segment_run


rule rib_segment_deck:
    input:
        verified_materials=verified("materials"),
        mesh_deck="results/mesh/ribcage.k",
        parts_csv="results/mesh/parts.csv",
        thickness_deck="results/thickness/rib_shell_thickness.k",
        rib_coordinates_csv="results/thickness/rib_coordinates.csv",
        materials_csv=RIB_SEGMENT_MATERIALS,
    output:
        segment_deck="results/models/rib_segment/level_{level}/{rate}/segment.k",
        frame_csv="results/models/rib_segment/level_{level}/{rate}/frame.csv",
    wildcard_constraints:
        level=r"\d\d",
        rate="|".join(RIB_SEGMENT_RATES),
    params:
        **ribwork_call("ribwork.models.rib_segment:build_rib_segment"),
        settings=MODELS,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    log:
        "logs/models/rib_segment_deck_{level}_{rate}.log",
    benchmark:
        "benchmarks/models/rib_segment_deck_{level}_{rate}.tsv"
    script:
        CALL


rule rib_segment_run:
    input:
        unpack(rib_segment_corridor),
        segment_deck=rules.rib_segment_deck.output.segment_deck,
        frame_csv=rules.rib_segment_deck.output.frame_csv,
        rib_coordinates_csv="results/thickness/rib_coordinates.csv",
    output:
        curve_csv="results/studies/rib_segment/level_{level}/{rate}/curve.csv",
        energies_csv="results/studies/rib_segment/level_{level}/{rate}/energies.csv",
        fracture_csv="results/studies/rib_segment/level_{level}/{rate}/fracture.csv",
        summary_csv="results/studies/rib_segment/level_{level}/{rate}/summary.csv",
    wildcard_constraints:
        level=r"\d\d",
        rate="|".join(RIB_SEGMENT_RATES),
    params:
        **ribwork_call("ribwork.models.rib_segment_run:run_rib_segment"),
        settings=MODELS,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=240,
    log:
        "logs/studies/rib_segment_{level}_{rate}.log",
    benchmark:
        "benchmarks/studies/rib_segment_{level}_{rate}.tsv"
    script:
        CALL


def _rib_segment_runs(name):
    return expand("results/studies/rib_segment/level_{level}/{rate}/" + name, level=RIB_SEGMENT_LEVELS,
                  rate=RIB_SEGMENT_RATES)


rule rib_segment_scaling_check:
    input:
        mesh_deck="results/mesh/ribcage.k",
        parts_csv="results/mesh/parts.csv",
        thickness_deck="results/thickness/rib_shell_thickness.k",
        rib_coordinates_csv="results/thickness/rib_coordinates.csv",
        materials_csv=RIB_SEGMENT_MATERIALS,
        reference_curve_csv=f"results/studies/rib_segment/level_{RIB_SEGMENT_CHECK_LEVEL:02d}/quasi_static/curve.csv",
        reference_summary_csv=f"results/studies/rib_segment/level_{RIB_SEGMENT_CHECK_LEVEL:02d}/quasi_static/summary.csv",
    output:
        segment_deck="results/studies/rib_segment/scaling_check/segment.k",
        frame_csv="results/studies/rib_segment/scaling_check/frame.csv",
        curve_csv="results/studies/rib_segment/scaling_check/curve.csv",
        energies_csv="results/studies/rib_segment/scaling_check/energies.csv",
        fracture_csv="results/studies/rib_segment/scaling_check/fracture.csv",
        summary_csv="results/studies/rib_segment/scaling_check/summary.csv",
        check_csv="results/studies/rib_segment/scaling_check.csv",
    params:
        **ribwork_call("ribwork.models.rib_segment_run:run_scaling_check"),
        settings=MODELS,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=240,
    log:
        "logs/studies/rib_segment_scaling_check.log",
    benchmark:
        "benchmarks/studies/rib_segment_scaling_check.tsv"
    script:
        CALL


RIB_SEGMENT_SCALING_CHECK = ("quasi_static" in RIB_SEGMENT_RATES and RIB_SEGMENT_CHECK_LEVEL > 0
                             and f"{RIB_SEGMENT_CHECK_LEVEL:02d}" in RIB_SEGMENT_LEVELS)


rule rib_segment_report:
    input:
        curves=_rib_segment_runs("curve.csv"),
        summaries=_rib_segment_runs("summary.csv"),
        fractures=_rib_segment_runs("fracture.csv"),
        frames=expand("results/models/rib_segment/level_{level}/{rate}/frame.csv", level=RIB_SEGMENT_LEVELS,
                      rate=RIB_SEGMENT_RATES[:1]),
        corridors=[f"results/corridors/kindig2009/level_{level:02d}.csv" for level in range(2, 11)],
        # the set-up picture shows the first configured level (level 4 first in the configurations)
        setup_deck=[f"results/models/rib_segment/level_{level}/{RIB_SEGMENT_RATES[0]}/segment.k"
                    for level in RIB_SEGMENT_LEVELS[:1]],
        scaling_check=rules.rib_segment_scaling_check.output.check_csv if RIB_SEGMENT_SCALING_CHECK else [],
        calibration=rules.rib_segment_calibration.output.calibration_csv if RIB_SEGMENT_CALIBRATION_LEVEL else [],
    output:
        ratings_csv="results/studies/rib_segment/ratings.csv",
        figure6_png="results/studies/rib_segment/figure6.png",
        setup_png="results/studies/rib_segment/setup.png",
        frames_csv="results/studies/rib_segment/frames.csv",
        levels_md="results/studies/rib_segment/levels.md",
        fracture_png="results/studies/rib_segment/fracture_sites.png",
        stiffness_csv="results/studies/rib_segment/stiffness.csv",
    params:
        **ribwork_call("ribwork.models.rib_segment_report:rib_segment_report"),
        experiments=config["experiments"],
    log:
        "logs/studies/rib_segment_report.log",
    benchmark:
        "benchmarks/studies/rib_segment_report.tsv"
    script:
        CALL


# Mesh convergence: the compared levels on the mesh another configuration's meshing and thickness sections build
# from this workflow's surfaces and thickness atlas, against the same levels on this workflow's mesh.
RIB_SEGMENT_CONVERGENCE = RIB_SEGMENT.mesh_convergence
CONVERGENCE_DIR = "results/studies/rib_segment/mesh_convergence"
CONVERGENCE_LEVELS = [f"{level:02d}" for level in RIB_SEGMENT_CONVERGENCE.levels]
if CONVERGENCE_LEVELS:
    CONVERGENCE_CONFIG = load_config(repo_path(RIB_SEGMENT_CONVERGENCE.mesh_config))
    CONVERGENCE_RIB_VTUS = [f"{CONVERGENCE_DIR}/mesh/rib_{s}{n:02d}.vtu" for s in MESH_SIDES for n in MESH_LEVELS]

    use rule mesh_ribcage as rib_segment_convergence_mesh with:
        output:
            ribcage_vtu=f"{CONVERGENCE_DIR}/mesh/ribcage.vtu",
            rib_vtus=CONVERGENCE_RIB_VTUS,
            deck=f"{CONVERGENCE_DIR}/mesh/ribcage.k",
            parts_csv=f"{CONVERGENCE_DIR}/mesh/parts.csv",
            quality_csv=f"{CONVERGENCE_DIR}/mesh/quality.csv",
            counts_csv=f"{CONVERGENCE_DIR}/mesh/element_counts.csv",
            symmetry_csv=f"{CONVERGENCE_DIR}/mesh/symmetry.csv",
            timings_csv=f"{CONVERGENCE_DIR}/mesh/timings.csv",
        params:
            **ribwork_call("ribwork.meshing.ribcage:mesh_ribcage"),
            settings=CONVERGENCE_CONFIG["meshing"],
        log:
            "logs/studies/rib_segment_convergence_mesh.log",
        benchmark:
            "benchmarks/studies/rib_segment_convergence_mesh.tsv"

    use rule thickness_coordinates as rib_segment_convergence_coordinates with:
        input:
            rib_meshes=CONVERGENCE_RIB_VTUS,
        output:
            coordinates_csv=f"{CONVERGENCE_DIR}/thickness/rib_coordinates.csv",
            axis_csv=f"{CONVERGENCE_DIR}/thickness/centroidal_axes.csv",
            axis_points_csv=f"{CONVERGENCE_DIR}/thickness/centroidal_axis_points.csv",
        params:
            **ribwork_call("ribwork.thickness.mapping:map_coordinates"),
            settings=CONVERGENCE_CONFIG["thickness"],
        log:
            "logs/studies/rib_segment_convergence_coordinates.log",
        benchmark:
            "benchmarks/studies/rib_segment_convergence_coordinates.tsv"

    # the workflow's atlas (the thickness as a function of (s, t)) on the other mesh's cortical nodes
    use rule map_thickness as rib_segment_convergence_thickness with:
        input:
            atlas_csv=thickness_atlas_csv(),
            coordinates_csv=f"{CONVERGENCE_DIR}/thickness/rib_coordinates.csv",
            rib_meshes=CONVERGENCE_RIB_VTUS,
        output:
            nodal_csv=f"{CONVERGENCE_DIR}/thickness/nodal_thickness.csv",
            vtu=f"{CONVERGENCE_DIR}/thickness/ribcage_thickness.vtu",
            keyword_file=f"{CONVERGENCE_DIR}/thickness/rib_shell_thickness.k",
        params:
            **ribwork_call("ribwork.thickness.mapping:map_thickness"),
            settings=CONVERGENCE_CONFIG["thickness"],
        log:
            "logs/studies/rib_segment_convergence_thickness.log",
        benchmark:
            "benchmarks/studies/rib_segment_convergence_thickness.tsv"


def rib_segment_convergence_mesh_files(wildcards):
    """The mesh, thickness cards and (s, t) of the run's mesh: the other configuration's or the workflow's."""
    if wildcards.mesh == "other":
        return {"mesh_deck": f"{CONVERGENCE_DIR}/mesh/ribcage.k", "parts_csv": f"{CONVERGENCE_DIR}/mesh/parts.csv",
                "thickness_deck": f"{CONVERGENCE_DIR}/thickness/rib_shell_thickness.k",
                "rib_coordinates_csv": f"{CONVERGENCE_DIR}/thickness/rib_coordinates.csv"}
    return {"mesh_deck": "results/mesh/ribcage.k", "parts_csv": "results/mesh/parts.csv",
            "thickness_deck": "results/thickness/rib_shell_thickness.k",
            "rib_coordinates_csv": "results/thickness/rib_coordinates.csv"}


rule rib_segment_convergence_run:
    input:
        unpack(rib_segment_convergence_mesh_files),
        materials_csv=RIB_SEGMENT_MATERIALS,
    output:
        segment_deck=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/segment.k",
        frame_csv=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/frame.csv",
        curve_csv=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/curve.csv",
        energies_csv=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/energies.csv",
        fracture_csv=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/fracture.csv",
        summary_csv=f"{CONVERGENCE_DIR}/{{mesh}}/level_{{level}}/summary.csv",
    wildcard_constraints:
        mesh="other|workflow",
        level=r"\d\d",
    params:
        **ribwork_call("ribwork.models.rib_segment_convergence:run_convergence_case"),
        settings=MODELS,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=240,
    log:
        "logs/studies/rib_segment_convergence_{mesh}_{level}.log",
    benchmark:
        "benchmarks/studies/rib_segment_convergence_{mesh}_{level}.tsv"
    script:
        CALL


def _convergence_reuses_the_study(level):
    """Whether the workflow runs this level at the compared rate: its run is then the workflow mesh's (the same
    deck), else the convergence study runs it."""
    return level in RIB_SEGMENT_LEVELS and RIB_SEGMENT_CONVERGENCE.rate in RIB_SEGMENT_RATES


def _convergence_workflow_run(level, name):
    if _convergence_reuses_the_study(level):
        return f"results/studies/rib_segment/level_{level}/{RIB_SEGMENT_CONVERGENCE.rate}/{name}"
    return f"{CONVERGENCE_DIR}/workflow/level_{level}/{name}"


def _convergence_workflow_frame(level):
    if _convergence_reuses_the_study(level):
        return f"results/models/rib_segment/level_{level}/{RIB_SEGMENT_CONVERGENCE.rate}/frame.csv"
    return f"{CONVERGENCE_DIR}/workflow/level_{level}/frame.csv"


rule rib_segment_mesh_convergence:
    input:
        workflow_curves=[_convergence_workflow_run(level, "curve.csv") for level in CONVERGENCE_LEVELS],
        workflow_summaries=[_convergence_workflow_run(level, "summary.csv") for level in CONVERGENCE_LEVELS],
        workflow_frames=[_convergence_workflow_frame(level) for level in CONVERGENCE_LEVELS],
        other_curves=[f"{CONVERGENCE_DIR}/other/level_{level}/curve.csv" for level in CONVERGENCE_LEVELS],
        other_summaries=[f"{CONVERGENCE_DIR}/other/level_{level}/summary.csv" for level in CONVERGENCE_LEVELS],
        other_frames=[f"{CONVERGENCE_DIR}/other/level_{level}/frame.csv" for level in CONVERGENCE_LEVELS],
    output:
        convergence_csv="results/studies/rib_segment/mesh_convergence.csv",
        summary_md="results/studies/rib_segment/mesh_convergence.md",
        **({"figure_png": "results/studies/rib_segment/mesh_convergence.png"} if CONVERGENCE_LEVELS else {}),
    params:
        **ribwork_call("ribwork.models.rib_segment_convergence:compare_meshes"),
        settings=MODELS,
        mesh_config=RIB_SEGMENT_CONVERGENCE.mesh_config,
    log:
        "logs/studies/rib_segment_mesh_convergence.log",
    benchmark:
        "benchmarks/studies/rib_segment_mesh_convergence.tsv"
    script:
        CALL


if RIB_SEGMENT_LEVELS:
    REPORT_STAGE_INPUTS.extend(rules.rib_segment_report.output)
    REPORT_STAGE_INPUTS.extend(rules.rib_segment_mesh_convergence.output)
