"""The "Findings" box at the top of each report chapter: the few numbers a reader came for.

Each chapter has one function here that reads the results its chapter shows and returns its
findings; :func:`write_findings` turns them into a MyST admonition (the chapter
``{include}``\\ s it first) and a JSON record, from which the introduction collects the first
finding of every chapter. A finding states what was measured, the value, what it is held
against (the paper, an experiment, a stated limit) and, where there is a target, whether it
is met. Nothing here is typed in: every value is read from a results file.
"""
from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.atomic import write_text
from ribwork.errors import RibworkInputError
from ribwork.report.tables import MODEL_NAMES


@dataclass(frozen=True)
class Finding:
    """One line of a Findings box."""

    label: str            # what was measured, e.g. "Table 1"
    value: str            # the result, e.g. "58 of 78 statistics"
    against: str          # the reference, e.g. "within their tolerance of the paper's values"
    met: bool | None = None  # the target met (True), missed (False), or no target (None)


DATASET_NAMES = {"kindig2009": "Kindig (2009)", "kang2020": "Kang et al. (2020)", "kent2004": "Kent et al. (2004)"}

_VERDICT = {True: " **Met.**", False: " **Not met.**", None: ""}


def findings_markdown(findings: list[Finding], title: str = "Findings") -> str:
    """A MyST admonition listing ``findings``, one bullet each."""
    if not findings:
        raise RibworkInputError("a Findings box needs at least one finding")
    lines = [f"```{{admonition}} {title}", ":class: tip findings", ""]
    for f in findings:
        lines.append(f"- {f.label}: **{f.value}** {f.against}.{_VERDICT[f.met]}")
    lines.append("```")
    return "\n".join(lines) + "\n"


def write_findings(chapter: str, title: str, findings: list[Finding], findings_md: str | Path,
                   findings_json: str | Path) -> None:
    """Write a chapter's Findings box (Markdown to include) and its record (JSON, for the intro)."""
    write_text(findings_md, findings_markdown(findings))
    record = {"chapter": chapter, "title": title, "findings": [asdict(f) for f in findings]}
    write_text(findings_json, json.dumps(record, indent=2) + "\n")


def read_findings(findings_json: str | Path) -> dict:
    return json.loads(Path(findings_json).read_text(encoding="utf-8"))


def _signed(value: float, digits: int) -> str:
    """``+4.1`` or ``−2.3`` (a true minus sign, as in the text)."""
    return f"{value:+.{digits}f}".replace("-", "\u2212")


def _count(n: int, total: int) -> str:
    return f"{n} of {total}"


def _read_csv(path: str | Path, columns: list[str]) -> pd.DataFrame:
    table = pd.read_csv(path)
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise RibworkInputError(f"{path}: missing column(s) {', '.join(missing)} for the Findings box; "
                                "rerun the rule that writes it")
    return table


# --------------------------------------------------------------------------------------------
# One function per chapter (the rules in workflow/rules/report.smk call these).
# --------------------------------------------------------------------------------------------

def geometry_findings(comparison_csv: str, clearance_csv: str, provenance_csv: str,
                      findings_md: str, findings_json: str, tolerance_percent: float = 1.0) -> None:
    """The rib shape's inputs measured back on the ribs against its source table, overlaps, and
    how much of the input is estimated."""
    from ribwork.surfaces.figures import SHAPE_SOURCES

    comp = _read_csv(comparison_csv, ["rib"])
    shape = str(comp["rib shape"].iloc[0]) if "rib shape" in comp.columns else "hutchinson"
    worst = {c[:-len(" error (%)")]: float(comp[c].abs().max()) for c in comp.columns if c.endswith(" error (%)")}
    if not worst:
        raise RibworkInputError(f"{comparison_csv}: no '<quantity> error (%)' columns; rebuild it with the surface "
                                "figures rule (ribwork.surfaces.figures.dimension_table)")
    clear = _read_csv(clearance_csv, ["vertices_inside", "min_distance_mm", "kind"])
    overlapping = int((clear["vertices_inside"] > 0).sum())
    ribs = clear[clear["kind"] == "neighbour rib"]["min_distance_mm"]
    prov = _read_csv(provenance_csv, ["read in a source (A)", "derived from A", "estimate (B)"])
    read = int(prov["read in a source (A)"].sum() + prov["derived from A"].sum())
    total = read + int(prov["estimate (B)"].sum())
    findings = [
        Finding("Rib shape inputs (" + ", ".join(worst) + ")",
                "largest error " + ", ".join(f"{e:.2f} %" for e in worst.values()),
                f"over the {len(comp)} left ribs against {SHAPE_SOURCES.get(shape, shape)} "
                f"(limit {tolerance_percent:g} %)", max(worst.values()) <= tolerance_percent),
        Finding("Parts that overlap", _count(overlapping, len(clear)),
                "checked pairs" + (f"; smallest gap between neighbouring ribs {ribs.min():.2f} mm"
                                   if len(ribs) else ""), overlapping == 0),
        Finding("Geometry values from a source", _count(read, total),
                "read in the literature or derived from it; the rest are estimates (the surfaces are a "
                "stand-in, not the paper's GHBMC geometry)"),
    ]
    write_findings("geometry", "The geometry", findings, findings_md, findings_json)


