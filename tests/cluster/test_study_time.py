"""The study's cost: sums per rule and stage, the critical path and the projection onto N nodes,
checked on small job graphs whose answers are worked out by hand."""
import math

import pytest

from ribwork.cluster.benchmarks import Measurement
from ribwork.cluster.jobs import PlannedJob
from ribwork.errors import RibworkInputError
from ribwork.report.study_time import (JobCost, critical_path, job_costs, on_dedicated_cores, project_wall_time,
                                       projection_table, rule_table, stage_table)


def _cost(jobid, rule, wall, threads=1, deps=(), stage="s", cpu=None, rss=100.0):
    job = PlannedJob(jobid=jobid, rule=rule, wildcards={}, threads=threads, benchmark=f"b/{jobid}.tsv",
                     depends_on=tuple(deps), runs_code=True)
    return JobCost(job=job, stage=stage, measured=Measurement(path="", wall_s=wall, cpu_s=wall if cpu is None else cpu,
                                                              max_rss_mb=rss))


# a(10) -> b(20) -> d(1);  a -> c(5) -> d
DIAMOND = [_cost(1, "a", 10.0), _cost(2, "b", 20.0, deps=[1]), _cost(3, "c", 5.0, deps=[1]),
           _cost(4, "d", 1.0, deps=[2, 3])]


def test_critical_path_is_the_longest_chain():
    length, path = critical_path(DIAMOND)
    assert length == 31.0 and [c.job.rule for c in path] == ["a", "b", "d"]


def test_one_core_runs_everything_in_turn_and_enough_cores_reach_the_critical_path():
    assert project_wall_time(DIAMOND, nodes=1, cores_per_node=1) == 36.0
    # with 2 cores, c runs beside b: a 0-10, b 10-30, c 10-15, d 30-31
    assert project_wall_time(DIAMOND, nodes=1, cores_per_node=2) == 31.0
    assert project_wall_time(DIAMOND, nodes=8, cores_per_node=2) == 31.0


def test_a_job_takes_its_threads_on_one_node():
    # Two independent 2-thread jobs of 10 s: one 2-core node runs them in turn, two nodes side by side;
    # two 1-core nodes cannot give one job 2 cores, so each job is capped at a node's cores.
    jobs = [_cost(1, "x", 10.0, threads=2), _cost(2, "y", 10.0, threads=2)]
    assert project_wall_time(jobs, nodes=1, cores_per_node=2) == 20.0
    assert project_wall_time(jobs, nodes=2, cores_per_node=2) == 10.0
    assert project_wall_time(jobs, nodes=1, cores_per_node=4) == 10.0


def test_longest_remaining_chain_starts_first():
    # 2 cores; r and s (5 s each) and p (1 s, then q 10 s) are ready at once. p's chain is the
    # longest, so p starts with r: p 0-1, q 1-11, r 0-5, s 5-10 -> 11 s. Starting in job-id order
    # (r, s first) would give r, s 0-5, p 5-6, q 6-16 -> 16 s.
    jobs = [_cost(1, "r", 5.0), _cost(2, "s", 5.0), _cost(3, "p", 1.0), _cost(4, "q", 10.0, deps=[3])]
    assert project_wall_time(jobs, nodes=1, cores_per_node=2) == 11.0


def test_projection_lower_bound_and_nodes():
    table = projection_table(DIAMOND, [1, 2], cores_per_node=1)
    assert table["projected_wall_s"].tolist() == [36.0, 31.0]
    # lower bound: max(critical path 31, 36 core-s / cores)
    assert table["lower_bound_s"].tolist() == [36.0, 31.0]
    with pytest.raises(RibworkInputError, match="nodes"):
        project_wall_time(DIAMOND, nodes=0, cores_per_node=2)


def test_a_shared_machine_is_projected_from_cpu_time_over_threads():
    # measured on a machine shared three ways: each job's wall time is three times its CPU time over its threads
    shared = [_cost(1, "a", 30.0, cpu=10.0), _cost(2, "b", 60.0, threads=2, cpu=40.0, deps=[1]),
              _cost(3, "c", 15.0, cpu=5.0, deps=[1])]
    dedicated = on_dedicated_cores(shared)
    assert [c.measured.wall_s for c in dedicated] == [10.0, 20.0, 5.0]
    assert [c.measured.cpu_s for c in dedicated] == [10.0, 40.0, 5.0]
    # 2 cores: a 0-10, then b takes both cores 10-30 and c waits for them, 30-35
    assert project_wall_time(dedicated, nodes=1, cores_per_node=2) == 35.0
    assert critical_path(dedicated)[0] == 30.0 and critical_path(shared)[0] == 90.0


def test_rule_and_stage_tables_add_up():
    costs = [_cost(1, "a", 10.0, stage="one", cpu=8.0, rss=50.0), _cost(2, "a", 4.0, stage="one", cpu=3.0, rss=70.0),
             _cost(3, "b", 2.0, stage="two", cpu=1.0, rss=math.nan)]
    rules = rule_table(costs)
    row = rules[rules["rule"] == "a"].iloc[0]
    assert (row["jobs"], row["wall_s"], row["cpu_s"], row["peak_rss_mb"]) == (2, 14.0, 11.0, 70.0)
    stages = stage_table(rules).set_index("stage")
    assert stages.loc["total", "wall_s"] == 16.0 and stages.loc["total", "jobs"] == 3
    assert stages.loc["two", "peak_rss_mb"] == 0.0


def test_measured_outputs_keep_only_their_jobs_and_the_jobs_those_wait_for(tmp_path):
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    (tmp_path / "b").mkdir()
    for jobid in (1, 2, 3):
        (tmp_path / "b" / f"{jobid}.tsv").write_text(header + "1.0\t0:00:01\t10\t1\t1\t1\t0\t0\t1\t1\n")
    jobs = [PlannedJob(1, "a", {}, 1, "b/1.tsv", (), True, ("r/a.csv",)),
            PlannedJob(4, "side", {}, 1, "b/4.tsv", (), True, ("r/side.csv",)),
            PlannedJob(2, "cost", {}, 1, "b/2.tsv", (1,), True, ("r/cost.csv",)),
            PlannedJob(3, "book", {}, 1, "b/3.tsv", (1, 2), True, ("r/book.html",)),
            PlannedJob(0, "all", {}, 1, None, (3,), False)]
    costs, missing = job_costs(jobs, tmp_path, {}, measured_outputs=["r/a.csv"])
    assert [c.job.rule for c in costs] == ["a"] and missing == []
    costs, missing = job_costs(jobs, tmp_path, {}, measured_outputs=["r/cost.csv"])
    assert [c.job.rule for c in costs] == ["a", "cost"] and [j.rule for j in missing] == []
    with pytest.raises(RibworkInputError, match="r/nothing.csv written by no job"):
        job_costs(jobs, tmp_path, {}, measured_outputs=["r/nothing.csv"])
    costs, _ = job_costs(jobs, tmp_path, {})
    assert [c.job.rule for c in costs] == ["a", "cost", "book"]
