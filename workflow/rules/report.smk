# The report: provenance, its tables, the rule graph picture, and the book build (last rule).
# REPORT (the `report` section) and REPORT_SETTINGS are read in common.smk: the surfaces stage renders at its width.

STAGE_MODULES = ("ribwork.surfaces", "ribwork.meshing", "ribwork.thickness", "ribwork.models", "ribwork.solver",
                 "ribwork.experiments", "ribwork.report")


rule provenance:
    input:
        verified=[verified(d) for d in local_datasets()],
    output:
        out_json="results/provenance.json",
    params:
        **ribwork_call("ribwork.provenance:write_provenance"),
        config=config,
        configfiles=CONFIG_FILES,
        package_path=str(PACKAGE_PATH),
        stage_modules=STAGE_MODULES,
    log:
        "logs/report/provenance.log",
    benchmark:
        "benchmarks/report/provenance.tsv"
    script:
        CALL


rule provenance_tables:
    input:
        provenance_json=rules.provenance.output.out_json,
    output:
        datasets_csv="results/report/datasets.csv",
        files_csv="results/report/data_files.csv",
        software_csv="results/report/software.csv",
        run_md="results/report/run_summary.md",
    params:
        **ribwork_call("ribwork.report.provenance_tables:write_provenance_tables"),
        package_path=str(PACKAGE_PATH),
    log:
        "logs/report/provenance_tables.log",
    benchmark:
        "benchmarks/report/provenance_tables.tsv"
    script:
        CALL


rule rule_graph:
    output:
        out_png="results/report/rule_graph.png",
        out_dot="results/report/rule_graph.dot",
    params:
        **ribwork_call("ribwork.report.rule_graph:write_rule_graph"),
        snakefile=str(REPO_DIR / "Snakefile"),
        workdir=str(Path.cwd()),
        configfiles=CONFIG_FILES,
    log:
        "logs/report/rule_graph.log",
    benchmark:
        "benchmarks/report/rule_graph.tsv"
    script:
        CALL


# The study's cost (wall time, CPU time, peak memory per rule and stage, critical path, projected
# wall time on N nodes) from the benchmark files of every job before it; it waits for everything
# the book shows, so only the book build comes later.
rule study_cost:
    input:
        measured_outputs=[*REPORT_STAGE_INPUTS, *rules.provenance_tables.output, *rules.rule_graph.output],
    output:
        rules_csv="results/report/study_cost_rules.csv",
        stages_csv="results/report/study_cost_stages.csv",
        projection_csv="results/report/study_cost_projection.csv",
        summary_md="results/report/study_cost.md",
    params:
        **ribwork_call("ribwork.report.study_time:write_study_cost"),
        snakefile=str(REPO_DIR / "Snakefile"),
        workdir=str(Path.cwd()),
        configfiles=CONFIG_FILES,
        settings=REPORT,
    log:
        "logs/report/study_cost.log",
    benchmark:
        "benchmarks/report/study_cost.tsv"
    script:
        CALL


# Findings boxes (docs/CONVENTIONS.md, "Report"): each chapter's first lines, written by
# ribwork.report.findings from the results the chapter shows; the introduction collects the
# first finding of every chapter from their JSON records.
FINDINGS_DIR = "results/report/findings"


def findings_output(chapter):
    return {"findings_md": f"{FINDINGS_DIR}/{chapter}.md", "findings_json": f"{FINDINGS_DIR}/{chapter}.json"}


rule findings_workflow:
    input:
        rule_graph_dot=rules.rule_graph.output.out_dot,
        provenance_json=rules.provenance.output.out_json,
    output:
        **findings_output("workflow"),
    params:
        **ribwork_call("ribwork.report.findings:workflow_findings"),
    log:
        "logs/report/findings_workflow.log",
    benchmark:
        "benchmarks/report/findings_workflow.tsv"
    script:
        CALL


rule findings_geometry:
    input:
        comparison_csv=rules.surface_figures.output.comparison_csv,
        clearance_csv=rules.surfaces.output.clearance_csv,
        provenance_csv=rules.surface_figures.output.provenance_csv,
    output:
        **findings_output("geometry"),
    params:
        **ribwork_call("ribwork.report.findings:geometry_findings"),
    log:
        "logs/report/findings_geometry.log",
    benchmark:
        "benchmarks/report/findings_geometry.tsv"
    script:
        CALL


rule findings_meshing:
    input:
        counts_csv=rules.mesh_ribcage.output.counts_csv,
        quality_csv=rules.mesh_ribcage.output.quality_csv,
    output:
        **findings_output("meshing"),
    params:
        **ribwork_call("ribwork.report.findings:meshing_findings"),
        limits=config["meshing"]["limits"],
    log:
        "logs/report/findings_meshing.log",
    benchmark:
        "benchmarks/report/findings_meshing.tsv"
    script:
        CALL


