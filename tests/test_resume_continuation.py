"""A run resumed from a restart file continues the uninterrupted run: the rows up to the restart
are the same bit for bit, and the next row agrees to the round-off growth of the packing."""

import shutil

import numpy as np
import pytest

from shearcal.core.config import layered_config, resolve_hss_run, validate_config
from shearcal.core.runner import run_lammps
from shearcal.hss.output import read_series
from shearcal.hss.render import render_hss_input, restart_interval
from conftest import REPO

pytestmark = pytest.mark.lammps


def short_run():
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["hss"]["defaults"].update(strain=0.4, steady_strain_min=0.1)
    cfg["hss"]["runs"] = [cfg["hss"]["runs"][0] | {"strain": 0.4}]  # mu_r = 0, 300 particles
    cfg["studies"], cfg["convergence"] = {}, {}
    cfg["networks"]["runs"] = []  # they continue runs this one-run config no longer has
    cfg = validate_config(cfg)
    return cfg, resolve_hss_run(cfg, 0)


def run(cfg, run_, wd, keep_restarts=False, **kw):
    wd.mkdir(parents=True, exist_ok=True)
    text, s = render_hss_input(cfg, run_, wd.resolve(), **kw)
    if keep_restarts:  # the run's own restart schedule, every file kept (restart.<step>)
        text = "\n".join(f"restart         {restart_interval(s)} {wd.resolve()}/restart.*"
                         if line.startswith("restart ") else line for line in text.splitlines())
    name = "in.resume.lammps" if kw.get("resume_from") else "in.lammps"
    (wd / name).write_text(text)
    res = run_lammps(wd / name, wd / f"{name}.log", ranks=1, label=wd.name)
    assert res.status == "ok", res.reason
    return s


def agreement(a, b):
    return np.abs(a - b) / np.abs(a)


def test_killed_run_resumes_as_a_continuation(tmp_path):
    cfg, run_ = short_run()
    s = run(cfg, run_, tmp_path / "full", keep_restarts=True)
    stop = 7 * restart_interval(s)  # a restart step, half-way
    assert stop % s.output_every == 0 and stop < s.shear_steps
    # killed two rows after the restart file was written
    cut = tmp_path / "cut"
    cut.mkdir()
    shutil.copy(tmp_path / "full" / f"restart.{stop}", cut / "restart.shear.a")
    rows = (tmp_path / "full" / "series.txt").read_text().splitlines(keepends=True)
    t_kill = (stop + 2 * s.output_every) * s.timestep * (1 + 1e-9)
    (cut / "series.txt").write_text("".join(r for r in rows if r.startswith("time") or float(r.split()[0]) <= t_kill))
    run(cfg, run_, cut, resume_from=(cut / "restart.shear.a").resolve())

    A, B = read_series(tmp_path / "full" / "series.txt"), read_series(cut / "series.txt")
    assert A.shape == B.shape
    k = int(round(stop / s.output_every))  # the row of the restart step
    # up to and including the restart step: the uninterrupted run's rows, untouched (the
    # resumed setup must not rewrite the row of its first step)
    np.testing.assert_array_equal(A[: k + 1], B[: k + 1])
    # the next row, 236 steps on: the box (lz col 3, tilt col 4) to ~1e-10, the stresses (P,
    # pxz) to ~1e-7: what one round-off-level perturbation grows to in this packing (an
    # extra neighbor-list rebuild alone gives ~1e-6). Before the fix: xz 3e-4, P 1e-3, pxz 2e-3.
    nxt, ref = B[k + 1], A[k + 1]
    assert agreement(ref[3:5], nxt[3:5]).max() < 1e-8
    assert agreement(ref[5:8].mean(), nxt[5:8].mean()) < 1e-5
    assert agreement(ref[9], nxt[9]) < 1e-5


def test_chunked_run_follows_the_uninterrupted_one(tmp_path):
    """A chunk (run ... upto, then write_restart) ends at a step that is not an output step;
    the rows up to it are those of the whole run (fix deform "xz erate" interpolated the tilt
    over the run's length, so a chunk used to leave the path from the second row on)."""
    cfg, run_ = short_run()
    s = run(cfg, run_, tmp_path / "full")
    stop = 21 * s.output_every + 44  # not an output step, not a restart step
    cut = tmp_path / "cut"
    run(cfg, run_, cut, upto_step=stop)
    run(cfg, run_, cut, resume_from=(cut / "restart.shear.end").resolve())
    A, B = read_series(tmp_path / "full" / "series.txt"), read_series(cut / "series.txt")
    assert A.shape == B.shape
    k = stop // s.output_every
    np.testing.assert_array_equal(A[: k + 1], B[: k + 1])
    assert agreement(A[k + 1, 3:5], B[k + 1, 3:5]).max() < 1e-8
    assert agreement(A[k + 1, 5:8].mean(), B[k + 1, 5:8].mean()) < 1e-4
