"""The study's cost on record: wall time, CPU time and peak memory per rule and per stage from
Snakemake's benchmark files, the critical path through the job graph, and the wall time the
same jobs would take on N cluster nodes.

Wall times are those measured in the run, so they include whatever else the run's machine was
doing (jobs running side by side share its cores). The projection schedules the measured jobs
on ``nodes`` nodes of ``cores_per_node`` cores (a job takes its threads' worth of cores on one
node; the job whose remaining path to the end is longest starts first) and leaves out the time
jobs wait in a cluster's queue.
"""
from __future__ import annotations

import dataclasses
import heapq
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ribwork.atomic import write_csv, write_text
from ribwork.cluster.benchmarks import Measurement, read_benchmark
from ribwork.cluster.jobs import PlannedJob, planned_jobs
from ribwork.errors import RibworkInputError
from ribwork.report.rule_graph import rule_stages


@dataclass(frozen=True)
class JobCost:
    job: PlannedJob
    stage: str
    measured: Measurement


def _ancestors(jobs: dict[int, PlannedJob], start: int) -> set[int]:
    seen, todo = set(), [start]
    while todo:
        for dep in jobs[todo.pop()].depends_on:
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


def job_costs(jobs: list[PlannedJob], run_dir: str | Path, stages: dict[str, str],
              measured_outputs: list[str] | None = None) -> tuple[list[JobCost], list[PlannedJob]]:
    """Each job's measured cost; with ``measured_outputs`` (files of the workflow) only the jobs
    that write them and every job those wait for. Also returns the jobs that should have a
    benchmark and have none."""
    by_id = {j.jobid: j for j in jobs}
    keep = set(by_id)
    if measured_outputs is not None:
        wanted = {str(Path(p)) for p in measured_outputs}
        producers = {j.jobid for j in jobs if wanted & {str(Path(p)) for p in j.outputs}}
        unknown = sorted(wanted - {str(Path(p)) for j in jobs for p in j.outputs})
        if unknown:
            raise RibworkInputError(f"study cost: {', '.join(unknown[:5])} written by no job of the workflow; "
                                    "give outputs of its rules")
        keep = producers.union(*(_ancestors(by_id, jobid) for jobid in producers))
    costs, missing = [], []
    for job in jobs:
        if job.jobid not in keep or not job.runs_code:
            continue
        path = Path(run_dir) / job.benchmark if job.benchmark else None
        if path is None or not path.exists():
            missing.append(job)
            continue
        costs.append(JobCost(job=job, stage=stages.get(job.rule, "other"), measured=read_benchmark(path)))
    return costs, missing


def _nan_to_zero(value: float) -> float:
    return 0.0 if math.isnan(value) else value


def rule_table(costs: list[JobCost]) -> pd.DataFrame:
    rows = {}
    for c in costs:
        row = rows.setdefault(c.job.rule, {"stage": c.stage, "rule": c.job.rule, "jobs": 0, "threads": 0,
                                           "wall_s": 0.0, "cpu_s": 0.0, "peak_rss_mb": 0.0})
        row["jobs"] += 1
        row["threads"] = max(row["threads"], c.job.threads)
        row["wall_s"] += _nan_to_zero(c.measured.wall_s)
        row["cpu_s"] += _nan_to_zero(c.measured.cpu_s)
        row["peak_rss_mb"] = max(row["peak_rss_mb"], _nan_to_zero(c.measured.max_rss_mb))
    frame = pd.DataFrame(list(rows.values()),
                         columns=["stage", "rule", "jobs", "threads", "wall_s", "cpu_s", "peak_rss_mb"])
    return frame.sort_values(["stage", "rule"], kind="stable").reset_index(drop=True)


def stage_table(rules: pd.DataFrame) -> pd.DataFrame:
    """Per stage and in total: jobs, summed wall and CPU time, the largest peak RSS of a job."""
    grouped = rules.groupby("stage", sort=True).agg(
        jobs=("jobs", "sum"), wall_s=("wall_s", "sum"), cpu_s=("cpu_s", "sum"), peak_rss_mb=("peak_rss_mb", "max"))
    frame = grouped.reset_index()
    total = pd.DataFrame([{"stage": "total", "jobs": int(rules["jobs"].sum()), "wall_s": rules["wall_s"].sum(),
                           "cpu_s": rules["cpu_s"].sum(), "peak_rss_mb": rules["peak_rss_mb"].max()}])
    return pd.concat([frame, total], ignore_index=True)


def _measured_deps(job: PlannedJob, cost_of: dict[int, JobCost]) -> set[int]:
    return {d for d in job.depends_on if d in cost_of}


