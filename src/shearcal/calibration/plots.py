"""Figures of the calibration: Fig. 7 (mu* against mu for each mu_r, the experiment's band, the
sliding test's mu, the calibrated point) and the (mu, mu_r) map (emulator, valley, posterior)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from shearcal.core import atomic  # noqa: E402


def plot_figure7(obs: dict, em, result: dict, meas, label: str, out_png, mu_r_levels=None, paper=None) -> None:
    """Fig. 7: runs (points, +- SE) and the emulator's curves (lines, +- 1 SD) against mu, one
    colour per mu_r; ``paper``: the paper's Table 7 EPSD (eta_r 0.3) values as open squares."""
    mu, mur = result["grid_mu"], result["grid_mu_r"]
    if mu_r_levels is None:  # the design's runs sit anywhere: regular levels, runs by the nearest
        step = 0.05 if mur[-1] - mur[0] <= 0.4 else 0.1
        mu_r_levels = list(np.round(np.arange(mur[0], mur[-1] + 1e-9, step), 4))
    levels = list(mu_r_levels)
    if len(levels) > 9:
        levels = levels[:: int(np.ceil(len(levels) / 9))]
    half = 0.25 * (levels[1] - levels[0]) if len(levels) > 1 else 1.0
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(levels)))
    for level, color in zip(levels, colors):
        m, s = em.predict(np.column_stack([mu, np.full(len(mu), level)]))
        ax.plot(mu, m, color=color, lw=1, label=rf"$\mu_r$ = {level:g}")
        ax.fill_between(mu, m - s, m + s, color=color, alpha=0.15, lw=0)
        here = np.abs(obs["x"][:, 1] - level) <= half
        ax.errorbar(obs["x"][here, 0], obs["y"][here], yerr=obs["se"][here], fmt="o", ms=4, color=color, capsize=2)
        if paper:
            pts = [(p["mu"], p["mu_star"]) for p in paper if abs(p["mu_r"] - level) < 1e-9]
            if pts:
                ax.plot(*zip(*pts), "s", mfc="none", color=color, ms=6)
    others = np.min(np.abs(obs["x"][:, 1][:, None] - np.array(levels)[None, :]), axis=1) > half
    if others.any():
        ax.errorbar(obs["x"][others, 0], obs["y"][others], yerr=obs["se"][others], fmt="x", color="0.4",
                    capsize=2, label=r"runs between the $\mu_r$ levels")
    ax.axhspan(meas.mu_star - meas.mu_star_pm, meas.mu_star + meas.mu_star_pm, color="tab:red", alpha=0.15, lw=0,
               label=rf"$\mu^*_{{exp}}$ = {meas.mu_star:g} $\pm$ {meas.mu_star_pm:g}")
    ax.axvline(meas.mu, color="tab:red", ls="--", lw=1, label=rf"sliding test $\mu$ = {meas.mu:.3g}")
    if result.get("status") == "ok":
        ax.plot([meas.mu], [meas.mu_star], "*", color="k", ms=12,
                label=rf"calibrated $\mu_r$ = {result['mu_r_median']:.3f}")
    if paper:
        ax.plot([], [], "s", mfc="none", color="0.3", label="paper, Table 7 (EPSD, $\\eta_r$ = 0.3)")
    ax.set_xlabel(r"sliding friction $\mu$ [1]")
    ax.set_ylabel(f"bulk friction {label} [1]")
    ax.set_title("HSS bulk friction against sliding and rolling friction (cf. paper Fig. 7)", fontsize=9)
    ax.legend(fontsize=7, ncol=2, loc="lower right")
    atomic.save_figure(fig, out_png)


def plot_map(obs: dict, result: dict, meas, label: str, out_png) -> None:
    """The (mu, mu_r) plane: emulated mu* (contours), the valley mu* = mu*_exp with its band,
    the posterior (shaded), the runs and the calibrated point."""
    mu, mur = result["grid_mu"], result["grid_mu_r"]
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    post = result["posterior"]
    ax.contourf(mu, mur, post.T, levels=12, cmap="Greys", alpha=0.6)
    cs = ax.contour(mu, mur, result["mean"].T, levels=10, colors="tab:blue", linewidths=0.6)
    ax.clabel(cs, fontsize=6, fmt="%.2f")
    v = result["valley"]
    ax.plot(mu, v["mu_r"], color="tab:red", lw=1.5, label=rf"valley: {label} = {meas.mu_star:g}")
    ax.fill_between(mu, v["mu_r_low"], v["mu_r_high"], color="tab:red", alpha=0.2, lw=0, label="its band (1 SD)")
    ax.plot(obs["x"][:, 0], obs["x"][:, 1], "ko", ms=3, label=f"runs ({len(obs['y'])})")
    ax.axvline(meas.mu, color="tab:red", ls="--", lw=1)
    if result.get("status") == "ok":
        lo, hi = result["mu_r_68"]
        ax.errorbar([meas.mu], [result["mu_r_median"]], yerr=[[result["mu_r_median"] - lo], [hi - result["mu_r_median"]]],
                    fmt="*", color="k", ms=10, capsize=3, label="calibrated (68%)")
    ax.set_xlabel(r"sliding friction $\mu$ [1]")
    ax.set_ylabel(r"rolling friction $\mu_r$ [1]")
    ax.set_xlim(mu[0], mu[-1])
    ax.set_ylim(mur[0], mur[-1])
    ax.set_title("Emulated bulk friction (blue), posterior (grey), valley of equivalent pairs (red)", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    atomic.save_figure(fig, out_png)
