"""Contact dumps of an HSS run (rule ``network_contacts``, paper Figs. 8-9).

A *continuation* of a finished HSS run: its end restart (``<run>/work/restart.shear.end``,
written by the job that wrote the declared input ``run.nc``) is copied into the network's own
work directory and sheared on for ``networks.strain`` with the run's own friction, controller
and deformation (the HSS resume stages), dumping every contact ``networks.snapshots`` times
(``lammps_inputs/networks/contacts.in``). The HSS run and its outputs are left as they were.

``contacts.nc``: the contacts of all snapshots on one dimension ``contact`` (a CF contiguous
ragged array: ``contact_count(snapshot)`` contacts per snapshot, in snapshot order), the box of
each snapshot, and every atom's position (``snapshot``, ``atom``) for the paper's branch
vectors from positions. Only pairs that touch (distance < d_p) are kept.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import shutil
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from shearcal import __version__
from shearcal.core import atomic
from shearcal.core.config import ConfigError, hss_run_name
from shearcal.core.contact import tangential_force_value
from shearcal.core.lammps_env import lammps_version
from shearcal.core.lifetime import watch_parent
from shearcal.core.provenance import git_commit
from shearcal.core.runner import progress_every_s, run_lammps
from shearcal.core.scaleout import LOCAL
from shearcal.core.templates import render_stages, render_template
from shearcal.core.workdir import own_workdir
from shearcal.hss.render import RESUME_STAGES, hss_values
from shearcal.hss.setup import hss_setup

NETWORK_TEMPLATE = "networks/contacts.in"
# the HSS resume stages without run.in (no time series, no restarts): the contacts stage instead
CONTINUATION_STAGES = [s for s in RESUME_STAGES if s != "run"]
END_RESTART = "restart.shear.end"


def network_steps(setup, strain: float, snapshots: int) -> tuple[int, int]:
    """(steps between snapshots, total steps) of a continuation of ``strain`` with ``snapshots``
    dumps spread evenly over it (the first at its end's first interval)."""
    per_strain = 1.0 / (setup.shear_rate * setup.timestep)
    every = max(1, round(strain * per_strain / snapshots))
    return every, every * snapshots


def render_network_input(settings: dict, restart: Path, workdir: Path) -> tuple[str, dict]:
    """The continuation's LAMMPS input (resume stages + contacts stage) and its numbers."""
    run, net = settings["run"], settings["networks"]
    setup = hss_setup(settings, run)
    every, steps = network_steps(setup, net["strain"], net["snapshots"])
    values = hss_values(settings, run, workdir, setup, resume_from=restart)
    values.update(
        tangential_force_value=tangential_force_value(run["engine"]),
        dump_every=every, network_steps=steps,
        contacts_file=workdir / "contacts.txt", atoms_file=workdir / "atoms.txt",
    )
    text = render_stages("hss", CONTINUATION_STAGES, values) + render_template(NETWORK_TEMPLATE, values)
    return text, {"dump_every": every, "network_steps": steps, "setup": setup}


# ---- LAMMPS dump files ------------------------------------------------------------------------


def _box_from_bounds(lines: list[str]) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(lx, ly, lz), (xy, xz, yz) from a dump's triclinic BOX BOUNDS lines (LAMMPS Howto triclinic)."""
    rows = [list(map(float, ln.split())) for ln in lines]
    if len(rows[0]) == 2:  # orthogonal
        return tuple(r[1] - r[0] for r in rows), (0.0, 0.0, 0.0)
    (xlo_b, xhi_b, xy), (ylo_b, yhi_b, xz), (zlo_b, zhi_b, yz) = rows
    xlo = xlo_b - min(0.0, xy, xz, xy + xz)
    xhi = xhi_b - max(0.0, xy, xz, xy + xz)
    ylo, yhi = ylo_b - min(0.0, yz), yhi_b - max(0.0, yz)
    return (xhi - xlo, yhi - ylo, zhi_b - zlo_b), (xy, xz, yz)


def read_dump(path: Path) -> list[dict]:
    """Snapshots of a LAMMPS text dump (local or custom): step, box, column names, rows."""
    snaps: list[dict] = []
    lines = Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        if not lines[k].startswith("ITEM: TIMESTEP"):
            k += 1
            continue
        step = int(lines[k + 1])
        n = int(lines[k + 3])
        box_lines = lines[k + 5:k + 8]
        columns = lines[k + 8].split()[2:]
        rows = np.array([list(map(float, ln.split())) for ln in lines[k + 9:k + 9 + n]]).reshape(n, len(columns))
        lengths, tilts = _box_from_bounds(box_lines)
        snaps.append({"step": step, "lengths": lengths, "tilts": tilts, "columns": columns, "rows": rows})
        k += 9 + n
    return snaps


CONTACT_COLUMNS = ["index", "atom_i", "atom_j", "dist", "dx", "dy", "dz", "fx", "fy", "fz", "ft"]


def contacts_dataset(contact_dump: Path, atom_dump: Path, diameter: float, shear_rate: float,
                     timestep: float, start_step: int) -> xr.Dataset:
    """contacts.nc's data from the two dumps: touching pairs only (dist < d_p)."""
    csnaps, asnaps = read_dump(contact_dump), read_dump(atom_dump)
    by_step = {s["step"]: s for s in asnaps}
    csnaps = [s for s in csnaps if s["step"] in by_step]
    if not csnaps:
        raise RuntimeError(f"{contact_dump}: no snapshot with atoms")
    blocks, counts = [], []
    for s in csnaps:
        rows = s["rows"]
        if rows.shape[1] != len(CONTACT_COLUMNS):
            raise RuntimeError(f"{contact_dump}: step {s['step']} has {rows.shape[1]} columns, expected {len(CONTACT_COLUMNS)}")
        rows = rows[rows[:, 3] < diameter]
        blocks.append(rows)
        counts.append(len(rows))
    data = np.concatenate(blocks)
    natoms = {len(by_step[s["step"]]["rows"]) for s in csnaps}
    if len(natoms) != 1:
        raise RuntimeError(f"{atom_dump}: the number of atoms changed between snapshots")
    positions = np.stack([by_step[s["step"]]["rows"][:, 1:4] for s in csnaps])
    ids = by_step[csnaps[0]["step"]]["rows"][:, 0].astype(np.int64)
    steps = np.array([s["step"] for s in csnaps])
    lengths = np.array([s["lengths"] for s in csnaps])
    tilts = np.array([s["tilts"] for s in csnaps])
    fn = np.linalg.norm(data[:, 7:10], axis=1)

    def var(dims, values, units, long_name, **extra):
        return (dims, values, {"units": units, "long_name": long_name, **extra})

    ds = xr.Dataset(
        {
            "contact_count": var(("snapshot",), np.array(counts, dtype=np.int64), "1",
                                 "contacts of each snapshot (contiguous ragged array)", sample_dimension="contact"),
            "step": var(("snapshot",), steps, "1", "LAMMPS time step of the snapshot"),
            "strain_since_restart": var(("snapshot",), (steps - start_step) * shear_rate * timestep, "1",
                                        "shear strain since the continued run's end"),
            "box_length": var(("snapshot", "axis"), lengths, "m", "edge lengths lx, ly, lz of the periodic cell"),
            "box_tilt": var(("snapshot", "tilt"), tilts, "m", "tilt factors xy, xz, yz of the periodic cell"),
            "atom_i": var(("contact",), data[:, 1].astype(np.int64), "1", "atom ID of particle i"),
            "atom_j": var(("contact",), data[:, 2].astype(np.int64), "1", "atom ID of particle j"),
            "distance": var(("contact",), data[:, 3], "m", "centre distance |x_i - x_j|"),
            "branch_vector": var(("contact", "axis"), data[:, 4:7], "m",
                                 "branch vector x_i - x_j of the image in contact (compute pair/local dx dy dz)"),
            "normal_force": var(("contact", "axis"), data[:, 7:10], "N", "normal contact force on particle i"),
            "normal_force_magnitude": var(("contact",), fn, "N", "|F_n|"),
            "tangential_force_magnitude": var(("contact",), data[:, 10], "N", "|F_t| (pair style single() extra value)"),
            "force_magnitude": var(("contact",), np.hypot(fn, data[:, 10]), "N", "|F| = sqrt(|F_n|^2 + |F_t|^2)"),
            "atom_id": var(("atom",), ids, "1", "atom ID"),
            "position": var(("snapshot", "atom", "axis"), positions, "m", "atom position as LAMMPS holds it (wrapped into the cell)"),
        },
        coords={"axis": ["x", "y", "z"], "tilt": ["xy", "xz", "yz"]},
    )
    return ds


def _not_run(reason: str) -> xr.Dataset:
    ds = xr.Dataset({"contact_count": (("snapshot",), np.zeros(0, dtype=np.int64),
                                       {"units": "1", "long_name": "contacts of each snapshot", "sample_dimension": "contact"})})
    ds.attrs.update(status="failed", status_reason=reason)
    return ds


def run_network_contacts(settings: dict, name: str, hss_nc: Path, out_nc: Path, log_file: Path, ranks: int,
                         launcher: str = LOCAL) -> xr.Dataset:
    """Continue HSS run ``name`` (its run.nc: ``hss_nc``) with contact dumps; write ``out_nc``.

    ``settings``: :func:`shearcal.workflow_support.network_settings` (the run's HSS settings and
    the ``networks`` section). A run that is not ``ok`` is not continued: contacts.nc records why.
    """
    out_nc, hss_nc = Path(out_nc), Path(hss_nc)
    run = settings["run"]
    if hss_run_name(run) != name:
        raise ConfigError(f"run name '{name}' does not spell the settings given (they name '{hss_run_name(run)}')")
    started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    with xr.open_dataset(hss_nc) as src:
        hss_status, hss_reason = src.attrs.get("status"), src.attrs.get("status_reason", "")
        mu_star = float(src.attrs.get("steady_mu_star_mean", math.nan))
    base_attrs = {"title": f"shearcal HSS contact network of run {name}", "run_name": name,
                  "config": yaml.safe_dump(settings, sort_keys=True), "shearcal_version": __version__,
                  "git_commit": git_commit(), "lammps_version": lammps_version(), "started_utc": started,
                  "hss_run_status": str(hss_status), "steady_mu_star_mean": mu_star}
    if hss_status != "ok":
        ds = _not_run(f"HSS run {name} is {hss_status}: {hss_reason}")
        ds.attrs.update(base_attrs)
        atomic.write_netcdf(ds, out_nc)
        return ds
    workdir = (out_nc.parent / "work").resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    hss_work = (hss_nc.parent / "work").resolve()
    with own_workdir(workdir) as lock:
        watch_parent()
        restart = workdir / END_RESTART
        with own_workdir(hss_work):  # the run's restart, read while no one else writes it
            shutil.copyfile(hss_work / END_RESTART, restart)
        for stale in ("contacts.txt", "atoms.txt"):
            (workdir / stale).unlink(missing_ok=True)
        text, numbers = render_network_input(settings, restart, workdir)
        input_file = workdir / "in.network.lammps"
        input_file.write_text(text)
        result = run_lammps(input_file, Path(log_file).resolve(), ranks=ranks, total_steps=None,
                            progress_every=progress_every_s(), label=f"network {name}", keep_fds=(lock.fd,), launcher=launcher)
        setup = numbers["setup"]
        if result.status != "ok":
            ds = _not_run(f"continuation {result.status}: {result.reason}")
            ds.attrs["status"] = result.status
        else:
            start_step = _restart_step(result.stages)
            ds = contacts_dataset(workdir / "contacts.txt", workdir / "atoms.txt", settings["material"]["diameter_m"],
                                  setup.shear_rate, setup.timestep, start_step)
            ds.attrs.update(status="ok", status_reason="")
        ds.attrs.update(base_attrs)
        ds.attrs.update({
            "lammps_input": text, "wall_time_s": result.wall_time, "cpu_time_s": result.cpu_time,
            "others_cpu_share": result.others_cpu_share,
            "dump_every_steps": numbers["dump_every"], "network_steps": numbers["network_steps"],
            "continuation_strain": settings["networks"]["strain"], "diameter_m": settings["material"]["diameter_m"],
            "engine": run["engine"], "sliding_friction": run["sliding_friction"],
            "rolling_friction": run["rolling_friction"], "rolling_model": run["rolling_model"],
            "run_parameters": json.dumps(run, sort_keys=True),
        })
        atomic.write_netcdf(ds, out_nc, encoding={v: {"zlib": True, "complevel": 4} for v in ds.data_vars})
        for bulky in ("contacts.txt", "atoms.txt", END_RESTART):  # all of it is in contacts.nc now
            (workdir / bulky).unlink(missing_ok=True)
    return ds


def _restart_step(stages: list[str]) -> int:
    resumed = [s for s in stages if s.startswith("resumed at step")]
    return int(resumed[0].split()[-1]) if resumed else 0
