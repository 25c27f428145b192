"""Glue between the Snakefile and the package: the layered config, validated, and the settings
each job receives on its command line.

Jobs never read a shared config file: every job gets, as a ``params`` entry, exactly the
settings that decide its output (JSON). Snakemake reruns a job when that entry changes (its
``params`` rerun trigger), and another invocation with another config cannot change what a
running job computes. Nothing here writes a file: parsing the Snakefile (also ``-n``,
``--lint``) leaves the tree as it was.
"""

from __future__ import annotations

import json
import os
import re

from shearcal.core.atomic import netcdf_is_readable
from shearcal.core.config import (
    ConfigError, merge_run, calibration_run, layers_that_broke, hss_run_name, hss_runs_by_name, load_config, network_runs, resolve_hss_run, replica_runs, study_run_names, sweep_runs, uses_recommended,
)
from shearcal.core.settings import RUNNER_PHYSICS, common_settings, hss_settings  # noqa: F401 (hss_settings: the Snakefile's)
from shearcal.core.measurements import read_measurements
from shearcal.core.templates import TEMPLATE_DIR_ENV
from shearcal.core.runner import PROGRESS_ENV, RESTART_READ_ENV, RESTART_READ_PER_MB_ENV, START_ATTEMPTS_ENV, START_TIMEOUT_ENV
from shearcal.core.numerics import largest_overlap, run_timestep
from shearcal.ft4.setup import ft4_setup
from shearcal.hss.setup import hss_job_size
from shearcal.report.verdict import rule_from_config
from shearcal.shear_test import plan as shear_test_plan
from shearcal.sizing import ft4_stage_jobs, stage_runs
from shearcal.ft4.naming import (
    FT4_RUN_SOURCES, table_replica_names, table_run_names, consolidation_name, consolidations_by_name, ft4_runs_by_name, wall_friction_runs,
)

def source_path(workflow, relative: str) -> str:
    """A file of the workflow's own (templates, paper tables, config): as written when the work
    happens in the workflow's folder (so rerun triggers see the paths they always saw), else
    absolute into it (``snakemake -s <checkout>/Snakefile --directory <elsewhere>``)."""
    if os.path.realpath(os.getcwd()) == os.path.realpath(workflow.basedir):
        return relative
    return os.path.join(workflow.basedir, relative)


def load_workflow_config(workflow) -> dict:
    """config/config.yaml, each --configfile in turn, then --config: Snakemake's order, read
    with YAML 1.2 numbers and validated before any job is scheduled. A bad value stops the
    workflow with one line naming the file, line or key. Base config, schema and measurement
    files come from the workflow's own folder (:func:`source_path`)."""
    settings = workflow.config_settings
    elsewhere = source_path(workflow, "") != ""
    files, overrides = tuple(settings.configfiles), dict(settings.config or {})
    source = workflow.basedir
    try:
        config = load_config(*files, overrides=overrides, source=source, absolute_data=elsewhere)
    except ConfigError as exc:
        raise SystemExit(f"shearcal: {exc}") from None
    try:
        check_workflow_config(config)
    except ConfigError as exc:  # the layer that first made it so named (two overlays valid alone)
        build = lambda layers, over: load_config(*layers, overrides=over, source=source, absolute_data=elsewhere)  # noqa: E731
        raise SystemExit(f"shearcal: {layers_that_broke(exc, files, overrides, build, check_workflow_config)}") from None
    # where the templates the rules declare lie (shearcal.core.templates)
    os.environ[TEMPLATE_DIR_ENV] = os.path.abspath(source_path(workflow, "lammps_inputs"))
    # how often a job prints progress is display, not physics: it travels in the environment
    os.environ[PROGRESS_ENV] = str(config["runner"]["progress_every_s"])
    # so is how long a resumed LAMMPS may take to read its restart (a corrupt one hangs it)
    os.environ[RESTART_READ_ENV] = str(config["runner"]["restart_read_timeout_s"])
    os.environ[RESTART_READ_PER_MB_ENV] = str(config["runner"]["restart_read_timeout_s_per_mb"])
    # so is how a cluster launch is watched (cluster.start_timeout_s, start_attempts)
    cluster = config.get("cluster") or {}
    if "start_timeout_s" in cluster:
        os.environ[START_TIMEOUT_ENV] = str(cluster["start_timeout_s"])
        os.environ[START_ATTEMPTS_ENV] = str(cluster["start_attempts"])
    return config


