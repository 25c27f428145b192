"""Glue between the Snakefile and the package: which config file, validated, with its runs."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import yaml

from shearcal.core.config import ConfigError, hss_runs_by_name, load_config


def _config_file(workflow) -> str:
    """The last --configfile given, else the Snakefile's default config/config.yaml."""
    settings = getattr(workflow, "config_settings", None)
    files = list(getattr(settings, "overwrite_configfiles", None) or getattr(workflow, "overwrite_configfiles", None) or [])
    return str(files[-1]) if files else "config/config.yaml"


def load_workflow_config(workflow) -> tuple[str, dict, dict]:
    """Validate the config before any job is scheduled; stop with the key and range if bad."""
    path = _config_file(workflow)
    try:
        config = load_config(path)
        runs = hss_runs_by_name(config)
    except ConfigError as exc:
        raise SystemExit(f"shearcal: {path}: {exc}") from None
    return str(Path(path)), config, runs


def write_resolved_config(config: dict, path: str | Path) -> str:
    """Write the validated config (defaults filled) where the rules read it; only if changed.

    Its path is fixed per profile, so the rules can take it as a param without a change of
    config *file* rerunning anything: the per-run physics params decide what reruns.
    """
    path = Path(path)
    text = yaml.safe_dump(config, sort_keys=True)
    if path.exists() and path.read_text() == text:
        return str(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".config.", suffix=".yaml")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)
    return str(path)
