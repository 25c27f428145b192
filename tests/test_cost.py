"""The cost ledger sums the jobs' own benchmark files per stage, shared jobs once, nothing dropped."""

from __future__ import annotations

import math

import pytest

from shearcal.core.config import load_config
from shearcal.report.cost import UNPLANNED_HSS, budget_line, job_table, read_benchmark, stage_summary, unpaused_wall
from shearcal.workflow_support import cost_plan

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path, *rows):
    """A Snakemake benchmark file: one line per execution (wall s, max_rss MB, cpu s)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + "".join(f"{s}\t0:00:00\t{rss}\t1\t1\t1\t0\t0\t100\t{cpu}\n" for s, rss, cpu in rows))


def test_a_job_is_its_last_execution(tmp_path):
    _bench(tmp_path / "a.tsv", (10.0, 100.0, 19.0), (20.0, 150.0, 39.5))
    assert read_benchmark(tmp_path / "a.tsv") == {"wall_s": 20.0, "cpu_s": 39.5, "max_rss_mb": 150.0}
    (tmp_path / "empty.tsv").write_text(HEADER)
    with pytest.raises(ValueError, match="without a measurement"):
        read_benchmark(tmp_path / "empty.tsv")


def test_stages_sum_their_jobs_shared_once_and_the_unplanned_are_named(tmp_path):
    _bench(tmp_path / "hss/r1.tsv", (3600.0, 100.0, 7000.0))
    _bench(tmp_path / "hss/r2.tsv", (1800.0, 120.0, 3500.0))
    _bench(tmp_path / "hss/design7.tsv", (900.0, 90.0, 1700.0))  # a checkpointed stage's run
    _bench(tmp_path / "ft4/old.tsv", (60.0, 300.0, 110.0))  # an FT4 run of another config
    stages = {"study a": ["hss/r1.tsv", "hss/r2.tsv"], "study b": ["hss/r2.tsv", "hss/r3.tsv"]}
    estimates = {"hss/r1.tsv": 1.0, "hss/r3.tsv": 0.25}  # the sizing model's core-hours (r2: none)
    jobs = job_table(tmp_path, stages, estimates)
    assert dict(zip(jobs.job, jobs.stage)) == {"hss/r1.tsv": "study a", "hss/r2.tsv": "study a",
                                               "hss/r3.tsv": "study b", "hss/design7.tsv": UNPLANNED_HSS,
                                               "ft4/old.tsv": "not in this config (ft4/)"}
    summary = stage_summary(jobs, list(stages))
    # the plan's stages in its order, then the others, then the total
    assert list(summary.index) == ["study a", "study b", "not in this config (ft4/)", UNPLANNED_HSS, "total"]
    a, b, total = summary.loc["study a"], summary.loc["study b"], summary.loc["total"]
    assert (a.jobs_run, a.jobs) == (2, 2) and a.wall_h == pytest.approx(1.5) and a.cpu_h == pytest.approx(10500 / 3600)
    assert a.longest_job_min == pytest.approx(60.0) and a.max_rss_mb == 120.0
    assert (b.jobs_run, b.jobs) == (0, 1) and b.wall_h == 0.0 and math.isnan(b.longest_job_min)  # r3: not run
    # the sizing estimate beside the CPU hours of the same jobs (r1 only: r2 has none), and of the jobs left
    assert a.estimate_run_h == pytest.approx(1.0) and a.cpu_estimated_h == pytest.approx(7000 / 3600)
    assert math.isnan(a.estimate_left_h) and b.estimate_left_h == pytest.approx(0.25) and math.isnan(b.estimate_run_h)
    assert math.isnan(summary.loc[UNPLANNED_HSS].estimate_run_h)
    assert (total.estimate_run_h, total.estimate_left_h) == (pytest.approx(1.0), pytest.approx(0.25))
    assert (total.jobs_run, total.jobs) == (4, 5)
    assert total.wall_h == pytest.approx((3600 + 1800 + 900 + 60) / 3600)
    assert total.cpu_h == pytest.approx((7000 + 3500 + 1700 + 110) / 3600) and total.max_rss_mb == 300.0


def test_a_paused_jobs_wall_is_read_from_its_cpu_time(tmp_path):
    # three 2-rank runs kept both cores ~1.9 busy; the fourth was stopped for half its wall
    for name, wall, cpu in [("r1", 100.0, 190.0), ("r2", 200.0, 384.0), ("r3", 50.0, 94.0), ("r4", 400.0, 380.0)]:
        _bench(tmp_path / f"hss/{name}.tsv", (wall, 100.0, cpu))
    jobs = unpaused_wall(job_table(tmp_path, {"s": [f"hss/r{i}.tsv" for i in range(1, 5)]}))
    assert list(jobs.paused) == [False, False, False, True]
    median_busy = (1.88 + 1.9) / 2  # median of 1.9, 1.92, 1.88 and 0.95
    assert list(jobs.wall_unpaused_s) == pytest.approx([100.0, 200.0, 50.0, 380.0 / median_busy])
    s = stage_summary(jobs, ["s"]).loc["s"]
    assert s.paused_jobs == 1 and s.wall_h == pytest.approx(750 / 3600)
    assert s.wall_unpaused_h == pytest.approx((350 + 380 / median_busy) / 3600)


def test_the_budget_counts_this_configs_jobs_and_waits_for_the_jobs_left(tmp_path):
    _bench(tmp_path / "hss/r1.tsv", (3600.0, 100.0, 7000.0))
    _bench(tmp_path / "hss/design7.tsv", (1800.0, 90.0, 3400.0))  # a checkpointed stage's run: counts
    _bench(tmp_path / "ft4/old.tsv", (36000.0, 300.0, 70000.0))  # another config's 10 h: does not
    summary = stage_summary(job_table(tmp_path, {"a": ["hss/r1.tsv"]}), ["a"])
    assert budget_line(summary, None) == ""
    line = budget_line(summary, 2.0)
    assert "took 1.50 h of wall time without pauses (1.50 h as measured, 0 jobs paused; 2.89 CPU-h)" in line
    assert "budget of 2 h" in line and "**within**" in line
    assert "**over**" in budget_line(summary, 1.4)
    # a planned job not run yet: within so far, with what the sizing model gives for it
    summary = stage_summary(job_table(tmp_path, {"a": ["hss/r1.tsv", "hss/r2.tsv"]}, {"hss/r2.tsv": 0.5}), ["a"])
    line = budget_line(summary, 2.0)
    assert "**within so far**" in line and "1 planned jobs not run yet (sizing estimate 0.50 core-h)" in line
    # already over before the job left has run
    assert "**over**" in budget_line(summary, 1.0)


def test_the_plan_names_every_configured_job_once_per_stage():
    cfg = load_config("config/smoke.yaml")
    plan = cost_plan(cfg, "benchmarks/smoke")
    stages = plan["stages"]
    assert plan["bench_dir"] == "benchmarks/smoke"
    assert all(len(files) == len(set(files)) for files in stages.values())
    assert "sweep" in stages and all(f.startswith("hss/") and f.endswith(".tsv") for f in stages["sweep"])
    assert stages["engine benchmark"] == ["benchmark/engines.tsv"]
    assert any(f.startswith("ft4/consolidated/") for f in stages["FT4 beds (fill, consolidation)"])
    # every statically planned HSS and FT4 job has the sizing model's estimate, and nothing else does
    est = plan["estimates"]
    for stage in ("sweep", "FT4 beds (fill, consolidation)", "FT4 runs (Table 6, Figs. 9-12)"):
        assert all(est[f] > 0 for f in stages[stage]), stage
    assert not set(est) - {f for files in stages.values() for f in files}
    assert not any(f in est for f in stages["networks"] + stages["engine benchmark"])


def test_a_target_outside_all_is_listed_once_run_and_not_counted_in_the_budget(tmp_path):
    """The replicas (target replicas, not in all): their runs are named as theirs once they have
    run, never planned as left to run, and never counted against the budget of `all`."""
    from shearcal.report.cost import OUTSIDE_ALL

    _bench(tmp_path / "hss/r1.tsv", (3600.0, 100.0, 7000.0))
    _bench(tmp_path / "hss/rep1.tsv", (7200.0, 100.0, 14000.0))  # a replica that ran
    stages, outside = {"study a": ["hss/r1.tsv"]}, {"replicas": ["hss/rep1.tsv", "hss/rep2.tsv"]}
    jobs = job_table(tmp_path, stages, outside=outside)
    assert dict(zip(jobs.job, jobs.stage)) == {"hss/r1.tsv": "study a", "hss/rep1.tsv": OUTSIDE_ALL + "replicas"}
    line = budget_line(stage_summary(jobs, list(stages)), 1.5)
    assert "took 1.00 h" in line and "**within**" in line  # the 2 h replica is not all's
    # without the outside stage, the same file would be read as a checkpointed stage's, and counted
    assert dict(zip(*[job_table(tmp_path, stages)[c] for c in ("job", "stage")]))["hss/rep1.tsv"] == UNPLANNED_HSS


def test_the_default_plan_names_the_replicas_outside_all():
    plan = cost_plan(load_config(), "benchmarks/default")
    (name, files), = plan["outside"].items()
    cfg = load_config()
    # 3 pairs x 8 seeds, but the base's own seed may be a run of `all` (the sweep's, the design's)
    assert "replicas" in name and len(files) == len(cfg["replicas"]["pairs"]) * (len(cfg["replicas"]["seeds"]) - 1)
    from shearcal.core.config import hss_run_name, replica_runs

    base_seed_runs = {f"hss/{hss_run_name(r)}.tsv" for runs in replica_runs(cfg).values() for r in runs
                      if r["seed"] == cfg["hss"]["defaults"]["seed"]}
    assert len(base_seed_runs) == len(cfg["replicas"]["pairs"]) and not base_seed_runs & set(files)


def test_a_shear_test_no_plan_names_is_the_calibrated_pairs_checkpointed_stage_and_counted(tmp_path):
    """The shear tests around the calibrated pair are known only once the calibration has run:
    their benchmark files are listed as that checkpointed stage's, and count toward all's total."""
    from shearcal.report.cost import UNPLANNED_SHEAR

    _bench(tmp_path / "shear_test/pre1.tsv", (600.0, 100.0, 1200.0))  # the config's own pre-shear
    _bench(tmp_path / "shear_test/near.tsv", (1200.0, 100.0, 2400.0))  # one the design proposed
    stages = {"shear test": ["shear_test/pre1.tsv"]}
    jobs = job_table(tmp_path, stages)
    assert dict(zip(jobs.job, jobs.stage)) == {"shear_test/pre1.tsv": "shear test", "shear_test/near.tsv": UNPLANNED_SHEAR}
    summary = stage_summary(jobs, list(stages))
    assert summary.loc["total"].wall_h == pytest.approx(0.5)