def meshing_findings(counts_csv: str, quality_csv: str, findings_md: str, findings_json: str,
                     limits: dict) -> None:
    """Element counts against the paper's, the worst quality figures and the fidelity to the surfaces."""
    counts = _read_csv(counts_csv, ["part", "hexahedra", "quadrilaterals", "triangles"])
    total = counts[counts["part"] == "total"].iloc[0]
    paper = counts[counts["part"].str.startswith("paper")].iloc[0]

    def versus(column: str) -> str:
        return f"{int(total[column]):,} {column} ({_signed(100 * (total[column] / paper[column] - 1), 0)} %)"

    quality = pd.read_csv(quality_csv)
    deformable = quality[~quality["part"].str.startswith("vertebra")]
    hex_sj = float(deformable["hex_sj_min"].min())
    quad_sj = float(deformable["quad_sj_min"].min())
    aspect = float(deformable[["hex_ar_max", "quad_ar_max"]].max().max())
    warp = float(deformable["quad_warp_max"].max())
    findings = [
        Finding("Elements", f"{versus('hexahedra')} and {versus('quadrilaterals')}",
                f"against the paper's {int(paper['hexahedra']):,} and {int(paper['quadrilaterals']):,}"),
        Finding("Worst element quality",
                f"scaled Jacobian {hex_sj:.2f} (hex), {quad_sj:.2f} (quad); aspect ratio {aspect:.1f}; "
                f"warpage {warp:.1f}°",
                f"(worst over the deformable parts) against the limits {limits['hex_min_scaled_jacobian']:g}, "
                f"{limits['quad_min_scaled_jacobian']:g}, {limits['max_aspect_ratio']:g} and "
                f"{limits['max_warpage_deg']:g}°",
                hex_sj >= limits["hex_min_scaled_jacobian"] and quad_sj >= limits["quad_min_scaled_jacobian"]
                and aspect <= limits["max_aspect_ratio"] and warp <= limits["max_warpage_deg"]),
    ]
    if "dist_p95_mm" in quality.columns:
        swept = quality[quality["part"].str.match(r"^(rib|cartilage|sternum)") & quality["dist_p95_mm"].notna()]
        if len(swept):
            p95 = float(swept["dist_p95_mm"].max())
            dmax = float(swept["dist_max_mm"].max())
            findings.append(Finding(
                "Mesh surface against the input surface",
                f"{p95:.3f} mm at the 95th percentile, {dmax:.3f} mm at most",
                f"(worst of the {len(swept)} ribs, cartilages and sternum) against the limits "
                f"{limits['p95_distance_mm']:g} and {limits['max_distance_mm']:g} mm",
                p95 <= limits["p95_distance_mm"] and dmax <= limits["max_distance_mm"]))
    write_findings("meshing", "Multi-block hex meshing", findings, findings_md, findings_json)


