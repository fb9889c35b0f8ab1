"""Element-cycles per second of ribwork's explicit solver against the machine's memory bandwidth (not a test;
prints figures).

Models (ribwork.solver.throughput.model): a hexahedron block, a BT shell plate (NIP 3) and a mixed hexahedron slab
with shell skins (about 70 % hexahedra, the layout of a rib), each at 1 and 2 threads; the wall time of each run
is printed beside its speed. Each figure is the fastest of ``--repeats`` runs (1 and 2 threads taking turns), so
that other jobs on a shared machine disturb it less; the control loop's speed-up shows how many cores the machine
really gave, and the load average is printed before and after.

Memory: the STREAM-like triad a = b + s c (ribwork.solver.throughput.memory_bandwidth) at each thread count, and
the bytes the time loop moves per element-cycle if every array is streamed once per kernel
(traffic_per_element_cycle, with the rows the threads' scatter buffers on more than one thread, printed as a share of
all element-node rows): bandwidth / bytes is the speed at which memory alone would bind the loop.

    PYTHONPATH=src .venv/bin/python benchmarks/solver_throughput.py [--elements 50000] [--cycles 200] [--repeats 3]
"""
import argparse
import os

from ribwork.solver.throughput import memory_bandwidth, model, throughput_table, traffic_per_element_cycle


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--elements", type=int, default=50_000)
    parser.add_argument("--cycles", type=int, default=200)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=3, help="runs per figure; the fastest is kept")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} ({os.cpu_count()} logical processors)")
    bandwidth = {t: memory_bandwidth(t)["gigabytes_per_second"] for t in args.threads}
    table = throughput_table(args.elements, tuple(args.threads), args.cycles, args.repeats)
    print(f"{'model':<22} {'hex':>7} {'shell':>7} {'thr':>3} {'wall s':>7} {'M e-c/s':>8} {'us/e-c':>7} "
          f"{'M e-c/s/core':>12} {'speed-up':>8} {'B/e-c':>6} {'memory-bound M e-c/s':>20} {'buffered %':>10}")
    nodes = {}
    for r in table.itertuples():
        line = (f"{r.model:<22} {r.hexahedra:>7} {r.shells:>7} {r.threads:>3} {r.wall_seconds:>7.2f} "
                f"{r.element_cycles_per_second / 1e6:>8.2f} {r.microseconds_per_element_cycle:>7.3f} "
                f"{r.per_core_element_cycles_per_second / 1e6:>12.2f} {r.speedup:>8.2f}")
        if r.hexahedra + r.shells:
            if r.model not in nodes:
                nodes[r.model] = model(r.model, args.elements).n_nodes
            buffered = (int(r.buffered_hex_rows), int(r.buffered_shell_rows))
            traffic = traffic_per_element_cycle(r.hexahedra, r.shells, nodes[r.model], buffered_rows=buffered)
            share = 100.0 * sum(buffered) / (8 * r.hexahedra + 4 * r.shells)
            line += f" {traffic:>6.0f} {bandwidth[r.threads] * 1e9 / traffic / 1e6:>20.1f} {share:>10.2f}"
        print(line)
    for t, gb in bandwidth.items():
        print(f"triad memory bandwidth, {t} thread(s): {gb:.1f} GB/s")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
