"""A study's figure joins only runs that differ in the setting on its x axis."""

import random

import pytest

from shearcal.studies.plots import study_figure


def _row(model, mu, mu_r, mu_star, paper=float("nan")):
    return dict(status="ok", paper_column=model, rolling_model=model, I_dp=3e-3, N=1000, E_Pa=2.5e8, dt_s=1e-6,
                mu=mu, mu_r=mu_r, mu_star=mu_star, mu_star_sem=0.003, paper_mu_star=paper, paper_mu_star_pm=0.01)


def _our_lines(ax):
    """(x, y) of each drawn line of ours: solid lines with round markers (not caps, not the paper's squares)."""
    return [(list(l.get_xdata()), list(l.get_ydata())) for l in ax.lines
            if l.get_marker() == "o" and l.get_linestyle() == "-"]


def test_two_varying_settings_give_a_panel_per_model_and_a_line_per_second_setting():
    # Table 7's layout: mu and mu_r vary, the mu* rises with both; shuffled, as a study's runs come
    rows = [_row(m, mu, mu_r, 0.3 + mu / 2 + mu_r + (0.02 if m == "EPSD2" else 0), paper=0.3 + mu / 2)
            for m in ("CDT", "EPSD2") for mu in (0.15, 0.25, 0.45) for mu_r in (0.0, 0.1)]
    rows.append(dict(_row("CDT", 0.35, 0.1, float("nan")), status="unstable"))
    random.Random(1).shuffle(rows)
    fig = study_figure(rows, "t")
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_title()]
    assert sorted(ax.get_title() for ax in panels) == ["CDT", "EPSD2"]
    for ax in panels:
        lines = _our_lines(ax)
        assert len(lines) == 2  # mu_r = 0 and 0.1, each its own line
        for xs, ys in lines:
            assert xs == [0.15, 0.25, 0.45]  # sorted along mu; the failed run at 0.35 is not drawn
            assert ys == sorted(ys)
        # each line is one mu_r: on it, mu* - mu/2 is constant
        offsets = sorted({round(y - x / 2, 9) for xs, ys in lines for x, y in zip(xs, ys)})
        assert len(offsets) == 2 and offsets[1] - offsets[0] == pytest.approx(0.1)
        paper = [l for l in ax.lines if l.get_marker() == "s"]
        assert sum(len(l.get_xdata()) for l in paper) == 6  # the paper's value at every run drawn
        assert ax.get_xlabel() == "" or "sliding friction" in ax.get_xlabel()
    assert any("sliding friction" in ax.get_xlabel() for ax in panels)


def test_one_varying_setting_gives_one_axes_with_a_line_per_model():
    rows = [_row(m, mu, 0.0, 0.3 + mu / 2) for m in ("CDT", "EPSD2") for mu in (0.45, 0.15, 0.25)]
    fig = study_figure(rows, "t")
    (ax,) = fig.axes
    assert [xs for xs, _ in _our_lines(ax)] == [[0.15, 0.25, 0.45]] * 2
    assert "sliding friction" in ax.get_xlabel()


def test_a_setting_that_follows_from_the_plotted_one_is_not_a_series():
    # Table 5: the time step is set from E, so both vary but each E has one dt
    rows = [dict(_row("EPSD", 0.25, 0.0, 0.33), E_Pa=E, dt_s=1e-6 * (E / 2.5e8) ** -0.5) for E in (2.5e9, 2.5e7, 2.5e8)]
    fig = study_figure(rows, "t")
    (ax,) = fig.axes
    assert [xs for xs, _ in _our_lines(ax)] == [[2.5e7, 2.5e8, 2.5e9]]
    assert ax.get_xscale() == "log" and "Young's modulus" in ax.get_xlabel()


def test_runs_shared_by_every_model_are_drawn_in_each_panel():
    # Table 7: the mu_r = 0 runs are one set for all models, under their own column
    rows = [_row(m, mu, mu_r, 0.3 + mu / 2 + mu_r) for m in ("CDT", "EPSD2") for mu in (0.15, 0.45) for mu_r in (0.05, 0.1)]
    rows += [_row("all models (mu_r = 0)", mu, 0.0, 0.3 + mu / 2) for mu in (0.15, 0.45)]
    fig = study_figure(rows, "t")
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_title()]
    assert sorted(ax.get_title() for ax in panels) == ["CDT", "EPSD2"]
    for ax in panels:
        lines = _our_lines(ax)
        assert len(lines) == 3  # mu_r = 0, 0.05, 0.1
        assert [0.3 + 0.15 / 2, 0.3 + 0.45 / 2] in [ys for _, ys in lines]