def thickness_findings(comparison_csv: str, axes_csv: str, findings_md: str, findings_json: str) -> None:
    """Table 1 against the paper and the centroidal axes' convergence."""
    comp = _read_csv(comparison_csv, ["rib", "statistic", "paper", "ribwork", "within_tolerance", "target"])
    targets = comp[comp["target"].astype(bool)]
    per_rib = targets[targets["rib"].astype(str) != "all"]
    whole = comp[(comp["rib"].astype(str) == "all") & (comp["statistic"] == "weighted_mean")].iloc[0]
    axes = pd.read_csv(axes_csv)
    converged = axes[[c for c in axes.columns if c.startswith("converged")][0]].astype(bool)
    findings = [
        Finding("Table 1", f"{_count(int(per_rib['within_tolerance'].sum()), len(per_rib))} per-rib statistics",
                "within their tolerance of the paper's (means 5 %, standard deviations 15 %, range ends 10 %; "
                "by calibration of a stand-in atlas, not a validation)",
                bool(per_rib["within_tolerance"].all())),
        Finding("Whole-ribcage mean thickness",
                f"{whole['ribwork']:.3f} mm area-weighted ({_signed(100 * (whole['ribwork'] / whole['paper'] - 1), 1)} %)",
                f"against the paper's {whole['paper']:.2f} mm (tolerance 5 %)", bool(whole["within_tolerance"])),
        Finding("Centroidal axes converged", _count(int(converged.sum()), len(converged)),
                "ribs (both sides), to the configured tolerance", bool(converged.all())),
    ]
    write_findings("thickness", "Cortical thickness mapping and Table 1", findings, findings_md, findings_json)


def solver_findings(cases_csv: str, throughput_csv: str, findings_md: str, findings_json: str,
                    target_cycles_per_second: float = 1.5e6, target_speedup: float = 1.7) -> None:
    """Verification cases passed, and the throughput of the time loop."""
    cases = _read_csv(cases_csv, ["case", "passed"])
    passed = cases["passed"].astype(str).str.lower() == "true"
    by_case = passed.groupby(cases["case"]).all()
    findings = [
        Finding("Verification cases passed", _count(int(by_case.sum()), len(by_case)),
                f"against analytic or textbook answers ({_count(int(passed.sum()), len(passed))} checked quantities "
                "within their tolerance)", bool(by_case.all())),
    ]
    throughput = pd.read_csv(throughput_csv)
    rate = [c for c in throughput.columns if "per_second" in c or "cycles/s" in c]
    if rate and "threads" in throughput.columns:
        one = throughput[(throughput["threads"] == 1) & ~throughput["model"].str.startswith("control")]
        slowest = one.loc[one[rate[0]].idxmin()]
        model = MODEL_NAMES.get(slowest["model"], str(slowest["model"]).replace("_", " "))
        findings.append(Finding(
            "Slowest element type, 1 thread", f"{slowest[rate[0]] / 1e6:.2f} million element-cycles/s",
            f"({model}) against the target of {target_cycles_per_second / 1e6:g} million, on the "
            "machine that ran the workflow", bool(slowest[rate[0]] >= target_cycles_per_second)))
        many = throughput[throughput["threads"] > 1]
        if "speedup" in throughput.columns and len(many):
            models = many[~many["model"].str.startswith("control")]
            control = many[many["model"].str.startswith("control")]["speedup"]
            threads = int(many["threads"].max())
            findings.append(Finding(
                f"Speed-up on {threads} threads", f"{models['speedup'].min():.2f}× at least",
                f"against the target of {target_speedup:g}×"
                + (f" (the control loop reached {control.max():.2f}×: what the machine gave the run)"
                   if len(control) else ""), bool(models["speedup"].min() >= target_speedup)))
    write_findings("solver", "The explicit solver", findings, findings_md, findings_json)


def model_findings(summary_csv: str, ties_csv: str, smoke_summary_csv: str, findings_md: str,
                   findings_json: str) -> None:
    """What the whole-ribcage model is made of, how its smoke run balanced, what a millisecond costs."""
    summary = _read_csv(summary_csv, ["part_id", "kind", "elements", "mass_kg", "added_mass_kg"])
    ties = _read_csv(ties_csv, ["tied_nodes", "slave_nodes"])
    smoke = _read_csv(smoke_summary_csv, ["simulated_ms", "cycles", "max_balance_error", "energy_tolerance",
                                          "stable", "seconds_per_ms", "threads"]).iloc[0]
    mass = float(summary["mass_kg"].sum())
    added = float(summary["added_mass_kg"].sum())
    tied, slaves = int(ties["tied_nodes"].sum()), int(ties["slave_nodes"].sum())
    stable = str(smoke["stable"]).lower() == "true"
    findings = [
        Finding("Whole-ribcage model", f"{len(summary)} parts, {int(summary['elements'].sum()):,} elements, "
                f"{mass:.2f} kg", f"from the mesh, the thickness cards and data/materials (mass scaling adds "
                f"{100 * added / mass:.2f} % of the mass)"),
        Finding("Smoke run energy balance", f"{100 * float(smoke['max_balance_error']):.2f} % of the external work",
                f"at most, over {float(smoke['simulated_ms']):g} ms ({int(smoke['cycles'])} cycles; limit "
                f"{100 * float(smoke['energy_tolerance']):g} %{'' if stable else ', the run went unstable'})",
                stable and float(smoke["max_balance_error"]) <= float(smoke["energy_tolerance"])),
        Finding("One simulated millisecond", f"{float(smoke['seconds_per_ms']):,.0f} s",
                f"of wall time on {int(smoke['threads'])} thread(s), on the machine that ran the workflow"),
        Finding("Cartilage end nodes tied", f"{_count(tied, slaves)}",
                "(the others lie outside the face they meet: the cartilage and rib end sections do not match)",
                tied == slaves),
    ]
    write_findings("model", "The model", findings, findings_md, findings_json)


