"""Glue between the Snakefile and the package: which config file, validated, with its runs."""

from __future__ import annotations

from pathlib import Path

from .config import ConfigError, hss_runs_by_name, load_config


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
