"""Shared fixtures: paper reference values, a small LAMMPS script runner, and the smoke
profile's DAG run once per test session (every DAG test reads that one tree)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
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


# ---- two workers (make test: pytest -n 2 --dist loadgroup) ----------------------------------
# A session or module fixture is built once per worker that runs one of its tests, so the tests
# are handed out in groups: every test on the smoke tree in one (the DAG is built once), every
# other module whole (its module fixtures, e.g. the SLURM cluster, start once).


def pytest_collection_modifyitems(config, items):
    for item in items:
        group = "smoke_tree" if "smoke_tree" in item.fixturenames else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))


# ---- the workflow: one smoke tree per session ------------------------------------------------

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
WORKFLOW_FILES = ("Snakefile", "workflow", "config", "lammps_inputs", "data")


def copy_workflow(root: Path) -> Path:
    for item in WORKFLOW_FILES:
        src = REPO / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, root / item)
    return root


def planned_jobs(text: str) -> dict[str, int]:
    """rule -> job count from the 'Job stats' table of a (dry) run's output."""
    counts, in_table = {}, False
    for line in text.splitlines():
        parts = line.split()
        if parts[:2] == ["job", "count"]:
            in_table = True
        elif in_table and len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
        elif in_table and counts and not parts:
            break
    return counts


def dry_run(root: Path, *args: str) -> str:
    out = subprocess.run([*SNAKEMAKE, "--cores", "2", "--dry-run", *args], cwd=root, capture_output=True, text=True,
                         timeout=300)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text[-3000:]
    return text


@pytest.fixture(scope="session")
def smoke_tree(tmp_path_factory):
    """A copy of the workflow files in a scratch dir, run once with the smoke profile's whole
    DAG. Shared by every test module that reads the DAG's outputs: a test may add files beside
    them (configs, reports, another profile's results) but never changes the smoke's own."""
    root = copy_workflow(tmp_path_factory.mktemp("smoke"))
    out = subprocess.run(
        [*SNAKEMAKE, "--cores", "2", "all", "--configfile", "config/smoke.yaml"],
        cwd=root, capture_output=True, text=True, timeout=900,
    )
    assert out.returncode == 0, out.stderr[-4000:]
    return root
