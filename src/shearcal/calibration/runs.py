"""The HSS runs of the calibration stage: named by their physics like every run, so that the
sweep's grid, the sequential design and the studies share whatever they have in common."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal.core.config import calibration_run, hss_run_name

# the observable whose definition matches the shear cell's (eqs 1-2: torque-derived shear
# stress over the normal stress on the shear plane, normal to z in HSS), and the other one
OBSERVABLES = {
    "tau_over_sigma_zz": ("steady_mu_star_zz_mean", "steady_mu_star_zz_sem", "tau_xz / sigma_zz"),
    "tau_over_P": ("steady_mu_star_mean", "steady_mu_star_sem", "tau_xz / P (eq 28)"),
}

# observables a calibration may add beside the bulk friction (shearcal.calibration.joint)
EXTRA_OBSERVABLES = {
    "sheared_solid_fraction": ("steady_solid_fraction_mean", "steady_solid_fraction_sem",
                               "steady solid fraction of the sheared HSS run"),
}


def run_for_name(config: dict, name: str) -> dict | None:
    """The calibration run called ``name``, if it is one (any pair on the calibration's base)."""
    from shearcal.core.config import parse_hss_run_name

    if "calibration" not in config:
        return None
    try:
        parsed = parse_hss_run_name(name)
    except ValueError:
        return None
    for E in [None, *config["calibration"].get("report_E", [])]:
        run = calibration_run(config, parsed["sliding_friction"], parsed["rolling_friction"], E)
        if hss_run_name(run) == name:
            return run
    for seed in config["calibration"].get("verification_seeds", []):  # a verification run
        run = calibration_run(config, parsed["sliding_friction"], parsed["rolling_friction"], seed=seed)
        if hss_run_name(run) == name:
            return run
    return None


def observations(paths, observable: str) -> dict:
    """(mu, mu_r), mu* and its SE of each run, and the runs left out (status not ok) with why."""
    mean_key, sem_key, _ = {**OBSERVABLES, **EXTRA_OBSERVABLES}[observable]
    x, y, se, names, costs, left_out, tried = [], [], [], [], [], [], []
    for p in paths:
        with xr.open_dataset(p) as ds:
            attrs = dict(ds.attrs)
        run = json.loads(attrs["run_parameters"])
        tried.append((run["sliding_friction"], run["rolling_friction"]))
        if attrs["status"] != "ok" or not np.isfinite(float(attrs.get(sem_key, np.nan))):
            left_out.append({"run": attrs["run_name"], "status": attrs["status"], "reason": attrs["status_reason"]})
            continue
        x.append((run["sliding_friction"], run["rolling_friction"]))
        y.append(float(attrs[mean_key]))
        se.append(float(attrs[sem_key]))
        names.append(attrs["run_name"])
        costs.append(float(attrs.get("cpu_time_s", np.nan)))
    return {"x": np.array(x, float).reshape(-1, 2), "y": np.array(y), "se": np.array(se), "runs": names,
            "cpu_time_s": np.array(costs), "left_out": left_out,
            # every pair run, ok or not: a failed pair is not proposed again
            "x_tried": np.array(tried, float).reshape(-1, 2)}


def run_paths(results: Path, names) -> list[Path]:
    return [Path(results) / "hss" / n / "run.nc" for n in names]
