"""Where a result came from: the code's commit and version, for the attributes of every output."""

from __future__ import annotations

import subprocess

from shearcal import __version__
from shearcal.core.config import REPO_ROOT


def git_commit() -> str:
    """HEAD of the checkout the package runs from ('unknown' outside a git checkout)."""
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def provenance_attrs() -> dict:
    return {"shearcal_version": __version__, "git_commit": git_commit()}
