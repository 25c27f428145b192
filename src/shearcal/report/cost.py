"""What a profile's runs cost on this machine: the jobs' Snakemake benchmark files (one TSV per
job, its last line the job's last execution), summed per stage of the DAG.

The stage plan (stage -> benchmark files, relative to the profile's benchmark directory) comes
from the config (``shearcal.workflow_support.cost_plan``); a benchmark file in the directory that
the plan does not name is a job of a checkpointed stage (the calibration's sequential design, its
E report, a study on the recommended settings: HSS runs; the shear tests at the calibrated pair)
or of an earlier config, and is listed as such, never dropped."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

# Snakemake's benchmark columns used here: wall seconds, CPU seconds, peak resident memory [MB]
COLUMNS = {"s": "wall_s", "cpu_time": "cpu_s", "max_rss": "max_rss_mb"}
UNPLANNED_HSS = "HSS runs of checkpointed stages (calibration design, verification, E report, recommended-settings studies)"
UNPLANNED_SHEAR = "shear tests of a checkpointed stage (around the calibrated pair)"
# a folder's unplanned files and whose they are (a file in no such folder: an earlier config's)
UNPLANNED = {"hss/": UNPLANNED_HSS, "shear_test/": UNPLANNED_SHEAR}
# stages of their own target, outside `all` (cost_plan's "outside"): listed once they have run,
# never planned as left to run, never counted against the budget of `all`
OUTSIDE_ALL = "not in all: "


def read_benchmark(path: str | Path) -> dict[str, float]:
    """A job's wall, CPU and peak memory from its benchmark TSV (the last execution's line)."""
    table = pd.read_csv(path, sep="\t", na_values=["-", "NA"])
    if table.empty:
        raise ValueError(f"{path}: benchmark file without a measurement")
    last = table.iloc[-1]
    return {new: float(last[old]) for old, new in COLUMNS.items()}


def job_table(bench_dir: str | Path, stages: dict[str, list[str]], estimates: dict[str, float] | None = None,
              outside: dict[str, list[str]] | None = None) -> pd.DataFrame:
    """One row per planned or measured job: stage, job (benchmark file), run (measured or not),
    wall_s, cpu_s, max_rss_mb and the sizing model's estimate_core_h (NaN without one). A job
    planned in several stages (shared runs) counts once, in the first stage that names it.
    ``outside``: stages of targets outside `all`, whose jobs are listed only once they have run
    (stage named OUTSIDE_ALL + its name)."""
    bench_dir = Path(bench_dir)
    owner: dict[str, str] = {}
    for stage, files in stages.items():
        for f in files:
            owner.setdefault(f, stage)
    found = sorted(str(p.relative_to(bench_dir)) for p in bench_dir.rglob("*.tsv")) if bench_dir.is_dir() else []
    for stage, files in (outside or {}).items():
        for f in files:
            if f in found:
                owner.setdefault(f, OUTSIDE_ALL + stage)
    for f in found:
        if f not in owner:
            owner[f] = next((label for prefix, label in UNPLANNED.items() if f.startswith(prefix)),
                            f"not in this config ({Path(f).parent}/)")
    rows = []
    for job, stage in owner.items():
        path = bench_dir / job
        measured = read_benchmark(path) if path.is_file() else dict.fromkeys(COLUMNS.values(), float("nan"))
        rows.append({"stage": stage, "job": job, "run": path.is_file(), **measured,
                     "estimate_core_h": float((estimates or {}).get(job, float("nan")))})
    return pd.DataFrame(rows, columns=["stage", "job", "run", *COLUMNS.values(), "estimate_core_h"])


# A job whose cores were busy (CPU / wall) less than this share of its stage's median was paused
# or crowded out (SIGSTOP for a test run, another job beside it): its wall is not its own.
PAUSED_BUSY_SHARE = 0.8


def unpaused_wall(jobs: pd.DataFrame) -> pd.DataFrame:
    """``paused`` and ``wall_unpaused_s`` per job: a paused job's wall read as its CPU time over
    its stage's median cores busy (the stage's jobs share one layout); the others' as measured."""
    busy = jobs["cpu_s"] / jobs["wall_s"]
    typical = busy.groupby(jobs["stage"]).transform("median")
    paused = busy < PAUSED_BUSY_SHARE * typical
    return jobs.assign(paused=paused, wall_unpaused_s=jobs["wall_s"].where(~paused, jobs["cpu_s"] / typical))


