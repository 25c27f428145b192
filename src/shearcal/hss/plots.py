"""Figures: HSS time series of one run (mu*, pressure hold, phi, C, energies) against strain."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402

from shearcal.core import atomic  # noqa: E402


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
    atomic.save_figure(fig, out_png)
