"""Figure of a study: mu* against the setting it varies, the paper's values beside."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from shearcal.core import atomic  # noqa: E402


_AXIS_LABELS = {
    "I_dp": r"inertial number $I$ (eq 27, $d_p$) [1]", "N": r"particle number $N$ [1]", "E_Pa": r"Young's modulus $E$ [Pa]",
    "mu": r"sliding friction $\mu$ [1]", "mu_r": r"rolling friction $\mu_r$ [1]", "dt_s": r"time step [s]",
}
_SYMBOLS = {"I_dp": "I", "N": "N", "E_Pa": "E", "mu": r"\mu", "mu_r": r"\mu_r", "dt_s": r"\Delta t"}
_LOG_AXES = ("I_dp", "E_Pa", "N", "dt_s")
_Y_LABEL = r"$\mu^* = \tau_{xz}/P$ [1]"


def _plot_series(ax, rs: list[dict], x_key: str, label: str, color=None) -> None:
    """One line of ours (filled, with SE bars) sorted along x, the paper's values as open squares."""
    rs = sorted(rs, key=lambda r: r[x_key])
    line = ax.errorbar([r[x_key] for r in rs], [r["mu_star"] for r in rs], yerr=[r["mu_star_sem"] for r in rs],
                       marker="o", ms=4, capsize=3, lw=1, color=color, label=f"shearcal {label}".strip())
    paper = [(r[x_key], r["paper_mu_star"], r["paper_mu_star_pm"]) for r in rs if r["paper_mu_star"] == r["paper_mu_star"]]
    if paper:
        ax.errorbar([p[0] for p in paper], [p[1] for p in paper], yerr=[p[2] if p[2] == p[2] else 0 for p in paper],
                    marker="s", mfc="none", ls="none", color=line[0].get_color(), capsize=3,
                    label=f"paper {label}".strip())


def study_figure(rows: list[dict], title: str):
    """mu* against the setting that varies; a second varying setting (Table 7's mu_r beside mu)
    gives one line per value of it and one panel per model, so that no line joins two of them."""
    ok = [r for r in rows if r["status"] == "ok"]
    varying = [k for k in _AXIS_LABELS if len({r[k] for r in rows}) > 1] or ["I_dp"]
    x_key = varying[0]
    # a second setting that follows from the first (Table 5's dt from E) is no series of its own
    series_key = next((k for k in varying[1:] if any(len({r[k] for r in ok if r[x_key] == x}) > 1
                                                     for x in {r[x_key] for r in ok})), None)
    groups: dict = {}
    for r in ok:
        groups.setdefault(r.get("paper_column") or r["rolling_model"], []).append(r)
    if series_key is None:
        fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        for label, rs in sorted(groups.items()):
            _plot_series(ax, rs, x_key, label)
        axes = [ax]
        ax.set_ylabel(_Y_LABEL)
        ax.legend(fontsize=7)
        fig_title = title
    else:
        # a group at one level of the series that no other group has (Table 7's mu_r = 0 row,
        # 'all models') is the same runs for every model: drawn in each panel, not a panel of its own
        def level_set(rs):
            return {r[series_key] for r in rs}
        shared = [g for g, rs in groups.items() if len(level_set(rs)) == 1
                  and not level_set(rs) & set().union(*(level_set(o) for h, o in groups.items() if h != g))]
        if len(shared) < len(groups):
            common = [r for g in shared for r in groups.pop(g)]
            groups = {g: rs + common for g, rs in groups.items()}
        ncols = min(2, max(len(groups), 1))
        nrows = max(math.ceil(len(groups) / ncols), 1)
        fig, grid = plt.subplots(nrows, ncols, figsize=(3.5 * ncols, 2.8 * nrows + 0.6), sharex=True, sharey=True,
                                 squeeze=False, constrained_layout=True)
        axes = list(grid.flat)
        levels = sorted({r[series_key] for r in ok})
        colors = {v: plt.cm.viridis(i / max(len(levels) - 1, 1)) for i, v in enumerate(levels)}
        for ax, (label, rs) in zip(axes, sorted(groups.items())):
            for v in levels:
                on_level = [r for r in rs if r[series_key] == v]
                if on_level:
                    _plot_series(ax, on_level, x_key, "", color=colors[v])
            ax.set_title(label, fontsize=9)
        for ax in axes[len(groups):]:
            ax.set_visible(False)
        for row in grid:
            row[0].set_ylabel(_Y_LABEL)
        handles = [Line2D([], [], color=colors[v], marker="o", lw=1, label=f"${_SYMBOLS[series_key]}$ = {v:g}")
                   for v in levels]
        handles += [Line2D([], [], color="k", marker="o", lw=1, label="shearcal (SE)"),
                    Line2D([], [], color="k", marker="s", mfc="none", ls="none", label="paper (+-)")]
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4), fontsize=7)
        fig_title = f"{title}: one line per {_AXIS_LABELS[series_key].split(' $')[0]}"
    for ax in axes:
        if x_key in _LOG_AXES:
            ax.set_xscale("log")
    shown = len(groups) if series_key else 1
    columns = ncols if series_key else 1
    for i, ax in enumerate(axes[:max(shown, 1)]):
        if i + columns >= shown:  # nothing drawn below it: this panel carries the x axis
            ax.set_xlabel(_AXIS_LABELS[x_key])
            ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(fig_title, fontsize=9)
    return fig


def plot_study(rows: list[dict], out_png: Path, title: str) -> None:
    """The study's figure (:func:`study_figure`) to ``out_png``."""
    atomic.save_figure(study_figure(rows, title), out_png)
