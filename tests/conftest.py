"""Shared fixtures: paper reference values and a small LAMMPS script runner."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from shearcal.core.config import read_yaml
from shearcal.core.lammps_env import lammps_environment, lmp_binary

REPO = Path(__file__).resolve().parents[1]
# The project's own copy of the paper's tables (in the repo, so these tests never skip); the
# shared transcription beside the clone, where present, must say the same.
PAPER_TABLES = REPO / "data" / "reference" / "angus2020_tables.yaml"
SHARED_REFERENCE = REPO.parent / "shared" / "reference" / "paper_reference.yaml"


@pytest.fixture(scope="session")
def paper():
    """The paper's tables (data/reference/angus2020_tables.yaml)."""
    return read_yaml(PAPER_TABLES)


def run_lammps_script(text: str, workdir: Path, ranks: int = 1) -> dict[str, float]:
    """Run a LAMMPS script; return the ``RESULT name value`` lines it printed."""
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.test").write_text(text)
    cmd = [str(lmp_binary()), "-in", "in.test", "-log", "log.lammps", "-nocite"]
    out = subprocess.run(cmd, cwd=workdir, env=lammps_environment(), capture_output=True, text=True, timeout=300)
    if out.returncode != 0:
        raise RuntimeError(f"LAMMPS failed ({out.returncode}):\n{out.stdout[-3000:]}\n{out.stderr[-2000:]}")
    return {m.group(1): float(m.group(2)) for m in re.finditer(r"^RESULT (\S+) (\S+)", out.stdout, re.M)}
