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