def stage_summary(jobs: pd.DataFrame, stage_order: list[str]) -> pd.DataFrame:
    """Per stage (the plan's order, then the others): jobs run of planned, wall and CPU hours,
    the wall without pauses (:func:`unpaused_wall`), the largest job's wall and memory; a last
    row ``total``."""
    jobs = unpaused_wall(jobs)
    jobs = jobs.assign(estimate_run=jobs["estimate_core_h"].where(jobs["run"]),
                       estimate_left=jobs["estimate_core_h"].where(~jobs["run"]),
                       cpu_estimated=jobs["cpu_s"].where(jobs["estimate_core_h"].notna()))
    grouped = jobs.groupby("stage", sort=False)
    summary = pd.DataFrame({
        "jobs_run": grouped["run"].sum().astype(int),
        "jobs": grouped["run"].size(),
        "wall_h": grouped["wall_s"].sum() / 3600.0,
        "cpu_h": grouped["cpu_s"].sum() / 3600.0,
        "wall_unpaused_h": grouped["wall_unpaused_s"].sum() / 3600.0,
        "paused_jobs": grouped["paused"].sum().astype(int),
        "longest_job_min": grouped["wall_s"].max() / 60.0,
        "max_rss_mb": grouped["max_rss_mb"].max(),
        # the sizing model: its core-hours for the jobs run (beside their CPU hours) and those left
        "estimate_run_h": grouped["estimate_run"].sum(min_count=1),
        "cpu_estimated_h": grouped["cpu_estimated"].sum(min_count=1) / 3600.0,
        "estimate_left_h": grouped["estimate_left"].sum(min_count=1),
    })
    order = [s for s in stage_order if s in summary.index] + [s for s in summary.index if s not in stage_order]
    summary = summary.loc[order]
    total = pd.DataFrame({"jobs_run": [summary["jobs_run"].sum()], "jobs": [summary["jobs"].sum()],
                          "wall_h": [summary["wall_h"].sum()], "cpu_h": [summary["cpu_h"].sum()],
                          "wall_unpaused_h": [summary["wall_unpaused_h"].sum()],
                          "paused_jobs": [summary["paused_jobs"].sum()],
                          "longest_job_min": [summary["longest_job_min"].max()],
                          "max_rss_mb": [summary["max_rss_mb"].max()],
                          **{k: [summary[k].sum(min_count=1)] for k in ("estimate_run_h", "cpu_estimated_h", "estimate_left_h")}},
                         index=["total"])
    return pd.concat([summary, total])


def _h(x: float) -> str:
    return "-" if pd.isna(x) else f"{x:.2f}"


