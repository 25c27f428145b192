"""The calibration's verification (issue 27, item 6): the calibrated pair run on new packings,
its mu* beside mu*_exp and beside what the emulator predicted there.

A calibration is only as good as the check that its answer reproduces the measurement when
simulated directly. The emulator's own prediction at the pair is set beside the runs too: a
runs' mean far from it (in units of the runs' scatter and the emulator's SD) says the emulator
is biased near the answer, which no interval drawn from the emulator can show.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from shearcal.calibration.design import snap
from shearcal.calibration.runs import OBSERVABLES
from shearcal.core import atomic
from shearcal.core.config import calibration_run, hss_run_name
from shearcal.core.provenance import provenance_attrs


def calibrated_pair(attrs: dict, cal: dict) -> tuple[float, float]:
    """The pair a user takes home: the sliding test's mu and the posterior median of mu_r there
    (snapped to the design's grid, so the run is named like the design's)."""
    lower = np.array([cal["mu_range"][0], cal["mu_r_range"][0]])
    upper = np.array([cal["mu_range"][1], cal["mu_r_range"][1]])
    mu, mu_r = snap([attrs["experiment_mu"], attrs["mu_r_median"]], lower, upper)
    return float(mu), float(mu_r)


def design(settings: dict, calibration_nc: Path, out_yaml: Path) -> dict:
    """One run of the calibrated pair per calibration.verification_seeds (none when there is no
    calibrated pair, with the reason)."""
    cal = settings["calibration"]
    with xr.open_dataset(calibration_nc) as ds:
        a = dict(ds.attrs)
    record: dict = {"proposals": []}
    if a["status"] != "ok":
        record["reason"] = f"no calibrated pair ({a['status']}: {a['status_reason']}): nothing to verify"
    else:
        mu, mu_r = calibrated_pair(a, cal)
        record.update(mu=mu, mu_r=mu_r)
        for seed in cal.get("verification_seeds", []):
            run = calibration_run(settings, mu, mu_r, seed=seed)
            record["proposals"].append({"mu": mu, "mu_r": mu_r, "seed": int(seed), "run": hss_run_name(run)})
    atomic.write_text(out_yaml, yaml.safe_dump(record, sort_keys=False))
    return record


def _z(diff: float, *sds: float) -> float:
    s = math.sqrt(sum(x * x for x in sds))
    return diff / s if s > 0 else float("nan")


def summarise(values: np.ndarray, sems: np.ndarray) -> tuple[float, float, str]:
    """The runs' mean and its SE: the larger of their scatter over sqrt(n) (the packings are
    independent) and their stated SEs' over sqrt(n) (a scatter of a few runs can be small by
    chance); one run: its stated SE."""
    if len(values) >= 2:
        scatter = float(values.std(ddof=1) / math.sqrt(len(values)))
        stated = float(np.sqrt(np.mean(sems**2) / len(values)))
        return (float(values.mean()), max(scatter, stated),
                "scatter of the packings" if scatter >= stated else "their stated SEs (larger than their scatter)")
    return float(values[0]), float(sems[0]), "the run's stated SE (one packing)"


def report(settings: dict, calibration_nc: Path, design_yaml: Path, runs: list[Path], out_md: Path,
           out_nc: Path) -> dict:
    """verification.md and .nc: each run, their mean, mu*_exp and the emulator's prediction with
    the z of each difference; the posterior median beside the emulator's own crossing."""
    cal = settings["calibration"]
    mean_key, sem_key, label = OBSERVABLES[cal["bulk_friction"]]
    plan = yaml.safe_load(Path(design_yaml).read_text())
    lines = [f"# The calibrated pair, run directly ({settings['profile']} profile)", ""]
    ds_out = xr.Dataset(attrs={**provenance_attrs(), "status": "failed", "status_reason": plan.get("reason", "")})
    if "mu" not in plan:
        lines.append(plan["reason"])
        atomic.write_text(out_md, "\n".join(lines) + "\n")
        atomic.write_netcdf(ds_out, out_nc)
        return {}
    with xr.open_dataset(calibration_nc) as ds:
        a = dict(ds.attrs)
        at = ds[["emulator_mean", "emulator_sd"]].interp(mu=plan["mu"], mu_r=plan["mu_r"])
        em_mean, em_sd = float(at["emulator_mean"]), float(at["emulator_sd"])
    rows, values, sems, left = [], [], [], []
    by_run = {p["run"]: p for p in plan["proposals"]}
    for path in runs:
        with xr.open_dataset(path) as ds:
            ra = dict(ds.attrs)
        p = by_run[ra["run_name"]]
        if ra["status"] != "ok" or not math.isfinite(float(ra.get(sem_key, float("nan")))):
            left.append(f"seed {p['seed']}: {ra['status']} ({ra['status_reason']})")
            continue
        values.append(float(ra[mean_key]))
        sems.append(float(ra[sem_key]))
        rows.append(f"| {p['seed']} | {values[-1]:.4f} ± {sems[-1]:.4f} | {ra['run_name']} |")
    pm68 = (a["mu_r_68_high"] - a["mu_r_68_low"]) / 2
    lines += [f"The calibrated pair a user takes home: mu = {plan['mu']:.3f} (the sliding test's), mu_r = {plan['mu_r']:.3f} "
              f"(the posterior median at that mu, {a['mu_r_median']:.4f} ± {pm68:.4f} (68 %), snapped to the design's grid). "
              f"The emulator's own crossing of mu*_exp there is mu_r = {a['mu_r_root']:.4f}: the median also weighs the "
              "emulator's SD and the experiment's ± over the whole mu_r range (where the curve is not straight, or its SD "
              "not even, the two differ), so it is the answer whose interval the posterior states.", "",
              f"Each run below is that pair on another packing, on the calibration's numerics ({label}).", "",
              "| seed | mu* ± SE | run |", "|---|---|---|", *rows]
    if left:
        lines += ["", f"Left out (not ok): {'; '.join(left)}"]
    if not values:
        lines += ["", "No verification run ended ok: nothing to compare."]
        ds_out.attrs.update(status_reason="no verification run ended ok")
        atomic.write_text(out_md, "\n".join(lines) + "\n")
        atomic.write_netcdf(ds_out, out_nc)
        return {}
    mean, se, how = summarise(np.array(values), np.array(sems))
    exp, pm = float(a["experiment_mu_star"]), float(a["experiment_mu_star_pm"])
    z_exp = _z(mean - exp, se, pm)
    z_em = _z(mean - em_mean, se, em_sd)
    lines += ["", "| | mu* | ± | runs' mean minus it | z |", "|---|---|---|---|---|",
              f"| the runs' mean ({len(values)} packing(s); ± {how}) | {mean:.4f} | {se:.4f} | | |",
              f"| mu*_exp (the measurement) | {exp:.4f} | {pm:.4f} | {mean - exp:+.4f} | {z_exp:.2g} |",
              f"| the emulator at the pair | {em_mean:.4f} | {em_sd:.4f} | {mean - em_mean:+.4f} | {z_em:.2g} |", "",
              "z: the difference over the two ± in quadrature. Against mu*_exp it says whether the calibrated pair "
              "reproduces the measurement; against the emulator, whether the emulator is right where the answer is "
              "(an emulator biased there moves the answer by more than its stated interval)."]
    result = {"mu": plan["mu"], "mu_r": plan["mu_r"], "runs_mean": mean, "runs_se": se, "runs": len(values),
              "emulator_mean": em_mean, "emulator_sd": em_sd, "z_experiment": z_exp, "z_emulator": z_em}
    ds_out = xr.Dataset({"run_mu_star": ("run", np.array(values), {"units": "1", "long_name": f"{label} of the run"}),
                         "run_mu_star_sem": ("run", np.array(sems), {"units": "1", "long_name": "its stated SE"})},
                        attrs={**provenance_attrs(), "status": "ok", "status_reason": "", **result,
                               "observable_definition": label})
    atomic.write_text(out_md, "\n".join(lines) + "\n")
    atomic.write_netcdf(ds_out, out_nc)
    return result