def _topological(cost_of: dict[int, JobCost]) -> list[int]:
    """Job ids, every job after the (measured) jobs it depends on."""
    order, done = [], set()
    for start in sorted(cost_of):
        if start in done:
            continue
        done.add(start)
        stack = [(start, iter(sorted(_measured_deps(cost_of[start].job, cost_of))))]
        while stack:
            node, deps = stack[-1]
            nxt = next((d for d in deps if d not in done), None)
            if nxt is None:
                order.append(node)
                stack.pop()
            else:
                done.add(nxt)
                stack.append((nxt, iter(sorted(_measured_deps(cost_of[nxt].job, cost_of)))))
    return order


def critical_path(costs: list[JobCost]) -> tuple[float, list[JobCost]]:
    """The chain of dependent jobs with the largest summed wall time."""
    cost_of = {c.job.jobid: c for c in costs}
    finish: dict[int, float] = {}
    previous: dict[int, int | None] = {}
    for j in _topological(cost_of):
        best = max(_measured_deps(cost_of[j].job, cost_of), key=lambda d: finish[d], default=None)
        finish[j] = (finish[best] if best is not None else 0.0) + _nan_to_zero(cost_of[j].measured.wall_s)
        previous[j] = best
    if not finish:
        return 0.0, []
    end = max(finish, key=finish.get)
    path, node = [], end
    while node is not None:
        path.append(cost_of[node])
        node = previous[node]
    return finish[end], path[::-1]


def project_wall_time(costs: list[JobCost], nodes: int, cores_per_node: int) -> float:
    """Wall time of the measured jobs scheduled on ``nodes`` nodes of ``cores_per_node`` cores:
    a job starts when its dependencies are done and one node has its cores free; ready jobs
    start in order of their remaining path to the end, longest first (a job that does not fit
    yet lets a smaller one pass)."""
    if nodes < 1 or cores_per_node < 1:
        raise RibworkInputError(f"report.cluster_projection: nodes ({nodes}) and cores_per_node "
                                f"({cores_per_node}) must be at least 1")
    cost_of = {c.job.jobid: c for c in costs}
    deps = {j: _measured_deps(c.job, cost_of) for j, c in cost_of.items()}
    children: dict[int, list[int]] = {j: [] for j in cost_of}
    for j, ds in deps.items():
        for d in ds:
            children[d].append(j)
    wall = {j: _nan_to_zero(c.measured.wall_s) for j, c in cost_of.items()}
    cores = {j: min(max(1, c.job.threads), cores_per_node) for j, c in cost_of.items()}
    remaining: dict[int, float] = {}
    for j in reversed(_topological(cost_of)):
        remaining[j] = wall[j] + max((remaining[k] for k in children[j]), default=0.0)
    waiting = {j: len(ds) for j, ds in deps.items()}
    ready = [j for j, n in waiting.items() if n == 0]
    free = [cores_per_node] * nodes
    running: list[tuple[float, int, int]] = []  # (finish time, job, node)
    now = 0.0
    while ready or running:
        not_started = []
        for j in sorted(ready, key=lambda j: (-remaining[j], j)):
            node = next((n for n in range(nodes) if free[n] >= cores[j]), None)
            if node is None:
                not_started.append(j)
                continue
            free[node] -= cores[j]
            heapq.heappush(running, (now + wall[j], j, node))
        ready = not_started
        now, j, node = heapq.heappop(running)
        free[node] += cores[j]
        for k in children[j]:
            waiting[k] -= 1
            if waiting[k] == 0:
                ready.append(k)
    return now


def projection_table(costs: list[JobCost], nodes: list[int], cores_per_node: int) -> pd.DataFrame:
    path_s, _ = critical_path(costs)
    core_s = sum(_nan_to_zero(c.measured.wall_s) * min(max(1, c.job.threads), cores_per_node) for c in costs)
    rows = []
    for n in nodes:
        projected = project_wall_time(costs, n, cores_per_node)
        rows.append({"nodes": n, "cores": n * cores_per_node, "projected_wall_s": projected,
                     "lower_bound_s": max(path_s, core_s / (n * cores_per_node))})
    return pd.DataFrame(rows, columns=["nodes", "cores", "projected_wall_s", "lower_bound_s"])


def _minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def summary_markdown(costs: list[JobCost], stages: pd.DataFrame, projection: pd.DataFrame,
                     cores_per_node: int, excluded: str | None) -> str:
    path_s, path = critical_path(costs)
    total = stages[stages["stage"] == "total"].iloc[0]
    chain = " → ".join(f"`{c.job.label}` ({_minutes(_nan_to_zero(c.measured.wall_s))})" for c in path)
    lines = [
        f"The run's {int(total['jobs'])} measured jobs took {_minutes(total['wall_s'])} of wall time one after "
        f"another and {_minutes(total['cpu_s'])} of CPU time; the largest job peaked at "
        f"{total['peak_rss_mb']:.0f} MB resident memory.",
        "",
        f"Critical path ({_minutes(path_s)}, the least wall time any number of nodes can reach): {chain}.",
        "",
    ]
    for row in projection.itertuples():
        nodes = "1 node" if row.nodes == 1 else f"{row.nodes} nodes"
        lines.append(f"- {nodes} of {cores_per_node} cores: {_minutes(row.projected_wall_s)} "
                     f"(lower bound {_minutes(row.lower_bound_s)})")
    if excluded:
        lines += ["", excluded]
    return "\n".join(lines) + "\n"


