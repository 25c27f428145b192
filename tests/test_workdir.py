"""A run's work directory has one owner: a second process fails at once and changes nothing."""

import os
import subprocess
import sys
import pytest

from shearcal.core.workdir import LOCK_NAME, WorkdirBusy, own_workdir

HOLD = """
import sys, time
from pathlib import Path
from shearcal.core.workdir import own_workdir
with own_workdir(Path(sys.argv[1])):
    print("held", flush=True)
    time.sleep(60)
"""


def test_second_owner_is_refused_with_the_holders_pid(tmp_path):
    (tmp_path / "series.txt").write_text("rows\n")
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(tmp_path)], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    try:
        assert holder.stdout.readline().strip() == "held"
        record = (tmp_path / LOCK_NAME).read_text()
        with pytest.raises(WorkdirBusy) as exc:
            with own_workdir(tmp_path):
                pytest.fail("took a lock that another process holds")
        message = str(exc.value)
        assert f"PID {holder.pid}" in message and str(tmp_path) in message and "\n" not in message
        assert (tmp_path / LOCK_NAME).read_text() == record  # the owner's record is left as it was
        assert (tmp_path / "series.txt").read_text() == "rows\n"
    finally:
        holder.kill()
        holder.wait()
    # the kernel released the dead owner's lock: no stale lock to clean up
    with own_workdir(tmp_path) as lock:
        assert f"pid {os.getpid()} " in (tmp_path / LOCK_NAME).read_text()
        assert lock.path == tmp_path / LOCK_NAME


def test_lock_held_by_a_child_outlives_its_python_owner(tmp_path):
    """The lock passed to LAMMPS (pass_fds) keeps the directory owned until LAMMPS exits."""
    with own_workdir(tmp_path) as lock:
        child = subprocess.Popen(["sleep", "30"], pass_fds=(lock.fd,))
    try:
        with pytest.raises(WorkdirBusy, match=f"PID {os.getpid()} "):
            with own_workdir(tmp_path):
                pass
    finally:
        child.kill()
        child.wait()
    with own_workdir(tmp_path):
        pass


DIE_LEAVING_A_CHILD = """
import os, subprocess, sys
from pathlib import Path
from shearcal.core.workdir import own_workdir
with own_workdir(Path(sys.argv[1])) as lock:
    subprocess.Popen(["sleep", "1"], pass_fds=(lock.fd,))  # LAMMPS, about to die of its parent's death
    os._exit(0)
"""


def test_lock_of_a_dead_owner_is_waited_for_not_refused(tmp_path):
    """A rerun right after a kill waits for the dead owner's last LAMMPS processes to go."""
    subprocess.run([sys.executable, "-c", DIE_LEAVING_A_CHILD, str(tmp_path)], check=True,
                   env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    with own_workdir(tmp_path):
        assert f"pid {os.getpid()} " in (tmp_path / LOCK_NAME).read_text()
