"""Sub-commands ``ribwork cluster resources|check|diagnose`` (registered by ``ribwork.cli``)."""
from __future__ import annotations

import argparse
import datetime as dt
from pathlib import Path

_DEFAULT_PROFILE = "workflow/profiles/slurm"


def _configfiles(args) -> list[str]:
    return [str(Path(p).resolve()) for p in args.configfile]


def _resources(args: argparse.Namespace) -> int:
    from ribwork.cluster.jobs import planned_jobs
    from ribwork.cluster.profile import (Margins, SnakemakeOverhead, measure_snakemake_overhead,
                                         measured_source, recorded_overhead, request_for, rule_needs,
                                         with_recorded_needs, write_profile_resources)
    from ribwork.config import load_config
    from ribwork.errors import RibworkInputError

    run_dirs = [Path(d).resolve() for d in args.run_dir]
    run_dir = run_dirs[0]
    configfiles = _configfiles(args)
    jobs = planned_jobs(args.snakefile, run_dir, configfiles)
    needs, unmeasured = rule_needs(jobs, run_dirs)
    if not needs:
        raise RibworkInputError(f"{', '.join(map(str, run_dirs))}: no benchmark files of this workflow there "
                                "(benchmarks/<stage>/*.tsv); give --run-dir the working directory of a finished run")
    measured_here, jobs_here = len(needs), sum(n.jobs for n in needs)
    if args.keep_measured:
        needs = with_recorded_needs(args.profile, needs, {j.rule for j in jobs})
        unmeasured = sorted(set(unmeasured) - {n.rule for n in needs})
    overhead = measure_snakemake_overhead(args.snakefile, run_dir, configfiles)
    recorded = recorded_overhead(args.profile) if args.keep_measured else None
    if recorded is not None:  # the larger of the two, as for the rules' own needs
        overhead = SnakemakeOverhead(rss_mb=max(overhead.rss_mb, recorded.rss_mb),
                                  wall_s=max(overhead.wall_s, recorded.wall_s))
    margins = Margins()
    requests = [request_for(n, overhead, margins) for n in needs]
    newest = max((d / j.benchmark).stat().st_mtime for j in jobs for d in run_dirs
                 if j.benchmark and (d / j.benchmark).exists())
    names = ", ".join(load_config(p)["name"] for p in configfiles) or "default"
    runs = "a run" if len(run_dirs) == 1 else f"{len(run_dirs)} runs"
    source = (f"benchmarks of {runs} of configuration '{names}' ({jobs_here} measured jobs, "
              f"newest {dt.datetime.fromtimestamp(newest, dt.timezone.utc):%Y-%m-%d %H:%M} UTC)")
    if args.keep_measured:
        source = (f"{measured_source(args.profile)}; with {measured_here} rule(s) remeasured from {source}, each "
                  "rule's largest need of the two kept")
    write_profile_resources(args.profile, requests, overhead, margins, source)
    print(f"{args.profile}/config.yaml: set-resources for {len(requests)} rule(s) from {source}")
    for req in requests:
        print(f"  {req.need.rule:<24} mem_mb {req.mem_mb:>6}  runtime {req.runtime_min:>4} min  "
              f"cpus_per_task {req.need.threads}")
    if unmeasured:
        print(f"not measured (no benchmark file in {run_dir}): {', '.join(unmeasured)}; "
              "`ribwork cluster check` refuses to submit them until they are")
    return 0


def _check(args: argparse.Namespace) -> int:
    from ribwork.cluster.jobs import planned_jobs
    from ribwork.cluster.profile import check_profile
    from ribwork.cluster.slurm import cluster_partitions
    from ribwork.errors import RibworkInputError

    jobs = planned_jobs(args.snakefile, Path(args.directory).resolve(), _configfiles(args))
    problems = check_profile(args.profile, jobs, cluster_partitions(),
                             {"slurm_partition": args.partition, "slurm_account": args.account})
    if problems:
        raise RibworkInputError(f"the Slurm profile {args.profile} cannot run this workflow; nothing was "
                                "submitted:\n  " + "\n  ".join(problems))
    rules = sorted({j.rule for j in jobs if j.runs_code})
    print(f"{args.profile}: every rule's resources are set and fit the cluster ({len(rules)} rules)")
    return 0


def _diagnose(args: argparse.Namespace) -> int:
    from ribwork.cluster.profile import diagnose_kills

    reports = diagnose_kills(args.slurm_logs, args.profile, since=args.since)
    for line in reports:
        print(line)
    if not reports:
        print(f"no job ended by Slurm in {args.slurm_logs}" + (" since the run started" if args.since else ""))
    return 0


def register(subparsers) -> None:
    """Add ``cluster`` to the ``ribwork`` command."""
    cluster = subparsers.add_parser("cluster", help="the Slurm profile: measured resources, checks, why a job "
                                    "was killed")
    sub = cluster.add_subparsers(dest="cluster_command", required=True)

    def common(parser, configfile_required=True):
        parser.add_argument("--profile", default=_DEFAULT_PROFILE, help=f"profile folder (default {_DEFAULT_PROFILE})")
        parser.add_argument("--snakefile", default="Snakefile")
        parser.add_argument("--configfile", nargs="+", default=[], required=configfile_required,
                            help="the run's configuration file(s)")

    res = sub.add_parser("resources", help="write the profile's set-resources from a finished run's "
                         "benchmarks (margins: ribwork.cluster.profile.Margins)")
    common(res)
    res.add_argument("--run-dir", required=True, nargs="+",
                     help="working directory of the measured run (holds benchmarks/); several: each job's largest "
                          "measurement over them (e.g. a full run and a later run of the rules added since)")
    res.add_argument("--keep-measured", action="store_true",
                     help="merge with measured.csv: every rule keeps the larger of its recorded and its new "
                          "measurement (a run of only the rules added since, when the earlier runs' folders "
                          "are gone)")
    res.set_defaults(func=_resources)

    chk = sub.add_parser("check", help="refuse, before anything is submitted, a rule without resources or a "
                         "partition that does not exist or cannot hold a rule's job")
    common(chk)
    chk.add_argument("--directory", default=".", help="the run's working directory")
    chk.add_argument("--partition", default=None, help="partition for all rules (as SLURM_PARTITION)")
    chk.add_argument("--account", default=None, help="account (as SLURM_ACCOUNT)")
    chk.set_defaults(func=_check)

    diag = sub.add_parser("diagnose", help="after a failed run: which jobs Slurm killed, for which limit, "
                          "and the rule's measured need")
    common(diag, configfile_required=False)
    diag.add_argument("--slurm-logs", default=".snakemake/slurm_logs")
    diag.add_argument("--since", type=float, default=None, help="only logs written after this Unix time")
    diag.set_defaults(func=_diagnose)