def markdown(summary: pd.DataFrame) -> str:
    """The stage table with what its sums mean."""
    lines = ["| stage | jobs run / planned | wall [h] | CPU [h] | wall without pauses [h] (jobs paused) | "
             "longest job [min] | peak RSS [MB] | "
             "sizing estimate of the jobs run [core-h] (their CPU [h]) | sizing estimate of the jobs left [core-h] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for stage, r in summary.iterrows():
        name = f"**{stage}**" if stage == "total" else stage
        lines.append(f"| {name} | {int(r.jobs_run)} / {int(r.jobs)} | {_h(r.wall_h)} | {_h(r.cpu_h)} | "
                     f"{_h(r.wall_unpaused_h)} ({int(r.paused_jobs)}) | "
                     f"{'-' if pd.isna(r.longest_job_min) else f'{r.longest_job_min:.1f}'} | "
                     f"{'-' if pd.isna(r.max_rss_mb) else f'{r.max_rss_mb:.0f}'} | "
                     f"{'-' if pd.isna(r.estimate_run_h) else f'{_h(r.estimate_run_h)} ({_h(r.cpu_estimated_h)})'} | "
                     f"{_h(r.estimate_left_h)} |")
    lines += ["", "From the jobs' Snakemake benchmark files (each job's last execution). When a LAMMPS job "
              "takes every core (`--cores` equal to its ranks, as on the 2-core reference machine) the jobs "
              "run one at a time, and the wall total is the wall time of those jobs in `snakemake all`; jobs without a benchmark file (tables, figures, the "
              "report: seconds each) are left out. A job's wall includes any time it was paused or shared its "
              "cores; its CPU time does not. A job whose cores were busy (CPU / wall) less than "
              f"{PAUSED_BUSY_SHARE:g} x its stage's median counts as paused, and its wall without pauses is its "
              "CPU time over that median. A stage's jobs not run yet read in the first column.",
              "", "The sizing estimate is `python -m shearcal sizing`'s (the config's `cluster` rates, from which a "
              "cluster's requested runtimes follow; FT4 beds at their bound of steps) for the jobs the config names "
              "(not the checkpointed ones): beside the measured CPU hours of the same jobs it says how far the sizing "
              "model is off on this machine, and for the jobs left it estimates what remains."]
    return "\n".join(lines) + "\n"


def budget_line(summary: pd.DataFrame, budget_h: float | None) -> str:
    """The profile's LAMMPS jobs' wall without pauses against its budget (report.budget_wall_hours):
    within, over, or within so far while planned jobs are left. Jobs of an earlier config are not
    counted, nor those of targets outside `all` (replicas)."""
    if budget_h is None:
        return ""
    ours = summary.drop(index=[s for s in summary.index
                               if s == "total" or s.startswith(("not in this config", OUTSIDE_ALL))])
    wall, cpu = float(ours["wall_unpaused_h"].sum()), float(ours["cpu_h"].sum())
    left = int(ours["jobs"].sum() - ours["jobs_run"].sum())
    verdict = "over" if wall > budget_h else ("within so far" if left else "within")
    paused = int(ours["paused_jobs"].sum())
    line = (f"**Budget:** this profile's LAMMPS jobs took {wall:.2f} h of wall time without pauses "
            f"({float(ours['wall_h'].sum()):.2f} h as measured, {paused} jobs paused; {cpu:.2f} CPU-h) against "
            f"its budget of {budget_h:g} h (`report.budget_wall_hours`): **{verdict}**")
    if left:
        est = ours["estimate_left_h"].sum(min_count=1)
        line += f"; {left} planned jobs not run yet" + ("" if pd.isna(est) else f" (sizing estimate {est:.2f} core-h)")
    return line + ". The summed wall time is the DAG's when its jobs run one at a time, each on every core.\n"


def cost_tables(plan: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(jobs, per-stage summary) of a ``cost`` plan (shearcal.workflow_support.cost_plan)."""
    jobs = unpaused_wall(job_table(plan["bench_dir"], plan["stages"], plan.get("estimates"), plan.get("outside")))
    return jobs, stage_summary(jobs, list(plan["stages"]))


def write_cost(settings: dict, out_md: Path, out_csv: Path) -> str:
    """cost.md (stamped) and cost.csv (one row per job) of the profile; return the Markdown."""
    from shearcal.core import atomic
    from shearcal.core.provenance import git_commit

    plan = settings["cost"]
    jobs, summary = cost_tables(plan)
    head = (f"# What the {settings['profile']} profile's jobs cost on this machine\n\n"
            f"Generated by rule cost_ledger (shearcal.report.cost): commit {git_commit()}, profile "
            f"{settings['profile']}, config hash {settings['config_hash']}; from {plan['bench_dir']}/.\n\n")
    budget = budget_line(summary, settings.get("budget_wall_hours"))
    text = head + (budget + "\n" if budget else "") + markdown(summary)
    atomic.write_text(out_md, text)
    with atomic.atomic_path(out_csv, suffix=".csv") as tmp:
        jobs.to_csv(tmp, index=False, float_format="%.3f")
    return text
