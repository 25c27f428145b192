"""HSS runs on a live SLURM cluster (issue 15): the project's SLURM profile submits a smoke run as a
2-task MPI job through snakemake-executor-plugin-slurm; LAMMPS runs on 2 ranks started by
``srun --mpi=pmi2`` (``cluster.srun_command``); its run.nc equals a local 2-rank run's bit for bit; a job killed by the
scheduler is reported with its log and resumes from its restart files when resubmitted.

The cluster (munged, slurmctld, slurmd) is the test's own (tests/slurm_cluster.py), started
once for this module and always stopped. Debian's slurm-wlm and munge come from
``make slurm-deps`` (``make test`` runs it); without them this test FAILS, with the command to
run, unless ``SHEARCAL_SKIP_SLURM=1`` says to skip it.

Why bitwise: both paths run the same binary, input and 1 x 1 x 2 decomposition; only how the
two ranks start and talk differs (hydra's mpiexec and UCX locally, SLURM's PMI2 and libfabric
under srun), which changes no arithmetic: messages carry the same doubles, and the reductions
are MPICH's same 2-rank algorithms. Round-off tolerance would hide a real difference here.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import yaml

from conftest import REPO
from shearcal.core.config import hss_run_name, load_config, resolve_hss_run
from slurm_cluster import Cluster, ClusterError, job_processes, mpich_segments, missing_daemons, step_world_ids

pytestmark = [pytest.mark.lammps, pytest.mark.slurm]

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
WORKFLOW_FILES = ("Snakefile", "workflow", "config", "lammps_inputs", "data")
# the SLURM test's overlay on the smoke profile: one small run (mu = 0.25, EPSD mu_r = 0.2,
# N = 250, 1 strain: a few seconds on 2 quiet cores), on 2 MPI ranks
OVERLAY = """profile: smoke
hss:
  runs:
    - {sliding_friction: 0.25, rolling_friction: 0.2, particles: 250, strain: 1.0}
runner:
  mpi_ranks: 2
networks:
  runs: []              # the smoke profile's continue runs this overlay leaves out
cluster:
  start_timeout_s: 30   # the start-up watch stays armed; the tests require it never to fire
