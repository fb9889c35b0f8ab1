"""Read and check the versioned geometry tables in ``data/geometry/``.

The tables are long-format CSVs (one number per row, with its ``unit``, ``tag`` and
``source``), documented in ``data/geometry/README.md``. This module only reads and
validates them; it knows nothing about how the ribcage is built.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.errors import RibworkInputError

RIB_LEVELS = tuple(range(1, 13))
VERTEBRAE = tuple(f"T{n}" for n in range(1, 13))
TRUE_RIBS = tuple(range(1, 8))
FALSE_RIBS = (8, 9, 10)
FLOATING_RIBS = (11, 12)

GEOMETRY_FILES = ("rib_levels.csv", "rib_section_variation.csv", "spine.csv", "sternum.csv")

_RIB_QUANTITIES = {
    # quantity: (unit, levels that need it)
    "arc_length": ("mm", RIB_LEVELS),
    "chord": ("mm", RIB_LEVELS),
    "arc_height": ("mm", RIB_LEVELS),
    "section_height_mid": ("mm", RIB_LEVELS),
    "section_width_mid": ("mm", RIB_LEVELS),
    "section_roll": ("deg", RIB_LEVELS),
    "twist": ("mm", RIB_LEVELS),
    "cartilage_length": ("mm", RIB_LEVELS),
    "cartilage_height": ("mm", RIB_LEVELS),
    "cartilage_width": ("mm", RIB_LEVELS),
    "lateral_swing": ("deg", FLOATING_RIBS),
    "bulge_declination": ("deg", TRUE_RIBS + FALSE_RIBS),
    "cartilage_elevation": ("deg", TRUE_RIBS + FALSE_RIBS),
    "sternal_attachment": ("mm", TRUE_RIBS),
    "attachment_fraction": ("1", FALSE_RIBS),
    "pump_handle": ("deg", FLOATING_RIBS),
    "bucket_handle": ("deg", FLOATING_RIBS),
    # optional (no level needs them; defaults in ribwork.surfaces.build / placement)
    "cartilage_blend_fraction": ("1", ()),
    "cartilage_arrival_elevation": ("deg", ()),
}
_SPINE_LEVEL_QUANTITIES = {"body_height": "mm", "body_width": "mm", "body_depth": "mm"}
_SPINE_GLOBAL_QUANTITIES = {
    "kyphosis": "deg", "posterior_element_length": "mm", "posterior_element_width": "mm",
    "posterior_element_height_fraction": "1", "costovertebral_gap": "mm",
    "costovertebral_posterior_offset": "1",
}
_STERNUM_QUANTITIES = {
    "manubrium_length": "mm", "body_length": "mm", "xiphoid_length": "mm",
    "manubrium_width_top": "mm", "manubrium_width_bottom": "mm", "body_width_max": "mm",
    "body_width_bottom": "mm", "xiphoid_width_top": "mm", "xiphoid_width_tip": "mm",
    "manubrium_thickness": "mm", "body_thickness": "mm", "xiphoid_thickness": "mm",
    "inclination": "deg", "jugular_notch_level": "thoracic level", "inlet_depth": "mm",
}
_PROVENANCE_TAGS = {"A", "B", "derived"}


@dataclass(frozen=True)
class GeometryTables:
    """The geometry dataset as plain dictionaries (all lengths mm, angles deg)."""

    rib: dict[int, dict[str, float]]
    """rib[level][quantity] -> value, e.g. ``rib[6]["arc_length"]``."""
    section_variation: pd.DataFrame
    """columns s, height_factor, width_factor (s = 0 head, 1 costochondral end)."""
    vertebra: dict[str, dict[str, float]]
    """vertebra["T1"][quantity] -> value (body_height, body_width, body_depth, disc_height_below)."""
    spine: dict[str, float]
    """spine-wide values (kyphosis, posterior element, costovertebral offsets)."""
    sternum: dict[str, float]
    provenance: pd.DataFrame = field(repr=False)
    """every number with file, level, quantity, unit, tag, source."""


def _read(path: Path, required: list[str]) -> pd.DataFrame:
    if not path.is_file():
        raise RibworkInputError(f"{path}: geometry table missing; restore it from git or point "
                                f"`geometry_dir` at a folder holding {', '.join(GEOMETRY_FILES)}")
    frame = pd.read_csv(path, dtype={"level": str})
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise RibworkInputError(f"{path}: column(s) {missing} missing; the table needs {required} "
                                f"(see data/geometry/README.md)")
    bad_tag = sorted(set(frame["tag"].astype(str)) - _PROVENANCE_TAGS)
    if bad_tag:
        raise RibworkInputError(f"{path}: column 'tag' has {bad_tag}; use one of A, B, derived")
    empty_source = frame["source"].isna() | (frame["source"].astype(str).str.strip() == "")
    if empty_source.any():
        row = int(np.flatnonzero(empty_source.to_numpy())[0]) + 2
        raise RibworkInputError(f"{path}: line {row} has no 'source'; every number needs its citation")
    return frame


def _value(frame: pd.DataFrame, path: Path, what: str) -> np.ndarray:
    values = pd.to_numeric(frame["value"], errors="coerce")
    if values.isna().any():
        row = int(np.flatnonzero(values.isna().to_numpy())[0]) + 2
        raise RibworkInputError(f"{path}: line {row}: 'value' of {what} is not a number")
    return values.to_numpy(dtype=float)


def _check_unit(path: Path, level, quantity: str, unit: str, expected: str) -> None:
    if str(unit) != expected:
        raise RibworkInputError(f"{path}: {quantity} (level {level}) has unit '{unit}'; "
                                f"give it in '{expected}'")


def read_geometry_tables(geometry_dir: str | Path) -> GeometryTables:
    """Read ``rib_levels.csv``, ``rib_section_variation.csv``, ``spine.csv``, ``sternum.csv``.

    Raises :class:`RibworkInputError` naming the file, the quantity and the fix when a
    value is missing, not a number, in the wrong unit, without source, or out of range.
    """
    geometry_dir = Path(geometry_dir)
    long_cols = ["level", "quantity", "value", "unit", "tag", "source"]
    prov = []

    path = geometry_dir / "rib_levels.csv"
    frame = _read(path, long_cols)
    values = _value(frame, path, "rib_levels")
    rib: dict[int, dict[str, float]] = {n: {} for n in RIB_LEVELS}
    for (level, quantity, unit), value in zip(frame[["level", "quantity", "unit"]].itertuples(index=False), values):
        try:
            n = int(level)
        except ValueError:
            raise RibworkInputError(f"{path}: level '{level}' is not a rib level 1-12") from None
        if n not in rib:
            raise RibworkInputError(f"{path}: level {n} is not a rib level 1-12")
        if quantity in _RIB_QUANTITIES:
            _check_unit(path, n, quantity, unit, _RIB_QUANTITIES[quantity][0])
        rib[n][quantity] = float(value)
    for quantity, (unit, levels) in _RIB_QUANTITIES.items():
        for n in levels:
            if quantity not in rib[n]:
                raise RibworkInputError(f"{path}: no row for rib level {n}, quantity '{quantity}' ({unit}); add it")
    for n in RIB_LEVELS:
        for q_in, q_mm in (("arc_length_in", "arc_length"), ("chord_in", "chord"), ("versed_sine_in", "arc_height")):
            if q_in in rib[n] and abs(25.4 * rib[n][q_in] - rib[n][q_mm]) > 1e-3 * rib[n][q_mm]:
                raise RibworkInputError(
                    f"{path}: rib {n}: {q_mm} = {rib[n][q_mm]} mm does not equal 25.4 * {q_in} = "
                    f"{25.4 * rib[n][q_in]:.3f}; change both rows (or delete the '{q_in}' row)")
        r = rib[n]
        if not (0 < r["chord"] < r["arc_length"] and 0 < r["arc_height"]):
            raise RibworkInputError(f"{path}: rib {n}: need 0 < chord < arc_length and arc_height > 0 "
                                    f"(got S={r['arc_length']}, C={r['chord']}, h={r['arc_height']})")
        for q in ("section_height_mid", "section_width_mid", "cartilage_length", "cartilage_height", "cartilage_width"):
            if r[q] <= 0:
                raise RibworkInputError(f"{path}: rib {n}: {q} must be > 0 mm")
    frame["file"] = path.name
    prov.append(frame)

    path = geometry_dir / "rib_section_variation.csv"
    var = _read(path, ["s", "height_factor", "width_factor", "tag", "source"])
    var = var.sort_values("s").reset_index(drop=True)
    if not ((var["s"] >= 0) & (var["s"] <= 1)).all() or (var[["height_factor", "width_factor"]] <= 0).any().any():
        raise RibworkInputError(f"{path}: s must lie in [0, 1] and the factors must be > 0")
    prov.append(pd.DataFrame({"file": path.name, "level": "all", "quantity": "section factors at s=" + var["s"].astype(str),
                              "value": np.nan, "unit": "1", "tag": var["tag"], "source": var["source"]}))

    path = geometry_dir / "spine.csv"
    frame = _read(path, long_cols)
    values = _value(frame, path, "spine")
    vertebra: dict[str, dict[str, float]] = {v: {} for v in VERTEBRAE}
    spine: dict[str, float] = {}
    for (level, quantity, unit), value in zip(frame[["level", "quantity", "unit"]].itertuples(index=False), values):
        if level == "all":
            if quantity in _SPINE_GLOBAL_QUANTITIES:
                _check_unit(path, level, quantity, unit, _SPINE_GLOBAL_QUANTITIES[quantity])
            spine[quantity] = float(value)
        elif level in vertebra:
            if quantity in _SPINE_LEVEL_QUANTITIES or quantity == "disc_height_below":
                _check_unit(path, level, quantity, unit, "mm")
            vertebra[level][quantity] = float(value)
        else:
            raise RibworkInputError(f"{path}: level '{level}' is neither T1-T12 nor 'all'")
    for v in VERTEBRAE:
        for q in list(_SPINE_LEVEL_QUANTITIES) + (["disc_height_below"] if v != "T12" else []):
            if q not in vertebra[v] or vertebra[v][q] <= 0:
                raise RibworkInputError(f"{path}: {v} needs a positive '{q}' (mm)")
    for q in _SPINE_GLOBAL_QUANTITIES:
        if q not in spine:
            raise RibworkInputError(f"{path}: no row with level 'all', quantity '{q}'; add it")
    frame["file"] = path.name
    prov.append(frame)

    path = geometry_dir / "sternum.csv"
    frame = _read(path, ["quantity", "value", "unit", "tag", "source"])
    values = _value(frame, path, "sternum")
    sternum: dict[str, float] = {}
    for (quantity, unit), value in zip(frame[["quantity", "unit"]].itertuples(index=False), values):
        if quantity in _STERNUM_QUANTITIES:
            _check_unit(path, "sternum", quantity, unit, _STERNUM_QUANTITIES[quantity])
        sternum[quantity] = float(value)
    for q in _STERNUM_QUANTITIES:
        if q not in sternum:
            raise RibworkInputError(f"{path}: no row for quantity '{q}' ({_STERNUM_QUANTITIES[q]}); add it")
    frame["file"] = path.name
    frame["level"] = "sternum"
    prov.append(frame)

    provenance = pd.concat([p[["file", "level", "quantity", "value", "unit", "tag", "source"]] for p in prov],
                           ignore_index=True)
    return GeometryTables(rib=rib, section_variation=var[["s", "height_factor", "width_factor"]],
                          vertebra=vertebra, spine=spine, sternum=sternum, provenance=provenance)


# --------------------------------------------------------------------------- data manifest
_HUTCHINSON_SOURCE = {
    "title": ("Hutchinson J. Thorax. In: Todd RB (ed.), The Cyclopaedia of Anatomy and Physiology, vol. IV, "
              "Table A, p. 1028. London: Longman, c. 1849-1852 (attribution to Hutchinson not verified)"),
    "path": "https://afripics.com/image/search/detail/AD4C6F34-7ED0-4EEE-A246-D10A1CB818AC",
}
_NOTES_SOURCE = {
    "title": ("ribwork literature notes, sections 1.3, 2 and 9 (textbook-level adult-male anatomy and "
              "working values, tag B: recalled, not read in a source)"),
    "path": "../shared/reference/literature.md",
}
_OWN_SOURCE = {"title": "ribwork estimates chosen for an anatomically plausible stand-in (tag B, no source)"}
_LICENCE = [{"name": "CC-BY-4.0", "title": "ribwork's own compilation; Hutchinson's table (c. 1850) is in the "
                                         "public domain"}]
_LONG_FIELDS = [
    {"name": "level", "type": "string", "description": "rib level 1-12, vertebra T1-T12, or 'all'"},
    {"name": "quantity", "type": "string", "description": "what the number is (data/geometry/README.md)"},
    {"name": "value", "type": "number", "unit": "see column unit", "description": "the number"},
    {"name": "unit", "type": "string", "description": "mm, deg, in, 1 (dimensionless) or thoracic level"},
    {"name": "tag", "type": "string", "description": "A = read in the source, B = estimate, derived = computed"},
    {"name": "source", "type": "string", "description": "full citation, or why the estimate was chosen"},
    {"name": "formula", "type": "string", "description": "for derived values: how they were computed"},
]


def geometry_resources(version: str = "1.0.0") -> list[dict]:
    """The manifest entries of the geometry dataset (for ``ribwork.datapackage.add_or_update_resource``)."""
    common = {"dataset": "geometry", "version": version, "kind": "synthetic-stand-in", "format": "csv",
              "mediatype": "text/csv", "licenses": _LICENCE}
    return [
        {**common, "name": "geometry-rib-levels", "path": "geometry/rib_levels.csv",
         "description": ("Per rib level 1-12: arc length, chord and arc height (Hutchinson's Table A, read in "
                         "inches [A], converted to mm [derived]); mid-rib section height and width, section "
                         "roll, twist, costal cartilage length and section, cartilage elevation, sternal "
                         "attachment, convex-side declination, floating-rib angles (estimates [B]). Stands in "
                         "for the GHBMC M50 rib geometry, which is not public."),
         "sources": [_HUTCHINSON_SOURCE, _NOTES_SOURCE, _OWN_SOURCE],
         "schema": {"fields": _LONG_FIELDS}},
        {**common, "name": "geometry-rib-section-variation", "path": "geometry/rib_section_variation.csv",
         "description": "Factors on the mid-rib section height and width along the rib (s = 0 head, 1 "
                        "costochondral end), estimates [B].",
         "sources": [_NOTES_SOURCE],
         "schema": {"fields": [
             {"name": "s", "type": "number", "unit": "1", "description": "normalised arc length from the head"},
             {"name": "height_factor", "type": "number", "unit": "1", "description": "H(s) / H_mid"},
             {"name": "width_factor", "type": "number", "unit": "1", "description": "W(s) / W_mid"},
             {"name": "tag", "type": "string", "description": "A, B or derived"},
             {"name": "source", "type": "string", "description": "citation"}]}},
        {**common, "name": "geometry-spine", "path": "geometry/spine.csv",
         "description": "T1-T12 vertebral body height, width, depth and disc heights; kyphosis; posterior "
                        "element and costovertebral offsets (estimates [B]).",
         "sources": [_NOTES_SOURCE, _OWN_SOURCE], "schema": {"fields": _LONG_FIELDS}},
        {**common, "name": "geometry-sternum", "path": "geometry/sternum.csv",
         "description": "Manubrium, body and xiphoid lengths, widths and thicknesses; inclination; jugular "
                        "notch level and thoracic inlet depth (estimates [B]).",
         "sources": [_NOTES_SOURCE, _OWN_SOURCE],
         "schema": {"fields": [f for f in _LONG_FIELDS if f["name"] not in ("level", "formula")]}},
    ]


def register_geometry_dataset(package_path=None, version: str = "1.0.0") -> None:
    """Add or refresh the geometry resources in ``data/datapackage.json`` (hashes computed there)."""
    from ribwork import datapackage

    for resource in geometry_resources(version):
        if package_path is None:
            datapackage.add_or_update_resource(resource)
        else:
            datapackage.add_or_update_resource(resource, package_path)
