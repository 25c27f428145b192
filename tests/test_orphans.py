"""A run owns its work directory, and its LAMMPS dies with it and with the workflow above it.

Killing only Snakemake used to leave Python, mpirun and the ranks running; the rerun then put a
second LAMMPS in the same work directory.
"""

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from shearcal.core.config import hss_run_name, load_config, read_yaml, resolve_hss_run
from shearcal.hss.run import run_hss, settings_for
from conftest import REPO

pytestmark = pytest.mark.lammps

# Snakemake in miniature: starts the job as its child and is then killed with SIGKILL.
FAKE_PARENT = """
import os, subprocess, sys
out = open(sys.argv[2], "w")
child = subprocess.Popen(sys.argv[3:], stdout=out, stderr=subprocess.STDOUT)
with open(sys.argv[1] + ".tmp", "w") as fh:
    fh.write(str(child.pid))
os.replace(sys.argv[1] + ".tmp", sys.argv[1])
child.wait()
"""


def long_run(tmp_path, strain=8.0):
    """The smoke profile's second run, sheared to ``strain``: LAMMPS runs long enough to be caught."""
    cfg = read_yaml(REPO / "config" / "smoke.yaml")
    cfg["hss"]["defaults"]["strain"] = strain
    cfg_path = tmp_path / "long.yaml"
    cfg_path.write_text(yaml.safe_dump(cfg))
    return cfg_path, hss_run_name(resolve_hss_run(load_config(cfg_path), 1))


def hss_command(cfg_path, name, out, log, ranks):
    return [sys.executable, "-m", "shearcal", "hss", "--config", str(cfg_path), "--run", name,
            "--out", str(out), "--log", str(log), "--ranks", str(ranks)]


def processes() -> dict[int, tuple[int, str, str]]:
    """pid -> (ppid, state, command line) of every process, from /proc (no psutil here)."""
    out = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path("/proc", entry, "stat").read_text()
                cmd = Path("/proc", entry, "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            out[int(entry)] = (int(fields[1]), fields[0], cmd)
    return out


def tree(pid: int) -> set[int]:
    procs, found, stack = processes(), {pid}, [pid]
    while stack:
        parent = stack.pop()
        for child, (ppid, _, _) in procs.items():
            if ppid == parent and child not in found:
                found.add(child)
                stack.append(child)
    return found


def alive(pids, mentioning: str) -> set[int]:
    """Of ``pids`` and of the processes whose command line mentions ``mentioning``, those not
    exited (a zombie has exited; an orphan's may wait for a reaper)."""
    procs = processes()
    candidates = set(pids) | {p for p, (_, _, cmd) in procs.items() if mentioning in cmd and p != os.getpid()}
    return {p for p in candidates if p in procs and procs[p][1] != "Z"}


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def lammps_ranks(workdir: Path) -> list[int]:
    needle = f"-in {workdir / 'in.lammps'}"
    return [p for p, (_, state, cmd) in processes().items()
            if needle in cmd and cmd.split()[0].endswith("/lmp") and state != "Z"]  # not mpirun


def kill_all(pids):
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_lammps_dies_with_a_killed_parent_and_the_dir_is_reusable(tmp_path):
    cfg_path, name = long_run(tmp_path, strain=16.0)  # an orphan would still run after the 10 s wait
    out = tmp_path / "run" / "run.nc"
    workdir = out.parent / "work"
    pidfile = tmp_path / "shearcal.pid"
    # two ranks: mpirun, hydra's proxy and ranks in sessions of their own must all go
    cmd = hss_command(cfg_path, name, out, tmp_path / "log.lammps", ranks=2)
    # SIGHUP ignored, as under `nohup snakemake`: it is inherited and must not disarm the watch
    parent = subprocess.Popen([sys.executable, "-c", FAKE_PARENT, str(pidfile), str(tmp_path / "shearcal.out"), *cmd],
                              start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    run_pids: set[int] = set()
    try:
        wait_for(lambda: len(lammps_ranks(workdir)) == 2, 60, "LAMMPS never started")
        run_pids = tree(int(pidfile.read_text()))
        assert set(lammps_ranks(workdir)) <= run_pids
        parent.send_signal(signal.SIGKILL)  # the workflow manager only
        parent.wait()
        wait_for(lambda: not alive(run_pids, str(tmp_path)), 10, "processes of the run outlived its parent")
    finally:
        kill_all(alive(run_pids, str(tmp_path)))
    assert "parent process" in (tmp_path / "shearcal.out").read_text()
    assert not out.exists()

    # the work directory is free again, and the run completes from what the killed one left
    ds = run_hss(settings_for(load_config(cfg_path), name), name, out, tmp_path / "log2.lammps", ranks=1)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    t = ds["time"].values
    assert np.all(np.diff(t) > 0) and np.diff(t).max() < 1.5 * np.median(np.diff(t))


def snapshot(root: Path) -> dict[str, tuple[int, str]]:
    return {str(p.relative_to(root)): (p.stat().st_mtime_ns, hashlib.sha256(p.read_bytes()).hexdigest())
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_second_run_in_a_busy_workdir_fails_at_once_and_changes_nothing(tmp_path):
    cfg_path, name = long_run(tmp_path)
    out = tmp_path / "run" / "run.nc"
    workdir = out.parent / "work"
    cmd = hss_command(cfg_path, name, out, tmp_path / "logs" / "log.lammps", ranks=1)
    first = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    run_pids: set[int] = set()
    try:
        wait_for(lambda: (workdir / "restart.shear.a").exists() and lammps_ranks(workdir), 60, "no restart written")
        run_pids = tree(first.pid)
        for pid in run_pids:  # frozen, so that any change to its files would be the second run's
            os.kill(pid, signal.SIGSTOP)
        before = snapshot(tmp_path)
        second = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        assert second.returncode != 0
        assert second.stderr.strip().count("\n") == 0 and "Traceback" not in second.stderr, second.stderr
        assert f"PID {first.pid} " in second.stderr and str(workdir) in second.stderr
        assert snapshot(tmp_path) == before
        for pid in run_pids:
            os.kill(pid, signal.SIGCONT)
        # SIGTERM to Python alone (LAMMPS runs in a session of its own): it takes LAMMPS with it
        first.send_signal(signal.SIGTERM)
        assert first.wait(timeout=30) == 128 + signal.SIGTERM
        wait_for(lambda: not alive(run_pids, str(tmp_path)), 10, "LAMMPS outlived its terminated parent")
    finally:
        for pid in alive(run_pids, str(tmp_path)):
            os.kill(pid, signal.SIGCONT)
        kill_all(alive(run_pids, str(tmp_path)))
        first.wait()