def check_workflow_config(config: dict) -> None:
    """Every check the Snakefile runs on a loaded config while it parses, beyond load_config's
    (schema, core's cross-key rules, the measurements): every stage's runs resolved and named
    (each FT4 run's cell, overrides included, built and checked by shearcal.ft4.geometry), the
    settings its rules' params carry and the job sizes of their resources. ``python -m shearcal
    validate`` runs it too: "valid" there means the workflow plans. Raises ConfigError."""
    hss_runs_by_name(config)  # duplicate names with different settings are an error
    network_runs(config)
    ft4_runs_by_name(config, FT4_RUN_SOURCES)
    if config.get("ft4"):
        ft4_table_settings(config)  # Table 6's pairs and replicas among the runs
    if config.get("wall_friction"):
        wall_friction_settings(config)
    snapshot_selection(config)
    cost_settings(config)  # every planned job sized (the FT4 head built from its cell)
    check_plausible_cost(config)


# A week of wall time for one run at its sized tasks and the configured rate (cluster.*_per_task):
# 18x the paper profile's longest (Table 3's I = 6.4e-7 at N = 6000, E = 2.5e7: 0.38 days). Past it a
# run is a slip (E or P by powers of ten, a tiny inertial number), not a plan.
MAX_PLAUSIBLE_RUN_DAYS = 7.0


def check_plausible_cost(config: dict) -> None:
    """Every planned HSS and FT4 job's predicted wall time under MAX_PLAUSIBLE_RUN_DAYS, and each
    FT4 run's predicted largest overlap under its runner's bound (HSS runs: core's
    implausible_run). An HSS run with unvalidated_numerics: true may exceed the time. Raises ConfigError."""
    bound = MAX_PLAUSIBLE_RUN_DAYS * 86400.0
    for stage, runs in stage_runs(config).items():
        for name, run in runs:
            size = hss_job_size(config, run)
            if size.estimated_seconds > bound and not run.get("unvalidated_numerics", False):
                raise ConfigError(
                    f"{stage}: run {name} would take {size.estimated_seconds / 86400:.3g} days on {size.tasks} tasks "
                    f"({size.atom_steps:.3g} atom-steps at the cluster section's measured rate for its engine), more than "
                    f"{MAX_PLAUSIBLE_RUN_DAYS:g} days: check E, P and the inertial number (the time step is "
                    f"{run_timestep(config, run):.3g} s), or set unvalidated_numerics: true on the run (or its study's base) "
                    "to run it anyway")
    for name, run in ft4_runs_by_name(config, FT4_RUN_SOURCES).items():
        setup = ft4_setup(config, run)
        overlap = largest_overlap(setup.material, float(run["normal_stress_Pa"]))
        if overlap > setup.overlap_bound:
            raise ConfigError(
                f"FT4 run {name}: predicted largest overlap {overlap / setup.material.diameter:.3g} d_p (Hertz at "
                f"normal_stress_Pa = {run['normal_stress_Pa']:g}, E = {setup.material.youngs_modulus:g} Pa) > "
                f"{setup.overlap_bound / setup.material.diameter:g} d_p, where its runner stops it as unstable: "
                "raise E or lower the normal stress")
    for stage, sizes in ft4_stage_jobs(config).items():
        for name, size in sizes:
            if size.estimated_seconds > bound:
                raise ConfigError(
                    f"{stage}: {name} would take {size.estimated_seconds / 86400:.3g} days on {size.tasks} tasks "
                    f"({size.atom_steps:.3g} atom-steps at cluster.ft4_atom_steps_per_second_per_task), more than "
                    f"{MAX_PLAUSIBLE_RUN_DAYS:g} days: check E, the normal stress, rotation_deg and the time step")


def study_settings(config: dict, study: str) -> dict:
    return {**common_settings(config), "profile": config["profile"], "hss": {"defaults": config["hss"]["defaults"]},
            "study": study, "spec": config["studies"][study],
            # the accuracy a stability study judges a time step by (convergence's tolerance)
            "tolerance_mu_star": config.get("convergence", {}).get("tolerance_mu_star", 0.01)}


def convergence_settings(config: dict) -> dict:
    return {**common_settings(config), "hss": {"defaults": config["hss"]["defaults"]}, "convergence": config["convergence"]}


