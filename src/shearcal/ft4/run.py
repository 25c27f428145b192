"""One FT4 cell run end to end: geometry, LAMMPS (resuming after consolidation), run.nc.

The run's netCDF holds the time series (dimension ``time``, ``rotation`` as a coordinate), the
radial profiles of the local method (dimension ``rho``), the contact-force and branch-vector
PDFs (bin coordinates), the bulk frictions by the torque and local methods, the flow state and
the torque balance, with status ``ok``, ``unstable``, ``failed`` or a named flow failure
(``rigid_rotation``, ``head_slip``) that never becomes a mu*.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from shearcal import __version__
from shearcal.core import atomic
from shearcal.core.config import ConfigError
from shearcal.core.lammps_env import lammps_version
from shearcal.core.lifetime import watch_parent
from shearcal.core.provenance import git_commit
from shearcal.core.runner import progress_every_s, run_lammps
from shearcal.core.scaleout import LOCAL
from shearcal.core.workdir import own_workdir
from shearcal.ft4 import analysis
from shearcal.ft4.geometry import check_geometry, write_head_data
from shearcal.ft4.naming import ft4_run_name
from shearcal.ft4.output import read_series
from shearcal.ft4.render import render_input
from shearcal.ft4.setup import ft4_setup

# the head's spheres are this many times denser than the bed's: a bed-head contact's
# effective mass m_i m_j / (m_i + m_j) is then the bed particle's within 1e-6, as at a wall
HEAD_DENSITY_FACTOR = 1.0e6


def run_ft4(settings: dict, name: str, out_nc: Path, log_file: Path, ranks: int, launcher: str = LOCAL) -> xr.Dataset:
    """Simulate FT4 run ``name`` (its settings: the run, material, contact) and write ``out_nc``."""
    out_nc = Path(out_nc)
    config, run = settings, settings["run"]
    if ft4_run_name(run) != name:
        raise ConfigError(f"run name '{name}' does not spell the settings given (they name '{ft4_run_name(run)}')")
    setup = ft4_setup(config, run)
    problems = check_geometry(setup.geometry)
    if problems:
        raise ConfigError(f"FT4 run {name}: " + "; ".join(problems))
    workdir = (out_nc.parent / "work").resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    with own_workdir(workdir) as lock:
        watch_parent()
        started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        state_file = workdir / "consolidated.txt"
        resume = None
        if state_file.exists() and (workdir / "consolidated.restart").exists():
            resume = {"base_z": float(state_file.read_text().split()[0])}
            print(f"[{name}] resuming from the consolidated cell", file=sys.stderr)
        else:
            write_head_data(workdir / "head.data", setup.geometry, HEAD_DENSITY_FACTOR * setup.material.density)
        for stale in ("series.txt", "snapshots.txt", "contacts.txt", "shear_start.txt"):
            (workdir / stale).unlink(missing_ok=True)
        text = render_input(config, run, workdir, setup, resume=resume)
        input_file = workdir / ("in.resume.lammps" if resume else "in.lammps")
        input_file.write_text(text)
        result = run_lammps(input_file, Path(log_file).resolve(), ranks=ranks, total_steps=setup.shear_steps,
                            progress_every=progress_every_s(), label=name, keep_fds=(lock.fd,), launcher=launcher,
                            shear_marker="SHEARCAL_STAGE shear starts")
        series_file = workdir / "series.txt"
        start_file = workdir / "shear_start.txt"
        series = None
        if series_file.exists() and start_file.exists():
            series = read_series(series_file, setup.timestep, int(start_file.read_text().split()[0]))
        status, reason = result.status, result.reason
        ds = xr.Dataset()
        if status == "ok" and series is not None:
            ds, status, reason = analysis.analyse_run(config, run, setup, series, workdir)
        elif series is not None:
            ds = series
        ds.attrs.update(_consolidation_attrs(result.stages))
        ds.attrs.update({
            "title": f"shearcal FT4 shear cell run {name}",
            "run_name": name,
            "status": status,
            "status_reason": reason,
            "config": yaml.safe_dump(config, sort_keys=True),
            "run_parameters": json.dumps(run, sort_keys=True),
            "lammps_version": lammps_version(),
            "shearcal_version": __version__,
            "git_commit": git_commit(),
            "lammps_input": text,
            "resumed_from_consolidation": int(resume is not None),
            "started_utc": started,
            "wall_time_s": result.wall_time,
            "cpu_time_s": result.cpu_time,
            "lammps_steps": result.steps,
            "atom_steps": result.atom_steps,
            "atom_steps_per_second": result.atom_steps_per_second,
            "mpi_ranks": result.ranks,
            "timestep_s": setup.timestep,
            "angular_velocity_rad_s": setup.omega,
            "angular_velocity_rpm": setup.omega * 60.0 / (2.0 * math.pi),
            "shear_rate_eq29_1_s": setup.shear_rate,
            "conventions": "SI; stress compressive positive; z up, the head turns counter-clockwise seen from above",
        })
        atomic.write_netcdf(ds, out_nc)
        print(f"[{name}] status {status} {reason}".rstrip(), file=sys.stderr)
        return ds


def _consolidation_attrs(stages: list[str]) -> dict:
    """The stresses the consolidation ended at (its SHEARCAL_STAGE line), for the at-rest check."""
    for line in stages:
        m = re.search(r"consolidated sigma_base = (\S+) sigma_head = (\S+) z_base = (\S+)", line)
        if m:
            return {"consolidated_sigma_base_Pa": float(m[1]), "consolidated_sigma_head_Pa": float(m[2]),
                    "consolidated_base_height_m": float(m[3])}
    return {}
