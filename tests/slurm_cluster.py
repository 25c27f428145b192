"""A one-host SLURM cluster owned by the test: munged, slurmctld and slurmd as our own processes.

Debian's slurm-wlm and munge (``make slurm-deps``) give the daemons; nothing runs from systemd.
Everything lives in a temporary folder (key, sockets, state, spool, logs) except one file:
``/etc/slurm/slurm.conf``. The SLURM executor strips ``SLURM_*`` (``SLURM_CONF`` too) from the
job's environment before it runs the rule, so the ``srun`` inside a job only finds the
configuration at its compiled-in default path. The cluster writes that file, after moving any
existing one aside, and puts the original back when it stops (also after a failure); a lock in
/run/lock keeps two such clusters on one machine from running at once.

The daemons' own ports are picked free at start, munged has its own socket (``AuthInfo``), so
a munged or SLURM of the machine is never touched.

**Job ids and MPICH's shared memory** (issue 15). Under ``srun --mpi=pmi2`` the PMI job id of a
step is ``<job id>.<step id>``; MPICH 5 (the ``mpich`` wheel) names the node's shared-memory
segment after it, ``/dev/shm/mpich_shm_<FNV-1a of that id, hex>_<node>``, and opens a segment
of that name that already exists as its own (``MPL_initshm_open``: whoever fails O_EXCL joins).
A step killed by scancel leaves its segment behind (measured: it outlived the job), and a fresh
cluster numbers its jobs from 1 again, so the same-numbered step of the next test cluster mapped
the dead one's segment and spun in MPI_Init for ever (measured: jobs 1 and 2, whose ``1.0`` and
``2.0`` segments were left, hung with both ranks mapping them; job 3 started in 3 s; with the
two moved aside all three started; with ``2.0``'s put back, job 2 hung again). So the cluster
starts its job ids past every leftover segment in /dev/shm (:func:`first_free_job_id`), and its
``Epilog`` removes each job's segments when the job has ended (:func:`remove_job_segments`), as a
site's epilog cleans /dev/shm. It first kills the job's processes that outlived it
(:func:`kill_job_processes`: with proctrack/linuxproc, an orphan of the job escapes slurmd).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

SYSTEM_CONF = Path("/etc/slurm/slurm.conf")
LOCK_FILE = Path("/run/lock/shearcal-slurm-test.lock")
DAEMONS = ("munged", "slurmctld", "slurmd")
SHM_DIR = Path("/dev/shm")
# a test cluster runs at most JOB_SPAN jobs of at most STEP_SPAN steps each (a job is one rule:
# one srun, and one more per start-up attempt): the step names kept free of leftovers at start
JOB_SPAN = 100
STEP_SPAN = 64
_SEGMENT_RE = re.compile(r"mpich_(?:shm|vci)_([0-9a-f]+)_\d+")


class ClusterError(RuntimeError):
    """The test cluster could not be brought up (the message says which daemon and its log)."""


def missing_daemons() -> list[str]:
    return [d for d in (*DAEMONS, "sbatch", "srun", "squeue", "scancel") if shutil.which(d) is None
            and not Path("/usr/sbin", d).exists()]


def mpich_world_id(pmi_job_id: str) -> int:
    """MPICH's world id of a PMI job id (``MPIR_pmi_init``: uthash's HASH_FNV, 32-bit FNV-1a of its
    bytes), the hex in the name of the node's segment ``mpich_shm_<world id>_<node>``."""
    h = 2166136261
    for byte in pmi_job_id.encode():
        h = ((h ^ byte) * 16777619) & 0xFFFFFFFF
    return h


def step_world_ids(job_id: int, steps: int = STEP_SPAN) -> set[int]:
    """World ids of steps 0 .. steps-1 of SLURM job ``job_id`` (PMI2's job id is ``<job>.<step>``)."""
    return {mpich_world_id(f"{job_id}.{step}") for step in range(steps)}


def mpich_segments(shm_dir: Path = SHM_DIR) -> dict[int, list[Path]]:
    """MPICH segments in ``shm_dir`` by world id."""
    found: dict[int, list[Path]] = {}
    for path in shm_dir.iterdir() if shm_dir.is_dir() else ():
        m = _SEGMENT_RE.fullmatch(path.name)
        if m:
            found.setdefault(int(m.group(1), 16), []).append(path)
    return found


def first_free_job_id(shm_dir: Path = SHM_DIR, jobs: int = JOB_SPAN, steps: int = STEP_SPAN) -> int:
    """The smallest first job id from which ``jobs`` jobs of ``steps`` steps each name no segment
    left in ``shm_dir`` (a leftover of a dead step hangs the same-named step in MPI_Init)."""
    present = set(mpich_segments(shm_dir))
    first = 1
    while True:
        clash = [j for j in range(first, first + jobs) if step_world_ids(j, steps) & present]
        if not clash:
            return first
        first = max(clash) + 1


