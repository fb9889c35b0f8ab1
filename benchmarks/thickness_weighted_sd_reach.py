"""How far can the area-weighted standard deviations of Table 1 be reached on a rib mesh?

Not a speed benchmark: prints, per rib level of a mesh folder (results/mesh with its
results/thickness/rib_coordinates.csv),

1. the nodal-area spread (max / mean) and ``weighted_std_bound``: the largest area-weighted SD
   that ANY nodal thickness field can have on this mesh with the unweighted mean within 5 %,
   the unweighted SD at most 15 % above Table 1 and the nodes within 10 % of Table 1's range
   (a proof: a target below 0.85 x the paper cannot be met on the mesh by any atlas);
2. the largest weighted / unweighted SD ratio the stand-in family reaches in a grid search over
   the section shape, alpha and the beta map, with the documented orderings kept (pleural >
   cutaneous > margins) and with margins allowed thicker than the cutaneous face; beside the
   ratio Table 1 needs within both SD tolerances (0.85 / 1.15 x the paper's ratio);
3. the whole-ribcage mean and SD pooled from the paper's own per-rib Table 1 values (law of
   total variance) with equal rib weights, this mesh's node counts and this mesh's shell areas.

    PYTHONPATH=src .venv/bin/python benchmarks/thickness_weighted_sd_reach.py \
        --mesh results/mesh --coordinates results/thickness/rib_coordinates.csv [--ribs 1 3 5]
"""
from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np
import pandas as pd

from ribwork.thickness import atlas as A
from ribwork.thickness.interpolate import interpolation_matrix
from ribwork.thickness.mapping import mesh_measures, read_coordinates
from ribwork.thickness.statistics import element_thickness, shell_statistics

REPO = Path(__file__).resolve().parents[1]


def family_max_ratio(measure, profile, n_s=41, n_t=36):
    """Largest weighted/unweighted SD ratio over a grid of stand-in patterns: (ordered, disordered)."""
    s_grid, t_grid = np.linspace(0, 1, n_s), np.arange(n_t) / n_t
    log_g = np.log(A.along_profile(profile, s_grid))
    weights = interpolation_matrix(s_grid, t_grid, measure.s, measure.t)
    best = {"ordered": 0.0, "margins thicker than cutaneous": 0.0}
    for c, mr, gamma, alpha, (a, b) in itertools.product(
            [0.4, 0.55, 0.7, 0.85, 0.99], [0.45, 0.7, 0.95, 1.2, 1.5], [0.5, 1.0, 2.0], [0.0, 0.25, 1.0, 4.0],
            [(1, 1), (2, 1), (1, 2), (3, 3), (0.75, 0.75)]):
        q = np.log(A.section_pattern(A.SectionShape(c, mr, gamma), t_grid))[None, :] + alpha * log_g[:, None]
        if np.ptp(q) == 0:
            continue
        h = weights @ A.stand_in_grid(q, 0.3, 1.3, a, b).ravel()
        st = shell_statistics(h, element_thickness(h, measure.shells, measure.n_corners), measure.areas)
        key = "ordered" if mr < 1 else "margins thicker than cutaneous"
        best[key] = max(best[key], st["weighted_std"] / st["unweighted_std"])
    return best


def pooled(mean, sd, w):
    w = w / w.sum()
    m = float((w * mean).sum())
    return m, float(np.sqrt((w * (sd ** 2 + (mean - m) ** 2)).sum()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--mesh", default="results/mesh")
    parser.add_argument("--coordinates", default="results/thickness/rib_coordinates.csv")
    parser.add_argument("--ribs", type=int, nargs="*")
    args = parser.parse_args()
    table1 = A.read_table1(REPO / "data/reference/li2010_table1.csv")
    _, profile = A.read_inputs(REPO / "data/thickness/atlas_inputs.csv", REPO / "data/thickness/atlas_profile.csv")
    measures = mesh_measures(args.mesh, read_coordinates(args.coordinates))
    rows = []
    for level in sorted(measures):
        if args.ribs and level not in args.ribs:
            continue
        m, target = measures[level], table1.loc[level].to_dict()
        a = A.nodal_areas(m)
        bound = A.weighted_std_bound(m, target)
        ratios = family_max_ratio(m, profile)
        paper_ratio = target["weighted_std"] / target["unweighted_std"]
        rows.append({"rib": level, "area_cv": m.areas.std() / m.areas.mean(), "nodal_area_max/mean": a.max() / a.mean(),
                     "paper_weighted_std": target["weighted_std"], "needed >=": 0.85 * target["weighted_std"],
                     "bound_any_field": bound, "provably_unreachable": bound < 0.85 * target["weighted_std"],
                     "paper_ratio": paper_ratio, "ratio_needed >=": 0.85 / 1.15 * paper_ratio,
                     "family_ratio_ordered": ratios["ordered"],
                     "family_ratio_disordered": ratios["margins thicker than cutaneous"]})
    print(pd.DataFrame(rows).round(3).to_string(index=False))
    n = pd.Series({k: float(len(v.s)) for k, v in measures.items()})
    area = pd.Series({k: float(v.areas.sum()) for k, v in measures.items()})
    t = table1.loc[sorted(measures)]
    print("\nWhole ribcage pooled from the paper's per-rib values (paper: 0.67 +/- 0.37 mm):")
    for cols in (("unweighted_mean", "unweighted_std"), ("weighted_mean", "weighted_std")):
        for label, w in (("equal ribs", pd.Series(1.0, index=t.index)), ("this mesh's nodes", n), ("this mesh's areas", area)):
            mean, sd = pooled(t[cols[0]], t[cols[1]], w.loc[t.index])
            print(f"  {cols[0].split('_')[0]:10s} columns, {label:18s}: {mean:.3f} +/- {sd:.3f} mm")


if __name__ == "__main__":
    main()
