"""The study's cost from a finished run's benchmark files: per rule and per stage wall time, CPU
time and peak memory, the total, the critical path, and the projected wall time on N nodes.

    python benchmarks/study_time.py --run-dir . --configfile workflow/config/default.yaml \
        --nodes 1 2 4 8 16 --cores-per-node 2 [--basis cpu]

Reads benchmarks/<stage>/*.tsv of the run in --run-dir for the jobs Snakemake plans for this
configuration (ribwork.report.study_time; the report's workflow chapter shows the same table for
the run that built it, without the rules that run after it).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from ribwork.report.study_time import study_cost

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run-dir", default=".", help="working directory of the run (holds benchmarks/)")
    parser.add_argument("--configfile", nargs="+", default=[str(REPO / "workflow" / "config" / "default.yaml")])
    parser.add_argument("--snakefile", default=str(REPO / "Snakefile"))
    parser.add_argument("--nodes", type=int, nargs="+", default=[1, 2, 4, 8, 16])
    parser.add_argument("--cores-per-node", type=int, default=2)
    parser.add_argument("--basis", choices=["wall", "cpu"], default="wall",
                        help="project the measured wall times (default) or each job's CPU time over its threads: "
                             "the time on cores of its own, for a run made on a shared machine")
    args = parser.parse_args()
    configfiles = [str(Path(p).resolve()) for p in args.configfile]
    rules, stages, projection, summary = study_cost(args.snakefile, str(Path(args.run_dir).resolve()), configfiles,
                                                    args.nodes, args.cores_per_node, basis=args.basis)
    with pd.option_context("display.width", 160, "display.max_rows", 500):
        print("Per rule (wall and CPU time summed over the rule's jobs; peak RSS of its largest job):")
        print(rules.round(1).to_string(index=False))
        print("\nPer stage:")
        print(stages.round(1).to_string(index=False))
        print("\nProjected wall time:")
        print(projection.round(1).to_string(index=False))
    print()
    print(summary)


if __name__ == "__main__":
    main()
