"""Gather HSS runs (run.nc) into one ``summary.nc``: steady-state means and standard errors.

Runs whose status is not ``ok`` keep their row (status and reason) but carry NaN, never a number.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal.core import atomic
from shearcal.core import statistics as st
from shearcal.hss.output import SUMMARY_VARIABLES

RUN_LABELS = ("engine", "rolling_model")
RUN_PARAMETERS = {
    "rolling_damping_eta_r": ("1", "EPSD rolling damping ratio eta_r"),
    "timestep_fraction": ("1", "time step as a fraction of its reference time"),
    "strain": ("1", "total shear strain"),
    "sliding_friction": ("1", "inter-particle sliding friction mu"),
    "rolling_friction": ("1", "rolling friction mu_r"),
    "youngs_modulus_Pa": ("Pa", "Young's modulus E"),
    "particles": ("1", "particle number N"),
    "inertial_number": ("1", "inertial number I (eq 27, d_p)"),
}


def _benchmark_cpu_seconds(run_nc: Path) -> float:
    """CPU seconds from the Snakemake benchmark file of a run made before run.nc recorded them:
    results/<profile>/hss/<run>/run.nc -> benchmarks/<profile>/hss/<run>.tsv (NaN if absent)."""
    run_nc = Path(run_nc).resolve()
    try:
        profile_dir = run_nc.parents[2]  # results/<profile>
        tsv = profile_dir.parent.parent / "benchmarks" / profile_dir.name / "hss" / f"{run_nc.parent.name}.tsv"
        lines = tsv.read_text().splitlines()
        header, values = lines[0].split("\t"), lines[-1].split("\t")
        return float(values[header.index("cpu_time")])
    except (IndexError, OSError, ValueError):
        return float("nan")


def summarize_runs(paths: list[Path]) -> xr.Dataset:
    rows = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            attrs = dict(ds.attrs)
        run = json.loads(attrs["run_parameters"])
        row = {"run": attrs["run_name"], "status": attrs["status"], "status_reason": attrs["status_reason"]}
        row.update({k: str(run[k]) for k in RUN_LABELS})
        row.update({k: float(run[k]) for k in RUN_PARAMETERS})
        # runs made before the knob existed all used the paper's rolling stiffness (factor 1)
        row["rolling_stiffness_factor"] = float(attrs.get("derived_rolling_stiffness_factor", 1.0))
        for key in ("wall_time_s", "cpu_time_s", "atom_steps", "atom_steps_per_second", "atom_steps_per_cpu_second",
                    "derived_shear_rate",
                    "derived_inertial_number_rp", "derived_timestep", "derived_binary_collision_time"):
            row[key] = float(attrs.get(key, np.nan))
        for v in SUMMARY_VARIABLES:
            for stat in ("mean", "sem", "std"):
                k = f"steady_{v}_{stat}"
                row[f"{v}_{stat}"] = float(attrs[k]) if attrs["status"] == "ok" and k in attrs else np.nan
        if not np.isfinite(row["cpu_time_s"]):
            row["cpu_time_s"] = _benchmark_cpu_seconds(Path(p))
            row["atom_steps_per_cpu_second"] = row["atom_steps"] / row["cpu_time_s"]
        row["steady_start_strain"] = float(attrs.get("steady_start_strain", np.nan)) if attrs["status"] == "ok" else np.nan
        rows.append(row)
    names = [r["run"] for r in rows]
    data_vars = {}
    for key in rows[0] if rows else []:
        if key == "run":
            continue
        values = [r[key] for r in rows]
        dtype = object if isinstance(values[0], str) else float
        units, long_name = "1", key
        if key in RUN_PARAMETERS:
            units, long_name = RUN_PARAMETERS[key]
        elif key == "rolling_stiffness_factor":
            long_name = "multiplier on the rolling stiffness k_r (1 = the paper's law)"
        elif key.rsplit("_", 1)[0] in SUMMARY_VARIABLES:
            base, stat = key.rsplit("_", 1)
            long_name = f"{SUMMARY_VARIABLES[base]}: steady-state {stat}"
        elif key.endswith("_s") or key in ("derived_timestep", "derived_binary_collision_time"):
            units = "s"
        elif key == "derived_shear_rate":
            units = "1/s"
        elif key in ("atom_steps_per_second", "atom_steps_per_cpu_second"):
            units = "1/s"
        attrs = {"long_name": long_name} if dtype is object else {"units": units, "long_name": long_name}
        data_vars[key] = ("run", np.array(values, dtype=dtype), attrs)
    return xr.Dataset(
        data_vars,
        coords={"run": ("run", np.array(names, dtype=object))},
        attrs={"title": "shearcal HSS summary", "statistics_se_method": st.SE_METHOD,
               "statistics_steady_method": st.STEADY_METHOD,
               "note": "rows with status != ok carry NaN statistics by design"},
    )


def write_summary(paths: list[Path], out: Path) -> xr.Dataset:
    ds = summarize_runs([Path(p) for p in paths])
    atomic.write_netcdf(ds, out)
    return ds
