"""A corrupt restart costs only itself: the run resumes from the next-older intact one, starts
afresh only when none is left, and run.nc tells which file each segment started from."""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import xarray as xr
import yaml

from shearcal.core.config import hss_run_name, load_config, read_yaml, resolve_hss_run
from shearcal.core.runner import (DEFAULT_RESTART_READ_TIMEOUT_S, DEFAULT_RESTART_READ_TIMEOUT_S_PER_MB, RESTART_READ_ENV,
                                  RESTART_READ_PER_MB_ENV, restart_read_watch)
from shearcal.core.yaml_io import SCHEMA_PATH
from shearcal.ft4.naming import consolidation_name, ft4_runs_by_name
from shearcal.ft4.run import run_ft4
from shearcal.workflow_support import ft4_settings
from shearcal.hss.run import ResumeHistory, run_hss, settings_for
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


def scramble(path: Path, seed: int = 26) -> None:
    """Overwrite 8 KB in the middle of ``path`` with random bytes, keeping its size and time:
    garbage inside, as a bad block or a stray write leaves it (read_restart then spun for ever)."""
    st = path.stat()
    with path.open("r+b") as f:
        f.seek(st.st_size // 2 - 4096)
        f.write(np.random.default_rng(seed).bytes(8192))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert path.stat().st_size == st.st_size


def resume_in_a_process(tmp_path, name, out, bound_s):
    """The resume as a process of its own with a deadline (it hung for ever once): the restart
    read bound ``bound_s`` s plus 10 s/MB (the default allowance: the smoke restarts' 0.14 MB
    add 1.4 s)."""
    cmd = [sys.executable, "-m", "shearcal", "hss", "--config", str(tmp_path / "long.yaml"), "--run", name,
           "--out", str(out), "--log", str(tmp_path / "log2.lammps")]
    env = {**os.environ, RESTART_READ_ENV: str(bound_s), RESTART_READ_PER_MB_ENV: "10"}
    return subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=env)


def finish(proc, timeout_s=240) -> str:
    try:
        _, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"the resume did not end within {timeout_s} s (hung on the corrupt restart?)")
    return err


def test_garbage_inside_the_newest_restart_is_rejected_within_the_read_bound(tmp_path):
    cfg, name, out, (older, newest) = killed_run(tmp_path)
    scramble(newest)
    t0 = time.monotonic()
    err = finish(resume_in_a_process(tmp_path, name, out, bound_s=5))
    ds = xr.load_dataset(out)
    assert ds.attrs["status"] == "ok", (ds.attrs["status_reason"], err[-2000:])
    assert f"read_restart    {older}" in ds.attrs["lammps_input"]
    assert outcomes(ds) == [("fresh", "interrupted"), (newest.name, "rejected"), (older.name, "ok")]
    rejected = json.loads(ds.attrs["resume_history"])[1]
    # the bound named: 5 s + 10 s/MB x 0.14 MB
    assert "restart read bound of 6 s" in rejected["reason"] and "5 s + 10 s/MB" in rejected["reason"], rejected
    assert rejected["wall_time_s"] < 60, "not stopped near its bound"
    assert (newest.parent / f"{newest.name}.rejected").exists()  # kept for a look, never tried again
    assert_seamless(ds)
    assert float(ds["strain"].max()) >= 3.8
    print(f"resume with the scrambled restart rejected after {rejected['wall_time_s']:.1f} s; "
          f"whole resume {time.monotonic() - t0:.1f} s")


def test_sigterm_during_a_slow_restart_read_is_an_interruption_not_a_rejection(tmp_path):
    """LAMMPS stopped from outside while it hangs in read_restart (within the bound): the run
    is interrupted, and the restart stays to be tried again (it is not the bound's to judge)."""
    cfg, name, out, (older, newest) = killed_run(tmp_path)
    scramble(newest)
    proc = resume_in_a_process(tmp_path, name, out, bound_s=600)
    needle = str((out.parent / "work" / "in.resume.lammps").resolve())
    deadline, ranks = time.monotonic() + 60, []
    while not ranks and time.monotonic() < deadline and proc.poll() is None:
        # the ranks alone: mpiexec's own command line names the input too, and a signal to it
        # races with its ranks' deaths (the killed-from-outside test's lesson)
        ranks = [p for p in psutil.Process(proc.pid).children(recursive=True)
                 if p.name() == "lmp" and needle in " ".join(p.cmdline())]
        time.sleep(0.1)
    assert ranks, "no LAMMPS found reading the restart"
    time.sleep(2)  # inside read_restart, spinning
    for rank in ranks:
        try:
            rank.send_signal(signal.SIGTERM)
        except psutil.NoSuchProcess:  # its peer's death took it down
            pass
    err = finish(proc, timeout_s=60)
    assert proc.returncode == 75 and "SIGTERM from outside" in err, err[-2000:]
    assert not out.exists() and newest.exists() and not newest.with_name(newest.name + ".rejected").exists()
    assert [(e["from"], e["outcome"]) for e in ResumeHistory(out.parent / "work").entries] == [
        ("fresh", "interrupted"), (newest.name, "interrupted")]


