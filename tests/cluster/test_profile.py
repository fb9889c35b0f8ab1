"""The Slurm profile's resources: derived from benchmarks with the stated margins, checked against
the cluster before anything is submitted, and used to explain a job Slurm killed."""

import pytest
import yaml

from ribwork.cluster.benchmarks import read_benchmark
from ribwork.cluster.jobs import PlannedJob, planned_jobs
from ribwork.cluster.profile import (GENERATED_MARKER, Margins, RuleNeed, SnakemakeOverhead, check_profile,
                                     diagnose_kills, measured_source, recorded_overhead, request_for, rule_needs,
                                     with_recorded_needs, write_profile_resources)
from ribwork.cluster.slurm import Partition, job_end_from_log, parse_sinfo, slurm_minutes
from ribwork.errors import RibworkInputError

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"

# What Slurm 22.05 (Debian 12) wrote into the job's --output file, from jobs run on the test cluster.
TIME_LOG = "slurmstepd-vm: error: *** JOB 3 ON vm CANCELLED AT 2026-12-20T15:24:20 DUE TO TIME LIMIT ***\n"
MEMORY_LOG = ("slurmstepd-vm: error: StepId=2.batch exceeded memory limit (329965568 > 52428800), being killed\n"
              "slurmstepd-vm: error: Exceeded job memory limit\n"
              "slurmstepd-vm: error: *** JOB 2 ON vm CANCELLED AT 2026-12-20T15:23:01 ***\n")
CANCEL_LOG = "slurmstepd-vm: error: *** JOB 4 ON vm CANCELLED AT 2026-12-20T15:24:28 ***\n"


def _job(jobid, rule, threads=1, deps=(), benchmark=None, runs_code=True):
    return PlannedJob(jobid=jobid, rule=rule, wildcards={}, threads=threads, benchmark=benchmark,
                      depends_on=tuple(deps), runs_code=runs_code)


def test_benchmark_takes_the_largest_repeat_and_skips_na(tmp_path):
    path = tmp_path / "b.tsv"
    path.write_text(HEADER + "2.5\t0:00:02\t100.0\t1\t1\t1\t0\t0\t10\t1.5\n"
                    "3.5\t0:00:03\tNA\t1\t1\t1\t0\t0\t10\t2.0\n", encoding="utf-8")
    m = read_benchmark(path)
    assert (m.wall_s, m.cpu_s, m.max_rss_mb) == (3.5, 2.0, 100.0)


def test_benchmark_without_its_columns_names_the_file(tmp_path):
    path = tmp_path / "b.tsv"
    path.write_text("seconds\tmemory\n1\t2\n", encoding="utf-8")
    with pytest.raises(RibworkInputError, match=r"b\.tsv: column\(s\) s, max_rss, cpu_time missing"):
        read_benchmark(path)


def test_request_adds_the_documented_margins():
    need = RuleNeed(rule="surfaces", jobs=1, threads=1, wall_s=41.7, cpu_s=15.1, max_rss_mb=318.0)
    req = request_for(need, SnakemakeOverhead(rss_mb=300.0, wall_s=12.0), Margins())
    # memory 1.5 * 318 + 2 * 300 = 1077 MB -> 1100; time 2 * 41.7 + 2 * 12 + 60 = 167.4 s -> 3 min
    assert (req.mem_mb, req.runtime_min) == (1100, 3)


def test_rule_needs_take_the_largest_job_and_list_unmeasured_rules(tmp_path):
    (tmp_path / "benchmarks").mkdir()
    for name, wall, rss in (("a1", 5.0, 100.0), ("a2", 9.0, 80.0)):
        (tmp_path / "benchmarks" / f"{name}.tsv").write_text(
            HEADER + f"{wall}\t0:00:05\t{rss}\t1\t1\t1\t0\t0\t10\t1.0\n", encoding="utf-8")
    jobs = [_job(1, "a", benchmark="benchmarks/a1.tsv"), _job(2, "a", benchmark="benchmarks/a2.tsv"),
            _job(3, "b", benchmark="benchmarks/b.tsv"), _job(0, "all", runs_code=False)]
    needs, unmeasured = rule_needs(jobs, tmp_path)
    assert [(n.rule, n.jobs, n.wall_s, n.max_rss_mb) for n in needs] == [("a", 2, 9.0, 100.0)]
    assert unmeasured == ["b"]
    # a second run that measured the rule added since (b) and a slower repeat of a1: each job's largest counts
    later = tmp_path / "later"
    (later / "benchmarks").mkdir(parents=True)
    for name, wall, rss in (("a1", 12.0, 90.0), ("b", 3.0, 50.0)):
        (later / "benchmarks" / f"{name}.tsv").write_text(
            HEADER + f"{wall}\t0:00:05\t{rss}\t1\t1\t1\t0\t0\t10\t1.0\n", encoding="utf-8")
    needs, unmeasured = rule_needs(jobs, [tmp_path, later])
    assert [(n.rule, n.wall_s, n.max_rss_mb) for n in needs] == [("a", 12.0, 100.0), ("b", 3.0, 50.0)]
    assert unmeasured == []