def remove_job_segments(job_id: int, shm_dir: Path = SHM_DIR, steps: int = STEP_SPAN) -> list[Path]:
    """Unlink the segments of job ``job_id``'s steps (the Epilog: the job's processes are gone)."""
    ids = step_world_ids(job_id, steps)
    removed = [p for wid, paths in mpich_segments(shm_dir).items() if wid in ids for p in paths]
    for p in removed:
        p.unlink(missing_ok=True)
    return removed


def _ancestors(pid: int, proc: Path) -> set[int]:
    out = set()
    while pid > 1 and pid not in out:
        out.add(pid)
        try:
            stat = (proc / str(pid) / "stat").read_text()
        except OSError:
            break
        pid = int(stat.rsplit(")", 1)[1].split()[1])  # the field after the state: ppid
    return out


def job_processes(job_id: int, proc: Path = Path("/proc")) -> dict[int, str]:
    """Live processes started by SLURM job ``job_id`` (``SLURM_JOB_ID=<id>`` in their environment),
    with their command lines; the caller and its ancestors (the Epilog has that variable too) left out.

    proctrack/linuxproc follows parent ids, so a job's process whose parent died is reparented to
    init and outlives the job: measured, the ``snakemake --executor slurm-jobstep`` of a scancelled
    job was alive 20 minutes later."""
    mine, tag = _ancestors(os.getpid(), proc), f"SLURM_JOB_ID={job_id}".encode()
    found = {}
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) in mine:
            continue
        try:
            if tag in (entry / "environ").read_bytes().split(b"\0"):
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # gone, or not ours to read
            continue
    return found


def kill_job_processes(job_id: int) -> dict[int, str]:
    """SIGKILL what :func:`job_processes` finds (the Epilog: the job has ended, nothing of it may run)."""
    found = job_processes(job_id)
    for pid in found:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    return found


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _binary(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


def _mem_total_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) // 1024
    raise ClusterError("no MemTotal in /proc/meminfo")


