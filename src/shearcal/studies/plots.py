"""Figure of a study: mu* against the setting it varies, the paper's values beside."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from shearcal.core import atomic  # noqa: E402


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
    atomic.save_figure(fig, out_png)
