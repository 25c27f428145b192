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
                "mu_star_sem": float(ds.attrs.get("steady_mu_star_sem", np.nan)) if ds.attrs["status"] == "ok" else np.nan,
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


def _series_groups(rows: list[dict]) -> list[list[dict]]:
    """Runs that differ only in the time-step fraction (one E, one rule, the rest alike), each
    group sorted by fraction; groups of one say nothing about a limit and are left out."""
    groups: dict[str, list[dict]] = {}
    for r in rows:
        key = r.get("series", json.dumps([r["youngs_modulus_Pa"], r["timestep_rule"]]))
        groups.setdefault(key, []).append(r)
    out = [sorted(g, key=lambda r: r["timestep_fraction"]) for g in groups.values() if len(g) > 1]
    return sorted(out, key=lambda g: (g[0]["timestep_rule"], g[0]["youngs_modulus_Pa"]))


def add_accuracy(rows: list[dict], tolerance: float) -> list[dict]:
    """Stable is not accurate: each run's mu* bias against the smallest time step of its series
    that ran ok (the converged value), with the combined SE, and a verdict against ``tolerance``
    (|bias| <= tolerance + 2 SE: accurate; beyond: biased). Rows outside a series get no verdict."""
    for r in rows:
        r.update(reference_fraction=np.nan, mu_star_bias=np.nan, mu_star_bias_se=np.nan, accuracy="")
    for group in _series_groups(rows):
        ref = next((r for r in group if r["class"] == "ok"), None)
        if ref is None:
            continue
        for r in group:
            r["reference_fraction"] = ref["timestep_fraction"]
            if r["class"] != "ok":
                r["accuracy"] = "not run to the end" if r["class"] in ("unstable", "failed") else "drifting"
                continue
            bias = r["mu_star"] - ref["mu_star"]
            se = math.hypot(r["mu_star_sem"], ref["mu_star_sem"]) if r is not ref else 0.0
            r["mu_star_bias"], r["mu_star_bias_se"] = bias, se
            r["accuracy"] = ("reference" if r is ref else
                             "accurate" if abs(bias) <= tolerance + 2 * se else "biased")
    return rows


def largest_stable_fractions(rows: list[dict]) -> list[dict]:
    """Per series of runs that differ only in the time-step fraction: which fractions ran ok,
    the largest ok one, and the largest up to which every smaller one is ok too."""
    out = []
    for rs in _series_groups(rows):
        ok = [r["timestep_fraction"] for r in rs if r["class"] == "ok"]
        contiguous = None
        for r in rs:
            if r["class"] != "ok":
                break
            contiguous = r["timestep_fraction"]
        accurate = [r["timestep_fraction"] for r in rs if r.get("accuracy") in ("reference", "accurate")]
        out.append({"youngs_modulus_Pa": rs[0]["youngs_modulus_Pa"], "timestep_rule": rs[0]["timestep_rule"],
                    "others": rs[0].get("others", ""), "fractions_tried": [r["timestep_fraction"] for r in rs],
                    "ok_fractions": ok, "largest_ok_fraction": max(ok) if ok else None,
                    "largest_contiguous_ok_fraction": contiguous,
                    "not_ok": [(r["timestep_fraction"], r["class"]) for r in rs if r["class"] != "ok"],
                    "largest_accurate_fraction": max(accurate) if accurate else None})
    return out


def limits_text(limits: list[dict]) -> str:
    """The limits in words, each statement read off the table's rows."""
    lines = ["Time-step limits per series (dt as a fraction of the rule's reference time):", ""]
    for m in limits:
        other = "" if m.get("others", "base") in ("", "base") or m["others"].startswith("youngs") else f" [{m['others']}]"
        head = f"- E = {m['youngs_modulus_Pa']:.3g} Pa{other}, dt / {m['timestep_rule']}"
        ok = ", ".join(f"{f:g}" for f in m["ok_fractions"]) or "none"
        bad = "; ".join(f"{f:g} {c}" for f, c in m["not_ok"]) or "none"
        acc = "none" if m["largest_accurate_fraction"] is None else f"{m['largest_accurate_fraction']:g}"
        lines.append(f"{head}: ok at {ok}; not ok: {bad}; largest stable {m['largest_ok_fraction'] or 'none'}"
                     f" (every smaller one ok up to {m['largest_contiguous_ok_fraction'] or 'none'}); "
                     f"largest accurate (mu* within the tolerance of the smallest ok dt): {acc}")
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