def _profile(tmp_path, set_resources, head="executor: slurm\n"):
    profile = tmp_path / "slurm"
    profile.mkdir(exist_ok=True)
    (profile / "config.yaml").write_text(head + yaml.safe_dump({"set-resources": set_resources}), encoding="utf-8")
    return profile


PARTITIONS = {"main": Partition("main", default=True, available=True, max_time_min=60.0, cpus_per_node=2,
                                memory_per_node_mb=4000)}


def test_check_passes_a_profile_that_fits(tmp_path):
    profile = _profile(tmp_path, {"a": {"mem_mb": 1000, "runtime": 5, "cpus_per_task": 2}})
    assert check_profile(profile, [_job(1, "a", threads=2), _job(0, "all", runs_code=False)], PARTITIONS) == []


def test_check_names_a_rule_without_resources(tmp_path):
    profile = _profile(tmp_path, {"a": {"mem_mb": 1000, "runtime": 5, "cpus_per_task": 1}})
    problems = check_profile(profile, [_job(1, "a"), _job(2, "new_rule")], PARTITIONS)
    assert len(problems) == 1 and problems[0].startswith("rule new_rule: no mem_mb, runtime, cpus_per_task")


def test_check_names_the_rule_and_the_missing_partition(tmp_path):
    profile = _profile(tmp_path, {"a": {"mem_mb": 1000, "runtime": 5, "cpus_per_task": 1}})
    problems = check_profile(profile, [_job(1, "a")], PARTITIONS, {"slurm_partition": "gpu-large"})
    assert problems == ["rule a: partition 'gpu-large' does not exist on this cluster (sinfo lists: main); "
                        "set SLURM_PARTITION or slurm_partition in the profile to one of them"]


def test_check_refuses_jobs_the_partition_cannot_hold(tmp_path):
    profile = _profile(tmp_path, {"a": {"mem_mb": 9000, "runtime": 120, "cpus_per_task": 1},
                                  "b": {"mem_mb": 100, "runtime": 1, "cpus_per_task": 1}})
    problems = check_profile(profile, [_job(1, "a"), _job(2, "b", threads=2)], PARTITIONS)
    assert any(p.startswith("rule a: asks mem_mb 9000") for p in problems)
    assert any(p.startswith("rule a: asks runtime 120 min") for p in problems)
    assert any(p.startswith("rule b: set-resources cpus_per_task is 1 but the rule runs 2") for p in problems)


def test_writing_resources_keeps_the_hand_written_head(tmp_path):
    profile = tmp_path / "slurm"
    profile.mkdir()
    (profile / "config.yaml").write_text("executor: slurm\njobs: 7\n", encoding="utf-8")
    need = RuleNeed(rule="a", jobs=1, threads=2, wall_s=10.0, cpu_s=15.0, max_rss_mb=200.0)
    overhead, margins = SnakemakeOverhead(rss_mb=300.0, wall_s=10.0), Margins()
    for _ in range(2):  # the second write replaces the first's generated tail
        write_profile_resources(profile, [request_for(need, overhead, margins)], overhead, margins, "a test")
    text = (profile / "config.yaml").read_text(encoding="utf-8")
    assert text.count(GENERATED_MARKER) == 1
    loaded = yaml.safe_load(text)
    assert loaded["jobs"] == 7
    # 1.5 * 200 + 600 = 900 MB; 2 * 10 + 20 + 60 = 100 s -> 2 min
    assert loaded["set-resources"] == {"a": {"mem_mb": 900, "runtime": 2, "cpus_per_task": 2}}
    assert (profile / "measured.csv").read_text(encoding="utf-8").splitlines()[1] == "a,1,2,10.0,15.0,200,900,2"