"""
_cfg = load_config(REPO / "config" / "smoke.yaml", overrides=yaml.safe_load(OVERLAY))
RUN = hss_run_name(resolve_hss_run(_cfg, 0))
RUN_NC = f"results/smoke/hss/{RUN}/run.nc"
LAMMPS_LOG = f"logs/smoke/hss/{RUN}.lammps.log"


def _skip_requested() -> bool:
    return os.environ.get("SHEARCAL_SKIP_SLURM") == "1"


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    if _skip_requested():
        pytest.skip("SHEARCAL_SKIP_SLURM=1: the live SLURM test is skipped on request")
    missing = missing_daemons()
    if missing:
        pytest.fail(f"SLURM test: {', '.join(missing)} not installed: run `make slurm-deps` (Debian's slurm-wlm "
                    "and munge; `make test` does), or set SHEARCAL_SKIP_SLURM=1 to skip this test explicitly",
                    pytrace=False)
    if os.geteuid() != 0:
        pytest.fail("SLURM test: the one-host cluster needs root (it writes /etc/slurm/slurm.conf and runs "
                    "slurmd); set SHEARCAL_SKIP_SLURM=1 to skip it explicitly", pytrace=False)
    c = Cluster(root=tmp_path_factory.mktemp("slurm"), cpus=os.cpu_count() or 2)
    try:
        c.start()
    except ClusterError as exc:
        c.stop()
        pytest.fail(f"SLURM test: the cluster did not start: {exc}", pytrace=False)
    yield c
    c.stop()


def _tree(root: Path) -> Path:
    for item in WORKFLOW_FILES:
        src = REPO / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, root / item)
    (root / "config" / "slurm_test.yaml").write_text(OVERLAY)
    return root


def _slurm_command(cluster: Cluster, *targets: str) -> list[str]:
    """The project's SLURM profile, with what this test cluster lacks: no slurmdbd (squeue for
    status, no account) and its partition; quick status checks."""
    return [
        *SNAKEMAKE, "--profile", "config/profiles/slurm", *targets,
        "--default-resources", f"slurm_partition={cluster.partition}",
        "--slurm-no-account", "--slurm-status-command", "squeue",
        "--slurm-init-seconds-before-status-checks", "1", "--seconds-between-status-checks", "2",
        "--slurm-keep-successful-logs", "--jobs", "1",
        "--configfile", "config/smoke.yaml", "config/slurm_test.yaml",
    ]


def _run(cmd, root, env=None, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=timeout, env=env)


def _assert_started_at_once(root: Path) -> None:
    """No launch of the run needed the start-up watch: a retry would hide an MPI_Init hang (a dead
    step's shared memory of the same name, issue 15) behind a passing test."""
    rule_log = (root / f"logs/smoke/hss/{RUN}.log").read_text()
    assert "MPI start-up hung" not in rule_log, rule_log[-3000:]


def _job_info(cluster: Cluster, job_id: str) -> dict[str, str]:
    out = subprocess.run(["scontrol", "show", "job", job_id], capture_output=True, text=True, env=cluster.env).stdout
    return dict(re.findall(r"([\w/:]+)=(\S+)", out))





@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The same run locally: the wheel's mpiexec, 2 ranks (the reference)."""
    root = _tree(tmp_path_factory.mktemp("local"))
    out = _run([*SNAKEMAKE, "--cores", "2", RUN_NC, "--configfile", "config/smoke.yaml", "config/slurm_test.yaml"],
               root)
    assert out.returncode == 0, out.stderr[-3000:]
    return root


@pytest.fixture(scope="module")
def slurm_run(cluster, tmp_path_factory):
    root = _tree(tmp_path_factory.mktemp("on_slurm"))
    out = _run(_slurm_command(cluster, "hss_runs"), root, env=cluster.env)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text[-4000:] + "\n" + cluster.daemon_logs()
    _assert_started_at_once(root)
    return root, text


def _numbers(ds: xr.Dataset) -> dict[str, np.ndarray]:
    return {k: v.values for k, v in {**ds.data_vars, **ds.coords}.items() if v.dtype.kind in "fiu"}


def test_hss_job_runs_on_two_srun_ranks(cluster, slurm_run):
    root, text = slurm_run
    log = (root / LAMMPS_LOG).read_text()
    assert "1 by 1 by 2 MPI processor grid" in log
    assert re.search(r"Loop time of \S+ on 2 procs", log)
    ds = xr.open_dataset(root / RUN_NC)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert ds.attrs["mpi_launcher"] == _cfg["cluster"]["srun_command"] and int(ds.attrs["mpi_ranks"]) == 2
    job_id = ds.attrs["slurm_job_id"]
    assert job_id, "the HSS job did not run inside a SLURM job"
    info = _job_info(cluster, job_id)
    # an MPI job of 2 tasks x 1 CPU, with the runtime the rule asked for (cluster: sizing)
    assert info["NumTasks"] == "2" and info["CPUs/Task"] == "1", info
    assert info["JobState"] == "COMPLETED", info
    assert info["TimeLimit"] == "00:10:00", info  # runtime_min_minutes: a smoke run is short
    # the figure and the summary are local rules: one SLURM job in all
    assert (root / "results/smoke/hss/summary.nc").exists()
    assert len(re.findall(r"Job \d+ has been submitted with SLURM jobid", text)) == 1, text[-3000:]


def test_slurm_run_equals_local_run_bitwise(slurm_run, local_run):
    on_slurm = xr.open_dataset(slurm_run[0] / RUN_NC)
    local = xr.open_dataset(local_run / RUN_NC)
    assert local.attrs["mpi_launcher"] == "local" and int(local.attrs["mpi_ranks"]) == 2
    assert "1 by 1 by 2 MPI processor grid" in (local_run / LAMMPS_LOG).read_text()
    a, b = _numbers(on_slurm), _numbers(local)
    assert a.keys() == b.keys() and len(a) > 10
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    for key in ("mu_star_mean", "steady_mu_star_mean", "steady_phi_mean"):
        if key in on_slurm.attrs:
            assert on_slurm.attrs[key] == local.attrs[key], key


@pytest.mark.slurm_faults
def test_cancelled_job_is_reported_and_resumes(cluster, slurm_run, tmp_path_factory):
    """scancel mid-shear: Snakemake reports the failed job with its log; the resubmitted job
    resumes from the restart files and its rows up to the restart are the uninterrupted run's."""
    root = _tree(tmp_path_factory.mktemp("cancelled"))
    cmd = _slurm_command(cluster, RUN_NC)
    out_file = root / "snakemake_cancelled.out"  # a file, not a pipe nobody reads while we wait
    with open(out_file, "w") as out:
        proc = subprocess.Popen(cmd, cwd=root, stdout=out, stderr=subprocess.STDOUT, text=True, env=cluster.env)
    restart = root / f"results/smoke/hss/{RUN}/work/restart.shear.b"  # the second restart of the shear
    deadline = time.monotonic() + 240
    while not restart.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    if not restart.exists():
        proc.kill()
        proc.wait()
        rule_log = root / f"logs/smoke/hss/{RUN}.log"
        pytest.fail(f"no {restart.name} before the deadline:\n{out_file.read_text()[-3000:]}\n"
                    f"{rule_log.read_text()[-2000:] if rule_log.exists() else ''}\n{cluster.daemon_logs()}")
    running = [j for j in cluster.job_ids() if _job_info(cluster, j).get("JobState") == "RUNNING"]
    assert len(running) == 1, cluster.squeue()
    cluster.scancel(running[0])
    proc.wait(timeout=240)
    text = out_file.read_text()
    assert proc.returncode != 0, text[-3000:]
    assert not (root / RUN_NC).exists(), "the run finished before scancel reached it"
    assert _job_info(cluster, running[0])["JobState"] == "CANCELLED"
    # the killed step's ranks never unlink their segment: the cluster's Epilog does, once the job
    # has ended (without it, the segment outlived the cluster and hung the step of the same name)
    ids, deadline = step_world_ids(int(running[0])), time.monotonic() + 30
    while (left := [p for wid, ps in mpich_segments().items() if wid in ids for p in ps]) \
            and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not left, f"segments of the cancelled job {running[0]} left: {left}\n{cluster.daemon_logs()}"
    # nor any process of it (its jobstep Snakemake, reparented to init, outlived it before the
    # Epilog killed the job's leftovers)
    deadline = time.monotonic() + 30
    while (alive := job_processes(int(running[0]))) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not alive, f"processes of the cancelled job {running[0]} alive: {alive}\n{cluster.daemon_logs()}"
    # Snakemake names the failed job and its SLURM log
    assert "Error in rule hss" in text, text[-3000:]
    logs = re.findall(r"(\S*slurm_logs\S*\.log)", text)
    assert logs and any(running[0] in p for p in logs), text[-3000:]
    assert Path(root, next(p for p in logs if running[0] in p)).exists()

    again = _run(cmd, root, env=cluster.env)
    assert again.returncode == 0, (again.stdout + again.stderr)[-4000:]
    _assert_started_at_once(root)
    ds = xr.open_dataset(root / RUN_NC)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert "read_restart" in ds.attrs["lammps_input"]
    history = json.loads(ds.attrs["resume_history"])
    assert [h["outcome"] for h in history] == ["interrupted", "ok"], history
    assert int(ds.attrs["segments"]) == 2 and int(ds.attrs["segments_killed"]) == 1
    assert ds.attrs["slurm_job_id"] and ds.attrs["slurm_job_id"] != running[0]
    # the rows written before the restart it resumed from are the uninterrupted run's, bit for bit
    full = xr.open_dataset(slurm_run[0] / RUN_NC)
    t = ds["time"].values
    assert np.all(np.diff(t) > 0)
    t_restart = history[1]["start_step"] * float(full.attrs["derived_timestep"])
    n_before = int(np.sum(full["time"].values <= t_restart * (1 + 1e-9)))
    assert 0 < n_before < full.sizes["time"], (n_before, t_restart)
    for name in ("mu_star", "pressure", "solid_fraction", "coordination"):
        np.testing.assert_array_equal(ds[name].values[:n_before], full[name].values[:n_before], err_msg=name)
    assert ds.sizes["time"] == full.sizes["time"]