# calibration keys only some of its jobs read: the sequential design's stopping rule only its
# iterations, the E report's moduli only the E report (the sweep's grid: below). A job gets the
# rest (measurements, base, ranges, observable, seed) and only its own of these, so that a change
# to one reruns exactly the jobs it decides.
CALIBRATION_JOB_KEYS = {
    "iteration": ("initial_runs", "batch", "max_runs", "max_iterations", "target_sd_mu_r"),
    "e_report": ("report_E",),
    "verification": ("verification_seeds",),
    "coverage": ("coverage",),
    "final": ("sheared_solid_fraction",),  # the joint posterior of calibration.md: the design never reads it
}
# a job that reads another job's keys too: the coverage loops run the design's own stopping rules
CALIBRATION_JOB_READS = {"coverage": ("iteration",)}


def calibration_settings_of(config: dict, job: str | None = None) -> dict:
    """The settings of a calibration job (``job``: iteration, final, sweep, numerics_check,
    e_design, e_report, coverage; None: every key, for the command line): the measurements, the design's
    base and ranges, and the keys of CALIBRATION_JOB_KEYS that are ``job``'s."""
    own = {"e_design": "e_report", "verification_design": "verification"}.get(job, job)
    mine = {own, *CALIBRATION_JOB_READS.get(own, ())}
    cal = {k: v for k, v in config["calibration"].items()
           if job is None or not any(k in keys for j, keys in CALIBRATION_JOB_KEYS.items() if j not in mine)}
    out = {**common_settings(config), "profile": config["profile"], "hss": {"defaults": config["hss"]["defaults"]},
           "calibration": cal}
    if job in (None, "sweep"):
        out["sweep"] = config.get("sweep") or {}
    return out


def calibration_locus_settings(config: dict) -> dict:
    """The shear tests at the calibrated pair (shearcal.calibration.locus): the calibration's
    measurements, base and box, and the shear test's section (its base, seeds, stresses)."""
    spec = config["shear_test"]
    # the keys the design and the report read: a change to the stage's own pairs reruns neither
    return {**calibration_settings_of(config, "locus"),
            "shear_test": {k: spec[k] for k in ("base", "seeds", "pre_shear_stresses_Pa", "calibrated_pair") if k in spec}}


def replicas_settings(config: dict) -> dict:
    """The replica stage's job: its pairs and seeds, and the numerics they run on (for the table)."""
    return {"replicas": config["replicas"], "calibration": {"base": config["calibration"]["base"]}}


def replica_run_names(config: dict) -> list[str]:
    """The HSS runs of the replica stage, every pair's seeds in turn."""
    return [hss_run_name(r) for runs in replica_runs(config).values() for r in runs]


def ft4_settings(config: dict, name: str) -> dict:
    """What an FT4 run computes from: its run (cell resolved), the material, the contact law, and
    the force-network bins it reports its shear zone's PDFs on (the HSS networks')."""
    return {**common_settings(config), "run": ft4_runs_by_name(config, FT4_RUN_SOURCES)[name],
            "networks": network_analysis_settings(config)["networks"]}


def ft4_table_settings(config: dict) -> dict:
    """The FT4 table's job: which runs make Table 6, and the experiment's mu* for Fig. 11."""
    ft4 = config["ft4"]
    out = {"ft4": {"defaults": ft4["defaults"], "table_runs": table_run_names(config),
                   "table_replicas": table_replica_names(config)}}
    cal = config.get("calibration") or {}
    if cal.get("experiment"):
        m = read_measurements(cal)
        out["mu_star_exp"] = [m.mu_star, m.mu_star_pm]
    return out


def ft4_cell_size_settings(config: dict) -> dict:
    """The cell-size study's job: its sizes [d_p] and the tolerance on mu* that calls a size converged."""
    return {"cell_size_study_dp": list((config.get("ft4") or {}).get("cell_size_study_dp") or []),
            "tolerance_mu_star": float(config["convergence"]["tolerance_mu_star"])}


def wall_friction_settings(config: dict) -> dict:
    """The wall-friction table's job: the study (pair, mu_w, loadings, the +- on mu_w), which
    run is which (loading, mu_w), and whether the calibration's slope is read."""
    wf = config["wall_friction"]
    runs = wall_friction_runs(config)
    return {"profile": config["profile"],
            "wall_friction": {k: wf[k] for k in ("pair", "mu_w", "loadings", "mu_w_uncertainty", "calibration_sensitivity")},
            "runs": [{"loading": loading, "mu_w": mu_w, "name": name} for (loading, mu_w), name in runs.items()]}