def test_a_later_run_merges_with_the_recorded_measurements(tmp_path):
    """--keep-measured: each rule keeps the larger of its recorded and new need, rules the new run did not measure
    keep theirs, rules the workflow no longer has are dropped; the recorded Snakemake overhead is read back."""
    profile = tmp_path / "slurm"
    profile.mkdir()
    (profile / "config.yaml").write_text("executor: slurm\n", encoding="utf-8")
    overhead, margins = SnakemakeOverhead(rss_mb=231.0, wall_s=4.0), Margins()
    recorded = [RuleNeed("a", 2, 1, 100.0, 90.0, 300.0), RuleNeed("b", 1, 2, 10.0, 15.0, 200.0),
                RuleNeed("gone", 1, 1, 1.0, 1.0, 50.0)]
    write_profile_resources(profile, [request_for(n, overhead, margins) for n in recorded], overhead, margins,
                            "an earlier run")
    now = [RuleNeed("a", 1, 1, 150.0, 80.0, 250.0), RuleNeed("c", 3, 1, 5.0, 4.0, 100.0)]
    merged = {n.rule: n for n in with_recorded_needs(profile, now, {"a", "b", "c"})}
    assert sorted(merged) == ["a", "b", "c"]
    assert merged["a"] == RuleNeed("a", 2, 1, 150.0, 90.0, 300.0)
    assert merged["b"] == recorded[1] and merged["c"] == now[1]
    assert recorded_overhead(profile) == overhead
    assert measured_source(profile) == "an earlier run"


def test_sinfo_and_slurm_times_are_read():
    parts = parse_sinfo("main*|up|infinite|2|23081\nlong|up|2-00:00:00|4+|64000\nbroken|down|30:00|2|1000\n")
    assert parts["main"].default and parts["main"].max_time_min == float("inf")
    assert parts["long"].max_time_min == 2880 and parts["long"].cpus_per_node == 4
    assert not parts["broken"].available and parts["broken"].max_time_min == 30
    assert slurm_minutes("1:30:00") == 90 and slurm_minutes("5") == 5 and slurm_minutes("2:30") == 2.5


def test_slurm_logs_tell_time_memory_and_cancellation_apart():
    assert job_end_from_log(TIME_LOG).reason == "time"
    memory = job_end_from_log(MEMORY_LOG)
    assert memory.reason == "memory" and round(memory.used_mb) == 315 and memory.limit_mb == 50
    assert job_end_from_log(CANCEL_LOG).reason == "cancelled"
    assert job_end_from_log("Building DAG of jobs...\nFinished job 0.\n") is None


def test_diagnosis_names_rule_limit_and_measured_need(tmp_path):
    profile = _profile(tmp_path, {"map_thickness": {"mem_mb": 50, "runtime": 1, "cpus_per_task": 1},
                                  "surfaces": {"mem_mb": 1100, "runtime": 3, "cpus_per_task": 1}})
    (profile / "measured.csv").write_text("rule,jobs,threads,wall_s,cpu_s,max_rss_mb,mem_mb,runtime_min\n"
                                          "map_thickness,1,1,12.0,11.0,310,50,1\n"
                                          "surfaces,1,1,41.7,15.1,318,1100,3\n", encoding="utf-8")
    logs = tmp_path / "slurm_logs"
    (logs / "rule_map_thickness").mkdir(parents=True)
    (logs / "rule_map_thickness" / "2.log").write_text(MEMORY_LOG, encoding="utf-8")
    (logs / "rule_surfaces").mkdir()
    (logs / "rule_surfaces" / "3.log").write_text(TIME_LOG, encoding="utf-8")
    reports = diagnose_kills(logs, profile)
    assert len(reports) == 2
    memory = next(r for r in reports if r.startswith("rule map_thickness"))
    assert "memory limit (50 MB; it used 315 MB)" in memory
    assert "measured peak RSS 310 MB" in memory and "set-resources map_thickness.mem_mb" in memory
    time = next(r for r in reports if r.startswith("rule surfaces"))
    # No Slurm here to ask for the job's time limit: the profile's value is named.
    assert "time limit (runtime 3 min of the profile)" in time and "measured wall time 41.7 s" in time


@pytest.mark.parametrize("name", ["quick", "default"])
def test_shipped_profile_covers_every_rule_of_the_shipped_configurations(repo, tmp_path, name):
    """A rule added without measured resources fails here, as `ribwork cluster check` would
    before submitting anything."""
    jobs = planned_jobs(repo / "Snakefile", tmp_path, [str(repo / "workflow" / "config" / f"{name}.yaml")])
    roomy = {"any": Partition("any", default=True, available=True, max_time_min=float("inf"),
                              cpus_per_node=1024, memory_per_node_mb=10**9)}
    assert check_profile(repo / "workflow" / "profiles" / "slurm", jobs, roomy) == []
