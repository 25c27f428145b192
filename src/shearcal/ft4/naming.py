"""FT4 run names spell the physics and the model: one function each way."""

from __future__ import annotations

import re

from shearcal.core.config import ConfigError, format_number
from shearcal.ft4.geometry import cell_geometry, check_geometry

_NUM = r"[0-9.e+-]+"
# Snakemake's wildcard constraint of an FT4 run name
FT4_RUN_WILDCARD = r"[a-z0-9]+-(paper|instrument)_[a-z]+-[a-z0-9]+_mu[^/]+"
_NAME_RE = re.compile(
    rf"^(?P<cell>[a-z0-9]+)-(?P<loading>paper|instrument)_(?P<engine>plugin|native)-(?P<model>[a-z0-9]+)"
    rf"_mu(?P<mu>{_NUM})_mur(?P<mur>{_NUM})_eta(?P<eta>{_NUM})_muw(?P<muw>{_NUM})_E(?P<E>{_NUM})"
    rf"_(?P<rate>I|rpm)(?P<rate_value>{_NUM})(?:__(?P<tag>[A-Za-z0-9-]+))?$"
)


def ft4_run_name(run: dict) -> str:
    """``<cell>-<loading>_<engine>-<rolling>_mu.._mur.._eta.._muw.._E.._I..`` (or ``_rpm..``)."""
    rate = (f"rpm{format_number(run['omega_rpm'])}" if run.get("omega_rpm") is not None
            else f"I{format_number(run['inertial_number'])}")
    return (
        f"{run['cell_name']}-{run['loading']}_{run['engine']}-{run['rolling_model']}"
        f"_mu{format_number(run['sliding_friction'])}_mur{format_number(run['rolling_friction'])}"
        f"_eta{format_number(run['rolling_damping_eta_r'])}_muw{format_number(run['wall_friction'])}"
        f"_E{format_number(run['youngs_modulus_Pa'])}_{rate}"
        + (f"__{run['tag']}" if run.get("tag") else "")
    )


def parse_ft4_run_name(name: str) -> dict:
    """Inverse of :func:`ft4_run_name`."""
    m = _NAME_RE.match(name)
    if not m:
        raise ConfigError(f"'{name}' is not an FT4 run name")
    out = {
        "cell_name": m["cell"], "loading": m["loading"], "engine": m["engine"], "rolling_model": m["model"],
        "sliding_friction": float(m["mu"]), "rolling_friction": float(m["mur"]),
        "rolling_damping_eta_r": float(m["eta"]), "wall_friction": float(m["muw"]),
        "youngs_modulus_Pa": float(m["E"]), "tag": m["tag"] or "",
    }
    out["omega_rpm" if m["rate"] == "rpm" else "inertial_number"] = float(m["rate_value"])
    return out


def ft4_runs_by_name(config: dict) -> dict[str, dict]:
    """Every configured FT4 run, resolved (defaults, cell, material E), by name."""
    ft4 = config.get("ft4") or {}
    runs = {}
    for entry in ft4.get("runs", []):
        run = {**ft4["defaults"], **entry}
        run.setdefault("youngs_modulus_Pa", config["material"]["youngs_modulus_Pa"])
        if run["cell_name"] not in ft4["cells"]:
            raise ConfigError(f"ft4 run names cell '{run['cell_name']}', not in ft4.cells ({', '.join(ft4['cells'])})")
        run["cell"] = {**ft4["cells"][run["cell_name"]], **(entry.get("cell_overrides") or {})}
        if run["engine"] != "plugin":
            raise ConfigError("ft4 runs need engine: plugin (its per-contact force vector feeds the local method)")
        if float(run["discard_deg"]) >= float(run["rotation_deg"]):
            raise ConfigError(f"ft4 run: discard_deg ({run['discard_deg']}) must be below rotation_deg ({run['rotation_deg']})")
        cell = cell_geometry(run["cell"], float(config["material"]["diameter_m"]))
        problems = check_geometry(cell)
        if problems:
            raise ConfigError(f"ft4 cell '{run['cell_name']}': " + "; ".join(problems))
        name = ft4_run_name(run)
        if name in runs and runs[name] != run:
            raise ConfigError(f"two ft4 runs are named '{name}' but differ: give one a tag")
        runs[name] = run
    return runs