def wall_friction_uses_calibration(config: dict) -> bool:
    """The sensitivity of the calibrated mu_r needs calibration.nc: when asked and configured."""
    wf = config.get("wall_friction") or {}
    return bool(wf.get("calibration_sensitivity", True) and config.get("calibration"))


def network_settings(config: dict, run: dict) -> dict:
    """A network continuation: the HSS run's own settings and the dump's (networks section, the
    analysis keys left out: changing bins must not rerun LAMMPS)."""
    net = config["networks"]
    return {**hss_settings(config, run), "networks": {"strain": net["strain"], "snapshots": net["snapshots"]}}


def network_analysis_settings(config: dict) -> dict:
    net = config["networks"]
    return {"profile": config["profile"], "networks": {k: net[k] for k in ("force_bins", "force_range", "angle_bins")}}


def benchmark_settings(config: dict) -> dict:
    # a whole (small) config: the benchmark validates its shortened run like any other
    return {**common_settings(config), "profile": config["profile"], "runner": {**common_settings(config)["runner"], "mpi_ranks": 1},
            "hss": {"defaults": config["hss"]["defaults"], "runs": [{}]}, "benchmark": config["benchmark"]}


def calibration_data_files(config: dict) -> list[str]:
    """The measurement files the calibration's jobs read: declared inputs, so that editing a
    measurement reruns what was computed from it."""
    cal = config.get("calibration") or {}
    return sorted(s[k] for s in (cal.get("experiment", {}), cal.get("sliding", {}))
                  for k in ("file", "yield_locus_file") if k in s)


REPORT_TABLES = ("table3_shear_rate", "table4_particle_number", "table5_youngs_modulus", "table7_rolling_models")


def report_plan(config: dict) -> dict:
    """Which of the report's items this profile's DAG produces, from the config alone (never
    from which files happen to exist): studies by their compare_with, the sweep when its grid is
    given, the networks when networks.runs is, FT4 and wall friction when their sections exist."""
    studies = {t: sorted(s for s, spec in config.get("studies", {}).items() if spec.get("compare_with") == t)
               for t in REPORT_TABLES}
    sweep = config.get("sweep") or {}
    return {"studies": studies, "sweep": bool(sweep.get("mu") and sweep.get("mu_r")),
            "networks": bool((config.get("networks") or {}).get("runs")),
            "ft4": bool(config.get("ft4")), "wall_friction": bool(config.get("wall_friction")),
            "shear_test": bool(config.get("shear_test")),
            "stress_control": "stress_control" in config.get("studies", {}),
            "calibration_locus": bool((config.get("shear_test") or {}).get("calibrated_pair"))}


def report_inputs(config: dict, results: str, paper: str = "data/reference/angus2020_tables.yaml") -> dict[str, str]:
    """The report's inputs (name -> path): the outputs of the stages in this profile's plan, and
    the agreed files of the stages to come (docs/architecture.md, "Report contract")."""
    plan = report_plan(config)
    inputs = {"paper": paper, "hss_summary": f"{results}/hss/summary.nc"}
    for studies in plan["studies"].values():
        inputs.update({f"study_{s}": f"{results}/studies/{s}/table.csv" for s in studies})
    if plan["sweep"]:
        inputs.update(sweep_nc=f"{results}/sweep/sweep.nc", sweep_fig7=f"{results}/sweep/figure7.png")
    if plan["networks"]:
        inputs.update(networks_nc=f"{results}/networks/networks.nc", networks_md=f"{results}/networks/fabric.md",
                      fig8=f"{results}/networks/figure8.png", fig9=f"{results}/networks/figure9.png")
    if plan["ft4"]:
        inputs.update(ft4_table6=f"{results}/ft4/table6.nc", ft4_cell_size=f"{results}/ft4/cell_size/cell_size.nc",
                      **{f"ft4_fig{n}": f"{results}/ft4/figure{n}.png" for n in (10, 11, 12)})
    if plan["wall_friction"]:
        inputs.update(wall_table8=f"{results}/wall_friction/table8.nc", wall_fig13=f"{results}/wall_friction/figure13.png")
    if plan["stress_control"]:
        inputs.update(stress_control_md=f"{results}/shear_test/stress_control.md")
    if plan["shear_test"]:
        inputs.update(yield_locus_md=f"{results}/shear_test/yield_locus.md")
    if plan["calibration_locus"]:
        inputs.update(calibration_locus_md=f"{results}/calibration/locus/locus.md")
    return inputs


