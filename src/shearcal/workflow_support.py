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

from shearcal.core.atomic import netcdf_is_readable
from shearcal.core.config import ConfigError, hss_runs_by_name, load_config, run_identity
from shearcal.core.runner import PROGRESS_ENV, START_ATTEMPTS_ENV, START_TIMEOUT_ENV

# runner keys that change a run's LAMMPS input or its status (its rerun trigger); the others
# (ranks, progress cadence) change neither the physics nor the verdict
RUNNER_PHYSICS = ("pressure_settle_tolerance", "max_kinetic_to_elastic", "max_kinetic_to_contact_energy",
                  "max_overlap_fraction")


def load_workflow_config(workflow) -> dict:
    """config/config.yaml, each --configfile in turn, then --config: Snakemake's order, read
    with YAML 1.2 numbers and validated before any job is scheduled. A bad value stops the
    workflow with one line naming the file, line or key."""
    settings = workflow.config_settings
    try:
        config = load_config(*settings.configfiles, overrides=dict(settings.config or {}))
        hss_runs_by_name(config)
    except ConfigError as exc:
        raise SystemExit(f"shearcal: {exc}") from None
    # how often a job prints progress is display, not physics: it travels in the environment
    os.environ[PROGRESS_ENV] = str(config["runner"]["progress_every_s"])
    # so is how a cluster launch is watched (cluster.start_timeout_s, start_attempts)
    cluster = config.get("cluster") or {}
    if "start_timeout_s" in cluster:
        os.environ[START_TIMEOUT_ENV] = str(cluster["start_timeout_s"])
        os.environ[START_ATTEMPTS_ENV] = str(cluster["start_attempts"])
    return config


def _common(config: dict) -> dict:
    return {"material": config["material"], "contact": config["contact"],
            "runner": {k: config["runner"][k] for k in RUNNER_PHYSICS}}


def hss_settings(config: dict, run: dict) -> dict:
    """What an HSS job computes from: its run, the material, the contact law, the runner bounds."""
    return {**_common(config), "run": run_identity(run)}


def study_settings(config: dict, study: str) -> dict:
    return {**_common(config), "profile": config["profile"], "hss": {"defaults": config["hss"]["defaults"]},
            "study": study, "spec": config["studies"][study],
            # the accuracy a stability study judges a time step by (convergence's tolerance)
            "tolerance_mu_star": config.get("convergence", {}).get("tolerance_mu_star", 0.01)}


def convergence_settings(config: dict) -> dict:
    return {**_common(config), "hss": {"defaults": config["hss"]["defaults"]}, "convergence": config["convergence"]}


def calibration_settings_of(config: dict) -> dict:
    """The calibration's and the sweep's jobs: the measurements, the design and the runs' base."""
    return {**_common(config), "profile": config["profile"], "hss": {"defaults": config["hss"]["defaults"]},
            "calibration": config["calibration"], "sweep": config.get("sweep") or {}}


def benchmark_settings(config: dict) -> dict:
    # a whole (small) config: the benchmark validates its shortened run like any other
    return {**_common(config), "profile": config["profile"], "runner": {**_common(config)["runner"], "mpi_ranks": 1},
            "hss": {"defaults": config["hss"]["defaults"], "runs": [{}]}, "benchmark": config["benchmark"]}


def calibration_data_files(config: dict) -> list[str]:
    """The measurement files the calibration's jobs read: declared inputs, so that editing a
    measurement reruns what was computed from it."""
    cal = config.get("calibration") or {}
    return sorted(s["file"] for s in (cal.get("experiment", {}), cal.get("sliding", {})) if "file" in s)


def as_json(settings: dict) -> str:
    """One spelling per settings dict, so that equal settings are equal params."""
    return json.dumps(settings, sort_keys=True)


def unreadable_outputs(paths) -> list[str]:
    """Existing outputs that cannot be read back (truncated or corrupt netCDF). Read-only."""
    return [str(p) for p in paths if os.path.exists(p) and not netcdf_is_readable(p)]
