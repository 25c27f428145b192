"""Atomic text/CSV writes: the whole file or the old one, never a part, and no temporary left."""

import csv

import pytest

from shearcal.core import atomic


def test_csv_from_dicts_and_from_sequences(tmp_path):
    atomic.write_csv(tmp_path / "a" / "d.csv", [{"x": 1, "y": "p"}, {"x": 2, "y": "q"}])
    atomic.write_csv(tmp_path / "s.csv", [[1, "p"], [2, "q"]], fieldnames=["x", "y"])
    for name in ("a/d.csv", "s.csv"):
        assert list(csv.DictReader(open(tmp_path / name))) == [{"x": "1", "y": "p"}, {"x": "2", "y": "q"}]
    assert not list(tmp_path.rglob("*.tmp"))


def test_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "t.csv"
    atomic.write_text(path, "old\n")
    with pytest.raises(ValueError):  # a row with a key the header lacks fails mid-write
        atomic.write_csv(path, [{"x": 1}, {"z": 2}])
    assert path.read_text() == "old\n"
    assert not list(tmp_path.rglob("*.tmp"))


def test_truncated_netcdf_is_not_readable(tmp_path):
    """A run.nc cut short (a full disk, a kill during a copy) is detected, so it can be redone."""
    import numpy as np
    import xarray as xr

    path = tmp_path / "run.nc"
    ds = xr.Dataset({"mu_star": ("time", np.linspace(0.0, 1.0, 5000))}, attrs={"status": "ok"})
    atomic.write_netcdf(ds, path)
    assert atomic.netcdf_is_readable(path)
    data = path.read_bytes()
    for keep in (len(data) // 2, len(data) - 100, 10, 0):
        cut = tmp_path / f"cut{keep}.nc"
        cut.write_bytes(data[:keep])
        assert not atomic.netcdf_is_readable(cut), keep
    (tmp_path / "text.nc").write_text("not a netCDF file\n")
    assert not atomic.netcdf_is_readable(tmp_path / "text.nc")
    assert not atomic.netcdf_is_readable(tmp_path / "missing.nc")


def test_outputs_are_readable_by_others(tmp_path):
    """0644, not the 0600 of the temporary file they were written to."""
    import stat

    import matplotlib.pyplot as plt
    import xarray as xr

    atomic.write_text(tmp_path / "a.txt", "x")
    atomic.write_netcdf(xr.Dataset({"v": ("t", [1.0])}), tmp_path / "a.nc")
    fig, _ = plt.subplots()
    atomic.save_figure(fig, tmp_path / "a.png")
    for name in ("a.txt", "a.nc", "a.png"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644, name
