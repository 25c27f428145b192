"""An interrupted HSS run resumes from its last restart file; nothing finished is lost."""

import os
import signal
import subprocess
import sys
import time

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from shearcal.config import hss_run_name, load_config, resolve_hss_run
from shearcal.hss import run_hss
from conftest import REPO

pytestmark = pytest.mark.lammps


def test_killed_run_resumes_from_restart(tmp_path, monkeypatch):
    # Relative output paths, as Snakemake passes them (a resume once failed only with those).
    monkeypatch.chdir(tmp_path)
    cfg_path = REPO / "config" / "smoke.yaml"
    cfg = load_config(cfg_path)
    name = hss_run_name(resolve_hss_run(cfg, 0))  # hss.runs[0]: mu_r = 0, strain 1.5
    out = Path(name) / "run.nc"
    cmd = [sys.executable, "-m", "shearcal", "hss", "--config", str(cfg_path), "--run", name,
           "--out", str(out), "--log", str(tmp_path / "log.lammps")]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    restart = out.parent / "work" / "restart.shear.b"  # the second restart: well into the shear
    deadline = time.monotonic() + 120
    while not restart.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert restart.exists(), "no restart file was written"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists()  # killed before the end: no run.nc, no half-written file

    ds = run_hss(cfg, name, out, Path("log2.lammps"), ranks=1)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert "read_restart" in ds.attrs["lammps_input"]
    t = ds["time"].values
    assert np.all(np.diff(t) > 0)  # rows from before the kill kept once, no duplicates
    assert float(ds["strain"].max()) >= 1.45
    # the resumed run's rows are continuous with the earlier ones (no gap at the restart)
    dt_rows = np.diff(t)
    assert dt_rows.max() < 1.5 * np.median(dt_rows)
    assert xr.open_dataset(out).attrs["status"] == "ok"
