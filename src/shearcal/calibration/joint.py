"""Several measurements at once (issue 27.3): the posterior over (mu, mu_r) from every measured
observable with its +- and the sliding test's prior on mu, and what each contributes.

One number (mu*_exp) fixes a valley of equivalent pairs, not a point: along it mu only follows
the sliding test's prior. A second observable whose iso-line crosses that valley (the sheared
solid fraction falls with mu faster than with mu_r, the sweep's phi column) can pin both.

Each observable has its own emulator of the same runs. The likelihood is the product of
N(value | m_k(mu, mu_r), pm_k^2 + s_k^2) over the observables (their errors taken independent),
the prior N(mu_sliding, sd) on mu (or flat over the box when it is left out) and flat on mu_r
within the box, all on the inversion's grid. The report sets the posterior of every subset that
leaves one measurement out beside the whole set's.

The valley counts as broken when the data, not the sliding test, pin mu: the posterior SD of mu
at most VALLEY_BROKEN_SD_FRACTION of the sliding test's SD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from shearcal.calibration.emulator import Emulator
from shearcal.calibration.inversion import correlation, grid, moments, quantiles

VALLEY_BROKEN_SD_FRACTION = 0.5


@dataclass(frozen=True)
class Observable:
    """A measured observable and the emulator of its simulated counterpart."""
    name: str  # e.g. "bulk_friction", "solid_fraction"
    label: str  # what is compared, for the report
    value: float
    pm: float  # its +- (an SD)
    emulator: Emulator


def joint_posterior(observables: list[Observable], prior_mu: tuple[float, float] | None, lower, upper,
                    n=None) -> dict:
    """The posterior on the grid and its summaries: medians, 68 %/95 % intervals, means and SDs
    of mu and mu_r, and their correlation. ``prior_mu``: (mean, SD) of the sliding test, or None
    for a flat prior over the box's mu range."""
    mu_v, mur_v = grid(lower, upper) if n is None else grid(lower, upper, n)
    mu_g, mur_g = np.meshgrid(mu_v, mur_v, indexing="ij")
    x = np.column_stack([mu_g.ravel(), mur_g.ravel()])
    log_post = np.zeros(mu_g.shape)
    if prior_mu is not None:
        log_post += stats.norm.logpdf(mu_v, *prior_mu)[:, None]
    for ob in observables:
        m, s = ob.emulator.predict(x)
        var = ob.pm**2 + s.reshape(mu_g.shape) ** 2
        log_post += -0.5 * (ob.value - m.reshape(mu_g.shape)) ** 2 / var - 0.5 * np.log(2 * math.pi * var)
    post = np.exp(log_post - log_post.max())
    post /= np.trapezoid(np.trapezoid(post, mur_v, axis=1), mu_v)
    marg_mu, marg_mur = np.trapezoid(post, mur_v, axis=1), np.trapezoid(post, mu_v, axis=0)
    (mean_mu, sd_mu), (mean_mur, sd_mur) = moments(mu_v, marg_mu), moments(mur_v, marg_mur)
    out = {"posterior": post, "grid_mu": mu_v, "grid_mu_r": mur_v, "marginal_mu": marg_mu, "marginal_mu_r": marg_mur,
           "mean_mu": mean_mu, "sd_mu": sd_mu, "mean_mu_r": mean_mur, "sd_mu_r": sd_mur,
           "correlation": correlation(post, mu_v, mur_v)}
    for name, values, density in (("mu", mu_v, marg_mu), ("mu_r", mur_v, marg_mur)):
        q = quantiles(values, density)
        out.update({f"{name}_median": q[0.5], f"{name}_68": (q[0.16], q[0.84]), f"{name}_95": (q[0.025], q[0.975])})
    return out


def valley_broken(result: dict, prior_mu: tuple[float, float] | None) -> bool:
    """True when the posterior pins mu well inside the sliding test's spread (module docstring);
    without a sliding test, inside a uniform spread over the box's mu range."""
    reference = prior_mu[1] if prior_mu is not None else (result["grid_mu"][-1] - result["grid_mu"][0]) / math.sqrt(12)
    return bool(result["sd_mu"] <= VALLEY_BROKEN_SD_FRACTION * reference)


def contributions(observables: list[Observable], prior_mu: tuple[float, float], lower, upper) -> list[dict]:
    """The whole set's posterior, then each measurement left out in turn (the sliding test too):
    a row per set with what it leaves out, its summaries and whether the valley is broken."""
    sets = [("", observables, prior_mu)]
    sets += [(ob.label, [o for o in observables if o is not ob], prior_mu) for ob in observables if len(observables) > 1]
    sets.append(("the sliding test", observables, None))
    rows = []
    for left_out, obs, prior in sets:
        r = joint_posterior(obs, prior, lower, upper)
        rows.append({"left_out": left_out, "measurements": [o.label for o in obs] + (["sliding test"] if prior else []),
                     **{k: r[k] for k in ("mu_median", "mu_68", "mu_95", "mu_r_median", "mu_r_68", "mu_r_95",
                                          "sd_mu", "sd_mu_r", "correlation")},
                     "valley_broken": valley_broken(r, prior)})
    return rows


def contributions_markdown(rows: list[dict], prior_mu: tuple[float, float]) -> list[str]:
    """calibration.md's section: the posterior of each set, and what the whole set says."""
    lines = ["| measurements | left out | mu (68 %) | mu_r (68 %) | SD mu / SD mu_r | corr(mu, mu_r) | valley |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {' + '.join(r['measurements'])} | {r['left_out'] or '-'} | {r['mu_median']:.3f} "
                     f"({r['mu_68'][0]:.3f} to {r['mu_68'][1]:.3f}) | {r['mu_r_median']:.3f} ({r['mu_r_68'][0]:.3f} to "
                     f"{r['mu_r_68'][1]:.3f}) | {r['sd_mu']:.4f} / {r['sd_mu_r']:.4f} | {r['correlation']:+.2f} | "
                     f"{'broken' if r['valley_broken'] else 'remains'} |")
    whole = rows[0]
    verdict = ("the measurements pin mu themselves: the valley is broken" if whole["valley_broken"] else
               "mu still follows the sliding test: a valley of equivalent pairs remains")
    lines += ["", f"With every measurement: mu = {whole['mu_median']:.3f}, mu_r = {whole['mu_r_median']:.3f}; {verdict} "
                  f"(broken: the posterior SD of mu at most {VALLEY_BROKEN_SD_FRACTION:g} x the sliding test's "
                  f"{prior_mu[1]:.4f})."]
    return lines