def on_dedicated_cores(costs: list[JobCost]) -> list[JobCost]:
    """The same jobs with each one's wall time replaced by its CPU time over its threads: how long it would take on
    cores of its own. A run on a shared machine (its wall times well above its CPU times) is projected that way;
    the threads are taken to scale perfectly, so a multi-threaded job comes out a little short."""
    return [dataclasses.replace(c, measured=dataclasses.replace(
        c.measured, wall_s=_nan_to_zero(c.measured.cpu_s) / max(1, c.job.threads))) for c in costs]


def study_cost(snakefile: str, workdir: str, configfiles: list[str], nodes: list[int], cores_per_node: int,
               measured_outputs: list[str] | None = None, basis: str = "wall"):
    """The cost tables of the run in ``workdir``: (rules, stages, projection, summary Markdown);
    with ``measured_outputs``, of the jobs that write those files and the jobs they wait for. ``basis``: project
    the measured wall times (``wall``) or each job's CPU time over its threads (``cpu``,
    :func:`on_dedicated_cores`); the per-rule and per-stage tables are the measured ones either way."""
    if basis not in ("wall", "cpu"):
        raise RibworkInputError(f"study cost: basis {basis!r}; give 'wall' (the measured wall times) or 'cpu' (each "
                                "job's CPU time over its threads)")
    jobs = planned_jobs(snakefile, workdir, configfiles)
    stages = rule_stages(Path(snakefile).resolve().parent / "workflow" / "rules")
    costs, missing = job_costs(jobs, workdir, stages, measured_outputs=measured_outputs)
    if not costs:
        raise RibworkInputError(f"{workdir}: no benchmark files of this workflow's jobs (benchmarks/<stage>/*.tsv); "
                                "run the workflow first")
    rules = rule_table(costs)
    stage_rows = stage_table(rules)
    if basis == "cpu":
        costs = on_dedicated_cores(costs)
    projection = projection_table(costs, nodes, cores_per_node)
    excluded = None
    if measured_outputs is not None:
        later = sorted({j.rule for j in jobs if j.runs_code} - {c.job.rule for c in costs} - {j.rule for j in missing})
        excluded = (f"Not included: {', '.join(f'`{r}`' for r in later)}, which run after this table is made "
                    "(their benchmarks are in `benchmarks/report/`).") if later else None
    if missing:
        note = "Not measured (no benchmark file): " + ", ".join(f"`{j.label}`" for j in missing) + "."
        excluded = f"{excluded} {note}" if excluded else note
    summary = summary_markdown(costs, stage_rows, projection, cores_per_node, excluded)
    if basis == "cpu":
        summary = ("Critical path and projection from each job's CPU time over its threads (the time on cores of "
                   "its own), not from the measured wall times.\n\n" + summary)
    return rules, stage_rows, projection, summary


def _rounded(frame: pd.DataFrame) -> pd.DataFrame:
    out = frame.copy()
    for column in out.columns:
        if column.endswith("_s"):
            out[column] = out[column].round(1)
        elif column.endswith("_mb"):
            out[column] = out[column].round(0).astype(int)
    return out


def write_study_cost(snakefile: str, workdir: str, configfiles: list[str],
                     rules_csv: str, stages_csv: str, projection_csv: str, summary_md: str,
                     measured_outputs: list[str] | None = None, settings=None) -> None:
    """Write the cost tables (CSV) and the summary (Markdown) that the workflow chapter includes:
    the cost of the jobs that write ``measured_outputs`` (the rule's inputs) and of those they wait for,
    projected onto the node counts of ``settings`` (the ``report`` section's ``cluster_projection``;
    plain dict or :class:`~ribwork.report.settings.ReportSettings`; None: the defaults)."""
    from ribwork.report.settings import ReportSettings

    projection_settings = ReportSettings.from_config(settings).cluster_projection
    rules, stages, projection, summary = study_cost(snakefile, workdir, configfiles,
                                                    list(projection_settings.nodes),
                                                    projection_settings.cores_per_node,
                                                    measured_outputs=measured_outputs)
    write_csv(rules_csv, _rounded(rules))
    write_csv(stages_csv, _rounded(stages))
    write_csv(projection_csv, _rounded(projection))
    write_text(summary_md, summary)