def rib_segment_findings(ratings_csv: str, stiffness_csv: str, findings_md: str, findings_json: str,
                         convergence_csv: str | None = None, min_inside: float = 0.9, min_iso: float = 0.8) -> None:
    """The rib-segment runs against the Kindig (2009) corridors: how many blind levels meet the
    issue's target (inside the corridor over 90 % of the curve and ISO/TS 18571 >= 0.8), the
    ratings per level, the force at the corridor's end, fractures; and the mesh convergence
    (``convergence_csv``) where levels were compared."""
    ratings = _read_csv(ratings_csv, ["level", "rate", "iso18571", "corridor_fraction", "calibrated",
                                      "final_displacement_mm", "corridor_end_mm", "corridor_end_force_kN",
                                      "fracture_displacement_mm", "status"])
    rated = ratings[ratings["iso18571"].notna() & ratings["status"].astype(str).str.startswith("rated")]
    blind = rated[~rated["calibrated"].astype(str).str.lower().eq("true")]
    meets = blind[(blind["corridor_fraction"] >= min_inside) & (blind["iso18571"] >= min_iso)]
    per_level = ", ".join(f"rib {int(r.level)} {str(r.rate).replace('_', '-')} {r.iso18571:.2f}"
                          for r in rated.sort_values(["level", "rate"]).itertuples())
    broke = ratings["fracture_displacement_mm"].notna().sum()
    findings = [
        Finding("Blind levels within their corridor", f"{_count(len(meets), len(blind))}",
                f"rated runs inside the corridor over {100 * min_inside:g} % of the curve with ISO/TS 18571 "
                f"≥ {min_iso:g} (the target: 7 of 8 blind levels, dynamic)", bool(len(blind)) and len(meets) >= 7),
        Finding("ISO/TS 18571 rating", per_level or "no run reached its corridor's end",
                "against the characteristic average of the Kindig (2009) corridor"),
        Finding("Runs that broke", f"{_count(int(broke), len(ratings))}",
                "eroded an element before the end of their run (the tests broke every rib)"),
        Finding("Runs rated in full", _count(len(rated), len(ratings)),
                "(the others are shortened, failed or have no corridor: their status is in the ratings table)"),
    ]
    stiffness = _read_csv(stiffness_csv, ["level", "rate", "model_N_per_mm", "corridor_N_per_mm", "beam_N_per_mm",
                                          "model_to_corridor", "model_to_beam"])
    measured = stiffness[stiffness["model_to_corridor"].notna() & stiffness["model_to_beam"].notna()]
    if len(measured):
        to_test, to_beam = measured["model_to_corridor"], measured["model_to_beam"]
        findings.append(Finding(
            "Initial stiffness, model / test", f"{to_test.min():.2f}-{to_test.max():.2f}",
            f"over {len(measured)} run(s); the same runs carry {to_beam.min():.2f}-{to_beam.max():.2f} of what beam "
            "theory gives on the model's own section: a miss lies in the geometry, thickness or material, not in "
            "the solver", bool(((to_test - 1).abs() <= 0.2).all())))
    from ribwork.models.rib_segment_report import stiffness_ratio

    ratio = stiffness_ratio(stiffness)
    if ratio["model"] == ratio["model"]:
        findings.append(Finding("Rib 2 / rib 3 initial stiffness", f"{ratio['model']:.2f}",
                                f"(the corridors' averages {ratio['corridors']:.2f}; Kindig 2011 found 3-4)",
                                3.0 <= ratio["model"] <= 4.0))
    convergence = _read_csv(convergence_csv, ["level", "displacement_mm", "force_difference_fraction", "tolerance",
                                              "within_tolerance"]) if convergence_csv else pd.DataFrame()
    if len(convergence):
        within = convergence["within_tolerance"].astype(str).str.lower().eq("true")
        per_level = ", ".join(f"rib {int(r.level)} {100 * r.force_difference_fraction:.1f} %"
                              for r in convergence.itertuples())
        findings.append(Finding("Mesh convergence, force at D = "
                                f"{convergence['displacement_mm'].max():g} mm",
                                f"{per_level}", f"between the workflow's mesh and a coarser one (target: within "
                                f"{100 * convergence['tolerance'].max():g} %)", bool(within.all())))
    write_findings("rib_segment", "Rib-segment validation", findings, findings_md, findings_json)