# display only: how often jobs print progress and how a launch or a restart read is watched change no result
DISPLAY_ONLY = {"runner": ("progress_every_s", "restart_read_timeout_s", "restart_read_timeout_s_per_mb"), "cluster": ("start_timeout_s", "start_attempts"),
                "report": ("snapshot_only",)}


def config_hash(config: dict) -> str:
    """A short hash of the resolved config (the stamp of the report and of docs/measured/),
    display-only keys left out, so that they rerun nothing."""
    import copy
    import hashlib

    physics = copy.deepcopy(config)
    for section, keys in DISPLAY_ONLY.items():
        for key in keys:
            (physics.get(section) or {}).pop(key, None)
    return hashlib.sha256(as_json(physics).encode()).hexdigest()[:12]


# Each LAMMPS job's Snakemake benchmark file under benchmark_dir, with the rule's wildcards: one
# spelling for the rules' `benchmark:` and the cost ledger's plan (a mismatch would read "not run").
BENCHMARK_FILES = {"hss": "hss/{run}.tsv", "network": "networks/{run}.tsv",
                   "ft4_bed": "ft4/consolidated/{ft4bed}.tsv", "ft4_run": "ft4/{ft4run}.tsv",
                   "ft4_cell_size": "ft4/cell_size.tsv", "engines": "benchmark/engines.tsv",
                   "shear_pre": "shear_test/{preshear}.tsv", "shear_point": "shear_test/{preshear}.{point}.tsv"}


def benchmark_files(kind: str, names) -> list[str]:
    """The benchmark files of a rule's jobs, one per wildcard value in ``names``."""
    template = BENCHMARK_FILES[kind]
    wildcard = re.findall(r"{(\w+)}", template)
    return [template.format(**dict.fromkeys(wildcard, n)) for n in names]


def cost_plan(config: dict, bench_dir: str) -> dict:
    """The report's cost ledger plan: stage -> the benchmark files (relative to ``bench_dir``) of
    the jobs the config names, in the DAG's order. The calibration's sequential design, its E
    report and the recommended-settings studies are checkpointed (their runs are known only at run
    time): shearcal.report.cost lists their files as such."""
    hss = lambda names: benchmark_files("hss", names)  # noqa: E731
    stages = {"HSS runs (hss.runs)": hss(sorted({hss_run_name(resolve_hss_run(config, i))
                                                 for i in range(len(config["hss"]["runs"]))}))}
    for study in config.get("studies", {}):
        if not uses_recommended(config, study):
            stages[f"study {study}"] = hss(study_run_names(config, study))
    if config.get("calibration"):
        stages["sweep"] = hss(sorted({hss_run_name(r) for r in sweep_runs(config)}))
    stages["networks"] = benchmark_files("network", sorted({hss_run_name(r) for r in network_runs(config)}))
    if config.get("ft4") or config.get("wall_friction"):
        stages["FT4 beds (fill, consolidation)"] = benchmark_files("ft4_bed", sorted(consolidations_by_name(config)))
        stages["FT4 runs (Table 6, Figs. 9-12)"] = benchmark_files("ft4_run", sorted(ft4_runs_by_name(config)))
        stages["FT4 cell-size study"] = [BENCHMARK_FILES["ft4_cell_size"]] if config.get("ft4") else []
        stages["wall-friction runs (Table 8)"] = benchmark_files("ft4_run", sorted(set(wall_friction_runs(config).values())))
    if config.get("benchmark"):
        stages["engine benchmark"] = [BENCHMARK_FILES["engines"]]
    if config.get("shear_test"):
        pre = [p.name for p in shear_test_plan.pre_shears(config)]
        stages["shear test (pre-shears, shear points)"] = benchmark_files("shear_pre", pre) + [
            BENCHMARK_FILES["shear_point"].format(preshear=p.name, point=shear_test_plan.point_name(s))
            for p in shear_test_plan.pre_shears(config) for s in shear_test_plan.normal_stresses(config, p.sigma_pre)]
    # targets of their own, outside `all`: their jobs are listed once run, never counted in its
    # budget. A replica on the base's own seed may be a run of `all` too (the sweep's, the
    # design's): it stays with those, counted.
    outside = {}
    if config.get("replicas"):
        base_seed = merge_run(config, config["calibration"]["base"])["seed"]
        outside["replicas (target replicas)"] = hss(
            [hss_run_name(r) for runs in replica_runs(config).values() for r in runs if r["seed"] != base_seed])
    return {"bench_dir": bench_dir, "stages": {k: v for k, v in stages.items() if v},
            "estimates": sizing_estimates(config), "outside": outside}