@contextlib.contextmanager
def deadline(seconds: int):
    """Fail a block still running after ``seconds`` s (SIGALRM: the exception unwinds through
    run_lammps, which kills its LAMMPS on the way out)."""
    def expired(signum, frame):
        raise TimeoutError(f"still running after {seconds} s (hung on the corrupt restart?)")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def test_ft4_run_with_a_scrambled_copy_of_its_bed_copies_it_again(tmp_path, monkeypatch, smoke_tree):
    """An FT4 run resumes from its copy of the shared consolidated restart (it has no restarts of
    its own): a copy with garbage inside is set aside within the read bound and copied again.
    The bed is the smoke DAG's of the same name, copied (consolidating it again took 10-13 s)."""
    import shutil

    config = load_config(REPO / "config" / "smoke.yaml", overrides={"ft4": {"runs": [{}], "table_extra_seeds": []}})
    name, = ft4_runs_by_name(config)
    bed = consolidation_name(config, ft4_runs_by_name(config)[name])
    shutil.copytree(smoke_tree / "results" / "smoke" / "ft4" / "consolidated" / bed, tmp_path / bed)
    record_file = tmp_path / bed / "consolidation.json"
    record = json.loads(record_file.read_text())
    assert record["status"] == "ok", record["status_reason"]
    out = tmp_path / name / "run.nc"
    first = run_ft4(ft4_settings(config, name), name, out, tmp_path / "run.log", ranks=1, consolidated=record_file)
    assert first.attrs["status"] == "ok", first.attrs["status_reason"]
    copy = out.parent / "work" / "consolidated.restart"
    scramble(copy)
    out.unlink()
    monkeypatch.setenv(RESTART_READ_ENV, "5")
    t0 = time.monotonic()
    with deadline(120):  # it hung for ever once: a regression fails instead
        ds = run_ft4(ft4_settings(config, name), name, out, tmp_path / "run2.log", ranks=1, consolidated=record_file)
    rejected = json.loads(ds.attrs["rejected_restarts"])
    assert [r["from"] for r in rejected] == ["consolidated.restart"], rejected
    assert "restart read bound" in rejected[0]["reason"] and rejected[0]["wall_time_s"] < 60, rejected
    assert ds.attrs["status"] == first.attrs["status"] and ds.attrs["resumed_from_consolidation"] == 1
    assert copy.with_name("consolidated.restart.rejected").exists()
    print(f"FT4: the scrambled bed rejected after {rejected[0]['wall_time_s']:.1f} s; run {time.monotonic() - t0:.1f} s")


def test_restart_read_bound_scales_with_the_file_and_its_defaults_are_the_schemas(tmp_path, monkeypatch):
    runner = read_yaml(SCHEMA_PATH)["properties"]["runner"]["properties"]
    assert DEFAULT_RESTART_READ_TIMEOUT_S == runner["restart_read_timeout_s"]["default"]
    assert DEFAULT_RESTART_READ_TIMEOUT_S_PER_MB == runner["restart_read_timeout_s_per_mb"]["default"]
    restart = tmp_path / "restart.shear.a"
    restart.write_bytes(b"\0" * 3_000_000)
    monkeypatch.delenv(RESTART_READ_ENV, raising=False)
    monkeypatch.delenv(RESTART_READ_PER_MB_ENV, raising=False)
    assert restart_read_watch(restart, "x").timeout == pytest.approx(60 + 10 * 3)
    monkeypatch.setenv(RESTART_READ_ENV, "5")
    monkeypatch.setenv(RESTART_READ_PER_MB_ENV, "2")
    watch = restart_read_watch(restart, "x")
    assert watch.timeout == pytest.approx(11) and "restart.shear.a" in watch.reason and "11 s" in watch.reason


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