def experiments_findings(summary_csv: str, findings_md: str, findings_json: str) -> None:
    """Corridors built per dataset, and whether each published average lies in its own corridor."""
    summary = _read_csv(summary_csv, ["dataset", "corridor", "method", "n", "average_inside_fraction"])
    built = summary.groupby("dataset", sort=False).size()
    kindig = summary[summary["dataset"] == "kindig2009"]
    inside = kindig["average_inside_fraction"].astype(float) >= 1.0
    kent = summary[summary["dataset"] == "kent2004"]
    findings = [
        Finding("Corridors built", f"{len(summary)}",
                "(" + ", ".join(f"{n} {DATASET_NAMES.get(name, name)}" for name, n in built.items())
                + ") from the digitised experiments"),
        Finding("Kindig (2009) rib levels whose published average lies inside its own corridor",
                _count(int(inside.sum()), len(kindig)),
                "(a check of the digitisation"
                + (f"; the lowest share inside is {kindig['average_inside_fraction'].min():.2f}"
                   if not inside.all() else "") + ")"),
    ]
    if len(kent):
        specimens = pd.to_numeric(kent["n"], errors="coerce")
        findings.append(Finding("Kent (2004) raw specimen curves per loading",
                                f"{int(specimens.min())}-{int(specimens.max())}",
                                "behind each of its corridors (Lessley and arc-length methods)"))
    write_findings("experiments", "Experimental targets and corridors", findings, findings_md, findings_json)


def data_findings(provenance_json: str, datasets_csv: str, findings_md: str, findings_json: str) -> None:
    """Datasets and files checked, how many are stand-ins, and the code version of the run."""
    record = json.loads(Path(provenance_json).read_text(encoding="utf-8"))
    datasets = _read_csv(datasets_csv, ["dataset", "kind", "files", "where"])
    stand_ins = datasets[datasets["kind"].str.contains("synthetic-stand-in")]
    git = record["code"]["git"]
    state = {True: "with uncommitted changes", False: "clean", None: "state unknown"}[git.get("dirty")]
    findings = [
        Finding("Datasets that are stand-ins", _count(len(stand_ins), len(datasets)),
                (f"({', '.join(stand_ins['dataset'])}), " if len(stand_ins) else "")
                + "built from published statistics for data that are not public"),
        Finding("Input files checked against their sha256 before use", f"{len(record['data'])}",
                f"in {len(datasets)} datasets, {int((datasets['where'] != 'data/').sum())} of them "
                "retrieved from external sources"),
        Finding("Code", f"git commit {(git.get('commit') or 'none')[:12]}", f"({state})"),
    ]
    write_findings("data", "Data and provenance", findings, findings_md, findings_json)


def workflow_findings(rule_graph_dot: str, provenance_json: str, findings_md: str, findings_json: str) -> None:
    """How many rules the run's graph has, and the configuration it ran."""
    dot = Path(rule_graph_dot).read_text(encoding="utf-8")
    labels = re.findall(r'^\s*\d+\[label = "(\w+)"', dot, flags=re.MULTILINE)
    rules = [name for name in labels if name != "all"]
    record = json.loads(Path(provenance_json).read_text(encoding="utf-8"))
    config = record["configuration"]
    findings = [
        Finding("Rules", f"{len(rules)}", "in the rule graph of this run, each calling one function of ribwork"),
        Finding("Configuration", f"{config['name']}",
                f"({', '.join(Path(f).name for f in config['files'])}), recorded with the run"),
    ]
    write_findings("workflow", "The workflow", findings, findings_md, findings_json)


