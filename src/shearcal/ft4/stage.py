"""The FT4 stage's gathering job: Table 6 (torque and local mu* beside HSS) and Figs. 9-12.

``table6.nc`` follows the report's contract (docs/architecture.md): dimension ``pair`` with
``mu``, ``mu_r``, ``mu_star_torque(_sem)``, ``mu_star_local(_sem)`` and ``status``. A run whose
status is not ``ok`` (``rigid_rotation``, ``head_slip``, ``unstable``, ``failed``) keeps its row
with its status and NaN, never a number. ``table6.md`` lists every run of the stage with its
cost, loading scheme and the diagnostics that explain the torque method's gap to HSS.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
import yaml  # noqa: E402

from shearcal.core import atomic  # noqa: E402
from shearcal.core.provenance import provenance_attrs  # noqa: E402


def _runs(paths: list[Path]) -> list[dict]:
    rows = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            ds = ds.load()
        run = json.loads(ds.attrs["run_parameters"])
        ok = ds.attrs["status"] == "ok"
        a = ds.attrs

        def val(key):
            return float(a[key]) if ok and key in a else math.nan

        rows.append({
            "name": a["run_name"], "ds": ds, "run": run, "status": a["status"], "reason": a.get("status_reason", ""),
            "mu": run["sliding_friction"], "mu_r": run["rolling_friction"], "loading": run["loading"],
            "cell": run["cell_name"], "muw": run["wall_friction"],
            "torque": val("torque_method_mu_star_mean"), "torque_sem": val("torque_method_mu_star_sem"),
            "torque_cup_area": val("torque_method_cup_area_mu_star_mean"),
            "torque_plane": val("torque_method_shear_plane_mu_star_mean"),
            "torque_section": val("torque_method_cup_section_mu_star_mean"),
            "torque_weighted": val("torque_method_weighted_sigma_mu_star"),
            "zone_torque": float(a.get("shear_zone_torque_fraction", math.nan)) if ok else math.nan,
            "local_weighted": val("local_torque_weighted_mu_star"),
            "blade_zone": float(a.get("blade_zone_cup_torque_fraction", math.nan)),
            "local": val("local_method_mu_star"), "local_sem": val("local_method_mu_star_sem"),
            "local_zz": val("local_method_mu_star_zz"),
            "head_to_base": float(a.get("head_to_base_stress_ratio", math.nan)),
            "cup_load": float(a.get("cup_wall_load_fraction", math.nan)),
            "lid_load": float(a.get("lid_load_fraction", math.nan)),
            "balance": float(a.get("torque_balance_error", math.nan)),
            "flow": a.get("flow_state", ""), "corot_far": float(a.get("flow_corotation_far", math.nan)),
            "cpu_h": float(a.get("cpu_time_s", math.nan)) / 3600.0,
            "bed_cpu_h": float(a.get("consolidation_cpu_time_s", math.nan)) / 3600.0, "bed": a.get("consolidation", ""), "wall_s": float(a.get("wall_time_s", math.nan)),
            "rate": float(a.get("atom_steps_per_second", math.nan)),
            "spheres": (float(a["atom_steps"]) / float(a["lammps_steps"]) if a.get("lammps_steps") else math.nan),
        })
    return rows


def _hss(paths: list[Path]) -> dict:
    """HSS mu* (tau/P, tau/sigma_zz) by (mu, mu_r), from the ok HSS runs given (plugin engine)."""
    out = {}
    for p in paths:
        with xr.open_dataset(p) as ds:
            a = dict(ds.attrs)
        run = json.loads(a["run_parameters"])
        if a.get("status") != "ok" or run.get("engine") != "plugin":
            continue
        key = (round(float(run["sliding_friction"]), 6), round(float(run["rolling_friction"]), 6))
        out.setdefault(key, (float(a["steady_mu_star_mean"]), float(a["steady_mu_star_zz_mean"])))
    return out


def pair_mean(runs: list[dict | None]) -> dict:
    """One Table 6 row from a pair's runs (the defaults' fill and its replicas on other fills).

    A row is ok only if every run is: a fill that turned rigidly or failed makes the pair's
    state that run's, never a mean of the others. The mean's SE is the larger of the runs' own
    (sqrt(sum SE_i^2)/n) and their scatter (SD/sqrt(n), n >= 2): at n = 2 the scatter alone is a
    one-degree-of-freedom guess, and the blocked SE alone ignores that fills differ."""
    present = [r for r in runs if r is not None]
    out = {"runs": [r["name"] for r in present], "n": len(present)}
    bad = next((r for r in present if r["status"] != "ok"), None)
    if not present or len(present) < len(runs) or bad is not None:
        out["status"] = bad["status"] if bad is not None else "not run"
        return {**out, **{k: math.nan for k in ("torque", "torque_sem", "local", "local_sem", "local_zz",
                                                "local_spread", "torque_spread")}}
    n = len(present)
    out["status"] = "ok"
    for key in ("torque", "local"):
        v = np.array([r[key] for r in present], dtype=float)
        se = np.array([r[key + "_sem"] for r in present], dtype=float)
        spread = float(np.std(v, ddof=1)) if n > 1 else math.nan
        out[key] = float(v.mean())
        out[key + "_sem"] = max(float(np.sqrt(np.sum(se ** 2))) / n, spread / math.sqrt(n) if n > 1 else 0.0)
        out[key + "_spread"] = spread
    out["local_zz"] = float(np.mean([r["local_zz"] for r in present]))
    return out


def table6_dataset(ft4: dict, rows: list[dict], hss: dict | None = None) -> xr.Dataset:
    """The contract's table: each pair's run at every FT4 default (``ft4.table_runs``:
    (mu, mu_r, run name), :func:`shearcal.ft4.naming.table_run_names`) and its replicas on other
    fills (``ft4.table_replicas``), averaged by :func:`pair_mean`."""
    by_name = {r["name"]: r for r in rows}
    replicas = ft4.get("table_replicas") or {}
    pairs = [(mu, mu_r) for mu, mu_r, _ in ft4["table_runs"]]
    chosen = [pair_mean([by_name.get(n) for n in (name, *replicas.get(name, []))]) for _, _, name in ft4["table_runs"]]

    def col(key, units, long_name):
        return ("pair", np.array([r[key] for r in chosen], dtype=float), {"units": units, "long_name": long_name})

    ds = xr.Dataset(
        {
            "mu": ("pair", np.array([p[0] for p in pairs], dtype=float), {"units": "1", "long_name": "sliding friction mu"}),
            "mu_r": ("pair", np.array([p[1] for p in pairs], dtype=float), {"units": "1", "long_name": "rolling friction mu_r"}),
            "mu_star_torque": col("torque", "1", "bulk friction by the torque method (eqs 30-32: tau over the disc R_c, sigma = F_base / pi R_c^2), mean over fills"),
            "mu_star_torque_sem": col("torque_sem", "1", "standard error of mu_star_torque (blocked within runs, or the fills' scatter if larger)"),
            "mu_star_local": col("local", "1", "bulk friction by the local method (<tau_theta_z>/<P_local>, radial mean beyond R_i), mean over fills"),
            "mu_star_local_sem": col("local_sem", "1", "standard error of mu_star_local (blocked within runs, or the fills' scatter if larger)"),
            "mu_star_local_spread": col("local_spread", "1", "standard deviation of mu_star_local over the fills (NaN: one fill)"),
            "mu_star_local_zz": col("local_zz", "1", "the local method as <tau_theta_z>/<sigma_zz> (radial mean beyond R_i), mean over fills"),
            "fills": ("pair", np.array([r["n"] for r in chosen], dtype=int), {"units": "1", "long_name": "runs (bed fills) averaged"}),
            "mu_star_hss_P": ("pair", np.array([(hss or {}).get((round(p[0], 6), round(p[1], 6)), (math.nan,) * 2)[0]
                                                for p in pairs], dtype=float),
                              {"units": "1", "long_name": "HSS tau/P of the pair (calibration base numerics); NaN: not run"}),
            "mu_star_hss_zz": ("pair", np.array([(hss or {}).get((round(p[0], 6), round(p[1], 6)), (math.nan,) * 2)[1]
                                                 for p in pairs], dtype=float),
                               {"units": "1", "long_name": "HSS tau/sigma_zz of the pair (calibration base numerics)"}),
            "status": ("pair", np.array([r["status"] for r in chosen], dtype=object),
                       {"long_name": "run status (ok, rigid_rotation, head_slip, unstable, failed, not run): ok if every fill is"}),
            "run": ("pair", np.array([name if name in by_name else "" for _, _, name in ft4["table_runs"]], dtype=object),
                    {"long_name": "FT4 run name (the defaults' fill)"}),
            "runs": ("pair", np.array([" ".join(r["runs"]) for r in chosen], dtype=object),
                     {"long_name": "FT4 runs averaged (the defaults' fill first), space-separated"}),
        },
        coords={"pair": ("pair", np.arange(len(pairs)), {"long_name": "index of the (mu, mu_r) pair"})},
        attrs={"title": "shearcal FT4 shear cell: Table 6", **provenance_attrs()},
    )
    return _with_force_pdfs(ds, [by_name.get(name) for _, _, name in ft4["table_runs"]])


def _with_force_pdfs(ds: xr.Dataset, first_fills: list[dict | None]) -> xr.Dataset:
    """The shear zone's contact-force PDF of each pair's first fill (the cell half of Fig. 9, which
    the report draws beside the HSS networks' on the same bins), NaN where a run has none."""
    pdfs = [(r["ds"]["force_bin"].values, r["ds"]["force_pdf"].values)
            if r is not None and r["status"] == "ok" and "ds" in r and "force_pdf" in r["ds"] else None
            for r in first_fills]
    width = max((len(p[0]) for p in pdfs if p is not None), default=0)
    if not width:
        return ds
    centre, density = np.full((len(pdfs), width), np.nan), np.full((len(pdfs), width), np.nan)
    for k, p in enumerate(pdfs):
        if p is not None:
            centre[k, :len(p[0])], density[k, :len(p[1])] = p
    ds["cell_force_bin"] = (("pair", "cell_force_bin_index"), centre,
                            {"units": "1", "long_name": "|F|/<F> (geometric bin centre) of the cell's force PDF"})
    ds["cell_force_pdf"] = (("pair", "cell_force_bin_index"), density,
                            {"units": "1", "long_name": "PDF of |F|/<F> in the cell's shear zone (the pair's first fill)"})
    return ds


def _f(x, nd=3) -> str:
    return "" if not math.isfinite(x) else f"{x:.{nd}f}"


def table6_markdown(rows: list[dict], hss: dict, paper_gap_share: float | None = None) -> str:
    head = ("| run | loading | mu | mu_r | mu_w | status | torque mu* (R_c area, eq 30) | SE | torque mu* (R_e area) | "
            "shear-plane torque mu* | cup torque beside the blades / head torque | local mu* | SE | HSS tau/P | HSS tau/sigma_zz | sigma_head/sigma_base | cup wall load / base | "
            "lid load / base | torque balance | bed co-rotation (far) | CPU [h] | atom-steps/s | consolidation (shared) | its CPU [h] |")
    lines = ["# FT4 shear cell: bulk friction by the torque and local methods (Table 6)", "",
             "Torque method: eqs 30-32 (tau = 3 M / (2 pi R_c^3), sigma = F / (pi R_c^2), F the base force "
             "in the paper's loading, the head's in the instrument's). Local method: coarse-grained "
             "<tau_theta_z>/<P_local> in the shear zone under the blades, averaged over rho beyond R_i. "
             "Shear-plane torque mu*: the head's torque less the cup wall's beside the blades (the torque that "
             "crosses the plane under the blades), over the disc R_e, divided by the load of head and lid. "
             "HSS: the pair's run on the calibration's base numerics (the inertial number of the cell's runs). "
             "A run that is not ok carries no mu*. CPU: the run's shear; its consolidation's, shared by the runs "
             "that name it, beside it.", "", head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        h = hss.get((round(r["mu"], 6), round(r["mu_r"], 6)), (math.nan, math.nan))
        status = r["status"] + (f" ({r['reason']})" if r["status"] != "ok" and r["reason"] else "")
        lines.append(
            f"| {r['name']} | {r['loading']} | {r['mu']:.2f} | {r['mu_r']:.2f} | {r['muw']:.2f} | {status} | "
            f"{_f(r['torque'])} | {_f(r['torque_sem'], 4)} | {_f(r['torque_cup_area'])} | {_f(r['torque_plane'])} | "
            f"{_f(r['blade_zone'])} | {_f(r['local'])} | "
            f"{_f(r['local_sem'], 4)} | {_f(h[0])} | {_f(h[1])} | {_f(r['head_to_base'])} | {_f(r['cup_load'])} | "
            f"{_f(r['lid_load'])} | {_f(r['balance'], 4)} | {_f(r['corot_far'])} | {_f(r['cpu_h'], 3)} | "
            f"{r['rate']:.3g} | {r['bed']} | {_f(r['bed_cpu_h'], 3)} |")
    lines += ["", "## The torque method's gap to HSS, step by step", "",
              "Each column changes one thing in the step before it (ok runs only). Gap share: the head-cup "
              "gap's part of the cup's cross-section, 1 - (R_c/R_e)^2"
              + (f" (the paper's cell: {paper_gap_share:.3f})." if paper_gap_share is not None else "."), "",
              "| run | loading | gap share | eq 30 (R_c) | both stresses over pi R_e^2 | shear plane: less the cup torque beside "
              "the blades, load of head and lid | sigma_zz weighted as the torque weights it | shear-zone torque / "
              "plane torque | local, torque-weighted | local mu* | HSS tau/sigma_zz |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["status"] != "ok":
            continue
        h = hss.get((round(r["mu"], 6), round(r["mu_r"], 6)), (math.nan, math.nan))
        cell = r["run"]["cell"]
        gap = 1.0 - (cell["blade_tip_radius_dp"] / cell["cup_radius_dp"]) ** 2
        lines.append(f"| {r['name']} | {r['loading']} | {gap:.3f} | {_f(r['torque'])} | {_f(r['torque_section'])} | "
                     f"{_f(r['torque_plane'])} | {_f(r['torque_weighted'])} | {_f(r['zone_torque'])} | "
                     f"{_f(r['local_weighted'])} | {_f(r['local'])} | {_f(h[1])} |")
    return "\n".join(lines) + "\n"


def _model_label(r: dict) -> str:
    over = r["run"].get("cell_overrides") or {}
    return r["cell"] + (" (" + ", ".join(f"{k} {v:g}" for k, v in sorted(over.items())) + ")" if over else "")


def models_markdown(ft4: dict, rows: list[dict]) -> str:
    """The cell as a model of the measurement (the FT4 half of the speed/accuracy trade): each
    Table 6 run beside the runs of its pair, loading, speed and mu_w in another cell (another
    cell name or ``cell_overrides``), with cost and both methods' mu* against it. Empty when no
    pair has such a variant."""
    by_name = {r["name"]: r for r in rows}
    same = ("mu", "mu_r", "loading", "muw")
    lines = []
    for _, _, name in ft4["table_runs"]:
        ref = by_name.get(name)
        if ref is None:
            continue
        rate = {k: ref["run"].get(k) for k in ("inertial_number", "omega_rpm")}
        variants = [r for r in rows if r is not ref and all(r[k] == ref[k] for k in same)
                    and {k: r["run"].get(k) for k in rate} == rate
                    and (r["cell"], r["run"]["cell"]) != (ref["cell"], ref["run"]["cell"])]
        if not variants:
            continue
        if not lines:
            lines = ["## The cell as a model: cost against mu*", "",
                     "Each Table 6 run (first row) beside the runs of its pair, loading, speed and mu_w in another "
                     "cell; d: against the first row. Cost: the run's shear and its bed's consolidation (a bed "
                     "is shared by the runs that name it). Spheres: bed and head, from the run's atom-steps.", "",
                     "| (mu, mu_r) | model | spheres | shear + bed CPU [h] | atom-steps/s | torque mu* (eq 30) | d | "
                     "local mu* | SE | d | status |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in [ref, *variants]:
            d_t, d_l = r["torque"] - ref["torque"], r["local"] - ref["local"]
            lines.append(f"| ({r['mu']:.2f}, {r['mu_r']:.2f}) | {_model_label(r)} | {r['spheres']:.0f} | "
                         f"{_f(r['cpu_h'] + r['bed_cpu_h'], 3)} | {r['rate']:.3g} | {_f(r['torque'])} | "
                         f"{'' if r is ref else _f(d_t)} | {_f(r['local'])} | {_f(r['local_sem'])} | "
                         f"{'' if r is ref else _f(d_l)} | {r['status']} |")
    return "\n".join(lines) + ("\n" if lines else "")


# what each part of a legend entry is (_label's order)
_LEGEND_TITLE = r"($\mu$, $\mu_r$), loading, head speed, model"


def _label(r: dict) -> str:
    """A run's legend entry: pair, loading, head speed (the 3 and 1 RPM runs of a pair differ only
    there) and tag."""
    run, tag = r["run"], r["run"].get("tag")
    speed = f"{run['omega_rpm']:g} RPM" if run.get("omega_rpm") is not None else f"I {run['inertial_number']:g}"
    return f"({r['mu']:.2f}, {r['mu_r']:.2f}) {r['loading']} {speed}" + (f" {tag}" if tag else "")


def _ok(rows):
    return [r for r in rows if r["status"] == "ok"]


def _legend_below(fig, ax, title: str = _LEGEND_TITLE, ncols: int = 1) -> None:
    """The runs' legend under the axes, so that at column width it covers no curve."""
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", fontsize=6, title=title,
               title_fontsize=6, ncols=ncols)


def _empty(ax, text="no run of this stage is ok"):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)


def figure9(rows: list[dict], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(3.5, 4.6), constrained_layout=True)
    for r in _ok(rows):
        if "force_pdf" in r["ds"]:
            ax.loglog(r["ds"]["force_bin"], r["ds"]["force_pdf"], marker=".", label=_label(r))
    ax.set_xlabel(r"$|F|/\langle F\rangle$ [1]")
    ax.set_ylabel("PDF [1]")
    ax.set_title("Contact forces, cell shear zone", fontsize=9)
    if ax.lines:
        _legend_below(fig, ax)
    else:
        _empty(ax)
    atomic.save_figure(fig, path)
    plt.close(fig)


def figure10(rows: list[dict], path: Path) -> None:
    ok = _ok(rows)[:3] or rows[:1]
    planes = [("theta_z", r"$\theta$-$z$"), ("theta_rho", r"$\theta$-$\rho$"), ("rho_z", r"$\rho$-$z$")]
    fig, axes = plt.subplots(len(ok), 3, subplot_kw={"projection": "polar"}, figsize=(7.0, 2.3 * len(ok)),
                             squeeze=False, constrained_layout=True)
    for i, r in enumerate(ok):
        for j, (plane, label) in enumerate(planes):
            ax = axes[i, j]
            key = f"branch_pdf_{plane}_strong"
            if r["status"] == "ok" and key in r["ds"]:
                angle = r["ds"]["angle_bin"].values
                for part, style in (("strong", "-"), ("weak", "--")):
                    ax.plot(np.append(angle, angle[0]), np.append(r["ds"][f"branch_pdf_{plane}_{part}"].values,
                                                                  r["ds"][f"branch_pdf_{plane}_{part}"].values[0]),
                            style, label=part)
                ax.plot(np.linspace(-np.pi, np.pi, 100), np.full(100, 1 / (2 * np.pi)), ":", color="grey", lw=0.8)
            ax.set_title(f"{_label(r)}\n{label}", fontsize=7)
            ax.tick_params(labelsize=5)
    axes[0, 0].legend(fontsize=6, loc="lower left")
    fig.suptitle("Branch-vector PDFs [1/rad] in the shear zone (dotted: isotropic)", fontsize=8)
    atomic.save_figure(fig, path)
    plt.close(fig)


def figure11(rows: list[dict], path: Path, mu_star_exp: tuple[float, float] | None) -> None:
    fig, ax = plt.subplots(figsize=(3.5, 4.6), constrained_layout=True)
    for r in _ok(rows):
        if "local_friction" in r["ds"]:
            ax.plot(r["ds"]["rho_star"], r["ds"]["local_friction"], marker="o", ms=3, label=_label(r))
    if mu_star_exp:
        m, pm = mu_star_exp
        ax.axhspan(m - pm, m + pm, color="grey", alpha=0.3, label=r"$\mu^*_{exp}$")
    ax.set_xlabel(r"$\rho^* = \rho / R_e$ [1]")
    ax.set_ylabel(r"$\langle\tau_{\theta z}\rangle / \langle P_{local}\rangle$ [1]")
    ax.set_xlim(0, 1)
    if len(ax.lines):
        _legend_below(fig, ax)
    else:
        _empty(ax)
    atomic.save_figure(fig, path)
    plt.close(fig)


def figure12(rows: list[dict], path: Path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(7.0, 3.9), constrained_layout=True)
    for r in rows:
        ds = r["ds"]
        if "coordination_number" not in ds:
            continue
        style = "-o" if r["status"] == "ok" else ":x"
        a.plot(ds["rho_star"], ds["coordination_number"], style, ms=3, label=f"{_label(r)} {r['status']}")
        b.plot(ds["rho_star"], ds["velocity_theta_normalised"], style, ms=3, label=f"{_label(r)} {r['status']}")
    a.set_xlabel(r"$\rho^*$ [1]")
    a.set_ylabel(r"$\langle C\rangle$ [1]")
    b.set_xlabel(r"$\rho^*$ [1]")
    b.set_ylabel(r"$\langle U_\theta\rangle / (\Omega R_c)$ [1]")
    for ax in (a, b):
        ax.set_xlim(0, 1)
    if a.lines:
        _legend_below(fig, b, _LEGEND_TITLE + ", status", ncols=2)
    else:
        _empty(a, "no profile")
    atomic.save_figure(fig, path)
    plt.close(fig)


def _find_key(tree, key):
    """The first value under ``key`` anywhere in a nested dict (the paper file's cell geometry)."""
    if isinstance(tree, dict):
        if key in tree:
            return tree[key]
        for v in tree.values():
            found = _find_key(v, key)
            if found is not None:
                return found
    return None


def paper_comparison_markdown(ds: xr.Dataset, paper: list[dict]) -> str:
    """Table 6 in the paper's layout: its values beside ours, pair by pair (ours: table6.nc)."""
    lines = ["## Table 6 beside the paper's", "",
             "Ours: HSS on the calibration's base numerics; SC: the FT4 runs of the default cell and loading "
             "(the torque method by eq 30 as the paper reads it; the local method's radial mean beyond R_i). "
             "Paper: Angus et al. (2020) Table 6. Ours: the mean over the pair's bed fills (every run is in "
             "the table below), SE the larger of the runs' blocked SEs and the fills' scatter. A pair with a "
             "run that is not ok shows that state, not a number.", "",
             "The local method is <tau_theta_z>/<P_local>, as the paper's; like for like it meets HSS tau/P "
             "(the paper's HSS column, eq 28), and as <tau_theta_z>/<sigma_zz> HSS tau/sigma_zz.", "",
             "| mu | mu_r | paper HSS | ours HSS tau/P | ours HSS tau/sigma_zz | paper SC torque | ours SC torque | "
             "paper SC local | ours SC local | ours local - HSS tau/P | ours SC local tau/sigma_zz | "
             "ours local - HSS tau/sigma_zz (both /sigma_zz) | fills (local mu* SD) | status |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k in range(ds.sizes["pair"]):
        mu, mu_r = float(ds["mu"][k]), float(ds["mu_r"][k])
        ref = next((e for e in paper if abs(e["mu"] - mu) < 1e-9 and abs(e["mu_r"] - mu_r) < 1e-9), None)

        def pp(key):
            return f"{ref[key]:.3f} +- {ref[key + '_pm']:.3f}" if ref else "-"

        def ours(var):
            v, se = float(ds[var][k]), float(ds[var + "_sem"][k])
            return f"{v:.3f} +- {se:.3f}" if math.isfinite(v) else str(ds["status"].values[k])

        def fills(k):
            n = int(ds["fills"][k]) if "fills" in ds else 1
            sd = float(ds["mu_star_local_spread"][k]) if "mu_star_local_spread" in ds else math.nan
            return f"{n}" + (f" ({sd:.3f})" if math.isfinite(sd) else "")

        gap_p = float(ds["mu_star_local"][k]) - float(ds["mu_star_hss_P"][k])
        gap_zz = float(ds["mu_star_local_zz"][k]) - float(ds["mu_star_hss_zz"][k])
        lines.append(f"| {mu:.2f} | {mu_r:.2f} | {pp('hss')} | {_f(float(ds['mu_star_hss_P'][k])) or 'not run'} | "
                     f"{_f(float(ds['mu_star_hss_zz'][k])) or 'not run'} | {pp('sc_torque')} | {ours('mu_star_torque')} | "
                     f"{pp('sc_local')} | {ours('mu_star_local')} | {_f(gap_p) or '-'} | "
                     f"{_f(float(ds['mu_star_local_zz'][k])) or '-'} | {_f(gap_zz) or '-'} | {fills(k)} | "
                     f"{ds['status'].values[k]} |")
    return "\n".join(lines) + "\n"


def write_table6(settings: dict, runs: list[Path], hss_runs: list[Path], out_nc: Path, out_md: Path,
                 figures: dict[int, Path], paper: Path | None = None) -> xr.Dataset:
    rows = _runs(runs)
    hss = _hss(hss_runs)
    ds = table6_dataset(settings["ft4"], rows, hss)
    atomic.write_netcdf(ds, out_nc)
    tables = yaml.safe_load(Path(paper).read_text()) if paper is not None else None
    gap = None
    if tables is not None:
        cell = _find_key(tables, "ft4_shear_cell")
        gap = 1.0 - (cell["head_radius_Rc"] / cell["cup_radius_Re"]) ** 2 if cell else None
    md = table6_markdown(rows, hss, gap)
    if tables is not None:
        ref = tables["table6_bulk_friction"]
        head, rest = md.split("\n\n", 1)
        md = head + "\n\n" + paper_comparison_markdown(ds, ref) + "\n## Every run of the stage\n\n" + rest
    models = models_markdown(settings["ft4"], rows)
    if models:
        md += "\n" + models
    atomic.write_text(out_md, md)
    exp = settings.get("mu_star_exp")
    # the figures show each pair's first fill: its replicas would double every curve
    replicas = {n for names in (settings["ft4"].get("table_replicas") or {}).values() for n in names}
    shown = [r for r in rows if r["name"] not in replicas]
    figure9(shown, figures[9])
    figure10(shown, figures[10])
    figure11(shown, figures[11], tuple(exp) if exp else None)
    figure12(shown, figures[12])
    return ds
