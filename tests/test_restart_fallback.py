"""A corrupt restart costs only itself: the run resumes from the next-older intact one, starts
afresh only when none is left, and run.nc tells which file each segment started from."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from shearcal.core.config import hss_run_name, load_config, read_yaml, resolve_hss_run
from shearcal.hss.run import run_hss, settings_for
from conftest import REPO

pytestmark = pytest.mark.lammps


def killed_run(tmp_path):
    """A run of the smoke profile killed once both periodic restart files exist."""
    raw = read_yaml(REPO / "config" / "smoke.yaml")
    raw["hss"]["defaults"]["strain"] = 4.0  # long enough to be caught before its end
    cfg_path = tmp_path / "long.yaml"
    cfg_path.write_text(yaml.safe_dump(raw))
    cfg = load_config(cfg_path)
    name = hss_run_name(resolve_hss_run(cfg, 1))
    out = tmp_path / "run" / "run.nc"
    cmd = [sys.executable, "-m", "shearcal", "hss", "--config", str(cfg_path), "--run", name,
           "--out", str(out), "--log", str(tmp_path / "log.lammps")]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    work = out.parent / "work"
    restarts = [work / "restart.shear.a", work / "restart.shear.b"]
    deadline = time.monotonic() + 60
    while not all(p.exists() for p in restarts) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert all(p.exists() for p in restarts) and not out.exists(), "not killed between the restarts and the end"
    _wait_until_lammps_gone(work)
    return cfg, name, out, sorted(restarts, key=lambda p: p.stat().st_mtime_ns)


def _wait_until_lammps_gone(work: Path) -> None:
    # LAMMPS dies of its parent's death (a kernel signal): wait for it, so the files are final
    needle = str(work / "in.lammps").encode()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        running = []
        for entry in filter(str.isdigit, os.listdir("/proc")):
            try:
                if needle in Path("/proc", entry, "cmdline").read_bytes():
                    running.append(entry)
            except OSError:
                pass
        if not running:
            return
        time.sleep(0.05)
    raise AssertionError("LAMMPS outlived its killed parent")


def truncate(path: Path) -> None:
    """Cut ``path`` in half as a kill during its write would, keeping its time (files are
    tried newest first)."""
    st = path.stat()
    os.truncate(path, st.st_size // 2)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def outcomes(ds):
    return [(e["from"], e["outcome"]) for e in json.loads(ds.attrs["resume_history"])]


def assert_seamless(ds):
    t = ds["time"].values
    assert np.all(np.diff(t) > 0) and np.diff(t).max() < 1.5 * np.median(np.diff(t))


def test_truncated_newest_restart_falls_back_to_the_older_one(tmp_path):
    cfg, name, out, (older, newest) = killed_run(tmp_path)
    truncate(newest)
    ds = run_hss(settings_for(cfg, name), name, out, tmp_path / "log2.lammps", ranks=1)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert f"read_restart    {older}" in ds.attrs["lammps_input"]
    assert outcomes(ds) == [("fresh", "interrupted"), (newest.name, "rejected"), (older.name, "ok")]
    rejected = json.loads(ds.attrs["resume_history"])[1]
    assert rejected["reason"]  # LAMMPS's own words on the broken file
    assert (newest.parent / f"{newest.name}.rejected").exists()  # kept for a look, never tried again
    assert_seamless(ds)
    assert float(ds["strain"].max()) >= 3.8  # the whole run: 4.0 nominal


def test_no_intact_restart_starts_afresh_and_says_so(tmp_path):
    cfg, name, out, (older, newest) = killed_run(tmp_path)
    truncate(newest)
    truncate(older)
    ds = run_hss(settings_for(cfg, name), name, out, tmp_path / "log2.lammps", ranks=1)
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert "read_restart" not in ds.attrs["lammps_input"]
    assert outcomes(ds) == [("fresh", "interrupted"), (newest.name, "rejected"), (older.name, "rejected"),
                            ("fresh", "ok")]
    assert_seamless(ds)
