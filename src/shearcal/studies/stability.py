"""Stability at the extremes: classify runs ok / drifting / unstable, with the criterion named.

- unstable: the run blew up (fix halt on kinetic energy or overlap, lost atoms, non-finite
  values) or could not even hold the pressure (compression never settled).
- drifting: it finished, but over the steady window the second half differs from the first by
  more than 4 combined blocked standard errors and by more than 10% of the mean, for mu*, the
  fluctuating kinetic energy or the largest overlap.
- ok: neither.
"""

from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from shearcal.core import atomic
from shearcal.core.statistics import blocked_standard_error

CRITERION = (
    "unstable: fix halt (kinetic energy about the streaming profile or largest overlap past its bound), "
    "lost atoms, non-finite values, or pressure never settled; drifting: |mean(2nd half) - mean(1st half)| "
    "of the steady window > 4 combined blocked SE and > 10% of the mean, for mu*, fluctuating kinetic "
    "energy or largest overlap"
)
DRIFT_QUANTITIES = ("mu_star", "kinetic_energy_fluctuation", "max_overlap")


def classify_run(ds: xr.Dataset) -> tuple[str, str]:
    status, reason = ds.attrs["status"], ds.attrs.get("status_reason", "")
    if status == "unstable":
        return "unstable", reason
    if status == "failed":
        if "pressure" in reason or "non-finite" in reason:
            return "unstable", reason
        return "failed", reason
    start = ds.attrs.get("steady_start_strain", 0.0)
    window = ds.where(ds["strain"] >= start, drop=True)
    n = window.sizes.get("time", 0)
    for q in DRIFT_QUANTITIES:
        x = window[q].values
        if n < 8:
            break
        a, b = x[: n // 2], x[n // 2 :]
        diff = float(np.mean(b) - np.mean(a))
        se = math.hypot(blocked_standard_error(a, min_blocks=4), blocked_standard_error(b, min_blocks=4))
        scale = abs(float(np.mean(x)))
        if abs(diff) > 4 * se and abs(diff) > 0.1 * scale:
            return "drifting", f"{q} changed by {diff:+.3g} ({diff / scale:+.0%}) between the window's halves"
    return "ok", ""


def changed_settings(run: dict, base: dict) -> str:
    keys = ("timestep_rule", "timestep_fraction", "youngs_modulus_Pa", "sliding_friction", "rolling_friction",
            "inertial_number", "rolling_model")
    diff = [f"{k}={run[k]}" for k in keys if run.get(k) != base.get(k)]
    return ", ".join(diff) or "base"


def stability_rows(paths, base: dict) -> list[dict]:
    rows = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            ds.load()
            label, why = classify_run(ds)
            run = json.loads(ds.attrs["run_parameters"])
            rows.append({
                "run": ds.attrs["run_name"], "case": changed_settings(run, base), "class": label, "why": why,
                "timestep_s": float(ds.attrs["derived_timestep"]),
                "timestep_over_t_bc": float(ds.attrs["derived_timestep"]) / float(ds.attrs["derived_binary_collision_time"]),
                "timestep_over_rayleigh": float(ds.attrs["derived_timestep"]) / float(ds.attrs["derived_rayleigh_time"]),
                "mu_star": float(ds.attrs.get("steady_mu_star_mean", np.nan)) if ds.attrs["status"] == "ok" else np.nan,
                "youngs_modulus_Pa": float(run["youngs_modulus_Pa"]), "timestep_rule": run["timestep_rule"],
                "timestep_fraction": float(run["timestep_fraction"]),
                # runs that differ only in the time-step fraction form one series for the limit
                "series": json.dumps({k: v for k, v in run.items() if k not in ("timestep_fraction", "numerics_tag")},
                                     sort_keys=True),
                "others": changed_settings({**run, "timestep_fraction": base.get("timestep_fraction"),
                                            "timestep_rule": base.get("timestep_rule")}, base),
                "criterion": CRITERION,
            })
    return rows


def largest_stable_fractions(rows: list[dict]) -> list[dict]:
    """Per series of runs that differ only in the time-step fraction (one E, one rule, the
    rest alike): the largest fraction whose run, and every smaller one's, is ok."""
    groups: dict[str, list[dict]] = {}
    for r in rows:
        key = r.get("series", json.dumps([r["youngs_modulus_Pa"], r["timestep_rule"]]))
        groups.setdefault(key, []).append(r)
    out = []
    for rs in sorted(groups.values(), key=lambda g: (g[0]["timestep_rule"], g[0]["youngs_modulus_Pa"])):
        E, rule = rs[0]["youngs_modulus_Pa"], rs[0]["timestep_rule"]
        rs = sorted(rs, key=lambda r: r["timestep_fraction"])
        if len(rs) < 2:
            continue  # a single case says nothing about a limit
        stable = None
        for r in rs:
            if r["class"] != "ok":
                break
            stable = r["timestep_fraction"]
        first_bad = next((r for r in rs if r["class"] != "ok"), None)
        out.append({"youngs_modulus_Pa": E, "timestep_rule": rule, "largest_ok_fraction": stable,
                    "others": rs[0].get("others", ""),
                    "first_failing_fraction": first_bad["timestep_fraction"] if first_bad else None,
                    "first_failing_class": first_bad["class"] if first_bad else "",
                    "fractions_tried": [r["timestep_fraction"] for r in rs]})
    return out


def limits_text(limits: list[dict]) -> str:
    lines = ["Largest stable time step (every fraction up to it ok):", ""]
    for m in limits:
        ok = "none tried ok" if m["largest_ok_fraction"] is None else f"{m['largest_ok_fraction']:g}"
        bad = (f"; {m['first_failing_fraction']:g} is {m['first_failing_class']}"
               if m["first_failing_fraction"] is not None else "; all tried fractions ok")
        other = "" if m.get("others", "base") in ("", "base") or m["others"].startswith("youngs") else f" [{m['others']}]"
        lines.append(f"- E = {m['youngs_modulus_Pa']:.3g} Pa{other}, dt / {m['timestep_rule']}: {ok}{bad}"
                     f" (tried {', '.join(f'{f:g}' for f in m['fractions_tried'])})")
    return "\n".join(lines)


def plot_stability(rows: list[dict], out_png) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"ok": "tab:green", "drifting": "tab:orange", "unstable": "tab:red", "failed": "tab:gray"}
    rows = sorted(rows, key=lambda r: (r["case"].split("=")[0], r["timestep_over_rayleigh"]))
    fig, ax = plt.subplots(figsize=(8, 0.3 * len(rows) + 1.5), constrained_layout=True)
    for i, r in enumerate(rows):
        ax.scatter(r["timestep_over_rayleigh"], i, color=colors[r["class"]], s=60)
    ax.set_yticks(range(len(rows)), [r["case"] for r in rows], fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("time step / Rayleigh time [1]")
    for label, c in colors.items():
        ax.scatter([], [], color=c, label=label)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("HSS stability at the extremes (colour: classification)", fontsize=9)
    atomic.save_figure(fig, out_png)