def intro_findings(chapter_findings: list[str], findings_md: str) -> None:
    """The introduction's box: the first finding of every chapter, linked to its chapter."""
    lines = []
    for path in chapter_findings:
        record = read_findings(path)
        first = Finding(**record["findings"][0])
        lines.append(Finding(f"{{doc}}`{record['chapter']}` — {first.label}",
                             first.value, first.against, first.met))
    write_text(findings_md, findings_markdown(lines, title="Findings, chapter by chapter"))


def rib_ring_findings(sensitivity_csv: str, rate_check_csv: str, findings_md: str, findings_json: str,
                      max_cpu_seconds: float = 300.0) -> None:
    """The rib-ring one-at-a-time study against the paper's Figure 7: how many of the six force ratios lie within
    a factor 1.5 of the paper's, the order of the three effects, the cartilage ÷100 ratio, the quasi-static check
    and the cost of one run."""
    table = _read_csv(sensitivity_csv, ["parameter", "factor", "ratio_to_baseline", "paper_ratio",
                                        "within_factor_1_5", "effect_log10", "paper_effect_log10", "status"])
    check = _read_csv(rate_check_csv, ["case", "final_force_kN", "quasi_static", "quasi_static_from_mm",
                                        "kinetic_limit", "cpu_seconds"])
    within = int(table["within_factor_1_5"].astype(str).str.lower().eq("true").sum())
    effects = table.groupby("parameter", sort=False)[["effect_log10", "paper_effect_log10"]].first()
    order = list(effects["effect_log10"].sort_values(ascending=False, na_position="last").index)
    paper_order = list(effects["paper_effect_log10"].sort_values(ascending=False).index)

    def words(names):
        return " > ".join(n.replace("_", " ") for n in names)

    findings = [
        Finding("Force ratios within a factor 1.5 of the paper's", _count(within, len(table)),
                "of the one-at-a-time runs (ratio to the baseline within ×1.5 of Figure 7's)",
                within == len(table) and len(table) > 0),
        Finding("Order of the effects", words(order),
                f"(log range of each parameter's two ratios) against the paper's {words(paper_order)}",
                bool(order == paper_order and effects["effect_log10"].notna().all())),
    ]
    soft = table[(table["parameter"] == "cartilage_modulus") & (table["factor"] < 1)]
    if len(soft):
        r, paper = float(soft["ratio_to_baseline"].iloc[0]), float(soft["paper_ratio"].iloc[0])
        findings.append(Finding("Cartilage modulus ÷100", f"{100 * r:.3g} % of the baseline force" if r == r
                                else "no value (failed run)", f"against the paper's {100 * paper:.3g} %",
                                bool(r == r and 1 / 1.5 <= r / paper <= 1.5)))
    base = check[check["case"] == "baseline"].iloc[0]
    since, limit = float(base["quasi_static_from_mm"]), f"{100 * float(base['kinetic_limit']):g} %"
    settled = (f"kinetic under {limit} of internal energy from {since:.1f} mm of travel" if np.isfinite(since)
               else f"kinetic energy above {limit} of internal energy at the end of the travel")
    kinetic_ok = str(base["quasi_static"]).lower() == "true"
    if "force_change_vs_baseline" in check and len(check) == 2:
        change = float(check["force_change_vs_baseline"].iloc[1])
        tolerance = float(check["tolerance"].iloc[1])
        findings.append(Finding("Quasi-static check", f"{settled}, {100 * change:+.2g} % final force at half the "
                                "time scale", f"against: settled before the final force's window, and "
                                f"±{100 * tolerance:g} %", bool(kinetic_ok and abs(change) <= tolerance)))
    else:
        findings.append(Finding("Kinetic / internal energy", settled,
                                f"against: under {limit} before the final force's window (no half-time-scale run "
                                "in this configuration)", kinetic_ok))
    findings.append(Finding("Cost of the baseline run", f"{float(base['cpu_seconds']):.0f} s CPU",
                            f"on one thread, against the target of {max_cpu_seconds:g} s",
                            bool(float(base["cpu_seconds"]) <= max_cpu_seconds)))
    write_findings("rib_ring", "Rib-ring validation and sensitivity", findings, findings_md, findings_json)