rule findings_thickness:
    input:
        comparison_csv=rules.table1.output.comparison_csv,
        axes_csv=rules.thickness_coordinates.output.axis_csv,
    output:
        **findings_output("thickness"),
    params:
        **ribwork_call("ribwork.report.findings:thickness_findings"),
    log:
        "logs/report/findings_thickness.log",
    benchmark:
        "benchmarks/report/findings_thickness.tsv"
    script:
        CALL


rule findings_solver:
    input:
        cases_csv=rules.solver_verification.output.cases_csv,
        throughput_csv=rules.solver_verification.output.throughput_csv,
    output:
        **findings_output("solver"),
    params:
        **ribwork_call("ribwork.report.findings:solver_findings"),
    log:
        "logs/report/findings_solver.log",
    benchmark:
        "benchmarks/report/findings_solver.tsv"
    script:
        CALL


rule findings_model:
    input:
        summary_csv=rules.model_ribcage.output.summary_csv,
        ties_csv=rules.model_ribcage.output.ties_csv,
        smoke_summary_csv=rules.model_smoke.output.summary_csv,
    output:
        **findings_output("model"),
    params:
        **ribwork_call("ribwork.report.findings:model_findings"),
    log:
        "logs/report/findings_model.log",
    benchmark:
        "benchmarks/report/findings_model.tsv"
    script:
        CALL


rule findings_rib_segment:
    input:
        ratings_csv="results/studies/rib_segment/ratings.csv",
        stiffness_csv="results/studies/rib_segment/stiffness.csv",
        convergence_csv="results/studies/rib_segment/mesh_convergence.csv",
    output:
        **findings_output("rib_segment"),
    params:
        **ribwork_call("ribwork.report.findings:rib_segment_findings"),
    log:
        "logs/report/findings_rib_segment.log",
    benchmark:
        "benchmarks/report/findings_rib_segment.tsv"
    script:
        CALL



rule findings_rib_ring:
    input:
        sensitivity_csv="results/studies/rib_ring/sensitivity.csv",
        rate_check_csv="results/studies/rib_ring/rate_check.csv",
    output:
        **findings_output("rib_ring"),
    params:
        **ribwork_call("ribwork.report.findings:rib_ring_findings"),
    log:
        "logs/report/findings_rib_ring.log",
    benchmark:
        "benchmarks/report/findings_rib_ring.tsv"
    script:
        CALL

rule findings_ribcage:
    input:
        study_csv=rules.ribcage_loading_report.output.study_csv,
    output:
        **findings_output("ribcage"),
    params:
        **ribwork_call("ribwork.report.findings:ribcage_findings"),
    log:
        "logs/report/findings_ribcage.log",
    benchmark:
        "benchmarks/report/findings_ribcage.tsv"
    script:
        CALL


rule findings_experiments:
    input:
        summary_csv=rules.experiment_summary.output.summary_csv,
    output:
        **findings_output("experiments"),
    params:
        **ribwork_call("ribwork.report.findings:experiments_findings"),
    log:
        "logs/report/findings_experiments.log",
    benchmark:
        "benchmarks/report/findings_experiments.tsv"
    script:
        CALL


rule findings_data:
    input:
        provenance_json=rules.provenance.output.out_json,
        datasets_csv=rules.provenance_tables.output.datasets_csv,
    output:
        **findings_output("data"),
    params:
        **ribwork_call("ribwork.report.findings:data_findings"),
    log:
        "logs/report/findings_data.log",
    benchmark:
        "benchmarks/report/findings_data.tsv"
    script:
        CALL


# Tables as the chapters show them (readable headers, units, parts and sides in words), copied
# from the stage tables, which keep their short names for the rules and tests that read them.
REPORT_TABLES_DIR = "results/report/tables"


rule report_tables_rib_segment:
    input:
        frames_csv="results/studies/rib_segment/frames.csv",
        ratings_csv="results/studies/rib_segment/ratings.csv",
        stiffness_csv="results/studies/rib_segment/stiffness.csv",
    output:
        frames_out=f"{REPORT_TABLES_DIR}/rib_segment_frames.csv",
        ratings_out=f"{REPORT_TABLES_DIR}/rib_segment_ratings.csv",
        stiffness_out=f"{REPORT_TABLES_DIR}/rib_segment_stiffness.csv",
    params:
        **ribwork_call("ribwork.report.tables:rib_segment_tables"),
    log:
        "logs/report/tables_rib_segment.log",
    benchmark:
        "benchmarks/report/tables_rib_segment.tsv"
    script:
        CALL



