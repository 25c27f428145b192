"""Reading an FT4 run's LAMMPS output: the time series and the steady window's snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from shearcal.ft4.coarse_grain import Snapshot
from shearcal.ft4.render import SERIES


class Ft4OutputError(ValueError):
    """LAMMPS output that does not have the shape the templates write."""


def read_series(path: Path, timestep: float, first_step: int) -> xr.Dataset:
    """fix ave/time's file: step then one column per :data:`SERIES` entry, on dimension time
    (seconds since ``first_step``, the shear's first step)."""
    rows = [ln.split() for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    width = 1 + len(SERIES)
    if any(len(r) != width for r in rows[:-1]):
        raise Ft4OutputError(f"{path}: rows must have {width} columns (step, {', '.join(s[0] for s in SERIES)})")
    rows = [r for r in rows if len(r) == width]  # a last row cut by a kill is dropped
    data = np.array(rows, dtype=float).reshape(-1, width)
    step = data[:, 0]
    ds = xr.Dataset(coords={"time": ("time", (step - first_step) * timestep,
                                     {"units": "s", "long_name": "time since the shear started"})})
    for k, (name, units, long_name) in enumerate(SERIES, start=1):
        ds[name] = ("time", data[:, k], {"units": units, "long_name": long_name})
    ds = ds.set_coords("rotation")
    return ds


def _dump_frames(path: Path):
    """(timestep, header columns, rows) of each frame of a LAMMPS text dump (custom or local)."""
    lines = Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        if not lines[k].startswith("ITEM: TIMESTEP"):
            raise Ft4OutputError(f"{path}: expected 'ITEM: TIMESTEP' at line {k + 1}")
        step = int(lines[k + 1])
        n = int(lines[k + 3])
        head = k + 4
        while not lines[head].startswith(("ITEM: ATOMS", "ITEM: ENTRIES")):
            head += 1
        columns = lines[head].split()[2:]
        body = lines[head + 1: head + 1 + n]
        if len(body) != n:
            return  # a frame cut by a kill
        yield step, columns, np.array([ln.split() for ln in body], dtype=float).reshape(n, len(columns))
        k = head + 1 + n


def read_snapshots(atom_dump: Path, contact_dump: Path, timestep: float, first_step: int) -> list[Snapshot]:
    """The steady window's snapshots: bed particles and their bed-bed contacts (force > 0)."""
    contacts = {step: rows for step, _, rows in _dump_frames(contact_dump)}
    snapshots = []
    for step, columns, rows in _dump_frames(atom_dump):
        if step not in contacts:
            continue
        col = {c: i for i, c in enumerate(columns)}
        ids = rows[:, col["id"]].astype(int)
        order = np.argsort(ids)
        pos = rows[:, [col["x"], col["y"], col["z"]]]
        c = contacts[step]
        touching = c[:, 5] != 0.0  # normal force p1: pair/local also lists near, open pairs
        c = c[touching]
        i = order[np.searchsorted(ids[order], c[:, 0].astype(int))]
        centre_i = pos[i]
        centre_j = centre_i - c[:, 2:5]  # dx dy dz = x_i - x_j
        snapshots.append(Snapshot(
            time=(step - first_step) * timestep, positions=pos,
            velocities=rows[:, [col["vx"], col["vy"], col["vz"]]], radius=rows[:, col["radius"]],
            mass=rows[:, col["mass"]], contact_centre_i=centre_i, contact_centre_j=centre_j,
            contact_force=c[:, 6:9],
        ))
    return snapshots
