"""Scale-out: what a LAMMPS job asks of a scheduler, and how it starts its MPI ranks.

One rule definition serves both paths (``runner.launcher``):

* ``local``: the mpich wheel's mpiexec starts ``runner.mpi_ranks`` ranks on this machine
  (:func:`shearcal.core.runner.lammps_command`);
* ``srun``: the job runs inside a SLURM allocation of ``tasks`` tasks, and the runner starts
  LAMMPS as ``<cluster.srun_command> -n <tasks> lmp ...`` (``srun --mpi=pmi2``: the wheel's MPICH
  ranks wire up through SLURM's PMI2; ``--mpi=none`` would start ``tasks`` separate 1-rank runs).

The job's size (tasks, runtime, memory per CPU) comes from the run itself: its particles and
steps (:func:`shearcal.hss.setup.hss_job_size`) at the measured speed held in ``cluster:``. None of
this changes what a run computes, so none of it is in a job's ``params`` (no reruns).
"""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass

LOCAL = "local"
SRUN = "srun"


@dataclass(frozen=True)
class JobSize:
    tasks: int  # MPI ranks (SLURM tasks)
    runtime_minutes: int  # requested wall time [min]
    mem_mb_per_cpu: int  # [MB]
    atom_steps: float  # estimated work [atom-steps]
    estimated_seconds: float  # at the measured rate, before the safety factor [s]

    @property
    def core_hours(self) -> float:
        """Estimated core-hours (tasks x estimated wall time), before the safety factor."""
        return self.tasks * self.estimated_seconds / 3600.0


def launcher(config: dict) -> str:
    """``local`` or ``srun`` (runner.launcher)."""
    return config["runner"].get("launcher", LOCAL)


def mpi_launcher_prefix(config: dict) -> str:
    """What the rule passes as ``resources.mpi``: ``local``, or the srun command prefix."""
    return LOCAL if launcher(config) == LOCAL else config["cluster"]["srun_command"]


def tasks_for(config: dict, particles: int) -> int:
    """MPI tasks of a run of ``particles``: runner.mpi_ranks locally, else from the size."""
    if launcher(config) == LOCAL:
        return int(config["runner"]["mpi_ranks"])
    c = config["cluster"]
    return int(min(c["max_tasks"], max(c["min_tasks"], math.ceil(particles / c["atoms_per_task"]))))


def job_size(config: dict, particles: int, atom_steps: float, rate_key: str = "atom_steps_per_second_per_task") -> JobSize:
    """Tasks, runtime and memory per CPU of a LAMMPS job of ``particles`` and ``atom_steps`` at the
    measured rate ``cluster.<rate_key>`` (the plugin's HSS rate; the native engine's; the FT4 cell's)."""
    c = config["cluster"]
    tasks = tasks_for(config, particles)
    efficiency = 1.0 if tasks == 1 else c["parallel_efficiency"]
    seconds = atom_steps / (c[rate_key] * tasks * efficiency)
    minutes = math.ceil(seconds * c["runtime_safety_factor"] / 60.0)
    runtime = int(min(c["runtime_max_minutes"], max(c["runtime_min_minutes"], minutes)))
    mem = int(c["mem_mb_per_task"] + math.ceil(c["mem_mb_per_atom"] * particles / tasks))
    return JobSize(tasks=tasks, runtime_minutes=runtime, mem_mb_per_cpu=mem, atom_steps=float(atom_steps),
                   estimated_seconds=seconds)


def launch_prefix(launcher_spec: str, ranks: int) -> list[str] | None:
    """The command words before LAMMPS's for ``resources.mpi`` = ``launcher_spec``: None for
    ``local`` (the runner uses the wheel's mpiexec), else ``<spec words> -n <ranks>``."""
    if launcher_spec in ("", LOCAL):
        return None
    return [*shlex.split(launcher_spec), "-n", str(ranks)]
