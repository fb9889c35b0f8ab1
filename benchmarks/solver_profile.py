"""Where a time step of ribwork's explicit solver goes, kernel by kernel (not a test; prints a table).

Runs a keyword deck for ``--cycles`` steps (end time = cycles x the first step), writing its outputs into a
temporary folder as a run does, with every kernel and time-loop method timed (ribwork.solver.profile.cycle_profile) and prints CPU microseconds per cycle and the share of the
run's CPU time of each, with the wall time and the machine's load average beside them. Default deck: the level-4 rib segment of a finished default run.

    PYTHONPATH=src NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/solver_profile.py \
        [--deck results/models/rib_segment/level_04/segment.k] [--cycles 2000] [--threads 1] [--yield-scale 1]
        [--model mixed --elements 50000] [--wall]

``--model`` profiles a model of ``benchmarks/solver_throughput.py`` instead of the deck; ``--wall`` times with the wall
clock instead of CPU time (so that a run on more threads shows where the wall time goes).
"""
import argparse
import os
import tempfile
from pathlib import Path

from ribwork.solver.deck import read_deck
from ribwork.solver.profile import cycle_profile
from ribwork.solver.run import Simulation
from ribwork.solver.throughput import MODELS
from ribwork.solver.throughput import model as throughput_model

REPO = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--deck", default=str(REPO / "results/models/rib_segment/level_04/segment.k"))
    parser.add_argument("--cycles", type=int, default=2000)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--yield-scale", type=float, default=1.0,
                        help="factor on every yield stress (1e-5: nearly every point plastic, the plastic worst case)")
    parser.add_argument("--model", choices=MODELS, help="a throughput benchmark model instead of the deck")
    parser.add_argument("--elements", type=int, default=50_000, help="size of the --model")
    parser.add_argument("--wall", action="store_true", help="wall-clock timers instead of CPU time")
    args = parser.parse_args()
    model = read_deck(args.deck) if args.model is None else throughput_model(args.model, args.elements)
    source = args.deck if args.model is None else f"{args.model} ({args.elements} elements)"
    first_step = Simulation(model, threads=args.threads)
    first_step.end_cycle = 1
    first_step.run(None, progress=False, vtu=False)
    end_time = args.cycles * first_step.time
    with tempfile.TemporaryDirectory(prefix="ribwork-profile-") as out_dir:  # the deck's outputs are written too
        table, summary = cycle_profile(model, end_time, threads=args.threads, out_dir=out_dir,
                                       yield_scale=args.yield_scale, wall=args.wall)
    n_el = len(model.solid_id) + len(model.shell_id)
    cycles = max(summary["cycles"], 1)
    us = 1e6 * summary["cpu_seconds"] / cycles
    print(f"{source}: {len(model.solid_id)} hexahedra, {len(model.shell_id)} shells, {summary['cycles']} cycles "
          f"on {args.threads} thread(s) with the timers on; {'wall' if args.wall else 'CPU'} {summary['cpu_seconds']:.2f} s ({us:.0f} us/cycle, "
          f"{1e3 * us / n_el:.0f} ns/element-cycle), wall {summary['wall_seconds']:.2f} s; yield stresses x "
          f"{args.yield_scale:g}; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'kernel or method':<32} {'calls':>7} {'us/cycle':>9} {'% CPU':>7}")
    for r in table.itertuples():
        print(f"{r.name:<32} {r.calls:>7} {r.us_per_cycle:>9.1f} {r.percent:>7.1f}")


if __name__ == "__main__":
    main()