def ribcage_findings(study_csv: str, findings_md: str, findings_json: str) -> None:
    """The whole-ribcage point loading: per site its stiffness beside the intact-cadaver range (no target: the
    eviscerated ribcage is a different specimen), then whether the runs reached their travel, balanced their
    energy, stayed quasi-static and kept the ribs' added mass under its limit, and what its hourglass energy is."""
    study = _read_csv(study_csv, ["site", "stiffness_N_per_mm", "fit_from_mm", "fit_to_mm", "literature_low_N_per_mm",
                                  "literature_high_N_per_mm", "reached_target", "displacement_mm", "depth_fraction",
                                  "target_displacement_mm", "max_balance_error", "energy_tolerance",
                                  "quasi_static_from_mm", "quasi_static", "kinetic_limit", "ribs_added_mass_fraction",
                                  "rib_added_mass_limit", "run_end_hourglass_over_internal",
                                  "run_end_bending_hourglass_share"])

    def yes(column):
        return study[column].astype(str).str.lower().eq("true")

    findings = []
    for r in study.itertuples():
        k = float(r.stiffness_N_per_mm)
        findings.append(Finding(f"Stiffness at the {r.site.replace('_', ' ')}",
                                f"{k:.3g} N/mm" if k == k else "no value (too few samples to fit)",
                                f"(fitted from {r.fit_from_mm:.3g} to {r.fit_to_mm:.3g} mm of plate travel) beside the "
                                f"{r.literature_low_N_per_mm:g}-{r.literature_high_N_per_mm:g} N/mm of intact cadavers "
                                "(Cavanaugh et al. 1988), a different specimen from an eviscerated ribcage"))
    reached = int(yes("reached_target").sum())
    fractions = "/".join(f"{100 * f:g}" for f in sorted(set(study["depth_fraction"].astype(float))))
    findings.append(Finding(f"Runs reaching {fractions} % of the chest depth", _count(reached, len(study)),
                            "(" + ", ".join(f"{r.displacement_mm:.3g} of {r.target_displacement_mm:.3g} mm"
                                            for r in study.itertuples()) + ")", reached == len(study)))
    worst = float(study["max_balance_error"].max())
    findings.append(Finding("Energy balance error, largest", f"{100 * worst:.2g} %",
                            f"against the limit {100 * float(study['energy_tolerance'].max()):g} %",
                            bool(worst <= float(study["energy_tolerance"].min()))))
    limit = float(study["kinetic_limit"].min())
    settled = "; ".join(f"{r.site.replace('_', ' ')}: " + (f"{r.quasi_static_from_mm:.3g} mm"
                                                         if r.quasi_static_from_mm == r.quasi_static_from_mm
                                                         else "never (still above it at the end)")
                        for r in study.itertuples())
    findings.append(Finding(f"Travel from which kinetic energy stays under {100 * limit:g} % of the internal energy",
                            settled, "against the start of the stiffness window ("
                            + "; ".join(f"{r.fit_from_mm:.3g} mm" for r in study.itertuples()) + ")",
                            bool(yes("quasi_static").all())))
    ribs = float(study["ribs_added_mass_fraction"].max())
    findings.append(Finding("Mass added to the ribs by mass scaling, largest", f"{100 * ribs:.3g} % of their mass",
                            f"against the limit {100 * float(study['rib_added_mass_limit'].min()):g} %",
                            bool(ribs <= float(study["rib_added_mass_limit"].min()))))
    named = len(study) > 1
    findings.append(Finding(
        "Hourglass energy at the end of the run",
        "; ".join((f"{r.site.replace('_', ' ')}: " if named else "") + f"{100 * r.run_end_hourglass_over_internal:.3g} "
                  "% of the deformable parts' internal energy" for r in study.itertuples()),
        "(" + "; ".join(f"{100 * r.run_end_bending_hourglass_share:.3g} %" for r in study.itertuples())
        + " of it is the bending strain energy of elastic hexahedra under type-6 control with QM 1, "
        "Belytschko-Bindeman assumed strain: strain energy that one-point integration leaves out, not an artificial "
        "stiffness, and counted in the structure's own stiffness; the rest is the work of the other parts' artificial "
        "hourglass control)"))
    write_findings("ribcage", "Whole-ribcage loading", findings, findings_md, findings_json)
