"""Figures: HSS time series of one run (mu*, pressure hold, phi, C, energies) against strain."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402


def plot_hss_run(run_nc: Path, out_png: Path) -> None:
    ds = xr.open_dataset(run_nc)
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True, constrained_layout=True)
    strain = ds["strain"]
    status = ds.attrs.get("status", "?")
    start = ds.attrs.get("steady_start_strain")
    panels = [
        (axes[0, 0], ["mu_star", "mu_star_zz"], [r"$\mu^*=\tau_{xz}/P$", r"$\tau_{xz}/\sigma_{zz}$"], "bulk friction [1]"),
        (axes[0, 1], ["pressure_ratio"], [r"$P/P_{objective}$"], "pressure ratio [1]"),
        (axes[1, 0], ["solid_fraction"], [r"$\phi$"], "solid fraction [1]"),
        (axes[1, 1], ["coordination"], [r"$C$"], "contacts per particle [1]"),
    ]
    for ax, names, labels, ylabel in panels:
        for name, label in zip(names, labels):
            if name in ds and ds.sizes.get("time", 0):
                ax.plot(strain, ds[name], lw=0.8, label=label)
        if start is not None and status == "ok":
            ax.axvline(float(start), color="k", ls=":", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.legend(loc="best", fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel(r"shear strain $\gamma$ [1]")
    if status == "ok":
        m, se = ds.attrs["steady_mu_star_mean"], ds.attrs["steady_mu_star_sem"]
        title = f"{ds.attrs['run_name']}\nmu* = {m:.3f} +- {se:.3f} (SE), steady from strain {float(start):.2f}"
    else:
        title = f"{ds.attrs['run_name']}\nstatus {status}: {ds.attrs.get('status_reason', '')}"
    fig.suptitle(title, fontsize=9)
    out_png = Path(out_png)
    tmp = out_png.with_name(f".{out_png.stem}.tmp.png")
    fig.savefig(tmp, dpi=150)
    plt.close(fig)
    os.replace(tmp, out_png)


_AXIS_LABELS = {
    "I_dp": r"inertial number $I$ (eq 27, $d_p$) [1]", "N": r"particle number $N$ [1]", "E_Pa": r"Young's modulus $E$ [Pa]",
    "mu": r"sliding friction $\mu$ [1]", "mu_r": r"rolling friction $\mu_r$ [1]", "dt_s": r"time step [s]",
}


def plot_study(rows: list[dict], out_png: Path, title: str) -> None:
    """mu* (with standard errors) against whichever run setting varies most, paper values beside."""
    ok = [r for r in rows if r["status"] == "ok"]
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    varying = [k for k in _AXIS_LABELS if len({r[k] for r in rows}) > 1] or ["I_dp"]
    x_key = varying[0]
    groups: dict = {}
    for r in ok:
        groups.setdefault(r.get("paper_column") or r["rolling_model"], []).append(r)
    for label, rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r[x_key])
        line = ax.errorbar([r[x_key] for r in rs], [r["mu_star"] for r in rs], yerr=[r["mu_star_sem"] for r in rs],
                           marker="o", ms=4, capsize=3, lw=1, label=f"shearcal {label}".strip())
        color = line[0].get_color()
        paper = [(r[x_key], r["paper_mu_star"], r["paper_mu_star_pm"]) for r in rs if r["paper_mu_star"] == r["paper_mu_star"]]
        if paper:
            ax.errorbar([p[0] for p in paper], [p[1] for p in paper],
                        yerr=[p[2] if p[2] == p[2] else 0 for p in paper], marker="s", mfc="none", ls="none",
                        color=color, capsize=3, label=f"paper {label}".strip())
    if x_key in ("I_dp", "E_Pa", "N", "dt_s"):
        ax.set_xscale("log")
    ax.set_xlabel(_AXIS_LABELS[x_key])
    ax.set_ylabel(r"$\mu^* = \tau_{xz}/P$ [1]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    out_png = Path(out_png)
    tmp = out_png.with_name(f".{out_png.stem}.tmp.png")
    fig.savefig(tmp, dpi=150)
    plt.close(fig)
    os.replace(tmp, out_png)