rule report_tables_rib_ring:
    input:
        sensitivity_csv="results/studies/rib_ring/sensitivity.csv",
        rate_check_csv="results/studies/rib_ring/rate_check.csv",
    output:
        sensitivity_out=f"{REPORT_TABLES_DIR}/rib_ring_sensitivity.csv",
        rate_check_out=f"{REPORT_TABLES_DIR}/rib_ring_rate_check.csv",
    params:
        **ribwork_call("ribwork.report.tables:rib_ring_tables"),
    log:
        "logs/report/tables_rib_ring.log",
    benchmark:
        "benchmarks/report/tables_rib_ring.tsv"
    script:
        CALL

rule report_tables_ribcage:
    input:
        study_csv=rules.ribcage_loading_report.output.study_csv,
        added_mass_csv=rules.ribcage_loading_report.output.added_mass_csv,
        hourglass_csv=rules.ribcage_loading_report.output.hourglass_csv,
    output:
        setup_out=f"{REPORT_TABLES_DIR}/ribcage_setup.csv",
        timing_out=f"{REPORT_TABLES_DIR}/ribcage_timing.csv",
        summary_out=f"{REPORT_TABLES_DIR}/ribcage_summary.csv",
        checks_out=f"{REPORT_TABLES_DIR}/ribcage_checks.csv",
        added_mass_out=f"{REPORT_TABLES_DIR}/ribcage_added_mass.csv",
        hourglass_out=f"{REPORT_TABLES_DIR}/ribcage_hourglass.csv",
    params:
        **ribwork_call("ribwork.report.tables:ribcage_tables"),
    log:
        "logs/report/tables_ribcage.log",
    benchmark:
        "benchmarks/report/tables_ribcage.tsv"
    script:
        CALL


rule report_tables_meshing:
    input:
        quality_csv=rules.mesh_ribcage.output.quality_csv,
        counts_csv=rules.mesh_ribcage.output.counts_csv,
        symmetry_csv=rules.mesh_ribcage.output.symmetry_csv,
    output:
        hex_quality_out=f"{REPORT_TABLES_DIR}/mesh_hex_quality.csv",
        shell_quality_out=f"{REPORT_TABLES_DIR}/mesh_shell_quality.csv",
        fidelity_out=f"{REPORT_TABLES_DIR}/mesh_fidelity.csv",
        counts_out=f"{REPORT_TABLES_DIR}/mesh_element_counts.csv",
        totals_out=f"{REPORT_TABLES_DIR}/mesh_totals.csv",
        symmetry_out=f"{REPORT_TABLES_DIR}/mesh_symmetry.csv",
    params:
        **ribwork_call("ribwork.report.tables:meshing_tables"),
    log:
        "logs/report/tables_meshing.log",
    benchmark:
        "benchmarks/report/tables_meshing.tsv"
    script:
        CALL


rule report_tables_geometry:
    input:
        comparison_csv=rules.surface_figures.output.comparison_csv,
    output:
        dimensions_out=f"{REPORT_TABLES_DIR}/rib_dimensions.csv",
        placement_out=f"{REPORT_TABLES_DIR}/rib_placement.csv",
    params:
        **ribwork_call("ribwork.report.tables:geometry_tables"),
    log:
        "logs/report/tables_geometry.log",
    benchmark:
        "benchmarks/report/tables_geometry.tsv"
    script:
        CALL


rule report_tables_rib_shapes:
    input:
        shape_csv=rules.geometry_comparison.output.out_csv,
    output:
        lengths_out=f"{REPORT_TABLES_DIR}/rib_shape_lengths.csv",
        peaks_out=f"{REPORT_TABLES_DIR}/rib_shape_peaks.csv",
        angles_out=f"{REPORT_TABLES_DIR}/rib_shape_angles.csv",
    params:
        **ribwork_call("ribwork.report.tables:rib_shape_tables"),
    log:
        "logs/report/tables_rib_shapes.log",
    benchmark:
        "benchmarks/report/tables_rib_shapes.tsv"
    script:
        CALL


rule report_tables_solver:
    input:
        cases_csv=rules.solver_verification.output.cases_csv,
        throughput_csv=rules.solver_verification.output.throughput_csv,
    output:
        cases_out=f"{REPORT_TABLES_DIR}/solver_cases.csv",
        throughput_out=f"{REPORT_TABLES_DIR}/solver_throughput.csv",
    params:
        **ribwork_call("ribwork.report.tables:solver_tables"),
    log:
        "logs/report/tables_solver.log",
    benchmark:
        "benchmarks/report/tables_solver.tsv"
    script:
        CALL