def sizing_estimates(config: dict) -> dict[str, float]:
    """Benchmark file -> the sizing model's core-hours of that job (shearcal.sizing: the
    config's cluster rates, as for a cluster's requested runtimes), for every statically planned
    HSS run and FT4 job; the ledger sets them beside what the jobs took (FT4 beds: the bound)."""
    out = {file: hss_job_size(config, run).core_hours
           for stage, runs in stage_runs(config).items() if not stage.startswith("calibrate")
           for file, (_, run) in zip(benchmark_files("hss", [n for n, _ in runs]), runs)}
    for stage, sizes in ft4_stage_jobs(config).items():
        kind = "ft4_bed" if stage.startswith("ft4: consolidations") else "ft4_run"
        out.update(zip(benchmark_files(kind, [n for n, _ in sizes]), [size.core_hours for _, size in sizes]))
    return out


def report_settings(config: dict) -> dict:
    rule_from_config(config["report"])  # a bad rule fails while the Snakefile is parsed, not in the report job
    return {"profile": config["profile"],
            "report": {k: config["report"][k] for k in ("verdict_z", "observable")},
            "plan": report_plan(config), "config_hash": config_hash(config)}


def benchmark_dir(config: dict) -> str:
    """Where the jobs' Snakemake benchmark files go (one tree per profile)."""
    return f"benchmarks/{config['profile']}"


def cost_settings(config: dict) -> dict:
    return {"profile": config["profile"], "config_hash": config_hash(config),
            "budget_wall_hours": config["report"].get("budget_wall_hours"),
            "cost": cost_plan(config, benchmark_dir(config))}


def as_json(settings: dict) -> str:
    """One spelling per settings dict, so that equal settings are equal params."""
    return json.dumps(settings, sort_keys=True)


def unreadable_outputs(paths) -> list[str]:
    """Existing outputs that cannot be read back (truncated or corrupt netCDF). Read-only."""
    return [str(p) for p in paths if os.path.exists(p) and not netcdf_is_readable(p)]


def forced_files(argv: list[str]) -> set[str]:
    """The files named after -R/--forcerun on a Snakemake command line (normalised paths)."""
    out, taking = set(), False
    for word in argv[1:]:
        if word in ("-R", "--forcerun"):
            taking = True
        elif word.startswith("-"):
            taking = False
        elif taking:
            out.add(os.path.normpath(word))
    return out


def unreadable_outputs_message(bad: list[str]) -> str:
    """What to do about damaged outputs. Snakemake keeps an existing file, and does not remake a
    deleted one while what was built from it exists: --forcerun remakes the file and everything
    downstream of it."""
    files = " ".join(bad)
    return (f"shearcal: unreadable outputs (truncated or corrupt), which Snakemake would keep: {files} -- "
            f"remake them and what was built from them by running your command again with --forcerun {files} "
            f"(keep a copy for a look first if you like: mv, or rm {files}; --forcerun remakes them either way)")


def ft4_consolidation_settings(config: dict, name: str) -> dict:
    """What a shared FT4 consolidation computes from: its cell and fill, the material, the law."""
    return {**common_settings(config), "run": consolidations_by_name(config)[name]}


def ft4_consolidation_of(config: dict, run_name: str) -> str:
    """The name of the consolidation FT4 run ``run_name`` shears from."""
    return consolidation_name(config, ft4_runs_by_name(config, FT4_RUN_SOURCES)[run_name])


def ft4_hss_runs(config: dict) -> list[str]:
    """The HSS runs Table 6 sets beside the cell: each table pair on the calibration's base
    (the FT4 runs' inertial number, EPSD; runs shared with the sweep and the calibration)."""
    if not config.get("calibration"):
        return []
    return [hss_run_name(calibration_run(config, mu, mu_r)) for mu, mu_r in config["ft4"].get("table_pairs") or []]


def snapshot_selection(config: dict) -> dict[str, str]:
    """The report.snapshot_files rule snapshots copies: those named in report.snapshot_only, or
    all. An unknown name stops the workflow before anything runs."""
    files = config["report"]["snapshot_files"]
    only = config["report"].get("snapshot_only") or []
    unknown = sorted(set(only) - set(files))
    if unknown:
        raise ConfigError(f"report.snapshot_only names {', '.join(unknown)}, not in report.snapshot_files "
                         f"({', '.join(sorted(files))})")
    return {n: files[n] for n in sorted(files) if not only or n in only}