@dataclass
class Cluster:
    root: Path
    cpus: int
    partition: str = "shearcal"
    node: str = field(default_factory=lambda: socket.gethostname().split(".")[0])
    procs: dict[str, subprocess.Popen] = field(default_factory=dict)
    _lock: object = None
    _backup: Path | None = None
    _wrote_conf: bool = False
    first_job_id: int = 0  # FirstJobId of slurm.conf (set at start)

    # ---- layout ----
    @property
    def conf(self) -> Path:
        return self.root / "slurm.conf"

    def log(self, daemon: str) -> Path:
        return self.root / "log" / f"{daemon}.log"

    @property
    def epilog(self) -> Path:
        return self.root / "epilog"

    @property
    def env(self) -> dict[str, str]:
        """Environment for the client commands (sbatch, squeue, snakemake's executor)."""
        return {**os.environ, "SLURM_CONF": str(SYSTEM_CONF)}

    # ---- start / stop ----
    def start(self, timeout: float = 60.0) -> None:
        self._take_lock()
        for sub in ("log", "state", "spool", "munge"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        self._start_munge()
        self._write_conf()
        self._spawn("slurmctld", [_binary("slurmctld"), "-D", "-i", "-f", str(self.conf)])
        self._wait_for(lambda: self._run(["scontrol", "ping"]).stdout.count("UP") > 0, timeout, "slurmctld")
        self._spawn("slurmd", [_binary("slurmd"), "-D", "-f", str(self.conf), "-N", self.node])
        self._wait_for(self._node_ready, timeout, "slurmd")

    def stop(self) -> None:
        """Stop the daemons this cluster started (only those), cancel its jobs, put back
        /etc/slurm/slurm.conf. Safe to call more than once and after a failed start."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            with contextlib.suppress(Exception):
                self._run(["scancel", "--partition", self.partition], timeout=10)
                deadline = time.monotonic() + 30  # their steps end before slurmd does
                while self.job_ids() and time.monotonic() < deadline:
                    time.sleep(1)
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.pop(name, None)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        if self._wrote_conf:
            if self._backup is not None:
                os.replace(self._backup, SYSTEM_CONF)
            else:
                SYSTEM_CONF.unlink(missing_ok=True)
            self._wrote_conf = False
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    # ---- queries ----
    def squeue(self) -> str:
        return self._run(["squeue", "-h", "-o", "%i %j %T %R"]).stdout

    def job_ids(self) -> list[str]:
        return [ln.split()[0] for ln in self.squeue().splitlines() if ln.strip()]

    def scancel(self, job_id: str) -> None:
        out = self._run(["scancel", job_id])
        if out.returncode != 0:
            raise ClusterError(f"scancel {job_id}: {out.stderr.strip()}")

    def daemon_logs(self) -> str:
        """The tail of each daemon's log: what a failing test prints."""
        parts = []
        for d in (*DAEMONS, "epilog"):
            p = self.log(d)
            if p.exists():
                parts.append(f"--- {p} ---\n" + "\n".join(p.read_text(errors="replace").splitlines()[-30:]))
        return "\n".join(parts)

    # ---- internals ----
    def _run(self, cmd: list[str], timeout: float = 20) -> subprocess.CompletedProcess:
        return subprocess.run(cmd, capture_output=True, text=True, env=self.env, timeout=timeout)

    def _take_lock(self) -> None:
        LOCK_FILE.parent.mkdir(parents=True, exist_ok=True)
        self._lock = open(LOCK_FILE, "a+")  # noqa: SIM115 (held until stop)
        deadline = time.monotonic() + 600
        while True:
            try:
                fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise ClusterError(f"another test cluster holds {LOCK_FILE} for more than 10 min") from None
                time.sleep(2)

    def _spawn(self, name: str, cmd: list[str]) -> None:
        log = open(self.log(name).with_suffix(".out"), "w")  # noqa: SIM115 (the daemon's stdout)
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                            start_new_session=True)
        log.close()

    def _wait_for(self, ready, timeout: float, name: str) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            proc = self.procs.get(name)
            if proc is not None and proc.poll() is not None:
                raise ClusterError(f"{name} exited with status {proc.returncode}\n{self.daemon_logs()}")
            with contextlib.suppress(subprocess.TimeoutExpired):
                if ready():
                    return
            time.sleep(0.5)
        raise ClusterError(f"{name} not ready after {timeout:.0f} s\n{self.daemon_logs()}")

    def _node_ready(self) -> bool:
        out = self._run(["sinfo", "-h", "-N", "-o", "%t", "-p", self.partition]).stdout.strip()
        return out in ("idle", "mix", "alloc")

    def _start_munge(self) -> None:
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o600)
        self.munge_socket = self.root / "munge" / "munge.socket"
        self._spawn("munged", [
            _binary("munged"), "--foreground", "--force", f"--socket={self.munge_socket}", f"--key-file={key}",
            f"--pid-file={self.root / 'munge' / 'munged.pid'}", f"--seed-file={self.root / 'munge' / 'munged.seed'}",
            f"--log-file={self.log('munged')}",
        ])
        self._wait_for(self.munge_socket.exists, 30, "munged")

    def _write_conf(self) -> None:
        r = self.root
        self.first_job_id = first_free_job_id()
        # exit 0 whatever happens: a failing epilog drains the node
        self.epilog.write_text(f"""#!/bin/sh
# the ended job's leftover processes and MPICH segments (tests/slurm_cluster.py: kill_job_processes,
# remove_job_segments)
"{sys.executable}" "{Path(__file__).resolve()}" epilog "$SLURM_JOB_ID" >>"{self.log('epilog')}" 2>&1
exit 0
""")
        self.epilog.chmod(0o755)
        text = f"""# generated by shearcal's SLURM test (tests/slurm_cluster.py); removed when it stops
ClusterName=shearcaltest
# past every MPICH segment left in /dev/shm (a fresh cluster would number its jobs from 1 again)
FirstJobId={self.first_job_id}
Epilog={self.epilog}
SlurmctldHost={self.node}(127.0.0.1)
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={self.munge_socket}
CredType=cred/munge
StateSaveLocation={r / 'state'}
SlurmdSpoolDir={r / 'spool'}
SlurmctldPidFile={r / 'slurmctld.pid'}
SlurmdPidFile={r / 'slurmd.pid'}
SlurmctldLogFile={self.log('slurmctld')}
SlurmdLogFile={self.log('slurmd')}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
# finished jobs stay visible to squeue (the executor's status command without slurmdbd)
MinJobAge=600
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory={int(_mem_total_mb() * 0.8)} State=UNKNOWN
PartitionName={self.partition} Nodes={self.node} Default=YES MaxTime=INFINITE State=UP
"""
        self.conf.write_text(text)
        SYSTEM_CONF.parent.mkdir(parents=True, exist_ok=True)
        if SYSTEM_CONF.exists() or SYSTEM_CONF.is_symlink():
            self._backup = SYSTEM_CONF.with_name(f"slurm.conf.shearcal-backup-{os.getpid()}")
            os.replace(SYSTEM_CONF, self._backup)
        shutil.copyfile(self.conf, SYSTEM_CONF)
        self._wrote_conf = True


if __name__ == "__main__" and len(sys.argv) == 3 and sys.argv[1] == "epilog":
    for pid, cmd in kill_job_processes(int(sys.argv[2])).items():
        print(f"job {sys.argv[2]}: killed leftover process {pid}: {cmd[:200]}")
    for gone in remove_job_segments(int(sys.argv[2])):
        print(f"job {sys.argv[2]}: removed {gone}")