rule report_tables_thickness:
    input:
        table_csv=rules.table1.output.table_csv,
        by_side_csv=rules.table1.output.by_side_csv,
        comparison_csv=rules.table1.output.comparison_csv,
        axes_csv=rules.thickness_coordinates.output.axis_csv,
    output:
        table_out=f"{REPORT_TABLES_DIR}/table1.csv",
        by_side_out=f"{REPORT_TABLES_DIR}/table1_by_side.csv",
        comparison_out=f"{REPORT_TABLES_DIR}/table1_comparison.csv",
        axes_out=f"{REPORT_TABLES_DIR}/centroidal_axes.csv",
    params:
        **ribwork_call("ribwork.report.tables:thickness_tables"),
    log:
        "logs/report/tables_thickness.log",
    benchmark:
        "benchmarks/report/tables_thickness.tsv"
    script:
        CALL


# The chapters with a Findings box, in book order; a new chapter adds its findings rule above
# and its name here, and to INTRO_CHAPTERS if its first finding belongs in the introduction.
FINDINGS_CHAPTERS = ["workflow", "geometry", "meshing", "thickness", "model", "solver", "experiments",
                     "rib_segment", "rib_ring", "data"]
INTRO_CHAPTERS = ["geometry", "meshing", "thickness", "model", "solver", "experiments", "rib_segment", "rib_ring",
                  "data"]

# Chapters a configuration switches on (report/<name>.md, left out of report/_toc.yml): each is put into the
# table of contents after the chapter named, with its Findings box and its tables (its stage adds its own
# outputs to REPORT_STAGE_INPUTS under the same switch).
OPTIONAL_CHAPTERS = [("ribcage", "rib_ring")] if REPORT_SETTINGS.ribcage_loading else []
OPTIONAL_CHAPTER_INPUTS = [*rules.report_tables_ribcage.output] if REPORT_SETTINGS.ribcage_loading else []
for _chapter, _after in OPTIONAL_CHAPTERS:
    FINDINGS_CHAPTERS.insert(FINDINGS_CHAPTERS.index(_after) + 1, _chapter)
    INTRO_CHAPTERS.insert(INTRO_CHAPTERS.index(_after) + 1, _chapter)


rule report_toc:
    input:
        book_toc=str(REPO_DIR / "report" / "_toc.yml"),
    output:
        toc_yml="results/report/_toc.yml",
    params:
        **ribwork_call("ribwork.report.book:write_toc"),
        chapters=[list(pair) for pair in OPTIONAL_CHAPTERS],
    log:
        "logs/report/toc.log",
    benchmark:
        "benchmarks/report/toc.tsv"
    script:
        CALL


rule findings_intro:
    input:
        chapter_findings=[f"{FINDINGS_DIR}/{chapter}.json" for chapter in INTRO_CHAPTERS],
    output:
        findings_md=f"{FINDINGS_DIR}/intro.md",
    params:
        **ribwork_call("ribwork.report.findings:intro_findings"),
    log:
        "logs/report/findings_intro.log",
    benchmark:
        "benchmarks/report/findings_intro.tsv"
    script:
        CALL


rule report:
    input:
        sources=[str(p) for p in sorted((REPO_DIR / "report").glob("*.md"))]
        + [str(p) for p in sorted((REPO_DIR / "report" / "_static").glob("*"))]
        + [str(REPO_DIR / "report" / "_toc.yml"), str(REPO_DIR / "report" / "_config.yml")],
        chapter_inputs=[*rules.provenance_tables.output, *rules.rule_graph.output, *rules.study_cost.output,
                        *REPORT_STAGE_INPUTS,
                        *[f"{FINDINGS_DIR}/{chapter}.md" for chapter in ["intro", *FINDINGS_CHAPTERS]],
                        *rules.report_tables_geometry.output, *rules.report_tables_rib_shapes.output,
                        *rules.report_tables_rib_segment.output, *rules.report_tables_rib_ring.output,
                        *rules.report_tables_meshing.output,
                        *rules.report_tables_thickness.output, *rules.report_tables_solver.output,
                        *OPTIONAL_CHAPTER_INPUTS],
        **({"toc_yml": rules.report_toc.output.toc_yml} if OPTIONAL_CHAPTERS else {}),
    output:
        index_html="report/_build/html/index.html",
    params:
        **ribwork_call("ribwork.report.book:build_book"),
        book_src=str(REPO_DIR / "report"),
        book_dir="report",
    log:
        "logs/report/book.log",
    benchmark:
        "benchmarks/report/book.tsv"
    script:
        CALL
