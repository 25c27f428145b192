"""One HSS run end to end: render, run (resuming from restarts), record run.nc with status."""

from __future__ import annotations

import datetime as _dt
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from . import __version__
from .config import REPO_ROOT, find_hss_run
from .hss_output import SERIES_COLUMNS, read_series, series_dataset, steady_statistics, write_netcdf_atomic, SUMMARY_VARIABLES
from .hss_setup import hss_setup
from .lammps_env import lammps_version
from .render import render_hss_input
from .runner import LammpsResult, run_lammps
from . import statistics as st


def git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _latest_restart(workdir: Path) -> Path | None:
    files = [p for p in (workdir / "restart.shear.a", workdir / "restart.shear.b") if p.exists() and p.stat().st_size > 0]
    return max(files, key=lambda p: p.stat().st_mtime) if files else None


def run_hss(config: dict, name: str, out_nc: Path, log_file: Path, ranks: int) -> xr.Dataset:
    """Simulate HSS run ``name`` of ``config`` and write ``out_nc`` (whatever the outcome)."""
    name, run = find_hss_run(config, name)
    out_nc = Path(out_nc)
    workdir = (out_nc.parent / "work").resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    resume = _latest_restart(workdir) if (workdir / "series.txt").exists() else None
    text, setup = render_hss_input(config, run, workdir.resolve(), resume_from=resume)
    input_file = workdir / ("in.resume.lammps" if resume else "in.lammps")
    input_file.write_text(text)
    started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    result = run_lammps(
        input_file, Path(log_file).resolve(), ranks=ranks, total_steps=setup.shear_steps,
        progress_every=config["runner"]["progress_every_s"], label=name,
    )
    if resume and result.status != "ok":
        # A corrupt or incompatible restart must not block the run forever: start afresh.
        print(f"[{name}] resume from {resume.name} failed ({result.reason}); starting afresh", file=sys.stderr)
        for p in workdir.glob("restart.shear.*"):
            p.unlink()
        (workdir / "series.txt").unlink(missing_ok=True)
        return run_hss(config, name, out_nc, log_file, ranks)
    ds = build_run_dataset(config, run, name, workdir, result, setup, text, started)
    write_netcdf_atomic(ds, out_nc)
    print(f"[{name}] status {ds.attrs['status']} {ds.attrs['status_reason']}".rstrip(), file=sys.stderr)
    return ds


def build_run_dataset(config, run, name, workdir: Path, result: LammpsResult, setup, input_text, started) -> xr.Dataset:
    series_file = workdir / "series.txt"
    data = read_series(series_file) if series_file.exists() else np.zeros((0, len(SERIES_COLUMNS)))
    ds = series_dataset(data, setup.shear_rate, run["pressure_Pa"])
    status, reason = result.status, result.reason
    stats = steady_statistics(ds, run["steady_strain_min"]) if len(data) else {}
    if status == "ok":
        status, reason = check_steady_state(ds, run, stats, config)
    attrs = {
        "title": f"shearcal homogeneous simple shear run {name}",
        "run_name": name,
        "status": status,
        "status_reason": reason,
        "config": yaml.safe_dump(config, sort_keys=True),
        "run_parameters": json.dumps(run, sort_keys=True),
        "lammps_version": lammps_version(),
        "shearcal_version": __version__,
        "git_commit": git_commit(),
        "lammps_input": input_text,
        "started_utc": started,
        "wall_time_s": result.wall_time,
        "lammps_loop_time_s": result.loop_time,
        "lammps_steps": result.steps,
        "atom_steps": result.atom_steps,
        "atom_steps_per_second": result.atom_steps_per_second,
        "mpi_ranks": result.ranks,
        "statistics_se_method": st.SE_METHOD,
        "statistics_steady_method": st.STEADY_METHOD,
        "pm_convention": "*_std is the paper's +- (spread over the window); *_sem the standard error",
        "conventions": "SI; stress compressive positive; tau_xz = -p_xz",
        **setup.as_attrs(),
    }
    if status == "ok":
        attrs.update({f"steady_{k}" if not k.startswith("steady") else k: v for k, v in stats.items()})
    ds.attrs.update({k: (v if not isinstance(v, bool) else int(v)) for k, v in attrs.items()})
    return ds


def check_steady_state(ds: xr.Dataset, run: dict, stats: dict, config: dict) -> tuple[str, str]:
    """A finished run still fails if its steady window is unusable or the pressure drifted."""
    if not stats or stats["steady_samples"] < 20:
        return "failed", "fewer than 20 samples in the steady window"
    if not all(math.isfinite(stats[f"{v}_mean"]) for v in SUMMARY_VARIABLES):
        return "unstable", "non-finite steady-state averages"
    if int(ds["particles"].values.min()) != run["particles"]:
        return "unstable", "lost atoms"
    deviation = abs(stats["pressure_ratio_mean"] - 1.0)
    if deviation > config["runner"]["pressure_settle_tolerance"]:
        return "unstable", f"pressure control never settled: |<P>/P_objective - 1| = {deviation:.3f}"
    return "ok", ""
