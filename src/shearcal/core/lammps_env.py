"""Locate the LAMMPS wheel's binary and MPICH's ``libmpi.so.12`` so that every entry point works.

The ``lammps`` wheel links against MPICH's ``libmpi.so.12`` (shipped by the ``mpich`` wheel
under ``<prefix>/lib``) but neither the raw binary nor ``import lammps`` can find it: only the
wheel's ``lmp`` console script patches ``LD_LIBRARY_PATH``. We do the same for subprocesses
(:func:`lammps_environment`) and preload the library for the Python module
(:func:`import_lammps`), so that no user ever exports anything.
"""

from __future__ import annotations

import ctypes
import functools
import importlib.util
import os
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path


class LammpsNotFound(RuntimeError):
    """The LAMMPS wheel or its MPI library is missing from this environment."""


@functools.cache
def mpi_library_dir() -> Path:
    """Directory holding MPICH's libmpi.so.12 (from the ``mpich`` wheel)."""
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError as exc:
        raise LammpsNotFound("the 'mpich' wheel is not installed; run the README's set-up") from exc
    for f in files:
        if f.name.startswith("libmpi.so"):
            return Path(f.locate()).resolve().parent
    raise LammpsNotFound("the 'mpich' wheel ships no libmpi.so")


@functools.cache
def lammps_package_dir() -> Path:
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise LammpsNotFound("the 'lammps' wheel is not installed; run the README's set-up")
    return Path(list(spec.submodule_search_locations)[0])


def lmp_binary() -> Path:
    """The raw LAMMPS executable inside the wheel (needs :func:`lammps_environment`)."""
    exe = lammps_package_dir() / "lmp"
    if not exe.exists():
        raise LammpsNotFound(f"no LAMMPS executable at {exe}")
    return exe


def mpirun_binary() -> Path:
    """MPICH's launcher from the same environment (never a system MPI of another ABI)."""
    here = Path(sys.executable).parent / "mpirun"
    if here.exists():
        return here
    found = shutil.which("mpirun")
    if found is None:
        raise LammpsNotFound("no mpirun (mpich wheel) in this environment")
    return Path(found)


def lammps_headers_dir() -> Path:
    """C++ headers shipped by the wheel (for building LAMMPS plugins)."""
    return lammps_package_dir() / "include" / "lammps"


PLUGIN_DIR = Path(__file__).resolve().parents[2] / "lammps_plugins"
PLUGIN_NAME = "shearcal_granular.so"


def installed_plugin_path() -> Path:
    """Where ``make setup`` installs the plugin: inside this environment, not the source tree."""
    return Path(sys.prefix) / "lib" / "shearcal" / PLUGIN_NAME


def build_plugin() -> Path:
    """Build the plugin from src/lammps_plugins (idempotent ``make``); return the built .so."""
    # the headers of the wheel this interpreter imports (a checkout without its own .venv too)
    env = {**lammps_environment(), "SHEARCAL_PYTHON": sys.executable}
    out = subprocess.run(["bash", str(PLUGIN_DIR / "build.sh")], capture_output=True, text=True, env=env)
    if out.returncode != 0:
        raise LammpsNotFound(f"building the LAMMPS plugin failed:\n{out.stderr}")
    return Path(out.stdout.strip().splitlines()[-1])


def install_plugin() -> Path:
    """Build, then copy atomically to :func:`installed_plugin_path` (running LAMMPS keep theirs)."""
    built = build_plugin()
    target = installed_plugin_path()
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(".so.tmp")
    shutil.copyfile(built, tmp)
    os.replace(tmp, target)
    return target


def plugin_library() -> Path:
    """The installed plugin the pipeline loads. Simulations never build it: parallel jobs
    would race on one build directory, and a run must not pick up half-edited sources."""
    lib = installed_plugin_path()
    if not lib.exists():
        raise LammpsNotFound(f"no LAMMPS plugin at {lib}; run the README's set-up (make setup)")
    return lib


def lammps_environment(base: dict[str, str] | None = None) -> dict[str, str]:
    """A copy of ``base`` (default ``os.environ``) in which the raw binary and mpirun run."""
    env = dict(os.environ if base is None else base)
    libdir = str(mpi_library_dir())
    parts = [p for p in env.get("LD_LIBRARY_PATH", "").split(":") if p]
    if libdir not in parts:
        parts.insert(0, libdir)
    env["LD_LIBRARY_PATH"] = ":".join(parts)
    # One OpenMP thread per rank unless the caller says otherwise: pair granular has no /omp
    # variant, and oversubscribing 2 cores only slows MPI ranks down.
    env.setdefault("OMP_NUM_THREADS", "1")
    # MPICH on a laptop/CI box: no network interfaces are needed for on-node ranks.
    env.setdefault("HYDRA_IFACE", "lo")
    return env


@functools.cache
def preload_mpi() -> None:
    """Load libmpi.so.12 globally so that ``import lammps`` can resolve it."""
    ctypes.CDLL(str(mpi_library_dir() / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)


def import_lammps():
    """Import the ``lammps`` Python module with MPICH preloaded."""
    preload_mpi()
    import lammps  # noqa: PLC0415  (import after preload on purpose)

    return lammps


@functools.cache
def lammps_version() -> str:
    """LAMMPS version line printed by the binary, e.g. '22 Jul 2025 - Update 4'."""
    out = subprocess.run(
        [str(lmp_binary()), "-h"], capture_output=True, text=True, env=lammps_environment(), check=True
    ).stdout
    for line in out.splitlines():
        if line.startswith("Large-scale Atomic/Molecular Massively Parallel Simulator - "):
            return line.split(" - ", 1)[1].strip()
    return "unknown"
