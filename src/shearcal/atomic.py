"""Atomic writes of text and CSV outputs: a temporary file beside the target, then a rename,
so that a reader (or an interrupted run) never sees half a file."""

from __future__ import annotations

import csv
import os
from pathlib import Path


def write_text(path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_csv(path, rows, fieldnames=None) -> None:
    """``rows``: dicts (``fieldnames`` default: the first row's keys) or, with ``fieldnames``
    given, dicts or sequences in that column order."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = list(rows)
    names = list(fieldnames) if fieldnames is not None else (list(rows[0]) if rows else [])
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w", newline="") as fh:
            if rows and not isinstance(rows[0], dict):
                w = csv.writer(fh)
                w.writerow(names)
                w.writerows(rows)
            else:
                w = csv.DictWriter(fh, fieldnames=names)
                w.writeheader()
                w.writerows(rows)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
